"""The Vicon/ART sensor (17 targets, metres, z up, 60 Hz), as data.

Body frame: root ``Hips`` (the one pelvis target); the lateral axis runs from ``RightThigh`` to
``LeftThigh`` (the readme lists no hip targets: the thigh targets, 0.36 m apart on the seated KERAAL
subjects and almost static, give the pelvis' left-right direction); vertical +z (the laboratory
frame: z up, x towards the subject's feet, y to the subject's left); scale ``Hips`` -> ``Chest``
(0.31 m on the samples; the head is left out of the chain because the hiding-the-face exercise bends
the neck). Default features: the upper body and the thighs (12 targets, 36 features; the feet and
tibias of a seated subject barely move).

**The file.** Vicon/ART target text files (KERAAL ``vicon/*.txt``).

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

from rehabgp.data._common import finish_skeleton, name_metadata, parse_row, read_rows
from rehabgp.data.recording import Recording, RecordingFormat
from rehabgp.spaces.sensor import SensorSpec, sensor_space_class

__all__ = ["VICON_TARGETS", "VICON_FPS", "load_vicon", "parse_vicon_frame", "VICON", "ViconSpace"]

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


def parse_vicon_frame(line: str, source: str | os.PathLike | None = None, lineno: int | None = None) -> np.ndarray:
    """The ``(17, 3)`` target positions (metres) of one frame line, as :func:`load_vicon` reads them."""
    return parse_row(line, _LAYOUT, source, lineno).reshape(len(VICON_TARGETS), 7)[:, :3] / 1000.0


VICON = SensorSpec(
    name="vicon",
    joints=tuple(VICON_TARGETS),
    root="Hips", left_hip="LeftThigh", right_hip="RightThigh",
    trunk_chain=("Hips", "Chest"),
    up=(0.0, 0.0, 1.0),
    nominal_scale=0.31,
    feature_joints=("Chest", "Head", "LeftShoulder", "LeftArm", "LeftForearm", "LeftHand",
                    "RightShoulder", "RightArm", "RightForearm", "RightHand", "LeftThigh", "RightThigh"),
    body_parts={
        "left_arm": ["LeftShoulder", "LeftArm", "LeftForearm", "LeftHand"],
        "right_arm": ["RightShoulder", "RightArm", "RightForearm", "RightHand"],
        "spine": ["Chest", "Head", "LeftShoulder", "RightShoulder"],
    },
    # targets sit on the segments: the arm target mid-humerus, the forearm target mid-forearm; the
    # shoulder -> forearm and forearm -> hand directions stand for the upper arm and the forearm
    joint_roles={"root": "Hips", "spine_top": "Chest", "head": "Head",
                 **{f"{role}_{side.lower()}": f"{side}{target}" for side in ("Left", "Right")
                    for role, target in (("shoulder", "Shoulder"), ("elbow", "Forearm"), ("wrist", "Hand"))}},
    max_gap=30,
    # the "bones" between segment targets change length as the joints bend: a length check would flag
    # correct frames as tracking errors (it moved the KERAAL Vicon retargeting row from 28.6 / 47.2 to 28.8 / 48.7)
    bone_tolerance=None,
    formats=(RecordingFormat("vicon", load_vicon, "Vicon text (119 values a line)", text_widths=(119,),
                             name_tokens=("Vicon",), parse_line=parse_vicon_frame, fps=VICON_FPS),),
)

#: ``SensorSpace("vicon", ...)`` as a class, for model files that name it
ViconSpace = sensor_space_class("ViconSpace", VICON, "The Vicon space: :class:`SensorSpace` of :data:`VICON`.")
