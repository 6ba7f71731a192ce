"""What the pose-estimation JSON formats (BlazePose, OpenPose) share: their detection and their metadata."""
from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np

from rehabgp.data._common import finish_skeleton, name_metadata
from rehabgp.data.recording import Recording

__all__ = ["positions_width", "image_skeleton"]


def positions_width(doc: Any) -> int | None:
    """Coordinates per joint of the first non-empty frame of ``{"positions": {frame: {joint: [..]}}}``
    (``None``: no such object, or a pypot Move, whose ``framerate`` says so)."""
    positions = doc.get("positions") if isinstance(doc, dict) and "framerate" not in doc else None
    if isinstance(positions, dict):
        for frame in positions.values():
            if isinstance(frame, dict) and frame:
                coords = next(iter(frame.values()))
                return len(coords) if isinstance(coords, list) else None
    return None


def image_skeleton(frames: np.ndarray, names: Sequence[str], fps: float, path: str | os.PathLike, modality: str,
                   aspect: float, repair: bool, max_gap: int, min_frames: int, joints: Sequence[str] | None,
                   **facts: Any) -> Recording:
    """The skeleton recording of ``(T, J, 3)`` image-coordinate frames (y down), its metadata and repair."""
    meta = name_metadata(path, modality)
    meta["units"] = "normalised image coordinates"
    meta["up"] = [0.0, -1.0, 0.0]
    meta.update(facts)
    meta["aspect"] = float(aspect)
    return finish_skeleton(frames, list(names), fps, path, meta, repair=repair, max_gap=max_gap,
                           min_frames=min_frames, joints=joints)
