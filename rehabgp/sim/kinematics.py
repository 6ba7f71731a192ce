"""Forward kinematics of a revolute-joint tree in numpy (no PyBullet needed).

Works on any table of joints with URDF fields (``name``, ``parent``, ``child``, ``xyz``,
``rpy``, ``axis``), such as :class:`rehabgp.sim.urdfgen.RevoluteJoint`; robot plugins use
it for retargeting and tests use it to check a URDF's kinematics.
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

__all__ = ["rpy_matrix", "axis_angle_matrix", "forward_kinematics", "BODY_FROM_WORLD"]

#: rows (lateral-left, up, forward) in the world coordinates every rehabgp robot model uses
#: (x towards the robot's left, y towards its back, z up): ``body = BODY_FROM_WORLD @ world``
BODY_FROM_WORLD = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def rpy_matrix(rpy) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def axis_angle_matrix(axis, angle) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` about the unit ``axis`` by ``angle`` (radians, scalar or array)."""
    axis = np.asarray(axis, dtype=np.float64)
    axis = axis / np.linalg.norm(axis)
    angle = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(angle)[..., None, None], np.sin(angle)[..., None, None]
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def forward_kinematics(joints: Sequence, q: Mapping[str, np.ndarray | float]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """World poses of every link frame for joint positions ``q`` (radians; missing joints at 0).

    :param joints: the tree's joints, each parent listed before its children.
    :param q: ``{joint: (T,) or scalar}``.
    :returns: ``{link: (R (T, 3, 3), p (T, 3))}``; the root link is at the origin.
    """
    values = {k: np.atleast_1d(np.asarray(v, dtype=np.float64)) for k, v in q.items()}
    T = max((v.shape[0] for v in values.values()), default=1)
    root = joints[0].parent
    poses = {root: (np.broadcast_to(np.eye(3), (T, 3, 3)).copy(), np.zeros((T, 3)))}
    for j in joints:
        if j.parent not in poses:
            raise ValueError(f"joint {j.name!r}: its parent link {j.parent!r} comes later or is unknown")
        R_p, p_p = poses[j.parent]
        angle = np.broadcast_to(values.get(j.name, np.zeros(1)), (T,))
        R_c = R_p @ rpy_matrix(j.rpy) @ axis_angle_matrix(j.axis, angle)
        p_c = p_p + R_p @ np.asarray(j.xyz, dtype=np.float64)
        poses[j.child] = (R_c, p_c)
    return poses
