"""Safe robot output: joint limits and rated speeds, checked before any angles are written.

Every command that writes robot angles passes them through :func:`make_safe` (a whole
trajectory) or :class:`StreamGuard` (frame by frame). Angles beyond a motor's limits are
clipped to them; a motor that would turn faster than its speed limit is slowed by a
**zero-phase slew-rate limiter**: a forward pass moves each frame towards the target by at
most ``limit / fps`` degrees, a backward pass does the same from the end, and the output is
their mean. Each pass obeys the limit, so their mean does too; where the input never exceeds
the limit both passes return it unchanged, so the rest of the motion is untouched, and as the
forward pass lags a fast change by as much as the backward pass leads it, the motion keeps
its timing (the same frames at the same instants, the change centred where it was). A stream
cannot read ahead: :class:`StreamGuard` runs the forward pass alone (it lags a fast change).

The speed limit of a motor is ``max_speed`` when given (a number for every motor, or
``{motor: deg/s}``), else the robot's rated speed (:attr:`RobotSpec.rated_speed`). A motor the
robot gives no rated speed for, and ``max_speed`` does not name, is not speed-limited; the
report lists it under ``unrated``. ``mode="strict"`` refuses (:class:`SafetyError`) instead of
changing anything.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from rehabgp.errors import RehabgpError
from rehabgp.robots.spec import RobotSpec

__all__ = ["SafetyError", "SafetyReport", "check_mode", "speed_limits", "check_motion", "limit_speed",
           "make_safe", "hold_nonfinite", "StreamGuard", "MODES"]

MODES = ("limit", "strict")
_MARGIN = 1.0 - 1e-9  # the limiter stays a hair under the limit so that a check with '>' passes


class SafetyError(RehabgpError):
    """The robot angles break a joint limit or a speed limit and ``safety=strict`` refuses them."""


@dataclass
class SafetyReport:
    """What the safety step found and changed in a trajectory (degrees, degrees per second)."""

    frames: int
    fps: float
    mode: str
    limit_angles: dict[str, int] = field(default_factory=dict)    # motor -> angles beyond its limits
    speed_frames: dict[str, int] = field(default_factory=dict)    # motor -> frame steps above its speed limit
    max_speed: dict[str, float] = field(default_factory=dict)     # motor -> max |speed| of the input
    speed_limit: dict[str, float] = field(default_factory=dict)   # motor -> the limit applied
    max_speed_out: dict[str, float] = field(default_factory=dict)  # motor -> max |speed| of the output
    unrated: list[str] = field(default_factory=list)
    nonfinite: dict[str, int] = field(default_factory=dict)       # motor -> NaN or infinite angles (held)

    @property
    def violations(self) -> bool:
        return bool(self.limit_angles or self.speed_frames or self.nonfinite)

    def _worst(self) -> str:
        ratio = {m: self.max_speed[m] / self.speed_limit[m] for m in self.speed_frames}
        m = max(ratio, key=ratio.get)
        return f"{m} {self.max_speed[m]:.0f} deg/s against {self.speed_limit[m]:.0f}"

    def line(self) -> str:
        """One line: what was beyond the limits and what was done about it."""
        if not self.violations:
            text = f"safety: within joint limits and speed limits ({self.frames} frames at {self.fps:g} Hz)"
        else:
            found = []
            if self.nonfinite:
                found.append(f"{sum(self.nonfinite.values())} non-finite angle(s) on {len(self.nonfinite)} motor(s) "
                             f"({', '.join(sorted(self.nonfinite))}), held at the last finite angle")
            if self.limit_angles:
                found.append(f"{sum(self.limit_angles.values())} angle(s) beyond the joint limits on "
                             f"{len(self.limit_angles)} motor(s) ({', '.join(sorted(self.limit_angles))})")
            if self.speed_frames:
                found.append(f"{sum(self.speed_frames.values())} frame step(s) above the speed limit on "
                             f"{len(self.speed_frames)} motor(s) (worst {self._worst()})")
            done = ("clipped to the limits and slowed (zero-phase slew-rate limiter, timing kept)"
                    if self.mode == "limit" else "refused (safety=strict)")
            text = f"safety: {'; '.join(found)}: {done}"
        if self.unrated:
            text += f"; {len(self.unrated)} motor(s) without a rated speed not speed-limited"
        return text

    def metrics(self, prefix: str = "safety.") -> dict[str, float]:
        """Scalar metrics for the run's tracking."""
        worst_in = max((self.max_speed.get(m, 0.0) / v for m, v in self.speed_limit.items() if v), default=0.0)
        worst_out = max((self.max_speed_out.get(m, 0.0) / v for m, v in self.speed_limit.items() if v), default=0.0)
        return {f"{prefix}nonfinite_angles": float(sum(self.nonfinite.values())),
                f"{prefix}clipped_angles": float(sum(self.limit_angles.values())),
                f"{prefix}speed_limited_steps": float(sum(self.speed_frames.values())),
                f"{prefix}speed_limited_motors": float(len(self.speed_frames)),
                f"{prefix}max_speed_ratio_in": float(worst_in),
                f"{prefix}max_speed_ratio_out": float(worst_out)}

    def as_dict(self) -> dict[str, Any]:
        return {"frames": self.frames, "fps": self.fps, "mode": self.mode, "limit_angles": self.limit_angles,
                "speed_frames": self.speed_frames, "max_speed_deg_s": self.max_speed,
                "speed_limit_deg_s": self.speed_limit, "max_speed_out_deg_s": self.max_speed_out,
                "unrated": self.unrated, "nonfinite": self.nonfinite}


