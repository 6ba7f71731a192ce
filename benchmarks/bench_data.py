"""Benchmark data: the embedded synthetic KERAAL-like data set, encoded as the project trains on it.

Everything is deterministic (seeded) so that two runs, or two libraries, see identical arrays.
"""
from __future__ import annotations

import functools
from typing import Any

import numpy as np

__all__ = ["compose_config", "end_to_end", "paired_arrays", "single_view", "tanh_curves", "evenly",
           "single_view_held_out", "tanh_curves_held_out"]


def compose_config(name: str = "train", overrides: list[str] | None = None) -> Any:
    """The composed Hydra config of a rehabgp command (no run directory is created)."""
    from hydra import compose, initialize_config_module

    from rehabgp.schema import register

    register(name)
    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        return compose(name, overrides=list(overrides or []))


@functools.lru_cache(maxsize=8)
def paired_arrays(n_train_reps: int = 3, seed: int = 0, split: str = "train") -> tuple[np.ndarray, np.ndarray]:
    """Every therapist frame of a split of the synthetic data set: human features ``(N, 54)``, robot angles
    ``(N, 13)`` (about 930 training frames per training repetition)."""
    from rehabgp.data.datasets import select, training_arrays
    from rehabgp.workflow import build_human_space, build_robot_space, build_source

    cfg = compose_config("train", [f"data.n_train_reps={n_train_reps}", f"seed={seed}"])
    human_space, robot_space = build_human_space(cfg.sensor), build_robot_space(cfg.robot)
    seqs = select(build_source(cfg.data).sequences(), role="therapist", split=split)
    H, R = training_arrays(seqs, human_space, robot_space, stride=1)
    return H, R


