"""Poppy Humanoid's body-frame pose features, for DTW pairing with ``dtw_features=pose``.

The chest's up and forward directions and each arm's upper-arm and forearm directions, all in
the body frame, from the plugin's forward kinematics: what a retargeted human skeleton and a robot
program can be compared on without the retargeting's angle branches.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from rehabgp.errors import DataError

__all__ = ["POSE_MOTORS", "pose_features"]

_SPINE = ["abs_y", "abs_x", "abs_z", "bust_y", "bust_x"]
_ARM = ["shoulder_y", "shoulder_x", "arm_z", "elbow_y"]
#: the motors :func:`pose_features` reads
POSE_MOTORS = _SPINE + [f"{s}_{m}" for s in ("l", "r") for m in _ARM]


def pose_features(angles: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """``(T, 16)`` features of motor angles ``(T, M)`` in degrees (columns named by ``names``).

    :raises DataError: if a motor of :data:`POSE_MOTORS` is missing.
    """
    from rehabgp_plugins.poppy_humanoid.retarget import arm_directions, chest_rotation

    names = list(names)
    missing = [m for m in POSE_MOTORS if m not in names]
    if missing:
        raise DataError(f"pose features need the motors {missing}")
    col = {m: np.asarray(angles, dtype=np.float64)[:, names.index(m)] for m in POSE_MOTORS}
    chest = chest_rotation(*(col[m] for m in _SPINE))
    parts = [chest[:, :, 1], chest[:, :, 2]]
    for s, side in (("l", "left"), ("r", "right")):
        upper, fore = arm_directions(*(col[f"{s}_{m}"] for m in _ARM), chest=chest, side=side)
        parts += [upper, fore]
    return np.concatenate(parts, axis=1)
