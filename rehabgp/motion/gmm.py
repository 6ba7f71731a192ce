"""Gaussian mixture models with full covariances, fitted by Expectation-Maximization.

The mixture of the paper (section 3.2), :math:`p(x) = \\sum_k \\phi_k \\mathcal{N}(x | \\mu_k, \\Sigma_k)`,
learned on the latent points of therapist demonstrations, with time as column 0.
"""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np

from rehabgp.errors import ConfigError, DataError
from rehabgp.motion.gaussian import EMMoments, kmeans_labels, log_gauss, logsumexp_rows

__all__ = ["GaussianMixture"]


def _as_data(X: object, name: str = "X") -> np.ndarray:
    try:
        X = np.asarray(X, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{name} must be a numeric array: {exc}") from None
    if X.ndim != 2:
        raise DataError(f"{name} must be a 2-D (N, D) array, got shape {X.shape}")
    if X.shape[0] == 0 or X.shape[1] == 0:
        raise DataError(f"{name} must be non-empty, got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise DataError(f"{name} contains NaN or infinite values")
    return X


class GaussianMixture:
    """A Gaussian mixture with full covariances, fitted by EM.

    :param n_components: the number of components, or ``"bic"`` to fit one mixture per
        entry of ``candidates`` and keep the one of lowest BIC.
    :param init: ``"time"``: split the points, sorted by column 0 (the normalised time),
        into contiguous segments of equal size, one per component; ``"kmeans"``: k-means
        with k-means++ seeding on the standardised columns.
    :param max_iter: the most EM iterations.
    :param tol: stop when an iteration raises the mean per-point log-likelihood by less.
    :param reg_covar: added to every covariance diagonal, **relative** to the data: the
        term on dimension ``d`` is ``reg_covar * var(X[:, d])`` (``reg_covar`` itself for
        a column of zero variance). The values used are ``reg_covar_`` after ``fit``.
    :param seed: seed of the k-means++ initialisation.
    :param candidates: the component counts tried by ``"bic"``; counts above the number
        of points are skipped.

    After :meth:`fit`: ``weights_`` (K,), ``means_`` (K, D), ``covariances_`` (K, D, D),
    ``n_components_`` (K; fewer than asked when a component lost all its responsibility and
    was dropped), ``log_likelihood_history_`` (total log-likelihood of the initial
    parameters, then after each accepted iteration; non-decreasing), ``converged_``,
    ``n_iter_`` (accepted iterations) and, for ``"bic"``, ``bic_scores_`` (``{candidate: BIC}``).

    Fitting stops after ``max_iter`` iterations, when an iteration gains less than ``tol``
    per point, or when an iteration would lower the likelihood: exact EM cannot, but the
    covariance regularisation makes the M-step inexact next to a degenerate component,
    and that step is then rejected.
    """

    def __init__(
        self,
        n_components: int | str = "bic",
        init: str = "time",
        max_iter: int = 200,
        tol: float = 1e-6,
        reg_covar: float = 1e-6,
        seed: int = 0,
        candidates: Iterable[int] = range(2, 13),
    ):
        if isinstance(n_components, str):
            if n_components != "bic":
                raise ConfigError(f"n_components must be an int or 'bic', got {n_components!r}")
        elif isinstance(n_components, bool) or int(n_components) != n_components or n_components < 1:
            raise ConfigError(f"n_components must be a positive int, got {n_components!r}")
        if init not in ("time", "kmeans"):
            raise ConfigError(f"init must be 'time' or 'kmeans', got {init!r}")
        if int(max_iter) < 0:
            raise ConfigError(f"max_iter must be >= 0, got {max_iter!r}")
        if not (tol >= 0.0):
            raise ConfigError(f"tol must be >= 0, got {tol!r}")
        if not (reg_covar >= 0.0):
            raise ConfigError(f"reg_covar must be >= 0, got {reg_covar!r}")
        candidates = sorted({int(k) for k in candidates})
        if not candidates or candidates[0] < 1:
            raise ConfigError(f"candidates must be positive ints, got {candidates!r}")
        self.n_components = n_components if isinstance(n_components, str) else int(n_components)
        self.init = init
        self.max_iter = int(max_iter)
        self.tol = float(tol)
        self.reg_covar = float(reg_covar)
        self.seed = seed
        self.candidates = candidates

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_params(cls, weights: object, means: object, covariances: object) -> "GaussianMixture":
        """A mixture with given parameters, as if fitted (e.g. to load a saved model).

        :param weights: (K,) non-negative, normalised here.
        :param means: (K, D).
        :param covariances: (K, D, D) symmetric positive definite.
        """
        w = np.asarray(weights, dtype=np.float64).reshape(-1)
        mu = np.asarray(means, dtype=np.float64)
        cov = np.asarray(covariances, dtype=np.float64)
        k = w.shape[0]
        if mu.ndim != 2 or mu.shape[0] != k or cov.shape != (k, mu.shape[1], mu.shape[1]):
            raise DataError(
                f"mixture parameters of inconsistent shapes: weights {w.shape}, means {mu.shape}, "
                f"covariances {cov.shape}"
            )
        if k == 0 or not (np.all(np.isfinite(w)) and np.all(np.isfinite(mu)) and np.all(np.isfinite(cov))):
            raise DataError("mixture parameters must be finite and non-empty")
        if np.any(w < 0) or w.sum() <= 0:
            raise DataError("mixture weights must be non-negative with a positive sum")
        if not np.allclose(cov, np.swapaxes(cov, 1, 2), rtol=1e-10, atol=1e-12):
            raise DataError("mixture covariances must be symmetric")
        try:
            chol = np.linalg.cholesky(cov)
        except np.linalg.LinAlgError:
            raise DataError("mixture covariances must be positive definite") from None
        gmm = cls(n_components=k)
        gmm._set_params(w / w.sum(), mu, cov, chol)
        gmm.log_likelihood_history_ = []
        gmm.converged_ = True
        gmm.n_iter_ = 0
        gmm.bic_scores_ = None
        gmm.reg_covar_ = np.zeros(mu.shape[1])
        return gmm

    def _set_params(self, w: np.ndarray, mu: np.ndarray, cov: np.ndarray, chol: np.ndarray) -> None:
        self.weights_ = w
        self.means_ = mu
        self.covariances_ = cov
        self._chol = chol
        self.n_components_ = int(w.shape[0])

    # ------------------------------------------------------------------ fitting

    def fit(self, X: object) -> "GaussianMixture":
        """Fit the mixture by EM.

        :param X: (N, D) data, column 0 the normalised time for ``init="time"``.
        :return: ``self``.
        """
        X = _as_data(X)
        n = X.shape[0]
        var = X.var(axis=0)
        reg = self.reg_covar * np.where(var > 0, var, 1.0)
        if self.n_components == "bic":
            ks = [k for k in self.candidates if k <= n]
            if not ks:
                raise DataError(f"{n} points are fewer than the smallest candidate count {self.candidates[0]}")
            best, scores = None, {}
            for k in ks:
                state = self._fit_k(X, k, reg)
                scores[k] = self._bic(state["ll"], n, state["w"].shape[0], X.shape[1])
                if best is None or scores[k] < scores[best[0]]:
                    best = (k, state)
            state = best[1]
            self.bic_scores_ = scores
        else:
            if n < self.n_components:
                raise DataError(f"{n} points are fewer than the {self.n_components} components")
            state = self._fit_k(X, self.n_components, reg)
            self.bic_scores_ = None
        self._set_params(state["w"], state["mu"], state["cov"], state["chol"])
        self.log_likelihood_history_ = state["history"]
        self.converged_ = state["converged"]
        self.n_iter_ = state["n_iter"]
        self.reg_covar_ = reg
        return self

    def _fit_k(self, X: np.ndarray, k: int, reg: np.ndarray) -> dict:
        n = X.shape[0]
        # EM is translation-equivariant: on centred data the moment form of the steps (below) loses
        # few digits to cancellation; the means are shifted back at the end
        shift = X.mean(axis=0)
        Xc = X - shift
        moments = EMMoments(Xc)
        resp = np.ascontiguousarray(self._initial_resp(X, k).T)
        w, mu, cov, chol = moments.m_step(resp, reg)
        resp, ll = moments.e_step(w, mu, chol)
        history = [ll]
        converged = False
        for _ in range(self.max_iter):
            step = moments.m_step(resp, reg)
            new_resp, ll_new = moments.e_step(step[0], step[1], step[3])
            # Exact EM never lowers the likelihood; the regularised covariances can, near a
            # degenerate component. Such a step is rejected and ends the fit.
            if ll_new < ll:
                converged = True
                break
            w, mu, cov, chol = step
            resp = new_resp
            history.append(ll_new)
            if ll_new - ll < self.tol * n:
                converged = True
                break
            ll = ll_new
        return dict(w=w, mu=mu + shift, cov=cov, chol=chol, ll=history[-1], history=history,
                    converged=converged, n_iter=len(history) - 1)

    def _initial_resp(self, X: np.ndarray, k: int) -> np.ndarray:
        n = X.shape[0]
        if self.init == "time":
            order = np.argsort(X[:, 0], kind="stable")
            labels = np.empty(n, dtype=np.intp)
            for j, segment in enumerate(np.array_split(order, k)):
                labels[segment] = j
        else:
            labels = kmeans_labels(X, k, np.random.default_rng(self.seed))
        resp = np.zeros((n, k))
        resp[np.arange(n), labels] = 1.0
        return resp

    # ------------------------------------------------------------------ queries

    def _check_fitted(self, X: object) -> np.ndarray:
        if not hasattr(self, "means_"):
            raise RuntimeError("this GaussianMixture is not fitted; call fit first")
        X = _as_data(X)
        if X.shape[1] != self.means_.shape[1]:
            raise DataError(f"X has {X.shape[1]} columns, the mixture has {self.means_.shape[1]}")
        return X

    def _weighted_log_prob(self, X: np.ndarray) -> np.ndarray:
        return log_gauss(X, self.means_, self._chol) + np.log(self.weights_)

    def score_samples(self, X: object) -> np.ndarray:
        """Log density of each point.

        :param X: (N, D).
        :return: (N,).
        """
        return logsumexp_rows(self._weighted_log_prob(self._check_fitted(X)))

    def log_likelihood(self, X: object) -> float:
        """Total log-likelihood of the points.

        :param X: (N, D).
        """
        return float(self.score_samples(X).sum())

    def predict_proba(self, X: object) -> np.ndarray:
        """Posterior component probabilities (responsibilities).

        :param X: (N, D).
        :return: (N, K), rows summing to 1.
        """
        weighted = self._weighted_log_prob(self._check_fitted(X))
        return np.exp(weighted - logsumexp_rows(weighted, keepdims=True))

    @staticmethod
    def _bic(ll: float, n: int, k: int, d: int) -> float:
        n_params = (k - 1) + k * d + k * d * (d + 1) // 2
        return -2.0 * ll + n_params * math.log(n)

    def bic(self, X: object) -> float:
        """Bayesian information criterion, ``-2 log L + p log N`` (lower is better).

        :param X: (N, D).
        """
        X = self._check_fitted(X)
        return self._bic(self.log_likelihood(X), X.shape[0], self.n_components_, X.shape[1])

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """Draw points from the mixture.

        :param n: how many.
        :param rng: a generator or a seed (``None``: fresh entropy).
        :return: (n, D).
        """
        if not hasattr(self, "means_"):
            raise RuntimeError("this GaussianMixture is not fitted; call fit first")
        rng = np.random.default_rng(rng)
        labels = rng.choice(self.n_components_, size=int(n), p=self.weights_)
        z = rng.standard_normal((int(n), self.means_.shape[1]))
        return self.means_[labels] + np.einsum("nij,nj->ni", self._chol[labels], z)

    def __repr__(self) -> str:
        fitted = f", n_components_={self.n_components_}" if hasattr(self, "means_") else ""
        return f"GaussianMixture(n_components={self.n_components!r}, init={self.init!r}{fitted})"
