"""What a robot plugin tells rehabgp about its robot."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from rehabgp.errors import DataError

if TYPE_CHECKING:  # pragma: no cover
    from rehabgp.data.recording import Recording

__all__ = ["RobotSpec"]


@dataclass
class RobotSpec:
    """A robot: its motors, limits, body-part map and optional capabilities.

    Angles in the robot space are motor angles in degrees, as the robot's own control
    library reports them (pypot for Poppy). Conversion to simulator joint positions is
    the plugin's ``to_sim``/``from_sim`` pair, never baked into the model.

    :param name: registry name (e.g. ``"poppy_humanoid"``).
    :param motor_names: the motors of the robot space, in column order.
    :param limits: ``{motor: (low, high)}`` in degrees.
    :param body_parts: ``{part: [motor, ...]}``; every part lists motors of ``motor_names``.
    :param ids: ``{motor: hardware id}``.
    :param offsets: ``{motor: offset in degrees}`` as the robot's configuration states it.
    :param orientations: ``{motor: "direct" | "indirect"}``.
    :param rated_speed: ``{motor: degrees per second}`` the motor can reach.
    :param version: spec version; registered as ``name-v<version>`` too.
    :param urdf_path: a URDF describing the robot (for replay), or ``None``.
    :param retarget: geometric retargeting ``Recording -> (T, M)`` motor angles, or ``None``.
    :param to_sim: motor angles ``(T, M)`` in degrees -> ``{joint: (T,) radians}`` for the URDF.
    :param from_sim: the inverse of ``to_sim``.
    :param extra_motors: motors the robot has but the default robot space leaves out (e.g. head).
    :param mirror: the left/right mirror map ``(angles (T, M), motor names) -> (T, M)`` (sides
        swapped, lateral motors negated), used when a participant imitates the robot as in a mirror
        (DTW pairing with ``mirror=auto`` or ``true``). ``None``: the robot has no mirror map;
        ``mirror=auto`` then never mirrors and ``mirror=true`` is refused.
    :param pose_features: ``(angles (T, M), motor names) -> (T, F)`` body-frame features of the
        robot's pose (e.g. limb directions from its forward kinematics), for DTW pairing with
        ``dtw_features=pose``. ``None``: pairing falls back to motor angles.
    :param pose_motors: the motors ``pose_features`` reads (default: ``motor_names``).
    """

    name: str
    motor_names: list[str]
    limits: dict[str, tuple[float, float]]
    body_parts: dict[str, list[str]]
    ids: dict[str, int] = field(default_factory=dict)
    offsets: dict[str, float] = field(default_factory=dict)
    orientations: dict[str, str] = field(default_factory=dict)
    rated_speed: dict[str, float] = field(default_factory=dict)
    version: int = 1
    urdf_path: Path | None = None
    retarget: Callable[["Recording"], np.ndarray] | None = None
    to_sim: Callable[[np.ndarray, list[str]], dict[str, np.ndarray]] | None = None
    from_sim: Callable[[dict[str, np.ndarray], list[str]], np.ndarray] | None = None
    extra_motors: list[str] = field(default_factory=list)
    description: str = ""
    mirror: Callable[[np.ndarray, list[str]], np.ndarray] | None = None
    pose_features: Callable[[np.ndarray, list[str]], np.ndarray] | None = None
    pose_motors: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.motor_names = list(self.motor_names)
        self.pose_motors = list(self.pose_motors) or (list(self.motor_names) if self.pose_features else [])
        missing = [m for m in self.motor_names if m not in self.limits]
        if missing:
            raise DataError(f"robot {self.name!r}: no limits for motors {missing}")
        for part, motors in self.body_parts.items():
            unknown = [m for m in motors if m not in self.motor_names]
            if unknown:
                raise DataError(f"robot {self.name!r}: body part {part!r} names unknown motors {unknown}")

    def limit_arrays(self, motors: list[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` arrays in degrees for ``motors`` (default: the robot space)."""
        motors = self.motor_names if motors is None else motors
        low = np.array([self.limits[m][0] for m in motors], dtype=np.float64)
        high = np.array([self.limits[m][1] for m in motors], dtype=np.float64)
        return low, high

    def clip(self, angles: np.ndarray, motors: list[str] | None = None) -> np.ndarray:
        low, high = self.limit_arrays(motors)
        return np.clip(angles, low, high)

    @property
    def id_to_motor(self) -> dict[int, str]:
        return {i: m for m, i in self.ids.items()}
