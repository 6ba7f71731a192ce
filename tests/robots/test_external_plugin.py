"""A robot plugin written outside the repository, from docs/robot_plugins.md alone, does what Poppy does.

The test writes a package ``tinyarms`` (its own ``pyproject.toml``, an entry point in the group
``rehabgp.robots``, a URDF made with ``rehabgp.sim.urdfgen``, a retargeting and a mirror map) into
a temporary folder, with the ``dist-info`` pip would write, and a user config folder holding
``robot/tinyarms.yaml``. Then, in fresh processes that find it only through its entry point, it
passes rehabgp's own contract tests, its recordings pair with its programs by DTW (a mirrored
program is recognised as one), and the real commands train on them, predict a recording and
replay the prediction.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

PLUGIN = '''
"""tinyarms: a waist and two 3-joint arms, a robot plugin for rehabgp."""
from pathlib import Path

import numpy as np

from rehabgp.robots import RobotSpec
from rehabgp.sim.urdfgen import RevoluteJoint, box, capsule_z, sphere, urdf_text

MOTORS = ["waist_z", "l_shoulder_pitch", "l_shoulder_roll", "l_elbow",
          "r_shoulder_pitch", "r_shoulder_roll", "r_elbow"]
LIMITS = {"waist_z": (-80.0, 80.0), "shoulder_pitch": (-60.0, 180.0), "shoulder_roll": (-20.0, 170.0),
          "elbow": (0.0, 150.0)}
PARTS = {"spine": ["waist_z"], "left_arm": MOTORS[1:4], "right_arm": MOTORS[4:7]}


def _limits():
    return {m: LIMITS.get(m, LIMITS.get(m[2:])) for m in MOTORS}


def joints():
    out = [RevoluteJoint("waist_z", "base", "torso", (0, 0, 0.3), (0, 0, 0), (0, 0, 1), -1.4, 1.4)]
    for side, s in (("l", 1.0), ("r", -1.0)):
        lim = {k: (np.radians(a), np.radians(b)) for k, (a, b) in LIMITS.items()}
        out += [
            RevoluteJoint(side + "_shoulder_pitch", "torso", side + "_shoulder", (s * 0.16, 0, 0.4), (0, 0, 0),
                          (-1, 0, 0), *lim["shoulder_pitch"]),
            RevoluteJoint(side + "_shoulder_roll", side + "_shoulder", side + "_upper_arm", (0, 0, 0), (0, 0, 0),
                          (0, -s, 0), *lim["shoulder_roll"]),
            RevoluteJoint(side + "_elbow", side + "_upper_arm", side + "_forearm", (0, 0, -0.24), (0, 0, 0),
                          (-1, 0, 0), *lim["elbow"]),
        ]
    return out


def urdf_path():
    path = Path(__file__).with_name("tinyarms.urdf")
    if not path.exists():
        geometry = {"torso": [box((0, 0, 0.2), (0.24, 0.14, 0.32)), sphere((0, 0, 0.52), 0.08)]}
        for side in "lr":
            geometry[side + "_upper_arm"] = [capsule_z((0, 0, -0.12), 0.035, 0.2)]
            geometry[side + "_forearm"] = [capsule_z((0, 0, -0.11), 0.03, 0.18)]
        path.write_text(urdf_text("tinyarms", "base", joints(), geometry))
    return path


def to_sim(angles, names):
    angles = np.atleast_2d(np.asarray(angles, dtype=float))
    return {m: np.radians(angles[:, i]) for i, m in enumerate(names)}


def from_sim(joints, names):
    return np.stack([np.degrees(np.atleast_1d(joints[m])) for m in names], axis=1)


def mirror(angles, names):
    """Sides swapped; the waist turns the other way (the arm axes already mirror each other)."""
    angles = np.asarray(angles, dtype=float)
    names = list(names)
    out = np.empty_like(angles)
    for i, m in enumerate(names):
        other = {"l_": "r_", "r_": "l_"}.get(m[:2], "") + m[2:] if m[:2] in ("l_", "r_") else m
        out[:, names.index(other)] = (-1.0 if m == "waist_z" else 1.0) * angles[:, i]
    return out


def _unit(v):
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)


def retarget(recording, space=None):
    """Kinect-like skeleton -> motor degrees, from the body frame (x left, y up, z forward)."""
    if space is None:
        from rehabgp.spaces.kinect import KinectV2Space
        space = KinectV2Space()
    pos = space.body_positions(recording)
    j = {n: recording.names.index(n) for n in recording.names}
    shoulders = pos[:, j["ShoulderLeft"]] - pos[:, j["ShoulderRight"]]
    out = {"waist_z": np.degrees(np.arctan2(-shoulders[:, 2], shoulders[:, 0]))}
    for side, s, name in (("l", 1.0, "Left"), ("r", -1.0, "Right")):
        upper = _unit(pos[:, j["Elbow" + name]] - pos[:, j["Shoulder" + name]])
        fore = _unit(pos[:, j["Wrist" + name]] - pos[:, j["Elbow" + name]])
        out[side + "_shoulder_pitch"] = np.degrees(np.arctan2(upper[:, 2], -upper[:, 1]))
        out[side + "_shoulder_roll"] = np.degrees(np.arcsin(np.clip(s * upper[:, 0], -1, 1)))
        out[side + "_elbow"] = np.degrees(np.arccos(np.clip((upper * fore).sum(axis=1), -1, 1)))
    angles = np.stack([out[m] for m in MOTORS], axis=1)
    low = np.array([_limits()[m][0] for m in MOTORS])
    high = np.array([_limits()[m][1] for m in MOTORS])
    return np.clip(angles, low, high)


def make_spec(urdf=None, **kwargs):
    kwargs.pop("name", None)
    if kwargs:
        raise TypeError(f"make_spec() got unexpected arguments {sorted(kwargs)}")
    return RobotSpec(name="tinyarms", motor_names=MOTORS, limits=_limits(), body_parts=PARTS,
                     rated_speed={m: 200.0 for m in MOTORS}, version=1,
                     urdf_path=Path(urdf) if urdf else urdf_path(), retarget=retarget,
                     to_sim=to_sim, from_sim=from_sim, mirror=mirror)
'''

PLUGIN_TESTS = '''
from rehabgp.testing import RobotPluginContract


class TestTinyArmsContract(RobotPluginContract):
    robot_name = "tinyarms"
'''

PAIRING = '''
import json, sys
from rehabgp.data.manifest import ManifestSource
src = ManifestSource(sys.argv[1], alignment="dtw", dtw_features="angles", mirror="auto", robot="tinyarms")
print(json.dumps({s.name: s.robot.metadata["alignment"]["mirrored"] for s in src.sequences()}))
'''


@pytest.fixture(scope="module")
def outside(tmp_path_factory) -> dict[str, Path]:
    """The plugin's package, its dist-info and a user config folder, outside the repository."""
    root = tmp_path_factory.mktemp("outside")
    site = root / "site"
    (site / "tinyarms").mkdir(parents=True)
    (site / "tinyarms" / "__init__.py").write_text(PLUGIN)
    (root / "pyproject.toml").write_text(textwrap.dedent('''
        [project]
        name = "tinyarms"
        version = "0.1"
        dependencies = ["rehabgp"]
        [project.entry-points."rehabgp.robots"]
        tinyarms = "tinyarms:make_spec"
    '''))
    dist = site / "tinyarms-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: tinyarms\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[rehabgp.robots]\ntinyarms = tinyarms:make_spec\n")
    (root / "conf" / "robot").mkdir(parents=True)
    (root / "conf" / "robot" / "tinyarms.yaml").write_text("name: tinyarms\nurdf: null\n")
    (root / "tests").mkdir()
    (root / "tests" / "test_tinyarms.py").write_text(PLUGIN_TESTS)
    return {"root": root, "site": site, "conf": root / "conf"}


