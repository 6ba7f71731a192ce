"""One robot pose rendered to an image (for figures)."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from rehabgp.robots.spec import RobotSpec

__all__ = ["render_pose"]


def render_pose(spec: RobotSpec, angles: np.ndarray, motor_names: Sequence[str], width: int = 240,
                height: int = 240) -> np.ndarray:
    """An RGB image ``(H, W, 3)`` of the robot at motor angles ``(M,)`` in degrees (PyBullet, DIRECT mode).

    :raises PluginError: the robot has no URDF or no motor-to-simulator conversion.
    """
    from rehabgp.errors import PluginError
    from rehabgp.sim.camera import Camera
    from rehabgp.sim.world import SimWorld

    if spec.urdf_path is None or spec.to_sim is None:
        raise PluginError(f"robot {spec.name!r} has no URDF or simulator conversion to render with")
    joints = spec.to_sim(np.asarray(angles, dtype=np.float64)[None, :], list(motor_names))
    with SimWorld(spec.urdf_path) as world:
        world.set_joints({name: float(values[0]) for name, values in joints.items()})
        camera = Camera(width=width, height=height)
        image = world.render(camera)
    return np.asarray(image)[..., :3]
