"""What a replay plays: a trajectory's angles and motors, the robot's joints for them, frames sampled at the render
rate, and where a human skeleton shown beside the robot stands (:mod:`rehabgp.sim.replay` plays them)."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError
from rehabgp.robots.spec import RobotSpec

__all__ = ["trajectory", "sim_converter", "sample_rows", "skeleton_placement"]


def trajectory(source: Recording | np.ndarray, motor_names: Sequence[str] | None, fps: float | None
               ) -> tuple[np.ndarray, list[str], float, dict]:
    """``(angles (T, M), motor names, fps, metadata)`` from a robot recording or an array."""
    if isinstance(source, Recording):
        if source.kind != "robot":
            raise DataError("replay needs a robot recording (motor angles); retarget a skeleton first",
                            source.metadata.get("source"))
        rec = source if motor_names is None else source.select(list(motor_names))
        return rec.frames, list(rec.names), float(fps or rec.fps), dict(rec.metadata)
    angles = np.asarray(source, dtype=np.float64)
    if angles.ndim == 1:
        angles = angles[None, :]
    if motor_names is None:
        raise DataError("replaying an array needs its motor_names")
    if angles.ndim != 2 or angles.shape[1] != len(motor_names):
        raise DataError(f"expected (T, {len(motor_names)}) angles for motors {list(motor_names)}, "
                        f"got shape {angles.shape}")
    if not np.all(np.isfinite(angles)):
        raise DataError("the trajectory has NaN or infinite angles")
    return angles, list(motor_names), float(fps or 30.0), {}


def sim_converter(spec: RobotSpec):
    """The robot's angles-to-simulator-joints function (degrees to radians per motor where it has none)."""
    if spec.to_sim is not None:
        return spec.to_sim

    def identity(angles: np.ndarray, names: Sequence[str]) -> dict[str, np.ndarray]:
        return {m: np.radians(np.asarray(angles)[:, i]) for i, m in enumerate(names)}

    return identity


def sample_rows(values: np.ndarray, fps: float, times: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``(T, K)`` samples at ``fps`` to ``times`` (seconds)."""
    T = values.shape[0]
    if T == 1:
        return np.repeat(values, len(times), axis=0)
    src = np.arange(T) / fps
    return np.stack([np.interp(times, src, values[:, k]) for k in range(values.shape[1])], axis=1)


def skeleton_placement(world, spec: RobotSpec) -> tuple[np.ndarray, float]:
    """``(origin, trunk length)`` that put a skeleton's root and shoulders on the robot's (current pose).

    The shoulders are the joints of the first motors of the ``left_arm`` and ``right_arm`` body
    parts; the root is the robot's root link origin, or its lowest spine joint when that stands
    above 40 % of the shoulders' height (a robot on a pedestal). Without arms: origin 0, 0.24 m.
    """
    frames = world.link_frames()
    joint_pos = {}
    for name, idx in world.joint_index.items():
        info = world.pb.getJointInfo(world.body, idx, physicsClientId=world.client)
        joint_pos[name] = frames[info[12].decode()][0]
    sims = sim_converter(spec)
    shoulders = []
    for part in ("left_arm", "right_arm"):
        motors = spec.body_parts.get(part) or []
        if motors:
            joint = next(iter(sims(np.zeros((1, 1)), [motors[0]])))
            if joint in joint_pos:
                shoulders.append(joint_pos[joint])
    if len(shoulders) != 2:
        return np.zeros(3), 0.24
    mid = (shoulders[0] + shoulders[1]) / 2
    root = np.zeros(3)
    spine = [next(iter(sims(np.zeros((1, 1)), [m]))) for m in spec.body_parts.get("spine", [])]
    spine_z = [joint_pos[j][2] for j in spine if j in joint_pos]
    if spine_z and min(spine_z) > 0.4 * mid[2]:
        root = np.array([0.0, 0.0, min(spine_z)])
    trunk = float(mid[2] - root[2])
    return root, (trunk if trunk > 0.05 else 0.24)
