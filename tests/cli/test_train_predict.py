"""``rehabgp-train`` and ``rehabgp-predict`` end to end: files, MLflow runs, errors, and pypot playing the move."""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from cli_helpers import SMALL_JOB, artifact_paths, assert_one_line_error, finish, mlflow_client, runs_named, start_cli

from rehabgp.data.datasets import SyntheticSource, select
from rehabgp.data.kinect import load_kinect, save_kinect
from rehabgp.data.move import load_move
from rehabgp.workflow import load_trained


PLACEHOLDER = "an earlier output that must not be replaced silently\n"


def predict_args(launch_dir: Path, model: Path, output: str, run_dir: str, *extra: str) -> list[str]:
    return [f"model_path={model}", "input=patient.txt", f"output={output}", "threads=1",
            f"hydra.run.dir={launch_dir / run_dir}", *extra]


@pytest.fixture(scope="module")
def jobs(launch_dir):
    """Training, and the predictions that fail before reading a model, run side by side."""
    source = SyntheticSource(seed=0, n_train_reps=1, n_error_reps=0, exercises=["CTK"])
    seq = select(source.sequences(), role="patient", label="correct", exercise="CTK")[0]
    save_kinect(seq.human, launch_dir / "patient.txt")  # a Kinect text file of the patient (another morphology)
    (launch_dir / "garbage.pt").write_bytes(np.random.default_rng(0).bytes(4096))
    (launch_dir / "earlier").mkdir()
    (launch_dir / "earlier" / "move.json").write_text(PLACEHOLDER)
    model = launch_dir / "train_run" / "model.pt"
    procs = {
        "train": start_cli("rehabgp-train", *SMALL_JOB, f"hydra.run.dir={launch_dir / 'train_run'}", cwd=launch_dir),
        "refuse": start_cli("rehabgp-predict", *predict_args(launch_dir, model, "earlier/move.json", "refuse_run"),
                            cwd=launch_dir),
        "missing": start_cli("rehabgp-predict", *predict_args(launch_dir, launch_dir / "nowhere" / "model.pt",
                                                              "missing.json", "missing_run"), cwd=launch_dir),
        "garbage": start_cli("rehabgp-predict", *predict_args(launch_dir, launch_dir / "garbage.pt", "garbage.json",
                                                              "garbage_run"), cwd=launch_dir),
    }
    yield {"procs": procs, "model": model, "sequence": seq, "kinect": launch_dir / "patient.txt"}
    for proc in procs.values():
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


@pytest.fixture(scope="module")
def trained(jobs):
    proc = finish(jobs["procs"]["train"])
    assert proc.returncode == 0, proc.stderr
    return proc, jobs["model"]


@pytest.fixture(scope="module")
def predicted(launch_dir, jobs, trained):
    """A tracked prediction to a new file and, side by side, an untracked one with overwrite=true."""
    refused = finish(jobs["procs"]["refuse"])
    after_refusal = (launch_dir / "earlier" / "move.json").read_text()
    model = jobs["model"].relative_to(launch_dir)
    fresh = start_cli("rehabgp-predict", *predict_args(launch_dir, model, "out/move.json", "predict_run"),
                      cwd=launch_dir)
    again = start_cli("rehabgp-predict", *predict_args(launch_dir, model, "earlier/move.json", "overwrite_run",
                                                       "overwrite=true", "tracking.enabled=false"), cwd=launch_dir)
    fresh, again = finish(fresh), finish(again)
    assert fresh.returncode == 0, fresh.stderr
    return {"proc": fresh, "out": launch_dir / "out" / "move.json", "refused": refused,
            "after_refusal": after_refusal, "overwrite": again, "overwritten": launch_dir / "earlier" / "move.json"}


# ---------------------------------------------------------------------- train
def test_train_writes_a_safe_model_file(trained):
    proc, model = trained
    assert model.is_file()
    assert f"model written to {model}" in proc.stdout
    metrics = json.loads(proc.stdout[proc.stdout.index("{"):])
    assert metrics["train_frames"] > 0 and np.isfinite(metrics["log_likelihood"])
    assert metrics["left_arm.iterations"] <= 15
    payload = torch.load(model, weights_only=True)
    assert payload["kind"] == "BodyPartModel"
    loaded = load_trained(model)
    assert loaded.model.part_names == ["left_arm", "right_arm", "spine"]
    assert loaded.robot_space.motors == loaded.model.robot_names
    assert loaded.metadata["config"]["model"]["max_iter"] == 15
    assert loaded.metadata["config"]["data"]["exercises"] == ["CTK"]


