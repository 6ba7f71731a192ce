"""Temporal alignment of demonstrations: linear time normalisation and dynamic time warping."""
from __future__ import annotations

from typing import Iterable

import numpy as np
from scipy.spatial.distance import cdist

from rehabgp.errors import ConfigError, DataError

__all__ = ["resample", "dtw", "dtw_align", "align_demonstrations", "ALIGNMENT_METHODS"]

#: the ``method`` choices of :func:`align_demonstrations`
ALIGNMENT_METHODS = ("resample", "dtw", "dtw_mean")


def _as_frames(traj: object, name: str = "trajectory") -> np.ndarray:
    """(T, Q) float64 frames; a (T,) sequence becomes (T, 1)."""
    try:
        a = np.asarray(traj, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{name} must be a numeric array: {exc}") from None
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise DataError(f"{name} must be (T, Q) or (T,), got shape {a.shape}")
    if a.shape[0] == 0 or a.shape[1] == 0:
        raise DataError(f"{name} is empty, shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise DataError(f"{name} contains NaN or infinite values")
    return a


def _as_trajectories(trajs: Iterable[object]) -> list[np.ndarray]:
    """Checked (T_i, Q) arrays of one common Q."""
    if isinstance(trajs, np.ndarray) and trajs.ndim < 3:
        raise DataError(f"expected a list of (T_i, Q) trajectories, got one array of shape {trajs.shape}")
    out = [_as_frames(t, name=f"trajectory {i}") for i, t in enumerate(trajs)]
    if not out:
        raise DataError("no trajectories given")
    dims = {t.shape[1] for t in out}
    if len(dims) > 1:
        raise DataError(f"trajectories have different frame dimensions: {sorted(dims)}")
    return out


def resample(traj: object, n: int) -> np.ndarray:
    """Linear time normalisation: ``n`` frames evenly spaced over the trajectory's duration.

    The first and last frames are kept exactly; ``n = 1`` gives the first frame.

    :param traj: (T, Q) or (T,).
    :param n: the number of output frames.
    :return: (n, Q), or (n,) for a (T,) input.
    """
    flat = np.ndim(traj) == 1
    a = _as_frames(traj)
    n = int(n)
    if n < 1:
        raise ConfigError(f"resample needs n >= 1, got {n}")
    t = a.shape[0]
    pos = np.linspace(0.0, t - 1.0, n)
    i0 = np.minimum(np.floor(pos).astype(np.intp), t - 1)
    i1 = np.minimum(i0 + 1, t - 1)
    frac = (pos - i0)[:, None]
    out = a[i0] * (1.0 - frac) + a[i1] * frac
    return out[:, 0] if flat else out


def dtw(a: object, b: object, window: int | None = None) -> tuple[float, np.ndarray]:
    """Classic dynamic time warping on the Euclidean distance between frames.

    ``D[i, j] = d(a_i, b_j) + min(D[i-1, j], D[i, j-1], D[i-1, j-1])``, swept by
    anti-diagonals (each depends only on the two before it, so a diagonal is one vector
    operation and the result is exact, with no cumulative-sum rounding).

    :param a: (n, Q) or (n,).
    :param b: (m, Q) or (m,).
    :param window: Sakoe-Chiba half-width: only cells with ``|i - j| <= max(window, |n - m|)``
        are allowed (widened to ``|n - m|`` so a path always exists). ``None``: no band.
    :return: ``(cost, path)``: the summed frame distances along the optimal path and the
        path as an (L, 2) int array of ``(i, j)`` pairs from ``(0, 0)`` to ``(n-1, m-1)``.
    """
    a = _as_frames(a, "a")
    b = _as_frames(b, "b")
    if a.shape[1] != b.shape[1]:
        raise DataError(f"frames of different dimensions: {a.shape[1]} and {b.shape[1]}")
    n, m = a.shape[0], b.shape[0]
    cost = cdist(a, b)
    if window is not None:
        if int(window) < 0:
            raise ConfigError(f"window must be >= 0, got {window}")
        w = max(int(window), abs(n - m))
        i, j = np.indices((n, m))
        cost[np.abs(i - j) > w] = np.inf
    # padded accumulator: acc[i + 1, j + 1] is D[i, j]; flat index of (i, j) is i*(m+1) + j
    acc = np.full((n + 1) * (m + 1), np.inf)
    acc[0] = 0.0
    flat_cost = cost.ravel()
    for d in range(2, n + m + 1):
        i = np.arange(max(1, d - m), min(n, d - 1) + 1)
        idx = i * m + d  # = i*(m+1) + (d - i)
        best = np.minimum(np.minimum(acc[idx - (m + 1)], acc[idx - 1]), acc[idx - (m + 2)])
        acc[idx] = flat_cost[(i - 1) * m + (d - i - 1)] + best
    acc = acc.reshape(n + 1, m + 1)
    # backtrack; ties prefer the diagonal, then a step in a, then in b
    path = [(n - 1, m - 1)]
    i, j = n, m
    while (i, j) != (1, 1):
        steps = ((i - 1, j - 1), (i - 1, j), (i, j - 1))
        i, j = min(steps, key=lambda s: acc[s])
        path.append((i - 1, j - 1))
    return float(acc[n, m]), np.array(path[::-1], dtype=np.intp)


def dtw_align(reference: object, trajectory: object, window: int | None = None) -> np.ndarray:
    """Warp a trajectory onto the reference's timeline by DTW.

    Each reference frame gets the mean of the trajectory frames the optimal path matches it
    with (at least one).

    :param reference: (n, Q).
    :param trajectory: (m, Q).
    :param window: Sakoe-Chiba half-width; see :func:`dtw`.
    :return: (n, Q).
    """
    ref = _as_frames(reference, "reference")
    traj = _as_frames(trajectory, "trajectory")
    return _dtw_matches(ref, traj, window)[0]


def _dtw_matches(reference: np.ndarray, trajectory: np.ndarray, window: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Per reference frame: the mean of the trajectory frames DTW matches it with, and their mean index."""
    _, path = dtw(reference, trajectory, window=window)
    counts = np.bincount(path[:, 0], minlength=reference.shape[0]).astype(np.float64)
    frames = np.zeros_like(reference)
    np.add.at(frames, path[:, 0], trajectory[path[:, 1]])
    index = np.bincount(path[:, 0], weights=path[:, 1].astype(np.float64), minlength=reference.shape[0])
    return frames / counts[:, None], index / counts


def _retime(frames: np.ndarray, times: np.ndarray, n: int) -> np.ndarray:
    """Frames shown at the non-decreasing ``times`` in [0, 1], resampled at ``n`` evenly spaced times."""
    keep = np.r_[True, np.diff(times) > 1e-12]  # repeated times: keep the first frame of each
    grid = np.linspace(0.0, 1.0, n)
    return np.column_stack([np.interp(grid, times[keep], frames[keep, q]) for q in range(frames.shape[1])])


def align_demonstrations(
    trajs: Iterable[object],
    method: str = "resample",
    n: int | None = None,
    window: int | None = None,
    reference: str | int = "medoid",
) -> list[np.ndarray]:
    """Bring demonstrations of unequal lengths to one common length.

    :param trajs: the demonstrations, each (T_i, Q) (or (T_i,), returned as (n, 1)).
    :param method: ``"resample"``: linear time normalisation to ``n`` frames; ``"dtw"``:
        that, then every demonstration is warped onto a reference with :func:`dtw_align`
        (all then follow the reference's timing); ``"dtw_mean"``: warped onto the reference
        likewise, then all re-timed to the demonstrations' mean timing (at each reference
        frame, the mean over demonstrations of the normalised time DTW matched it with), so
        that the movement stages line up without taking one demonstration's speed profile.
    :param n: the common length (default: the median length, rounded).
    :param window: Sakoe-Chiba half-width for ``"dtw"``.
    :param reference: for ``"dtw"``: ``"medoid"`` (the demonstration of least total DTW
        cost to the others; quadratic in their number), ``"first"`` or an index.
    :return: a list of (n, Q) arrays, in input order.
    """
    if method not in ALIGNMENT_METHODS:
        raise ConfigError(f"method must be one of {list(ALIGNMENT_METHODS)}, got {method!r}")
    arrays = _as_trajectories(trajs)
    if n is None:
        n = int(round(float(np.median([t.shape[0] for t in arrays]))))
    out = [resample(t, n) for t in arrays]
    if method == "resample":
        return out
    if reference == "medoid":
        totals = np.zeros(len(out))
        for p in range(len(out)):
            for q in range(p + 1, len(out)):
                c, _ = dtw(out[p], out[q], window=window)
                totals[p] += c
                totals[q] += c
        ref = int(np.argmin(totals))
    elif reference == "first":
        ref = 0
    elif isinstance(reference, (int, np.integer)) and -len(out) <= reference < len(out):
        ref = int(reference) % len(out)
    else:
        raise ConfigError(f"reference must be 'medoid', 'first' or an index below {len(out)}, got {reference!r}")
    if method == "dtw":
        return [t if k == ref else dtw_align(out[ref], t, window=window) for k, t in enumerate(out)]
    matched = [(t, np.arange(n, dtype=np.float64)) if k == ref else _dtw_matches(out[ref], t, window)
               for k, t in enumerate(out)]
    mean_time = np.mean([index for _, index in matched], axis=0) / max(n - 1, 1)
    return [_retime(frames, mean_time, n) for frames, _ in matched]
