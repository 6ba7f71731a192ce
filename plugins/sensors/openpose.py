"""The OpenPose (COCO-18) observation space (2-D, normalised image coordinates, y down, z = 0).

Joint map: COCO-18 has ``Neck`` (between the shoulders) but no pelvis joint, so
the space derives ``MidHip`` (between ``lHip`` and ``rHip``, the root, as in
OpenPose's BODY_25); the lateral axis runs from ``rHip`` to ``lHip``; the
vertical is the image's up, -y; scale ``MidHip`` -> ``Neck`` (about 0.15 image
heights on the samples). The points are 2-D (``z = 0``): the features' forward
component only carries what a rotation of the recording puts there.
"""
from __future__ import annotations

import os

from rehabgp.data.openpose import OPENPOSE_JOINTS, load_openpose
from rehabgp.data.recording import Recording
from rehabgp_plugins.sensors._derived import MidpointSkeletonSpace

__all__ = ["OPENPOSE_MIDPOINTS", "OPENPOSE_FEATURE_JOINTS", "OPENPOSE_PARTS", "OpenPoseSpace", "load"]

OPENPOSE_MIDPOINTS = {"MidHip": ("lHip", "rHip")}
OPENPOSE_FEATURE_JOINTS = [
    "Neck", "Nose",
    "lShoulder", "lElbow", "lWrist",
    "rShoulder", "rElbow", "rWrist",
    "lHip", "rHip",
]
OPENPOSE_PARTS = {
    "left_arm": ["lShoulder", "lElbow", "lWrist"],
    "right_arm": ["rShoulder", "rElbow", "rWrist"],
    "spine": ["Neck", "Nose", "lShoulder", "rShoulder"],
}


class OpenPoseSpace(MidpointSkeletonSpace):
    """OpenPose joints in the body frame (root MidHip, image up = -y).

    :param feature_joints: joints that become features (default: the upper body, 10 joints,
        30 features; eyes and ears are often lost).
    """

    joint_roles = {
        "root": "MidHip", "spine_top": "Neck", "head": "Nose",
        **{f"{role}_{side}": f"{side[0]}{joint}" for side in ("left", "right")
           for role, joint in (("shoulder", "Shoulder"), ("elbow", "Elbow"), ("wrist", "Wrist"))},
    }

    def __init__(self, feature_joints: list[str] | None = None, name: str = "openpose", **kwargs):
        super().__init__(
            midpoints=OPENPOSE_MIDPOINTS,
            name=name,
            joints=OPENPOSE_JOINTS + list(OPENPOSE_MIDPOINTS),
            root="MidHip",
            left_hip="lHip",
            right_hip="rHip",
            trunk_chain=["MidHip", "Neck"],
            up=(0.0, -1.0, 0.0),
            feature_joints=feature_joints or OPENPOSE_FEATURE_JOINTS,
            nominal_scale=0.15,
            joint_parts={k: list(v) for k, v in OPENPOSE_PARTS.items()},
            **{"max_gap": 60, **kwargs},
        )

    @classmethod
    def load(cls, path: str | os.PathLike, **kwargs) -> Recording:
        """Load an OpenPose file (:func:`rehabgp.data.openpose.load_openpose`)."""
        return load_openpose(path, **kwargs)


def load(path: str | os.PathLike, **kwargs) -> Recording:
    """Load an OpenPose file (:func:`rehabgp.data.openpose.load_openpose`)."""
    return load_openpose(path, **kwargs)
