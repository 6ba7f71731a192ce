"""``rehabgp-imitate demos=...``: the ideal motion learned from new, human-only demonstrations, end to end."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_helpers import (SMALL_JOB, artifact_paths, assert_one_line_error, finish, mlflow_client, run_cli, runs_named,
                         start_cli)

from rehabgp.data.datasets import SyntheticSource, select
from rehabgp.data.kinect import save_kinect
from rehabgp.data.move import load_move, save_move

KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal"
FIGURES = {"latent_left_arm.png", "latent_right_arm.png", "latent_spine.png", "robot_CTK.png"}


def imitate_args(launch: Path, model: Path, demos: str, output: str, run: str, *extra: str) -> list[str]:
    return [f"model_path={model}", "exercise=CTK", f"demos={demos}", f"output={output}", "threads=1",
            "progress=false", f"hydra.run.dir={launch / run}", *extra]


@pytest.fixture(scope="module")
def demos_dir(launch_dir) -> Path:
    """New therapists' CTK repetitions (another seed than the training data), as Kinect text files."""
    folder = launch_dir / "new_demos"
    folder.mkdir()
    source = SyntheticSource(seed=7, n_train_reps=2, n_error_reps=0, exercises=["CTK"])
    seqs = select(source.sequences(), role="therapist", label="correct", exercise="CTK")
    for k, seq in enumerate(seqs):
        save_kinect(seq.human, folder / f"therapist_{k}.txt")
    return folder


@pytest.fixture(scope="module")
def model(launch_dir) -> Path:
    proc = run_cli("rehabgp-train", *SMALL_JOB, f"hydra.run.dir={launch_dir / 'imitate_train'}", cwd=launch_dir)
    assert proc.returncode == 0, proc.stderr
    return launch_dir / "imitate_train" / "model.pt"


@pytest.fixture(scope="module")
def imitated(launch_dir, model, demos_dir):
    """From the folder (tracked), from a glob and from the training data (without demos=), side by side."""
    procs = {
        "folder": start_cli("rehabgp-imitate", *imitate_args(launch_dir, model, "new_demos", "ideal_folder.json",
                                                             "imitate_folder"), cwd=launch_dir),
        "glob": start_cli("rehabgp-imitate", *imitate_args(launch_dir, model, str(demos_dir / "*_0.txt"),
                                                           "ideal_glob.json", "imitate_glob", "tracking.enabled=false"),
                          cwd=launch_dir),
        "training": start_cli("rehabgp-imitate", f"model_path={model}", "exercise=CTK", "output=ideal_training.json",
                              "threads=1", "progress=false", f"hydra.run.dir={launch_dir / 'imitate_training'}",
                              "tracking.enabled=false", cwd=launch_dir),
    }
    done = {k: finish(p) for k, p in procs.items()}
    for k, proc in done.items():
        assert proc.returncode == 0, (k, proc.stderr)
    return done


@pytest.mark.slow
def test_imitate_from_a_folder_writes_the_move_and_its_figures(launch_dir, imitated, demos_dir):
    move = load_move(launch_dir / "ideal_folder.json")
    demo_frames = [len(f.read_text().splitlines()) for f in sorted(demos_dir.iterdir())]
    assert len(demo_frames) >= 2
    assert move.n_frames == int(round(np.median(demo_frames) - 1)) + 1     # their median length at 30 Hz
    assert move.frames.shape[1] == 13 and np.all(np.isfinite(move.frames))
    for name in FIGURES:
        path = launch_dir / "imitate_folder" / name
        assert path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


