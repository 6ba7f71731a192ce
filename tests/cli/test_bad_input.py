"""The commands on bad input: one line on stderr naming the file and the line or key, nothing lost.

The canonical cases run the installed commands in a subprocess (exit status, stderr, no
traceback); the variants of one bad Kinect file run the same entry point in-process
(``main()`` with ``sys.argv`` set, the exit status from ``SystemExit``, stderr captured at
the file-descriptor level) to keep the file fast. MLflow tracking is off and the model tiny.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rehabgp.data import Recording, load_move, save_kinect
from rehabgp.spaces.kinect import KINECT_V2_JOINTS

ROOT = Path(__file__).resolve().parents[2]
KERAAL = ROOT / ".." / "shared" / "data" / "keraal"
QUIET = ["tracking.enabled=false", "threads=1"]


def _command(name: str) -> list[str]:
    script = Path(sys.executable).parent / name
    if script.exists():
        return [str(script)]
    found = shutil.which(name)
    if found:
        return [found]
    module = {"rehabgp-train": "train", "rehabgp-predict": "predict"}[name]
    return [sys.executable, "-c", f"from rehabgp.cli.{module} import main; main()"]


def run(name: str, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, HYDRA_FULL_ERROR="0")
    return subprocess.run(_command(name) + list(args), cwd=cwd, capture_output=True, text=True, timeout=300, env=env)


def _error_line(proc: subprocess.CompletedProcess) -> str:
    """The one line on stderr of a failed command."""
    assert proc.returncode != 0, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    return lines[0]


def _no_leftovers(*folders: Path) -> None:
    for folder in folders:
        if folder.exists():
            assert not [p for p in folder.rglob("*") if p.name.endswith(".tmp")], list(folder.rglob("*"))


def _skeleton(n: int = 40, seed: int = 0) -> Recording:
    rng = np.random.default_rng(seed)
    base = rng.uniform(-0.5, 0.5, size=(1, len(KINECT_V2_JOINTS), 3)) + np.array([0.0, 0.0, 2.0])
    t = np.arange(n)[:, None, None] / 30.0
    pos = base + 0.05 * np.sin(2 * np.pi * 0.5 * t + rng.uniform(0, 6, size=(1, len(KINECT_V2_JOINTS), 3)))
    return Recording(pos, 30.0, KINECT_V2_JOINTS)


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("cli")


@pytest.fixture(scope="module")
def good_kinect(work) -> Path:
    path = work / "good-kinect.txt"
    save_kinect(_skeleton(), path)
    return path


@pytest.fixture(scope="module")
def model(work) -> Path:
    """A tiny model trained in-process on the synthetic data (Kinect v2 -> Poppy)."""
    from hydra import compose, initialize_config_module

    from rehabgp.workflow import train

    overrides = ["data.n_train_reps=1", "data.n_error_reps=0", "data.n_test_reps=0", "data.n_patient_reps=0",
                 "data.exercises=[CTK]", "data.stride=8", "model.max_iter=3", "progress=false", "threads=1"]
    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    trained, _, _ = train(cfg)
    path = work / "model.pt"
    trained.save(path)
    return path


def _bad_files() -> dict[str, tuple[str, str]]:
    good = _skeleton(12)
    lines = []
    for t in range(good.n_frames):
        lines.append(" ".join("%.4f" % v for v in np.concatenate([good.frames[t], np.zeros((25, 4))], 1).ravel()))
    wide = "\n".join(lines) + "\n"
    rows = wide.splitlines()
    return {
        "columns": ("\n".join(rows[:3] + [" ".join(rows[3].split()[:174])] + rows[4:]) + "\n", "line 4"),
        "token": ("\n".join(rows[:5] + [rows[5].replace(rows[5].split()[9], "1.2.3", 1)] + rows[6:]) + "\n",
                  "line 6"),
        "truncated": ("\n".join(rows[:-1] + [" ".join(rows[-1].split()[:100])]), f"line {len(rows)}"),
        "empty": ("", "empty file"),
    }


@pytest.mark.parametrize("case", ["columns", "token", "truncated", "empty"])
def test_predict_on_a_bad_kinect_file(case, model, work, run_main):
    from rehabgp.cli.predict import main

    text, where = _bad_files()[case]
    folder = work / f"bad-{case}"
    folder.mkdir()
    bad = folder / f"G3-Kinect-CTK-P1T1-Unknown-C-{case}.txt"
    bad.write_text(text, encoding="utf-8")
    out = folder / "out" / "move.json"
    args = [f"model_path={model}", f"input={bad}", f"output={out}", f"hydra.run.dir={folder / 'run'}", *QUIET]
    if case == "columns":   # the canonical case: the installed command in its own process
        proc = run("rehabgp-predict", *args, cwd=folder)
    else:
        proc = run_main(main, "rehabgp-predict", *args)
    line = _error_line(proc)
    assert line.startswith("rehabgp-predict: error: ")
    assert str(bad) in line and where in line, line
    assert not out.exists()
    _no_leftovers(folder)


def test_predict_on_json_of_another_schema(model, work, run_main):
    from rehabgp.cli.predict import main

    folder = work / "schema"
    folder.mkdir()
    bad = folder / "frame_000000_keypoints.json"   # OpenPose's own per-frame output, not KERAAL's
    bad.write_text(json.dumps({"version": 1.3, "people": [{"pose_keypoints_2d": [0.0] * 54}]}), encoding="utf-8")
    out = folder / "move.json"
    proc = run_main(main, "rehabgp-predict", f"model_path={model}", f"input={bad}", f"output={out}",
                    f"hydra.run.dir={folder / 'run'}", *QUIET)
    line = _error_line(proc)
    assert str(bad) in line and "'version'" in line and "expected" in line, line
    assert not out.exists()
    _no_leftovers(folder)


def test_debug_shows_the_traceback(model, work, run_main):
    from rehabgp.cli.predict import main

    folder = work / "debug"
    folder.mkdir()
    bad = folder / "empty-kinect.txt"
    bad.write_text("", encoding="utf-8")
    proc = run_main(main, "rehabgp-predict", "--debug", f"model_path={model}", f"input={bad}",
                    f"output={folder / 'o.json'}", f"hydra.run.dir={folder / 'run'}", *QUIET)
    assert proc.returncode != 0
    assert "Traceback" in proc.stderr and "DataError" in proc.stderr and str(bad) in proc.stderr


def test_manifest_naming_a_missing_file(work, good_kinect):
    folder = work / "manifest"
    folder.mkdir()
    manifest = folder / "train.csv"
    manifest.write_text("sequence,exercise,role,label,human,robot\n"
                        f"a,CTK,therapist,correct,{good_kinect},\n"
                        "b,CTK,therapist,correct,kinect/missing.txt,\n", encoding="utf-8")
    run_dir = folder / "run"
    proc = run("rehabgp-train", "data=manifest", f"data.manifest={manifest}", f"hydra.run.dir={run_dir}",
               "progress=false", *QUIET, cwd=folder)
    line = _error_line(proc)
    assert line.startswith("rehabgp-train: error: ")
    assert f"{manifest}:line 3" in line and "kinect/missing.txt" in line, line
    assert not (run_dir / "model.pt").exists()
    _no_leftovers(folder)
    # with tracking on, the data are read before the run opens: no FAILED run, no store created for it
    proc = run("rehabgp-train", "data=manifest", f"data.manifest={manifest}", f"hydra.run.dir={run_dir}",
               "progress=false", "threads=1", cwd=folder)
    assert "kinect/missing.txt" in _error_line(proc)
    assert not (folder / "mlflow.db").exists() and not (folder / "mlartifacts").exists()


def test_existing_output_is_kept_unless_overwrite(model, work, good_kinect, run_main):
    from rehabgp.cli.predict import main

    folder = work / "overwrite"
    folder.mkdir()
    out = folder / "move.json"
    out.write_text("keep me", encoding="utf-8")
    args = [f"model_path={model}", f"input={good_kinect}", f"output={out}", f"hydra.run.dir={folder / 'run'}", *QUIET]
    proc = run_main(main, "rehabgp-predict", *args)
    line = _error_line(proc)
    assert str(out) in line and "overwrite=true" in line
    assert out.read_text(encoding="utf-8") == "keep me"
    proc = run_main(main, "rehabgp-predict", *args, "overwrite=true")
    assert proc.returncode == 0, proc.stderr
    move = load_move(out)
    assert move.n_frames == 40 and len(move.names) == 13
    _no_leftovers(folder)


@pytest.mark.parametrize("where", ["under_a_file", "a_folder"])
def test_an_output_that_cannot_be_a_file_is_refused_first(where, model, work, good_kinect, run_main):
    """An output under a file, or an existing folder, is refused in one line before the model loads (it was a
    traceback once the frames were mapped), even with overwrite=true."""
    from rehabgp.cli.predict import main

    folder = work / f"unwritable-{where}"
    folder.mkdir()
    (folder / "notes.txt").write_text("keep me", encoding="utf-8")
    out = folder / "notes.txt" / "move.json" if where == "under_a_file" else folder / "victim"
    if where == "a_folder":
        out.mkdir()
    args = [f"model_path={model}", f"input={good_kinect}", f"output={out}", f"hydra.run.dir={folder / 'run'}",
            "overwrite=true", *QUIET]
    line = _error_line(run_main(main, "rehabgp-predict", *args))
    assert str(out) in line
    assert ("is a file, not a folder" if where == "under_a_file" else "output is a folder") in line
    assert (folder / "notes.txt").read_text(encoding="utf-8") == "keep me"


def test_train_on_a_real_manifest_then_predict(tmp_path, monkeypatch, run_main):
    from rehabgp.cli.predict import main as predict
    from rehabgp.cli.train import main as train

    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    kinect = KERAAL / "group3" / "kinect"
    exo = KERAAL / "poppyMovements" / "exo"
    rows = [("ctk", "CTK", "cacheTeteKine"), ("elk", "ELK", "etirementLaterauxKine"),
            ("rtk", "RTK", "rotationTroncKine")]
    lines = ["sequence,exercise,role,label,human,robot"]
    for name, ex, program in rows:
        human = os.path.relpath(kinect / f"G3-Kinect-{ex}-P1T1-Unknown-C-0.txt", tmp_path)
        robot = os.path.relpath(exo / f"{program}.json", tmp_path)
        lines.append(f"{name},{ex},therapist,correct,{human},{robot}")
    manifest = tmp_path / "keraal.csv"
    manifest.write_text("\n".join(lines) + "\n", encoding="utf-8")
    run_dir = tmp_path / "train"
    monkeypatch.chdir(tmp_path)   # the manifest's relative path is read from the launch directory
    proc = run_main(train, "rehabgp-train", "data=manifest", "data.manifest=keraal.csv", "data.alignment=dtw",
                    "data.mirror=auto", "data.stride=8", "model.max_iter=10", "progress=false",
                    f"hydra.run.dir={run_dir}", *QUIET)
    assert proc.returncode == 0, proc.stderr[-3000:]
    model = run_dir / "model.pt"
    assert model.is_file()
    out = tmp_path / "ctk-move.json"
    proc = run_main(predict, "rehabgp-predict", f"model_path={model}",
                    f"input={kinect / 'G3-Kinect-CTK-P1T1-Unknown-C-0.txt'}", f"output={out.name}",
                    f"hydra.run.dir={tmp_path / 'predict'}", *QUIET)
    assert proc.returncode == 0, proc.stderr[-3000:]
    move = load_move(out)
    assert move.n_frames == 197 and move.fps == 30.0
    assert "l_shoulder_x" in move.names and np.all(np.isfinite(move.frames))
    _no_leftovers(tmp_path)