def check_mode(mode: str) -> str:
    """``mode`` if it is one of :data:`MODES`, else a :class:`~rehabgp.errors.ConfigError` naming them."""
    from rehabgp.errors import ConfigError

    if mode not in MODES:
        raise ConfigError(f"safety={mode!r}: expected one of {', '.join(MODES)}")
    return mode


def speed_limits(spec: RobotSpec, motors: Sequence[str], max_speed: float | Mapping[str, float] | None = None
                 ) -> tuple[np.ndarray, list[str]]:
    """Per-motor speed limits (deg/s; ``inf`` where none) and the motors left without one.

    :param spec: the robot (its ``rated_speed``).
    :param motors: the trajectory's columns.
    :param max_speed: ``None`` (the rated speeds), one number for every motor, or ``{motor: deg/s}``
        (the rated speed for the others).
    """
    from rehabgp.errors import ConfigError

    out = np.full(len(motors), np.inf)
    unrated = []
    given: Mapping[str, float] = {}
    number = isinstance(max_speed, (int, float)) and not isinstance(max_speed, bool)
    if max_speed is not None and not number and not isinstance(max_speed, Mapping):
        raise ConfigError(f"max_speed must be null (the rated speeds), a number of degrees per second or "
                          f"{{motor: deg/s}}, got {max_speed!r}")
    if isinstance(max_speed, Mapping):
        unknown = sorted(set(max_speed) - set(motors))
        if unknown:
            raise ConfigError(f"max_speed names motors {unknown} that the output does not have ({list(motors)})")
        given = max_speed
    for j, m in enumerate(motors):
        value = max_speed if number else given.get(m, spec.rated_speed.get(m))
        if value is None:
            unrated.append(m)
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not float(value) > 0:
            raise ConfigError(f"max_speed for {m} must be a positive number of degrees per second, got {value!r}")
        out[j] = float(value)
    return out, unrated


def _slew(x: np.ndarray, step: np.ndarray) -> np.ndarray:
    y = np.empty_like(x)
    y[0] = x[0]
    for t in range(1, len(x)):
        y[t] = y[t - 1] + np.clip(x[t] - y[t - 1], -step, step)
    return y


