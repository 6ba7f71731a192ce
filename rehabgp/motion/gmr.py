"""Gaussian mixture regression and the ideal motion of an exercise.

GMR (paper, section 3.2) conditions a mixture over joint (input, output) columns on the
input, here the normalised time, and summarises :math:`p(x | t)` by one Gaussian
:math:`\\mathcal{N}(\\hat\\mu(t), \\hat\\Sigma(t))`. The ideal motion is that mean sequence.
"""
from __future__ import annotations

import math
from typing import Iterable, Sequence

import numpy as np

from rehabgp.errors import ConfigError, DataError
from rehabgp.motion.alignment import ALIGNMENT_METHODS, _as_trajectories, align_demonstrations
from rehabgp.motion.gaussian import inverse_factors, logsumexp_rows
from rehabgp.motion.gmm import GaussianMixture

__all__ = ["GaussianMixtureRegression", "gmr", "IdealMotion", "fit_ideal_motion", "cross_validated_components",
           "COMPONENT_CHOICES"]

#: the named ways :func:`fit_ideal_motion` chooses the number of components (besides an int)
COMPONENT_CHOICES = ("cv", "bic")

_LOG_2PI = math.log(2.0 * math.pi)


class GaussianMixtureRegression:
    """The conditional of a fitted mixture, ``p(out | in)``, moment-matched to one Gaussian.

    For component ``k`` with blocks ``S_ii, S_oi, S_oo`` of its covariance:

    * ``h_k(t) ∝ w_k N(t | mu_k^in, S_ii)`` (normalised in log space),
    * ``mu_k(t) = mu_k^out + S_oi S_ii^{-1} (t - mu_k^in)``,
    * ``S_k^{o|i} = S_oo - S_oi S_ii^{-1} S_io``,

    and, by the law of total covariance,
    ``mean(t) = sum_k h_k mu_k(t)`` and
    ``cov(t) = sum_k h_k (S_k^{o|i} + mu_k mu_k^T) - mean mean^T``, computed as
    ``sum_k h_k (S_k^{o|i} + (mu_k - mean)(mu_k - mean)^T)``, the same quantity without
    the cancellation, so positive semi-definite by construction.

    :param gmm: a fitted :class:`~rehabgp.motion.gmm.GaussianMixture`.
    :param in_dims: the input columns.
    :param out_dims: the output columns (default: all the others), in output order.
    """

    def __init__(self, gmm: GaussianMixture, in_dims: Sequence[int] = (0,), out_dims: Sequence[int] | None = None):
        if not hasattr(gmm, "means_"):
            raise RuntimeError("the GaussianMixture is not fitted; call fit first")
        d = gmm.means_.shape[1]
        in_dims = [int(i) for i in in_dims]
        if out_dims is None:
            out_dims = [i for i in range(d) if i not in in_dims]
        out_dims = [int(i) for i in out_dims]
        every = in_dims + out_dims
        if not in_dims or not out_dims:
            raise ConfigError("GMR needs at least one input and one output dimension")
        if len(set(every)) != len(every) or min(every) < 0 or max(every) >= d:
            raise ConfigError(
                f"in_dims {in_dims} and out_dims {out_dims} must be distinct columns of the {d}-D mixture"
            )
        self.gmm = gmm
        self.in_dims = in_dims
        self.out_dims = out_dims
        cov = gmm.covariances_
        every_k = range(gmm.n_components_)
        s_ii_all = cov[np.ix_(every_k, in_dims, in_dims)]
        s_oi_all = cov[np.ix_(every_k, out_dims, in_dims)]
        s_oo_all = cov[np.ix_(every_k, out_dims, out_dims)]
        self._mu_in = gmm.means_[:, in_dims]
        self._mu_out = gmm.means_[:, out_dims]
        self._log_w = np.log(gmm.weights_)
        chol = np.linalg.cholesky(s_ii_all)
        # inv_L S_ii inv_L^T = I, so with B = inv_L S_io: S_oi S_ii^{-1} = B^T inv_L and
        # S_oi S_ii^{-1} S_io = B^T B
        self._inv_chol_in = inverse_factors(chol)
        self._half_logdet = np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
        b = self._inv_chol_in @ np.swapaxes(s_oi_all, 1, 2)
        b_t = np.swapaxes(b, 1, 2)
        self._gain = b_t @ self._inv_chol_in
        cond = s_oo_all - b_t @ b
        self._cond_cov = 0.5 * (cond + np.swapaxes(cond, 1, 2))

    def predict(self, inputs: object) -> tuple[np.ndarray, np.ndarray]:
        """Conditional mean and covariance at each input.

        :param inputs: (T, Din), or (T,) for one input dimension.
        :return: ``(mean (T, Dout), cov (T, Dout, Dout))``.
        """
        t = np.asarray(inputs, dtype=np.float64)
        din = len(self.in_dims)
        if t.ndim == 1 and din == 1:
            t = t[:, None]
        if t.ndim != 2 or t.shape[1] != din:
            raise DataError(f"inputs must be (T, {din}), got shape {t.shape}")
        if not np.all(np.isfinite(t)):
            raise DataError("inputs contain NaN or infinite values")
        k = self._log_w.shape[0]
        log_h = np.empty((t.shape[0], k))
        mus = np.empty((k, t.shape[0], len(self.out_dims)))
        for j in range(k):
            diff = t - self._mu_in[j]
            z = diff @ self._inv_chol_in[j].T
            log_h[:, j] = self._log_w[j] - 0.5 * np.einsum("ij,ij->i", z, z) - self._half_logdet[j] - 0.5 * din * _LOG_2PI
            mus[j] = self._mu_out[j] + diff @ self._gain[j].T
        h = np.exp(log_h - logsumexp_rows(log_h, keepdims=True))
        mean = np.einsum("tk,ktd->td", h, mus)
        dev = mus - mean[None]
        cov = np.einsum("tk,kde->tde", h, self._cond_cov) + np.einsum("tk,ktd,kte->tde", h, dev, dev)
        return mean, 0.5 * (cov + np.swapaxes(cov, 1, 2))

    __call__ = predict


