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
               "HandTipLeft", "ThumbLeft", "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HandTipRight",
               "ThumbRight", "HipLeft", "HipRight"]
_ARM_ROOTS = {f"{j}{side}": f"Shoulder{side}" for side in ("Left", "Right")
              for j in ("Elbow", "Wrist", "Hand", "HandTip", "Thumb")}


class KinectV2Space(SkeletonSpace):
    """Kinect v2 joints in the body frame (root SpineBase, scale SpineBase-SpineMid-SpineShoulder).

    Arm joints are encoded relative to their shoulder in the chest frame (``arm_frame="chest"``)
    so that arm features do not move with the trunk; ``arm_frame="body"`` keeps every joint in
    the pelvis frame.

    :param feature_joints: joints that become features (default: the upper body, 18 joints, 54 features;
        the legs are often occluded when seated).
    :param arm_frame: ``"chest"`` or ``"body"``.
    """

    joint_roles = {
        "root": "SpineBase", "spine_mid": "SpineMid", "spine_top": "SpineShoulder", "neck": "Neck", "head": "Head",
        **{f"{role}_{side.lower()}": f"{joint}{side}" for side in ("Left", "Right")
           for role, joint in (("shoulder", "Shoulder"), ("elbow", "Elbow"), ("wrist", "Wrist"), ("hand", "Hand"),
                               ("thumb", "Thumb"))},
    }

    def __init__(self, feature_joints: list[str] | None = None, name: str = "kinect_v2", arm_frame: str = "chest",
                 **kwargs):
        if arm_frame not in ("chest", "body"):
            from rehabgp.errors import ConfigError

            raise ConfigError(f"arm_frame must be 'chest' or 'body', got {arm_frame!r}")
        limb = None
        if arm_frame == "chest":
            limb = {"left": "ShoulderLeft", "right": "ShoulderRight", "bottom": "SpineMid", "top": "SpineShoulder",
                    "roots": _ARM_ROOTS}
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
                "left_arm": ["ElbowLeft", "WristLeft", "HandLeft", "HandTipLeft", "ThumbLeft"],
                "right_arm": ["ElbowRight", "WristRight", "HandRight", "HandTipRight", "ThumbRight"],
                "spine": ["SpineMid", "SpineShoulder", "Neck", "Head", "ShoulderLeft", "ShoulderRight"],
            },
            limb_frame=limb,
            **kwargs,
        )