def _env(outside) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(outside["site"]), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.update(MPLBACKEND="Agg", OMP_NUM_THREADS="1")
    return env


def _run(args: list[str], outside, cwd: Path) -> subprocess.CompletedProcess:
    done = subprocess.run(args, cwd=cwd, env=_env(outside), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{args[0]} failed:\n{done.stdout[-2000:]}\n{done.stderr[-3000:]}"
    return done


def _write_recordings(root: Path) -> Path:
    """Synthetic ELK repetitions (Kinect text) and tinyarms programs (Move JSON), one of them mirrored."""
    sys.path.insert(0, str(root / "site"))
    try:
        import tinyarms
    finally:
        sys.path.pop(0)
    from rehabgp.data.kinect import save_kinect
    from rehabgp.data.move import save_move
    from rehabgp.data.synthetic import generate_dataset
    from rehabgp.motion.alignment import resample

    data = generate_dataset(seed=3, exercises=["ELK"], n_train_reps=3, n_error_reps=0, n_patient_reps=0)
    reps = [s.human for s in data.select(role="therapist", label="correct")]
    rows = ["sequence,exercise,role,label,human,robot,split"]
    for i, human in enumerate(reps):
        save_kinect(human, root / f"elk-{i}.txt")
        # the program: the robot's own motion of another repetition, at another pace
        program = resample(tinyarms.retarget(reps[(i + 1) % len(reps)]), int(human.n_frames * 1.3))
        if i == 0:
            program = tinyarms.mirror(program, tinyarms.MOTORS)
        save_move(program, tinyarms.MOTORS, root / f"elk-{i}.json")
        rows.append(f"elk-{i},ELK,therapist,correct,elk-{i}.txt,elk-{i}.json,{'test' if i == 2 else 'train'}")
    (root / "pairs.csv").write_text("\n".join(rows) + "\n")
    return root / "pairs.csv"


def test_contract_from_outside(outside):
    """The plugin's own tests subclass rehabgp's contract and pass, the robot found by its entry point."""
    done = _run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(outside["root"] / "tests")],
                outside, outside["root"])
    assert " passed" in done.stdout and "failed" not in done.stdout


