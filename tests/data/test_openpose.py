"""OpenPose JSON (2-D): the samples, z = 0 and the 2d flag, repair, other schemas, random input."""
from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rehabgp_plugins.sensors.openpose import OPENPOSE_JOINTS, load_openpose
from rehabgp.errors import DataError

from .conftest import KERAAL, keraal_files, need, smooth_skeleton, write_file

SAMPLES = keraal_files("group3/openpose/*.json")
RTK = KERAAL / "group3" / "openpose" / "G3-OP-RTK-P1T1-Unknown-C-0.json"


def doc(frames: np.ndarray) -> dict:
    return {"positions": {f"{t + 1}.0": {j: [float(frames[t, k, 0]), float(frames[t, k, 1])]
                                         for k, j in enumerate(OPENPOSE_JOINTS)} for t in range(frames.shape[0])}}


def test_samples_load_as_flat_3d(keraal):
    assert len(SAMPLES) == 3
    for path in SAMPLES:
        rec = load_openpose(path)
        assert rec.names == OPENPOSE_JOINTS and rec.fps == 30.0
        assert rec.metadata["2d"] is True and np.all(rec.frames[..., 2] == 0.0)
        assert np.all(np.isfinite(rec.frames))
        # every sample lacks joints in some frames (its last frame is empty): all repaired, no frame lost
        report = rec.metadata["repair"]
        assert report["n_missing"] > 18 and report["n_repaired"] == report["n_missing"]
        assert rec.n_frames == report["n_frames_read"]


def test_short_max_gap_drops_frames(keraal):
    rec = load_openpose(need(RTK), max_gap=15)
    assert rec.metadata["repair"]["n_frames_dropped"] > 0 and rec.n_frames < 195
    arms = load_openpose(RTK, max_gap=15, joints=["Neck", "lHip", "rHip", "Nose"])
    assert arms.n_frames == 195 and arms.names == ["Neck", "lHip", "rHip", "Nose"]


def test_missing_joints_counted(tmp_path):
    frames = smooth_skeleton(20, 18)
    d = doc(frames)
    for t in (3, 4, 5):
        del d["positions"][f"{t}.0"]["rWrist"]
    rec = load_openpose(write_file(tmp_path, "op.json", json.dumps(d)))
    assert rec.metadata["repair"]["n_missing"] == 3 and rec.metadata["repair"]["n_repaired"] == 3
    assert np.allclose(rec.frames[..., :2], frames[..., :2], atol=5e-3)


def test_never_detected_joint_is_dropped_and_named(tmp_path):
    d = doc(smooth_skeleton(20, 18))
    for frame in d["positions"].values():
        del frame["rEar"]
    rec = load_openpose(write_file(tmp_path, "op.json", json.dumps(d)))
    assert "rEar" not in rec.names and rec.metadata["repair"]["dropped_joints"] == ["rEar"]


def test_a_blazepose_file_is_refused_naming_the_key(keraal):
    bp = need(KERAAL / "group3" / "blazepose" / "G3-BP-CTK-P1T1-Unknown-C-0.json")
    with pytest.raises(DataError) as info:
        load_openpose(bp)
    assert "positions/1.0/Nose" in str(info.value) and "expected 2 coordinates" in str(info.value)


@pytest.mark.parametrize("document, where", [
    ({"nb_fichiers": 2, "fichier1": {}}, "positions"),
    ({"positions": {"1.0": {"Nose": [0.1, 0.2, 0.3]}}}, "positions/1.0/Nose"),
    ({"positions": {"1.0": {"Left_eye": [0.1, 0.2]}}}, "positions/1.0/Left_eye"),
    ({"positions": {"1.0": {"Nose": [True, 0.2]}}}, "positions/1.0/Nose"),
    ({"positions": {"1.5": {"Nose": [0.1, 0.2]}}}, "positions/1.5"),
    ({"positions": {"1": {}, "1000000": {}}}, "positions"),
])
def test_other_schemas_name_the_key(tmp_path, document, where):
    with pytest.raises(DataError) as info:
        load_openpose(write_file(tmp_path, "x.json", json.dumps(document)), min_frames=1)
    assert where in str(info.value)


def _loads_or_data_error(path, **kwargs):
    try:
        rec = load_openpose(path, **kwargs)
    except DataError:
        return
    assert np.all(rec.frames[..., 2] == 0.0) and np.all(np.isfinite(rec.frames))


@settings(max_examples=50, deadline=None)
@given(st.binary(max_size=2000))
def test_random_bytes(scratch, data):
    _loads_or_data_error(write_file(scratch, "r.json", data))


@settings(max_examples=50, deadline=None)
@given(st.dictionaries(st.sampled_from(["1.0", "2", "3.0", "5", "x", "nan"]),
                       st.dictionaries(st.sampled_from(OPENPOSE_JOINTS[:5] + ["Left_eye"]),
                                       st.lists(st.one_of(st.none(), st.floats(), st.booleans()),
                                                min_size=1, max_size=3), max_size=5), max_size=5))
def test_random_position_tables(scratch, positions):
    _loads_or_data_error(write_file(scratch, "p.json", json.dumps({"positions": positions})), min_frames=1)


@pytest.mark.skipif(not RTK.exists(), reason="KERAAL OpenPose sample absent (shared data folder)")
@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0))
def test_truncated_prefixes_of_a_sample(scratch, fraction):
    data = RTK.read_bytes()
    _loads_or_data_error(write_file(scratch, "p.json", data[: int(len(data) * fraction)]))
