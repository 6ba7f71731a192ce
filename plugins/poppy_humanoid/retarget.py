"""Geometric retargeting: a human skeleton recording -> Poppy motor angles (degrees, pypot convention).

Everything happens in the skeleton space's body frame (lateral towards the subject's
left, up, forward), which is also the robot's frame (its left, up, its front). With
``Rx``/``Ry``/``Rz`` the right-handed rotations about (lateral, up, forward), the
Poppy model's kinematics in motor degrees are exactly (checked against the URDF):

* chest orientation   ``C = Rx(abs_y) Rz(abs_x) Ry(abs_z) Rx(bust_y) Rz(bust_x)``
  (flexion forward, bending to the right and turning to the left are positive);
* left upper arm      ``d = C Rx(l_shoulder_y) Rz(l_shoulder_x) (-up)``;
* left forearm        ``f = C Rx(l_shoulder_y) Rz(l_shoulder_x) Ry(l_arm_z) Rx(l_elbow_y) (-up)``;
* head                ``C Ry(head_z) Rx(head_y)``;
* the right side is the mirror image: ``r_shoulder_y = l``, ``r_shoulder_x = -l``,
  ``r_arm_z = -l``, ``r_elbow_y = l`` for the reflected (lateral negated) vectors.

The retargeting measures the human chest frame (trunk axis SpineBase -> SpineShoulder,
shoulder line), solves the trunk angles (flexion and bending shared equally by the
``abs`` and ``bust`` motors, rotation on ``abs_z``), then solves each arm in the
resulting chest frame from the upper-arm (shoulder -> elbow) and forearm (elbow ->
wrist) directions. Each arm has two shoulder solutions (``(y, x)`` and
``(y + 180, 180 - x)``); the one nearest the previous frame is kept, so an arm raised
sideways overhead stays on ``shoulder_x`` as the KERAAL programs do. Angles are
clipped to the motor limits.
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError

__all__ = ["KINECT_JOINTS", "rx", "ry", "rz", "chest_rotation", "arm_directions", "solve_trunk", "solve_arm",
           "retarget", "retarget_positions"]

#: the skeleton joints the retargeting reads, as Kinect v2 names them
KINECT_JOINTS = {
    "root": "SpineBase", "spine_top": "SpineShoulder", "neck": "Neck", "head": "Head",
    "shoulder_left": "ShoulderLeft", "elbow_left": "ElbowLeft", "wrist_left": "WristLeft",
    "shoulder_right": "ShoulderRight", "elbow_right": "ElbowRight", "wrist_right": "WristRight",
}

_MIRROR = np.diag([-1.0, 1.0, 1.0])
_DOWN = np.array([0.0, -1.0, 0.0])


def _rot(axis: int, deg: np.ndarray) -> np.ndarray:
    a = np.radians(np.asarray(deg, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def rx(deg):
    """Rotation about the lateral axis (``(..., 3, 3)``)."""
    return _rot(0, deg)


def ry(deg):
    """Rotation about the vertical axis."""
    return _rot(1, deg)


def rz(deg):
    """Rotation about the forward axis."""
    return _rot(2, deg)


def chest_rotation(abs_y, abs_x, abs_z, bust_y, bust_x) -> np.ndarray:
    """The chest's orientation ``(T, 3, 3)`` in the body frame for spine motor angles (degrees)."""
    return rx(abs_y) @ rz(abs_x) @ ry(abs_z) @ rx(bust_y) @ rz(bust_x)


def arm_directions(shoulder_y, shoulder_x, arm_z, elbow_y, chest: np.ndarray | None = None,
                   side: str = "left") -> tuple[np.ndarray, np.ndarray]:
    """Unit upper-arm and forearm directions ``(T, 3)`` in the body frame for one arm's motor angles."""
    sy, sx, az, el = (np.asarray(v, dtype=np.float64) for v in (shoulder_y, shoulder_x, arm_z, elbow_y))
    if side == "right":
        sx, az = -sx, -az
    S = rx(sy) @ rz(sx)
    d = S @ _DOWN
    f = S @ ry(az) @ rx(el) @ _DOWN
    if side == "right":
        d, f = d @ _MIRROR, f @ _MIRROR
    if chest is not None:
        d = np.einsum("tij,tj->ti", chest, d)
        f = np.einsum("tij,tj->ti", chest, f)
    return d, f


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n < 1e-12, 1.0, n)


def _wrap(a):
    return (np.asarray(a) + 180.0) % 360.0 - 180.0


def _split_trunk(p: np.ndarray) -> np.ndarray:
    flex, bend, turn = p[..., 0], p[..., 1], p[..., 2]
    return np.stack([flex / 2, bend / 2, turn, flex / 2, bend / 2], axis=-1)