def test_train_run_is_tracked(trained, launch_dir):
    # other test modules train in the same launch directory: this one's run is the one writing train_run/
    mine = str(launch_dir / "train_run")
    runs = [r for r in runs_named(launch_dir, "train") if r.data.tags.get("output_dir") == mine]
    assert len(runs) == 1
    run = runs[0]
    assert run.info.status == "FINISHED"
    params = run.data.params
    assert params["model.max_iter"] == "15" and params["data.stride"] == "8"
    assert params["data.exercises"] == '["CTK"]' and params["kernel.name"] == "rbf"
    assert params["body_parts.left_arm.robot"] == "left_arm"
    assert "data.n_train_reps=1" in run.data.tags["overrides"]
    metrics = run.data.metrics
    assert {"log_likelihood", "train_frames", "train_seconds", "spine.log_likelihood"} <= set(metrics)
    client = mlflow_client(launch_dir)
    assert {"config.yaml", "model.pt", "train_metrics.json"} <= artifact_paths(client, run.info.run_id)
    config = Path(client.download_artifacts(run.info.run_id, "config.yaml", str(launch_dir / "dl_train")))
    assert "max_iter: 15" in config.read_text()


# ---------------------------------------------------------------------- predict
def test_predict_writes_a_move_of_the_recording(predicted, jobs):
    proc, out = predicted["proc"], predicted["out"]
    seq = jobs["sequence"]
    assert out.is_file()
    move = load_move(out)
    recording = load_kinect(jobs["kinect"])
    assert move.fps == 30.0 and not move.metadata["resampled"]
    assert move.n_frames == recording.n_frames == seq.human.n_frames
    assert f"{move.n_frames} frames of 13 motors written to {out}" in proc.stdout
    trained_model = load_trained(jobs["model"])
    assert move.names == trained_model.robot_space.motors
    low, high = trained_model.robot_space.spec.limit_arrays(move.names)
    assert np.all(move.frames >= low - 1e-9) and np.all(move.frames <= high + 1e-9)
    truth = seq.robot.select(move.names).frames
    error = np.sqrt(np.mean((move.frames - truth) ** 2))
    baseline = np.sqrt(np.mean((truth - truth.mean(0)) ** 2))
    assert error < 0.5 * baseline, (error, baseline)  # it follows the patient's motion


def test_predict_run_is_tracked(predicted, launch_dir):
    runs = runs_named(launch_dir, "predict")
    assert len(runs) == 1  # the overwrite run had tracking.enabled=false; failed commands stop before tracking
    run = runs[0]
    assert run.info.status == "FINISHED"
    assert run.data.params["input"] == "patient.txt" and run.data.params["output"] == "out/move.json"
    assert run.data.params["model_path"] == "train_run/model.pt"
    assert run.data.metrics["frames"] > 0 and "mean_predictive_std_deg" in run.data.metrics
    assert {"config.yaml", "move.json"} <= artifact_paths(mlflow_client(launch_dir), run.info.run_id)


def test_move_parses_with_pypot(predicted):
    move_mod = pytest.importorskip("pypot.primitive.move", reason="pypot is not installed")
    out = predicted["out"]
    with open(out) as fh:
        move = move_mod.Move.load(fh)
    ours = load_move(out)
    assert move.framerate == ours.fps
    positions = move.positions()
    assert len(positions) == ours.n_frames
    keys = sorted(positions, key=float)
    for k, key in enumerate(keys):
        assert float(key) == pytest.approx(k / ours.fps, abs=1e-6)
        frame = positions[key]
        assert list(frame) == ours.names
        np.testing.assert_array_equal([frame[m][0] for m in ours.names], ours.frames[k])


