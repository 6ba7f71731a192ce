"""What a replay reports about a robot trajectory: ranges, limit violations, speeds, self-collisions."""
from __future__ import annotations

from typing import Iterable, Mapping, Sequence

import numpy as np

from rehabgp.robots.spec import RobotSpec

__all__ = ["motion_report", "collision_summary", "summary_metrics", "summary_line"]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``[(start, stop_inclusive), ...]`` of the True runs of a 1-D mask."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    stops = np.concatenate([idx[breaks], [idx[-1]]])
    return [(int(a), int(b)) for a, b in zip(starts, stops)]


def motion_report(angles: np.ndarray, motor_names: Sequence[str], spec: RobotSpec, fps: float,
                  collisions: Iterable[tuple[int, Sequence[tuple[str, str]]]] | None = None) -> dict:
    """The replay report of a trajectory, every frame checked.

    :param angles: ``(T, M)`` motor angles in degrees.
    :param motor_names: the ``M`` motors (each must have limits in ``spec``).
    :param spec: the robot.
    :param fps: frames per second of ``angles``.
    :param collisions: ``(frame, [(link_a, link_b), ...])`` per checked frame, or ``None`` if not checked.
    :returns: a JSON-ready dict: ``frames``, ``fps``, ``duration_s``, ``motors`` (min, max, limits),
        ``limit_violations`` (every frame and motor outside its limits: frame, time, motor, value,
        limit, side), ``limit_violation_runs`` (the same as contiguous runs), ``speed`` (per motor
        maximum |speed| in deg/s against its rated speed), ``max_speed``, ``speed_violations``
        (runs of frames above the rated speed), ``self_collisions`` (frame, time, links) and
        ``self_collision_pairs`` (frames per link pair).
    """
    A = np.asarray(angles, dtype=np.float64)
    if A.ndim != 2 or A.shape[1] != len(motor_names):
        raise ValueError(f"angles of shape {A.shape} for {len(motor_names)} motors")
    T = A.shape[0]
    fps = float(fps)
    report: dict = {
        "frames": int(T),
        "fps": fps,
        "duration_s": float(max(T - 1, 0) / fps),
        "motors": {},
        "limit_violations": [],
        "limit_violation_runs": [],
        "speed": {},
        "speed_violations": [],
    }
    for j, m in enumerate(motor_names):
        col = A[:, j]
        low, high = spec.limits[m]
        report["motors"][m] = {"min": float(np.min(col)) if T else None, "max": float(np.max(col)) if T else None,
                               "limits": [float(low), float(high)]}
        for side, mask, bound in (("low", col < low, low), ("high", col > high, high)):
            for t in np.flatnonzero(mask):
                report["limit_violations"].append({"frame": int(t), "time": float(t / fps), "motor": m,
                                                   "value": float(col[t]), "limit": float(bound), "side": side})
            for a, b in _runs(mask):
                seg = col[a:b + 1]
                worst = float(seg.min() if side == "low" else seg.max())
                report["limit_violation_runs"].append({"motor": m, "side": side, "limit": float(bound),
                                                       "first_frame": a, "last_frame": b, "frames": b - a + 1,
                                                       "worst": worst})
    report["limit_violations"].sort(key=lambda v: (v["frame"], v["motor"]))
    report["limit_violation_count"] = len(report["limit_violations"])
    report["motors_out_of_limits"] = sorted({v["motor"] for v in report["limit_violations"]})

    best = None
    if T >= 2:
        speed = np.abs(np.diff(A, axis=0)) * fps
        for j, m in enumerate(motor_names):
            k = int(np.argmax(speed[:, j]))
            rated = spec.rated_speed.get(m)
            vmax = float(speed[k, j])
            entry = {"max_deg_s": vmax, "frame": k + 1, "rated_deg_s": rated,
                     "ratio": (vmax / rated) if rated else None}
            report["speed"][m] = entry
            if rated:
                for a, b in _runs(speed[:, j] > rated):
                    report["speed_violations"].append({"motor": m, "first_frame": a + 1, "last_frame": b + 1,
                                                       "max_deg_s": float(speed[a:b + 1, j].max()),
                                                       "rated_deg_s": float(rated)})
            key = entry["ratio"] if entry["ratio"] is not None else -1.0
            if best is None or key > best[0]:
                best = (key, m, entry)
    if best is not None:
        _, m, entry = best
        report["max_speed"] = {"motor": m, **entry}
    else:
        report["max_speed"] = None

    if collisions is None:
        report["self_collisions_checked"] = False
        report["self_collisions"] = []
        report["self_collision_pairs"] = {}
    else:
        report["self_collisions_checked"] = True
        listed, pairs = collision_summary(collisions, fps)
        report["self_collisions"] = listed
        report["self_collision_pairs"] = pairs
    report["self_collision_count"] = len(report["self_collisions"])
    return report


