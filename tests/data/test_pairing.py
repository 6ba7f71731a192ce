"""Time alignment of a human recording with its robot counterpart (rehabgp.data.pairing)."""
from __future__ import annotations

import logging
from dataclasses import replace

import numpy as np
import pytest

from rehabgp.data import Recording, load_kinect
from rehabgp_plugins.poppy_humanoid.program import load_exo
from rehabgp.data.aligner import PairAligner
from rehabgp.data.pairing import align_pair, load_robot_file, robot_mirror
from rehabgp.errors import ConfigError, DataError
from rehabgp.robots import load_robot

from .conftest import need

MOTORS = ["a", "b", "c"]


def _program(n: int = 120, fps: float = 30.0) -> Recording:
    """A robot program of three motors with distinct, non-periodic shapes."""
    t = np.linspace(0.0, 1.0, n)
    frames = np.stack([60 * np.sin(np.pi * t) ** 2, 40 * t ** 2 - 20, -30 * np.sin(3 * np.pi * t) * t], axis=1)
    return Recording(frames, fps, MOTORS, kind="robot", metadata={"source": "program.json"})


def _human_with_warp(program: Recording, n: int, warp) -> tuple[Recording, np.ndarray, np.ndarray]:
    """A 'human' skeleton of ``n`` frames whose retargeting is the program at robot times ``warp(u)``."""
    u = np.linspace(0.0, 1.0, n)
    robot_t = warp(u) * program.duration
    angles = np.stack([np.interp(robot_t, program.times, program.frames[:, j]) for j in range(3)], axis=1)
    skeleton = np.zeros((n, 1, 3))
    skeleton[:, 0, 0] = np.arange(n)  # the fake retargeting below reads the frame index
    human = Recording(skeleton, 30.0, ["Root"], metadata={"source": "human.txt"})
    return human, angles, robot_t


def test_dtw_recovers_a_known_warp():
    program = _program(150)
    warp = lambda u: u ** 2  # noqa: E731 - slow start, fast end
    human, angles, robot_t = _human_with_warp(program, 80, warp)
    retarget = lambda rec: angles[rec.frames[:, 0, 0].astype(int)]  # noqa: E731
    out = align_pair(human, program, "dtw", retarget, retarget_motors=MOTORS)
    assert out.kind == "robot" and out.n_frames == human.n_frames and out.fps == human.fps
    assert out.names == MOTORS
    info = out.metadata["alignment"]
    assert info["method"] == "dtw" and not info["mirrored"]
    # the robot time each human frame is paired with follows the warp within a few robot frames
    assert np.max(np.abs(info["robot_times"] - robot_t)) < 4.0 / program.fps
    assert np.sqrt(np.mean((out.frames - angles) ** 2)) < 1.0
    # time normalisation ignores the warp: clearly worse on this pair
    lin = align_pair(human, program, "resample")
    assert lin.n_frames == human.n_frames
    assert np.sqrt(np.mean((lin.frames - angles) ** 2)) > 5 * np.sqrt(np.mean((out.frames - angles) ** 2))


def test_resample_keeps_ends_and_takes_the_human_rate():
    program = _program(100)
    human = Recording(np.ones((37, 1, 3)), 15.0, ["Root"])
    out = align_pair(human, program, "resample")
    assert out.n_frames == 37 and out.fps == 15.0
    np.testing.assert_allclose(out.frames[0], program.frames[0])
    np.testing.assert_allclose(out.frames[-1], program.frames[-1])
    assert out.metadata["alignment"]["method"] == "resample"


def test_bad_options_and_inputs():
    program = _program(50)
    human = Recording(np.ones((20, 1, 3)), 30.0, ["Root"])
    with pytest.raises(ConfigError, match="alignment"):
        align_pair(human, program, "nearest")
    with pytest.raises(ConfigError, match="retargeting"):
        align_pair(human, program, "dtw")
    with pytest.raises(DataError, match="robot recording"):
        align_pair(human, human, "resample")
    with pytest.raises(DataError, match="shape"):
        align_pair(human, program, "dtw", lambda rec: np.zeros((3, 3)), retarget_motors=MOTORS)
    with pytest.raises(DataError, match="none in common"):
        align_pair(human, program, "dtw", lambda rec: np.zeros((20, 1)), retarget_motors=["zz"])
    with pytest.raises(ConfigError, match="mirror"):
        PairAligner("dtw", mirror="sometimes")


