"""pypot Move JSON: write, read back, check, resample; and pypot's own Move/MovePlayer read our files."""
from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rehabgp.data.move import load_move, save_move
from rehabgp.data.recording import Recording
from rehabgp.errors import DataError, OutputExistsError

from .conftest import write_file

MOTORS = ["abs_y", "abs_x", "l_shoulder_y", "r_elbow_y", "head_z"]


def angles(n: int = 25) -> np.ndarray:
    t = np.arange(n)[:, None] / 10.0
    return 10.0 * np.sin(t + np.arange(len(MOTORS))[None, :]) + 5.0


def test_round_trip_bare_angles(tmp_path):
    a = angles()
    path = save_move(a, MOTORS, tmp_path / "m.json", fps=10.0)
    rec = load_move(path)
    assert rec.kind == "robot" and rec.names == MOTORS and rec.fps == 10.0
    assert np.allclose(rec.frames, a) and rec.metadata["resampled"] is False
    d = json.loads(path.read_text())
    keys = list(d["positions"])
    assert float(keys[0]) == 0.0 and np.allclose(np.diff([float(k) for k in keys]), 0.1)
    assert all(list(frame) == MOTORS for frame in d["positions"].values())
    assert all(v[1] == 0.0 for frame in d["positions"].values() for v in frame.values())


def test_round_trip_recording_with_selection(tmp_path):
    rec = Recording(angles(), 30.0, MOTORS, kind="robot")
    back = load_move(save_move(rec, None, tmp_path / "a.json"))
    assert back.fps == 30.0 and np.allclose(back.frames, rec.frames)
    sub = load_move(save_move(rec, ["head_z", "abs_y"], tmp_path / "b.json", fps=15.0))
    assert sub.names == ["head_z", "abs_y"] and sub.fps == 15.0
    assert np.allclose(sub.frames, rec.frames[:, [4, 0]])


def test_save_refuses_overwrite_and_bad_input(tmp_path):
    path = save_move(angles(), MOTORS, tmp_path / "m.json")
    with pytest.raises(OutputExistsError):
        save_move(angles(), MOTORS, path)
    save_move(angles(5), MOTORS, path, overwrite=True)
    assert load_move(path).n_frames == 5
    with pytest.raises(DataError, match="shape"):
        save_move(angles()[:, :3], MOTORS, tmp_path / "x.json")
    bad = angles()
    bad[3, 1] = np.nan
    with pytest.raises(DataError, match="non-finite"):
        save_move(bad, MOTORS, tmp_path / "y.json")
    with pytest.raises(DataError, match="skeleton"):
        save_move(Recording(np.ones((3, 2, 3)), 30.0, ["a", "b"]), None, tmp_path / "z.json")


def test_pypot_move_load_reads_the_same_positions(tmp_path):
    pypot_move = pytest.importorskip("pypot.primitive.move")
    a = angles()
    path = save_move(a, MOTORS, tmp_path / "m.json", fps=20.0)
    with open(path) as f:
        move = pypot_move.Move.load(f)
    assert move.framerate == 20.0 and len(move.positions()) == a.shape[0]
    for t, (key, frame) in enumerate(move.positions().items()):
        assert float(key) == pytest.approx(t / 20.0)
        assert [frame[m][0] for m in MOTORS] == pytest.approx(list(a[t]))
    # pypot interpolates between keyframes by time
    mid = move.positions()[0.5 / 20.0]
    assert float(mid["abs_y"][0]) == pytest.approx((a[0, 0] + a[1, 0]) / 2)


def test_pypot_plays_it_on_a_dummy_poppy_humanoid(tmp_path):
    pypot_move = pytest.importorskip("pypot.primitive.move")
    # pypot.creatures.PoppyHumanoid exists only if pypot.creatures is imported before poppy_humanoid
    PoppyHumanoid = pytest.importorskip("poppy_humanoid", reason="poppy-humanoid not installed").PoppyHumanoid

    a = np.linspace(0.0, 10.0, 8)[:, None] * np.array([[1.0, -1.0, 2.0, 0.5, 3.0]])
    path = save_move(a, MOTORS, tmp_path / "play.json", fps=20.0)  # 0.4 s
    robot = PoppyHumanoid(simulator="dummy")
    try:
        player = pypot_move.MovePlayer(robot, move_filename=str(path))
        player.start()
        player.wait_to_stop()
        goals = [getattr(robot, m).goal_position for m in MOTORS]
    finally:
        robot.close()
    assert goals == pytest.approx(list(a[-1]), abs=1.0)


