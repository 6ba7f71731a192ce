"""The Vicon/ART observation space (17 targets, metres, z up, 60 Hz).

Joint map: root ``Hips`` (the one pelvis target); the lateral axis runs from
``RightThigh`` to ``LeftThigh`` (the readme lists no hip targets: the thigh
targets, 0.36 m apart on the seated KERAAL subjects and almost static, give the
pelvis' left-right direction); vertical +z (the laboratory frame: z up, x
towards the subject's feet, y to the subject's left); scale ``Hips`` -> ``Chest``
(0.31 m on the samples; the head is left out of the chain because the hiding-
the-face exercise bends the neck).
"""
from __future__ import annotations

import os

from rehabgp.data.recording import Recording
from rehabgp.data.vicon import VICON_TARGETS, load_vicon
from rehabgp.spaces.skeleton import SkeletonSpace

__all__ = ["VICON_FEATURE_JOINTS", "VICON_PARTS", "ViconSpace", "load"]

VICON_FEATURE_JOINTS = [
    "Chest", "Head",
    "LeftShoulder", "LeftArm", "LeftForearm", "LeftHand",
    "RightShoulder", "RightArm", "RightForearm", "RightHand",
    "LeftThigh", "RightThigh",
]
VICON_PARTS = {
    "left_arm": ["LeftShoulder", "LeftArm", "LeftForearm", "LeftHand"],
    "right_arm": ["RightShoulder", "RightArm", "RightForearm", "RightHand"],
    "spine": ["Chest", "Head", "LeftShoulder", "RightShoulder"],
}


class ViconSpace(SkeletonSpace):
    """Vicon targets in the body frame (root Hips, lateral RightThigh -> LeftThigh, z up).

    :param feature_joints: targets that become features (default: the upper body and the
        thighs, 12 targets, 36 features; the feet and tibias of a seated subject barely move).
    """

    joint_roles = {
        # targets sit on the segments: the arm target mid-humerus, the forearm target mid-forearm; the
        # shoulder -> forearm and forearm -> hand directions stand for the upper arm and the forearm
        "root": "Hips", "spine_top": "Chest", "head": "Head",
        **{f"{role}_{side.lower()}": f"{side}{target}" for side in ("Left", "Right")
           for role, target in (("shoulder", "Shoulder"), ("elbow", "Forearm"), ("wrist", "Hand"))},
    }

    def __init__(self, feature_joints: list[str] | None = None, name: str = "vicon", **kwargs):
        super().__init__(
            name=name,
            joints=VICON_TARGETS,
            root="Hips",
            left_hip="LeftThigh",
            right_hip="RightThigh",
            trunk_chain=["Hips", "Chest"],
            up=(0.0, 0.0, 1.0),
            feature_joints=feature_joints or VICON_FEATURE_JOINTS,
            nominal_scale=0.31,
            joint_parts={k: list(v) for k, v in VICON_PARTS.items()},
            **{"max_gap": 30, **kwargs},
        )

    @classmethod
    def load(cls, path: str | os.PathLike, **kwargs) -> Recording:
        """Load a Vicon file (:func:`rehabgp.data.vicon.load_vicon`)."""
        return load_vicon(path, **kwargs)


def load(path: str | os.PathLike, **kwargs) -> Recording:
    """Load a Vicon file (:func:`rehabgp.data.vicon.load_vicon`)."""
    return load_vicon(path, **kwargs)
