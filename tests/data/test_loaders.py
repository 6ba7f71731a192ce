"""load_recording: dispatch by name, content and forced modality; every sample; random input."""
from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rehabgp.data import load_recording
from rehabgp.data.loaders import detect_modality
from rehabgp.data.move import save_move
from rehabgp.errors import DataError

from .conftest import KERAAL, keraal_files, need, write_file

EXPECTED = {"kinect": "kinect", "vicon": "vicon", "blazepose": "blazepose", "openpose": "openpose"}


def test_every_sample_loads_through_the_dispatcher(keraal):
    files = keraal_files("group3/*/*.*") + keraal_files("poppyMovements/*/*.json")
    assert len(files) == 15 + 18
    for path in files:
        rec = load_recording(path)
        folder = path.parent.name
        modality = EXPECTED.get(folder, {"mov": "poppy_mov", "exo": "poppy_exo"}.get(folder))
        assert rec.metadata["modality"] == modality, path
        assert rec.kind == ("robot" if folder in ("mov", "exo") else "skeleton")


@pytest.mark.parametrize("sample, modality", [
    ("group3/kinect/G3-Kinect-CTK-P1T1-Unknown-C-0.txt", "kinect"),
    ("group3/vicon/G3-Vicon-RTK-P1T1-Unknown-C-0.txt", "vicon"),
    ("group3/blazepose/G3-BP-ELK-P1T1-Unknown-C-0.json", "blazepose"),
    ("group3/openpose/G3-OP-CTK-P1T1-Unknown-C-0.json", "openpose"),
    ("poppyMovements/mov/ecarteBras.json", "mov"),
])
def test_content_decides_when_the_name_is_silent(keraal, tmp_path, sample, modality):
    src = need(KERAAL / sample)
    neutral = write_file(tmp_path, "recording" + src.suffix, src.read_bytes())
    assert detect_modality(neutral) == modality
    assert load_recording(neutral).n_frames == load_recording(src).n_frames


@pytest.mark.parametrize("sample, misleading, modality", [
    ("group3/kinect/G3-Kinect-CTK-P1T1-Unknown-C-0.txt", "G3-Vicon-CTK-P1T1-Unknown-C-0.txt", "kinect"),
    ("group3/blazepose/G3-BP-ELK-P1T1-Unknown-C-0.json", "patient12_post_op_ELK.json", "blazepose"),
    ("group3/openpose/G3-OP-CTK-P1T1-Unknown-C-0.json", "G3-BP-CTK-P1T1-Unknown-C-0.json", "openpose"),
])
def test_content_beats_a_name_that_says_another_sensor(keraal, tmp_path, sample, misleading, modality):
    """A sensor word in the name is taken only where the content fits that sensor ('op' in 'post_op' is no
    OpenPose file; a Kinect table named -Vicon- is Kinect)."""
    src = need(KERAAL / sample)
    renamed = write_file(tmp_path, misleading, src.read_bytes())
    assert detect_modality(renamed) == modality
    assert load_recording(renamed).n_frames == load_recording(src).n_frames


def test_a_move_file_named_after_a_sensor_is_a_move_file(tmp_path):
    """rehabgp-imitate's output for an OpenPose model (``ideal_openpose.json``) replays as the Move file it is."""
    path = tmp_path / "ideal_openpose.json"
    save_move(np.zeros((5, 2)), ["l_elbow_y", "r_elbow_y"], path)
    assert detect_modality(path) == "move"
    assert load_recording(path).n_frames == 5


def test_a_plugin_format_s_own_name_token_breaks_a_tie_of_widths(tmp_path):
    """Two text formats of 75 values a line: the file name's token says which (a plugin's token too, not only
    the KERAAL modalities), and the content still decides where the name is silent."""
    import dataclasses

    from rehabgp.data.loaders import _detect, recording_formats

    formats = dict(recording_formats())
    kinect = formats["kinect"]
    formats["tok"] = dataclasses.replace(kinect, name="tok", name_tokens=("Tok",), aliases=())  # after Kinect
    line = " ".join(["0.1"] * 75) + "\n"
    assert _detect(write_file(tmp_path, "G3-Tok-CTK-P1T1-Unknown-C-0.txt", line * 3), formats)[0] == "tok"
    assert _detect(write_file(tmp_path, "subject_kinect_2.txt", line * 3), formats)[0] == "kinect"
    assert _detect(write_file(tmp_path, "recording.txt", line * 3), formats)[0] == "kinect"  # the first of the width
    assert _detect(write_file(tmp_path, "G3-TOK-ELK.txt", line * 3), formats)[0] == "tok"


