"""What a fitted :class:`~rehabgp.models.gplvm.SharedGPLVM` answers: latent points of new observations through a
back constraint, and each view's predictive mean, variance, samples and expected mean at latent points.

A mixin of ``SharedGPLVM``. For a few points (at most :data:`SMALL_BATCH`) ``latent`` and ``predict`` take a numpy
path with cached factors and no torch call: the documented API is the fast one frame by frame.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np
import torch

from rehabgp.errors import ConfigError, DataError
from rehabgp.models.backconstraint import RBFBackConstraint
from rehabgp.models.device import as_tensor, to_numpy
from rehabgp.models.linalg import cholesky_with_jitter
from rehabgp.models.uncertain import expected_rbf_mean, is_squared_exponential
from rehabgp.models.views import GPView

__all__ = ["SMALL_BATCH", "LatentInference", "finite"]

#: ``latent`` and ``predict`` take a numpy path (no torch call, cached factors) for at most this many points
SMALL_BATCH = 32


def finite(array: np.ndarray, what: str) -> np.ndarray:
    """``array``, refused with a :class:`DataError` naming its first non-finite row (a NaN or infinite value
    would come out as NaN robot angles, which nothing downstream can act on)."""
    if array.size and not np.isfinite(array).all():
        row = int(np.flatnonzero(~np.isfinite(array).reshape(len(array), -1).all(axis=1))[0])
        raise DataError(f"{what}: NaN or infinite values (first at row {row}); repair or drop those frames")
    return array


class LatentInference:
    """The inference part of ``SharedGPLVM``: back constraints of new observations, and predictions."""

    @property
    def X_train(self) -> np.ndarray:
        """The training latent points ``h(Y_b)``, ``(N, Q)``."""
        self._check_fitted()
        return to_numpy(self._X_train).copy()

    def latent(self, views: Mapping[str, Any]) -> np.ndarray:
        """Latent points of new observations through a back constraint.

        :param views: ``{name: (M, D) array}`` with one entry naming a back-constrained view
            (the training back view, or another such as ``"patient"`` added by adaptation).
        """
        self._check_fitted()
        if len(views) != 1:
            raise ConfigError(f"latent() takes one back-constrained view, got {sorted(views)}")
        (name, Y), = views.items()
        arr = np.asarray(Y, dtype=np.float64)
        if arr.ndim == 1:
            arr = arr[None, :]
        finite(arr, f"view {name!r}")
        if arr.ndim == 2 and arr.shape[0] <= SMALL_BATCH:
            small = self._small_back_constraint(name)
            if small is not None and arr.shape[1] == small[0].shape[1]:
                C, c2, W, b, mean, std, gamma = small
                Y = (arr - mean) / std
                r2 = np.maximum(c2[None, :] - 2.0 * Y @ C.T + (Y * Y).sum(1, keepdims=True), 0.0)
                return np.exp(gamma * r2) @ W + b
        if name not in self.back_constraints:
            raise ConfigError(f"no back constraint for view {name!r}; have {sorted(self.back_constraints)}")
        data_view = self.back_data_view(name)
        expected = self.views[data_view].dim
        if arr.ndim != 2 or arr.shape[1] != expected:
            raise DataError(f"view {name!r}: expected (M, {expected}) features, got shape {arr.shape}")
        Yt = self._standardise(data_view, torch.as_tensor(arr, device=self.device))
        with torch.no_grad():
            return to_numpy(self.back_constraints[name](Yt))

    def _small_back_constraint(self, name: str) -> tuple[Any, ...] | None:
        """Numpy copies of an RBF back constraint (centres, their squared norms, weights, bias), of its data
        view's standardisation and its ``-1 / (2 bandwidth^2)``, remade whenever the weights change (adaptation
        optimises them in place); ``None`` for no such constraint or another kind. The module dictionaries are
        read directly: a Pyro module's attribute lookup costs microseconds, and a frame makes several."""
        bc = self._modules["back_constraints"]._modules.get(name)
        if type(bc) is not RBFBackConstraint:
            return None
        weights, bias = bc._parameters["weights"], bc._parameters["bias"]
        key = (id(bc), weights._version, bias._version, id(weights), id(bias))
        cache = self.__dict__.setdefault("_small_bc", {})
        if name not in cache or cache[name][0] != key:
            data_view = self.back_data_view(name)
            with torch.no_grad():
                arrays = (bc.centres, bc._c2, weights, bias, self._means[data_view], self._stds[data_view])
                cache[name] = (key, tuple(to_numpy(a).copy() for a in arrays) + (-0.5 / bc.bandwidth ** 2,))
        return cache[name][1]

    def back_data_view(self, name: str) -> str:
        """The observation view whose standardisation a back constraint reads (patient -> therapist)."""
        return getattr(self, "_back_sources", {}).get(name, name)

    def add_back_constraint(self, name: str, source: str | None = None) -> RBFBackConstraint:
        """A new back constraint ``name`` (e.g. ``"patient"``) starting as a copy of ``source``'s.

        The new constraint reads features of the same space as ``source`` and owns its own weights;
        every other part of the model is unchanged.
        """
        self._check_fitted()
        source = source or self.back_view
        if source not in self.back_constraints:
            raise ConfigError(f"no back constraint {source!r} to copy")
        bc = self.back_constraints[source].copy()
        self.back_constraints[name] = bc
        sources = dict(getattr(self, "_back_sources", {}))
        sources[name] = self.back_data_view(source)
        self._back_sources = sources
        return bc

    def predict(self, view: str, X: Any, full_cov: bool = False, include_noise: bool = False
                ) -> tuple[np.ndarray, np.ndarray]:
        """Predictive mean ``(M, D)`` and variance ``(M, D)`` of a view at latent points, in data units.

        With ``full_cov`` the second output is the ``(M, M)`` covariance shared by all columns
        in standardised units (multiply by ``std**2`` per column).
        """
        self._check_fitted()
        views = self._modules["views"]._modules  # the module dictionary itself: no Pyro attribute lookup
        if view not in views:
            raise ConfigError(f"no view {view!r}; have {self.view_names}")
        Xn = np.asarray(X, dtype=np.float64)
        if Xn.ndim != 2 or Xn.shape[1] != self.latent_dim:
            raise DataError(f"latent points must be (M, {self.latent_dim}), got {tuple(Xn.shape)}")
        finite(Xn, "latent points")
        gp = views[view]
        if not full_cov and Xn.shape[0] <= SMALL_BATCH and type(gp) is GPView:
            small = gp.predict_small(Xn, include_noise=include_noise)
            if small is not None:
                std, mu = self._small_standardisation(view)
                return small[0] * std + mu, small[1][:, None] * std ** 2
        mean, var = gp.predict(as_tensor(Xn, self.device), full_cov=full_cov, include_noise=include_noise)
        mean = mean * self._stds[view] + self._means[view]
        if full_cov:
            return to_numpy(mean), to_numpy(var)
        return to_numpy(mean), to_numpy(var[:, None] * self._stds[view] ** 2)

    def _small_standardisation(self, view: str) -> tuple[np.ndarray, np.ndarray]:
        cache = self.__dict__.setdefault("_small_std", {})
        if view not in cache:
            cache[view] = (to_numpy(self._stds[view]).copy(), to_numpy(self._means[view]).copy())
        return cache[view]

    def predict_expected(self, view: str, mean: Any, cov: Any, n_samples: int = 64, seed: int | None = None
                         ) -> np.ndarray:
        """The expected posterior mean of ``view`` at uncertain latent points ``x_t ~ N(mean_t, cov_t)``.

        Exact for an RBF kernel (:func:`~rehabgp.models.uncertain.expected_rbf_mean`), else the
        average of the mean over ``n_samples`` seeded draws.

        :param mean: ``(T, Q)`` latent means.
        :param cov: ``(T, Q, Q)`` latent covariances.
        :return: ``(T, D)`` in data units.
        """
        self._check_fitted()
        if view not in self.views:
            raise ConfigError(f"no view {view!r}; have {self.view_names}")
        mu, S = as_tensor(mean, self.device), as_tensor(cov, self.device)
        Q = self.latent_dim
        if mu.ndim != 2 or mu.shape[1] != Q or S.shape != (mu.shape[0], Q, Q):
            raise DataError(f"uncertain latent points must be (T, {Q}) means and (T, {Q}, {Q}) covariances, "
                            f"got {tuple(mu.shape)} and {tuple(S.shape)}")
        gp = self.views[view]
        with torch.no_grad():
            if is_squared_exponential(gp.kernel):
                support, alpha = gp.mean_support()
                out = expected_rbf_mean(support, alpha, gp.kernel.variance, gp.kernel.lengthscale, mu, S)
            else:
                eye = torch.eye(Q, dtype=S.dtype, device=S.device)
                chol = torch.linalg.cholesky(0.5 * (S + S.transpose(-1, -2)) + 1e-10 * eye)
                gen = torch.Generator().manual_seed(self.seed if seed is None else int(seed))
                out = torch.zeros(mu.shape[0], gp.dim, dtype=mu.dtype, device=mu.device)
                for _ in range(int(n_samples)):  # the CPU's draws whatever the device
                    eps = torch.randn(mu.shape, generator=gen, dtype=mu.dtype, device="cpu").to(mu.device)
                    out += gp.predict(mu + torch.einsum("tij,tj->ti", chol, eps))[0]
                out /= int(n_samples)
        return to_numpy(out * self._stds[view] + self._means[view])

    def sample(self, view: str, X: Any, n_samples: int = 10, seed: int | None = None,
               include_noise: bool = False) -> np.ndarray:
        """Joint posterior samples of a whole sequence, ``(n_samples, M, D)`` in data units.

        Each column is drawn from the GP posterior with the full ``M x M`` covariance over the
        sequence, so a sample is a smooth trajectory, not independent frames.
        """
        if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 1:
            raise ConfigError(f"n_samples must be an integer >= 1, got {n_samples!r}")
        mean, cov = self.predict(view, X, full_cov=True, include_noise=include_noise)
        cov_t = torch.as_tensor(cov, device=self.device)
        cov_t = 0.5 * (cov_t + cov_t.T)
        L, _ = cholesky_with_jitter(cov_t, f"{view} (posterior)",
                                    jitters=(1e-10, 1e-8, 1e-6, 1e-4, 1e-2))
        gen = torch.Generator().manual_seed(self.seed if seed is None else int(seed))
        eps = torch.randn(int(n_samples), L.shape[0], mean.shape[1], generator=gen, dtype=torch.float64, device="cpu")
        draws = to_numpy(torch.einsum("ij,sjd->sid", L, eps.to(self.device)))  # the CPU's draws
        return mean[None] + draws * to_numpy(self._stds[view])[None, None, :]

    def reconstruct(self, view: str, X: Any) -> np.ndarray:
        """Predictive mean of ``view`` at ``X`` (e.g. the human pose of latent points)."""
        return self.predict(view, X)[0]
