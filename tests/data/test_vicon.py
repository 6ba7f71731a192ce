"""Vicon text files: the samples (mm -> m, z up, 60 Hz), malformed input, repair, random input."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from rehabgp_plugins.sensors.vicon import VICON_TARGETS, load_vicon
from rehabgp.errors import DataError

from .conftest import KERAAL, keraal_files, need, smooth_skeleton, table_text, write_file

SAMPLES = keraal_files("group3/vicon/*.txt")
E1B1 = KERAAL / "group3" / "vicon" / "G3-Vicon-CTK-P1T1-Unknown-E1B1-0.txt"


def vicon_rows(n_frames: int = 30) -> np.ndarray:
    pos = smooth_skeleton(n_frames, 17) * 1000.0  # millimetres
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (n_frames, 17, 1))
    return np.concatenate([pos, quat], axis=2).reshape(n_frames, -1)


def test_samples_load_in_metres_z_up(keraal):
    assert len(SAMPLES) == 6
    for path in SAMPLES:
        rec = load_vicon(path)
        assert rec.names == VICON_TARGETS and rec.fps == 60.0 and rec.n_frames > 350
        z = rec.frames[..., 2]
        head, feet = z[:, VICON_TARGETS.index("Head")], z[:, VICON_TARGETS.index("LeftFoot")]
        assert np.all(head > feet) and 0.9 < np.median(head) < 1.6 and np.median(feet) < 0.3
        # y grows to the subject's left
        assert np.all(rec.frames[:, VICON_TARGETS.index("LeftThigh"), 1]
                      > rec.frames[:, VICON_TARGETS.index("RightThigh"), 1])
        assert rec.orientations.shape == (rec.n_frames, 17, 4)
        assert rec.metadata["units"] == "m" and rec.metadata["modality"] == "vicon"


def test_lost_target_of_a_sample_is_repaired_and_counted(keraal):
    rec = load_vicon(need(E1B1))
    report = rec.metadata["repair"]
    assert report["n_missing"] == 22 and report["n_repaired"] == 22 and report["n_frames_dropped"] == 0
    assert rec.metadata["label"] == "E1B1" and rec.metadata["error"] == "E1B1"
    assert np.all(np.isfinite(rec.frames)) and not np.any(np.all(rec.frames == 0, axis=-1))


def test_millimetres_become_metres(tmp_path):
    rows = vicon_rows()
    rec = load_vicon(write_file(tmp_path, "v.txt", table_text(rows, crlf=True)))
    assert np.allclose(rec.frames, rows.reshape(30, 17, 7)[..., :3] / 1000.0, atol=1e-9)


def test_zeros_and_nans_repaired(tmp_path):
    rows = vicon_rows().reshape(30, 17, 7)
    rows[3:6, 9, :] = 0.0
    rows[12, 1, :3] = np.nan
    rec = load_vicon(write_file(tmp_path, "v.txt", table_text(rows.reshape(30, -1))))
    assert rec.metadata["repair"]["n_missing"] == 4 and rec.metadata["repair"]["n_repaired"] == 4
    assert np.all(np.isnan(rec.orientations[3:6, 9]))


def test_wrong_width_and_non_numeric_name_the_line(tmp_path):
    lines = table_text(vicon_rows()).splitlines()
    lines[4] += " 1.0"
    path = write_file(tmp_path, "w.txt", "\n".join(lines) + "\n")
    with pytest.raises(DataError, match=r"w\.txt:line 5: expected 119 values .*got 120"):
        load_vicon(path)
    lines = table_text(vicon_rows()).splitlines()
    lines[9] = lines[9].replace(" ", " abc ", 1)
    with pytest.raises(DataError, match=r"line 10: expected 119 values"):
        load_vicon(write_file(tmp_path, "n.txt", "\n".join(lines) + "\n"))
    lines = table_text(vicon_rows()).splitlines()
    tokens = lines[9].split()
    tokens[3] = "--1"
    lines[9] = " ".join(tokens)
    with pytest.raises(DataError, match=r"line 10: expected a number as value 4, got '--1'"):
        load_vicon(write_file(tmp_path, "m.txt", "\n".join(lines) + "\n"))


def test_a_kinect_file_is_refused(keraal):
    kinect = need(KERAAL / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt")
    with pytest.raises(DataError, match="expected 119 values"):
        load_vicon(kinect)


def test_empty_and_truncated(tmp_path):
    with pytest.raises(DataError, match="empty file"):
        load_vicon(write_file(tmp_path, "e.txt", ""))
    text = table_text(vicon_rows())
    with pytest.raises(DataError, match="truncated last line") as info:
        load_vicon(write_file(tmp_path, "t.txt", text[: len(text) - 300]))
    assert info.value.where == "line 30"


def _loads_or_data_error(path, **kwargs):
    try:
        rec = load_vicon(path, **kwargs)
    except DataError:
        return
    assert rec.frames.shape[2] == 3 and np.all(np.isfinite(rec.frames))


@settings(max_examples=50, deadline=None)
@given(st.binary(max_size=3000))
def test_random_bytes(scratch, data):
    _loads_or_data_error(write_file(scratch, "r.txt", data))


@pytest.mark.skipif(not E1B1.exists(), reason="KERAAL Vicon sample absent (shared data folder)")
@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0))
def test_truncated_prefixes_of_a_sample(scratch, fraction):
    data = E1B1.read_bytes()
    _loads_or_data_error(write_file(scratch, "p.txt", data[: int(len(data) * fraction)]))


@settings(max_examples=50, deadline=None)
@given(st.integers(1, 20).flatmap(lambda t: arrays(
    np.float64, (t, 119), elements=st.one_of(st.just(0.0), st.floats(allow_nan=True, allow_infinity=True)))))
def test_random_numeric_tables(scratch, table):
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in table) + "\n"
    _loads_or_data_error(write_file(scratch, "t.txt", text), min_frames=1)