def test_exo_and_move_by_schema(keraal, tmp_path):
    exo = need(KERAAL / "poppyMovements" / "exo" / "cacheTeteKine.json")
    assert detect_modality(exo) == "exo"
    move = save_move(np.zeros((4, 2)), ["abs_y", "abs_x"], tmp_path / "G3-Kinect-move.json", fps=10)
    assert detect_modality(move) == "move"  # a Kinect name cannot make JSON a Kinect file
    assert load_recording(move).metadata["modality"] == "move"


def test_forced_modality_and_kwargs(keraal):
    path = need(KERAAL / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt")
    assert load_recording(path, modality="kinect_v2", fps=15.0).fps == 15.0
    with pytest.raises(DataError, match="expected 119 values"):
        load_recording(path, modality="vicon")
    with pytest.raises(DataError, match="unknown modality"):
        load_recording(path, modality="mocap")


def test_refusals(tmp_path, keraal):
    with pytest.raises(DataError, match="annotation, not a recording"):
        load_recording(need(KERAAL / "group1A" / "annotator" / "G1A-CTK-R1-Brest-022.anvil"))
    with pytest.raises(DataError, match=r"x.csv:line 1: a text line of 1 values .* expected Kinect v2 text"):
        load_recording(write_file(tmp_path, "x.csv", "1,2"))
    with pytest.raises(DataError, match="a text line of 4 values"):
        load_recording(write_file(tmp_path, "x.txt", "1 2 3 4\n"))
    with pytest.raises(DataError, match="XML document"):
        load_recording(write_file(tmp_path, "x.txt", "<?xml version='1.0'?><annotation/>"))
    with pytest.raises(DataError, match="empty file: expected Kinect v2 text"):
        load_recording(write_file(tmp_path, "empty.json", "  \n"))
    with pytest.raises(DataError, match="no recording format"):
        load_recording(write_file(tmp_path, "x.json", json.dumps({"hello": 1})))
    with pytest.raises(DataError, match="'positions' object that is neither.*BlazePose"):
        load_recording(write_file(tmp_path, "y.json", json.dumps({"positions": {"1": {"a": [1, 2, 3, 4]}}})))


@settings(max_examples=50, deadline=None)
@given(st.binary(max_size=1500), st.sampled_from(["r.txt", "r.json", "G3-OP-x.json", "G3-Vicon-x.txt"]))
def test_random_bytes(scratch, data, name):
    try:
        load_recording(write_file(scratch, name, data))
    except DataError:
        pass


def test_the_content_decides_whatever_the_extension(tmp_path, keraal):
    """A JSON skeleton saved as .txt, a Kinect text as .json or without extension, a KERAAL name that lies."""
    bp = need(KERAAL / "group3" / "blazepose" / "G3-BP-CTK-P1T1-Unknown-C-0.json")
    kinect = need(KERAAL / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt")
    reference = {"blazepose": load_recording(bp), "kinect": load_recording(kinect)}
    cases = [("skeleton.txt", bp, "blazepose"), ("G3-Kinect-CTK-P1T1-Unknown-C-0.txt", bp, "blazepose"),
             ("recording", bp, "blazepose"), ("kinect.json", kinect, "kinect"), ("kinect", kinect, "kinect"),
             ("G3-BP-CTK-P1T1-Unknown-C-0.json", kinect, "kinect")]
    for name, source, modality in cases:
        path = write_file(tmp_path, name, source.read_bytes())
        assert detect_modality(path) == modality, name
        rec = load_recording(path)
        np.testing.assert_array_equal(rec.frames, reference[modality].frames)


@pytest.mark.parametrize("key", ["{}", "{}.0"])
def test_frame_keys_as_integers_or_floats(tmp_path, key):
    frames = {key.format(k + 1): {"Nose": [0.5, 0.01 * k, 0.0], "Left_hip": [0.6, 0.5, 0.0]} for k in range(12)}
    path = write_file(tmp_path, "pose.txt", json.dumps({"positions": frames}))
    assert detect_modality(path) == "blazepose"
    assert load_recording(path).n_frames == 12


def test_a_broken_sensor_plugin_is_skipped_with_a_warning_not_fatal(tmp_path, caplog):
    from rehabgp.data.synthetic import generate_dataset
    from rehabgp.data.kinect import save_kinect
    from rehabgp.spaces.registry import SENSORS, register_sensor

    seq = generate_dataset(seed=0).sequences[0]
    path = tmp_path / "rec.txt"
    save_kinect(seq.human, path)
    register_sensor("broken_for_test", "no_such_module_for_test:SPEC")
    try:
        with caplog.at_level("WARNING", logger="rehabgp.data.loaders"):
            rec = load_recording(path)
        assert rec.frames.shape[1:] == (25, 3) and rec.kind == "skeleton"
        assert "broken_for_test" in caplog.text and "skipped" in caplog.text
    finally:
        SENSORS.targets.pop("broken_for_test", None)
