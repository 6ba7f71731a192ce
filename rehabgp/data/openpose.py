"""OpenPose (COCO-18) skeletons estimated from the KERAAL videos (``openpose/*.json``).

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

from rehabgp.data._common import check_aspect as _aspect, finish_skeleton, name_metadata, pose_frames, read_json
from rehabgp.data.recording import Recording

__all__ = ["OPENPOSE_JOINTS", "OPENPOSE_FPS", "load_openpose", "openpose_from_json"]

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
    meta = name_metadata(path, "openpose")
    meta["units"] = "normalised image coordinates"
    meta["up"] = [0.0, -1.0, 0.0]
    meta["2d"] = True
    meta["aspect"] = float(aspect)
    return finish_skeleton(frames, OPENPOSE_JOINTS, fps, path, meta, repair=repair, max_gap=max_gap,
                           min_frames=min_frames, joints=joints)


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