@pytest.mark.slow
def test_train_pair_predict_replay_from_outside(outside):
    root = outside["root"]
    manifest = _write_recordings(root)
    paired = _run([sys.executable, "-c", PAIRING, str(manifest)], outside, root)
    mirrored = json.loads(paired.stdout.strip().splitlines()[-1])
    assert mirrored["elk-0"] is True and mirrored["elk-1"] is False

    search = f"hydra.searchpath=[file://{outside['conf']}]"
    model = root / "model.pt"
    _run(["rehabgp-train", "data=manifest", f"data.manifest={manifest}", "data.alignment=dtw",
          "data.dtw_features=angles", "data.mirror=auto", "robot=tinyarms", search, "model.max_iter=30",
          f"output={model}", f"hydra.run.dir={root / 'run-train'}", "threads=1", "progress=false",
          f"tracking.uri=sqlite:///{root / 'mlflow.db'}"], outside, root)
    assert model.is_file()
    move = root / "predicted.json"
    _run(["rehabgp-predict", f"model_path={model}", f"input={root / 'elk-2.txt'}", f"output={move}",
          f"hydra.run.dir={root / 'run-predict'}", f"tracking.uri=sqlite:///{root / 'mlflow.db'}"], outside, root)
    doc = json.loads(move.read_text())
    motors = sorted(doc["positions"][next(iter(doc["positions"]))])
    assert motors == sorted(["waist_z", "l_shoulder_pitch", "l_shoulder_roll", "l_elbow", "r_shoulder_pitch",
                             "r_shoulder_roll", "r_elbow"])
    l_pitch = np.array([frame["l_shoulder_pitch"][0] for frame in doc["positions"].values()])
    assert np.ptp(l_pitch) > 20.0   # ELK raises each arm: the prediction moves
    _run(["rehabgp-replay", f"input={move}", "robot=tinyarms", search, f"output_dir={root / 'replay'}",
          f"hydra.run.dir={root / 'run-replay'}", f"tracking.uri=sqlite:///{root / 'mlflow.db'}"], outside, root)
    assert list((root / "replay").glob("*.gif"))
