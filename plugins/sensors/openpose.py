"""The OpenPose (COCO-18) sensor (2-D, normalised image coordinates, y down, z = 0), as data.

COCO-18 has ``Neck`` (between the shoulders) but no pelvis joint, so the spec derives ``MidHip``
(between ``lHip`` and ``rHip``, the root, as in OpenPose's BODY_25); the lateral axis runs from
``rHip`` to ``lHip``; the vertical is the image's up, -y; scale ``MidHip`` -> ``Neck`` (about 0.15
image heights on the samples). The points are 2-D (``z = 0``): the features' forward component
only carries what a rotation of the recording puts there. Default features: the upper body (10
joints, 30 features; eyes and ears are often lost); gaps of up to 60 frames are interpolated.
"""
from __future__ import annotations

from rehabgp.data.openpose import OPENPOSE_JOINTS, load_openpose, openpose_from_json
from rehabgp.data.recording import RecordingFormat
from rehabgp.spaces.sensor import SensorSpec, sensor_space_class
from rehabgp_plugins.sensors._json import positions_width

__all__ = ["OPENPOSE", "OpenPoseSpace"]

OPENPOSE = SensorSpec(
    name="openpose",
    joints=tuple(OPENPOSE_JOINTS),
    root="MidHip", left_hip="lHip", right_hip="rHip",
    trunk_chain=("MidHip", "Neck"),
    up=(0.0, -1.0, 0.0),
    nominal_scale=0.15,
    feature_joints=("Neck", "Nose", "lShoulder", "lElbow", "lWrist", "rShoulder", "rElbow", "rWrist", "lHip", "rHip"),
    body_parts={
        "left_arm": ["lShoulder", "lElbow", "lWrist"],
        "right_arm": ["rShoulder", "rElbow", "rWrist"],
        "spine": ["Neck", "Nose", "lShoulder", "rShoulder"],
    },
    joint_roles={"root": "MidHip", "spine_top": "Neck", "head": "Nose",
                 **{f"{role}_{side}": f"{side[0]}{joint}" for side in ("left", "right")
                    for role, joint in (("shoulder", "Shoulder"), ("elbow", "Elbow"), ("wrist", "Wrist"))}},
    midpoints={"MidHip": ("lHip", "rHip")},
    max_gap=60,
    formats=(RecordingFormat("openpose", load_openpose, "OpenPose JSON ('positions': frame -> joint -> [x, y])",
                             json_detect=lambda doc: positions_width(doc) == 2, from_json=openpose_from_json,
                             name_tokens=("OP",), aliases=("op",), priority=10),),
)

#: ``SensorSpace("openpose", ...)`` as a class, for model files that name it
OpenPoseSpace = sensor_space_class("OpenPoseSpace", OPENPOSE,
                                   "The OpenPose space: :class:`SensorSpace` of :data:`OPENPOSE`.")
