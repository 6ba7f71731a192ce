"""The BlazePose sensor (33 MediaPipe landmarks, normalised image coordinates, y down), as data.

BlazePose has no pelvis or neck-base landmark, so the spec derives ``Mid_hip`` (between
``Left_hip`` and ``Right_hip``, the root) and ``Mid_shoulder`` (between the shoulders) on the
fly; the lateral axis runs from ``Right_hip`` to ``Left_hip``; the vertical is the image's *up*,
-y (image rows grow downwards; x to the right, z away from the camera: a right-handed frame);
scale ``Mid_hip`` -> ``Mid_shoulder`` (about 0.17 image heights on the samples). Default features:
the upper body (12 joints, 36 features; the face landmarks other than the nose are left out).
"""
from __future__ import annotations

from rehabgp.data.blazepose import BLAZEPOSE_JOINTS, blazepose_from_json, load_blazepose
from rehabgp.data.recording import RecordingFormat
from rehabgp.spaces.sensor import SensorSpec, sensor_space_class
from rehabgp_plugins.sensors._json import positions_width

__all__ = ["BLAZEPOSE", "BlazePoseSpace"]

BLAZEPOSE = SensorSpec(
    name="blazepose",
    joints=tuple(BLAZEPOSE_JOINTS),
    root="Mid_hip", left_hip="Left_hip", right_hip="Right_hip",
    trunk_chain=("Mid_hip", "Mid_shoulder"),
    up=(0.0, -1.0, 0.0),
    nominal_scale=0.17,
    feature_joints=("Mid_shoulder", "Nose", "Left_shoulder", "Left_elbow", "Left_wrist", "Left_index",
                    "Right_shoulder", "Right_elbow", "Right_wrist", "Right_index", "Left_hip", "Right_hip"),
    body_parts={
        "left_arm": ["Left_shoulder", "Left_elbow", "Left_wrist", "Left_index"],
        "right_arm": ["Right_shoulder", "Right_elbow", "Right_wrist", "Right_index"],
        "spine": ["Mid_shoulder", "Nose", "Left_shoulder", "Right_shoulder"],
    },
    joint_roles={"root": "Mid_hip", "spine_top": "Mid_shoulder", "head": "Nose",
                 **{f"{role}_{side.lower()}": f"{side}_{joint}" for side in ("Left", "Right")
                    for role, joint in (("shoulder", "shoulder"), ("elbow", "elbow"), ("wrist", "wrist"),
                                        ("hand", "index"))}},
    midpoints={"Mid_hip": ("Left_hip", "Right_hip"), "Mid_shoulder": ("Left_shoulder", "Right_shoulder")},
    formats=(RecordingFormat("blazepose", load_blazepose, "BlazePose JSON ('positions': frame -> joint -> [x, y, z])",
                             json_detect=lambda doc: positions_width(doc) == 3, from_json=blazepose_from_json,
                             name_tokens=("BP",), aliases=("bp",), priority=10),),
)

#: ``SensorSpace("blazepose", ...)`` as a class, for model files that name it
BlazePoseSpace = sensor_space_class("BlazePoseSpace", BLAZEPOSE,
                                    "The BlazePose space: :class:`SensorSpace` of :data:`BLAZEPOSE`.")
