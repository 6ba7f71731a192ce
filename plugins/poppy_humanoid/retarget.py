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

The retargeting measures the human chest frame (its up axis from the mid-spine to the
top of the spine where the skeleton has a mid-spine joint, else from the pelvis; its
lateral axis the shoulder line) and the lower trunk's direction (pelvis -> mid-spine),
solves the spine motors from them (:func:`.ik.solve_trunk`: the lower trunk decides how
flexion and bending split between ``abs`` and ``bust``), then each arm in the resulting
chest frame from the upper-arm (shoulder -> elbow) and forearm (elbow -> wrist) directions
(:func:`.ik.solve_arm`: the shoulder branch chosen over the whole recording, an arm raised
sideways or overhead on ``shoulder_x`` as the KERAAL programs do, and the angles the
directions leave undetermined kept continuous). Angles are clipped to the motor limits.
A frame where an arm's upper-arm or forearm length strays more than ``bone_tolerance`` (20%)
from its median over the recording is a tracking error, not a pose (bones do not stretch;
the Kinect's inferred elbows and wrists do): that arm's angles there follow the frames around
it (:func:`bone_reliability`; a planar skeleton, whose lengths change with the view, is trusted).
The round trip (the robot's own poses, :func:`.kinematics.pose_skeleton`, retargeted) gives
every KERAAL program's angles back (``tests/plugins/poppy_humanoid``).
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError

__all__ = ["KINECT_JOINTS", "rx", "ry", "rz", "chest_rotation", "arm_directions", "solve_trunk", "solve_arm",
           "retarget", "retarget_positions", "bone_reliability", "BONE_TOLERANCE"]

from rehabgp_plugins.poppy_humanoid.ik import _rot, solve_arm, solve_trunk  # noqa: E402  (re-exported)

#: how far an arm bone's length may stray from its median before the frame is a tracking error, for a space
#: that declares no ``bone_tolerance`` of its own
BONE_TOLERANCE = 0.2

#: the skeleton joints the retargeting reads, as Kinect v2 names them
KINECT_JOINTS = {
    "root": "SpineBase", "spine_mid": "SpineMid", "spine_top": "SpineShoulder", "neck": "Neck", "head": "Head",
    "shoulder_left": "ShoulderLeft", "elbow_left": "ElbowLeft", "wrist_left": "WristLeft",
    "shoulder_right": "ShoulderRight", "elbow_right": "ElbowRight", "wrist_right": "WristRight",
    "thumb_left": "ThumbLeft", "thumb_right": "ThumbRight",
}

#: roles read where the skeleton has them
_OPTIONAL_ROLES = {"spine_mid", "neck", "head", "thumb_left", "thumb_right"}
_MIRROR = np.diag([-1.0, 1.0, 1.0])
_DOWN = np.array([0.0, -1.0, 0.0])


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


def _positions(recording: Recording, roles: dict[str, str], space) -> dict[str, np.ndarray]:
    if recording.kind != "skeleton":
        raise DataError("retargeting needs a skeleton recording", recording.metadata.get("source"))
    if not recording.metadata.get("rigid_hands"):
        # a human turns the hand on the forearm (pronation), which Poppy cannot: the thumb then says
        # nothing about arm_z. Only a skeleton whose hands are rigid on the forearms (the robot's own,
        # kinematics.pose_skeleton) lends its thumbs to the humeral rotation of straight arms
        roles = {k: n for k, n in roles.items() if not k.startswith("thumb_")}
    need = {"root", "spine_top", "shoulder_left", "elbow_left", "wrist_left", "shoulder_right", "elbow_right",
            "wrist_right"}
    if not need <= set(roles):
        raise DataError(f"retargeting joint map lacks roles {sorted(need - set(roles))}")
    roles = {k: n for k, n in roles.items() if k in need or k in _OPTIONAL_ROLES}
    try:
        return space.role_positions(recording, roles, optional=sorted(_OPTIONAL_ROLES))
    except DataError as exc:
        raise DataError(f"retargeting needs the joints {exc.reason.split('the joints ')[-1]}",
                        recording.metadata.get("source")) from None


def bone_reliability(P: Mapping[str, np.ndarray], side: str, tolerance: float | None = BONE_TOLERANCE
                     ) -> np.ndarray:
    """``(T,)`` booleans: the frames where both bones of an arm are within ``tolerance`` of their median length.

    :param P: body-frame joint positions ``{role: (T, 3)}``.
    :param side: ``"left"`` or ``"right"``.
    :param tolerance: the largest relative departure from the recording's median length (``None``: no
        check); a skeleton without depth (a 2-D sensor's, ``z = 0``) is trusted everywhere.
    """
    joints = [P[f"{j}_{side}"] for j in ("shoulder", "elbow", "wrist")]
    ok = np.ones(len(joints[0]), dtype=bool)
    if tolerance is None or all(np.abs(j[:, 2]).max(initial=0.0) < 1e-12 for j in joints):
        return ok
    for a, b in zip(joints[:-1], joints[1:]):
        length = np.linalg.norm(b - a, axis=1)
        median = float(np.median(length))
        if median > 0.0:
            ok &= np.abs(length / median - 1.0) <= tolerance
    return ok


def retarget_positions(P: Mapping[str, np.ndarray], motor_names: Sequence[str],
                       limits: Mapping[str, tuple[float, float]], bone_tolerance: float | None = BONE_TOLERANCE
                       ) -> np.ndarray:
    """Motor angles ``(T, M)`` from body-frame joint positions ``{role: (T, 3)}`` (roles of :data:`KINECT_JOINTS`;
    ``spine_mid``, ``neck`` and ``head`` optional).

    :param bone_tolerance: see :func:`bone_reliability`.
    """
    mid = P.get("spine_mid")
    up = _unit(P["spine_top"] - (P["root"] if mid is None else mid))
    lat = P["shoulder_left"] - P["shoulder_right"]
    lat = _unit(lat - np.sum(lat * up, axis=1, keepdims=True) * up)
    fwd = np.cross(lat, up)
    target = np.stack([lat, up, fwd], axis=2)
    spine_motors = ["abs_y", "abs_x", "abs_z", "bust_y", "bust_x"]
    lower = None if mid is None else mid - P["root"]
    spine = solve_trunk(target, lower, [limits[m] for m in spine_motors])
    C = chest_rotation(*spine.T)
    Ct = np.swapaxes(C, 1, 2)
    values = dict(zip(spine_motors, spine.T))

    def local(v):
        return np.einsum("tij,tj->ti", Ct, v)

    for side, s in (("left", "l"), ("right", "r")):
        d = local(_unit(P[f"elbow_{side}"] - P[f"shoulder_{side}"]))
        f = local(_unit(P[f"wrist_{side}"] - P[f"elbow_{side}"]))
        h = local(P[f"thumb_{side}"] - P[f"wrist_{side}"]) if f"thumb_{side}" in P else None
        names = [f"{s}_shoulder_y", f"{s}_shoulder_x", f"{s}_arm_z", f"{s}_elbow_y"]
        lims = [limits[n] for n in names]
        if side == "right":
            d, f = d @ _MIRROR, f @ _MIRROR
            h = None if h is None else h @ _MIRROR
            lims = [lims[0], (-lims[1][1], -lims[1][0]), (-lims[2][1], -lims[2][0]), lims[3]]
        a = solve_arm(d, f, lims, h=h, reliable=bone_reliability(P, side, bone_tolerance))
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

    :param recording: a skeleton recording (the joints the space's ``joint_roles`` name; Kinect v2's by default).
    :param motor_names: the output columns (default: the 13 upper-body motors); head
        motors get ``head_y`` from the neck -> head direction and ``head_z = 0``.
    :param limits: motor limits (default: the plugin's).
    :param joints: ``{role: joint name}`` overriding the space's ``joint_roles`` (roles of :data:`KINECT_JOINTS`).
    :param space: the skeleton space giving body-frame positions and the joint roles (default: Kinect v2);
        its ``bone_tolerance`` attribute, where it has one, replaces :data:`BONE_TOLERANCE` (20%)
        (``None``: every frame trusted, for markers that sit on the segments rather than at the joints).
    """
    from rehabgp_plugins.poppy_humanoid import UPPER_BODY_MOTORS
    from rehabgp_plugins.poppy_humanoid.conversion import motor_limits

    motor_names = list(UPPER_BODY_MOTORS if motor_names is None else motor_names)
    limits = motor_limits() if limits is None else limits
    if space is None:
        from rehabgp.spaces.kinect import KinectV2Space

        space = KinectV2Space()
    roles = dict(joints or getattr(space, "joint_roles", None) or KINECT_JOINTS)
    if not any(m.startswith("head") for m in motor_names):
        roles = {k: n for k, n in roles.items() if k not in ("head", "neck")}
    P = _positions(recording, roles, space)
    return retarget_positions(P, motor_names, limits, bone_tolerance=getattr(space, "bone_tolerance", BONE_TOLERANCE))
