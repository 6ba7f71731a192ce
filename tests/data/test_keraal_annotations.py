"""The doctors' annotations matched with the recordings they judge (rehabgp.data.keraal_annotations)."""
from __future__ import annotations

import logging

import numpy as np
import pytest

from rehabgp.data.anvil import AnvilAnnotation, AnvilElement, load_anvil, save_anvil
from rehabgp.data.keraal import index_keraal
from rehabgp.data.keraal_annotations import (DISPUTED, annotated_label, annotation_key, doctor_truth,
                                             index_annotations)

from .conftest import KERAAL

PARTS = ["left_arm", "right_arm", "spine"]


def doctor(evaluation: str, spans: list[tuple[float, float, str, str]] = (), duration: float = 20.0
           ) -> AnvilAnnotation:
    """An annotation as the doctors write them: the global evaluation, then one error element per span
    ``(start, end, type, bodyPart)`` (or ``type="none"`` when correct)."""
    elements = [AnvilElement("Global evaluation", 0, 0.0, duration, {"evaluation": evaluation})]
    for k, (start, end, kind, part) in enumerate(spans):
        elements.append(AnvilElement("Global error", k, start, end,
                                     {"Evaluation": "SmallError", "type": kind, "bodyPart": part}))
    if not spans:
        elements.append(AnvilElement("Global error", 0, 0.0, duration, {"type": "none"}))
    errors = [s[2] for s in spans]
    return AnvilAnnotation(evaluation=evaluation, errors=errors, body_parts=[s[3] for s in spans], severities=[],
                           elements=elements, tracks={"Global evaluation": "primary", "Global error": "primary"})


def test_keys_tie_a_recording_of_any_modality_to_its_annotation():
    key = annotation_key("G1A-CTK-R1-Brest-022.anvil")
    assert key == ("G1A", "CTK", "22")
    assert annotation_key("group1A/kinect/G1A-Kinect-CTK-R1-Brest-022.txt") == key
    assert annotation_key("G1A_BP_CTK_R1_Brest_022.json") == key
    assert annotation_key("G1A-Kinect-R1-Brest-022.txt", exercise="CTK") == key  # the exercise from its folder
    assert annotation_key("G1A-Kinect-CTK-R1-Brest-023.txt") != key
    assert annotation_key("G2A-Kinect-CTK-R1-Brest-022.txt") != key
    assert annotation_key("notes.txt") is None


def test_the_annotators_label():
    error1 = doctor("Incorrect", [(0, 5, "Error1", "BothArms")])
    assert annotated_label([doctor("Correct"), doctor("Correct")]) == "correct"
    assert annotated_label([error1, doctor("Incorrect", [(2, 4, "Error1", "LeftArm")])]) == "Error1"
    assert annotated_label([error1, doctor("Incorrect", [(2, 4, "Error2", "LeftArm")])]) == "incorrect"
    assert annotated_label([doctor("Incorrect")]) == "incorrect"  # no error type named
    assert annotated_label([error1, doctor("Correct")]) == DISPUTED
    assert annotated_label([]) is None


def test_the_doctors_truth_in_frames_and_model_parts():
    a = doctor("Incorrect", [(1.0, 2.0, "Error1", "LeftArm"), (3.0, 3.5, "Error1", "BothArms")])
    b = doctor("Incorrect", [(1.5, 2.5, "Error1", "Trunk")])
    truth = doctor_truth([a, b], n_frames=150, fps=30.0, parts=PARTS)
    assert truth["label"] == "Error1"
    assert truth["parts"] == ["left_arm", "right_arm", "spine"]
    frames = np.flatnonzero(truth["mask"])
    assert frames.min() == 30 and frames.max() == 104  # 1.0 s to 3.5 s (end excluded), at 30 Hz
    assert not truth["mask"][75:90].any()  # 2.5 s to 3.0 s: no annotator's span
    # a bodyPart the mapping does not name: the parts whose names hold its words; none when nothing fits
    assert doctor_truth([doctor("Incorrect", [(0, 1, "Error2", "RightArms")])], 30, 30.0, PARTS)["parts"] == \
        ["right_arm"]
    assert doctor_truth([doctor("Incorrect", [(0, 1, "Error2", "Head")])], 30, 30.0, PARTS)["parts"] == []
    custom = doctor_truth([a], 150, 30.0, PARTS, mapping={"leftarm": ["spine"]})
    assert custom["parts"] == ["spine", "left_arm", "right_arm"]  # the mapping, case-insensitive, then BothArms'
    correct = doctor_truth([doctor("Correct")], 60, 30.0, PARTS)
    assert correct["label"] == "correct" and correct["parts"] == [] and not correct["mask"].any()


