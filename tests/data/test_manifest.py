"""CSV manifests of paired training sets (rehabgp.data.manifest)."""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest

from rehabgp.data import Recording, save_kinect, save_move
from rehabgp.data.datasets import select, training_arrays
from rehabgp.data.manifest import ManifestSource, read_manifest
from rehabgp.errors import ConfigError, DataError
from rehabgp.spaces.kinect import KINECT_V2_JOINTS

from .conftest import need, smooth_skeleton

HEADER = "sequence,exercise,role,label,human,robot"


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> Path:
    """A folder with two small Kinect files and two Move files of another length."""
    root = tmp_path_factory.mktemp("manifest")
    (root / "kinect").mkdir()
    (root / "robot").mkdir()
    for k, n in enumerate((40, 52)):
        rec = Recording(smooth_skeleton(n, len(KINECT_V2_JOINTS), seed=k), 30.0, KINECT_V2_JOINTS)
        save_kinect(rec, root / "kinect" / f"h{k}.txt")
        t = np.linspace(0, 1, 70 + 10 * k)[:, None]
        save_move(np.hstack([20 * np.sin(np.pi * t), -10 * t]), ["l_elbow_y", "abs_y"], root / "robot" / f"r{k}.json",
                  fps=30.0)
    return root


def _write(folder: Path, text: str, name: str = "m.csv") -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def test_rows_defaults_and_alignment(files):
    path = _write(files, "\n".join([
        HEADER + ",split,notes",
        "a,CTK,therapist,correct,kinect/h0.txt,robot/r0.json,,first",
        "# a comment line",
        "",
        "b,CTK,therapist,E1B1,kinect/h1.txt,robot/r1.json,test,",
        "c,ELK,patient,C,kinect/h1.txt,,,",
    ]) + "\n")
    rows = read_manifest(path)
    assert [r.line for r in rows] == [2, 5, 6]
    assert [r.split for r in rows] == ["train", "test", "test"]   # patient rows default to test
    assert rows[2].label == "correct" and rows[0].extra == {"notes": "first"}
    src = ManifestSource(path)
    seqs = src.sequences()
    assert src.exercises == ["CTK", "ELK"]
    a, b, c = seqs
    assert a.robot.n_frames == a.human.n_frames == 40 and b.robot.n_frames == 52 and c.robot is None
    assert a.robot.metadata["alignment"]["method"] == "resample"
    np.testing.assert_allclose(a.robot.frames[-1], src.ideal_robot("CTK").frames[-1])
    assert src.ideal_robot("CTK").n_frames == 70          # the first correct therapist row's file, not aligned
    with pytest.raises(DataError, match="ELK"):
        src.ideal_robot("ELK")                              # no correct therapist row with a robot file
    assert [s.name for s in select(seqs, role="therapist", split="train")] == ["a"]

    class Space:  # training_arrays only needs encode()
        def encode(self, rec):
            return rec.frames.reshape(rec.n_frames, -1)

    H, R = training_arrays(seqs, Space(), Space())
    assert H.shape[0] == R.shape[0] == 92


@pytest.mark.parametrize("text, message, line", [
    ("sequence,exercise,role,human,robot\n", "missing columns ['label']", "line 1"),
    (HEADER + "\na,CTK,coach,correct,kinect/h0.txt,\n", "unknown role 'coach'", "line 2"),
    (HEADER + "\na,CTK,therapist,correct,kinect/nope.txt,\n", "human file 'kinect/nope.txt' not found", "line 2"),
    (HEADER + "\n\na,CTK,therapist,correct,kinect/h0.txt,robot/gone.json\n", "robot file 'robot/gone.json'",
     "line 3"),
    (HEADER + "\na,CTK,therapist,correct,kinect/h0.txt\n", "expected 6 cells", "line 2"),
    (HEADER + "\na,,therapist,correct,kinect/h0.txt,\n", "empty 'exercise'", "line 2"),
    (HEADER + "\na,CTK,therapist,correct,kinect/h0.txt,\na,CTK,therapist,correct,kinect/h1.txt,\n",
     "duplicate sequence name 'a' (first on line 2)", "line 3"),
    (HEADER + ",split\na,CTK,therapist,correct,kinect/h0.txt,,later\n", "unknown split 'later'", "line 2"),
    (HEADER + "\n", "no sequences", None),
    ("", "empty manifest", None),
])
def test_bad_manifests_name_the_file_and_line(files, tmp_path, text, message, line):
    path = _write(files, text, name=f"bad-{abs(hash(text))}.csv")
    src = ManifestSource(path)      # nothing is read before first use
    with pytest.raises(DataError) as info:
        src.sequences()
    err = info.value
    assert message in str(err)
    assert err.path == str(path)
    assert err.where == line


def test_missing_manifest_and_bad_files(files, tmp_path):
    with pytest.raises(ConfigError, match="data.manifest=PATH is required"):
        ManifestSource(None).sequences()
    with pytest.raises(DataError, match="file not found"):
        ManifestSource(tmp_path / "absent.csv").sequences()
    bad = files / "kinect" / "bad.txt"
    bad.write_text("1 2 3\n", encoding="utf-8")
    path = _write(files, HEADER + "\nx,CTK,therapist,correct,kinect/bad.txt,\n", name="badfile.csv")
    with pytest.raises(DataError) as info:
        ManifestSource(path).sequences()
    assert info.value.path == str(bad) and info.value.where == "line 1"   # the loader's own file and line
    assert "listed on line 2 of" in str(info.value)
    # a robot file that holds a skeleton, and a human file that holds a robot motion
    path = _write(files, HEADER + "\nx,CTK,therapist,correct,kinect/h0.txt,kinect/h1.txt\n", name="swap.csv")
    with pytest.raises(DataError, match="expected a robot file"):
        ManifestSource(path).sequences()
    path = _write(files, HEADER + "\nx,CTK,therapist,correct,robot/r0.json,\n", name="swap2.csv")
    with pytest.raises(DataError, match="expected a skeleton"):
        ManifestSource(path).sequences()


def test_dtw_manifest_on_the_keraal_sample(keraal, tmp_path, caplog):
    caplog.set_level(logging.ERROR)
    human = need(keraal / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt")
    exo = need(keraal / "poppyMovements" / "exo" / "cacheTeteKine.json")
    path = _write(tmp_path, HEADER + ",subject\n" + f"ctk,CTK,therapist,correct,{human},{exo},\n")
    src = ManifestSource(path, alignment="dtw", mirror="auto", robot="poppy_humanoid")
    (seq,) = src.sequences()
    assert seq.subject == "P1"
    assert seq.robot.n_frames == seq.human.n_frames == 197
    assert seq.extra["alignment"]["method"] == "dtw" and seq.extra["alignment"]["features"] == "pose"
    assert src.ideal_robot("CTK").duration > 30
