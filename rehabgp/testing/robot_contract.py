"""The contract every robot plugin's tests subclass (shipped in the package, as GPyTorch ships its base test cases).

::

    from rehabgp.testing.robot_contract import RobotPluginContract

    class TestMyRobotContract(RobotPluginContract):
        robot_name = "my_robot"
        factory = "my_package.my_robot:make_spec"   # registered for the tests if no entry point has it

The checks: the robot loads through the registry (also as ``name-v<version>``),
``check_robot`` passes, limits are ordered, the body parts cover the motors exactly,
the URDF loads in PyBullet with a joint for every motor, ``to_sim``/``from_sim``
round-trip, retargeting a synthetic skeleton gives ``(T, M)`` angles within the limits,
a short trajectory replays (a report, a GIF whose frames show the robot), and the optional
hooks hold when the plugin gives them: the mirror map is an involution that swaps the sides,
the pose features are finite, read only ``pose_motors`` and tell poses apart.
``to_sim``, ``from_sim`` and ``mirror`` must read the angles by the motor names they are given (any
order). Each optional hook the plugin leaves out (``retarget``, ``mirror``, ``pose_features``,
``to_sim``/``from_sim``, a URDF) skips its test with a reason.
"""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.data.recording import Recording
from rehabgp.robots import check_robot, load_robot, register, registered_robots
from rehabgp.robots.spec import RobotSpec


def synthetic_skeleton(n_frames: int = 40) -> Recording:
    """A Kinect v2 skeleton raising both arms (the synthetic KERAAL CTK exercise, one repetition)."""
    from rehabgp.data.synthetic import THERAPIST, exercise_angles, human_skeleton
    from rehabgp.spaces.kinect import KINECT_V2_JOINTS

    phase = np.linspace(0.0, 1.0, n_frames)
    angles = exercise_angles("CTK", phase)
    frames = human_skeleton(angles, THERAPIST)
    return Recording(frames, 30.0, KINECT_V2_JOINTS, kind="skeleton", metadata={"source": "synthetic CTK"})


