"""What a model was trained on, and whether a new recording lies within it.

:func:`training_summary` describes the training data for the model file's metadata (data
source, sensor, exercises, subjects, frame counts). :class:`FeatureDensity` is a
probabilistic-PCA density of the training human features (the standardised features the
model's back constraints read), small enough to be stored in the same metadata (a mean,
``k`` principal directions, their variances and the residual variance). A frame's score is
its negative log density per feature; :meth:`FeatureDensity.assess` calls a recording
*unfamiliar* when more than a fifth of its frames score above the training frames' own 99th
percentile by a margin: the warning of ``rehabgp-predict``.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

import numpy as np

__all__ = ["training_summary", "FeatureDensity", "Familiarity"]

#: a frame is outside when its score exceeds the training 99th percentile by this much (nats per feature)
MARGIN = 1.0
#: a recording is unfamiliar when more than this fraction of its frames are outside (20 times the
#: training frames' own 1 %)
OUTSIDE_FRACTION = 0.2


def training_summary(sequences: Iterable[Any], data_cfg: Mapping[str, Any] | None, sensor: str, stride: int,
                     frames_used: int) -> dict[str, Any]:
    """A JSON-ready description of the training sequences (each with ``exercise``, ``subject``, ``label``...)."""
    seqs = list(sequences)
    data = dict(data_cfg or {})
    target = str(data.get("_target_", ""))
    source = {"class": target}
    for key in ("root", "manifest", "seed"):
        if data.get(key) is not None:
            source[key] = data[key]
    return {
        "source": source,
        "embedded_default": target.endswith("SyntheticSource"),
        "sensor": sensor,
        "roles": sorted({s.role for s in seqs}),
        "exercises": sorted({s.exercise for s in seqs}),
        "labels": dict(sorted(Counter(s.label for s in seqs).items())),
        "subjects": sorted({str(s.subject) for s in seqs}),
        "sequences": len(seqs),
        "frames": int(sum(len(s.human.frames) for s in seqs)),
        "frames_used": int(frames_used),
        "stride": int(stride),
    }


@dataclass
class Familiarity:
    """How a recording's frames score under the training density."""

    frames: int
    outside: int
    threshold: float
    median_score: float

    @property
    def fraction(self) -> float:
        return self.outside / max(self.frames, 1)

    @property
    def unfamiliar(self) -> bool:
        return self.fraction > OUTSIDE_FRACTION


class FeatureDensity:
    """A probabilistic-PCA density of standardised features.

    :param mean: ``(D,)``; ``scale``: ``(D,)`` standardisation; ``components``: ``(k, D)``
        orthonormal; ``variances``: ``(k,)``; ``residual``: the variance left outside them;
        ``threshold``: the training frames' 99th percentile score plus :data:`MARGIN`.
    """

    def __init__(self, mean: np.ndarray, scale: np.ndarray, components: np.ndarray, variances: np.ndarray,
                 residual: float, threshold: float):
        self.mean = np.asarray(mean, dtype=np.float64)
        self.scale = np.asarray(scale, dtype=np.float64)
        self.components = np.asarray(components, dtype=np.float64).reshape(-1, self.mean.size)
        self.variances = np.asarray(variances, dtype=np.float64)
        self.residual = float(residual)
        self.threshold = float(threshold)

    @classmethod
    def fit(cls, features: np.ndarray, k: int = 8) -> "FeatureDensity":
        """The density of training features ``(N, D)`` with ``k`` principal directions."""
        Y = np.asarray(features, dtype=np.float64)
        mean = Y.mean(axis=0)
        scale = float(np.sqrt(np.mean((Y - mean) ** 2))) or 1.0  # one scale: the model standardises per view
        Z = (Y - mean) / scale
        _, s, vt = np.linalg.svd(Z, full_matrices=False)
        var = s ** 2 / max(len(Z) - 1, 1)
        k = int(min(k, len(var) - 1, Z.shape[1] - 1)) if len(var) > 1 else 0
        floor = 1e-6
        residual = max(float(var[k:].sum() / max(Z.shape[1] - k, 1)), floor)
        density = cls(mean, np.full(Y.shape[1], scale), vt[:k], np.maximum(var[:k], residual), residual, 0.0)
        density.threshold = float(np.percentile(density.score(Y), 99)) + MARGIN
        return density

    def score(self, features: np.ndarray) -> np.ndarray:
        """Negative log density per feature of each frame ``(T, D)`` -> ``(T,)`` (nats)."""
        Z = (np.asarray(features, dtype=np.float64) - self.mean) / self.scale
        proj = Z @ self.components.T
        resid = np.sum(Z ** 2, axis=1) - np.sum(proj ** 2, axis=1)
        D, k = Z.shape[1], len(self.variances)
        nll = 0.5 * (np.sum(proj ** 2 / self.variances, axis=1) + np.maximum(resid, 0.0) / self.residual
                     + np.sum(np.log(2 * np.pi * self.variances)) + (D - k) * np.log(2 * np.pi * self.residual))
        return nll / D

    def assess(self, features: np.ndarray) -> Familiarity:
        s = self.score(features)
        return Familiarity(frames=int(len(s)), outside=int((s > self.threshold).sum()), threshold=self.threshold,
                           median_score=float(np.median(s)) if len(s) else 0.0)

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean.tolist(), "scale": self.scale.tolist(), "components": self.components.tolist(),
                "variances": self.variances.tolist(), "residual": self.residual, "threshold": self.threshold}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "FeatureDensity":
        return cls(d["mean"], d["scale"], d["components"], d["variances"], d["residual"], d["threshold"])
