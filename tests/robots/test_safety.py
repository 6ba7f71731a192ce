"""Joint limits and speed limits before robot angles are written (rehabgp.robots.safety)."""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.errors import ConfigError
from rehabgp.robots import load_robot
from rehabgp.robots.safety import SafetyError, StreamGuard, check_motion, limit_speed, make_safe, speed_limits

FPS = 30.0


@pytest.fixture(scope="module")
def spec():
    return load_robot("poppy_humanoid")


def smooth_motion(spec, frames=120):
    """A slow, in-limit motion of every motor (a sine of 10 degrees over 4 s about the middle of its range)."""
    t = np.arange(frames) / FPS
    low, high = spec.limit_arrays()
    amplitude = np.minimum(10.0, 0.4 * (high - low))
    return (low + high) / 2 + np.outer(np.sin(2 * np.pi * t / 4.0), amplitude)


def speeds(angles):
    return np.abs(np.diff(angles, axis=0)) * FPS


def test_a_safe_motion_is_written_unchanged(spec):
    A = smooth_motion(spec)
    out, report = make_safe(A, spec.motor_names, spec, FPS)
    np.testing.assert_array_equal(out, A)
    assert not report.violations and report.metrics()["safety.speed_limited_steps"] == 0
    assert report.line().startswith("safety: within joint limits and speed limits")


def test_a_jump_is_slowed_to_the_rated_speed_and_keeps_its_timing(spec):
    motors = spec.motor_names
    rated = np.array([spec.rated_speed[m] for m in motors])
    A = np.zeros((90, len(motors)))
    A[45:, 0] = 40.0  # a 40-degree step in one frame: 1200 deg/s
    assert spec.limits[motors[0]][1] > 40 and all(lo <= 0 <= hi for lo, hi in spec.limits.values())
    out, report = make_safe(A, motors, spec, FPS)
    assert out.shape == A.shape
    assert (speeds(out) <= rated + 1e-9).all()
    assert report.speed_frames == {motors[0]: 1}
    assert report.max_speed[motors[0]] == pytest.approx(1200.0)
    assert report.max_speed_out[motors[0]] <= rated[0]
    # zero phase: the limited ramp is centred on the step (frame 44.5), start and end values kept
    ramp = out[:, 0]
    assert ramp[0] == 0.0 and ramp[-1] == pytest.approx(40.0)
    crossing = np.interp(20.0, ramp, np.arange(len(ramp)))
    assert crossing == pytest.approx(44.5, abs=0.51)
    np.testing.assert_array_equal(out[:, 1:], A[:, 1:])  # the other motors are untouched
    assert "1 frame step(s) above the speed limit on 1 motor(s)" in report.line()
    assert "timing kept" in report.line()


def test_angles_beyond_the_joint_limits_are_clipped(spec):
    motors = spec.motor_names
    low, high = spec.limit_arrays(motors)
    A = smooth_motion(spec)
    A[10:13, 2] = high[2] + 5.0   # three frames beyond the upper limit (a 5-degree excursion)
    A[50, 3] = low[3] - 1.0
    out, report = make_safe(A, motors, spec, FPS)
    assert (out >= low - 1e-12).all() and (out <= high + 1e-12).all()
    assert report.limit_angles == {motors[2]: 3, motors[3]: 1}
    assert report.metrics()["safety.clipped_angles"] == 4
    assert "4 angle(s) beyond the joint limits on 2 motor(s)" in report.line()


def test_strict_refuses_instead(spec):
    A = np.zeros((10, len(spec.motor_names)))
    A[5:, 0] = 40.0
    with pytest.raises(SafetyError, match="refused"):
        make_safe(A, spec.motor_names, spec, FPS, mode="strict")
    with pytest.raises(ConfigError, match="safety='loose'"):
        make_safe(A, spec.motor_names, spec, FPS, mode="loose")


def test_max_speed_overrides_the_rated_speeds(spec):
    motors = spec.motor_names
    limits, unrated = speed_limits(spec, motors, 50.0)
    assert (limits == 50.0).all() and not unrated
    limits, _ = speed_limits(spec, motors, {motors[0]: 20.0})
    assert limits[0] == 20.0 and limits[1] == spec.rated_speed[motors[1]]
    with pytest.raises(ConfigError, match="max_speed names motors"):
        speed_limits(spec, motors, {"wheel": 5.0})
    with pytest.raises(ConfigError, match="positive"):
        speed_limits(spec, motors, -1.0)
    for wrong in ("fast", True, [10.0]):  # a bool is no speed, a string no number: refused, not misread
        with pytest.raises(ConfigError, match="max_speed must be"):
            speed_limits(spec, motors, wrong)
    with pytest.raises(ConfigError, match="positive"):
        speed_limits(spec, motors, {motors[0]: "fast"})
    out, report = make_safe(smooth_motion(spec), motors, spec, FPS, max_speed=5.0)  # the sine peaks at 15.7 deg/s
    assert (speeds(out) <= 5.0 + 1e-9).all() and report.speed_frames


