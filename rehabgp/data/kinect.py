"""Kinect v2 skeleton text files (KERAAL ``kinect/*.txt``).

One line per frame, whitespace separated: the 25 joints of
:data:`KINECT_V2_JOINTS` in order, each as
``x y z qx qy qz qw`` (175 values: positions in metres in the camera frame, y up,
z away from the camera; global orientation quaternions) or as ``x y z`` only
(75 values). 30 frames per second. The SDK reports an untracked joint as an
all-zero position, and the end joints' (:data:`KINECT_V2_END_JOINTS`) orientations
as all-zero quaternions: those are masked as NaN in ``Recording.orientations``,
never treated as data. CRLF line ends and trailing blanks are accepted.
"""
from __future__ import annotations

import math
import os

import numpy as np

from rehabgp.data._common import finish_skeleton, name_metadata, parse_row, read_rows
from rehabgp.data.recording import Recording
from rehabgp.errors import DataError
from rehabgp.io import atomic_write_text

__all__ = ["KINECT_V2_JOINTS", "KINECT_V2_END_JOINTS", "KINECT_FPS", "parse_kinect_line", "parse_kinect_frame",
           "load_kinect", "save_kinect"]

KINECT_FPS = 30.0
#: the 25 joints of a Kinect v2 skeleton, in file order
KINECT_V2_JOINTS = [
    "SpineBase", "SpineMid", "Neck", "Head",
    "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
    "ShoulderRight", "ElbowRight", "WristRight", "HandRight",
    "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
    "HipRight", "KneeRight", "AnkleRight", "FootRight",
    "SpineShoulder", "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight",
]
#: joints whose orientation the Kinect SDK always reports as a zero quaternion
KINECT_V2_END_JOINTS = ["Head", "FootLeft", "FootRight", "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight"]
_N_JOINTS = 25
_LAYOUTS = {_N_JOINTS * 7: "25 joints x x y z qx qy qz qw", _N_JOINTS * 3: "25 joints x x y z"}


def _joints() -> tuple[list[str], list[str]]:
    return list(KINECT_V2_JOINTS), list(KINECT_V2_END_JOINTS)


def parse_kinect_line(line: str, source: str | os.PathLike | None = None,
                      lineno: int | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """Parse one frame line.

    :param line: the text of the line (its end-of-line characters are ignored).
    :param source: the file name, for error messages.
    :param lineno: the 1-based line number, for error messages.
    :returns: ``(positions (25, 3), orientations (25, 4) or None)``; positions keep the
        file's zeros (untracked joints) and NaNs; orientations are raw.
    """
    values = parse_row(line, _LAYOUTS, source, lineno)
    n = values.size
    if n == _N_JOINTS * 7:
        table = values.reshape(_N_JOINTS, 7)
        return table[:, :3].copy(), table[:, 3:].copy()
    return values.reshape(_N_JOINTS, 3), None


def parse_kinect_frame(line: str, source: str | os.PathLike | None = None, lineno: int | None = None) -> np.ndarray:
    """The ``(25, 3)`` joint positions (metres) of one frame line (see :func:`parse_kinect_line`)."""
    return parse_kinect_line(line, source, lineno)[0]


def _mask_orientations(orientations: np.ndarray, end_idx: list[int]) -> np.ndarray:
    out = orientations.copy()
    out[:, end_idx] = np.nan
    out[np.all(out == 0.0, axis=-1)] = np.nan
    return out


def load_kinect(path: str | os.PathLike, fps: float = KINECT_FPS, repair: bool = True, max_gap: int = 15,
                min_frames: int = 10) -> Recording:
    """Load a Kinect v2 text file as a skeleton :class:`Recording`.

    :param path: the file.
    :param fps: its frame rate (the Kinect's 30 Hz).
    :param repair: interpolate untracked joints (all-zero positions) and NaNs over gaps of at
        most ``max_gap`` frames, dropping frames with longer gaps; the counts go to
        ``metadata["repair"]`` and a logging warning.
    :param max_gap: longest gap (frames) that is interpolated.
    :param min_frames: fewest usable frames accepted.
    :raises DataError: a line with the wrong number of values, a non-numeric value, a truncated
        last line, an empty file, or too few usable frames.
    """
    names, ends = _joints()
    table = read_rows(path, _LAYOUTS)
    if table.shape[1] == _N_JOINTS * 7:
        table = table.reshape(-1, _N_JOINTS, 7)
        frames = table[:, :, :3]
        ori_arr = _mask_orientations(table[:, :, 3:], [names.index(j) for j in ends])
    else:
        frames = table.reshape(-1, _N_JOINTS, 3)
        ori_arr = None
    meta = name_metadata(path, "kinect")
    meta["units"] = "m"
    meta["up"] = [0.0, 1.0, 0.0]
    return finish_skeleton(frames, names, fps, path, meta, repair=repair, max_gap=max_gap, min_frames=min_frames,
                           orientations=ori_arr)


def _fmt(x: float) -> str:
    return "0.000000" if not math.isfinite(x) else f"{x:.6f}"


def save_kinect(recording: Recording, path: str | os.PathLike, overwrite: bool = False,
                orientations: bool | None = None) -> os.PathLike:
    """Write a Kinect v2 skeleton recording in the KERAAL text format (atomically).

    NaN positions and masked (NaN) orientations are written as zeros, the Kinect's
    convention for untracked joints and end-joint orientations.

    :param recording: a skeleton recording holding the 25 Kinect v2 joints (any order).
    :param path: the output file.
    :param overwrite: replace an existing file.
    :param orientations: write quaternions (175 values per line); default: when the
        recording has orientations.
    :raises OutputExistsError: the file exists and ``overwrite`` is false.
    """
    names, _ = _joints()
    if recording.kind != "skeleton":
        raise DataError(f"a Kinect file holds a skeleton recording, not a {recording.kind} one",
                        recording.metadata.get("source"))
    missing = [j for j in names if j not in recording.names]
    if missing:
        raise DataError(f"a Kinect v2 file needs all 25 joints; the recording lacks {missing}",
                        recording.metadata.get("source"))
    rec = recording.select(names)
    write_ori = rec.orientations is not None if orientations is None else bool(orientations)
    if write_ori and rec.orientations is None:
        raise DataError("orientations asked for but the recording has none", recording.metadata.get("source"))
    rows = []
    for t in range(rec.n_frames):
        if write_ori:
            table = np.concatenate([rec.frames[t], rec.orientations[t]], axis=1)
        else:
            table = rec.frames[t]
        rows.append(" ".join(_fmt(v) for v in table.ravel()))
    return atomic_write_text(path, "\n".join(rows) + "\n", overwrite=overwrite)
