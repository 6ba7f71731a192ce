"""Assessments of recorded repetitions scored against the doctors' annotations (rehabgp.assessment.annotated)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rehabgp.assessment import NOT_ERROR_KINDS, Assessment, training_examples
from rehabgp.assessment.annotated import agreement, error_code, recorded_case
from rehabgp.data.anvil import AnvilAnnotation, AnvilElement, load_anvil, parse_anvil, anvil_text

PARTS = ["left_arm", "right_arm", "spine"]
FPS = 10.0


def _error_annotation(start: float, end: float, part: str) -> AnvilAnnotation:
    """A doctor's annotation of one Error1 span, read back from its Anvil text as a file would be."""
    elements = [AnvilElement("Global evaluation", 0, 0.0, 4.0, {"evaluation": "Incorrect"}),
                AnvilElement("Global error", 0, start, end, {"type": "Error1", "bodyPart": part})]
    made = AnvilAnnotation(evaluation="Incorrect", errors=["Error1"], body_parts=[part], severities=[],
                           elements=elements, tracks={"Global evaluation": "primary", "Global error": "primary"})
    return parse_anvil(anvil_text(made))


def _assessment(score: float, body_part: str | None, error: str | None, spans: list[tuple[float, float]]
                ) -> Assessment:
    frames = {p: np.full(40, score) for p in PARTS}
    return Assessment(exercise="CTK", fps=FPS, score=score, threshold=1.0, body_parts={p: score for p in PARTS},
                      body_part=body_part, error=error, frame_scores=frames,
                      segments=[{"start_s": a, "end_s": b, "body_part": body_part} for a, b in spans])


def test_error_codes_of_the_doctors_and_of_the_file_names_agree():
    assert error_code("E1B1") == error_code("Error1") == error_code("e1") == "Error1"
    assert error_code("E3B1") == "Error3" and error_code("Error 2") == "Error2"
    assert error_code("incorrect") == "incorrect" and error_code("correct") == "correct" and error_code(None) is None


def test_a_recorded_case_takes_the_doctors_parts_and_span():
    assert recorded_case("x", "disputed", [], 40, FPS, PARTS) is None
    assert recorded_case("x", "unlabelled", [_error_annotation(1, 2, "LeftArm")], 40, FPS, PARTS) is None
    plain = recorded_case("G3-CTK-E2B1", "E2B1", [], 40, FPS, PARTS)
    assert plain.label == "Error2" and plain.parts == [] and plain.mask.shape == (40,) and not plain.mask.any()
    assert not plain.annotated
    case = recorded_case("G1A-022", "Error1", [_error_annotation(1.0, 2.0, "BothArms")], 40, FPS, PARTS)
    assert case.annotated and case.label == "Error1" and case.parts == ["left_arm", "right_arm"]
    assert np.flatnonzero(case.mask).tolist() == list(range(10, 20))
    assert recorded_case("ok", "correct", [], 40, FPS, PARTS).label == "correct"


def test_agreement_scores_parts_and_spans_only_where_the_doctors_gave_them():
    cases = [recorded_case("ok", "correct", [], 40, FPS, PARTS),
             recorded_case("doctors", "Error1", [_error_annotation(1.0, 2.0, "LeftArm")], 40, FPS, PARTS),
             recorded_case("file name", "E2B1", [], 40, FPS, PARTS)]
    results = [_assessment(0.5, None, None, []),
               _assessment(3.0, "left_arm", "E1B1", [(1.0, 3.0)]),   # error named as group 3's files name it
               _assessment(2.0, "spine", "E1B1", [(0.0, 4.0)])]      # the wrong error, but no known part or span
    m = agreement(cases, results, error_kinds=["E1B1", "E2B1"])
    assert m["auc"] == 1.0 and m["balanced_accuracy"] == 1.0
    assert m["error_accuracy"] == 0.5
    assert m["body_part_accuracy"] == 1.0  # the spine verdict is not judged: nobody said which part
    assert m["temporal_iou"] == pytest.approx(10 / 20)
    assert (m["n"], m["n_incorrect"], m["n_annotated"]) == (3.0, 2.0, 1.0)
    # without a single annotated error there is nothing to locate
    assert np.isnan(agreement(cases[::2], results[::2])["body_part_accuracy"])


def test_the_shared_samples_doctors_judge_a_case(keraal_root):
    found = sorted((keraal_root / "group1A").glob("annotator*/**/*.anvil"))
    case = recorded_case(found[0].stem, "Error1", [load_anvil(p) for p in found], 300, 30.0, PARTS)
    assert case.annotated and case.parts and case.mask.any()


class _Relabelled:
    """A data source whose training sequences of an exercise carry the given labels, in turn."""

    def __init__(self, source, labels):
        self._source, self._labels, self.exercises = source, labels, source.exercises

    def sequences(self):
        out, k = [], 0
        for s in self._source.sequences():
            if s.label != "correct" and s.split == "train":
                s, k = dataclasses.replace(s, label=self._labels[k % len(self._labels)]), k + 1
            out.append(s)
        return out


def test_unknown_labels_give_no_error_kind_to_recognise(shrunk):
    cfg, trained, source, _ = shrunk
    demos, errors, _ = training_examples(trained, "CTK", source)
    assert demos and errors  # the shrunk data holds a labelled error
    assert NOT_ERROR_KINDS >= {"unlabelled", "disputed", "incorrect"}
    for label in sorted(NOT_ERROR_KINDS):
        kept, none, _ = training_examples(trained, "CTK", _Relabelled(source, [label]))
        assert len(kept) == len(demos) and none == {}
    _, renamed, _ = training_examples(trained, "CTK", _Relabelled(source, ["Error1"]))
    assert set(renamed) == {"Error1"}
