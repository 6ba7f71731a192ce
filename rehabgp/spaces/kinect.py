"""The Kinect v2 sensor (25 joints, metres, y up, 30 Hz), as a :class:`~rehabgp.spaces.sensor.SensorSpec`.

Body frame: root SpineBase, lateral HipRight -> HipLeft, vertical +y, scale SpineBase -> SpineMid ->
SpineShoulder (nominally 0.5 m). Arm joints are read relative to their shoulder in the chest frame
(``arm_frame="chest"``, the default) so that arm features do not move with the trunk;
``arm_frame="body"`` keeps every joint in the pelvis frame. The default features are the upper
body (18 joints, 54 features): the legs are often occluded when seated.
"""
from __future__ import annotations

from rehabgp.data.kinect import KINECT_FPS, KINECT_V2_END_JOINTS, KINECT_V2_JOINTS, load_kinect, parse_kinect_frame
from rehabgp.data.recording import RecordingFormat
from rehabgp.spaces.sensor import SensorSpec, sensor_space_class

__all__ = ["KINECT_V2_JOINTS", "KINECT_V2_END_JOINTS", "KINECT_V2_BONES", "KINECT_V2", "KinectV2Space"]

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


KINECT_V2 = SensorSpec(
    name="kinect_v2",
    joints=tuple(KINECT_V2_JOINTS),
    root="SpineBase", left_hip="HipLeft", right_hip="HipRight",
    trunk_chain=("SpineBase", "SpineMid", "SpineShoulder"),
    up=(0.0, 1.0, 0.0),
    nominal_scale=0.5,
    feature_joints=tuple(_UPPER_BODY),
    body_parts={
        "left_arm": ["ElbowLeft", "WristLeft", "HandLeft", "HandTipLeft", "ThumbLeft"],
        "right_arm": ["ElbowRight", "WristRight", "HandRight", "HandTipRight", "ThumbRight"],
        "spine": ["SpineMid", "SpineShoulder", "Neck", "Head", "ShoulderLeft", "ShoulderRight"],
    },
    joint_roles={
        "root": "SpineBase", "spine_mid": "SpineMid", "spine_top": "SpineShoulder", "neck": "Neck", "head": "Head",
        **{f"{role}_{side.lower()}": f"{joint}{side}" for side in ("Left", "Right")
           for role, joint in (("shoulder", "Shoulder"), ("elbow", "Elbow"), ("wrist", "Wrist"), ("hand", "Hand"),
                               ("thumb", "Thumb"))},
    },
    limb_frame={"left": "ShoulderLeft", "right": "ShoulderRight", "bottom": "SpineMid", "top": "SpineShoulder",
                "roots": _ARM_ROOTS},
    max_gap=15,
    bones=tuple(KINECT_V2_BONES),
    formats=(RecordingFormat("kinect", load_kinect, "Kinect v2 text (175 or 75 values a line)",
                             text_widths=(175, 75), name_tokens=("Kinect",), aliases=("kinect_v2",),
                             parse_line=parse_kinect_frame, fps=KINECT_FPS),),
)


#: ``SensorSpace("kinect_v2", ...)`` as a class, for the code and the model files that name it
KinectV2Space = sensor_space_class("KinectV2Space", KINECT_V2,
                                   "The Kinect v2 space: :class:`SensorSpace` of :data:`KINECT_V2`.")