def limit_speed(angles: np.ndarray, limits: np.ndarray, fps: float) -> np.ndarray:
    """The zero-phase slew-rate limited trajectory: ``(T, M)`` degrees, ``limits`` in deg/s per motor."""
    A = np.asarray(angles, dtype=np.float64)
    if len(A) < 2:
        return A.copy()
    step = np.asarray(limits, dtype=np.float64) * _MARGIN / float(fps)
    forward = _slew(A, step)
    backward = _slew(A[::-1], step)[::-1]
    return 0.5 * (forward + backward)


def hold_nonfinite(angles: np.ndarray) -> np.ndarray:
    """``(T, M)`` angles with each NaN or infinite one replaced by its motor's last finite angle (the first finite
    one before any; 0 for a motor with none): a robot must never be sent a NaN command."""
    A = np.array(angles, dtype=np.float64)
    bad = ~np.isfinite(A)
    if not bad.any():
        return A
    for j in np.flatnonzero(bad.any(axis=0)):
        good = np.flatnonzero(~bad[:, j])
        if good.size == 0:
            A[:, j] = 0.0
            continue
        last = np.maximum.accumulate(np.where(bad[:, j], -1, np.arange(len(A))))  # the last finite frame so far
        A[:, j] = A[np.where(last < 0, good[0], last), j]
    return A


def check_motion(angles: np.ndarray, motors: Sequence[str], spec: RobotSpec, fps: float,
                 max_speed: float | Mapping[str, float] | None = None, mode: str = "limit") -> SafetyReport:
    """What in ``angles`` is non-finite, beyond the joint limits or the speed limits (nothing changed)."""
    raw = np.asarray(angles, dtype=np.float64)
    A = hold_nonfinite(raw)
    low, high = spec.limit_arrays(list(motors))
    limits, unrated = speed_limits(spec, motors, max_speed)
    report = SafetyReport(frames=int(len(A)), fps=float(fps), mode=mode, unrated=unrated)
    bad = (~np.isfinite(raw)).sum(axis=0) if raw.size else np.zeros(len(motors), dtype=int)
    report.nonfinite = {m: int(bad[j]) for j, m in enumerate(motors) if bad[j]}
    beyond = ((A < low) | (A > high)).sum(axis=0)
    speed = np.abs(np.diff(np.clip(A, low, high), axis=0)) * float(fps) if len(A) > 1 else np.zeros((0, len(motors)))
    over = (speed > limits).sum(axis=0)
    for j, m in enumerate(motors):
        if beyond[j]:
            report.limit_angles[m] = int(beyond[j])
        if over[j]:
            report.speed_frames[m] = int(over[j])
        report.max_speed[m] = float(speed[:, j].max()) if len(speed) else 0.0
        if np.isfinite(limits[j]):
            report.speed_limit[m] = float(limits[j])
    report.max_speed_out = dict(report.max_speed)
    return report


def make_safe(angles: np.ndarray, motors: Sequence[str], spec: RobotSpec, fps: float,
              max_speed: float | Mapping[str, float] | None = None, mode: str = "limit"
              ) -> tuple[np.ndarray, SafetyReport]:
    """Angles within the joint limits and speed limits, and the report of what was changed.

    :param angles: ``(T, M)`` motor angles in degrees, ``fps`` frames per second.
    :param mode: ``"limit"`` clips and slows; ``"strict"`` raises :class:`SafetyError` on any violation.
    """
    check_mode(mode)
    report = check_motion(angles, motors, spec, fps, max_speed, mode)
    if not report.violations:
        return np.asarray(angles, dtype=np.float64).copy(), report
    if mode == "strict":
        raise SafetyError(report.line())
    low, high = spec.limit_arrays(list(motors))
    limits, _ = speed_limits(spec, motors, max_speed)
    safe = limit_speed(np.clip(hold_nonfinite(angles), low, high), limits, fps)
    speed = np.abs(np.diff(safe, axis=0)) * float(fps) if len(safe) > 1 else np.zeros((0, len(motors)))
    report.max_speed_out = {m: float(speed[:, j].max()) if len(speed) else 0.0 for j, m in enumerate(motors)}
    return safe, report


