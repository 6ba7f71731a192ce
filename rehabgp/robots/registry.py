"""The robot registry: specs registered under names, plugins found through entry points.

Plugins declare ``[project.entry-points."rehabgp.robots"] name = "module:factory"``;
the factory returns a :class:`~rehabgp.robots.spec.RobotSpec`. Entry points are read
lazily, on the first look-up, and a plugin that fails to load raises a
:class:`~rehabgp.errors.PluginError` that names it.
"""
from __future__ import annotations

from typing import Any, Callable

from rehabgp.entry_points import EntryPointRegistry
from rehabgp.errors import ConfigError, PluginError
from rehabgp.robots.spec import RobotSpec

__all__ = ["ENTRY_POINT_GROUP", "ROBOTS", "register", "load_robot", "resolve_robot", "registered_robots",
           "check_robot"]

ENTRY_POINT_GROUP = "rehabgp.robots"
#: the robots' registry: name -> factory returning a :class:`RobotSpec`
ROBOTS: EntryPointRegistry[RobotSpec] = EntryPointRegistry("robot", ENTRY_POINT_GROUP, expected=RobotSpec)


def register(name: str, factory: Callable[..., RobotSpec] | str, overwrite: bool = False) -> None:
    """Register a robot under ``name``.

    :param name: the robot's name.
    :param factory: a callable returning a :class:`RobotSpec`, or ``"module:attr"``.
    :param overwrite: replace an existing registration.
    """
    ROBOTS.register(name, factory, overwrite)


def registered_robots() -> list[str]:
    """Names of every robot known to the registry (entry points included)."""
    return ROBOTS.names()


def load_robot(name: str, **kwargs: Any) -> RobotSpec:
    """The :class:`RobotSpec` registered as ``name`` (``name-vN`` checks the version).

    :param name: a registered name, e.g. ``"poppy_humanoid"`` or ``"poppy_humanoid-v1"``.
    :param kwargs: passed to the plugin's factory (e.g. ``urdf=PATH``, ``head=True``).
    """
    return ROBOTS.build(name, **kwargs)


def resolve_robot(robot: Any, resolve_path: Callable[[str], Any] | None = None) -> RobotSpec:
    """The one way a robot given by a user becomes a :class:`RobotSpec`.

    :param robot: a spec (returned as it is), a registered name (``"name"`` or ``"name-vN"``), or a
        config node / mapping: ``name`` plus the plugin factory's own arguments (``None`` values are
        left to the factory's defaults; ``motors`` selects the robot space's columns and is not the
        factory's, so it is dropped here; keys starting with ``_`` are Hydra's).
    :param resolve_path: maps a relative ``urdf`` argument to a path (e.g. from the launch directory).
    """
    if isinstance(robot, RobotSpec):
        return robot
    if isinstance(robot, str):
        return load_robot(robot)
    from omegaconf import OmegaConf

    if OmegaConf.is_config(robot):
        robot = OmegaConf.to_container(robot, resolve=True)
    if not isinstance(robot, dict):
        raise ConfigError(f"robot must be a registered name, a config mapping or a RobotSpec, got "
                          f"{type(robot).__name__} (registered: {', '.join(registered_robots()) or 'none'})")
    node = dict(robot)
    name = node.pop("name", None)
    if not name:
        raise ConfigError(f"robot.name is missing (registered: {', '.join(registered_robots()) or 'none'})")
    node.pop("motors", None)
    kwargs = {k: v for k, v in node.items() if v is not None and not str(k).startswith("_")}
    if kwargs.get("urdf") and resolve_path is not None:
        kwargs["urdf"] = str(resolve_path(kwargs["urdf"]))
    return load_robot(str(name), **kwargs)


