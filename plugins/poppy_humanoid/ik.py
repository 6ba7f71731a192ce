"""Poppy's upper-body inverse kinematics over a whole trajectory (the retargeting's solver).

Frames are the body frame's (lateral towards the robot's left, up, forward); angles are
motor degrees. The forward model is :mod:`.retarget`'s closed form (checked against the
URDF): ``d = Rx(shoulder_y) Rz(shoulder_x) (-up)`` for the upper arm and
``f = Rx(shoulder_y) Rz(shoulder_x) Ry(arm_z) Rx(elbow_y) (-up)`` for the forearm (left-arm
convention; the right arm is solved mirrored).

**Branches.** An upper-arm direction has two shoulder solutions, ``(y, x)`` and
``(y + 180, 180 - x)``; they meet where the arm points sideways (``shoulder_x = +-90``),
the only place where the robot can pass from one to the other without a jump. Which one
a frame takes is chosen for the whole trajectory at once (Viterbi over the two branches):
each frame pays for its distance from a natural ``shoulder_y`` (-60: between forwards-down
and overhead-sideways, the arm raised sideways and overhead on ``shoulder_x`` as the KERAAL
programs do) weighted by how well the frame determines ``shoulder_y`` (``|cos shoulder_x|``),
plus the degrees by which it exceeds a motor limit (what clipping will cost it), and each
step pays for the motor motion it implies. The elbow only bends one way
(``elbow_y <= 0``), which fixes the humeral rotation ``arm_z`` of each branch.

**Continuity.** The closed-form solution of one frame is undetermined where the arm points
sideways (``shoulder_y`` and ``arm_z`` turn about the same axis) or the elbow is straight
(``arm_z`` turns the forearm about itself). The chosen path is therefore refined by
Gauss-Newton over the whole trajectory: the directions' squared errors plus a small penalty
``smoothness * |q_t - q_(t-1)|^2`` (degrees), whose banded normal equations are solved at once.
Where the data determine an angle the penalty is negligible (about 1% of one degree's cost);
where they do not, the angle moves as little as it can between the frames that do. Where the
elbow is straight, ``arm_z`` follows the thumb if the skeleton's hands are rigid on the
forearms (the robot's own), else the assumption of no humeral rotation beyond the arm's swing
(:func:`untwisted_side`).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy.linalg import solveh_banded

__all__ = ["arm_forward", "arm_candidates", "untwisted_side", "choose_branches", "refine", "solve_arm", "solve_trunk",
           "trunk_forward"]

_DOWN = np.array([0.0, -1.0, 0.0])
_UP = np.array([0.0, 1.0, 0.0])
_FORWARD = np.array([0.0, 0.0, 1.0])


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


def _wrap(a):
    return (np.asarray(a, dtype=np.float64) + 180.0) % 360.0 - 180.0


def arm_forward(q: np.ndarray) -> np.ndarray:
    """``(T, 9)``: upper-arm, forearm and thumb-side unit directions of left-arm angles ``q (T, 4)``.

    The thumb side is the forearm frame's forward axis: forwards with the arm hanging at
    ``arm_z = 0``, as a human's thumb with the palm towards the thigh, and up with the elbow
    bent; it turns with ``arm_z`` even where the elbow is straight.
    """
    S = _rot(0, q[:, 0]) @ _rot(2, q[:, 1])
    F = S @ _rot(1, q[:, 2]) @ _rot(0, q[:, 3])
    return np.concatenate([S @ _DOWN, F @ _DOWN, F @ _FORWARD], axis=1)


def arm_candidates(d: np.ndarray, f: np.ndarray, h: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The two closed-form solutions ``(2, T, 4)`` and how well the forearm determines ``arm_z``
    (the elbow's bend ``|sin elbow_y|``) ``(2, T)``.

    ``arm_z`` comes from the forearm where the elbow is bent (``|sin elbow_y|`` > 0.3), else from
    the thumb side ``h`` if given (a sensor's thumb is the noisier: the branch choice trusts
    ``arm_z`` only as far as the forearm determines it).
    """
    sx = np.degrees(np.arctan2(d[:, 0], np.hypot(d[:, 1], d[:, 2])))
    sy = np.degrees(np.arctan2(-d[:, 2], -d[:, 1]))
    out, bend = [], []
    for a_sy, a_sx in ((sy, sx), (sy + 180.0, 180.0 - sx)):
        S = _rot(0, a_sy) @ _rot(2, a_sx)
        fl = np.einsum("tji,tj->ti", S, f)          # the forearm in the upper-arm frame
        el = -np.degrees(np.arccos(np.clip(-fl[:, 1], -1.0, 1.0)))
        az = np.degrees(np.arctan2(fl[:, 0], fl[:, 2]))
        w = np.hypot(fl[:, 0], fl[:, 2])
        if h is not None:
            hl = np.einsum("tji,tj->ti", S, h)
            az = np.where(w > 0.3, az, np.degrees(np.arctan2(hl[:, 0], hl[:, 2])))
        out.append(np.stack([_wrap(a_sy), _wrap(a_sx), az, el], axis=1))
        bend.append(w)
    return np.stack(out), np.stack(bend)


