"""The retargeting round trip every robot plugin with a retargeting should pass.

The robot's own poses (motor angles) become a skeleton by the plugin's forward kinematics;
the plugin's retargeting of that skeleton must give the angles back: within
``motor_tolerance_deg`` RMSE per motor for every motion, and without a branch flip (no frame
whose motor jump exceeds the motion's own largest jump by ``flip_tolerance_deg``). Motors the
skeleton cannot determine (say, a wrist roll no joint position shows) are listed in
``undetermined_motors`` and checked through the pose instead: the skeleton of the
retargeted angles must match the skeleton of the original ones.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import pytest

__all__ = ["smooth_motion", "round_trip", "RetargetingRoundTripContract"]


def smooth_motion(spec: Any, n_frames: int = 60, n_poses: int = 3, spread: float = 0.25, seed: int = 0) -> np.ndarray:
    """Angles ``(T, M)`` moving smoothly (half-cosine) through random poses near the robot's zero pose.

    :param spread: each motor's excursion from 0, as a fraction of its range (clipped to its limits).
    """
    rng = np.random.default_rng(seed)
    low, high = spec.limit_arrays()
    lo = np.maximum(low, -spread * (high - low))
    hi = np.minimum(high, spread * (high - low))
    poses = np.vstack([np.clip(np.zeros_like(low), lo, hi)] + [rng.uniform(lo, hi) for _ in range(n_poses)])
    per = n_frames // n_poses
    s = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, per, endpoint=False))[:, None]
    frames = [a + (b - a) * s for a, b in zip(poses[:-1], poses[1:])]
    return np.vstack(frames + [poses[-1:]])


def round_trip(spec: Any, angles: np.ndarray, skeleton) -> tuple[np.ndarray, np.ndarray]:
    """``(angles within the limits, the retargeting of their skeleton)``, both ``(T, M)``."""
    truth = spec.clip(np.asarray(angles, dtype=np.float64))
    back = np.asarray(spec.retarget(skeleton(spec, truth)), dtype=np.float64)
    return truth, back


class RetargetingRoundTripContract:
    """Subclass with ``robot_name`` and :meth:`pose_skeleton`; add motions by overriding :meth:`motions`."""

    robot_name: str = ""
    factory: str | None = None
    kwargs: dict = {}
    motor_tolerance_deg: float = 3.0
    flip_tolerance_deg: float = 15.0
    #: relative RMS distance between the two skeletons' joints (over the skeleton's size)
    pose_tolerance: float = 0.02
    #: motors the skeleton cannot determine: checked through the pose only
    undetermined_motors: tuple = ()

    def pose_skeleton(self, spec: Any, angles: np.ndarray):
        """The skeleton :class:`~rehabgp.data.recording.Recording` of the robot posed by ``angles (T, M)``."""
        raise NotImplementedError("a round-trip contract needs the plugin's forward kinematics to a skeleton")

    def motions(self, spec: Any) -> dict[str, np.ndarray]:
        """``{name: angles (T, M)}`` to round-trip (default: two smooth random motions near the zero pose)."""
        return {f"smooth_motion(seed={k})": smooth_motion(spec, seed=k) for k in (0, 1)}

    @pytest.fixture(scope="class")
    def spec(self):
        from rehabgp.robots import load_robot, register, registered_robots

        if self.factory is not None and self.robot_name not in registered_robots():
            register(self.robot_name, self.factory)
        spec = load_robot(self.robot_name, **self.kwargs)
        if spec.retarget is None:
            pytest.skip(f"robot {self.robot_name!r} has no retargeting")
        return spec

    @pytest.fixture(scope="class")
    def trips(self, spec) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        return {name: round_trip(spec, angles, self.pose_skeleton) for name, angles in self.motions(spec).items()}

    def test_round_trip_per_motor(self, spec, trips):
        bad = []
        for name, (truth, back) in trips.items():
            err = np.sqrt(np.mean((back - truth) ** 2, axis=0))
            for m, e in zip(spec.motor_names, err):
                if m not in self.undetermined_motors and not e <= self.motor_tolerance_deg:
                    bad.append(f"{name}: {m} {e:.1f} deg")
        assert not bad, "round-trip RMSE above tolerance: " + "; ".join(bad)

    def test_no_branch_flip(self, spec, trips):
        bad = []
        for name, (truth, back) in trips.items():
            keep = [j for j, m in enumerate(spec.motor_names) if m not in self.undetermined_motors]
            jump = np.abs(np.diff(back[:, keep], axis=0)).max(axis=0)
            own = np.abs(np.diff(truth[:, keep], axis=0)).max(axis=0)
            for j, (a, b) in enumerate(zip(jump, own)):
                if a > b + self.flip_tolerance_deg:
                    bad.append(f"{name}: {spec.motor_names[keep[j]]} jumps {a:.0f} deg (the motion: {b:.0f})")
        assert not bad, "branch flips: " + "; ".join(bad)

    def test_round_trip_pose(self, spec, trips):
        bad = []
        for name, (truth, back) in trips.items():
            a = self.pose_skeleton(spec, truth).frames
            b = self.pose_skeleton(spec, back).frames
            size = np.linalg.norm(a - a.mean(axis=1, keepdims=True), axis=-1).max()
            err = np.sqrt(np.mean(np.sum((a - b) ** 2, axis=-1))) / size
            if not err <= self.pose_tolerance:
                bad.append(f"{name}: {err:.3f}")
        assert not bad, "skeletons differ after the round trip: " + "; ".join(bad)