def test_move_plays_on_a_dummy_poppy_humanoid(predicted):
    move_mod = pytest.importorskip("pypot.primitive.move", reason="pypot is not installed")
    # from poppy_humanoid, not pypot.creatures: that attribute is missing once poppy_humanoid was imported first
    PoppyHumanoid = pytest.importorskip("poppy_humanoid", reason="poppy-humanoid not installed").PoppyHumanoid
    try:
        robot = PoppyHumanoid(simulator="dummy")
    except Exception as exc:  # pragma: no cover - depends on the poppy-humanoid package
        pytest.skip(f"no dummy PoppyHumanoid offline: {type(exc).__name__}: {exc}")
    out = predicted["out"]
    ours = load_move(out)
    try:
        assert set(ours.names) <= {m.name for m in robot.motors}
        player = move_mod.MovePlayer(robot, play_speed=4.0, move_filename=str(out), start_max_speed=10_000)
        player.start()
        time.sleep(0.6)
        midway = np.array([getattr(robot, m).goal_position for m in ours.names], dtype=np.float64)
        player.wait_to_stop()
        final = np.array([getattr(robot, m).goal_position for m in ours.names], dtype=np.float64)
    finally:
        robot.close()
    # while playing, the robot is sent the poses of the move (interpolated between frames)...
    assert np.min(np.abs(ours.frames - midway).max(axis=1)) < 3.0
    # ...and it ends near the last one (at 4x speed, one player tick spans several frames)
    assert np.min(np.abs(ours.frames[-30:] - final).max(axis=1)) < 1.5


def test_predict_refuses_to_overwrite_an_existing_output(predicted, launch_dir):
    existing = launch_dir / "earlier" / "move.json"
    assert_one_line_error(predicted["refused"], "rehabgp-predict", str(existing), "overwrite=true")
    assert predicted["after_refusal"] == PLACEHOLDER  # untouched


def test_predict_accepts_overwrite_true(predicted):
    proc = predicted["overwrite"]
    assert proc.returncode == 0, proc.stderr
    replaced = predicted["overwritten"]
    assert replaced.read_text() != PLACEHOLDER
    assert replaced.read_bytes() == predicted["out"].read_bytes()  # same model, same input: same move
    assert sorted(p.name for p in replaced.parent.iterdir()) == ["move.json"]  # no temporary file left


def test_predict_with_a_missing_model_file(jobs, launch_dir):
    proc = finish(jobs["procs"]["missing"])
    assert_one_line_error(proc, "rehabgp-predict", str(launch_dir / "nowhere" / "model.pt"), "no such model file")
    assert not (launch_dir / "missing.json").exists()


def test_predict_with_a_garbage_model_file(jobs, launch_dir):
    proc = finish(jobs["procs"]["garbage"])
    assert_one_line_error(proc, "rehabgp-predict", str(launch_dir / "garbage.pt"), "model file")
    assert not (launch_dir / "garbage.json").exists()


def test_predict_with_the_latent_points_refined(predicted, jobs, launch_dir):
    """refine=true: each frame's latent point refined on the human GP; a move of its own that still follows the
    patient, written where asked."""
    model = jobs["model"].relative_to(launch_dir)
    proc = finish(start_cli("rehabgp-predict", *predict_args(launch_dir, model, "refined/move.json", "refine_run",
                                                             "refine=true", "tracking.enabled=false"), cwd=launch_dir))
    assert proc.returncode == 0, proc.stderr
    refined, plain = load_move(launch_dir / "refined" / "move.json"), load_move(predicted["out"])
    assert refined.names == plain.names and refined.n_frames == plain.n_frames
    assert not np.allclose(refined.frames, plain.frames)
    truth = jobs["sequence"].robot.select(refined.names).frames
    error = np.sqrt(np.mean((refined.frames - truth) ** 2))
    assert error < 0.5 * np.sqrt(np.mean((truth - truth.mean(0)) ** 2))


def test_predict_refuses_refine_on_a_stream(jobs, launch_dir):
    proc = finish(start_cli("rehabgp-predict", f"model_path={jobs['model']}", "input=-", "refine=true", "threads=1",
                            f"hydra.run.dir={launch_dir / 'refine_stream_run'}", cwd=launch_dir))
    assert_one_line_error(proc, "rehabgp-predict", "refine=true")
