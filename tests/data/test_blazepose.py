"""BlazePose JSON: the samples, other schemas, missing joints, random input."""
from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rehabgp_plugins.sensors.blazepose import BLAZEPOSE_JOINTS, load_blazepose
from rehabgp.errors import DataError

from .conftest import KERAAL, keraal_files, need, smooth_skeleton, write_file

SAMPLES = keraal_files("group3/blazepose/*.json")
CTK = KERAAL / "group3" / "blazepose" / "G3-BP-CTK-P1T1-Unknown-C-0.json"

JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4),
    max_leaves=20)


def doc(frames: np.ndarray, joints=BLAZEPOSE_JOINTS) -> dict:
    return {"positions": {f"{t + 1}.0": {j: [float(v) for v in frames[t, k]] for k, j in enumerate(joints)}
                          for t in range(frames.shape[0])}}


def test_samples_load(keraal):
    assert len(SAMPLES) == 3
    for path in SAMPLES:
        rec = load_blazepose(path)
        assert rec.names == BLAZEPOSE_JOINTS and rec.fps == 30.0 and rec.n_frames > 150
        xy = rec.frames[..., :2]
        assert np.all((xy > 0) & (xy < 1))  # normalised image coordinates
        nose, hip = rec.frames[:, 0, 1], rec.frames[:, BLAZEPOSE_JOINTS.index("Left_hip"), 1]
        assert np.all(nose < hip)  # y down: the nose above the hips has the smaller y
        assert rec.metadata["up"] == [0.0, -1.0, 0.0] and rec.metadata["repair"]["n_missing"] == 0


def test_aspect_scales_x_and_z(keraal):
    rec = load_blazepose(need(CTK))
    wide = load_blazepose(CTK, aspect=16 / 9)
    assert np.allclose(wide.frames[..., [0, 2]], rec.frames[..., [0, 2]] * 16 / 9)
    assert np.allclose(wide.frames[..., 1], rec.frames[..., 1])
    with pytest.raises(DataError, match="aspect"):
        load_blazepose(CTK, aspect=0)


def test_missing_joints_and_frames_are_repaired(tmp_path):
    frames = smooth_skeleton(30, 33)
    d = doc(frames)
    del d["positions"]["5.0"]["Nose"]
    d["positions"]["9.0"] = {}
    del d["positions"]["12.0"]  # a frame number skipped
    rec = load_blazepose(write_file(tmp_path, "bp.json", json.dumps(d)))
    assert rec.n_frames == 30
    assert rec.metadata["repair"]["n_missing"] == 1 + 33 + 33
    assert np.allclose(rec.frames, frames, atol=5e-3)


def test_joint_selection(tmp_path):
    rec = load_blazepose(write_file(tmp_path, "bp.json", json.dumps(doc(smooth_skeleton(12, 33)))),
                         joints=["Left_hip", "Right_hip", "Nose"])
    assert rec.names == ["Left_hip", "Right_hip", "Nose"] and rec.frames.shape == (12, 3, 3)


@pytest.mark.parametrize("document, where", [
    ({"framerate": 30, "positions": {"0.0": {"abs_y": [0.0, 0.0]}}}, "abs_y"),  # a pypot Move
    ({"frames": []}, "positions"),
    ({"positions": []}, "positions"),
    ({"positions": {"one": {}}}, "positions/one"),
    ({"positions": {"1.0": {"Nose": [0.1, 0.2]}}}, "positions/1.0/Nose"),
    ({"positions": {"1.0": {"Nose": [0.1, "x", 0.3]}}}, "positions/1.0/Nose"),
    ({"positions": {"1.0": {"Neck": [0.1, 0.2, 0.3]}}}, "positions/1.0/Neck"),
    ({"positions": {"1.0": [0.1, 0.2, 0.3]}}, "positions/1.0"),
    ([1, 2, 3], None),
])
def test_other_schemas_name_the_key(tmp_path, document, where):
    path = write_file(tmp_path, "x.json", json.dumps(document))
    with pytest.raises(DataError) as info:
        load_blazepose(path, min_frames=1)
    assert str(path) in str(info.value)
    if where is not None:
        assert where in str(info.value)


def test_invalid_json_and_empty(tmp_path):
    with pytest.raises(DataError, match=r"line 2.*invalid JSON"):
        load_blazepose(write_file(tmp_path, "j.json", '{"positions":\n {"1.0": [}'))
    with pytest.raises(DataError, match="empty file"):
        load_blazepose(write_file(tmp_path, "e.json", ""))


def _loads_or_data_error(path, **kwargs):
    try:
        rec = load_blazepose(path, **kwargs)
    except DataError:
        return
    assert rec.frames.shape[2] == 3 and np.all(np.isfinite(rec.frames))


@settings(max_examples=50, deadline=None)
@given(st.binary(max_size=2000))
def test_random_bytes(scratch, data):
    _loads_or_data_error(write_file(scratch, "r.json", data))


@settings(max_examples=50, deadline=None)
@given(JSON)
def test_random_json(scratch, value):
    _loads_or_data_error(write_file(scratch, "j.json", json.dumps(value)), min_frames=1)


@settings(max_examples=50, deadline=None)
@given(st.dictionaries(st.sampled_from(["1.0", "2", "3.0", "1e3", "-4", "x"]),
                       st.dictionaries(st.sampled_from(BLAZEPOSE_JOINTS[:4] + ["Neck"]),
                                       st.lists(st.one_of(st.none(), st.floats(), st.integers(-10**400, 10**400)),
                                                min_size=2, max_size=4), max_size=4), max_size=5))
def test_random_position_tables(scratch, positions):
    _loads_or_data_error(write_file(scratch, "p.json", json.dumps({"positions": positions})), min_frames=1)


@pytest.mark.skipif(not CTK.exists(), reason="KERAAL BlazePose sample absent (shared data folder)")
@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0))
def test_truncated_prefixes_of_a_sample(scratch, fraction):
    data = CTK.read_bytes()
    _loads_or_data_error(write_file(scratch, "p.json", data[: int(len(data) * fraction)]))
