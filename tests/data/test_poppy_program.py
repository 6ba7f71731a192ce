"""KERAAL Poppy programs: mov keyframes, exo assembly and timing, bad ids, random input."""
from __future__ import annotations

import json
import logging

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rehabgp_plugins.poppy_humanoid.program import keyframe_period, load_exo, load_mov
from rehabgp.errors import DataError
from rehabgp.robots import load_robot

from .conftest import KERAAL, keraal_files, need, write_file

MOVS = keraal_files("poppyMovements/mov/*.json")
EXOS = keraal_files("poppyMovements/exo/*.json")
MOV_DIR = KERAAL / "poppyMovements" / "mov"
MOTORS = load_robot("poppy_humanoid", head=True).motor_names


def write_program(root, movs: dict[str, dict], exo: dict) -> object:
    (root / "mov").mkdir(parents=True, exist_ok=True)
    (root / "exo").mkdir(parents=True, exist_ok=True)
    for name, doc in movs.items():
        (root / "mov" / f"{name}.json").write_text(json.dumps(doc))
    path = root / "exo" / "program.json"
    path.write_text(json.dumps(exo))
    return path


def test_keyframe_period():
    assert keyframe_period(5) == pytest.approx(0.22)
    assert keyframe_period(1) == pytest.approx(0.44 / 1.2)
    assert keyframe_period(10) == pytest.approx(0.44 / 3.0)


def test_every_mov_sample_loads(keraal):
    assert len(MOVS) == 15
    for path in MOVS:
        rec = load_mov(path)
        assert rec.kind == "robot" and rec.names == MOTORS
        assert rec.fps == pytest.approx(1 / 0.22)
        assert rec.n_frames == rec.metadata["keyframes"] == rec.metadata["nb_temps"]
        assert np.all(np.isfinite(rec.frames))


def test_mov_ids_map_to_spec_motors(keraal):
    path = need(MOV_DIR / "cacheTeteOuvreB.json")
    doc = json.loads(path.read_text())
    rec = load_mov(path)
    spec = load_robot("poppy_humanoid", head=True)
    for motor_id, angle in doc["1"].items():
        assert rec.frames[0, rec.index(spec.id_to_motor[int(motor_id)])] == pytest.approx(angle)
    assert rec.metadata["exercise"] == "CTK" and rec.metadata["part_speed"] == {"bras_gauche": 0.2, "bras_droit": 0.2}


def test_sparse_keyframes_ramp_linear_or_hold(tmp_path):
    doc = {"1": {"31": 0.0, "41": 10.0}, "2": {"41": 20.0}, "3": {"31": 4.0, "41": 30.0}, "5": {"31": 8.0},
           "nb_temps": 5}
    path = write_file(tmp_path, "m.json", json.dumps(doc))
    motors = ["abs_y", "l_shoulder_y"]
    rec = load_mov(path, motors=motors)  # no speed: every part reaches a command in one keyframe
    assert rec.n_frames == 5
    assert np.allclose(rec.frames[:, 0], [0, 0, 4, 4, 8]) and np.allclose(rec.frames[:, 1], [10, 20, 30, 30, 30])
    assert np.allclose(load_mov(path, motors=motors, gaps="linear").frames[:, 0], [0, 2, 4, 6, 8])
    assert np.allclose(load_mov(path, motors=motors, gaps="hold").frames[:, 0], [0, 0, 4, 4, 8])
    with pytest.raises(DataError, match="gaps"):
        load_mov(path, gaps="spline")


def test_part_speed_sets_the_ramp(tmp_path):
    # colonne (ids 31-35) at speed 0.4: commanded every second keyframe, moving over two
    doc = {"speed": {"colonne": 0.4, "bras_gauche": 0.2}, "1": {"31": 0.0, "41": 0.0}, "3": {"31": 4.0},
           "5": {"31": 8.0}, "6": {"41": 10.0}, "10": {"31": 0.0}}
    rec = load_mov(write_file(tmp_path, "m.json", json.dumps(doc)), motors=["abs_y", "l_shoulder_y"])
    assert np.allclose(rec.frames[:, 0], [0, 2, 4, 6, 8, 8, 8, 8, 4, 0])  # held, then two-keyframe ramps
    assert np.allclose(rec.frames[:, 1], [0, 0, 0, 0, 0, 10, 10, 10, 10, 10])


