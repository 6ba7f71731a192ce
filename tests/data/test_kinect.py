"""Kinect v2 text files: the samples, every malformed input, repair, round trip, random input."""
from __future__ import annotations

import logging

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from rehabgp.data.kinect import load_kinect, parse_kinect_frame, parse_kinect_line, save_kinect
from rehabgp.data.recording import Recording
from rehabgp.errors import DataError, OutputExistsError
from rehabgp.spaces.kinect import KINECT_V2_END_JOINTS, KINECT_V2_JOINTS

from .conftest import KERAAL, keraal_files, need, smooth_skeleton, table_text, write_file

SAMPLES = keraal_files("group3/kinect/*.txt")
CTK = KERAAL / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt"


def kinect_rows(n_frames: int = 40, seed: int = 0, orientations: bool = True) -> np.ndarray:
    pos = smooth_skeleton(n_frames, 25, seed)
    if not orientations:
        return pos.reshape(n_frames, -1)
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (n_frames, 25, 1))
    return np.concatenate([pos, quat], axis=2).reshape(n_frames, -1)


def test_samples_load(keraal):
    assert SAMPLES, "no Kinect samples"
    for path in SAMPLES:
        rec = load_kinect(path)
        assert rec.kind == "skeleton" and rec.names == KINECT_V2_JOINTS
        assert rec.frames.shape[1:] == (25, 3) and rec.n_frames > 150
        assert rec.fps == 30.0
        assert np.all(np.isfinite(rec.frames))
        # y up: the head above the spine base, the subject about 3 m from the camera
        assert np.all(rec.frames[:, 3, 1] > rec.frames[:, 0, 1])
        assert 2.0 < np.median(rec.frames[:, 0, 2]) < 4.0
        assert rec.orientations.shape == (rec.n_frames, 25, 4)
        ends = [KINECT_V2_JOINTS.index(j) for j in KINECT_V2_END_JOINTS]
        others = [i for i in range(25) if i not in ends]
        assert np.all(np.isnan(rec.orientations[:, ends]))
        norms = np.linalg.norm(rec.orientations[:, others], axis=-1)
        assert np.allclose(norms, 1.0, atol=1e-3)
        assert rec.metadata["exercise"] in {"CTK", "ELK", "RTK"} and rec.metadata["label"] == "correct"
        assert rec.metadata["repair"]["n_missing"] == 0


def test_streaming_parse_matches_the_loader(keraal):
    rec = load_kinect(need(CTK))
    lines = CTK.read_text().splitlines()
    for i in (0, 50, len(lines) - 1):
        assert np.array_equal(parse_kinect_frame(lines[i], CTK, i + 1), rec.frames[i])
    pos, ori = parse_kinect_line(lines[0], CTK, 1)
    assert pos.shape == (25, 3) and ori.shape == (25, 4)


def test_positions_only_layout(tmp_path):
    rows = kinect_rows(20, orientations=False)
    path = write_file(tmp_path, "k.txt", table_text(rows, crlf=True))
    rec = load_kinect(path)
    assert rec.orientations is None
    assert np.allclose(rec.frames, rows.reshape(20, 25, 3), atol=1e-6)


def test_wrong_column_count_names_file_line_and_expectation(tmp_path):
    rows = [" ".join(f"{v:.6f}" for v in r) for r in kinect_rows(20)]
    rows[2] = rows[2].rsplit(" ", 1)[0]  # 174 values
    path = write_file(tmp_path, "bad.txt", "\n".join(rows) + "\n")
    with pytest.raises(DataError) as info:
        load_kinect(path)
    msg = str(info.value)
    assert str(path) in msg and "line 3" in msg and "175" in msg and "174" in msg
    assert info.value.where == "line 3" and info.value.path == str(path)


def test_other_layout_than_the_first_line(tmp_path):
    rows = [" ".join(f"{v:.6f}" for v in r) for r in kinect_rows(20)]
    rows[5] = " ".join(f"{v:.6f}" for v in kinect_rows(1, orientations=False)[0])
    path = write_file(tmp_path, "mixed.txt", "\n".join(rows) + "\n")
    with pytest.raises(DataError, match=r"line 6.*expected 175 values like the lines before, got 75"):
        load_kinect(path)


def test_non_numeric_token(tmp_path):
    rows = [" ".join(f"{v:.6f}" for v in r) for r in kinect_rows(20)]
    tokens = rows[7].split()
    tokens[10] = "0.12x"
    rows[7] = " ".join(tokens)
    path = write_file(tmp_path, "nan.txt", "\n".join(rows) + "\n")
    with pytest.raises(DataError) as info:
        load_kinect(path)
    assert "line 8" in str(info.value) and "'0.12x'" in str(info.value) and "value 11" in str(info.value)


@pytest.mark.parametrize("text", ["", "\n\n", "   \r\n"])
def test_empty_file(tmp_path, text):
    path = write_file(tmp_path, "empty.txt", text)
    with pytest.raises(DataError, match="empty file") as info:
        load_kinect(path)
    assert str(path) in str(info.value)


def test_truncated_last_line(keraal, tmp_path):
    data = need(CTK).read_bytes()
    cut = data[: len(data) - 700]  # in the middle of the last line
    path = write_file(tmp_path, "cut.txt", cut)
    n_lines = cut.count(b"\n") + 1
    with pytest.raises(DataError, match="truncated last line") as info:
        load_kinect(path)
    assert info.value.where == f"line {n_lines}" and str(path) in str(info.value)


