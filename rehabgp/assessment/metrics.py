"""KERAAL's four assessment tasks as numbers: detection, error, body part, time span."""
from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["auc", "balanced_accuracy", "temporal_iou", "task_metrics"]


def auc(negatives: Sequence[float], positives: Sequence[float]) -> float:
    """Area under the ROC curve: the chance a positive scores above a negative (ties count half)."""
    neg, pos = np.asarray(negatives, dtype=float), np.asarray(positives, dtype=float)
    if neg.size == 0 or pos.size == 0:
        return float("nan")
    greater = (pos[:, None] > neg[None, :]).mean()
    ties = (pos[:, None] == neg[None, :]).mean()
    return float(greater + 0.5 * ties)


def balanced_accuracy(truth: Sequence[bool], predicted: Sequence[bool]) -> float:
    """Mean of the true-positive and true-negative rates (``True``: incorrect)."""
    t, p = np.asarray(truth, dtype=bool), np.asarray(predicted, dtype=bool)
    rates = ([float(p[t].mean())] if t.any() else []) + ([float((~p[~t]).mean())] if (~t).any() else [])
    return float(np.mean(rates)) if rates else float("nan")


def temporal_iou(predicted: np.ndarray, truth: np.ndarray) -> float:
    """Intersection over union of two frame masks (1 when both are empty)."""
    p, t = np.asarray(predicted, dtype=bool), np.asarray(truth, dtype=bool)
    union = (p | t).sum()
    return float((p & t).sum() / union) if union else 1.0


def task_metrics(cases: Sequence, results: Sequence, error_kinds: Sequence[str] = ()) -> dict[str, float]:
    """The four tasks over labelled cases (:class:`~rehabgp.data.synthetic_assessment.AssessmentCase`-like:
    ``label``, ``parts``, ``mask``, ``known``) and their assessments.

    * ``auc``, ``balanced_accuracy``: correct against incorrect (task 1);
    * ``error_accuracy``: over incorrect cases of a kind in ``error_kinds`` (those training has
      examples of), the recognised error is the case's (task 2; ``nan`` where there are none);
    * ``body_part_accuracy``: over incorrect cases whose parts are known, the part most responsible is
      one the error concerns (task 3; an unflagged case names none and counts as wrong);
    * ``temporal_iou``: over incorrect cases whose span is known (a mask with a frame set), the mean IoU
      of the flagged frames with the error's span (task 4);
    * ``false_alarm_rate``, ``detection_rate``: the flag rates of correct and incorrect cases.
    """
    wrong = np.array([c.label != "correct" for c in cases])
    flagged = np.array([r.label == "incorrect" for r in results])
    scores = np.array([r.score for r in results])
    incorrect = [(c, r) for c, r in zip(cases, results) if c.label != "correct"]
    known = [(c, r) for c, r in incorrect if c.label in set(error_kinds)]
    located = [(c, r) for c, r in incorrect if len(c.parts)]
    spanned = [(c, r) for c, r in incorrect if np.any(c.mask)]
    return {
        "auc": auc(scores[~wrong], scores[wrong]),
        "balanced_accuracy": balanced_accuracy(wrong, flagged),
        "error_accuracy": float(np.mean([r.error == c.label for c, r in known])) if known else float("nan"),
        "body_part_accuracy": float(np.mean([r.body_part in c.parts for c, r in located])) if located
        else float("nan"),
        "temporal_iou": float(np.mean([temporal_iou(r.mask(len(c.mask)), c.mask) for c, r in spanned]))
        if spanned else float("nan"),
        "false_alarm_rate": float(flagged[~wrong].mean()) if (~wrong).any() else float("nan"),
        "detection_rate": float(flagged[wrong].mean()) if wrong.any() else float("nan"),
    }
