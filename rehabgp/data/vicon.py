"""Vicon/ART target text files (KERAAL ``vicon/*.txt``).

One line per frame of 17 targets x ``x y z qx qy qz qw`` (119 values): global
positions in millimetres (converted to metres here) and global orientation
quaternions, in the order of :data:`VICON_TARGETS` (the readme's target list,
written in CamelCase). The laboratory frame is z up, x forward (towards the
seated subject's feet) and y to the subject's left. The readme gives no frame
rate; the samples are 60 Hz (each Vicon file lines up with the Kinect file of
the same trial, at 30 Hz, with twice its frames and a correlation of 0.997).
Some files end their lines with CRLF and a trailing blank, some not: both load.
"""
from __future__ import annotations

import os

import numpy as np

from rehabgp.data._common import finish_skeleton, name_metadata, read_rows
from rehabgp.data.recording import Recording

__all__ = ["VICON_TARGETS", "VICON_FPS", "load_vicon"]

#: the 17 ART targets, in file order (readme section 1.1)
VICON_TARGETS = [
    "RightForearm", "LeftForearm", "RightArm", "LeftArm", "Chest",
    "RightThigh", "LeftThigh", "RightShoulder", "LeftShoulder",
    "RightHand", "LeftHand", "RightFoot", "LeftFoot",
    "Hips", "Head", "RightTibia", "LeftTibia",
]
VICON_FPS = 60.0
_LAYOUT = {len(VICON_TARGETS) * 7: "17 targets x x y z qx qy qz qw"}


def load_vicon(path: str | os.PathLike, fps: float = VICON_FPS, repair: bool = True, max_gap: int = 30,
               min_frames: int = 10) -> Recording:
    """Load a Vicon text file as a skeleton :class:`Recording` (metres, z up).

    :param path: the file.
    :param fps: its frame rate (60 Hz in KERAAL).
    :param repair: interpolate lost targets (all-zero positions or NaN) over gaps of at most
        ``max_gap`` frames (counts in ``metadata["repair"]``).
    :param max_gap: longest gap (frames; 0.5 s at 60 Hz) that is interpolated.
    :param min_frames: fewest usable frames accepted.
    :raises DataError: a malformed line (its number named), an empty file, too few frames.
    """
    table = read_rows(path, _LAYOUT).reshape(-1, len(VICON_TARGETS), 7)
    frames = table[:, :, :3] / 1000.0
    orientations = table[:, :, 3:].copy()
    orientations[np.all(orientations == 0.0, axis=-1)] = np.nan
    meta = name_metadata(path, "vicon")
    meta["units"] = "m"
    meta["up"] = [0.0, 0.0, 1.0]
    return finish_skeleton(frames, VICON_TARGETS, fps, path, meta, repair=repair, max_gap=max_gap,
                           min_frames=min_frames, orientations=orientations)