@pytest.mark.slow
def test_new_demonstrations_give_the_exercise_motion(launch_dir, imitated):
    """New therapists doing the trained exercise: the motion is close to the one learned from the training data."""
    new = load_move(launch_dir / "ideal_folder.json").frames
    old = load_move(launch_dir / "ideal_training.json").frames
    n = min(len(new), len(old))
    t = np.linspace(0, 1, n)
    resample = lambda a: np.stack([np.interp(t, np.linspace(0, 1, len(a)), a[:, j])  # noqa: E731
                                   for j in range(a.shape[1])], axis=1)
    rmse = float(np.sqrt(np.mean((resample(new) - resample(old)) ** 2)))
    spread = float(np.ptp(old, axis=0).max())
    assert spread > 40 and rmse < 0.1 * spread, (rmse, spread)
    glob = load_move(launch_dir / "ideal_glob.json").frames
    assert glob.shape[1] == new.shape[1]


@pytest.mark.slow
def test_imitate_run_is_tracked_with_its_figures(launch_dir, imitated, demos_dir):
    runs = runs_named(launch_dir, "imitate")
    assert len(runs) == 1
    run = runs[0]
    assert run.data.params["demos"] == "new_demos"
    assert run.data.metrics["demonstrations"] == float(len(list(demos_dir.iterdir())))
    arts = artifact_paths(mlflow_client(launch_dir), run.info.run_id)
    assert {f"figures/{name}" for name in FIGURES} <= arts, arts


def test_python_api_takes_recordings(model, demos_dir):
    from rehabgp.data.loaders import load_recordings
    from rehabgp.motion import ideal_robot_motion
    from rehabgp.workflow import load_trained

    trained = load_trained(model)
    recordings = load_recordings(demos_dir)
    assert len(recordings) == len(list(demos_dir.iterdir()))
    kw = dict(exercise="CTK", n_components="bic", variance_samples=0)
    a = ideal_robot_motion(trained.model, recordings, space=trained.human_space, **kw)
    b = ideal_robot_motion(trained.model, [trained.human_space.encode(r) for r in recordings], **kw)
    np.testing.assert_allclose(a.robot_mean, b.robot_mean)


def test_demos_that_do_not_exist_are_one_line(launch_dir, model):
    proc = run_cli("rehabgp-imitate", *imitate_args(launch_dir, model, "nowhere/", "never.json", "bad_demos"),
                   cwd=launch_dir)
    assert_one_line_error(proc, "rehabgp-imitate", "nowhere", "no such file or folder")
    assert not (launch_dir / "never.json").exists()


def test_a_robot_motion_is_no_demonstration(launch_dir, model):
    save_move(np.zeros((5, 2)), ["abs_y", "abs_x"], launch_dir / "robot_move.json", fps=30.0)
    proc = run_cli("rehabgp-imitate", *imitate_args(launch_dir, model, "robot_move.json", "never2.json",
                                                    "robot_demos"), cwd=launch_dir)
    assert_one_line_error(proc, "rehabgp-imitate", "robot_move.json", "expected a human skeleton recording")
    assert not (launch_dir / "never2.json").exists()


def _left_out_then_refused(launch_dir: Path, model: Path, folder: str, note: str, only: str, *refusal: str) -> None:
    """CTK imitated from ``folder`` with ``note`` said of the recordings left out, one demonstration kept; from the
    glob ``only`` (nothing left), refused in one line naming ``refusal``, no output written."""
    proc = run_cli("rehabgp-imitate", *imitate_args(launch_dir, model, folder, f"ideal_{folder}.json",
                                                    f"imitate_{folder}", "tracking.enabled=false"), cwd=launch_dir)
    assert proc.returncode == 0, proc.stderr
    assert note in proc.stderr
    assert "ideal CTK motion from 1 demonstration:" in proc.stdout
    refused = run_cli("rehabgp-imitate", *imitate_args(launch_dir, model, only, f"never_{folder}.json",
                                                       f"imitate_only_{folder}"), cwd=launch_dir)
    assert_one_line_error(refused, "rehabgp-imitate", *refusal)
    assert not (launch_dir / f"never_{folder}.json").exists()


