"""The retargeting round trip (rehabgp.testing's contract) on torso7."""
from rehabgp.testing import RetargetingRoundTripContract
from rehabgp_plugins.torso7.retarget import pose_skeleton


class TestTorso7RoundTrip(RetargetingRoundTripContract):
    robot_name = "torso7"
    # a 7-joint arm read from four points: the hand's direction gives two angles for the wrist's three
    # joints and the shoulder yaw together (the wrist roll none): those four are checked through the pose
    undetermined_motors = tuple(f"{s}_{j}" for s in "lr" for j in ("shoulder_yaw", "wrist_yaw", "wrist_pitch",
                                                                     "wrist_roll"))

    def pose_skeleton(self, spec, angles):
        return pose_skeleton(angles, spec.motor_names)
