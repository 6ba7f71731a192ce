"""The assessment experiment (Table 3 and the adapted patient's check) on a shrunk synthetic set."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_module

from rehabgp.workflow import train

SHRUNK = ["model.max_iter=25", "data.stride=6", "data.n_train_reps=3", "data.n_error_reps=1", "data.exercises=[CTK]",
          "progress=false", "tracking.enabled=false", "threads=1", "assessment.strategy.candidates=[2,3,4]",
          "+assessment_eval.n_correct=3", "+assessment_eval.severities=[0.6,1.0]",
          "+assessment_eval.patient={exercise: CTK, adapted: arms_not_raised, other: trunk_bent, n_reps: 2}",
          "adaptation.max_iter=30"]


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory, train_demo):
    from rehabgp_experiments.assessment import evaluate

    out = tmp_path_factory.mktemp("assessment_experiment")
    cfg, trained, source = train_demo(SHRUNK, out)
    return evaluate(cfg, trained, source, logger=None, out_dir=out)


def test_table_three_with_its_baselines(evaluated):
    results, table = evaluated
    tables = results["assessment"]["tables"]
    assert list(tables) == ["rehabgp_ideal_pose", "data_gmm", "dtw_mean"]
    for method, per_exercise in tables.items():
        m = per_exercise["CTK"]
        assert 0.0 <= m["auc"] <= 1.0 and 0.0 <= m["balanced_accuracy"] <= 1.0
        assert 0.0 <= m["body_part_accuracy"] <= 1.0 and 0.0 <= m["temporal_iou"] <= 1.0
        assert m["threshold"] > 0
    ours = tables["rehabgp_ideal_pose"]["CTK"]
    assert ours["auc"] > 0.7 and ours["detection_rate"] > 0.5
    assert "Table 3" in table and "data_gmm" in table and "temporal IoU" in table
    assert results["assessment"]["details"]["CTK"]["error_kinds"] == ["arms_not_raised"]


def test_the_part_thresholds_are_reported_in_raw_units(evaluated):
    """The calibrated threshold is 1; each part's raw threshold (the assessor's scale) is reported beside it."""
    m = evaluated[0]["assessment"]["tables"]["rehabgp_ideal_pose"]["CTK"]
    raw = {k: v for k, v in m.items() if k.startswith("threshold.")}
    assert set(raw) == {"threshold.left_arm", "threshold.right_arm", "threshold.spine"}
    assert m["threshold"] == 1.0 and all(v > 0 for v in raw.values()) and len(set(raw.values())) == 3


@pytest.mark.slow
def test_the_demo_logs_table_three_to_mlflow(tmp_path, monkeypatch, run_main):
    """rehabgp-demo, shrunk, with the assessment experiment: Table 3 printed and its metrics in the real store."""
    from mlflow.tracking import MlflowClient

    from rehabgp.cli.demo import main

    monkeypatch.chdir(tmp_path)  # the store is <launch dir>/mlflow.db
    shrunk = [o for o in SHRUNK if o != "tracking.enabled=false"]
    proc = run_main(main, "rehabgp-demo", *shrunk, "experiments=[assessment]", f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Table 3" in proc.stdout
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    experiment = client.get_experiment_by_name("rehabgp")
    runs = [r for r in client.search_runs([experiment.experiment_id]) if r.info.run_name == "demo"]
    assert len(runs) == 1 and runs[0].info.status == "FINISHED"
    metrics = runs[0].data.metrics
    for method in ("rehabgp_ideal_pose", "data_gmm", "dtw_mean"):
        for key in ("auc", "balanced_accuracy", "body_part_accuracy", "temporal_iou", "threshold.left_arm"):
            value = metrics[f"assessment.{method}.CTK.{key}"]
            assert np.isfinite(value) and value >= 0.0
    assert 0.0 <= metrics["assessment.rehabgp_ideal_pose.CTK.auc"] <= 1.0
    assert metrics["assessment.patient.arms_not_raised.before"] == 1.0
    results = json.loads(next((tmp_path / "run").rglob("results.json")).read_text(encoding="utf-8"))
    assert results["assessment"]["tables"]["rehabgp_ideal_pose"]["CTK"]["auc"] == \
        pytest.approx(metrics["assessment.rehabgp_ideal_pose.CTK.auc"])


def test_the_adapted_patient_check(evaluated):
    results, table = evaluated
    patient = results["assessment"]["patient"]
    assert patient["exercise"] == "CTK" and patient["adapted"] == "arms_not_raised"
    for key in ("correct", "arms_not_raised", "trunk_bent"):
        for when in ("before", "after"):
            assert 0.0 <= patient[f"{key}.{when}"] <= 1.0
    assert patient["arms_not_raised.before"] == 1.0  # the limitation is an error until the model adapts to it
    assert "adapted patient (CTK)" in table
    assert np.isfinite(patient["trunk_bent.after"])


def _evaluated_on(root: Path, out: Path, *overrides: str) -> tuple[dict, str]:
    """The experiment on a KERAAL folder's Vicon recordings, trained on its correct ones (shrunk)."""
    from rehabgp_experiments.assessment import evaluate

    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("demo", overrides=[
            "data=keraal", f"data.root={root}", "data.modality=vicon", "sensor=vicon", "data.alignment=resample",
            "data.labels=[correct]", "data.stride=6", "progress=false", "tracking.enabled=false", "threads=1",
            f"paths.output_dir={out}", f"paths.launch_dir={out}", *overrides])
    trained, _, source = train(cfg)
    return evaluate(cfg, trained, source)