def solve_trunk(chest: np.ndarray, iterations: int = 8) -> np.ndarray:
    """Spine motor angles ``(T, 5)`` (abs_y, abs_x, abs_z, bust_y, bust_x) whose chest best matches ``chest``.

    :param chest: target orientations ``(T, 3, 3)`` (columns: lateral, up, forward of the chest).
    """
    chest = np.asarray(chest, dtype=np.float64)
    up = chest[:, :, 1]
    flex = np.degrees(np.arctan2(up[:, 2], up[:, 1]))
    bend = -np.degrees(np.arcsin(np.clip(up[:, 0], -1, 1)))   # positive: to the right
    M = np.swapaxes(rx(flex) @ rz(bend), -1, -2) @ chest
    turn = np.degrees(np.arctan2(M[:, 0, 2], M[:, 0, 0]))
    p = np.stack([flex, bend, turn], axis=1)

    def residual(params):
        return (chest_rotation(*np.moveaxis(_split_trunk(params), -1, 0)) - chest).reshape(len(params), 9)

    eps = 1e-3
    for _ in range(iterations):
        r = residual(p)
        J = np.stack([(residual(p + eps * np.eye(3)[k]) - r) / eps for k in range(3)], axis=2)
        JtJ = np.einsum("tki,tkj->tij", J, J) + 1e-6 * np.eye(3)
        step = np.linalg.solve(JtJ, -np.einsum("tki,tk->ti", J, r)[..., None])[..., 0]
        p = p + np.clip(step, -30, 30)
    return _split_trunk(p)


def _arm_candidates(d: np.ndarray, f: np.ndarray):
    """The two shoulder solutions, each as (sy, sx, az, el, weight) arrays for the left-arm convention."""
    sx1 = np.degrees(np.arctan2(d[:, 0], np.hypot(d[:, 1], d[:, 2])))
    sy1 = np.degrees(np.arctan2(-d[:, 2], -d[:, 1]))
    out = []
    for sy, sx in ((sy1, sx1), (sy1 + 180.0, 180.0 - sx1)):
        S = rx(sy) @ rz(sx)
        fl = np.einsum("tji,tj->ti", S, f)   # S^T f: the forearm in the upper-arm frame
        el = -np.degrees(np.arccos(np.clip(-fl[:, 1], -1, 1)))
        w = np.hypot(fl[:, 0], fl[:, 2])
        out.append((sy, sx, fl, el, w))
    return out


def solve_arm(d: np.ndarray, f: np.ndarray, limits: Sequence[tuple[float, float]],
              prior_weight: float = 0.05, natural_shoulder_y: float = -60.0, natural_weight: float = 1.0) -> np.ndarray:
    """Left-arm motor angles ``(T, 4)`` (shoulder_y, shoulder_x, arm_z, elbow_y) for directions in the chest frame.

    :param d: upper-arm directions ``(T, 3)`` (shoulder -> elbow), chest frame.
    :param f: forearm directions ``(T, 3)`` (elbow -> wrist), chest frame.
    :param limits: the four motors' ``(low, high)``, used to choose between solutions.
    :param prior_weight: pull of the previous frame's arm rotation when the elbow is straight
        (there the rotation about the upper arm is undetermined).
    :param natural_shoulder_y: the shoulder_y the choice between the two shoulder solutions
        leans towards (cost ``natural_weight`` per degree away); away from the singular
        sideways-horizontal arm, continuity with the previous frame outweighs it.
    """
    d, f = _unit(np.asarray(d, dtype=np.float64)), _unit(np.asarray(f, dtype=np.float64))
    T = len(d)
    cands = _arm_candidates(d, f)
    lows = np.array([lo for lo, _ in limits])
    highs = np.array([hi for _, hi in limits])
    out = np.zeros((T, 4))
    prev = None
    for t in range(T):
        best, best_cost = None, np.inf
        for k, (sy, sx, fl, el, w) in enumerate(cands):
            g_prev = 0.0 if prev is None else prev[2]
            pull = prior_weight * max(0.0, 1.0 - w[t] / 0.15)
            gv = np.array([fl[t, 0], fl[t, 2]]) + pull * np.array([np.sin(np.radians(g_prev)),
                                                                   np.cos(np.radians(g_prev))])
            g = np.degrees(np.arctan2(gv[0], gv[1]))
            a_sy, a_sx = sy[t], sx[t]
            if prev is None:
                # the representation of shoulder_y inside its limits, if any
                a_sy = _wrap(a_sy)
                if a_sy > highs[0]:
                    a_sy -= 360.0
                elif a_sy < lows[0]:
                    a_sy += 360.0
                g = _wrap(g)
            else:
                a_sy = prev[0] + _wrap(a_sy - prev[0])
                a_sx = prev[1] + _wrap(a_sx - prev[1])
                g = prev[2] + _wrap(g - prev[2])
            cand = np.array([a_sy, a_sx, g, el[t]])
            excess = np.maximum(lows - cand, 0) + np.maximum(cand - highs, 0)
            cost = 10.0 * excess.sum()
            # a preference for the natural representation (arm between forwards-down and up-sideways)
            cost += natural_weight * abs(_wrap(a_sy - natural_shoulder_y))
            if prev is not None:
                cosx = abs(np.cos(np.radians(a_sx)))
                cost += cosx * abs(a_sy - prev[0]) + abs(a_sx - prev[1]) + w[t] * abs(g - prev[2])
            if cost < best_cost:
                best, best_cost = cand, cost
        out[t] = best
        prev = best
    return np.clip(out, lows, highs)


