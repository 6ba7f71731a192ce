"""The BlazePose sensor (33 MediaPipe landmarks, normalised image coordinates, y down), as data.

BlazePose has no pelvis or neck-base landmark, so the spec derives ``Mid_hip`` (between
``Left_hip`` and ``Right_hip``, the root) and ``Mid_shoulder`` (between the shoulders) on the
fly; the lateral axis runs from ``Right_hip`` to ``Left_hip``; the vertical is the image's *up*,
-y (image rows grow downwards; x to the right, z away from the camera: a right-handed frame);
scale ``Mid_hip`` -> ``Mid_shoulder`` (about 0.17 image heights on the samples). Default features:
the upper body (12 joints, 36 features; the face landmarks other than the nose are left out).

**The file.** BlazePose skeletons estimated from the KERAAL videos (``blazepose/*.json``).

``{"positions": {"<frame>": {"<joint>": [x, y, z]}}}``: frames numbered from
``"1.0"`` at the video's 30 Hz; the 33 joints of :data:`BLAZEPOSE_JOINTS`
(MediaPipe's landmark names as the files write them). ``x`` and ``y`` are
normalised image coordinates (0..1 of the image width and height; x to the
right, y *down*), ``z`` is MediaPipe's depth, about the scale of ``x``, negative
towards the camera, relative to the hips. Joints absent from a frame are NaN and
repaired like untracked Kinect joints.
"""
from __future__ import annotations

import os
from typing import Any, Sequence

from rehabgp.data._common import check_aspect as _aspect, pose_frames, read_json
from rehabgp.data.recording import Recording, RecordingFormat
from rehabgp.spaces.sensor import SensorSpec, sensor_space_class
from rehabgp_plugins.sensors._json import image_skeleton, positions_width

__all__ = ["BLAZEPOSE_JOINTS", "BLAZEPOSE_FPS", "load_blazepose", "blazepose_from_json",
           "BLAZEPOSE", "BlazePoseSpace"]

BLAZEPOSE_JOINTS = [
    "Nose", "Left_eye_inner", "Left_eye", "Left_eye_outer", "Right_eye_inner", "Right_eye", "Right_eye_outer",
    "Left_ear", "Right_ear", "Mouth_left", "Mouth_right",
    "Left_shoulder", "Right_shoulder", "Left_elbow", "Right_elbow", "Left_wrist", "Right_wrist",
    "Left_pinky", "Right_pinky", "Left_index", "Right_index", "Left_thumb", "Right_thumb",
    "Left_hip", "Right_hip", "Left_knee", "Right_knee", "Left_ankle", "Right_ankle",
    "Left_heel", "Right_heel", "Left_foot_index", "Right_foot_index",
]
BLAZEPOSE_FPS = 30.0


def blazepose_from_json(doc: Any, path: str | os.PathLike, fps: float = BLAZEPOSE_FPS, repair: bool = True,
                        max_gap: int = 15, min_frames: int = 10,
                        joints: Sequence[str] | None = None, aspect: float = 1.0) -> Recording:
    """A BlazePose recording from an already parsed JSON document (see :func:`load_blazepose`)."""
    frames = pose_frames(doc, path, BLAZEPOSE_JOINTS, 3, "BlazePose")
    frames[..., [0, 2]] *= _aspect(aspect)
    return image_skeleton(frames, BLAZEPOSE_JOINTS, fps, path, "blazepose", aspect, repair, max_gap, min_frames,
                          joints)


def load_blazepose(path: str | os.PathLike, fps: float = BLAZEPOSE_FPS, repair: bool = True, max_gap: int = 15,
                   min_frames: int = 10, joints: Sequence[str] | None = None, aspect: float = 1.0) -> Recording:
    """Load a BlazePose JSON file as a skeleton :class:`Recording` (image coordinates, y down).

    :param path: the file.
    :param fps: the video's frame rate.
    :param repair: interpolate joints absent from frames over gaps of at most ``max_gap`` frames.
    :param min_frames: fewest usable frames accepted.
    :param joints: keep only these joints (before repairing, so that an often-lost joint one
        does not use cannot drop frames).
    :param aspect: the video's width / height; x (and BlazePose's z, which is on x's scale)
        are multiplied by it so that all coordinates are in image heights. The default 1
        keeps the file's values; the KERAAL videos look 16:9 (the shoulders are 0.39 trunk
        lengths wide in image units, 0.78 on the Kinect).
    :raises DataError: invalid JSON, another schema (the offending key named), too few frames.
    """
    return blazepose_from_json(read_json(path), path, fps, repair, max_gap, min_frames, joints, aspect)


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
