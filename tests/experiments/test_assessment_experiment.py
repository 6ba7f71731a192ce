"""The assessment experiment (Table 3 and the adapted patient's check) on a shrunk synthetic set."""
from __future__ import annotations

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
def evaluated(tmp_path_factory):
    from rehabgp_experiments.assessment import evaluate

    out = tmp_path_factory.mktemp("assessment_experiment")
    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("demo", overrides=SHRUNK + [f"paths.output_dir={out}", f"paths.launch_dir={out}"])
    trained, _, source = train(cfg)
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