def test_blank_line_inside(tmp_path):
    rows = [" ".join(f"{v:.6f}" for v in r) for r in kinect_rows(20)]
    rows.insert(4, "")
    path = write_file(tmp_path, "blank.txt", "\n".join(rows) + "\n")
    with pytest.raises(DataError, match="line 5"):
        load_kinect(path)


def test_zeros_and_nans_are_repaired_and_counted(tmp_path, caplog):
    truth = kinect_rows(40)
    rows = truth.copy().reshape(40, 25, 7)
    rows[10:13, 5, :3] = 0.0  # untracked elbow for 3 frames
    rows[20, 7, :3] = np.nan  # a NaN hand
    path = write_file(tmp_path, "holes.txt", table_text(rows.reshape(40, -1)))
    with caplog.at_level(logging.WARNING, logger="rehabgp.data"):
        rec = load_kinect(path)
    report = rec.metadata["repair"]
    assert isinstance(report, dict)
    assert report["n_missing"] == 4 and report["n_repaired"] == 4 and report["n_frames_dropped"] == 0
    assert rec.n_frames == 40 and np.all(np.isfinite(rec.frames))
    assert np.allclose(rec.frames, truth.reshape(40, 25, 7)[:, :, :3], atol=2e-3)
    assert any("4 missing joint samples" in r.getMessage() for r in caplog.records)


def test_long_gap_drops_frames_and_too_few_frames_are_refused(tmp_path):
    rows = kinect_rows(40).reshape(40, 25, 7)
    rows[5:30, 2, :3] = 0.0  # 25 frames > max_gap 15
    path = write_file(tmp_path, "gap.txt", table_text(rows.reshape(40, -1)))
    rec = load_kinect(path)
    assert rec.n_frames == 15 and rec.metadata["repair"]["n_frames_dropped"] == 25
    assert rec.orientations.shape[0] == 15
    with pytest.raises(DataError, match="usable frames"):
        load_kinect(path, min_frames=20)
    short = write_file(tmp_path, "short.txt", table_text(kinect_rows(5)))
    with pytest.raises(DataError, match="need at least 10"):
        load_kinect(short)
    assert load_kinect(short, min_frames=1).n_frames == 5


def test_repair_off_keeps_the_zeros(tmp_path):
    rows = kinect_rows(20).reshape(20, 25, 7)
    rows[3, 4, :3] = 0.0
    rec = load_kinect(write_file(tmp_path, "z.txt", table_text(rows.reshape(20, -1))), repair=False)
    assert np.all(rec.frames[3, 4] == 0.0) and rec.metadata["repair"]["n_missing"] == 1


def test_round_trip_with_and_without_orientations(keraal, tmp_path):
    rec = load_kinect(need(CTK))
    out = save_kinect(rec, tmp_path / "out" / "copy.txt")
    back = load_kinect(out)
    assert np.allclose(back.frames, rec.frames, atol=1e-6)
    assert np.allclose(back.orientations, rec.orientations, atol=1e-6, equal_nan=True)
    assert [p.name for p in out.parent.iterdir()] == ["copy.txt"]  # no temporary left behind
    with pytest.raises(OutputExistsError):
        save_kinect(rec, out)
    save_kinect(rec, out, overwrite=True, orientations=False)
    assert load_kinect(out).orientations is None


def test_save_reorders_joints_and_refuses_other_skeletons(tmp_path):
    frames = smooth_skeleton(12, 25)
    rec = Recording(frames[:, ::-1], 30.0, KINECT_V2_JOINTS[::-1])
    back = load_kinect(save_kinect(rec, tmp_path / "r.txt"))
    assert np.allclose(back.frames, frames, atol=1e-6) and back.names == KINECT_V2_JOINTS
    with pytest.raises(DataError, match="lacks"):
        save_kinect(rec.select(KINECT_V2_JOINTS[:10]), tmp_path / "s.txt")


def test_missing_file():
    with pytest.raises(DataError, match="file not found"):
        load_kinect("/nonexistent/kinect.txt")


def _loads_or_data_error(path, **kwargs):
    try:
        rec = load_kinect(path, **kwargs)
    except DataError:
        return None
    assert rec.frames.shape[2] == 3 and set(rec.names) <= set(KINECT_V2_JOINTS)
    # joints never tracked in the whole file are dropped, and listed
    assert len(rec.names) + len(rec.metadata["repair"]["dropped_joints"]) == 25
    return rec


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=3000))
def test_random_bytes_load_or_raise_data_error(scratch, data):
    _loads_or_data_error(write_file(scratch, "r.txt", data))


@pytest.mark.skipif(not CTK.exists(), reason="KERAAL Kinect sample absent (shared data folder)")
@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0))
def test_truncated_prefixes_of_a_sample(scratch, fraction):
    data = CTK.read_bytes()
    _loads_or_data_error(write_file(scratch, "p.txt", data[: int(len(data) * fraction)]))


@settings(max_examples=50, deadline=None)
@given(st.integers(1, 25).flatmap(lambda t: arrays(
    np.float64, (t, 25 * 7),
    elements=st.one_of(st.just(0.0), st.just(np.nan), st.floats(-5, 5), st.floats(allow_nan=True)))))
def test_random_numeric_tables(scratch, table):
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in table) + "\n"
    rec = _loads_or_data_error(write_file(scratch, "t.txt", text), min_frames=1)
    if rec is not None:
        assert np.all(np.isfinite(rec.frames))