class RobotPluginContract:
    """Subclass with ``robot_name`` (and ``factory`` for a plugin not installed as an entry point)."""

    robot_name: str = ""
    factory: str | None = None
    kwargs: dict = {}

    @pytest.fixture(scope="class")
    def spec(self) -> RobotSpec:
        if self.factory is not None and self.robot_name not in registered_robots():
            register(self.robot_name, self.factory)
        return load_robot(self.robot_name, **self.kwargs)

    def test_loads_through_the_registry(self, spec):
        assert isinstance(spec, RobotSpec)
        assert spec.name == self.robot_name
        assert self.robot_name in registered_robots()

    def test_versioned_name(self, spec):
        again = load_robot(f"{self.robot_name}-v{spec.version}", **self.kwargs)
        assert again.motor_names == spec.motor_names
        from rehabgp.errors import PluginError

        with pytest.raises(PluginError, match="version"):
            load_robot(f"{self.robot_name}-v{spec.version + 1}", **self.kwargs)

    def test_check_robot_passes(self, spec):
        check_robot(spec)

    def test_limits_ordered(self, spec):
        for m in spec.motor_names:
            low, high = spec.limits[m]
            assert np.isfinite(low) and np.isfinite(high) and low < high, m

    def test_body_parts_cover_motors(self, spec):
        covered = [m for ms in spec.body_parts.values() for m in ms]
        assert sorted(covered) == sorted(spec.motor_names)
        assert len(covered) == len(set(covered))

    def test_rated_speeds(self, spec):
        for m in spec.motor_names:
            assert spec.rated_speed.get(m, 0) > 0, m

    @staticmethod
    def _needs_sim(spec: RobotSpec) -> None:
        if spec.urdf_path is None:
            pytest.skip(f"{spec.name} has no URDF (it cannot be replayed)")

    def test_urdf_has_every_motor_joint(self, spec):
        import pybullet as pb

        from rehabgp.sim.trajectory import sim_converter

        self._needs_sim(spec)
        assert spec.urdf_path.is_file()
        # the joints a replay sets: to_sim's, or the motors' own names where the spec has no conversion
        joints = sim_converter(spec)(np.zeros((1, len(spec.motor_names))), spec.motor_names)
        cid = pb.connect(pb.DIRECT)
        try:
            body = pb.loadURDF(str(spec.urdf_path), useFixedBase=True, physicsClientId=cid)
            names = {pb.getJointInfo(body, i, physicsClientId=cid)[1].decode()
                     for i in range(pb.getNumJoints(body, physicsClientId=cid))}
        finally:
            pb.disconnect(cid)
        assert set(joints) <= names

    def test_to_sim_from_sim_round_trip(self, spec):
        if spec.to_sim is None:
            pytest.skip(f"{spec.name} has no to_sim/from_sim (a replay sets its URDF joints of the motors' names)")
        rng = np.random.default_rng(0)
        low, high = spec.limit_arrays()
        angles = rng.uniform(low, high, size=(25, len(low)))
        joints = spec.to_sim(angles, spec.motor_names)
        assert all(np.asarray(v).shape == (25,) for v in joints.values())
        back = spec.from_sim(joints, spec.motor_names)
        np.testing.assert_allclose(back, angles, atol=1e-9)
        # the angles are read by the motor names given, not by position (the core replays selections too)
        order = np.random.default_rng(1).permutation(len(spec.motor_names))
        names = [spec.motor_names[i] for i in order]
        shuffled = spec.to_sim(angles[:, order], names)
        assert set(shuffled) == set(joints)
        for joint, values in joints.items():
            np.testing.assert_allclose(shuffled[joint], values, atol=1e-9, err_msg=joint)
        np.testing.assert_allclose(spec.from_sim(joints, names), angles[:, order], atol=1e-9)

    def test_retarget_shape_and_limits(self, spec):
        if spec.retarget is None:
            pytest.skip(f"{spec.name} has no retargeting (DTW pairing with it needs one)")
        skel = synthetic_skeleton()
        angles = np.asarray(spec.retarget(skel))
        assert angles.shape == (skel.n_frames, len(spec.motor_names))
        assert np.all(np.isfinite(angles))
        low, high = spec.limit_arrays()
        assert np.all(angles >= low - 1e-9) and np.all(angles <= high + 1e-9)
        assert np.ptp(angles, axis=0).max() > 20.0   # the arms are raised: something moves

    def test_replay_short_trajectory(self, spec, tmp_path):
        from PIL import Image

        from rehabgp.sim.replay import replay_to_gif

        self._needs_sim(spec)
        low, high = spec.limit_arrays()
        mid = (low + high) / 2
        angles = np.linspace(np.clip(0.0, low, high), mid, 8)
        report = replay_to_gif(angles, spec.motor_names, spec, tmp_path / "short.gif", fps=10.0, render_fps=10.0)
        assert report["frames"] == 8
        assert report["robot"] == spec.name
        assert report["limit_violation_count"] == 0
        assert (tmp_path / "short.gif").is_file()
        with Image.open(tmp_path / "short.gif") as gif:
            assert report["render"]["frames"] >= 2 and gif.n_frames >= 2
            gif.seek(0)
            rgb = np.asarray(gif.convert("RGB"), dtype=np.float64)
        # the robot is in the picture: a good share of the pixels differ from the background
        background = rgb[0, 0]
        assert np.mean(np.abs(rgb - background).sum(axis=2) > 60) > 0.02


    def _random_angles(self, spec: RobotSpec, n: int = 20, seed: int = 0) -> np.ndarray:
        low, high = spec.limit_arrays()
        lo, hi = np.maximum(low, -0.3 * (high - low)), np.minimum(high, 0.3 * (high - low))
        return np.random.default_rng(seed).uniform(lo, hi, size=(n, len(low)))

    def test_mirror_is_an_involution_that_swaps_sides(self, spec):
        if spec.mirror is None:
            pytest.skip(f"{spec.name} has no mirror map (mirror=auto pairs without mirroring)")
        angles = self._random_angles(spec)
        once = np.asarray(spec.mirror(angles, spec.motor_names), dtype=np.float64)
        assert once.shape == angles.shape and np.all(np.isfinite(once))
        np.testing.assert_allclose(spec.mirror(once, spec.motor_names), angles, atol=1e-9)
        assert not np.allclose(once, angles)  # something changes sides
        # the columns are read by the motor names given, not by position
        order = np.random.default_rng(1).permutation(len(spec.motor_names))
        shuffled = spec.mirror(angles[:, order], [spec.motor_names[i] for i in order])
        np.testing.assert_allclose(np.asarray(shuffled, dtype=np.float64), once[:, order], atol=1e-9)

    def test_pose_features(self, spec):
        if spec.pose_features is None:
            pytest.skip(f"{spec.name} has no pose features (DTW pairing uses motor angles)")
        motors = list(spec.pose_motors)
        angles = self._random_angles(spec)[:, [spec.motor_names.index(m) for m in motors]]
        feats = np.asarray(spec.pose_features(angles, motors), dtype=np.float64)
        assert feats.ndim == 2 and feats.shape[0] == angles.shape[0] and np.all(np.isfinite(feats))
        # only the pose motors are read, in any column order
        order = motors[::-1]
        again = np.asarray(spec.pose_features(angles[:, ::-1], order), dtype=np.float64)
        np.testing.assert_allclose(again, feats, atol=1e-9)
        # different poses give different features
        assert np.ptp(feats, axis=0).max() > 1e-3
