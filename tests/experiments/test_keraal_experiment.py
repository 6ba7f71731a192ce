"""The real-data experiment (experiments/keraal.py), shrunk: tiny models on the shared KERAAL sample."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from rehabgp_experiments.keraal import main

ROOT = Path(__file__).resolve().parents[2]
KERAAL = ROOT / ".." / "shared" / "data" / "keraal"
SHRUNK = ["data.stride=8", "model.max_iter=5", "gpr.max_iter=5", "gmr.n_components=2", "holdout_folds=2",
          "progress=false", "tracking.enabled=false", "threads=1"]


def test_prints_the_table_and_writes_results(tmp_path, run_main):
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    run_dir = tmp_path / "run"
    proc = run_main(main, "keraal.py", f"data.root={KERAAL}", f"hydra.run.dir={run_dir}", *SHRUNK)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout
    for label in ("shared GP-LVM + GMR", "retargeting baseline", "direct GP regression"):
        assert label in out
    assert "CTK RMSE" in out and "RTK nRMSE" in out and "mean RMSE" in out
    assert "held-out frames (2-fold" in out
    results = json.loads((run_dir / "keraal_results.json").read_text(encoding="utf-8"))
    assert results["exercises"] == ["CTK", "ELK", "RTK"]
    for method in ("gplvm_gmr", "retargeting", "gpr"):
        entry = results["keraal"][method]
        assert set(entry) == {"CTK", "ELK", "RTK", "mean"}
        assert all(0 <= v["rmse_deg"] < 180 and v["nrmse"] > 0 for v in entry.values())
    rows = {"gplvm_framewise", "gplvm_refined", "gpr", "retargeting"}
    assert set(results["keraal_holdout"]["results"]) == rows
    # the frame-wise GP-LVM with each frame's latent point refined on the human GP, beside the back
    # constraint's, held out and in-sample
    assert out.count("shared GP-LVM (latent refined on the human GP)") == 3
    for table in (results["keraal"], results["keraal_holdout"]["results"]):
        assert set(table["gplvm_refined"]) == {"CTK", "ELK", "RTK", "mean"}
        assert all(0 <= v["rmse_deg"] < 180 for v in table["gplvm_refined"].values())
    # the same errors over the frames whose arms keep their bone lengths: a share of the frames, and
    # the retargeting there is its error on those frames alone
    assert "the frames whose arms are tracked" in out
    tracked = results["keraal_holdout"]["tracked"]
    assert set(tracked["results"]) == rows
    assert all(0.0 < f <= 1.0 for f in tracked["fraction"].values()) and min(tracked["fraction"].values()) < 1.0
    assert set(tracked["results"]["gpr"]) == {"CTK", "ELK", "RTK", "mean"}
    # the retargeting needs no training: its error is the same in both tables
    assert results["keraal_holdout"]["results"]["retargeting"]["mean"]["rmse_deg"] == \
        pytest.approx(results["keraal"]["retargeting"]["mean"]["rmse_deg"])
    assert results["keraal_details"]["ELK"]["alignment"][0]["mirrored"]
    # a second run into the same folder refuses to overwrite the results
    proc = run_main(main, "keraal.py", f"data.root={KERAAL}", f"hydra.run.dir={run_dir}", *SHRUNK)
    assert proc.returncode == 2 and "overwrite=true" in proc.stderr and "Traceback" not in proc.stderr


def test_whole_recordings_held_out_where_an_exercise_has_several(tmp_path, run_main):
    """holdout_protocol=recordings: on the synthetic default (three recordings an exercise) each is mapped
    by models trained on the others; on the sample (one each) it is refused before any work."""
    run_dir = tmp_path / "run"
    proc = run_main(main, "keraal.py", "data=synthetic", "~data.labels", "holdout_protocol=recordings",
                    "data.exercises=[CTK,ELK]", f"hydra.run.dir={run_dir}", *SHRUNK)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "held-out frames (2-fold, whole recordings" in proc.stdout
    held = json.loads((run_dir / "keraal_results.json").read_text(encoding="utf-8"))["keraal_holdout"]
    assert held["protocol"] == "recordings" and held["exercises"] == ["CTK", "ELK"]
    assert all(0 < held["results"][m]["mean"]["rmse_deg"] < 180 for m in ("gplvm_framewise", "gpr"))
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    proc = run_main(main, "keraal.py", f"data.root={KERAAL}", "holdout_protocol=recordings",
                    f"hydra.run.dir={tmp_path / 'sample'}", *SHRUNK)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "RMSE" not in proc.stdout  # no table
    assert "needs two correct therapist recordings of an exercise; the data have 1 of CTK" in proc.stderr
    assert not (tmp_path / "sample").exists()


def test_a_reference_model_gets_its_row(tmp_path, run_main, train_demo):
    """reference_model=: a model trained on the embedded default maps each sample recording (out of sample)."""
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    _, trained, _ = train_demo(["model.max_iter=5", "data.stride=8", "data.n_train_reps=1", "progress=false",
                                "tracking.enabled=false", "threads=1"], tmp_path)
    model = tmp_path / "default.pt"
    trained.save(model)
    run_dir = tmp_path / "run"
    proc = run_main(main, "keraal.py", f"data.root={KERAAL}", f"reference_model={model}", "holdout_folds=0",
                    f"hydra.run.dir={run_dir}", *SHRUNK[:-4], "progress=false", "tracking.enabled=false", "threads=1")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "reference_model= (frame-wise)" in proc.stdout
    rows = json.loads((run_dir / "keraal_results.json").read_text(encoding="utf-8"))["keraal"]
    assert set(rows["reference_model"]) == {"CTK", "ELK", "RTK", "mean"}
    # a model of other subjects is not the model trained on these recordings
    assert rows["reference_model"]["mean"]["rmse_deg"] > rows["gplvm_framewise"]["mean"]["rmse_deg"]
    proc = run_main(main, "keraal.py", f"data.root={KERAAL}", f"reference_model={tmp_path / 'none.pt'}",
                    f"hydra.run.dir={tmp_path / 'run2'}", *SHRUNK)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and "no such model file (reference_model=)" in lines[0]


def test_without_a_root_says_so(tmp_path, run_main):
    proc = run_main(main, "keraal.py", f"hydra.run.dir={tmp_path}", *SHRUNK)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert "data.root=PATH is required" in lines[0]


def test_results_table_layout():
    from rehabgp_experiments.keraal import format_results

    results = {"gplvm_gmr": {"CTK": {"rmse_deg": 1.0, "nrmse": 0.1}, "mean": {"rmse_deg": 1.0, "nrmse": 0.1}},
               "gpr": {}}
    table = format_results(results, ["CTK"], "title")
    assert "shared GP-LVM + GMR" in table and "direct GP regression" not in table
    header = [line for line in table.splitlines() if line.startswith("method")][0].split()
    assert header == ["method", "CTK", "RMSE", "mean", "RMSE", "CTK", "nRMSE", "mean", "nRMSE"]