def test_first_commands_backfill_and_never_commanded_motors_warn(tmp_path, caplog):
    doc = {"1": {"41": 10.0}, "2": {"41": 11.0, "31": 5.0}}
    path = write_file(tmp_path, "m.json", json.dumps(doc))
    # the loader's own logger: another test or script may have quietened it in this process
    with caplog.at_level(logging.WARNING, logger="rehabgp_plugins.poppy_humanoid.program"):
        rec = load_mov(path, motors=["abs_y", "l_shoulder_y", "head_z"], initial={"head_z": 7.0})
    assert np.allclose(rec.frames[:, 0], [5, 5]) and np.allclose(rec.frames[:, 2], [7, 7])
    assert not any("never commanded" in r.getMessage() for r in caplog.records)
    with caplog.at_level(logging.WARNING, logger="rehabgp_plugins.poppy_humanoid.program"):
        rec = load_mov(path, motors=["abs_y", "head_y"])
    assert np.allclose(rec.frames[:, 1], 0.0)
    assert any("never commanded" in r.getMessage() and "head_y" in r.getMessage() for r in caplog.records)


def test_wrists_are_skipped_with_one_warning_per_file(keraal, caplog):
    path = need(MOV_DIR / "cacheTeteBras.json")
    with caplog.at_level(logging.WARNING, logger="rehabgp_plugins.poppy_humanoid.program"):
        rec = load_mov(path)
    wrist = [r for r in caplog.records if "wrist" in r.getMessage()]
    assert len(wrist) == 1 and str(path) in wrist[0].getMessage()
    assert rec.metadata["skipped_wrist_ids"] == [45, 46, 55, 56]


def test_unknown_motor_id_names_file_keyframe_and_id(tmp_path):
    path = write_file(tmp_path, "m.json", json.dumps({"1": {"31": 1.0}, "2": {"31": 2.0, "99": 3.0}}))
    with pytest.raises(DataError) as info:
        load_mov(path)
    msg = str(info.value)
    assert str(path) in msg and "keyframe 2" in msg and "99" in msg and "unknown motor id" in msg
    with pytest.raises(DataError, match="keyframe 1, motor id abs"):
        load_mov(write_file(tmp_path, "n.json", json.dumps({"1": {"abs": 1.0}})))
    with pytest.raises(DataError, match="keyframe 1, motor id 31: expected an angle"):
        load_mov(write_file(tmp_path, "o.json", json.dumps({"1": {"31": "up"}})))


def test_leg_ids_are_ignored_not_refused(tmp_path):
    rec = load_mov(write_file(tmp_path, "m.json", json.dumps({"1": {"31": 1.0, "13": 5.0}})))
    assert rec.metadata["ignored_motors"] == ["l_hip_y"]


@pytest.mark.parametrize("document, message", [
    ({"speed": {}, "nb_temps": 0}, "expected keyframes '1'..'N'"),
    ({"nb_fichiers": 1, "fichier1": {}}, "an exo file? use load_exo"),
    ({"1": [1, 2]}, "keyframe 1"),
    ({"0": {"31": 1.0}}, "keyframe 0"),
    ([1, 2], "Poppy mov"),
])
def test_not_a_mov(tmp_path, document, message):
    with pytest.raises(DataError, match=message.replace("?", r"\?").replace(".", r"\.")):
        load_mov(write_file(tmp_path, "m.json", json.dumps(document)))


def test_vitesse_is_checked(tmp_path):
    path = write_file(tmp_path, "m.json", json.dumps({"1": {"31": 1.0}}))
    assert load_mov(path, vitesse=10).fps == pytest.approx(1 / keyframe_period(10))
    with pytest.raises(DataError, match="vitesse"):
        load_mov(path, vitesse=0)