def untwisted_side(d: np.ndarray) -> np.ndarray:
    """``(T, 3)``: the thumb side of an arm swung from hanging down to ``d`` by the shortest rotation.

    Where the elbow is straight nothing in the arm's joints shows its humeral rotation; the
    retargeting then assumes none beyond that swing (an arm raised sideways or forwards keeps
    its thumb forwards or up, as the KERAAL programs hold straight arms).
    """
    a = np.broadcast_to(_DOWN, d.shape)
    axis = np.cross(a, d)
    sin = np.linalg.norm(axis, axis=1)
    cos = np.sum(a * d, axis=1)
    k = np.where(sin[:, None] > 1e-9, axis / np.maximum(sin, 1e-12)[:, None], np.array([1.0, 0.0, 0.0]))
    v = np.broadcast_to(_FORWARD, d.shape)
    kv = np.sum(k * v, axis=1)[:, None]
    return v * cos[:, None] + np.cross(k, v) * sin[:, None] + k * kv * (1.0 - cos[:, None])


def _into_limits(value: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """The representation ``value + 360 k`` inside ``[lo, hi]`` nearest the middle, else ``value``."""
    mid = (lo + hi) / 2.0
    best = mid + _wrap(value - mid)
    for k in (-360.0, 360.0):
        alt = best + k
        better = (alt >= lo) & (alt <= hi) & ~((best >= lo) & (best <= hi))
        best = np.where(better, alt, best)
    return best


def _excess(q: np.ndarray, lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
    return (np.maximum(lows - q, 0.0) + np.maximum(q - highs, 0.0)).sum(axis=-1)


def choose_branches(cands: np.ndarray, bend: np.ndarray, lows: np.ndarray, highs: np.ndarray,
                    natural_shoulder_y: float = -60.0, natural_weight: float = 1.0,
                    limit_weight: float = 1.0) -> np.ndarray:
    """The branch ``(T,)`` (0 or 1) of each frame minimising prior, limit and motion costs (Viterbi)."""
    n_branch, T, _ = cands.shape
    reps = cands.copy()
    for j in range(3):
        reps[..., j] = _into_limits(cands[..., j], lows[j], highs[j])
    cos_x = np.abs(np.cos(np.radians(cands[..., 1])))
    excess = _excess(reps[..., [0, 1, 3]], lows[[0, 1, 3]], highs[[0, 1, 3]])
    excess = excess + bend * _excess(reps[..., [2]], lows[[2]], highs[[2]])
    unary = natural_weight * cos_x * np.abs(_wrap(cands[..., 0] - natural_shoulder_y)) + limit_weight * excess
    cost = unary[:, 0].copy()
    back = np.zeros((T, n_branch), dtype=int)
    for t in range(1, T):
        step = np.zeros((n_branch, n_branch))
        for i in range(n_branch):
            delta = np.abs(_wrap(cands[:, t] - cands[i, t - 1]))
            step[i] = cos_x[:, t] * delta[:, 0] + delta[:, 1] + bend[:, t] * delta[:, 2] + delta[:, 3]
        total = cost[:, None] + step
        back[t] = np.argmin(total, axis=0)
        cost = total[back[t], np.arange(n_branch)] + unary[:, t]
    path = np.zeros(T, dtype=int)
    path[-1] = int(np.argmin(cost))
    for t in range(T - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return path


def _unwrapped(q: np.ndarray, lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
    """A continuous representation of a path of angles, started inside the limits."""
    out = q.copy()
    for j in range(3):
        out[0, j] = _into_limits(q[0, j], lows[j], highs[j])
        out[1:, j] = out[0, j] + np.cumsum(_wrap(np.diff(q[:, j])))
        # shift the whole path by turns if that brings more of it inside the limits
        shifts = [k * 360.0 for k in (-1, 0, 1)]
        inside = [np.sum((out[:, j] + s >= lows[j]) & (out[:, j] + s <= highs[j])) for s in shifts]
        out[:, j] += shifts[int(np.argmax(inside))]
    return out


def refine(q0: np.ndarray, target: np.ndarray, forward, lows: np.ndarray, highs: np.ndarray,
           smoothness: float = 3e-6, iterations: int = 10, eps: float = 1e-3) -> np.ndarray:
    """Gauss-Newton over a trajectory: ``sum |forward(q_t) - target_t|^2 + smoothness sum |q_t - q_(t-1)|^2``.

    :param q0: the starting angles ``(T, P)`` (degrees).
    :param target: ``(T, K)`` what ``forward`` should give.
    :param forward: ``(T, P) -> (T, K)``, vectorised over frames.
    """
    q = np.clip(np.asarray(q0, dtype=np.float64), lows, highs)
    T, P = q.shape
    band = np.zeros((P + 1, T * P))
    for _ in range(iterations):
        r = forward(q) - target
        J = np.stack([(forward(q + eps * np.eye(P)[k]) - forward(q - eps * np.eye(P)[k])) / (2 * eps)
                      for k in range(P)], axis=2)                       # (T, K, P)
        H = np.einsum("tki,tkj->tij", J, J)
        g = np.einsum("tki,tk->ti", J, r)
        dq = np.diff(q, axis=0)
        g[1:] += smoothness * dq
        g[:-1] -= smoothness * dq
        diag = np.full(T, 2.0 * smoothness)
        diag[[0, -1]] = smoothness
        H[:, np.arange(P), np.arange(P)] += diag[:, None] + 1e-9
        # upper banded storage (solveh_banded): band[P - o, c] = A[c - o, c]
        band[:] = 0.0
        for o in range(P):
            for i in range(P - o):
                band[P - o, np.arange(T) * P + i + o] = H[:, i, i + o]
        band[0, P:] = -smoothness
        step = solveh_banded(band, -g.reshape(-1)).reshape(T, P)
        q = np.clip(q + np.clip(step, -30.0, 30.0), lows, highs)
        if np.abs(step).max() < 1e-7:
            break
    return q


def solve_arm(d: np.ndarray, f: np.ndarray, limits: Sequence[tuple[float, float]], h: np.ndarray | None = None,
              natural_shoulder_y: float = -60.0, natural_weight: float = 1.0, thumb_weight: float = 0.3,
              twist_weight: float = 0.3, smoothness: float = 3e-6, singular_cos: float = 0.1,
              reliable: np.ndarray | None = None) -> np.ndarray:
    """Left-arm motor angles ``(T, 4)`` (shoulder_y, shoulder_x, arm_z, elbow_y) for directions in the chest frame.

    :param d: upper-arm directions ``(T, 3)`` (shoulder -> elbow).
    :param f: forearm directions ``(T, 3)`` (elbow -> wrist).
    :param limits: the four motors' ``(low, high)``.
    :param h: the thumb side ``(T, 3)`` (wrist -> thumb, across the forearm), or ``None``: with it,
        ``arm_z`` is determined where the elbow is straight too.
    :param natural_shoulder_y: the ``shoulder_y`` the choice of branch leans towards.
    :param natural_weight: its cost per degree away (times ``|cos shoulder_x|``).
    :param thumb_weight: the thumb side's weight against the arm directions' (1).
    :param twist_weight: without a thumb, the weight of :func:`untwisted_side` (no humeral rotation
        beyond the swing of the upper arm from hanging down) where the elbow is straight.
    :param smoothness: the trajectory penalty per squared degree of motion between frames.
    :param singular_cos: frames whose ``|cos shoulder_x|`` is below it (the arm sideways) take the
        branch and starting angles of their neighbours.
    :param reliable: ``(T,)`` booleans, ``False`` where the arm's joints are not to be believed (a tracking
        error): such frames neither choose the branch nor pull on the angles, which follow their neighbours.
    """
    d = np.asarray(d, dtype=np.float64)
    f = np.asarray(f, dtype=np.float64)
    d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    f = f / np.maximum(np.linalg.norm(f, axis=1, keepdims=True), 1e-12)
    lows = np.array([lo for lo, _ in limits], dtype=np.float64)
    highs = np.array([hi for _, hi in limits], dtype=np.float64)
    if h is None:
        h, weight = untwisted_side(d), twist_weight
    else:
        h, weight = np.asarray(h, dtype=np.float64), thumb_weight
    h = h - np.sum(h * f, axis=1, keepdims=True) * f
    h = h / np.maximum(np.linalg.norm(h, axis=1, keepdims=True), 1e-12)
    cands, bend = arm_candidates(d, f, h)
    # within about 6 degrees of pointing sideways, shoulder_y (and arm_z with it) is noise: such frames
    # neither choose the branch nor pay for motion; they start from their neighbours' solution
    trusted = np.ones(len(d), dtype=bool) if reliable is None else np.asarray(reliable, dtype=bool)
    if not trusted.any():
        trusted = np.ones(len(d), dtype=bool)
    kept = np.flatnonzero((np.abs(np.cos(np.radians(cands[0, :, 1]))) >= singular_cos) & trusted)
    if len(kept) == 0:
        kept = np.flatnonzero(trusted)
    path = choose_branches(cands[:, kept], bend[:, kept], lows, highs, natural_shoulder_y, natural_weight)
    q_kept = _unwrapped(cands[path, kept], lows, highs)
    q0 = np.stack([np.interp(np.arange(len(d)), kept, q_kept[:, j]) for j in range(4)], axis=1)
    # the thumb only speaks where the forearm cannot (a straight elbow): elsewhere a sensor's thumb,
    # placed by its own convention, would pull the arm away from the directions it measures
    w_side = weight * np.clip(1.0 - bend[0] / 0.3, 0.0, 1.0)
    w = np.concatenate([np.ones((len(d), 6)), np.repeat(w_side[:, None], 3, axis=1)], axis=1) * trusted[:, None]
    target = np.concatenate([d, f, h], axis=1) * w
    return refine(q0, target, lambda q: arm_forward(q) * w, lows, highs, smoothness=smoothness)


def trunk_forward(p: np.ndarray) -> np.ndarray:
    """``(T, 12)``: the chest's rotation (9) and the lower trunk's up direction (3) of spine angles ``(T, 5)``."""
    lower = _rot(0, p[:, 0]) @ _rot(2, p[:, 1])
    chest = lower @ _rot(1, p[:, 2]) @ _rot(0, p[:, 3]) @ _rot(2, p[:, 4])
    return np.concatenate([chest.reshape(len(p), 9), lower @ _UP], axis=1)


def solve_trunk(chest: np.ndarray, lower_up: np.ndarray | None, limits: Sequence[tuple[float, float]],
                lower_weight: float = 1.0, split_weight: float = 0.05, smoothness: float = 3e-6) -> np.ndarray:
    """Spine motor angles ``(T, 5)`` (abs_y, abs_x, abs_z, bust_y, bust_x) for a chest orientation.

    :param chest: ``(T, 3, 3)`` target orientations (columns: lateral, up, forward of the chest).
    :param lower_up: ``(T, 3)`` the lower trunk's direction (pelvis -> mid-spine), or ``None``;
        it decides how flexion and bending split between the ``abs`` and ``bust`` motors.
    :param split_weight: the pull (per degree, relative) towards an equal split, which alone decides
        it without ``lower_up``.
    """
    chest = np.asarray(chest, dtype=np.float64)
    T = len(chest)
    lows = np.array([lo for lo, _ in limits], dtype=np.float64)
    highs = np.array([hi for _, hi in limits], dtype=np.float64)
    up = chest[:, :, 1]
    flex = np.degrees(np.arctan2(up[:, 2], up[:, 1]))
    bend = -np.degrees(np.arcsin(np.clip(up[:, 0], -1, 1)))
    M = np.swapaxes(_rot(0, flex) @ _rot(2, bend), -1, -2) @ chest
    turn = np.degrees(np.arctan2(M[:, 0, 2], M[:, 0, 0]))
    p0 = np.stack([flex / 2, bend / 2, turn, flex / 2, bend / 2], axis=1)
    w_low = lower_weight if lower_up is not None else 0.0
    low = np.zeros((T, 3)) if lower_up is None else np.asarray(lower_up, dtype=np.float64)
    low = low / np.maximum(np.linalg.norm(low, axis=1, keepdims=True), 1e-12)
    w_split = np.radians(split_weight)

    def forward(p):
        out = trunk_forward(p)
        return np.concatenate([out[:, :9], w_low * out[:, 9:], w_split * (p[:, [0, 1]] - p[:, [3, 4]])], axis=1)

    target = np.concatenate([chest.reshape(T, 9), w_low * low, np.zeros((T, 2))], axis=1)
    return refine(p0, target, forward, lows, highs, smoothness=smoothness)