def collision_summary(collisions: Iterable[tuple[int, Sequence[tuple[str, str]]]], fps: float
                      ) -> tuple[list[dict], dict[str, int]]:
    """Every ``(frame, link pair)`` as a dict, and the number of frames per pair (``"a|b"``)."""
    listed: list[dict] = []
    pairs: dict[str, int] = {}
    for frame, found in collisions:
        for a, b in found:
            listed.append({"frame": int(frame), "time": float(frame / fps), "links": [a, b]})
            key = f"{a}|{b}"
            pairs[key] = pairs.get(key, 0) + 1
    return listed, dict(sorted(pairs.items()))


def summary_metrics(report: Mapping) -> dict[str, float]:
    """Scalar metrics of a report (for MLflow)."""
    ms = report.get("max_speed") or {}
    return {
        "replay.frames": float(report["frames"]),
        "replay.duration_s": float(report["duration_s"]),
        "replay.limit_violations": float(report["limit_violation_count"]),
        "replay.self_collision_frames": float(len({c["frame"] for c in report.get("self_collisions", [])})),
        "replay.max_speed_deg_s": float(ms.get("max_deg_s") or 0.0),
        "replay.max_speed_ratio": float(ms.get("ratio") or 0.0),
        "replay.speed_violation_runs": float(len(report.get("speed_violations", []))),
        "replay.speed_violation_motors": float(len({v["motor"] for v in report.get("speed_violations", [])})),
    }


def summary_line(report: Mapping) -> str:
    """One line naming each kind of violation with its count, the maxima beside the rated figures."""
    runs = report.get("limit_violation_runs", [])
    motors = report.get("motors_out_of_limits", [])
    if runs:
        worst = max(runs, key=lambda r: abs(r["worst"] - r["limit"]))
        limits = (f"joint limits: {report['limit_violation_count']} angle(s) beyond, in {len(runs)} run(s) on "
                  f"{len(motors)} motor(s) (worst {worst['motor']} {worst['worst']:.1f} deg, limit "
                  f"{worst['limit']:.1f})")
    else:
        limits = "joint limits: none beyond"
    sv = report.get("speed_violations", [])
    ms = report.get("max_speed") or {}
    if sv:
        worst = max(sv, key=lambda v: v["max_deg_s"] / v["rated_deg_s"])
        speed = (f"speed: {len(sv)} run(s) above the rated speed on {len({v['motor'] for v in sv})} motor(s) "
                 f"(worst {worst['motor']} {worst['max_deg_s']:.0f} deg/s, rated {worst['rated_deg_s']:.0f})")
    elif ms:
        rated = f", rated {ms['rated_deg_s']:.0f}" if ms.get("rated_deg_s") else ", no rated speed"
        speed = f"speed: none above rated (max {ms['motor']} {ms['max_deg_s']:.0f} deg/s{rated})"
    else:
        speed = "speed: one frame, none"
    if not report.get("self_collisions_checked", True):
        coll = "self-collisions: not checked"
    else:
        frames = len({c["frame"] for c in report.get("self_collisions", [])})
        pairs = report.get("self_collision_pairs", {})
        coll = f"self-collisions: {frames} frame(s)" + (f" on {len(pairs)} link pair(s)" if pairs else "")
    render = report.get("render") or {}
    gif = ""
    if render.get("gif_merged_frames"):
        gif = (f"; GIF: {render['gif_frames']} frames of {render['frames']} rendered at {render['fps']:g} fps "
               "(identical consecutive frames merged, timing kept)")
    return (f"{report['frames']} frames, {report['duration_s']:.1f} s at {report['fps']:.4g} Hz; {limits}; {speed}; "
            f"{coll}{gif}")
