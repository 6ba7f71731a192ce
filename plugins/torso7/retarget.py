"""Retargeting a human skeleton to torso7: waist turn from the shoulder line, arms by least squares.

The skeleton space gives joint positions in the body frame (lateral towards the left, up,
forward). The waist angle is the turn of the shoulder line about the vertical; in the
torso frame that leaves, each arm's 7 joints are fitted (damped Gauss-Newton, all frames
at once, within the limits) so that the model's upper arm, forearm and hand point along
the human's shoulder -> elbow, elbow -> wrist and wrist -> hand directions. The wrist
roll, which the directions cannot tell, is pulled towards 0.
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError
from rehabgp.sim.kinematics import BODY_FROM_WORLD, forward_kinematics

__all__ = ["KINECT_JOINTS", "arm_directions", "fit_arm", "retarget", "pose_skeleton"]

KINECT_JOINTS = {
    "root": "SpineBase", "shoulder_left": "ShoulderLeft", "elbow_left": "ElbowLeft", "wrist_left": "WristLeft",
    "hand_left": "HandLeft", "shoulder_right": "ShoulderRight", "elbow_right": "ElbowRight",
    "wrist_right": "WristRight", "hand_right": "HandRight",
}
_DOWN = np.array([0.0, 0.0, -1.0])   # every arm link points along its -z axis


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n < 1e-12, 1.0, n)


def arm_directions(q_deg: Mapping[str, np.ndarray], side: str) -> np.ndarray:
    """Upper arm, forearm and hand directions ``(T, 3, 3)`` in the body frame of the torso (waist at 0)."""
    from rehabgp_plugins.torso7.model import JOINTS

    q = {k: np.radians(v) for k, v in q_deg.items()}
    poses = forward_kinematics(JOINTS, q)
    out = [np.einsum("ij,tj->ti", BODY_FROM_WORLD, poses[f"{side}_{link}"][0] @ _DOWN)
           for link in ("upper_arm", "forearm", "hand")]
    return np.stack(out, axis=1)


def fit_arm(targets: np.ndarray, side: str, limits: Mapping[str, tuple[float, float]],
            weights: Sequence[float] = (1.0, 1.0, 0.3), iterations: int = 12) -> np.ndarray:
    """Arm angles ``(T, 7)`` in degrees whose directions best match ``targets`` ``(T, 3, 3)``."""
    from rehabgp_plugins.torso7.model import ARM_JOINTS

    names = [f"{side}_{j}" for j in ARM_JOINTS]
    lo = np.array([limits[n][0] for n in names])
    hi = np.array([limits[n][1] for n in names])
    d = targets[:, 0]
    T = len(d)
    q = np.zeros((T, 7))
    q[:, 0] = np.degrees(np.arctan2(d[:, 2], -d[:, 1]))          # pitch: the exact shoulder solution
    q[:, 0] = np.where(q[:, 0] < lo[0] - 30, q[:, 0] + 360, q[:, 0])
    q[:, 1] = np.degrees(np.arcsin(np.clip(d[:, 0] * (1 if side == "l" else -1), -1, 1)))
    q = np.clip(q, lo, hi)
    w = np.repeat(np.asarray(weights, dtype=np.float64), 3)
    prior = np.array([0, 0, 0.02, 0, 0.05, 0.05, 0.3])            # weak pull to 0 of the ill-determined joints

    def residual(qq):
        dirs = arm_directions({n: qq[:, k] for k, n in enumerate(names)}, side)
        r = ((dirs - targets).reshape(T, 9)) * w
        return np.concatenate([r, np.radians(qq) * prior], axis=1)

    eps = 0.5
    for _ in range(iterations):
        r = residual(q)
        J = np.stack([(residual(q + eps * np.eye(7)[k]) - r) / eps for k in range(7)], axis=2)
        H = np.einsum("tki,tkj->tij", J, J) + 1e-4 * np.eye(7)
        step = np.linalg.solve(H, -np.einsum("tki,tk->ti", J, r)[..., None])[..., 0]
        q = np.clip(q + np.clip(step, -40, 40), lo, hi)
    return q


def retarget(recording: Recording, motor_names: Sequence[str] | None = None,
             limits: Mapping[str, tuple[float, float]] | None = None, joints: Mapping[str, str] | None = None,
             space=None) -> np.ndarray:
    """torso7 motor angles ``(T, M)`` in degrees imitating a skeleton recording (Kinect v2 names by default)."""
    from rehabgp_plugins.torso7 import limits_deg
    from rehabgp_plugins.torso7.model import MOTORS

    motor_names = list(MOTORS if motor_names is None else motor_names)
    limits = limits_deg() if limits is None else limits
    if recording.kind != "skeleton":
        raise DataError("retargeting needs a skeleton recording", recording.metadata.get("source"))
    if space is None:
        from rehabgp.spaces.kinect import KinectV2Space

        space = KinectV2Space()
    roles = dict(joints or getattr(space, "joint_roles", None) or KINECT_JOINTS)
    lacking = sorted(set(KINECT_JOINTS) - set(roles))
    if lacking:
        raise DataError(f"torso7's retargeting needs the roles {lacking}, which space {space.name!r} does not name",
                        recording.metadata.get("source"))
    try:
        P = space.role_positions(recording, {k: roles[k] for k in KINECT_JOINTS})
    except DataError as exc:
        raise DataError(f"retargeting needs the joints {exc.reason.split('the joints ')[-1]}",
                        recording.metadata.get("source")) from None
    line = P["shoulder_left"] - P["shoulder_right"]
    waist = np.clip(np.degrees(np.arctan2(-line[:, 2], line[:, 0])), *limits["waist_z"])
    a = np.radians(waist)
    c, s = np.cos(a), np.sin(a)
    # Ry(-waist): from the body frame to the turned torso's frame
    Rinv = np.zeros((len(a), 3, 3))
    Rinv[:, 0, 0], Rinv[:, 0, 2], Rinv[:, 1, 1], Rinv[:, 2, 0], Rinv[:, 2, 2] = c, -s, 1.0, s, c
    values = {"waist_z": waist}
    for side, s_ in (("left", "l"), ("right", "r")):
        vecs = [P[f"elbow_{side}"] - P[f"shoulder_{side}"], P[f"wrist_{side}"] - P[f"elbow_{side}"],
                P[f"hand_{side}"] - P[f"wrist_{side}"]]
        targets = np.stack([_unit(np.einsum("tij,tj->ti", Rinv, v)) for v in vecs], axis=1)
        q = fit_arm(targets, s_, limits)
        from rehabgp_plugins.torso7.model import ARM_JOINTS

        values.update({f"{s_}_{j}": q[:, k] for k, j in enumerate(ARM_JOINTS)})
    out = np.zeros((len(a), len(motor_names)))
    for i, m in enumerate(motor_names):
        if m not in values:
            raise DataError(f"torso7 has no motor {m!r}")
        out[:, i] = values[m]
    return out


def pose_skeleton(angles: np.ndarray, motor_names: Sequence[str] | None = None, fps: float = 30.0) -> Recording:
    """A Kinect v2 skeleton of torso7 posed by ``angles (T, M)`` (degrees): the retargeting round trip's input.

    Body frame (lateral left, up, forward; metres): the shoulders, elbows, wrists and hands at
    the arm links' origins and the hand's tip, the spine on the torso's axis, the hips beside
    the base; the joints torso7 has no link for (head, thumbs, legs) at fixed places.
    """
    from rehabgp.spaces.kinect import KINECT_V2_JOINTS
    from rehabgp_plugins.torso7.model import HAND, JOINTS, MOTORS

    names = list(MOTORS if motor_names is None else motor_names)
    A = np.atleast_2d(np.asarray(angles, dtype=np.float64))
    poses = forward_kinematics(JOINTS, {m: np.radians(A[:, k]) for k, m in enumerate(names)})

    def at(link: str, offset=(0.0, 0.0, 0.0)) -> np.ndarray:
        R, p = poses[link]
        return (p + R @ np.asarray(offset)) @ BODY_FROM_WORLD.T

    P = {"SpineBase": at("torso"), "SpineMid": at("torso", (0, 0, 0.2)), "SpineShoulder": at("torso", (0, 0, 0.42)),
         "Neck": at("torso", (0, 0, 0.48)), "Head": at("torso", (0, 0, 0.6))}
    for s, side in (("l", "Left"), ("r", "Right")):
        P[f"Shoulder{side}"] = at(f"{s}_shoulder_link")
        P[f"Elbow{side}"] = at(f"{s}_forearm")
        P[f"Wrist{side}"] = at(f"{s}_wrist_link")
        P[f"Hand{side}"] = at(f"{s}_hand", (0, 0, -HAND))
        P[f"HandTip{side}"] = at(f"{s}_hand", (0, 0, -1.4 * HAND))
        P[f"Thumb{side}"] = at(f"{s}_hand", (0, 0.3 * HAND, -0.7 * HAND))
    legs = {"Hip": (0.1, 0.0, 0.0), "Knee": (0.1, -0.4, 0.0), "Ankle": (0.1, -0.8, 0.0), "Foot": (0.1, -0.8, 0.1)}
    for joint, (x, y, z) in legs.items():
        P[f"{joint}Left"] = at("base") + [x, y, z]
        P[f"{joint}Right"] = at("base") + [-x, y, z]
    frames = np.stack([P[j] for j in KINECT_V2_JOINTS], axis=1)
    return Recording(frames, float(fps), list(KINECT_V2_JOINTS), kind="skeleton",
                     metadata={"source": "torso7 pose_skeleton"})
