"""The assessment's baselines: frame scores in the data space, on each part's own joints.

* ``data_gmm`` (:class:`DataGMMScore`, KERAAL's): a GMM over (normalised time, pose features), the
  negative log-likelihood of each frame;
* ``dtw_mean`` (:class:`DTWMeanScore`): the distance of each frame to the mean demonstration after DTW.

They are calibrated and turned into verdicts by the same :class:`~rehabgp.assessment.Assessor` as the
model's own scores (:mod:`rehabgp.assessment.strategies`).
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from rehabgp.assessment.strategies import ScoreStrategy, _at, align_index

__all__ = ["DataGMMScore", "DTWMeanScore"]


class DataGMMScore(ScoreStrategy):
    """KERAAL's baseline: per part, a GMM over (normalised time, the part's own standardised features).

    The frame score is the negative log-likelihood of the frame's row, shifted so that the
    densest point of the mixture scores 0; time is normalised (``alignment`` is not used).

    :param n_components: an int or ``"bic"``.
    :param candidates: component counts tried by BIC.
    """

    name = "data_gmm"

    def __init__(self, alignment: str = "resample", window: float | None = None, n_components: int | str = "bic",
                 candidates: Sequence[int] = tuple(range(2, 11)), reg_covar: float = 1e-3, seed: int = 0):
        super().__init__(alignment, window)
        self._mixture(n_components, candidates, seed)
        self.reg_covar = float(reg_covar)

    def fit(self, trained: Any, demonstrations: Sequence[np.ndarray], role: str | None = None) -> dict[str, Any]:
        from rehabgp.motion.gmm import GaussianMixture

        ref: dict[str, Any] = {}
        for part, cols in self.own_columns(trained).items():
            pooled = np.vstack([d[:, cols] for d in demonstrations])
            mean, std = pooled.mean(0), pooled.std(0) + 1e-6
            rows = np.vstack([np.column_stack([np.linspace(0, 1, len(d)), (d[:, cols] - mean) / std])
                              for d in demonstrations])
            gmm = GaussianMixture(self.n_components, candidates=self.candidates, reg_covar=self.reg_covar,
                                  seed=self.seed).fit(rows)
            ref[part] = {"gmm": gmm, "columns": cols, "mean": mean, "std": std,
                         "top": float(gmm.score_samples(rows).max())}
        return ref

    def frame_scores(self, reference: dict[str, Any], trained: Any, features: np.ndarray, role: str | None = None
                     ) -> dict[str, np.ndarray]:
        t = np.linspace(0, 1, features.shape[0])
        out = {}
        for part, ref in reference.items():
            rows = np.column_stack([t, (features[:, ref["columns"]] - ref["mean"]) / ref["std"]])
            out[part] = np.maximum(ref["top"] - ref["gmm"].score_samples(rows), 0.0)
        return out


class DTWMeanScore(ScoreStrategy):
    """Baseline: per part, the distance of each frame to the time-normalised mean demonstration after DTW.

    Features are standardised over the demonstrations; the frame score is the squared
    Euclidean distance to the matched frame of the mean, per feature.
    """

    name = "dtw_mean"

    def fit(self, trained: Any, demonstrations: Sequence[np.ndarray], role: str | None = None) -> dict[str, Any]:
        from rehabgp.motion.alignment import resample

        n = int(round(float(np.median([len(d) for d in demonstrations]))))
        ref: dict[str, Any] = {}
        for part, cols in self.own_columns(trained).items():
            pooled = np.vstack([d[:, cols] for d in demonstrations])
            mean, std = pooled.mean(0), pooled.std(0) + 1e-6
            avg = np.mean([resample((d[:, cols] - mean) / std, n) for d in demonstrations], axis=0)
            ref[part] = {"average": avg, "columns": cols, "mean": mean, "std": std}
        return ref

    def frame_scores(self, reference: dict[str, Any], trained: Any, features: np.ndarray, role: str | None = None
                     ) -> dict[str, np.ndarray]:
        out = {}
        for part, ref in reference.items():
            z = (features[:, ref["columns"]] - ref["mean"]) / ref["std"]
            index = align_index(ref["average"], z, self.alignment, self.window)
            out[part] = ((z - _at(ref["average"], index)) ** 2).mean(axis=1)
        return out