def test_the_keraal_sample(tmp_path, keraal_root):
    """Vicon: trained on the correct recordings, the CTK error recordings (held out) are flagged."""
    results, table = _evaluated_on(keraal_root, tmp_path, "model.max_iter=40")
    reports = results["assessment"]["recordings"]
    errors = {n: r for n, r in reports.items() if r["truth"] != "correct"}
    assert {n.split("-")[-2] for n in errors} == {"E1B1", "E2B1", "E3B1"}
    assert all(not r["in_training"] and r["label"] == "incorrect" for r in errors.values())
    annotations = {n.split("/")[-1]: a for n, a in results["assessment"]["annotations"].items()}  # keyed by path
    assert annotations["G1A-CTK-R1-Brest-022.anvil"]["error"] == "Error1"
    assert "G3-Vicon-CTK-P1T2-Unknown-E2B1-0.txt" in table


def test_in_sample_recordings_are_matched_by_file_not_by_name(tmp_path, monkeypatch):
    """Two groups may hold recordings of one name: only the file training read is in-sample."""
    from rehabgp_experiments.assessment_recorded import _same_file

    for group in ("group1A", "group2A"):
        (tmp_path / group).mkdir()
        (tmp_path / group / "G-CTK-rec.txt").write_text(group)
    monkeypatch.chdir(tmp_path)
    read = {_same_file(tmp_path / "group1A" / "G-CTK-rec.txt")}
    assert _same_file("group1A/../group1A/G-CTK-rec.txt") in read  # another spelling of the same file
    assert _same_file(tmp_path / "group2A" / "G-CTK-rec.txt") not in read
    (tmp_path / "link.txt").symlink_to(tmp_path / "group1A" / "G-CTK-rec.txt")
    assert _same_file(tmp_path / "link.txt") in read


def test_recordings_are_scored_against_the_doctors_annotations(tmp_path, keraal_root):
    """A folder laid out as the full dataset (groups 1A and 2A with their annotators' files): the doctors' label
    of a group 1A recording is its truth, and the recordings training did not read are scored against it."""
    import shutil

    root = tmp_path / "keraal"
    vicon = keraal_root / "group3" / "vicon"
    copies = {"group3/vicon": [p.name for p in vicon.glob("G3-Vicon-CTK-*.txt")],
              "group1A/vicon": {"G1A-Vicon-CTK-R1-Brest-022.txt": "G3-Vicon-CTK-P1T1-Unknown-E1B1-0.txt"},
              "group2A/vicon": {"G2A-Vicon-CTK-S1-Brest-029.txt": "G3-Vicon-CTK-P1T1-Unknown-C-0.txt"}}
    for folder, names in copies.items():
        (root / folder).mkdir(parents=True)
        for name in names:
            source_name = names[name] if isinstance(names, dict) else name
            shutil.copy(vicon / source_name, root / folder / name)
    for group in ("group1A", "group2A"):  # the full dataset's layout: one folder per annotator
        (root / group / "annotatorA").mkdir()
        for anvil in (keraal_root / group).glob("annotator*/*.anvil"):
            shutil.copy(anvil, root / group / "annotatorA" / anvil.name)
    shutil.copytree(keraal_root / "poppyMovements", root / "poppyMovements")
    results, table = _evaluated_on(root, tmp_path, "data.exercises=[CTK]", "model.max_iter=30")
    reports = results["assessment"]["recordings"]
    patient = reports["group1A/vicon/G1A-Vicon-CTK-R1-Brest-022.txt"]
    assert patient["truth"] == "Error1" and not patient["in_training"]  # the doctors' label, not the file name's
    assert patient["doctors"]["G1A-CTK-R1-Brest-022.anvil"]["body_part"] == "BothArms"
    assert reports["group2A/vicon/G2A-Vicon-CTK-S1-Brest-029.txt"]["in_training"]  # correct for the doctors
    agreed = results["assessment"]["agreement"]["CTK"]
    assert (agreed["n"], agreed["n_incorrect"], agreed["n_annotated"]) == (4.0, 4.0, 1.0)
    assert 0.0 <= agreed["body_part_accuracy"] <= 1.0 and 0.0 <= agreed["temporal_iou"] <= 1.0
    assert "Against what is known of the recordings training did not read" in table
