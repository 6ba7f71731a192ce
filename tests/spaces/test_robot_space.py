"""The robot joint-angle space: the shared contract and its own checks."""
from __future__ import annotations

import numpy as np
import pytest
from rehabgp.testing.space_contract import ObservationSpaceContract

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError, PluginError
from rehabgp.spaces import RobotJointSpace

UPPER_BODY = ["abs_y", "abs_x", "abs_z", "bust_y", "bust_x", "l_shoulder_y", "l_shoulder_x", "l_arm_z", "l_elbow_y",
              "r_shoulder_y", "r_shoulder_x", "r_arm_z", "r_elbow_y"]


def robot_recording(motors=UPPER_BODY, n: int = 25, seed: int = 0) -> Recording:
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1, n)[:, None]
    angles = 30.0 * np.sin(2 * np.pi * t + rng.uniform(0, 6, len(motors))) + rng.normal(0, 1.0, (n, len(motors)))
    return Recording(angles, 30.0, list(motors), kind="robot", metadata={"source": "test"})


class TestRobotJointSpaceContract(ObservationSpaceContract):
    roundtrip_atol = 0.0

    def make_space(self):
        return RobotJointSpace("poppy_humanoid")

    def make_recording(self):
        return robot_recording()


class TestRobotJointSubspaceContract(ObservationSpaceContract):
    roundtrip_atol = 0.0

    def make_space(self):
        return RobotJointSpace("poppy_humanoid", motors=["r_elbow_y", "l_elbow_y", "abs_z"])

    def make_recording(self):
        return robot_recording(list(reversed(UPPER_BODY)), seed=1)


@pytest.fixture(scope="module")
def space():
    return RobotJointSpace("poppy_humanoid")


def test_features_are_the_motor_angles_in_the_spec_order(space):
    assert space.motors == space.spec.motor_names == UPPER_BODY
    assert space.feature_names == UPPER_BODY and space.dim == 13
    rec = robot_recording(list(reversed(UPPER_BODY)))
    features = space.encode(rec)
    np.testing.assert_array_equal(features, rec.frames[:, ::-1])
    features[:] = 0.0
    assert not np.allclose(rec.frames, 0.0)  # encode returns a copy


def test_joint_parts_partition_the_motors(space):
    parts = space.joint_parts
    assert set(parts) == {"left_arm", "right_arm", "spine"}
    assert sorted(m for ms in parts.values() for m in ms) == sorted(UPPER_BODY)
    assert space.part_columns({"l": parts["left_arm"]})["l"] == [5, 6, 7, 8]


def test_a_subspace_restricts_its_parts():
    sub = RobotJointSpace("poppy_humanoid", motors=["l_elbow_y", "abs_y"])
    assert sub.joint_parts["left_arm"] == ["l_elbow_y"]
    assert sub.joint_parts["right_arm"] == []
    assert sub.item_columns("abs_y") == [1]


def test_limits_come_with_the_spec(space):
    low, high = space.spec.limit_arrays(space.motors)
    assert low.shape == high.shape == (13,) and np.all(low < high)


def test_recordings_it_cannot_encode(space):
    skeleton = Recording(np.ones((3, 2, 3)), 30.0, ["a", "b"], kind="skeleton")
    with pytest.raises(DataError, match="robot recording"):
        space.encode(skeleton)
    with pytest.raises(DataError, match="r_elbow_y"):
        space.encode(robot_recording(UPPER_BODY[:-1]))


def test_unknown_motors_and_robots_are_refused():
    with pytest.raises(DataError, match="wheel"):
        RobotJointSpace("poppy_humanoid", motors=["abs_y", "wheel"])
    with pytest.raises(PluginError):
        RobotJointSpace("no_such_robot")


def test_decode_keeps_the_values(space):
    angles = robot_recording().frames
    rec = space.decode(angles, fps=50.0)
    assert rec.kind == "robot" and rec.names == UPPER_BODY and rec.fps == 50.0
    np.testing.assert_array_equal(rec.frames, angles)