def test_a_motor_without_a_rated_speed_is_not_speed_limited_and_said_so(spec):
    import dataclasses

    rated = dict(spec.rated_speed)
    rated.pop(spec.motor_names[0])
    partial = dataclasses.replace(spec, rated_speed=rated)
    A = np.zeros((10, len(spec.motor_names)))
    A[5:, 0] = 40.0
    out, report = make_safe(A, spec.motor_names, partial, FPS)
    np.testing.assert_array_equal(out, A)
    assert report.unrated == [spec.motor_names[0]]
    assert "1 motor(s) without a rated speed not speed-limited" in report.line()


def test_limit_speed_never_exceeds_the_limit_on_noise(spec):
    rng = np.random.default_rng(0)
    A = np.cumsum(rng.normal(0, 15, size=(300, 4)), axis=0)
    limits = np.array([30.0, 100.0, 330.0, 1e9])
    out = limit_speed(A, limits, FPS)
    assert (speeds(out) <= limits + 1e-9).all()
    np.testing.assert_allclose(out[:, 3], A[:, 3])


def test_the_stream_guard_is_causal_and_matches_the_limits(spec):
    motors = spec.motor_names
    guard = StreamGuard(spec, motors, FPS)
    A = np.zeros((20, len(motors)))
    A[10:, 0] = 40.0
    A[15, 1] = spec.limits[motors[1]][1] + 10
    out = np.array([guard(a) for a in A])
    rated = np.array([spec.rated_speed[m] for m in motors])
    assert (speeds(out) <= rated + 1e-9).all()
    np.testing.assert_array_equal(out[:10, 0], 0.0)  # nothing moves before the jump arrives
    assert guard.report.frames == 20 and guard.report.limit_angles == {motors[1]: 1}
    strict = StreamGuard(spec, motors, FPS, mode="strict")
    strict(A[0])
    with pytest.raises(SafetyError, match="frame 1"):
        strict(A[10])


def test_the_stream_guard_reports_the_input_speeds_as_check_motion_does(spec):
    motors = spec.motor_names
    A = np.zeros((30, len(motors)))
    A[10:, 0] = 40.0  # one jump: the limited output lags behind it for several frames
    guard = StreamGuard(spec, motors, FPS)
    for a in A:
        guard(a)
    batch = check_motion(A, motors, spec, FPS)
    assert guard.report.speed_frames == batch.speed_frames == {motors[0]: 1}
    assert guard.report.max_speed == pytest.approx(batch.max_speed)
    assert guard.report.max_speed_out[motors[0]] <= spec.rated_speed[motors[0]] + 1e-9


def test_check_motion_reports_without_changing(spec):
    A = np.zeros((5, len(spec.motor_names)))
    A[3, 0] = 40.0
    report = check_motion(A, spec.motor_names, spec, FPS)
    assert report.speed_frames == {spec.motor_names[0]: 2}
    assert A[3, 0] == 40.0


def test_a_nan_command_is_never_sent(spec):
    """A NaN or infinite angle (a model fed a corrupt frame) is held at the motor's last finite angle, said in the
    report, and refused with safety=strict: in a file and in a stream."""
    from rehabgp.robots.safety import hold_nonfinite

    motors = spec.motor_names
    A = smooth_motion(spec)
    A[50:53, 2] = np.nan
    A[0, 4] = np.inf
    out, report = make_safe(A, motors, spec, FPS)
    assert np.isfinite(out).all()
    assert report.nonfinite == {motors[2]: 3, motors[4]: 1} and report.violations
    assert "4 non-finite angle(s) on 2 motor(s)" in report.line()
    assert report.metrics()["safety.nonfinite_angles"] == 4.0
    held = hold_nonfinite(A)
    np.testing.assert_array_equal(held[50:53, 2], A[49, 2])  # the last finite angle before
    assert held[0, 4] == A[1, 4]  # none before: the first finite one
    assert (hold_nonfinite(np.full((3, 1), np.nan)) == 0.0).all()
    with pytest.raises(SafetyError, match="non-finite"):
        make_safe(A, motors, spec, FPS, mode="strict")
    guard = StreamGuard(spec, motors, FPS)
    sent = np.array([guard(a) for a in A])
    assert np.isfinite(sent).all() and guard.report.nonfinite == {motors[2]: 3, motors[4]: 1}
    np.testing.assert_array_equal(sent[50:53, 2], sent[49, 2])
    strict = StreamGuard(spec, motors, FPS, mode="strict")
    with pytest.raises(SafetyError, match="frame 0: .*non-finite"):
        strict(A[0])
