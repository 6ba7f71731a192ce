"""What the pose-estimation JSON formats share: the coordinates a joint has in ``positions``."""
from __future__ import annotations

from typing import Any

__all__ = ["positions_width"]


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