class StreamGuard:
    """Frame-by-frame joint limits and speed limits for a stream (the forward, causal pass).

    :param spec: the robot; ``motors`` the stream's columns; ``fps`` its frame rate.
    :param max_speed: as for :func:`speed_limits`.
    :param mode: ``"limit"`` or ``"strict"`` (raises :class:`SafetyError` at the first violating frame).
    """

    def __init__(self, spec: RobotSpec, motors: Sequence[str], fps: float,
                 max_speed: float | Mapping[str, float] | None = None, mode: str = "limit"):
        check_mode(mode)
        self.motors = list(motors)
        self.low, self.high = spec.limit_arrays(self.motors)
        self.limits, unrated = speed_limits(spec, self.motors, max_speed)
        self.step = self.limits * _MARGIN / float(fps)
        self.fps = float(fps)
        self.mode = mode
        self.previous: np.ndarray | None = None
        # the input's speed is measured between input frames (as check_motion does for a file), the output is
        # limited against the last frame sent: once limiting, the two differ
        self.previous_input: np.ndarray | None = None
        self.report = SafetyReport(frames=0, fps=self.fps, mode=mode, unrated=unrated,
                                   speed_limit={m: float(v) for m, v in zip(self.motors, self.limits)
                                                if np.isfinite(v)})

    def __call__(self, angles: np.ndarray) -> np.ndarray:
        """The frame to send: within the limits and at most one speed-limit step from the last one."""
        a = np.array(angles, dtype=np.float64)
        r = self.report
        bad = ~np.isfinite(a)
        if bad.any():  # never sent: held at the last frame sent (the rest pose, 0 within the limits, at first)
            for j in np.flatnonzero(bad):
                r.nonfinite[self.motors[j]] = r.nonfinite.get(self.motors[j], 0) + 1
            if self.mode == "strict":
                index = r.frames
                self._count(np.zeros(len(a), dtype=bool), np.zeros(len(a), dtype=bool))
                raise SafetyError(f"frame {index}: " + r.line())
            a[bad] = (np.clip(0.0, self.low, self.high) if self.previous is None else self.previous)[bad]
        beyond = (a < self.low) | (a > self.high)
        clipped = np.clip(a, self.low, self.high)
        out = clipped
        over = np.zeros(len(a), dtype=bool)
        if self.previous is not None:
            speed = np.abs(clipped - self.previous_input) * self.fps
            over = speed > self.limits
            for j, m in enumerate(self.motors):
                r.max_speed[m] = max(r.max_speed.get(m, 0.0), float(speed[j]))
            if (beyond.any() or over.any()) and self.mode == "strict":
                index = r.frames
                self._count(beyond, over)
                raise SafetyError(f"frame {index}: " + r.line())
            out = self.previous + np.clip(clipped - self.previous, -self.step, self.step)
            for j, m in enumerate(self.motors):
                r.max_speed_out[m] = max(r.max_speed_out.get(m, 0.0), float(abs(out[j] - self.previous[j]) * self.fps))
        elif beyond.any() and self.mode == "strict":
            self._count(beyond, over)
            raise SafetyError("frame 0: " + r.line())
        self._count(beyond, over)
        self.previous = out
        self.previous_input = clipped
        return out

    def _count(self, beyond: np.ndarray, over: np.ndarray) -> None:
        r = self.report
        r.frames += 1
        for j in np.flatnonzero(beyond):
            r.limit_angles[self.motors[j]] = r.limit_angles.get(self.motors[j], 0) + 1
        for j in np.flatnonzero(over):
            r.speed_frames[self.motors[j]] = r.speed_frames.get(self.motors[j], 0) + 1