def gmr(
    gmm: GaussianMixture, inputs: object, in_dims: Sequence[int] = (0,), out_dims: Sequence[int] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Gaussian mixture regression; see :class:`GaussianMixtureRegression`.

    :param gmm: a fitted mixture over joint (input, output) columns.
    :param inputs: (T, Din), or (T,) for one input dimension.
    :param in_dims: the input columns.
    :param out_dims: the output columns (default: all the others).
    :return: ``(mean (T, Dout), cov (T, Dout, Dout))``.
    """
    return GaussianMixtureRegression(gmm, in_dims, out_dims).predict(inputs)


class IdealMotion:
    """The ideal motion of an exercise: GMR of a time/latent mixture on normalised time.

    :param gmm: a mixture fitted on ``(t, x)`` rows, ``t`` the normalised time in [0, 1].
    :param times: (T,) normalised times at which ``mean`` and ``cov`` are evaluated.
    :param demonstrations: the aligned demonstrations the mixture was fitted on, if known.
    :param cv_scores: ``{count: score}`` where the number of components was cross-validated.

    Attributes: ``gmm``, ``times`` (T,), ``mean`` (T, Q), ``cov`` (T, Q, Q), ``demonstrations``,
    ``cv_scores`` (``{count: score}`` where the count was cross-validated, else ``None``).
    """

    def __init__(self, gmm: GaussianMixture, times: object, demonstrations: list[np.ndarray] | None = None,
                 cv_scores: dict[int, float] | None = None):
        self.gmm = gmm
        self._regression = GaussianMixtureRegression(gmm, in_dims=(0,))
        self.times = np.asarray(times, dtype=np.float64).reshape(-1)
        self.mean, self.cov = self.at(self.times)
        self.demonstrations = demonstrations
        self.cv_scores = cv_scores

    def at(self, times: object) -> tuple[np.ndarray, np.ndarray]:
        """Mean and covariance of the motion at normalised times (outside [0, 1] extrapolates).

        :param times: (T,) normalised times.
        :return: ``(mean (T, Q), cov (T, Q, Q))``.
        """
        times = np.asarray(times, dtype=np.float64)
        if times.ndim != 1:
            raise DataError(f"times must be 1-D, got shape {times.shape}")
        return self._regression.predict(times)

    def __repr__(self) -> str:
        return f"IdealMotion(T={self.times.shape[0]}, Q={self.mean.shape[1]}, K={self.gmm.n_components_})"


#: frames per demonstration in the folds of :func:`cross_validated_components` (longer ones are subsampled)
CV_MAX_FRAMES = 300


def _time_rows(trajectory: np.ndarray) -> np.ndarray:
    """``(T, 1 + Q)`` rows ``(t, x)`` of a demonstration, ``t`` its normalised time."""
    return np.column_stack([np.linspace(0.0, 1.0, trajectory.shape[0]), trajectory])


def cross_validated_components(
    trajectories: Sequence[np.ndarray],
    candidates: Iterable[int] = range(2, 13),
    init: str = "time",
    max_iter: int = 200,
    reg_covar: float = 1e-6,
    seed: int = 0,
    max_frames: int | None = CV_MAX_FRAMES,
) -> tuple[int, dict[int, float]]:
    """The number of components whose GMR best predicts a left-out demonstration.

    For each candidate ``K`` and each demonstration, a ``K``-component mixture is fitted on the
    other demonstrations and its GMR mean at the left-out one's normalised times is compared with
    it: the score is the mean squared error, each latent dimension divided by its spread over all
    demonstrations, averaged over the left-out demonstrations. BIC judges the mixture as a density
    of the pooled frames; this judges it as the regression it is used for, on a demonstration it
    has not seen, so it does not reward fitting one repetition's noise or timing.

    :param trajectories: at least two aligned demonstrations, each ``(T_i, Q)``.
    :param candidates: the component counts tried (counts above a fit's number of rows are skipped).
    :param max_frames: a longer demonstration is represented by this many evenly spaced frames (its
        normalised times kept) in every fold, as a fitted and as a left-out one: 30 Hz demonstrations are
        smooth, and a fold's EM costs in proportion to its rows. ``None``: every frame.
    :return: ``(the count of lowest score, the smaller on a tie; {count: score})``.
    """
    trajs = [np.asarray(t, dtype=np.float64) for t in trajectories]
    if len(trajs) < 2:
        raise DataError(f"cross-validating the number of components needs two demonstrations at least, "
                        f"got {len(trajs)}")
    spread = np.vstack(trajs).std(axis=0)
    spread = np.where(spread > 0, spread, 1.0)
    rows = [_time_rows(t) for t in trajs]
    if max_frames is not None:
        keep = [np.linspace(0, len(r) - 1, int(max_frames)).round().astype(int) if len(r) > max_frames
                else np.arange(len(r)) for r in rows]
        rows = [r[k] for r, k in zip(rows, keep)]
        trajs = [t[k] for t, k in zip(trajs, keep)]
    scores: dict[int, float] = {}
    for k in sorted({int(c) for c in candidates}):
        errors = []
        for i, held_out in enumerate(trajs):
            train = np.vstack([r for j, r in enumerate(rows) if j != i])
            if k > train.shape[0]:
                break  # too few rows in this fold: the count is skipped (no score)
            gmm = GaussianMixture(k, init=init, max_iter=max_iter, reg_covar=reg_covar, seed=seed).fit(train)
            mean, _ = GaussianMixtureRegression(gmm, in_dims=(0,)).predict(rows[i][:, 0])
            errors.append(float((((mean - held_out) / spread) ** 2).mean()))
        else:
            scores[k] = float(np.mean(errors))
    if not scores:
        raise DataError(f"no candidate component count fits the demonstrations (candidates {sorted(candidates)})")
    best = min(scores, key=lambda k: (scores[k], k))
    return best, scores


def fit_ideal_motion(
    trajectories: Iterable[object],
    n_components: int | str = "cv",
    init: str = "time",
    alignment: str = "resample",
    n_out: int | None = None,
    seed: int = 0,
    *,
    candidates: Iterable[int] = range(2, 13),
    max_iter: int = 200,
    reg_covar: float = 1e-6,
    window: int | None = None,
) -> IdealMotion:
    """Learn the ideal motion from demonstrations projected on the latent space.

    Each demonstration is aligned (``"resample"``: linear time normalisation to the median
    length; ``"dtw"``: that, then DTW onto a medoid reference; ``"dtw_mean"``: that, re-timed
    to the demonstrations' mean timing; ``"none"``: kept as is), its
    frames get normalised times ``linspace(0, 1, T_i)``, a mixture is fitted on the stacked
    ``(t, x)`` rows and GMR gives the motion at ``n_out`` evenly spaced times.

    :param trajectories: the demonstrations, each (T_i, Q) with T_i >= 2.
    :param n_components: an int; ``"cv"`` (default) to choose among ``candidates`` the count whose
        GMR best predicts a left-out demonstration (:func:`cross_validated_components`; from a
        single demonstration, as ``"bic"``); or ``"bic"``, the count of lowest BIC of the pooled frames.
    :param init: ``"time"`` or ``"kmeans"``; see :class:`GaussianMixture`.
    :param alignment: ``"resample"``, ``"dtw"``, ``"dtw_mean"`` or ``"none"``.
    :param n_out: how many output times (default: the median demonstration length).
    :param seed: seed of the mixture initialisation.
    :param candidates: component counts tried by ``"cv"`` and ``"bic"``.
    :param max_iter: the most EM iterations.
    :param reg_covar: relative covariance regularisation; see :class:`GaussianMixture`.
    :param window: Sakoe-Chiba half-width for the DTW alignments.
    :return: the motion; its ``cv_scores`` holds ``{count: score}`` where ``"cv"`` chose the count, else ``None``.
    """
    if alignment not in (*ALIGNMENT_METHODS, "none"):
        raise ConfigError(f"alignment must be one of {[*ALIGNMENT_METHODS, 'none']}, got {alignment!r}")
    if isinstance(n_components, str) and n_components not in COMPONENT_CHOICES:
        raise ConfigError(f"n_components must be an int or one of {list(COMPONENT_CHOICES)}, got {n_components!r}")
    trajs = _as_trajectories(trajectories)
    lengths = [t.shape[0] for t in trajs]
    if min(lengths) < 2:
        raise DataError("every demonstration needs at least 2 frames", where=f"trajectory {int(np.argmin(lengths))}")
    median = int(round(float(np.median(lengths))))
    n_out = median if n_out is None else int(n_out)
    if n_out < 1:
        raise ConfigError(f"n_out must be >= 1, got {n_out}")
    if alignment != "none":
        trajs = align_demonstrations(trajs, method=alignment, n=median, window=window)
    cv_scores = None
    if n_components == "cv":
        if len(trajs) >= 2:
            n_components, cv_scores = cross_validated_components(trajs, candidates, init=init, max_iter=max_iter,
                                                                 reg_covar=reg_covar, seed=seed)
        else:
            n_components = "bic"
    rows = [_time_rows(t) for t in trajs]
    gmm = GaussianMixture(n_components, init=init, max_iter=max_iter, reg_covar=reg_covar, seed=seed,
                          candidates=candidates).fit(np.vstack(rows))
    return IdealMotion(gmm, np.linspace(0.0, 1.0, n_out), demonstrations=trajs, cv_scores=cv_scores)
