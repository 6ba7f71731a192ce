"""Repair of skeleton recordings: untracked joints (reported as zeros) and NaNs."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rehabgp.errors import DataError

__all__ = ["RepairReport", "missing_mask", "repair_gaps"]


@dataclass
class RepairReport:
    """What :func:`repair_gaps` changed.

    :param n_missing: joint samples (frame, joint) found missing.
    :param n_repaired: of those, filled by interpolation over short gaps.
    :param n_frames_dropped: frames removed because a gap was too long to fill.
    """

    n_missing: int = 0
    n_repaired: int = 0
    n_frames_dropped: int = 0

    def __str__(self) -> str:
        return (f"{self.n_missing} missing joint samples, {self.n_repaired} interpolated, "
                f"{self.n_frames_dropped} frames dropped")


def missing_mask(frames: np.ndarray) -> np.ndarray:
    """``(T, J)`` True where a joint is untracked: all-zero position or any NaN/inf."""
    frames = np.asarray(frames, dtype=np.float64)
    zero = np.all(frames == 0.0, axis=-1)
    bad = ~np.all(np.isfinite(frames), axis=-1)
    return zero | bad


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Start/stop index pairs of the True runs of a 1-D boolean array."""
    padded = np.concatenate([[False], mask, [False]])
    diff = np.diff(padded.astype(np.int8))
    return list(zip(np.flatnonzero(diff == 1), np.flatnonzero(diff == -1)))


def repair_gaps(frames: np.ndarray, max_gap: int = 15, min_frames: int = 10,
                source: str | None = None) -> tuple[np.ndarray, np.ndarray, RepairReport]:
    """Fill untracked joints by linear interpolation over gaps of at most ``max_gap`` frames.

    Frames that still hold a missing joint afterwards (long gaps, or gaps at the ends
    longer than ``max_gap``) are dropped. Gaps touching an end are filled with the
    nearest valid value.

    :param frames: ``(T, J, 3)`` positions.
    :param max_gap: longest run of missing frames (per joint) that is interpolated.
    :param min_frames: fewest usable frames a sequence may keep.
    :param source: file name for error messages.
    :returns: ``(repaired frames, kept frame indices, report)``.
    """
    frames = np.array(frames, dtype=np.float64, copy=True)
    if frames.ndim != 3 or frames.shape[-1] != 3:
        raise DataError(f"expected (frames, joints, 3) positions, got shape {frames.shape}", source)
    mask = missing_mask(frames)
    report = RepairReport(n_missing=int(mask.sum()))
    T = frames.shape[0]
    still_missing = np.zeros_like(mask)
    t = np.arange(T)
    for j in range(frames.shape[1]):
        m = mask[:, j]
        if not m.any():
            continue
        valid = ~m
        if not valid.any():
            still_missing[:, j] = True
            continue
        for start, stop in _runs(m):
            if stop - start > max_gap:
                still_missing[start:stop, j] = True
        fill = m & ~still_missing[:, j]
        for axis in range(3):
            frames[fill, j, axis] = np.interp(t[fill], t[valid], frames[valid, j, axis])
        report.n_repaired += int(fill.sum())
    keep = ~still_missing.any(axis=1)
    report.n_frames_dropped = int((~keep).sum())
    kept = np.flatnonzero(keep)
    if kept.size < min_frames:
        raise DataError(
            f"only {kept.size} usable frames after repairing untracked joints (need at least {min_frames})",
            source,
        )
    return frames[kept], kept, report
