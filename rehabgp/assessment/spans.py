"""Frame-score smoothing and the time spans of an out-of-bound part."""
from __future__ import annotations

import numpy as np

__all__ = ["smooth", "runs", "error_spans"]


def smooth(values: np.ndarray, width: int) -> np.ndarray:
    """Centred moving average over ``width`` frames (shorter at the ends)."""
    if width <= 1 or values.shape[0] < 2:
        return np.asarray(values, dtype=np.float64)
    kernel = np.ones(min(int(width), values.shape[0]))  # "same" would return max(T, width) values
    total = np.convolve(values, kernel, mode="same")
    count = np.convolve(np.ones_like(values), kernel, mode="same")
    return total / count


def runs(mask: np.ndarray, gap: int) -> list[tuple[int, int]]:
    """``[(first, last)]`` frame runs of a bool mask, runs at most ``gap`` frames apart merged."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    out = [[int(idx[0]), int(idx[0])]]
    for i in idx[1:]:
        if i - out[-1][1] <= gap + 1:
            out[-1][1] = int(i)
        else:
            out.append([int(i), int(i)])
    return [(a, b) for a, b in out]


def error_spans(scores: np.ndarray, threshold: float, gap: int, fraction: float = 0.25, floor: float = 0.5
                ) -> list[tuple[int, int]]:
    """The spans of an error in one part's (calibrated) frame scores: each run above ``threshold``, widened on
    both sides while the score stays above ``fraction`` of the run's peak and ``floor`` times the threshold
    (an error lasts beyond the frames where it is largest: the threshold alone marks only its peak), then runs
    at most ``gap`` frames apart merged.

    ``fraction=0.25`` is where the deviation is half its largest size (the scores are squared deviations);
    ``fraction=1`` or ``floor=1`` keeps the runs above the threshold only.
    """
    scores = np.asarray(scores, dtype=np.float64)
    keep = np.zeros(scores.shape[0], dtype=bool)
    for a, b in runs(scores > threshold, 0):
        level = max(fraction * float(scores[a:b + 1].max()), floor * threshold)
        inside = scores > level
        while a > 0 and inside[a - 1]:
            a -= 1
        while b < scores.shape[0] - 1 and inside[b + 1]:
            b += 1
        keep[a:b + 1] = True
    return runs(keep, gap)
