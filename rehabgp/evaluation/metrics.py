"""Error measures of robot motions against ground truth, as the paper reports them."""
from __future__ import annotations

import numpy as np

from rehabgp.errors import DataError
from rehabgp.motion.alignment import resample

__all__ = ["rmse", "normalised_rmse", "motion_spread", "resample_to", "time_normalised_mean", "sample_rmse_stats"]


def _pair(pred: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pred, truth = np.asarray(pred, dtype=np.float64), np.asarray(truth, dtype=np.float64)
    if pred.shape != truth.shape:
        raise DataError(f"prediction {pred.shape} and ground truth {truth.shape} differ in shape")
    return pred, truth


def rmse(pred: np.ndarray, truth: np.ndarray) -> float:
    """Root mean squared error over every frame and motor (degrees for robot angles)."""
    pred, truth = _pair(pred, truth)
    return float(np.sqrt(np.mean((pred - truth) ** 2)))


def motion_spread(truth: np.ndarray) -> float:
    """The mean over motors of each motor's standard deviation over time."""
    return float(np.mean(np.std(np.asarray(truth, dtype=np.float64), axis=0)))


def normalised_rmse(pred: np.ndarray, truth: np.ndarray) -> float:
    """RMSE divided by :func:`motion_spread` of the ground truth (the paper's normalised RMSE)."""
    spread = motion_spread(truth)
    if spread <= 0:
        raise DataError("the ground truth does not move: its normalised RMSE is undefined")
    return rmse(pred, truth) / spread


def resample_to(array: np.ndarray, n: int) -> np.ndarray:
    """Linear time normalisation of ``(T, D)`` to ``(n, D)`` frames (:func:`rehabgp.motion.resample`)."""
    array = np.asarray(array, dtype=np.float64)
    if array.ndim != 2:
        raise DataError(f"resample_to expects (T, D) frames, got shape {array.shape}")
    return resample(array, n)


def time_normalised_mean(sequences: list[np.ndarray], n: int) -> np.ndarray:
    """The frame-wise mean of ``(T_i, D)`` sequences, each linearly time-normalised to ``n`` frames."""
    return np.mean([resample_to(seq, n) for seq in sequences], axis=0)


def sample_rmse_stats(samples: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """Mean and standard deviation over sampled sequences ``(S, T, D)`` of their RMSE to ``truth``."""
    values = np.array([rmse(s, truth) for s in samples])
    return float(values.mean()), float(values.std())