def body_part_data(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``n`` paired training frames (evenly spaced over enough synthetic repetitions)."""
    reps = max(3, int(np.ceil(n / 900)))
    H, R = paired_arrays(reps, seed)
    idx = evenly(H.shape[0], n)
    return H[idx], R[idx]


def test_data(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The therapist's held-out test frames of the default data set (other repetitions, same exercises)."""
    return paired_arrays(3, seed, "test")


def trained_model(H: np.ndarray, R: np.ndarray, model_overrides: dict[str, Any] | None = None) -> Any:
    """A :class:`~rehabgp.workflow.TrainedModel` of the default three-part config fitted on ``(H, R)``."""
    from rehabgp.workflow import TrainedModel, build_human_space, build_model, build_robot_space

    overrides = [f"++model.{k}={'null' if v is None else v}" for k, v in (model_overrides or {}).items()]
    cfg = compose_config("train", overrides + ["progress=false"])
    human_space, robot_space = build_human_space(cfg.sensor), build_robot_space(cfg.robot)
    model = build_model(cfg, human_space, robot_space)
    model.fit(H, R)
    return TrainedModel(model, human_space, robot_space, {})


def evenly(n_total: int, n: int) -> np.ndarray:
    """``n`` evenly spaced row indices out of ``n_total`` (all of them, repeated cyclically, if ``n > n_total``)."""
    if n <= n_total:
        return np.linspace(0, n_total - 1, n).round().astype(int)
    return np.arange(n) % n_total


def _standardise(Y: np.ndarray, like: np.ndarray) -> np.ndarray:
    """``Y`` centred and scaled by ``like``'s mean and single scale (a view's standardisation)."""
    return (Y - like.mean(0)) / np.sqrt((like.std(0, ddof=1) ** 2).mean())


def _single_view_raw(n: int, dim: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`single_view`'s frames before standardisation, and every frame of the held-out repetitions."""
    reps = max(3, int(np.ceil(n / 900)))
    H, R = paired_arrays(reps, seed)
    Y = np.concatenate([H, R / 45.0], axis=1)
    cols = np.sort(np.argsort(-Y.var(0))[:dim])
    Ht, Rt = paired_arrays(3, seed, "test")
    return Y[evenly(Y.shape[0], n)][:, cols], np.concatenate([Ht, Rt / 45.0], axis=1)[:, cols]


def single_view(n: int, dim: int = 49, seed: int = 0) -> np.ndarray:
    """``(n, dim)`` rows for the single-view comparison with GPy: the ``dim`` highest-variance columns of the
    human features plus robot angles (67 columns), ``n`` frames evenly spaced over the recordings, standardised
    (centred, one scale for the whole view, as rehabgp's ``standardise: view``) so that both libraries fit the
    very same numbers."""
    Y, _ = _single_view_raw(n, dim, seed)
    return _standardise(Y, Y)


def single_view_held_out(n: int, dim: int = 49, seed: int = 0) -> np.ndarray:
    """The held-out frames of :func:`single_view`'s data: every frame of the therapist's test repetitions, the same
    columns, standardised with the training frames' statistics."""
    Y, Yt = _single_view_raw(n, dim, seed)
    return _standardise(Yt, Y)


def _curves(t1: np.ndarray, t2: np.ndarray) -> np.ndarray:
    return np.concatenate([np.stack([np.cos(3 * np.pi * t1), np.sin(2 * np.pi * t1)], 1),
                           np.stack([1.5 + 0.5 * np.sin(4 * np.pi * t2), 2.0 * t2 - 1.0], 1)])


def _tanh_curves_raw(n: int, dim: int, seed: int, noise: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`tanh_curves`'s rows before standardisation, and rows half-way between them (fresh noise)."""
    rng = np.random.default_rng(seed)
    t1, t2 = np.linspace(0.0, 1.0, n // 2), np.linspace(0.0, 1.0, n - n // 2)
    A, c = rng.normal(size=(2, dim)), rng.normal(scale=0.5, size=dim)
    F = np.tanh(_curves(t1, t2) @ A + c)
    Y = F + noise * F.std(0) * rng.normal(size=F.shape)
    Ft = np.tanh(_curves(0.5 * (t1[1:] + t1[:-1]), 0.5 * (t2[1:] + t2[:-1])) @ A + c)
    return Y, Ft + noise * F.std(0) * np.random.default_rng(seed + 104729).normal(size=Ft.shape)


def tanh_curves(n: int, dim: int = 49, seed: int = 0, noise: float = 0.05) -> np.ndarray:
    """A second single-view data set, of another shape than :func:`single_view`'s: two smooth latent curves (half
    the rows each, a Lissajous loop and an S-shaped stroke beside it) mapped to ``dim`` columns through ``tanh`` of a
    random linear map, plus 5 % Gaussian noise per column, standardised as :func:`single_view`."""
    Y, _ = _tanh_curves_raw(n, dim, seed, noise)
    return _standardise(Y, Y)


def tanh_curves_held_out(n: int, dim: int = 49, seed: int = 0, noise: float = 0.05) -> np.ndarray:
    """Held-out rows of :func:`tanh_curves`'s data: the same curves and map, half-way between the training points,
    with fresh noise, standardised with the training rows' statistics."""
    Y, Yt = _tanh_curves_raw(n, dim, seed, noise)
    return _standardise(Yt, Y)


def test_frames(seed: int = 0) -> tuple[list[np.ndarray], list[str]]:
    """Kinect joint positions ``(T, 25, 3)`` of the therapist's test recordings (in the sensor's joint order),
    and the same frames as Kinect text lines."""
    from rehabgp.data.datasets import select
    from rehabgp.data.kinect import save_kinect
    from rehabgp.spaces.kinect import KINECT_V2_JOINTS
    from rehabgp.workflow import build_source
    import tempfile
    import os

    cfg = compose_config("train", [f"seed={seed}"])
    frames, lines = [], []
    for seq in select(build_source(cfg.data).sequences(), role="therapist", split="test"):
        rec = seq.human
        order = [rec.names.index(j) for j in KINECT_V2_JOINTS]
        frames.append(rec.frames[:, order])
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "rec.txt")
            save_kinect(rec, path)
            with open(path, encoding="utf-8") as fh:
                lines.extend(ln for ln in fh.read().splitlines() if ln.strip())
    return frames, lines


def end_to_end(repetitions: list[Any], seconds: float) -> Any:
    """One skeleton :class:`~rehabgp.data.recording.Recording` of ``seconds``: the repetitions' human frames laid end
    to end, in turn, as often as it takes (``repetitions``: synthetic sequences, e.g. ``error_repetitions``)."""
    from rehabgp.data.recording import Recording

    first = repetitions[0].human
    frames, n = [], int(round(seconds * first.fps))
    while sum(len(f) for f in frames) < n:
        frames.append(repetitions[len(frames) % len(repetitions)].human.frames)
    return Recording(np.concatenate(frames)[:n], first.fps, first.names, kind="skeleton",
                     metadata={"source": "benchmark"})
