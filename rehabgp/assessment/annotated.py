"""Assessments of recorded repetitions scored against what is known of them: the doctors' annotations (label,
error, body part, time spans) or, without annotations, the label in the file name.

KERAAL names an error twice over: the doctors write ``Error1`` (``type`` of the ``Global error`` track), group 3's
file names ``E1B1`` (error 1, variant B1). :func:`error_code` brings both to ``Error<n>``, so a model trained on one
group's labels is scored on the other's.
"""
from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from rehabgp.assessment.result import Assessment
from rehabgp.assessment.metrics import task_metrics

__all__ = ["RecordedCase", "error_code", "recorded_case", "agreement", "UNKNOWN_LABELS"]

#: labels that do not say whether a repetition is correct, or not which error it holds
UNKNOWN_LABELS = frozenset({"unlabelled", "disputed", "unknown"})
_CODE = re.compile(r"^E(?:rror)?\s*(\d+)", re.IGNORECASE)


def error_code(label: str | None) -> str | None:
    """``Error<n>`` for ``Error1``, ``E1B1``, ``e1``...; any other label as it is."""
    if label is None:
        return None
    m = _CODE.match(str(label).strip())
    return f"Error{int(m.group(1))}" if m else str(label)


@dataclass
class RecordedCase:
    """What is known of one recorded repetition (the fields :func:`~rehabgp.assessment.metrics.task_metrics`
    reads): ``label`` (``correct``, an error code or ``incorrect``), ``parts`` and ``mask`` (empty where unknown)."""

    name: str
    label: str
    parts: list[str] = field(default_factory=list)
    mask: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool), repr=False)
    annotated: bool = False


def recorded_case(name: str, label: str, annotations: Sequence[Any], n_frames: int, fps: float,
                  parts: Sequence[str], mapping: Mapping[str, Sequence[str]] | None = None) -> RecordedCase | None:
    """The case of a recording of known label (``None`` for an unknown or disputed one): the doctors' parts and
    spans where ``annotations`` (:class:`~rehabgp.data.anvil.AnvilAnnotation`) are given, none otherwise."""
    from rehabgp.data.keraal_annotations import doctor_truth

    if label in UNKNOWN_LABELS:
        return None
    code = "correct" if label == "correct" else error_code(label)
    if not annotations:
        return RecordedCase(name, code, [], np.zeros(int(n_frames), dtype=bool))
    truth = doctor_truth(annotations, n_frames, fps, parts, mapping)
    return RecordedCase(name, code, truth["parts"], truth["mask"], annotated=True)


def agreement(cases: Sequence[RecordedCase], results: Sequence[Assessment], error_kinds: Sequence[str] = ()
              ) -> dict[str, float]:
    """KERAAL's four tasks over recorded cases (:func:`~rehabgp.assessment.metrics.task_metrics`, errors compared
    by :func:`error_code`), with ``n``, ``n_incorrect`` and ``n_annotated``; body part and time span only over
    the cases whose parts or spans are known."""
    coded = [dataclasses.replace(r, error=error_code(r.error)) for r in results]
    out = task_metrics(cases, coded, error_kinds=[error_code(k) for k in error_kinds])
    out.update(n=float(len(cases)), n_incorrect=float(sum(c.label != "correct" for c in cases)),
               n_annotated=float(sum(c.annotated for c in cases)))
    return out
