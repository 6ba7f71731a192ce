"""Motor angles (degrees, as pypot reports them) <-> URDF joint positions (radians).

The one place where the robot space meets the URDF. pypot reads a Dynamixel's raw
position ``r`` (degrees, the motor's own sense) and reports ``u = s * r - o``, with
``s = +1`` for a ``direct`` motor and ``-1`` for an ``indirect`` one and ``o`` the
motor's ``offset`` (``poppy_humanoid.json``). The official URDF's joints are those raw
positions: its limits are the configuration's raw ``angle_limit`` values, and at all
zero joint positions it stands in a T pose, which is pypot's ``shoulder_x = -offset``.
Hence, per motor,

    urdf_rad = radians(k * (u + o))        u = k * degrees(urdf_rad) - o

with ``k = s`` except for three motors whose URDF axis turns the other way than the
motor (:data:`URDF_SIGN_OVERRIDES`, ``k = +1``):

* ``r_shoulder_x``: with ``k = s`` the right arm points straight up at pypot's rest
  pose while the left one hangs down (upstream report poppy-project/poppy-humanoid#38,
  "Difference between the URDF and VREP models"); with ``k = +1`` both hang down and
  every mirrored pose is a mirror image.
* ``abs_x`` and ``bust_x``: with ``k = s`` the kinesthetically recorded KERAAL lateral
  stretch (``etirementLatGT``: left arm raised overhead, ``abs_x = +7.7``,
  ``bust_x = +7.3`` ... ``+14``/``+23``) bends the trunk *towards* the raised arm and
  leaves the hand 0.23 m out to the side; with ``k = +1`` the trunk bends away from it
  and the hand comes over the head, the pose a physiotherapist demonstrates (and the
  KERAAL subject, who mirrors the robot, bends to their left while raising their right
  arm: the retargeted human ``abs_x`` correlates with the program's only under this
  sign). So positive ``abs_x``/``bust_x`` bend the robot to its right.

Measured on the official model with these signs: pypot's zero pose has both arms down,
``l_shoulder_x = 90`` / ``r_shoulder_x = -90`` hold them out sideways (the KERAAL
``ecarteBras`` programs), shoulder_y < 0 raises them forwards, elbow_y < 0 flexes the
elbows, ``abs_y``/``bust_y`` > 0 lean forwards, ``abs_z`` > 0 turns left (the
``rotationTroncG``, "gauche", programs), and mirrored motor values (negated
``*_x``/``*_z`` motors, left and right swapped) give mirror-image link positions.

The same relation maps limits: the robot space's motor limits are the raw
``angle_limit`` pairs seen through ``u = s * r - o`` (see :func:`motor_limits`).
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from rehabgp.errors import DataError

__all__ = ["URDF_SIGN_OVERRIDES", "urdf_signs", "motor_limits", "to_sim", "from_sim", "mirror_pose",
           "MIRROR_NEGATED"]

#: motors whose URDF axis turns against pypot's orientation convention (see the module docstring)
URDF_SIGN_OVERRIDES = {"r_shoulder_x": +1, "abs_x": +1, "bust_x": +1}

#: motors (without ``l_``/``r_``) whose value changes sign in the mirror image of a pose
MIRROR_NEGATED = {"abs_x", "abs_z", "bust_x", "head_z", "shoulder_x", "arm_z", "hip_x", "hip_z"}


def _table() -> dict:
    from rehabgp_plugins.poppy_humanoid import motor_table

    return motor_table()["motors"]


def urdf_signs(table: Mapping | None = None) -> dict[str, int]:
    """``{motor: k}``: the sign relating motor angles to URDF joint positions."""
    table = _table() if table is None else table
    signs = {m: (1 if v["orientation"] == "direct" else -1) for m, v in table.items()}
    signs.update({m: s for m, s in URDF_SIGN_OVERRIDES.items() if m in signs})
    return signs


def motor_limits(table: Mapping | None = None) -> dict[str, tuple[float, float]]:
    """``{motor: (low, high)}`` in pypot degrees from the raw ``angle_limit`` pairs: ``u = s * r - o``."""
    table = _table() if table is None else table
    out = {}
    for m, v in table.items():
        s = 1.0 if v["orientation"] == "direct" else -1.0
        o = float(v["offset"])
        a, b = (s * float(x) - o for x in v["angle_limit"])
        out[m] = (min(a, b), max(a, b))
    return out


def _check(angles: np.ndarray, motor_names: Sequence[str], signs: Mapping[str, int]) -> np.ndarray:
    angles = np.asarray(angles, dtype=np.float64)
    if angles.ndim == 1:
        angles = angles[None, :]
    if angles.ndim != 2 or angles.shape[1] != len(motor_names):
        raise DataError(f"expected (T, {len(motor_names)}) motor angles, got shape {angles.shape}")
    unknown = [m for m in motor_names if m not in signs]
    if unknown:
        raise DataError(f"Poppy Humanoid has no motors {unknown}")
    return angles


def to_sim(angles_deg: np.ndarray, motor_names: Sequence[str]) -> dict[str, np.ndarray]:
    """``{URDF joint: (T,) radians}`` for motor angles ``(T, M)`` in degrees (pypot convention)."""
    table = _table()
    signs = urdf_signs(table)
    angles = _check(angles_deg, motor_names, signs)
    return {m: np.radians(signs[m] * (angles[:, i] + float(table[m]["offset"]))) for i, m in enumerate(motor_names)}


def from_sim(joints: Mapping[str, np.ndarray], motor_names: Sequence[str]) -> np.ndarray:
    """Motor angles ``(T, M)`` in degrees from ``{URDF joint: (T,) radians}`` (the inverse of :func:`to_sim`)."""
    table = _table()
    signs = urdf_signs(table)
    missing = [m for m in motor_names if m not in joints]
    if missing:
        raise DataError(f"no URDF positions for motors {missing}")
    unknown = [m for m in motor_names if m not in signs]
    if unknown:
        raise DataError(f"Poppy Humanoid has no motors {unknown}")
    cols = [signs[m] * np.degrees(np.atleast_1d(np.asarray(joints[m], dtype=np.float64))) - float(table[m]["offset"])
            for m in motor_names]
    return np.stack(cols, axis=1)


def mirror_pose(angles_deg: np.ndarray, motor_names: Sequence[str]) -> np.ndarray:
    """The left/right mirror image of motor angles ``(T, M)``: sides swapped, lateral motors negated.

    ``motor_names`` must hold both sides of every side-specific motor it names.
    """
    angles = np.asarray(angles_deg, dtype=np.float64)
    names = list(motor_names)
    out = np.empty_like(angles)
    for i, m in enumerate(names):
        side, base = (m[:2], m[2:]) if m[:2] in ("l_", "r_") else ("", m)
        other = {"l_": "r_", "r_": "l_", "": ""}[side] + base
        if other not in names:
            raise DataError(f"mirror_pose: {m!r} given without {other!r}")
        sign = -1.0 if base in MIRROR_NEGATED else 1.0
        out[..., names.index(other)] = sign * angles[..., i]
    return out
