"""``rehabgp-assess`` end to end: one recording, a folder, a glob, bad input, the MLflow run."""
from __future__ import annotations

import csv
import json

import pytest
from cli_helpers import artifact_paths, assert_one_line_error, mlflow_client, run_cli, runs_named

from rehabgp.data.anvil import load_anvil
from rehabgp.data.kinect import save_kinect
from rehabgp.data.synthetic_assessment import error_repetitions

#: a model with three correct CTK demonstrations (calibration leaves one out) and one labelled error
JOB = ["model.max_iter=20", "data.stride=8", "data.n_train_reps=3", "data.n_error_reps=1", "data.exercises=[CTK]",
       "progress=false", "threads=1"]


@pytest.fixture(scope="module")
def setup(launch_dir):
    run_dir = launch_dir / "assess_train"
    proc = run_cli("rehabgp-train", *JOB, f"hydra.run.dir={run_dir}", cwd=launch_dir)
    assert proc.returncode == 0, proc.stderr
    recs = launch_dir / "assess_recs"
    recs.mkdir()
    save_kinect(error_repetitions("CTK", "correct", 1, seed=1)[0].human, recs / "good.txt")
    save_kinect(error_repetitions("CTK", "arms_not_raised", 1, seed=1)[0].human, recs / "bad.txt")
    return run_dir / "model.pt", recs


def test_one_recording(setup, launch_dir):
    model, recs = setup
    out = launch_dir / "bad_report.json"
    proc = run_cli("rehabgp-assess", f"model_path={model}", "exercise=CTK", f"input={recs / 'bad.txt'}",
                   f"output={out}", "threads=1", "assessment.strategy.candidates=[2,3,4]", cwd=launch_dir)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(out.read_text())
    assert report["label"] == "incorrect" and report["score"] > report["threshold"]
    assert report["body_part"] in ("left_arm", "right_arm") and report["segments"]
    assert set(report["frame_scores"]) == {"left_arm", "right_arm", "spine"}
    annotation = load_anvil(out.with_suffix(".anvil"))
    assert annotation.evaluation == "Incorrect" and annotation.spans("Global error") == \
        [(s["start_s"], s["end_s"]) for s in report["segments"]]
    assert out.with_suffix(".png").stat().st_size > 5000
    assert "bad.txt: incorrect" in proc.stdout
    run = runs_named(launch_dir, "assess")[-1]
    assert run.info.status == "FINISHED" and run.data.metrics["incorrect"] == 1.0
    assert run.data.metrics["threshold.left_arm"] == pytest.approx(report["part_thresholds"]["left_arm"])
    assert {"assessment/bad_report.json", "assessment/bad_report.anvil"} <= \
        artifact_paths(mlflow_client(launch_dir), run.info.run_id)
    again = run_cli("rehabgp-assess", f"model_path={model}", "exercise=CTK", f"input={recs / 'bad.txt'}",
                    f"output={out}", cwd=launch_dir)
    assert_one_line_error(again, "rehabgp-assess", "exists")


@pytest.mark.parametrize("pattern", ["folder", pytest.param("glob", marks=pytest.mark.slow)])
def test_several_recordings(setup, launch_dir, pattern):
    model, recs = setup
    out = launch_dir / f"assessed_{pattern}"
    source = recs if pattern == "folder" else recs / "*.txt"
    proc = run_cli("rehabgp-assess", f"model_path={model}", "exercise=CTK", f"input={source}", f"output={out}",
                   "threads=1", "assessment.strategy.candidates=[2,3,4]", cwd=launch_dir)
    assert proc.returncode == 0, proc.stderr
    names = sorted(p.name for p in out.iterdir())
    assert names == ["bad.anvil", "bad.json", "bad.png", "good.anvil", "good.json", "good.png", "report.html",
                     "summary.csv"]
    rows = {r["input"].split("/")[-1]: r for r in csv.DictReader(open(out / "summary.csv", encoding="utf-8"))}
    assert list(next(iter(rows.values()))) == ["input", "label", "score", "threshold", "body_part", "error",
                                               "start_s", "end_s", "threshold_left_arm", "threshold_right_arm",
                                               "threshold_spine"]
    assert float(rows["bad.txt"]["threshold_left_arm"]) == pytest.approx(json.loads((out / "bad.json").read_text())[
        "part_thresholds"]["left_arm"], rel=1e-5)
    # the error scores far above the correct repetition, and each is labelled as it is
    assert rows["bad.txt"]["label"] == "incorrect" and rows["good.txt"]["label"] == "correct"
    assert float(rows["bad.txt"]["score"]) > 5.0 * float(rows["good.txt"]["score"])
    for name, row in rows.items():
        report = json.loads((out / name.replace(".txt", ".json")).read_text())
        assert row["label"] == report["label"] == ("incorrect" if report["score"] > report["threshold"] else "correct")
    assert (out / "report.html").read_text().count("<section") == 2


def test_bad_input_writes_nothing(setup, launch_dir):
    model, recs = setup
    broken = launch_dir / "assess_broken"
    broken.mkdir()
    (broken / "a.txt").write_text((recs / "good.txt").read_text())
    (broken / "b.txt").write_text("not a skeleton\n")
    out = launch_dir / "assessed_broken"
    proc = run_cli("rehabgp-assess", f"model_path={model}", "exercise=CTK", f"input={broken}", f"output={out}",
                   cwd=launch_dir)
    assert_one_line_error(proc, "rehabgp-assess", "b.txt")
    assert not out.exists() and not list(launch_dir.glob(".assessed_broken*"))
    proc = run_cli("rehabgp-assess", f"model_path={model}", "exercise=XYZ", f"input={recs}", f"output={out}",
                   cwd=launch_dir)
    assert_one_line_error(proc, "rehabgp-assess", "XYZ")
    assert not out.exists()


def test_rerun_into_a_folder_beside_the_recordings(setup, launch_dir):
    """Reports written inside the input folder are not read back as inputs on the next run (overwrite=true), the
    folder has the permissions of any folder the user makes, and an output holding the recordings is refused
    before anything is removed."""
    import os
    import shutil
    import stat

    model, recs = setup
    folder = launch_dir / "assess_beside"
    shutil.copytree(recs, folder)
    out = folder / "assessed"
    args = [f"model_path={model}", "exercise=CTK", f"input={folder}", "threads=1",
            "assessment.strategy.candidates=[2,3,4]", "figures=false", "tracking.enabled=false"]
    for extra in ([], ["overwrite=true"]):
        proc = run_cli("rehabgp-assess", *args, f"output={out}", *extra, cwd=launch_dir)
        assert proc.returncode == 0, proc.stderr
        assert sorted(p.name for p in out.glob("*.json")) == ["bad.json", "good.json"]
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o777 & ~umask
    proc = run_cli("rehabgp-assess", *args, f"output={folder}", "overwrite=true", cwd=launch_dir)
    assert_one_line_error(proc, "rehabgp-assess", "holds recordings to assess")
    assert (folder / "good.txt").is_file() and (folder / "bad.txt").is_file()
