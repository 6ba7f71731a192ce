"""The Poppy Humanoid plugin honours the robot-plugin contract (with and without the head)."""
from rehabgp.testing.robot_contract import RobotPluginContract

from rehabgp_plugins.poppy_humanoid import UPPER_BODY_MOTORS


class TestPoppyContract(RobotPluginContract):
    robot_name = "poppy_humanoid"


class TestPoppyHeadContract(RobotPluginContract):
    robot_name = "poppy_humanoid"
    kwargs = {"head": True}


def test_robot_space_is_the_13_upper_body_motors():
    from rehabgp.robots import load_robot

    spec = load_robot("poppy_humanoid")
    assert spec.motor_names == UPPER_BODY_MOTORS and len(spec.motor_names) == 13
    assert spec.extra_motors == ["head_z", "head_y"]
    assert set(spec.body_parts) == {"left_arm", "right_arm", "spine"}
    head = load_robot("poppy_humanoid", head=True)
    assert head.motor_names[-2:] == ["head_z", "head_y"] and head.body_parts["head"] == ["head_z", "head_y"]
    assert spec.ids["l_shoulder_x"] == 42 and spec.offsets["l_shoulder_x"] == -90.0
    assert spec.orientations["r_shoulder_x"] == "indirect"
    assert spec.rated_speed["abs_y"] == 378.0 and spec.rated_speed["head_y"] == 354.0
