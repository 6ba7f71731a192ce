"""Robot angles are checked against the robot's joint limits and rated speeds before they are written
(predict, streaming, imitate), a recording unlike the training data is named in one line, and
rehabgp-replay's summary names each kind of violation with the rated figures."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import SMALL_JOB, assert_one_line_error, run_cli, runs_named

from rehabgp.data.move import load_move, save_move
from rehabgp.robots import load_robot
from rehabgp.sim.report import motion_report

KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal"
CTK = KERAAL / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt"


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> Path:
    """A small model of the embedded default (CTK only), as rehabgp-train writes it."""
    root = tmp_path_factory.mktemp("safe")
    done = run_cli("rehabgp-train", *SMALL_JOB, f"hydra.run.dir={root / 'train'}", cwd=root)
    assert done.returncode == 0, done.stderr[-3000:]
    return root / "train" / "model.pt"


@pytest.fixture(scope="module")
def spec():
    return load_robot("poppy_humanoid")


def keraal_ctk() -> Path:
    if not CTK.is_file():
        pytest.skip(f"KERAAL sample {CTK} not found (the shared data folder is absent)")
    return CTK.resolve()


def test_the_model_file_records_what_it_was_trained_on(model):
    from rehabgp.workflow import load_trained

    known = load_trained(model).metadata["trained_on"]
    assert known["embedded_default"] and known["source"]["class"].endswith("SyntheticSource")
    assert known["exercises"] == ["CTK"] and known["roles"] == ["therapist"] and known["subjects"] == ["therapist"]
    assert known["sensor"] == "kinect_v2" and known["frames"] > known["frames_used"] > 0 and known["stride"] == 8


def test_predict_on_the_keraal_ctk_recording_writes_no_frame_above_the_rated_speed(model, spec, tmp_path):
    src = keraal_ctk()
    done = run_cli("rehabgp-predict", f"model_path={model}", f"input={src}", "output=move.json", "threads=1",
                   cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    move = load_move(tmp_path / "move.json")
    report = motion_report(move.frames, move.names, spec, move.fps)
    assert report["speed_violations"] == [] and report["limit_violation_count"] == 0
    assert len(move.frames) == len([ln for ln in src.read_text().splitlines() if ln.strip()])  # timing kept
    safety = [ln for ln in done.stderr.splitlines() if ln.startswith("safety: ")]
    assert len(safety) == 1 and "above the speed limit" in safety[0] and "slowed" in safety[0]
    # the model knows only the synthetic therapist: one warning line says so
    warned = [ln for ln in done.stderr.splitlines() if "outside the model's training data" in ln]
    assert len(warned) == 1 and "embedded synthetic default" in warned[0] and "data=keraal" in warned[0]
    run = runs_named(tmp_path, "predict")[0]
    assert run.data.metrics["safety.speed_limited_steps"] > 0 and run.data.metrics["unfamiliar"] == 1.0
    assert run.data.metrics["safety.max_speed_ratio_out"] <= 1.0 < run.data.metrics["safety.max_speed_ratio_in"]


def test_strict_refuses_and_writes_nothing(model, tmp_path):
    src = keraal_ctk()
    done = run_cli("rehabgp-predict", f"model_path={model}", f"input={src}", "output=move.json", "safety=strict",
                   "tracking.enabled=false", "threads=1", cwd=tmp_path)
    assert done.returncode == 2 and "refused (safety=strict)" in done.stderr.splitlines()[-1]
    assert not (tmp_path / "move.json").exists() and not (tmp_path / "outputs").exists()


def test_a_stream_never_sends_a_frame_above_the_rated_speed(model, spec, tmp_path):
    import shutil
    import subprocess

    src = keraal_ctk()
    exe = shutil.which("rehabgp-predict")
    done = subprocess.run([exe, f"model_path={model}", "input=-", "threads=1", "tracking.enabled=false"],
                          input=src.read_text(), capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    records = [json.loads(ln) for ln in done.stdout.splitlines() if ln.strip()]
    motors = list(records[0]["angles"])
    angles = np.array([[r["angles"][m] for m in motors] for r in records])
    report = motion_report(angles, motors, spec, 30.0)
    assert report["speed_violations"] == [] and report["limit_violation_count"] == 0
    assert any(ln.startswith("safety: ") and "slowed" in ln for ln in done.stderr.splitlines())


def test_imitate_reports_its_safety_check(model, tmp_path):
    done = run_cli("rehabgp-imitate", f"model_path={model}", "exercise=CTK", "output=ideal.json", "threads=1",
                   "tracking.enabled=false", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert any(ln.startswith("safety: ") for ln in done.stderr.splitlines())
    assert (tmp_path / "ideal.json").is_file()


def violating(spec, kind: str) -> np.ndarray:
    """Angles of the Poppy upper body that break one limit: joint limits, speed, or none."""
    motors = spec.motor_names
    A = np.zeros((60, len(motors)))
    j = motors.index("r_shoulder_x")
    if kind == "limits":  # slowly (at half the rated speed) 10 degrees beyond the lower limit and back
        low, rated = spec.limits["r_shoulder_x"][0], spec.rated_speed["r_shoulder_x"]
        step = 0.5 * rated / 30.0
        down = np.arange(0.0, low - 10.0, -step)
        path = np.concatenate([down, np.full(10, low - 10.0), down[::-1]])
        A = np.zeros((len(path), len(motors)))
        A[:, j] = path
    elif kind == "speed":
        A[30:, j] = -40.0  # a 40-degree jump in one frame: 1200 deg/s
    return A


@pytest.mark.parametrize("kind, words", [
    ("limits", ["angle(s) beyond, in 1 run(s) on 1 motor(s) (worst r_shoulder_x", "speed: none above rated"]),
    ("speed", ["joint limits: none beyond", "speed: 1 run(s) above the rated speed on 1 motor(s) "
               "(worst r_shoulder_x 1200 deg/s, rated"]),
    ("none", ["joint limits: none beyond", "speed: none above rated (max", "rated"]),
])
def test_replay_summary_names_each_kind_of_violation_with_the_rated_figures(spec, tmp_path, kind, words):
    path = tmp_path / f"{kind}.json"
    save_move(violating(spec, kind), spec.motor_names, path, fps=30.0)
    done = run_cli("rehabgp-replay", f"input={path}", f"output_dir={tmp_path / 'out'}", "fps=5", "mp4=false",
                   "tracking.enabled=false", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    line = [ln for ln in done.stderr.splitlines() if "joint limits:" in ln][0]
    for word in words:
        assert word in line, line
    assert "self-collisions: " in line


def test_replay_says_when_the_gif_merged_identical_frames(spec, tmp_path):
    path = tmp_path / "still.json"
    save_move(np.zeros((61, len(spec.motor_names))), spec.motor_names, path, fps=30.0)  # two seconds, motionless
    done = run_cli("rehabgp-replay", f"input={path}", f"output_dir={tmp_path}", "fps=10", "mp4=false",
                   "collisions=false", "tracking.enabled=false", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    render = json.loads((tmp_path / "still_report.json").read_text())["render"]
    assert render["frames"] == 21 and render["gif_frames"] < 21
    assert render["gif_merged_frames"] == 21 - render["gif_frames"]
    assert f"GIF: {render['gif_frames']} frames of 21 rendered" in done.stderr
    assert "identical consecutive frames merged" in done.stderr


def test_replay_refuses_an_existing_output_at_once(spec, tmp_path):
    path = tmp_path / "m.json"
    save_move(violating(spec, "none"), spec.motor_names, path, fps=30.0)
    (tmp_path / "m.gif").write_bytes(b"GIF89a")
    done = run_cli("rehabgp-replay", f"input={path}", f"output_dir={tmp_path}", cwd=tmp_path)
    assert_one_line_error(done, "rehabgp-replay", str(tmp_path / "m.gif"), "overwrite=true")
