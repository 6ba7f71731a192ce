"""torso7: a second robot plugin, a torso with two 7-DoF arms (entry point ``rehabgp.robots: torso7``).

The walk-through in ``docs/robot_plugins.md`` builds this plugin: a kinematic table and
simple shapes (:mod:`.model`, which writes the shipped ``torso7.urdf``), a body-part map,
a degrees <-> radians conversion and a geometric retargeting (:mod:`.retarget`).
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from rehabgp.errors import DataError, PluginError
from rehabgp.robots.spec import RobotSpec

__all__ = ["make_spec", "limits_deg", "to_sim", "from_sim", "mirror", "BODY_PARTS"]


def _parts() -> dict[str, list[str]]:
    from rehabgp_plugins.torso7.model import ARM_JOINTS

    return {"spine": ["waist_z"], "left_arm": [f"l_{j}" for j in ARM_JOINTS],
            "right_arm": [f"r_{j}" for j in ARM_JOINTS]}


BODY_PARTS = _parts()


def limits_deg() -> dict[str, tuple[float, float]]:
    """``{motor: (low, high)}`` in degrees."""
    from rehabgp_plugins.torso7.model import JOINTS

    return {j.name: (float(np.degrees(j.lower)), float(np.degrees(j.upper))) for j in JOINTS}


def to_sim(angles_deg: np.ndarray, motor_names: Sequence[str]) -> dict[str, np.ndarray]:
    """URDF joint positions (radians): the motor angles themselves, converted from degrees."""
    angles = np.atleast_2d(np.asarray(angles_deg, dtype=np.float64))
    if angles.shape[1] != len(motor_names):
        raise DataError(f"expected (T, {len(motor_names)}) angles, got {angles.shape}")
    known = limits_deg()
    unknown = [m for m in motor_names if m not in known]
    if unknown:
        raise DataError(f"torso7 has no motors {unknown}")
    return {m: np.radians(angles[:, i]) for i, m in enumerate(motor_names)}


def from_sim(joints: Mapping[str, np.ndarray], motor_names: Sequence[str]) -> np.ndarray:
    missing = [m for m in motor_names if m not in joints]
    if missing:
        raise DataError(f"no joint positions for motors {missing}")
    return np.stack([np.degrees(np.atleast_1d(np.asarray(joints[m], dtype=np.float64))) for m in motor_names],
                    axis=1)


def _mirror_signs() -> dict[str, tuple[str, float]]:
    """``{motor: (its mirror-image motor, sign)}`` from the joint axes.

    The shoulders sit at +-x, so the mirror is the reflection ``x -> -x``. A rotation by ``q`` about
    ``a`` is reflected into a rotation by ``-q`` about the reflected axis ``a'``: the other side's
    joint of axis ``b`` turns by ``-q * (b . a')``.
    """
    from rehabgp_plugins.torso7.model import JOINTS

    axes = {j.name: np.asarray(j.axis, dtype=np.float64) for j in JOINTS}
    out = {}
    for name, axis in axes.items():
        other = {"l_": "r_", "r_": "l_"}.get(name[:2], "") + name[2:] if name[:2] in ("l_", "r_") else name
        reflected = axis * np.array([-1.0, 1.0, 1.0])
        out[name] = (other, float(-np.dot(axes[other], reflected)))
    return out


def mirror(angles_deg: np.ndarray, motor_names: Sequence[str]) -> np.ndarray:
    """The left/right mirror image of motor angles ``(T, M)``: sides swapped, each sign from the joint axes."""
    angles = np.asarray(angles_deg, dtype=np.float64)
    names = list(motor_names)
    signs = _mirror_signs()
    out = np.empty_like(angles)
    for i, m in enumerate(names):
        other, sign = signs.get(m, (None, 0.0))
        if other not in names:
            raise DataError(f"torso7 mirror: {m!r} given without {other!r}" if other else f"torso7 has no motor {m!r}")
        out[..., names.index(other)] = sign * angles[..., i]
    return out


def make_spec(urdf: str | Path | None = None, **kwargs) -> RobotSpec:
    """The torso7 spec: 15 motors (waist + 2 x 7), degrees.

    :param urdf: another URDF with the same joint names (default: the shipped model).
    """
    kwargs.pop("name", None)
    if kwargs:
        raise TypeError(f"make_spec() got unexpected arguments {sorted(kwargs)}")
    from rehabgp_plugins.torso7.model import MOTORS, shipped_urdf_path
    from rehabgp_plugins.torso7.retarget import retarget

    path = shipped_urdf_path() if urdf is None else Path(str(urdf)).expanduser()
    if not path.is_file():
        raise PluginError(f"torso7: robot.urdf={urdf} is not a file")
    limits = limits_deg()

    def torso7_retarget(recording, **kw):
        return retarget(recording, motor_names=MOTORS, limits=limits, **kw)

    return RobotSpec(
        name="torso7",
        motor_names=list(MOTORS),
        limits=limits,
        body_parts=_parts(),
        ids={m: i + 1 for i, m in enumerate(MOTORS)},
        offsets={m: 0.0 for m in MOTORS},
        orientations={m: "direct" for m in MOTORS},
        rated_speed={m: 180.0 for m in MOTORS},
        version=1,
        urdf_path=path,
        retarget=torso7_retarget,
        to_sim=to_sim,
        from_sim=from_sim,
        description="torso7: a torso on a waist joint with two 7-DoF arms (rehabgp's second plugin example)",
        mirror=mirror,
    )