@pytest.mark.slow
def test_a_keraal_folder_gives_only_the_exercises_recordings(launch_dir, model):
    """A folder laid out as KERAAL's (every exercise side by side): the other exercises' files are left out, said so."""
    folder = launch_dir / "keraal_like"
    folder.mkdir()
    source = SyntheticSource(seed=9, n_train_reps=1, n_error_reps=0, exercises=["CTK", "ELK"])
    for ex in ("CTK", "ELK"):
        seq = select(source.sequences(), role="therapist", label="correct", exercise=ex)[0]
        save_kinect(seq.human, folder / f"G9-Kinect-{ex}-P1T1-Unknown-C-0.txt")
    _left_out_then_refused(launch_dir, model, "keraal_like", "1 recording of other exercises left out (ELK by their "
                           "names)", "keraal_like/*ELK*", "no recording of CTK", "ELK")
    # ELK itself: the model (trained on CTK alone) says it was not trained on it, and imitates
    args = imitate_args(launch_dir, model, "keraal_like/*ELK*", "ideal_elk.json", "imitate_unseen",
                        "tracking.enabled=false")
    unseen = run_cli("rehabgp-imitate", *[a.replace("exercise=CTK", "exercise=ELK") for a in args], cwd=launch_dir)
    assert unseen.returncode == 0, unseen.stderr
    assert "was not trained on ELK (it knows CTK)" in unseen.stderr


def test_recordings_named_incorrect_are_no_demonstrations(launch_dir, model):
    """A folder of a KERAAL download or of rehabgp-samples holds error recordings beside the correct ones: those
    the names say are incorrect are left out, said so (they were averaged into the ideal)."""
    folder = launch_dir / "with_errors"
    folder.mkdir()
    source = SyntheticSource(seed=9, n_train_reps=1, n_error_reps=1, exercises=["CTK"])
    correct = select(source.sequences(), role="therapist", label="correct", exercise="CTK")[0]
    wrong = select(source.sequences(), label="arms_not_raised", exercise="CTK")[0]
    save_kinect(correct.human, folder / "G9-Kinect-CTK-P1T1-Unknown-C-0.txt")
    save_kinect(wrong.human, folder / "G9-Kinect-CTK-P1T1-Unknown-E1B1-0.txt")
    save_kinect(wrong.human, folder / "patient_CTK_arms_not_raised_0.txt")
    _left_out_then_refused(launch_dir, model, "with_errors", "2 recordings whose name says an error left out (E1B1, "
                           "arms_not_raised)", "with_errors/*E1B1*", "every recording's name says it is incorrect "
                           "(E1B1)")


@pytest.mark.slow
def test_imitate_from_a_real_kinect_recording(launch_dir):
    """A model trained on the KERAAL sample imitates the sample's Kinect CTK recording given as demos=."""
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    proc = run_cli("rehabgp-train", "data=keraal", f"data.root={KERAAL.resolve()}", "data.stride=4",
                   "model.max_iter=30", "progress=false", "threads=1", "tracking.enabled=false",
                   f"hydra.run.dir={launch_dir / 'keraal_train'}", cwd=launch_dir)
    assert proc.returncode == 0, proc.stderr
    recording = KERAAL.resolve() / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt"
    proc = run_cli("rehabgp-imitate", *imitate_args(launch_dir, launch_dir / "keraal_train" / "model.pt",
                                                    str(recording), "ideal_keraal.json", "keraal_imitate",
                                                    "tracking.enabled=false"), cwd=launch_dir)
    assert proc.returncode == 0, proc.stderr
    move = load_move(launch_dir / "ideal_keraal.json")
    assert move.n_frames == 197                        # the recording's 6.5 s at 30 Hz
    # the robot raises its arms to its head as the program does: shoulder_y well forwards at the middle
    mid = move.frames[len(move.frames) // 3: 2 * len(move.frames) // 3]
    assert mid[:, move.names.index("l_shoulder_y")].min() < -60
    for name in FIGURES:
        assert (launch_dir / "keraal_imitate" / name).is_file(), name
