"""The robot registry: Poppy's entry point, read lazily, and versioned names (the registry itself: tests/test_entry_points.py)."""
from __future__ import annotations

import subprocess
import sys
from importlib import metadata

import pytest

from rehabgp.errors import PluginError
from rehabgp.robots import registry
from rehabgp.robots import RobotSpec, load_robot, register, registered_robots
from rehabgp.testing.robot_contract import RobotPluginContract  # noqa: F401  (the package ships it)


def test_poppy_is_an_installed_entry_point():
    eps = {ep.name: ep.value for ep in metadata.entry_points(group="rehabgp.robots")}
    assert eps.get("poppy_humanoid") == "rehabgp_plugins.poppy_humanoid:make_spec"
    assert "poppy_humanoid" in registered_robots()


def test_entry_points_are_loaded_lazily():
    code = ("import sys, rehabgp.robots as r; names = r.registered_robots(); "
            "print('poppy_humanoid' in names, 'rehabgp_plugins.poppy_humanoid' in sys.modules); "
            "r.load_robot('poppy_humanoid'); print('rehabgp_plugins.poppy_humanoid' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.split() == ["True", "False", "True"]


def test_robots_share_the_entry_point_registry():
    """The generic behaviour (lazy strings, broken plugins, versions) is tested in tests/test_entry_points.py."""
    assert registry.ROBOTS.group == "rehabgp.robots" and registry.ROBOTS.expected is RobotSpec


def test_a_broken_plugin_names_itself(monkeypatch):
    monkeypatch.setattr(registry.ROBOTS, "targets", dict(registry.ROBOTS.targets))
    register("broken_import_bot", "rehabgp_plugins.no_such_plugin:make_spec")
    with pytest.raises(PluginError, match="broken_import_bot") as err:
        load_robot("broken_import_bot")
    assert "no_such_plugin" in str(err.value)


def test_unknown_arguments_are_a_plugin_error():
    with pytest.raises(PluginError, match="poppy_humanoid"):
        load_robot("poppy_humanoid", wings=True)


def test_versioned_names():
    assert load_robot("poppy_humanoid-v1").name == "poppy_humanoid"
    with pytest.raises(PluginError, match="version 1"):
        load_robot("poppy_humanoid-v2")
    with pytest.raises(PluginError, match="no robot named"):
        load_robot("no_such_robot-v1")


def test_unknown_robot_lists_the_registered_ones():
    with pytest.raises(PluginError, match="poppy_humanoid"):
        load_robot("no_such_robot")


def test_check_robot_calls_the_conversion_on_the_zero_pose():
    """A to_sim or from_sim written with one argument (as a reader of an older table would) is said by
    check_robot, not first by the contract tests or a replay."""
    import dataclasses

    import numpy as np

    spec = load_robot("torso7")
    registry.check_robot(spec)
    one_argument = dataclasses.replace(spec, to_sim=lambda angles: {"j": np.radians(angles[:, 0])})
    with pytest.raises(PluginError, match=r"to_sim must take \(angles, motor_names\)"):
        registry.check_robot(one_argument)
    backwards = dataclasses.replace(spec, from_sim=lambda joints: np.zeros((2, 1)))
    with pytest.raises(PluginError, match=r"from_sim must take \(joints, motor_names\)"):
        registry.check_robot(backwards)
    wrong_shape = dataclasses.replace(spec, from_sim=lambda joints, motors: np.zeros((2, 1)))
    with pytest.raises(PluginError, match="from_sim must return \\(T, M\\) degrees"):
        registry.check_robot(wrong_shape)


def _positional(spec):
    """``spec`` with to_sim, from_sim and mirror that take the columns in the robot's own order whatever the
    motor names say (a plugin bug that replayed an elbow's trajectory on the waist)."""
    import dataclasses

    import numpy as np

    full = list(spec.motor_names)
    to_sim = lambda angles, motors: spec.to_sim(np.asarray(angles), full[:np.shape(angles)[1]])  # noqa: E731
    from_sim = lambda joints, motors: spec.from_sim(joints, full)[:, :len(motors)]  # noqa: E731
    mirror = lambda angles, motors: spec.mirror(np.asarray(angles), full[:np.shape(angles)[1]])  # noqa: E731
    return dataclasses.replace(spec, to_sim=to_sim, from_sim=from_sim, mirror=mirror)


def test_check_robot_refuses_a_conversion_that_ignores_the_motor_names():
    spec = load_robot("poppy_humanoid")
    with pytest.raises(PluginError, match="by the motor_names given"):
        registry.check_robot(_positional(spec))


def test_the_contract_fails_positional_conversions_and_skips_what_a_robot_does_not_have():
    import dataclasses

    spec = load_robot("poppy_humanoid")
    contract = RobotPluginContract()
    broken = _positional(spec)
    with pytest.raises(AssertionError):
        contract.test_to_sim_from_sim_round_trip(broken)
    with pytest.raises(AssertionError):
        contract.test_mirror_is_an_involution_that_swaps_sides(broken)
    contract.test_to_sim_from_sim_round_trip(spec)
    contract.test_mirror_is_an_involution_that_swaps_sides(spec)
    bare = dataclasses.replace(spec, urdf_path=None, to_sim=None, from_sim=None)
    registry.check_robot(bare)  # a robot without a simulation is a valid robot
    with pytest.raises(pytest.skip.Exception, match="no to_sim/from_sim"):
        contract.test_to_sim_from_sim_round_trip(bare)
    for test in (contract.test_urdf_has_every_motor_joint, lambda s: contract.test_replay_short_trajectory(s, None)):
        with pytest.raises(pytest.skip.Exception, match="no URDF"):
            test(bare)


def test_the_contract_replays_a_robot_whose_urdf_joints_are_its_motors(tmp_path):
    """A URDF without to_sim/from_sim replays (degrees to radians per motor): its URDF and replay tests run."""
    import dataclasses

    spec = dataclasses.replace(load_robot("torso7"), to_sim=None, from_sim=None)
    contract = RobotPluginContract()
    contract.test_urdf_has_every_motor_joint(spec)
    contract.test_replay_short_trajectory(spec, tmp_path)
