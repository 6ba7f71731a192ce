"""Base test cases a robot or sensor plugin's tests subclass (as GPyTorch ships its own), e.g.::

    from rehabgp.testing import RetargetingRoundTripContract

    class TestMyRobotRoundTrip(RetargetingRoundTripContract):
        robot_name = "my_robot"

        def pose_skeleton(self, spec, angles):
            return my_plugin.pose_skeleton(angles, spec.motor_names)

They need ``pytest`` (the ``dev`` extra); importing :mod:`rehabgp` does not import them.
"""
from rehabgp.testing.retargeting import RetargetingRoundTripContract, round_trip, smooth_motion
from rehabgp.testing.robot_contract import RobotPluginContract, synthetic_skeleton
from rehabgp.testing.sensor_contract import SensorPluginContract
from rehabgp.testing.space_contract import ObservationSpaceContract

__all__ = ["RetargetingRoundTripContract", "round_trip", "smooth_motion", "RobotPluginContract",
           "synthetic_skeleton", "ObservationSpaceContract", "SensorPluginContract"]