def _positions(recording: Recording, joints: Mapping[str, str], space=None) -> dict[str, np.ndarray]:
    if recording.kind != "skeleton":
        raise DataError("retargeting needs a skeleton recording", recording.metadata.get("source"))
    missing = [n for n in joints.values() if n not in recording.names]
    if missing:
        raise DataError(f"retargeting needs the joints {missing}", recording.metadata.get("source"))
    if space is None:
        from rehabgp.spaces.kinect import KinectV2Space

        space = KinectV2Space()
    pos = space.body_positions(recording)
    return {key: pos[:, recording.names.index(name)] for key, name in joints.items()}


def retarget_positions(P: Mapping[str, np.ndarray], motor_names: Sequence[str],
                       limits: Mapping[str, tuple[float, float]]) -> np.ndarray:
    """Motor angles ``(T, M)`` from body-frame joint positions ``{role: (T, 3)}`` (roles of :data:`KINECT_JOINTS`)."""
    up = _unit(P["spine_top"] - P["root"])
    lat = P["shoulder_left"] - P["shoulder_right"]
    lat = _unit(lat - np.sum(lat * up, axis=1, keepdims=True) * up)
    fwd = np.cross(lat, up)
    target = np.stack([lat, up, fwd], axis=2)
    spine_motors = ["abs_y", "abs_x", "abs_z", "bust_y", "bust_x"]
    spine = solve_trunk(target)
    lo = np.array([limits[m][0] for m in spine_motors])
    hi = np.array([limits[m][1] for m in spine_motors])
    spine = np.clip(spine, lo, hi)
    C = chest_rotation(*spine.T)
    Ct = np.swapaxes(C, 1, 2)
    values = dict(zip(spine_motors, spine.T))

    def local(v):
        return np.einsum("tij,tj->ti", Ct, v)

    for side, s in (("left", "l"), ("right", "r")):
        d = local(_unit(P[f"elbow_{side}"] - P[f"shoulder_{side}"]))
        f = local(_unit(P[f"wrist_{side}"] - P[f"elbow_{side}"]))
        names = [f"{s}_shoulder_y", f"{s}_shoulder_x", f"{s}_arm_z", f"{s}_elbow_y"]
        lims = [limits[n] for n in names]
        if side == "right":
            d, f = d @ _MIRROR, f @ _MIRROR
            lims = [lims[0], (-lims[1][1], -lims[1][0]), (-lims[2][1], -lims[2][0]), lims[3]]
        a = solve_arm(d, f, lims)
        if side == "right":
            a[:, 1], a[:, 2] = -a[:, 1], -a[:, 2]
        values.update(dict(zip(names, a.T)))
    if "head" in P and "neck" in P:
        h = local(_unit(P["head"] - P["neck"]))
        values["head_y"] = np.degrees(np.arctan2(h[:, 2], h[:, 1]))
        values["head_z"] = np.zeros(len(h))
    out = np.zeros((len(up), len(motor_names)))
    for i, m in enumerate(motor_names):
        if m in values:
            out[:, i] = np.clip(values[m], limits[m][0], limits[m][1])
    return out


def retarget(recording: Recording, motor_names: Sequence[str] | None = None,
             limits: Mapping[str, tuple[float, float]] | None = None, joints: Mapping[str, str] | None = None,
             space=None) -> np.ndarray:
    """Poppy motor angles ``(T, M)`` in degrees imitating a skeleton recording.

    :param recording: a skeleton recording (Kinect v2 joint names by default).
    :param motor_names: the output columns (default: the 13 upper-body motors); head
        motors get ``head_y`` from the neck -> head direction and ``head_z = 0``.
    :param limits: motor limits (default: the plugin's).
    :param joints: ``{role: joint name}`` for another skeleton (roles of :data:`KINECT_JOINTS`).
    :param space: the skeleton space giving body-frame positions (default: Kinect v2).
    """
    from rehabgp_plugins.poppy_humanoid import UPPER_BODY_MOTORS
    from rehabgp_plugins.poppy_humanoid.conversion import motor_limits

    motor_names = list(UPPER_BODY_MOTORS if motor_names is None else motor_names)
    limits = motor_limits() if limits is None else limits
    roles = dict(KINECT_JOINTS if joints is None else joints)
    need = {"root", "spine_top", "shoulder_left", "elbow_left", "wrist_left", "shoulder_right", "elbow_right",
            "wrist_right"}
    if not need <= set(roles):
        raise DataError(f"retargeting joint map lacks roles {sorted(need - set(roles))}")
    if not any(m.startswith("head") for m in motor_names):
        roles.pop("head", None)
        roles.pop("neck", None)
    P = _positions(recording, roles, space)
    return retarget_positions(P, motor_names, limits)
