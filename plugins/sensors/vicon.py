"""The Vicon/ART sensor (17 targets, metres, z up, 60 Hz), as data.

Body frame: root ``Hips`` (the one pelvis target); the lateral axis runs from ``RightThigh`` to
``LeftThigh`` (the readme lists no hip targets: the thigh targets, 0.36 m apart on the seated KERAAL
subjects and almost static, give the pelvis' left-right direction); vertical +z (the laboratory
frame: z up, x towards the subject's feet, y to the subject's left); scale ``Hips`` -> ``Chest``
(0.31 m on the samples; the head is left out of the chain because the hiding-the-face exercise bends
the neck). Default features: the upper body and the thighs (12 targets, 36 features; the feet and
tibias of a seated subject barely move).
"""
from __future__ import annotations

from rehabgp.data.recording import RecordingFormat
from rehabgp.data.vicon import VICON_TARGETS, load_vicon
from rehabgp.spaces.sensor import SensorSpec, sensor_space_class

__all__ = ["VICON", "ViconSpace"]

VICON = SensorSpec(
    name="vicon",
    joints=tuple(VICON_TARGETS),
    root="Hips", left_hip="LeftThigh", right_hip="RightThigh",
    trunk_chain=("Hips", "Chest"),
    up=(0.0, 0.0, 1.0),
    nominal_scale=0.31,
    feature_joints=("Chest", "Head", "LeftShoulder", "LeftArm", "LeftForearm", "LeftHand",
                    "RightShoulder", "RightArm", "RightForearm", "RightHand", "LeftThigh", "RightThigh"),
    body_parts={
        "left_arm": ["LeftShoulder", "LeftArm", "LeftForearm", "LeftHand"],
        "right_arm": ["RightShoulder", "RightArm", "RightForearm", "RightHand"],
        "spine": ["Chest", "Head", "LeftShoulder", "RightShoulder"],
    },
    # targets sit on the segments: the arm target mid-humerus, the forearm target mid-forearm; the
    # shoulder -> forearm and forearm -> hand directions stand for the upper arm and the forearm
    joint_roles={"root": "Hips", "spine_top": "Chest", "head": "Head",
                 **{f"{role}_{side.lower()}": f"{side}{target}" for side in ("Left", "Right")
                    for role, target in (("shoulder", "Shoulder"), ("elbow", "Forearm"), ("wrist", "Hand"))}},
    max_gap=30,
    formats=(RecordingFormat("vicon", load_vicon, "Vicon text (119 values a line)", text_widths=(119,),
                             name_tokens=("Vicon",)),),
)

#: ``SensorSpace("vicon", ...)`` as a class, for model files that name it
ViconSpace = sensor_space_class("ViconSpace", VICON, "The Vicon space: :class:`SensorSpace` of :data:`VICON`.")