def _conversion_problems(spec: RobotSpec) -> list[str]:
    """What is wrong with ``to_sim(angles (T, M) degrees, motor_names)`` -> ``{URDF joint: (T,) radians}`` and
    ``from_sim(joints, motor_names)`` -> ``(T, M)`` degrees, called on the robot's zero pose."""
    import numpy as np

    motors = list(spec.motor_names)
    try:
        joints = spec.to_sim(np.zeros((2, len(motors))), motors)
    except TypeError as exc:
        return [f"to_sim must take (angles, motor_names): (T, M) degrees and the M motors' names ({exc})"]
    except Exception as exc:  # noqa: BLE001 - a plugin's bug, said in the check rather than at replay
        return [f"to_sim(zeros, motor_names) raised {type(exc).__name__}: {exc}"]
    if not isinstance(joints, dict) or any(np.shape(v) != (2,) for v in joints.values()):
        return ["to_sim must return {URDF joint: (T,) radians}"]
    try:
        back = np.asarray(spec.from_sim(joints, motors), dtype=np.float64)
    except TypeError as exc:
        return [f"from_sim must take (joints, motor_names): {{URDF joint: (T,) radians}} and the motors' names "
                f"({exc})"]
    except Exception as exc:  # noqa: BLE001
        return [f"from_sim(to_sim(zeros), motor_names) raised {type(exc).__name__}: {exc}"]
    if back.shape != (2, len(motors)):
        return [f"from_sim must return (T, M) degrees, got shape {back.shape}"]
    return _order_problems(spec, motors)


def _order_problems(spec: RobotSpec, motors: list[str]) -> list[str]:
    """``to_sim``/``from_sim`` must read the motors by the names given, not by position: the core passes a
    selection of motors or another order (a replay of some motors only)."""
    import numpy as np

    low, high = spec.limit_arrays(motors)
    angles = np.clip(np.linspace(-10.0, 10.0, len(motors)), low, high)[None].repeat(2, 0)  # a value per motor
    try:
        joints = spec.to_sim(angles, motors)
        reordered = spec.to_sim(angles[:, ::-1], motors[::-1])
        back = np.asarray(spec.from_sim(joints, motors[::-1]), dtype=np.float64)
    except Exception as exc:  # noqa: BLE001
        return [f"to_sim/from_sim with the motors in reverse order raised {type(exc).__name__}: {exc}"]
    same = set(joints) == set(reordered) and all(np.allclose(joints[j], reordered[j], atol=1e-9) for j in joints)
    if not same:
        return ["to_sim gives other joint angles when the motors come in another order: it must read the angles "
                "by the motor_names given, not by position"]
    if back.shape != angles.shape or not np.allclose(back, angles[:, ::-1], atol=1e-6):
        return ["from_sim(to_sim(angles), motor_names) does not give the angles back in the order of motor_names "
                "(reverse order tried)"]
    return []


def check_robot(spec: RobotSpec) -> None:
    """Check that a spec is usable by rehabgp; raise :class:`PluginError` saying what is wrong."""
    problems = []
    if not spec.motor_names:
        problems.append("no motors")
    if len(set(spec.motor_names)) != len(spec.motor_names):
        problems.append("duplicate motor names")
    for m in spec.motor_names:
        low, high = spec.limits.get(m, (0.0, -1.0))
        if not low < high:
            problems.append(f"motor {m!r} has limits {low}..{high}")
    covered = [m for motors in spec.body_parts.values() for m in motors]
    if sorted(set(covered)) != sorted(spec.motor_names):
        problems.append("body parts do not cover every motor exactly")
    if len(covered) != len(set(covered)):
        problems.append("a motor belongs to two body parts")
    if spec.urdf_path is not None and not spec.urdf_path.exists():
        problems.append(f"URDF {spec.urdf_path} does not exist")
    if (spec.to_sim is None) != (spec.from_sim is None):
        problems.append("to_sim and from_sim must be given together")
    elif spec.to_sim is not None:
        problems += _conversion_problems(spec)
    for hook in ("retarget", "mirror", "pose_features"):
        if getattr(spec, hook) is not None and not callable(getattr(spec, hook)):
            problems.append(f"{hook} is not callable")
    unknown_pose = [m for m in spec.pose_motors if m not in spec.motor_names and m not in spec.extra_motors]
    if unknown_pose:
        problems.append(f"pose_motors {unknown_pose} are not motors of the robot")
    if problems:
        raise PluginError(f"robot {spec.name!r}: " + "; ".join(problems))