def test_recordings_take_the_doctors_labels(tmp_path, caplog):
    for folder, name in [("group1A/kinect", "G1A-Kinect-CTK-R1-Brest-022.txt"),
                         ("group1A/kinect/RTK", "G1A-Kinect-R2-Brest-031.txt"),
                         ("group2A/kinect", "G2A-Kinect-ELK-S1-Brest-029.txt"),
                         ("group2A/kinect", "G2A-Kinect-ELK-S2-Brest-030.txt"),
                         ("group2B/kinect", "G2B-Kinect-ELK-S3-Brest-040.txt"),
                         ("group3/kinect", "G3-Kinect-CTK-P1T1-Unknown-E2B1-0.txt")]:
        (tmp_path / folder).mkdir(parents=True, exist_ok=True)
        (tmp_path / folder / name).write_text("indexing reads no recording\n")
    error1 = doctor("Incorrect", [(0, 5, "Error1", "BothArms")])
    save_anvil(error1, tmp_path / "group1A" / "annotatorA" / "G1A-CTK-R1-Brest-022.anvil")
    save_anvil(error1, tmp_path / "group1A" / "annotatorB" / "G1A-CTK-R1-Brest-022.anvil")
    save_anvil(doctor("Correct"), tmp_path / "group1A" / "annotatorA" / "G1A-RTK-R2-Brest-031.anvil")
    save_anvil(doctor("Correct"), tmp_path / "group2A" / "annotatorA" / "G2A-ELK-S1-Brest-029.anvil")
    save_anvil(error1, tmp_path / "group2A" / "annotatorB" / "G2A-ELK-S1-Brest-029.anvil")
    (tmp_path / "group2A" / "annotatorA" / "G2A-ELK-S2-Brest-030.anvil").write_text("<annotation><head>")
    assert index_annotations(tmp_path / "group3") == {}  # no annotator folder there
    assert sorted(len(v) for v in index_annotations(tmp_path).values()) == [1, 1, 2, 2]
    with caplog.at_level(logging.WARNING):
        entries = {e.path.name: e for e in index_keraal(tmp_path)}
    assert entries["G1A-Kinect-CTK-R1-Brest-022.txt"].label == "Error1"
    assert [p.parent.name for p in entries["G1A-Kinect-CTK-R1-Brest-022.txt"].annotations] == \
        ["annotatorA", "annotatorB"]
    assert entries["G1A-Kinect-R2-Brest-031.txt"].label == "correct"  # exercise from its folder
    assert entries["G2A-Kinect-ELK-S1-Brest-029.txt"].label == DISPUTED
    assert entries["G2A-Kinect-ELK-S2-Brest-030.txt"].label == "unlabelled"  # its annotation does not read
    assert "G2A-ELK-S2-Brest-030.anvil" in caplog.text and "malformed XML" in caplog.text
    assert entries["G2B-Kinect-ELK-S3-Brest-040.txt"].label == "unlabelled"
    assert entries["G3-Kinect-CTK-P1T1-Unknown-E2B1-0.txt"].label == "E2B1"  # the file name's label first
    correct = index_keraal(tmp_path, labels=["correct"])
    assert sorted(e.path.name for e in correct) == ["G1A-Kinect-R2-Brest-031.txt"]


def test_an_unreadable_annotators_file_leaves_the_others_label(tmp_path, caplog):
    """Each Anvil file is read once, when the folder is indexed: the entry holds what the files that read say, and
    a file that does not read is named in a warning and left out, the other annotators' label kept."""
    (tmp_path / "group1A" / "kinect").mkdir(parents=True)
    (tmp_path / "group1A" / "kinect" / "G1A-Kinect-CTK-R1-Brest-022.txt").write_text("indexing reads no recording\n")
    error1 = doctor("Incorrect", [(0, 5, "Error1", "BothArms")])
    save_anvil(error1, tmp_path / "group1A" / "annotatorA" / "G1A-CTK-R1-Brest-022.anvil")
    (tmp_path / "group1A" / "annotatorB").mkdir()
    (tmp_path / "group1A" / "annotatorB" / "G1A-CTK-R1-Brest-022.anvil").write_text("<annotation><head>")
    with caplog.at_level(logging.WARNING):
        (entry,) = index_keraal(tmp_path)
    assert entry.label == "Error1"
    assert [p.parent.name for p in entry.annotations] == ["annotatorA"]
    assert [a.errors for a in entry.doctors] == [["Error1"]] and entry.doctors[0].body_parts == ["BothArms"]
    assert "annotatorB" in caplog.text and "annotation left out" in caplog.text


def test_the_shared_samples_annotations_read():
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    found = index_annotations(KERAAL)
    assert set(found) == {("G1A", "CTK", "22"), ("G2A", "CTK", "29")}
    error = doctor_truth([load_anvil(p) for p in found[("G1A", "CTK", "22")]], 600, 30.0, PARTS)
    assert error["label"] == "Error1" and error["parts"] == ["left_arm", "right_arm"] and error["mask"].all()
    assert annotated_label([load_anvil(p) for p in found[("G2A", "CTK", "29")]]) == "correct"

