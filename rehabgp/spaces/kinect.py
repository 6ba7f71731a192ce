"""The Kinect v2 skeleton space (25 joints, metres, y up, 30 Hz)."""
from __future__ import annotations

from rehabgp.spaces.skeleton import SkeletonSpace

__all__ = ["KINECT_V2_JOINTS", "KINECT_V2_END_JOINTS", "KINECT_V2_BONES", "KinectV2Space"]

KINECT_V2_JOINTS = [
    "SpineBase", "SpineMid", "Neck", "Head",
    "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
    "ShoulderRight", "ElbowRight", "WristRight", "HandRight",
    "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
    "HipRight", "KneeRight", "AnkleRight", "FootRight",
    "SpineShoulder", "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight",
]
#: joints whose orientation the Kinect SDK always reports as a zero quaternion
KINECT_V2_END_JOINTS = ["Head", "FootLeft", "FootRight", "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight"]
#: (parent, child) pairs of the Kinect v2 skeleton tree
KINECT_V2_BONES = [
    ("SpineBase", "SpineMid"), ("SpineMid", "SpineShoulder"), ("SpineShoulder", "Neck"), ("Neck", "Head"),
    ("SpineShoulder", "ShoulderLeft"), ("ShoulderLeft", "ElbowLeft"), ("ElbowLeft", "WristLeft"),
    ("WristLeft", "HandLeft"), ("HandLeft", "HandTipLeft"), ("WristLeft", "ThumbLeft"),
    ("SpineShoulder", "ShoulderRight"), ("ShoulderRight", "ElbowRight"), ("ElbowRight", "WristRight"),
    ("WristRight", "HandRight"), ("HandRight", "HandTipRight"), ("WristRight", "ThumbRight"),
    ("SpineBase", "HipLeft"), ("HipLeft", "KneeLeft"), ("KneeLeft", "AnkleLeft"), ("AnkleLeft", "FootLeft"),
    ("SpineBase", "HipRight"), ("HipRight", "KneeRight"), ("KneeRight", "AnkleRight"), ("AnkleRight", "FootRight"),
]

_UPPER_BODY = ["SpineMid", "SpineShoulder", "Neck", "Head", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
               "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HipLeft", "HipRight"]


class KinectV2Space(SkeletonSpace):
    """Kinect v2 joints in the body frame (root SpineBase, scale SpineBase-SpineMid-SpineShoulder).

    :param feature_joints: joints that become features (default: the upper body, 14 joints, 42 features;
        the legs are often occluded when seated).
    """

    def __init__(self, feature_joints: list[str] | None = None, name: str = "kinect_v2", **kwargs):
        super().__init__(
            name=name,
            joints=KINECT_V2_JOINTS,
            root="SpineBase",
            left_hip="HipLeft",
            right_hip="HipRight",
            trunk_chain=["SpineBase", "SpineMid", "SpineShoulder"],
            up=(0.0, 1.0, 0.0),
            feature_joints=feature_joints or _UPPER_BODY,
            nominal_scale=0.5,
            joint_parts={
                "left_arm": ["ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft"],
                "right_arm": ["ShoulderRight", "ElbowRight", "WristRight", "HandRight"],
                "spine": ["SpineMid", "SpineShoulder", "Neck", "Head", "ShoulderLeft", "ShoulderRight"],
            },
            **kwargs,
        )