def test_exo_samples_assemble_with_the_documented_timing(keraal):
    assert len(EXOS) == 3
    for path in EXOS:
        doc = json.loads(path.read_text())
        rec = load_exo(path, fps=30.0)
        entries = [doc[f"fichier{i}"] for i in range(1, doc["nb_fichiers"] + 1)]
        expected = 0.0
        for entry in entries:
            n = json.loads((MOV_DIR / f"{entry['namefile']}.json").read_text())["nb_temps"]
            expected += n * keyframe_period(entry["vitesse"]) + entry["pause"]
        assert rec.metadata["duration"] == pytest.approx(expected)
        assert expected - 1 / 30 < rec.duration <= expected + 1e-9
        segments = rec.metadata["segments"]
        assert [s["name"] for s in segments] == [e["namefile"] for e in entries]  # ordered by number
        assert segments[0]["start"] == 0.0 and segments[-1]["end"] == pytest.approx(expected)
        for a, b in zip(segments, segments[1:]):
            assert b["start"] == pytest.approx(a["end"])
        # nb_temps counts keyframes and pause seconds
        assert doc["nb_temps"] == sum(s["keyframes"] + s["pause"] for s in segments)
        assert rec.names == MOTORS and rec.fps == 30.0 and np.all(np.isfinite(rec.frames))
        assert rec.metadata["cues"] and rec.metadata["exercise"] in {"CTK", "ELK", "RTK"}


def test_exo_holds_the_last_pose_during_pauses_and_reaches_each_keyframe(tmp_path):
    mov_a = {"1": {"31": 0.0}, "2": {"31": 10.0}}
    mov_b = {"1": {"31": 20.0}, "2": {"31": 30.0}, "3": {"31": 40.0}}
    exo = {"nb_fichiers": 2, "fichier2": {"namefile": "b", "vitesse": 5, "pause": 0},
           "fichier1": {"namefile": "a", "vitesse": 5, "pause": 1.0}, "type": "exo"}
    path = write_program(tmp_path, {"a": mov_a, "b": mov_b}, exo)
    rec = load_exo(path, fps=100.0, motors=["abs_y"])
    p = keyframe_period(5)
    assert rec.metadata["duration"] == pytest.approx(2 * p + 1.0 + 3 * p)
    seg_a, seg_b = rec.metadata["segments"]
    assert (seg_a["name"], seg_b["name"]) == ("a", "b")
    assert seg_a["motion_end"] == pytest.approx(2 * p) and seg_b["start"] == pytest.approx(2 * p + 1.0)

    def at(t):
        return float(np.interp(t, rec.times, rec.frames[:, 0]))

    assert at(p) == pytest.approx(0.0, abs=1e-6) and at(2 * p) == pytest.approx(10.0, abs=0.5)
    assert at(2 * p + 0.5) == pytest.approx(10.0) and at(2 * p + 1.0) == pytest.approx(10.0, abs=0.5)
    assert at(seg_b["start"] + p) == pytest.approx(20.0, abs=0.5)
    assert rec.frames[-1, 0] == pytest.approx(40.0, abs=0.5)