def test_auto_mirror_picks_the_mirror_image():
    spec = load_robot("poppy_humanoid")
    motors = spec.motor_names
    n = 90
    t = np.linspace(0, 1, n)
    frames = np.zeros((n, len(motors)))
    frames[:, motors.index("l_shoulder_x")] = 170 * np.sin(np.pi * t)   # left arm raised sideways
    frames[:, motors.index("abs_x")] = 15 * np.sin(np.pi * t)           # bending to the right
    frames[:, motors.index("l_elbow_y")] = -20.0
    frames[:, motors.index("r_elbow_y")] = -20.0
    program = Recording(frames, 30.0, motors, kind="robot")
    mirrored = robot_mirror(spec)(frames, motors)
    human = Recording(np.zeros((60, 1, 3)), 30.0, ["Root"])
    seen = mirrored[np.linspace(0, n - 1, 60).round().astype(int)]
    fake = replace(spec, retarget=lambda rec, **kw: seen)
    for features in ("angles", "pose"):
        out = align_pair(human, program, "dtw", fake, features=features, mirror="auto")
        info = out.metadata["alignment"]
        assert info["mirrored"], features
        assert info["cost_per_step_mirrored"] < info["cost_per_step_direct"]
        assert np.sqrt(np.mean((out.frames - seen) ** 2)) < 3.0
        kept = align_pair(human, program, "dtw", fake, features=features, mirror=False)
        assert not kept.metadata["alignment"]["mirrored"]


def test_keraal_sample_pairs_with_its_program(keraal, caplog):
    caplog.set_level(logging.ERROR)
    human = load_kinect(need(keraal / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt"))
    program = load_robot_file(need(keraal / "poppyMovements" / "exo" / "cacheTeteKine.json"), robot_fps=30.0)
    assert program.fps == 30.0 and program.duration > 30
    aligner = PairAligner("dtw", robot="poppy_humanoid", features="pose", mirror="auto")
    out = aligner(human, program)
    assert out.n_frames == human.n_frames
    times = out.metadata["alignment"]["robot_times"]
    assert np.all(np.diff(times) >= -1e-9)          # monotone
    assert times[0] < 2.0 and times[-1] > program.duration - 2.0  # covers the whole program
    # the human's two arm raises pair with the program's two breathing repetitions, not with one
    segments = load_exo(keraal / "poppyMovements" / "exo" / "cacheTeteKine.json").metadata["segments"]
    starts = [s["start"] for s in segments]
    for k in range(1, len(starts)):
        assert np.any((times >= starts[k - 1]) & (times <= starts[k])), f"segment {k} unmatched"


def test_load_robot_file_refuses_a_skeleton(keraal):
    with pytest.raises(DataError, match="expected a robot file"):
        load_robot_file(need(keraal / "group3" / "kinect" / "G3-Kinect-ELK-P1T1-Unknown-C-0.txt"))


def test_the_pairing_reads_unsmoothed_positions_whatever_the_sensor_config():
    """The model's input filter (sensor.smoothing) must not move the ground truth's alignment."""
    from rehabgp.spaces.kinect import KinectV2Space

    cfg = {"_target_": "rehabgp.spaces.kinect.KinectV2Space", "smoothing": 0.1}
    for sensor in (cfg, KinectV2Space(smoothing=0.1)):
        aligner = PairAligner("dtw", robot="poppy_humanoid", features="pose", sensor=sensor)
        assert aligner.sensor.smoothing is None
    space = KinectV2Space(smoothing=0.1)
    PairAligner("dtw", robot="poppy_humanoid", sensor=space)
    assert space.smoothing == 0.1  # the caller's space is left as it was
