"""The OpenPose (COCO-18) sensor (2-D, normalised image coordinates, y down, z = 0), as data.

COCO-18 has ``Neck`` (between the shoulders) but no pelvis joint, so the spec derives ``MidHip``
(between ``lHip`` and ``rHip``, the root, as in OpenPose's BODY_25); the lateral axis runs from
``rHip`` to ``lHip``; the vertical is the image's up, -y; scale ``MidHip`` -> ``Neck`` (about 0.15
image heights on the samples). The points are 2-D (``z = 0``): the features' forward component
only carries what a rotation of the recording puts there. Default features: the upper body (10
joints, 30 features; eyes and ears are often lost); gaps of up to 60 frames are interpolated.

**The file.** OpenPose (COCO-18) skeletons estimated from the KERAAL videos (``openpose/*.json``).

``{"positions": {"<frame>": {"<joint>": [x, y]}}}``: frames numbered from ``"1.0"``
at the video's 30 Hz; the 18 joints of :data:`OPENPOSE_JOINTS`; normalised image
coordinates (0..1 of the image width and height, x to the right, y *down*). A
joint OpenPose did not detect is absent from its frame (the samples' last frame
is empty, and the ears and, in the trunk rotation, the arms are lost for up to
46 frames). The 2-D points are loaded as 3-D with ``z = 0`` and
``metadata["2d"] = True``; absent joints are NaN and repaired like untracked
Kinect joints. The default ``max_gap`` is 60 frames (2 s), not the Kinect's 15:
with 15, the ears alone would drop 84 of the 194 frames of the lateral stretch
sample; frames with longer gaps are still dropped, and ``joints`` keeps only the
joints one needs.
"""
from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np

from rehabgp.data._common import check_aspect as _aspect, pose_frames, read_json
from rehabgp.data.recording import Recording, RecordingFormat
from rehabgp.spaces.sensor import SensorSpec, sensor_space_class
from rehabgp_plugins.sensors._json import image_skeleton, positions_width

__all__ = ["OPENPOSE_JOINTS", "OPENPOSE_FPS", "load_openpose", "openpose_from_json", "OPENPOSE", "OpenPoseSpace"]

OPENPOSE_JOINTS = [
    "Nose", "Neck", "rShoulder", "rElbow", "rWrist", "lShoulder", "lElbow", "lWrist",
    "rHip", "rKnee", "rAnkle", "lHip", "lKnee", "lAnkle", "rEye", "lEye", "rEar", "lEar",
]
OPENPOSE_FPS = 30.0


def openpose_from_json(doc: Any, path: str | os.PathLike, fps: float = OPENPOSE_FPS, repair: bool = True,
                       max_gap: int = 60, min_frames: int = 10,
                       joints: Sequence[str] | None = None, aspect: float = 1.0) -> Recording:
    """An OpenPose recording from an already parsed JSON document (see :func:`load_openpose`)."""
    flat = pose_frames(doc, path, OPENPOSE_JOINTS, 2, "OpenPose")
    flat[..., 0] *= _aspect(aspect)
    frames = np.concatenate([flat, np.where(np.isnan(flat[..., :1]), np.nan, 0.0)], axis=-1)
    return image_skeleton(frames, OPENPOSE_JOINTS, fps, path, "openpose", aspect, repair, max_gap, min_frames,
                          joints, **{"2d": True})


def load_openpose(path: str | os.PathLike, fps: float = OPENPOSE_FPS, repair: bool = True, max_gap: int = 60,
                  min_frames: int = 10, joints: Sequence[str] | None = None, aspect: float = 1.0) -> Recording:
    """Load an OpenPose JSON file as a skeleton :class:`Recording` (z = 0, image coordinates, y down).

    :param path: the file.
    :param fps: the video's frame rate.
    :param repair: interpolate undetected joints over gaps of at most ``max_gap`` frames.
    :param min_frames: fewest usable frames accepted.
    :param joints: keep only these joints before repairing.
    :param aspect: the video's width / height; x is multiplied by it so that both coordinates
        are in image heights (default 1: the file's values; the KERAAL videos look 16:9).
    :raises DataError: invalid JSON, another schema (the offending key named), too few frames.
    """
    return openpose_from_json(read_json(path), path, fps, repair, max_gap, min_frames, joints, aspect)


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
