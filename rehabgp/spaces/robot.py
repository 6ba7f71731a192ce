"""The robot joint-angle space: motor angles in degrees, given by a robot plugin."""
from __future__ import annotations

from typing import Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError
from rehabgp.robots.registry import load_robot
from rehabgp.robots.spec import RobotSpec
from rehabgp.spaces.base import ObservationSpace

__all__ = ["RobotJointSpace"]


class RobotJointSpace(ObservationSpace):
    """One feature per motor, in degrees, in the robot spec's motor order.

    :param robot: a :class:`RobotSpec` or a registered robot name.
    :param motors: a subset of the robot's motors (default: all of its robot space).
    """

    def __init__(self, robot: RobotSpec | str, motors: Sequence[str] | None = None):
        self.spec = load_robot(robot) if isinstance(robot, str) else robot
        self.motors = list(self.spec.motor_names if motors is None else motors)
        unknown = [m for m in self.motors if m not in self.spec.limits]
        if unknown:
            raise DataError(f"robot {self.spec.name!r} has no motors {unknown}")
        self.name = self.spec.name

    @property
    def items(self) -> list[str]:
        return list(self.motors)

    @property
    def feature_names(self) -> list[str]:
        return list(self.motors)

    @property
    def joint_parts(self) -> dict[str, list[str]]:
        return {p: [m for m in ms if m in self.motors] for p, ms in self.spec.body_parts.items()}

    def item_columns(self, item: str) -> list[int]:
        return [self.motors.index(item)]

    def encode(self, recording: Recording) -> np.ndarray:
        if recording.kind != "robot":
            raise DataError(f"robot space {self.name!r} needs a robot recording, got a {recording.kind} one",
                            recording.metadata.get("source"))
        missing = [m for m in self.motors if m not in recording.names]
        if missing:
            raise DataError(f"robot recording lacks motors {missing}", recording.metadata.get("source"))
        return recording.select(self.motors).frames.copy()

    def decode(self, features: np.ndarray, fps: float = 30.0, metadata: dict | None = None) -> Recording:
        features = np.asarray(features, dtype=np.float64)
        if features.ndim != 2 or features.shape[1] != len(self.motors):
            raise DataError(f"robot space decodes (T, {len(self.motors)}) angles, got {features.shape}")
        return Recording(features, fps, self.motors, kind="robot", metadata=dict(metadata or {}))
