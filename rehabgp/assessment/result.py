"""One repetition's assessment: the verdict, the scores per part and frame, the segments (the report's keys)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Assessment"]


@dataclass
class Assessment:
    """One repetition's assessment (the report's keys; :meth:`to_dict`)."""

    exercise: str
    fps: float
    score: float
    threshold: float
    body_parts: dict[str, float]
    body_part: str | None
    error: str | None
    segments: list[dict[str, Any]]
    frame_scores: dict[str, np.ndarray] = field(repr=False)
    input: str = ""
    worst_frame: int = 0
    #: each part's threshold in the strategy's raw units (a part is out of bounds where its smoothed raw score
    #: exceeds it; the calibrated scores are the raw ones over it, times ``threshold``)
    part_thresholds: dict[str, float] = field(default_factory=dict)
    #: each frame score's frame in the recording's file (``None``: frame ``t`` is the file's frame ``t``); where the
    #: loader dropped frames the segments' times are on the file's clock all the same
    frames: np.ndarray | None = field(default=None, repr=False)

    @property
    def label(self) -> str:
        return "incorrect" if self.score > self.threshold else "correct"

    def mask(self, n_frames: int | None = None) -> np.ndarray:
        """``(T,)`` bool: the frames inside a segment of any part."""
        T = n_frames or (len(next(iter(self.frame_scores.values()))) if self.frames is None
                         else int(self.frames[-1]) + 1)
        out = np.zeros(T, dtype=bool)
        for s in self.segments:
            out[int(round(s["start_s"] * self.fps)):int(round(s["end_s"] * self.fps))] = True
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"input": self.input, "exercise": self.exercise, "fps": float(self.fps), "label": self.label,
                "score": float(self.score), "threshold": float(self.threshold),
                "part_thresholds": {p: float(v) for p, v in self.part_thresholds.items()},
                "body_parts": {p: float(v) for p, v in self.body_parts.items()}, "body_part": self.body_part,
                "error": self.error, "segments": [dict(s) for s in self.segments],
                "frame_scores": {p: [round(float(v), 6) for v in s] for p, s in self.frame_scores.items()},
                **({} if self.frames is None else {"frame_index": [int(i) for i in self.frames]})}

    @property
    def times(self) -> np.ndarray:
        """Seconds of each frame score on the recording's own clock."""
        T = len(next(iter(self.frame_scores.values())))
        return (np.arange(T) if self.frames is None else np.asarray(self.frames)) / self.fps
