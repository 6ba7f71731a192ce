"""Poppy Humanoid robot plugin (entry point ``rehabgp.robots: poppy_humanoid``).

The motor table (ids, raw angle limits, offsets, orientations) is the one of the
``poppy-humanoid`` package's ``poppy_humanoid.json``, stored beside this file as
``poppy_motors.json`` so the plugin needs nothing downloaded. The robot space holds
motor angles in degrees as pypot reports them; :mod:`.conversion` maps them to the
URDF's joint positions, :mod:`.urdf` generates the project's own model (shipped as
``poppy_humanoid.urdf``) and :mod:`.retarget` maps a human skeleton to motor angles.
"""
from __future__ import annotations

import copy
import functools
import json
from importlib import resources
from pathlib import Path

from rehabgp.errors import PluginError
from rehabgp.robots.spec import RobotSpec

__all__ = ["UPPER_BODY_MOTORS", "HEAD_MOTORS", "BODY_PARTS", "motor_table", "make_spec", "default_urdf_path"]

UPPER_BODY_MOTORS = [
    "abs_y", "abs_x", "abs_z", "bust_y", "bust_x",
    "l_shoulder_y", "l_shoulder_x", "l_arm_z", "l_elbow_y",
    "r_shoulder_y", "r_shoulder_x", "r_arm_z", "r_elbow_y",
]
HEAD_MOTORS = ["head_z", "head_y"]
BODY_PARTS = {
    "left_arm": ["l_shoulder_y", "l_shoulder_x", "l_arm_z", "l_elbow_y"],
    "right_arm": ["r_shoulder_y", "r_shoulder_x", "r_arm_z", "r_elbow_y"],
    "spine": ["abs_y", "abs_x", "abs_z", "bust_y", "bust_x"],
}


@functools.lru_cache(maxsize=1)
def _motor_table() -> dict:
    text = resources.files(__name__).joinpath("poppy_motors.json").read_text(encoding="utf-8")
    return json.loads(text)


def motor_table() -> dict:
    """The motor table: ``{"motors": {name: {id, type, offset, orientation, angle_limit}}, ...}``.

    ``angle_limit`` is the raw (motor-side) range pypot writes to the Dynamixel; the robot
    space's limits are those seen through the offset and orientation (:func:`make_spec`).
    """
    return copy.deepcopy(_motor_table())


def default_urdf_path() -> Path:
    """The project's generated Poppy URDF shipped with the plugin."""
    from rehabgp_plugins.poppy_humanoid.urdf import shipped_urdf_path

    return shipped_urdf_path()


def _retarget(motors: list[str], limits: dict):
    from rehabgp_plugins.poppy_humanoid.retarget import retarget

    def poppy_retarget(recording, **kwargs):
        return retarget(recording, motor_names=motors, limits=limits, **kwargs)

    return poppy_retarget


def make_spec(head: bool = False, urdf: str | Path | None = None, **kwargs) -> RobotSpec:
    """The Poppy Humanoid spec: the 13 upper-body motors (and the head's two if ``head``).

    Limits are in the robot space's units, pypot degrees: the raw ``angle_limit`` pair
    ``(a, b)`` of a motor with offset ``o`` becomes ``(a - o, b - o)`` if it is direct and
    ``(-b - o, -a - o)`` if it is indirect (pypot reports ``s * raw - o``).

    :param head: add ``head_z`` and ``head_y`` to the robot space (as a ``head`` part).
    :param urdf: a URDF to replay with instead of the project's model, e.g. the official
        ``Poppy_Humanoid.URDF`` (same joint names and zero positions).
    """
    kwargs.pop("name", None)  # a robot config group may pass its own name along
    if kwargs:
        raise TypeError(f"make_spec() got unexpected arguments {sorted(kwargs)}")
    from rehabgp_plugins.poppy_humanoid.conversion import from_sim, mirror_pose, motor_limits, to_sim
    from rehabgp_plugins.poppy_humanoid.pose import POSE_MOTORS, pose_features

    table = _motor_table()
    motors_info = table["motors"]
    motors = list(UPPER_BODY_MOTORS) + (list(HEAD_MOTORS) if head else [])
    parts = {k: list(v) for k, v in BODY_PARTS.items()}
    if head:
        parts["head"] = list(HEAD_MOTORS)
    speeds = table["rated_speed_deg_s"]
    if urdf is None:
        urdf_path = default_urdf_path()
    else:
        urdf_path = Path(str(urdf)).expanduser()
        if not urdf_path.is_file():
            raise PluginError(f"poppy_humanoid: robot.urdf={urdf} is not a file")
    limits = motor_limits(motors_info)
    return RobotSpec(
        name="poppy_humanoid",
        motor_names=motors,
        limits=limits,
        body_parts=parts,
        ids={m: int(v["id"]) for m, v in motors_info.items()},
        offsets={m: float(v["offset"]) for m, v in motors_info.items()},
        orientations={m: v["orientation"] for m, v in motors_info.items()},
        rated_speed={m: float(speeds[v["type"]]) for m, v in motors_info.items()},
        version=1,
        urdf_path=urdf_path,
        retarget=_retarget(motors, limits),
        to_sim=to_sim,
        from_sim=from_sim,
        extra_motors=[] if head else list(HEAD_MOTORS),
        description="Poppy Humanoid (upper body), motor angles in degrees as pypot reports them",
        mirror=mirror_pose,
        pose_features=pose_features,
        pose_motors=list(POSE_MOTORS),
    )
