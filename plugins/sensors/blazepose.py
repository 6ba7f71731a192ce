"""The BlazePose observation space (33 MediaPipe landmarks, normalised image coordinates, y down).

Joint map: BlazePose has no pelvis or neck-base landmark, so the space derives
``Mid_hip`` (between ``Left_hip`` and ``Right_hip``, the root) and
``Mid_shoulder`` (between the shoulders) on the fly; the lateral axis runs from
``Right_hip`` to ``Left_hip``; the vertical is the image's *up*, -y (image rows
grow downwards; x to the right, z away from the camera: a right-handed frame);
scale ``Mid_hip`` -> ``Mid_shoulder`` (about 0.17 image heights on the samples).
"""
from __future__ import annotations

import os

from rehabgp.data.blazepose import BLAZEPOSE_JOINTS, load_blazepose
from rehabgp.data.recording import Recording
from rehabgp_plugins.sensors._derived import MidpointSkeletonSpace

__all__ = ["BLAZEPOSE_MIDPOINTS", "BLAZEPOSE_FEATURE_JOINTS", "BLAZEPOSE_PARTS", "BlazePoseSpace", "load"]

BLAZEPOSE_MIDPOINTS = {"Mid_hip": ("Left_hip", "Right_hip"), "Mid_shoulder": ("Left_shoulder", "Right_shoulder")}
BLAZEPOSE_FEATURE_JOINTS = [
    "Mid_shoulder", "Nose",
    "Left_shoulder", "Left_elbow", "Left_wrist", "Left_index",
    "Right_shoulder", "Right_elbow", "Right_wrist", "Right_index",
    "Left_hip", "Right_hip",
]
BLAZEPOSE_PARTS = {
    "left_arm": ["Left_shoulder", "Left_elbow", "Left_wrist", "Left_index"],
    "right_arm": ["Right_shoulder", "Right_elbow", "Right_wrist", "Right_index"],
    "spine": ["Mid_shoulder", "Nose", "Left_shoulder", "Right_shoulder"],
}


class BlazePoseSpace(MidpointSkeletonSpace):
    """BlazePose landmarks in the body frame (root Mid_hip, image up = -y).

    :param feature_joints: landmarks that become features (default: the upper body, 12 joints,
        36 features; the face landmarks other than the nose are left out).
    """

    joint_roles = {
        "root": "Mid_hip", "spine_top": "Mid_shoulder", "head": "Nose",
        **{f"{role}_{side.lower()}": f"{side}_{joint}" for side in ("Left", "Right")
           for role, joint in (("shoulder", "shoulder"), ("elbow", "elbow"), ("wrist", "wrist"), ("hand", "index"))},
    }

    def __init__(self, feature_joints: list[str] | None = None, name: str = "blazepose", **kwargs):
        super().__init__(
            midpoints=BLAZEPOSE_MIDPOINTS,
            name=name,
            joints=BLAZEPOSE_JOINTS + list(BLAZEPOSE_MIDPOINTS),
            root="Mid_hip",
            left_hip="Left_hip",
            right_hip="Right_hip",
            trunk_chain=["Mid_hip", "Mid_shoulder"],
            up=(0.0, -1.0, 0.0),
            feature_joints=feature_joints or BLAZEPOSE_FEATURE_JOINTS,
            nominal_scale=0.17,
            joint_parts={k: list(v) for k, v in BLAZEPOSE_PARTS.items()},
            **kwargs,
        )

    @classmethod
    def load(cls, path: str | os.PathLike, **kwargs) -> Recording:
        """Load a BlazePose file (:func:`rehabgp.data.blazepose.load_blazepose`)."""
        return load_blazepose(path, **kwargs)


def load(path: str | os.PathLike, **kwargs) -> Recording:
    """Load a BlazePose file (:func:`rehabgp.data.blazepose.load_blazepose`)."""
    return load_blazepose(path, **kwargs)
