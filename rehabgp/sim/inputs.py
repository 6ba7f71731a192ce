"""The files ``rehabgp-replay`` plays: robot trajectories, or skeletons it retargets first.

* pypot Move JSON, KERAAL Poppy ``mov``/``exo`` programs, Kinect/Vicon/BlazePose/OpenPose
  recordings: read by :func:`rehabgp.data.loaders.load_recording`;
* a predicted trajectory as ``.npz`` (``angles`` or ``frames`` ``(T, M)``, ``motor_names`` or
  ``names``, optional ``fps``) or ``.csv`` (a header of motor names, optionally a first
  ``time`` column in seconds, one row per frame, degrees).
"""
from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import DataError
from rehabgp.robots.spec import RobotSpec

__all__ = ["load_input", "load_npz", "load_csv", "to_robot_recording"]


def load_npz(path: str | os.PathLike, fps: float = 30.0) -> Recording:
    try:
        with np.load(path, allow_pickle=False) as z:
            keys = set(z.files)
            arr_key = next((k for k in ("angles", "frames", "trajectory") if k in keys), None)
            name_key = next((k for k in ("motor_names", "names", "motors") if k in keys), None)
            if arr_key is None or name_key is None:
                raise DataError(f"expected arrays 'angles' (or 'frames') and 'motor_names' (or 'names'), "
                                f"got {sorted(keys)}", path)
            frames = np.asarray(z[arr_key], dtype=np.float64)
            names = [str(n) for n in z[name_key].tolist()]
            rate = float(z["fps"]) if "fps" in keys else float(fps)
    except (OSError, ValueError) as exc:
        raise DataError(f"not a readable .npz file: {exc}", path) from exc
    kind = "skeleton" if frames.ndim == 3 else "robot"
    return Recording(frames, rate, names, kind=kind, metadata={"source": str(path)})


def load_csv(path: str | os.PathLike, fps: float = 30.0) -> Recording:
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"cannot read the file: {exc}", path) from exc
    if len(rows) < 2:
        raise DataError("expected a header of motor names and at least one row of angles", path)
    header = [h.strip() for h in rows[0]]
    try:
        values = np.array([[float(c) for c in r] for r in rows[1:]], dtype=np.float64)
    except ValueError as exc:
        raise DataError(f"a non-numeric value: {exc}", path) from exc
    if values.shape[1] != len(header):
        raise DataError(f"{len(header)} columns in the header, {values.shape[1]} in the rows", path)
    rate = float(fps)
    if header[0].lower() in ("time", "t", "seconds", "timestamp"):
        t = values[:, 0]
        if len(t) >= 2:
            dt = float(np.median(np.diff(t)))
            if not dt > 0:
                raise DataError("the time column must increase", path)
            rate = 1.0 / dt
        header, values = header[1:], values[:, 1:]
    return Recording(values, rate, header, kind="robot", metadata={"source": str(path)})


def load_input(path: str | os.PathLike, exo_fps: float = 30.0, fps: float = 30.0) -> Recording:
    """The recording in ``path`` (robot or skeleton), whatever its supported format."""
    p = Path(path)
    if p.is_dir():
        raise DataError("a folder, not a file: expected one recording or trajectory", path)
    if not p.is_file():
        raise DataError("no such file", path)
    ext = p.suffix.lower()
    if ext == ".npz":
        return load_npz(p, fps)
    if ext == ".csv":
        return load_csv(p, fps)
    from rehabgp.data.loaders import detect_modality, load_recording

    modality = detect_modality(p)
    kwargs = {"fps": exo_fps} if modality == "exo" else {}
    return load_recording(p, **kwargs)


def to_robot_recording(recording: Recording, spec: RobotSpec) -> tuple[Recording, Recording | None]:
    """``(robot recording, skeleton or None)``: a skeleton is retargeted with the robot's retargeting."""
    if recording.kind == "robot":
        return recording, None
    if spec.retarget is None:
        raise DataError(f"robot {spec.name!r} has no retargeting: it cannot replay a skeleton recording",
                        recording.metadata.get("source"))
    from rehabgp.data.pairing import _takes_space
    from rehabgp.spaces.registry import space_of_recording

    space = space_of_recording(recording)  # the sensor that wrote it: a retargeting reads any sensor's roles
    if space is not None and _takes_space(spec.retarget):
        angles = np.asarray(spec.retarget(recording, space=space), dtype=np.float64)
    else:
        angles = np.asarray(spec.retarget(recording), dtype=np.float64)
    meta = dict(recording.metadata)
    meta["retargeted_from"] = meta.get("source")
    return Recording(angles, recording.fps, list(spec.motor_names), kind="robot", metadata=meta), recording