def write_json(folder, document) -> object:
    return write_file(folder, "m.json", json.dumps(document))


def test_values_as_numbers_or_pairs(tmp_path):
    rec = load_move(write_json(tmp_path, {"framerate": 2, "positions": {
        "0.0": {"a": 1.0, "b": [2.0, 0.5]}, "0.5": {"b": [3.0], "a": 4}}}))
    assert rec.names == ["a", "b"] and np.allclose(rec.frames, [[1, 2], [4, 3]])


def test_uneven_timestamps_are_resampled_and_said(tmp_path):
    times = [0.0, 0.09, 0.21, 0.30, 0.41]
    rec = load_move(write_json(tmp_path, {"framerate": 10, "positions": {
        repr(t): {"a": [t * 100, 0.0]} for t in times}}))
    assert rec.metadata["resampled"] is True and rec.metadata["original_frames"] == 5
    assert rec.n_frames == 5 and np.allclose(rec.frames[:, 0], [0, 10, 20, 30, 40])


def test_tiny_float_error_is_tolerated_and_offset_removed(tmp_path):
    keys = {repr(1.0 + k / 30 + 1e-9 * (-1) ** k): {"a": [float(k), 0]} for k in range(10)}
    rec = load_move(write_json(tmp_path, {"framerate": 30, "positions": keys}))
    assert rec.metadata["resampled"] is False and rec.metadata["t0"] == pytest.approx(1.0)
    assert np.allclose(rec.frames[:, 0], np.arange(10))


@pytest.mark.parametrize("document, message", [
    ({"positions": {"0": {"a": 1}}}, "framerate"),
    ({"framerate": 0, "positions": {"0": {"a": 1}}}, "framerate: expected a positive frame rate"),
    ({"framerate": "fast", "positions": {"0": {"a": 1}}}, "framerate: expected a positive number"),
    ({"framerate": 10}, "'positions'"),
    ({"framerate": 10, "positions": {}}, "positions: expected 'positions' to be a non-empty object"),
    ({"framerate": 10, "positions": {"zero": {"a": 1}}}, "positions/zero: expected a time in seconds"),
    ({"framerate": 10, "positions": {"0.2": {"a": 1}, "0.1": {"a": 2}}}, "positions/0.1: timestamps must increase"),
    ({"framerate": 10, "positions": {"0": {"a": 1}, "0.1": {"b": 2}}}, "positions/0.1: every frame must hold"),
    ({"framerate": 10, "positions": {"0": {"a": [1, 2, 3]}}}, "positions/0/a: expected [position, speed]"),
    ({"framerate": 10, "positions": {"0": {"a": "up"}}}, "positions/0/a: expected [position, speed]"),
    ({"framerate": 10, "positions": {"0": {}}}, "positions/0: expected a non-empty object"),
    ({"framerate": 1, "positions": {"0": {"a": 1}, "1e12": {"a": 2}}}, "too sparse"),
    ({"positions": {"1.0": {"Nose": [0.1, 0.2]}}}, "framerate"),  # an OpenPose file
    ([], "pypot Move"),
])
def test_malformed_moves_name_the_key(tmp_path, document, message):
    path = write_json(tmp_path, document)
    with pytest.raises(DataError) as info:
        load_move(path)
    assert message in str(info.value) and str(path) in str(info.value)


JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=6),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=6), children, max_size=3),
    max_leaves=15)


def _loads_or_data_error(path):
    try:
        rec = load_move(path)
    except DataError:
        return
    assert rec.kind == "robot" and np.all(np.isfinite(rec.frames))


@settings(max_examples=50, deadline=None)
@given(st.binary(max_size=1000))
def test_random_bytes(scratch, data):
    _loads_or_data_error(write_file(scratch, "r.json", data))


@settings(max_examples=50, deadline=None)
@given(st.one_of(st.integers(-5, 100), st.floats(), st.text(max_size=3)),
       st.dictionaries(st.one_of(st.floats(0, 5).map(repr), st.text(max_size=4)),
                       st.dictionaries(st.sampled_from(["a", "b"]), JSON, max_size=2), max_size=6))
def test_random_moves(scratch, framerate, positions):
    _loads_or_data_error(write_file(scratch, "m.json", json.dumps({"framerate": framerate, "positions": positions})))


@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0))
def test_truncated_prefixes_of_a_written_move(scratch, fraction):
    path = write_file(scratch, "full.json", b"")
    path.unlink()
    data = save_move(angles(), MOTORS, path).read_bytes()
    _loads_or_data_error(write_file(scratch, "p.json", data[: int(len(data) * fraction)]))
