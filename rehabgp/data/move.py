"""pypot Move JSON: the robot trajectories pypot's ``Move``/``MovePlayer`` record and play.

``{"framerate": f, "positions": {"<seconds>": {"<motor>": [angle_deg, speed], ...}}}``.
:func:`save_move` writes timestamps from 0, evenly spaced at ``1/f``, every frame
with the same motors in the same order, speeds 0. :func:`load_move` accepts what
pypot's ``MoveRecorder`` writes too: timestamps that drift from ``k/f`` (they are
the recorder's elapsed times) are resampled linearly to the frame rate, and
``metadata["resampled"]`` says so.
"""
from __future__ import annotations

import json
import math
import os
from typing import Any, Sequence

import numpy as np

from rehabgp.data._common import name_metadata, read_json, to_number
from rehabgp.data.recording import Recording
from rehabgp.errors import DataError
from rehabgp.io import atomic_write_text

__all__ = ["save_move", "load_move", "move_from_json"]

#: relative tolerance on the spacing of timestamps before a move is resampled
_SPACING_RTOL = 1e-3


def _timestamp(i: int, fps: float) -> str:
    return repr(round(i / fps, 9))


def save_move(recording_or_angles: Recording | np.ndarray, motor_names: Sequence[str] | None, path: str | os.PathLike,
              fps: float | None = None, overwrite: bool = False) -> os.PathLike:
    """Write a pypot Move JSON file (atomically).

    :param recording_or_angles: a robot :class:`Recording` or ``(T, M)`` motor angles in degrees.
    :param motor_names: the ``M`` motor names; for a recording, ``None`` keeps its motors and a
        list selects (and orders) them.
    :param path: the output file.
    :param fps: the frame rate; default the recording's, else 30.
    :param overwrite: replace an existing file.
    :raises OutputExistsError: the file exists and ``overwrite`` is false.
    """
    if isinstance(recording_or_angles, Recording):
        rec = recording_or_angles
        if rec.kind != "robot":
            raise DataError(f"a Move holds motor angles, not a {rec.kind} recording", rec.metadata.get("source"))
        if motor_names is not None:
            rec = rec.select(list(motor_names))
        angles, names = rec.frames, rec.names
        fps = rec.fps if fps is None else fps
    else:
        angles = np.asarray(recording_or_angles, dtype=np.float64)
        if motor_names is None:
            raise DataError("motor names are needed to save bare angles")
        names = list(motor_names)
        if angles.ndim != 2 or angles.shape[1] != len(names):
            raise DataError(f"expected (T, {len(names)}) angles for {len(names)} motors, got shape {angles.shape}")
        fps = 30.0 if fps is None else fps
    fps = float(fps)
    if not (math.isfinite(fps) and fps > 0):
        raise DataError(f"the frame rate must be a positive number, got {fps}")
    if angles.shape[0] == 0:
        raise DataError("no frames to save")
    if len(set(names)) != len(names):
        raise DataError(f"duplicate motor names {names}")
    if not np.all(np.isfinite(angles)):
        t, m = np.argwhere(~np.isfinite(angles))[0]
        raise DataError(f"non-finite angle for motor {names[m]!r}", where=f"frame {t}")
    positions = {
        _timestamp(t, fps): {name: [float(angles[t, m]), 0.0] for m, name in enumerate(names)}
        for t in range(angles.shape[0])
    }
    text = json.dumps({"framerate": fps, "positions": positions}, indent=1)
    return atomic_write_text(path, text + "\n", overwrite=overwrite)


def _angle(value: Any, path: Any, where: str) -> float:
    if isinstance(value, list):
        if len(value) not in (1, 2):
            raise DataError(f"expected [position, speed] or a number, got a list of {len(value)}", path, where)
        if len(value) == 2 and value[1] is not None:
            to_number(value[1], path, where, "a number as the speed")
        return to_number(value[0], path, where, "a number as the position (degrees)")
    return to_number(value, path, where, "[position, speed] or a number (degrees)")


def move_from_json(doc: Any, path: str | os.PathLike) -> Recording:
    """A robot :class:`Recording` from a parsed Move JSON document (see :func:`load_move`)."""
    if not isinstance(doc, dict):
        raise DataError(f"expected a JSON object with keys 'framerate' and 'positions' (a pypot Move), "
                        f"got a JSON {type(doc).__name__}", path)
    for key in ("framerate", "positions"):
        if key not in doc:
            raise DataError(f"expected key {key!r} of a pypot Move; the object has keys {list(doc)[:5]}",
                            path, key)
    fps = to_number(doc["framerate"], path, "framerate", "a positive number (frames per second)")
    if fps <= 0:
        raise DataError(f"expected a positive frame rate, got {fps}", path, "framerate")
    positions = doc["positions"]
    if not isinstance(positions, dict) or not positions:
        raise DataError("expected 'positions' to be a non-empty object {seconds: {motor: [position, speed]}}",
                        path, "positions")
    times: list[float] = []
    motors: list[str] | None = None
    rows: list[list[float]] = []
    for key, frame in positions.items():
        where = f"positions/{key}"
        try:
            t = float(key)
        except ValueError:
            raise DataError(f"expected a time in seconds as key, got {key!r}", path, where) from None
        if not math.isfinite(t):
            raise DataError(f"expected a finite time in seconds as key, got {key!r}", path, where)
        if times and t <= times[-1]:
            raise DataError(f"timestamps must increase; {key} follows {times[-1]!r}", path, where)
        if not isinstance(frame, dict) or not frame:
            raise DataError("expected a non-empty object {motor: [position, speed]}", path, where)
        if motors is None:
            motors = list(frame)
        elif set(frame) != set(motors):
            missing = sorted(set(motors) - set(frame))
            extra = sorted(set(frame) - set(motors))
            raise DataError(f"every frame must hold the same motors as the first; missing {missing}, "
                            f"extra {extra}", path, where)
        rows.append([_angle(frame[m], path, f"{where}/{m}") for m in motors])
        times.append(t)
    assert motors is not None
    angles = np.asarray(rows, dtype=np.float64)
    t = np.asarray(times) - times[0]
    meta = name_metadata(path, "move")
    meta["t0"] = times[0]
    period = 1.0 / fps
    resampled = False
    if t.size > 1:
        expected = np.arange(t.size) * period
        if np.max(np.abs(t - expected)) > _SPACING_RTOL * period:
            span = float(t[-1]) * fps
            if not math.isfinite(span) or span > 100 * t.size + 10_000:
                raise DataError(f"{t.size} frames spread over {t[-1]:.6g} s at {fps:g} frames per second: "
                                f"timestamps too sparse to resample", path, "positions")
            n = int(math.floor(span + 1e-9)) + 1
            grid = np.arange(n) * period
            angles = np.stack([np.interp(grid, t, angles[:, m]) for m in range(angles.shape[1])], axis=1)
            resampled = True
            meta["original_frames"] = int(t.size)
    meta["resampled"] = resampled
    return Recording(angles, fps, motors, kind="robot", metadata=meta)


def load_move(path: str | os.PathLike) -> Recording:
    """Load a pypot Move JSON file as a robot :class:`Recording` (degrees, the file's frame rate).

    Checks: ``framerate`` present and positive; ``positions`` a non-empty object whose keys
    are times in seconds, strictly increasing in file order; every frame the same motors;
    each value ``[position, speed]`` or a number. Unevenly spaced times are resampled to the
    frame rate (``metadata["resampled"]``). The first time becomes 0 (``metadata["t0"]``).

    :raises DataError: any of those checks, naming the key.
    """
    return move_from_json(read_json(path), path)