def test_exo_errors_name_the_entry(tmp_path):
    movs = {"a": {"1": {"31": 0.0}}}
    path = write_program(tmp_path / "p1", movs, {"nb_fichiers": 1, "fichier1": {"namefile": "gone", "vitesse": 5,
                                                                                 "pause": 0}})
    with pytest.raises(DataError, match="fichier1/namefile"):
        load_exo(path)
    path = write_program(tmp_path / "p2", movs, {"nb_fichiers": 2, "fichier1": {"namefile": "a", "vitesse": 5,
                                                                                 "pause": 0}})
    with pytest.raises(DataError, match="nb_fichiers"):
        load_exo(path)
    path = write_program(tmp_path / "p3", movs, {"fichier1": {"namefile": "a", "vitesse": 11, "pause": 0}})
    with pytest.raises(DataError, match="fichier1/vitesse"):
        load_exo(path)
    path = write_program(tmp_path / "p4", movs, {"fichier1": {"namefile": "a", "vitesse": 5}})
    with pytest.raises(DataError, match="fichier1/pause"):
        load_exo(path)
    path = write_program(tmp_path / "p5", movs, {"fichier1": {"namefile": "../mov/a", "vitesse": 5, "pause": 0}})
    with pytest.raises(DataError, match="without folders"):
        load_exo(path)
    path = write_program(tmp_path / "p6", {"a": {"1": {"77": 0.0}}},
                         {"fichier1": {"namefile": "a", "vitesse": 5, "pause": 0}})
    with pytest.raises(DataError, match=r"a\.json:keyframe 1, motor id 77"):
        load_exo(path)
    with pytest.raises(DataError, match="a mov file\\? use load_mov"):
        load_exo(tmp_path / "p6" / "mov" / "a.json")


def test_exo_mov_dir_can_be_given(tmp_path):
    path = write_program(tmp_path / "p", {"a": {"1": {"31": 3.0}}},
                         {"fichier1": {"namefile": "a", "vitesse": 5, "pause": 0}})
    moved = tmp_path / "elsewhere"
    (tmp_path / "p" / "mov").rename(moved)
    with pytest.raises(DataError):
        load_exo(path)
    rec = load_exo(path, mov_dir=moved, motors=["abs_y"])
    assert np.allclose(rec.frames, 3.0)


JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-10, 10**6) | st.floats() | st.text(max_size=5),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=5), children, max_size=3),
    max_leaves=12)


def _loads_or_data_error(loader, path, **kwargs):
    try:
        rec = loader(path, **kwargs)
    except DataError:
        return
    assert rec.kind == "robot" and np.all(np.isfinite(rec.frames))


@settings(max_examples=50, deadline=None)
@given(st.binary(max_size=1000), st.sampled_from([load_mov, load_exo]))
def test_random_bytes(scratch, data, loader):
    _loads_or_data_error(loader, write_file(scratch, "r.json", data))


@settings(max_examples=50, deadline=None)
@given(st.dictionaries(st.one_of(st.integers(0, 40).map(str), st.sampled_from(["speed", "nb_temps", "x"])),
                       st.one_of(JSON, st.dictionaries(st.sampled_from(["31", "41", "45", "99", "x", "54"]),
                                                       st.one_of(st.floats(), st.integers(), st.text(max_size=2)),
                                                       max_size=4)), max_size=6))
def test_random_movs(scratch, doc):
    _loads_or_data_error(load_mov, write_file(scratch, "m.json", json.dumps(doc)))


@settings(max_examples=50, deadline=None)
@given(st.dictionaries(st.sampled_from(["nb_fichiers", "fichier1", "fichier2", "fichier3", "type"]),
                       st.one_of(JSON, st.fixed_dictionaries({
                           "namefile": st.sampled_from(["a", "b", "../a", ""]),
                           "vitesse": st.one_of(st.integers(-1, 12), st.floats()),
                           "pause": st.one_of(st.integers(-1, 3), st.floats())})), max_size=4))
def test_random_exos(tmp_path_factory, doc):
    root = tmp_path_factory.mktemp("exo")
    path = write_program(root, {"a": {"1": {"31": 1.0}, "3": {"41": 2.0}}, "b": {"2": {"52": 5.0}}}, doc)
    _loads_or_data_error(load_exo, path)


@pytest.mark.skipif(not MOV_DIR.is_dir(), reason="KERAAL Poppy programs absent (shared data folder)")
@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0))
def test_truncated_prefixes_of_a_sample(scratch, fraction):
    data = (MOV_DIR / "etirementLatGTRev.json").read_bytes()
    _loads_or_data_error(load_mov, write_file(scratch, "p.json", data[: int(len(data) * fraction)]))
