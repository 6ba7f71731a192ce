"""KERAAL file names: the real ones, the documented patterns, and anything else without raising."""
from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from rehabgp.data.filenames import parse_keraal_name

from .conftest import keraal_files

KEYS = {"group", "modality", "exercise", "participant", "trial", "site", "label", "error", "error_type",
        "body_part", "recording", "extension", "unparsed", "raw"}


@pytest.mark.parametrize("name, expected", [
    ("G3-Kinect-CTK-P1T1-Unknown-C-0.txt",
     dict(group="G3", modality="Kinect", exercise="CTK", participant="P1", trial="T1", site=None,
          label="correct", error=None, recording="0", extension="txt")),
    ("G3-Vicon-CTK-P1T2-Unknown-E2B1-0.txt",
     dict(group="G3", modality="Vicon", exercise="CTK", participant="P1", trial="T2", label="E2B1",
          error="E2B1", error_type="E2", body_part="B1", recording="0")),
    ("G3-BP-ELK-P1T1-Unknown-C-0.json", dict(group="G3", modality="BP", exercise="ELK", label="correct")),
    ("G3-OP-RTK-P1T1-Unknown-C-0.json", dict(modality="OP", exercise="RTK")),
    ("G1A-CTK-R1-Brest-022.anvil",
     dict(group="G1A", modality=None, exercise="CTK", participant="R1", trial=None, site="Brest",
          label=None, recording="022", extension="anvil")),
    ("G2A-CTK-S1-Brest-029.anvil", dict(group="G2A", participant="S1", site="Brest", recording="029")),
    # the readme's group-3 pattern, underscores
    ("G3_Kinect_RTK_P2T3_E1B2_12.txt",
     dict(group="G3", modality="Kinect", exercise="RTK", participant="P2", trial="T3", label="E1B2",
          error="E1B2", recording="12")),
    # the readme's groups 1-2 pattern: GroupId-Modality-ExerciseName-SubjectId-RecordingId
    ("G1B-OpenPose-ELK-S3-104.json",
     dict(group="G1B", modality="OP", exercise="ELK", participant="S3", recording="104", label=None)),
    ("G2B-AP-CTK-R7-5.json", dict(group="G2B", modality="AP", participant="R7", recording="5")),
    ("/some/folder/G3-Kinect-CTK-P1T1-Unknown-C-0.txt", dict(raw="G3-Kinect-CTK-P1T1-Unknown-C-0.txt")),
    ("cacheTeteKine.json", dict(exercise="CTK", group=None, modality=None)),
    ("etirementLatGTRevSym.json", dict(exercise="ELK")),
    ("rotationTroncG.json", dict(exercise="RTK")),
])
def test_names_parse_to_their_fields(name, expected):
    fields = parse_keraal_name(name)
    assert set(fields) == KEYS
    for key, value in expected.items():
        assert fields[key] == value, key


@pytest.mark.parametrize("name", ["", "...", "notes.txt", "G3", "x-y-z.json", "G99-Foo-Bar", "-_-", "G3-.txt"])
def test_odd_names_give_none_fields_not_errors(name):
    fields = parse_keraal_name(name)
    assert set(fields) == KEYS and fields["raw"] == name.split("/")[-1]


def test_every_sample_file_name_parses(keraal):
    files = keraal_files("group*/**/*.*")
    assert files
    for path in files:
        fields = parse_keraal_name(path)
        assert fields["group"] in {"G1A", "G2A", "G3"}, path.name
        assert fields["exercise"] in {"CTK", "ELK", "RTK"}, path.name
        assert fields["unparsed"] == [], path.name
        if fields["group"] == "G3":
            assert fields["modality"] in {"Kinect", "Vicon", "BP", "OP"}
            assert fields["participant"] == "P1" and fields["label"] is not None


def test_program_names_give_their_exercise(keraal):
    for path in keraal_files("poppyMovements/*/*.json"):
        expected = {None} if path.name.startswith("ecarteBras") else {"CTK", "ELK", "RTK"}  # arms apart: no exercise
        assert parse_keraal_name(path)["exercise"] in expected, path.name


@settings(max_examples=50, deadline=None)
@given(st.text(max_size=60))
def test_any_text_parses_without_raising(name):
    fields = parse_keraal_name(name)
    assert set(fields) == KEYS


@settings(max_examples=50, deadline=None)
@given(st.lists(st.sampled_from(["G3", "G1A", "Kinect", "Vicon", "BP", "OP", "CTK", "ELK", "RTK", "P1T2", "R4",
                                 "Brest", "Unknown", "C", "E2B1", "E3", "007", "zz"]), max_size=8),
       st.sampled_from(["-", "_"]))
def test_token_soup_parses_without_raising(tokens, sep):
    fields = parse_keraal_name(sep.join(tokens) + ".txt")
    assert set(fields) == KEYS
    if "CTK" in tokens and not {"ELK", "RTK"} & set(tokens[: tokens.index("CTK")]):
        assert fields["exercise"] == "CTK"


@pytest.mark.parametrize("name, said", [
    ("G3-Vicon-CTK-P1T1-Unknown-E1B1-0.txt", "E1B1"), ("G3-Kinect-CTK-P1T1-Unknown-C-0.txt", None),
    ("patient_CTK_arms_not_raised_0.txt", "arms_not_raised"), ("therapist_RTK_correct_1.txt", None),
    ("session-incorrect-2.json", "incorrect"), ("correct_arms.txt", None), ("my_recording.txt", None),
])
def test_what_a_name_says_is_wrong(name, said):
    from rehabgp.data.filenames import said_incorrect

    assert said_incorrect(name) == said
