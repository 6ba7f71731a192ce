"""The task metrics."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from rehabgp.assessment.metrics import auc, balanced_accuracy, task_metrics, temporal_iou


def test_auc_and_balanced_accuracy():
    assert auc([0, 1], [2, 3]) == 1.0 and auc([2, 3], [0, 1]) == 0.0 and auc([1], [1]) == 0.5
    assert balanced_accuracy([True, True, False, False], [True, False, False, False]) == pytest.approx(0.75)
    assert temporal_iou(np.array([1, 1, 0, 0], bool), np.array([0, 1, 1, 0], bool)) == pytest.approx(1 / 3)
    assert temporal_iou(np.zeros(3, bool), np.zeros(3, bool)) == 1.0


def test_task_metrics_count_an_unflagged_error_as_wrong():
    mask = np.array([0, 1, 1, 0], bool)
    cases = [SimpleNamespace(label="correct", parts=[], mask=np.zeros(4, bool)),
             SimpleNamespace(label="e1", parts=["left_arm"], mask=mask),
             SimpleNamespace(label="e1", parts=["spine"], mask=mask)]

    def result(score, part, error, m):
        return SimpleNamespace(score=score, label="incorrect" if score > 1 else "correct", body_part=part,
                               error=error, mask=lambda n, m=m: m)

    results = [result(0.5, None, None, np.zeros(4, bool)), result(3.0, "left_arm", "e1", mask),
               result(0.9, None, None, np.zeros(4, bool))]
    m = task_metrics(cases, results, error_kinds=["e1"])
    assert m["auc"] == 1.0 and m["balanced_accuracy"] == pytest.approx(0.75)
    assert m["error_accuracy"] == 0.5 and m["body_part_accuracy"] == 0.5 and m["temporal_iou"] == 0.5
    assert m["false_alarm_rate"] == 0.0 and m["detection_rate"] == 0.5
