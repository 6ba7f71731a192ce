"""A KERAAL folder as a paired source (rehabgp.data.keraal)."""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest

from rehabgp.data import Recording, save_kinect
from rehabgp.data.keraal import KeraalSource, index_keraal
from rehabgp.errors import ConfigError, DataError
from rehabgp.spaces.kinect import KINECT_V2_JOINTS

from .conftest import smooth_skeleton


def _programs(root: Path) -> None:
    """Small exo programs of CTK, ELK and RTK (one mov each) in the dataset's layout."""
    (root / "poppyMovements" / "exo").mkdir(parents=True)
    (root / "poppyMovements" / "mov").mkdir(parents=True)
    for k, (exo, mov) in enumerate([("cacheTeteKine", "cacheTeteBras"), ("etirementLaterauxKine", "etirementLatGT"),
                                    ("rotationTroncKine", "rotationTroncG")]):
        keys = {str(i): {"41": 10.0 * i + k, "51": -5.0 * i, "31": 2.0} for i in range(1, 9)}
        (root / "poppyMovements" / "mov" / f"{mov}.json").write_text(json.dumps({**keys, "nb_temps": 8}))
        doc = {"nb_fichiers": 1, "fichier1": {"namefile": mov, "vitesse": 5, "pause": 1}}
        (root / "poppyMovements" / "exo" / f"{exo}.json").write_text(json.dumps(doc))


@pytest.fixture(scope="module")
def fake_root(tmp_path_factory) -> Path:
    """A KERAAL-like tree with every group: small programs, small synthetic Kinect files."""
    root = tmp_path_factory.mktemp("keraal")
    _programs(root)
    names = {
        "group3/kinect": ["G3-Kinect-CTK-P1T1-Unknown-C-0.txt", "G3-Kinect-CTK-P1T2-Unknown-E2B1-0.txt"],
        "group2A/kinect/ELK": ["G2A-Kinect-ELK-S1-Brest-029.txt"],
        "group1A/kinect/CTK": ["G1A-Kinect-R1-Brest-022.txt"],          # exercise from the folder
        "group1B/kinect": ["G1B-Kinect-RTK-R2-Brest-023.txt", "notes.md"],
        "group3/vicon": ["G3-Vicon-CTK-P1T1-Unknown-C-0.txt"],
    }
    for k, (folder, files) in enumerate(sorted(names.items())):
        (root / folder).mkdir(parents=True)
        for j, name in enumerate(files):
            if name.endswith(".txt") and "Kinect" in name:
                rec = Recording(smooth_skeleton(30, len(KINECT_V2_JOINTS), seed=10 * k + j), 30.0, KINECT_V2_JOINTS)
                save_kinect(rec, root / folder / name)
            else:
                (root / folder / name).write_text("not a recording\n")
    return root


def test_index_roles_labels_and_filters(fake_root):
    entries = index_keraal(fake_root)
    by_name = {e.path.name: e for e in entries}
    assert sorted(by_name) == ["G1A-Kinect-R1-Brest-022.txt", "G1B-Kinect-RTK-R2-Brest-023.txt",
                               "G2A-Kinect-ELK-S1-Brest-029.txt", "G3-Kinect-CTK-P1T1-Unknown-C-0.txt",
                               "G3-Kinect-CTK-P1T2-Unknown-E2B1-0.txt"]
    g1a = by_name["G1A-Kinect-R1-Brest-022.txt"]
    assert (g1a.exercise, g1a.role, g1a.split, g1a.label) == ("CTK", "patient", "test", "unlabelled")
    g2a = by_name["G2A-Kinect-ELK-S1-Brest-029.txt"]
    assert (g2a.role, g2a.split, g2a.group) == ("therapist", "train", "G2A")
    g3 = by_name["G3-Kinect-CTK-P1T2-Unknown-E2B1-0.txt"]
    assert (g3.label, g3.subject, g3.role) == ("E2B1", "P1T2", "therapist")
    assert {e.path.name for e in index_keraal(fake_root, groups=["3"], labels=["correct"])} == \
        {"G3-Kinect-CTK-P1T1-Unknown-C-0.txt"}
    assert {e.exercise for e in index_keraal(fake_root, exercises=["elk"])} == {"ELK"}
    with pytest.raises(ConfigError, match="unknown KERAAL groups"):
        index_keraal(fake_root, groups=["4"])
    with pytest.raises(DataError, match="no openpose recordings"):
        index_keraal(fake_root, modality="openpose")


def test_source_pairs_with_programs(fake_root, caplog):
    caplog.set_level(logging.ERROR)
    src = KeraalSource(fake_root, groups=["3", "1B"], alignment="resample")
    assert src.exercises == ["CTK", "RTK"]
    seqs = src.sequences()
    assert len(seqs) == 3
    for s in seqs:
        assert s.robot.n_frames == s.human.n_frames == 30
        program = src.ideal_robot(s.exercise)
        np.testing.assert_allclose(s.robot.frames[0], program.frames[0])
        assert s.extra["program"].endswith({"CTK": "cacheTeteKine.json", "RTK": "rotationTroncKine.json"}[s.exercise])
    program = src.ideal_robot("RTK")
    assert program.fps == 30.0 and program.duration == pytest.approx(8 * 0.22 + 1, abs=0.05)


def test_root_errors(tmp_path):
    with pytest.raises(ConfigError, match="data.root=PATH is required"):
        KeraalSource().sequences()
    with pytest.raises(ConfigError, match="not a folder"):
        KeraalSource(tmp_path / "absent").exercises
    (tmp_path / "group3" / "kinect").mkdir(parents=True)
    rec = Recording(smooth_skeleton(20, len(KINECT_V2_JOINTS)), 30.0, KINECT_V2_JOINTS)
    save_kinect(rec, tmp_path / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt")
    with pytest.raises(DataError, match="no Poppy exo program for exercises"):
        KeraalSource(tmp_path).sequences()
    with pytest.raises(ConfigError, match="modality"):
        KeraalSource(tmp_path, modality="alphapose").sequences()


def test_shared_sample_by_dtw(keraal, caplog):
    caplog.set_level(logging.ERROR)
    src = KeraalSource(keraal, robot="poppy_humanoid")
    seqs = {s.exercise: s for s in src.sequences()}
    assert sorted(seqs) == ["CTK", "ELK", "RTK"]
    for ex, s in seqs.items():
        assert s.role == "therapist" and s.label == "correct" and s.split == "train"
        assert s.robot.n_frames == s.human.n_frames
        assert s.extra["alignment"]["method"] == "dtw"
    # the participant mirrored the robot in the lateral stretch and the trunk rotation
    assert seqs["ELK"].extra["alignment"]["mirrored"] and seqs["RTK"].extra["alignment"]["mirrored"]
