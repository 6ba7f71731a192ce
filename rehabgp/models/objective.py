"""The training objective of a :class:`~rehabgp.models.gplvm.SharedGPLVM`: the latent points through the
back constraint, and the joint log marginal likelihood of every view at them.

A mixin of ``SharedGPLVM`` (it reads the model's views, back constraints and training data); the loop that
optimises it lives in :mod:`rehabgp.models.training`.
"""
from __future__ import annotations

from typing import Sequence

import torch

from rehabgp.models.fused import fused_kind, fused_log_marginal
from rehabgp.models.linalg import fixed_features_map, gaussian_log_marginal
from rehabgp.models.views import GPView

__all__ = ["JointObjective"]


class JointObjective:
    """The objective part of ``SharedGPLVM``: training latent points, the joint log marginal, its value."""

    def _train_features(self) -> torch.Tensor:
        """``K_bc(Y_b, C)`` of the training back-view data: fixed (the bandwidth and centres are), so cached."""
        bc = self.back_constraints[self.back_view]
        key = (id(bc), id(self._Yback), bc.bandwidth)
        cached = getattr(self, "_phi_cache", None)
        if cached is None or cached[0] != key:
            with torch.no_grad():
                cached = (key, bc.features(self._Yback))
            self._phi_cache = cached
        return cached[1]

    def _latent_train(self) -> torch.Tensor:
        bc = self.back_constraints[self.back_view]
        if self.is_sparse:  # large N: the weights' gradient in the faster orientation (the exact path keeps its digits)
            return fixed_features_map(self._train_features(), bc.weights, bc.bias)
        return torch.addmm(bc.bias, self._train_features(), bc.weights)

    def _fused_kinds(self) -> list[str] | None:
        """Each view's fused kernel kind, or ``None`` where one view needs the generic autograd path."""
        if not getattr(self, "fused", True):
            return None
        kinds = []
        for view in self.views.values():
            kind = fused_kind(view.kernel) if type(view) is GPView else None
            if kind is None:
                return None
            kinds.append(kind)
        return kinds

    def _weights(self) -> list[float]:
        """Each view's factor in the training objective (1 unless ``view_weights`` names it)."""
        return [self.view_weights.get(name, 1.0) for name in self.views]

    def _joint_log_marginal(self, X: torch.Tensor, Ys: Sequence[torch.Tensor] | None = None,
                            weighted: bool = False) -> torch.Tensor:
        """``sum_v w_v log p(Y_v | X)`` (``w_v = 1`` unless ``weighted``); ``Ys`` replaces the views' targets."""
        views = list(self.views.values())
        Ys = [v.Y for v in views] if Ys is None else list(Ys)
        weights = self._weights() if weighted else [1.0] * len(views)
        kinds = self._fused_kinds()
        if kinds is None:
            total = torch.zeros((), dtype=torch.float64, device=X.device)
            for view, Y, w in zip(views, Ys, weights):
                lm = view.log_marginal(X) if Y is view.Y else gaussian_log_marginal(view.covariance(X), Y, view.name)
                total = total + w * lm
            return total
        hypers = [t for v in views for t in (v.kernel.variance, v.kernel.lengthscale, v.noise)]
        return fused_log_marginal(X, kinds, Ys, [v.name for v in views], hypers, weights)

    def objective(self) -> torch.Tensor:
        """The negative training objective: the joint log marginal likelihood, each view weighted by
        ``view_weights``, plus the hyperparameters' log priors."""
        X = self._latent_train()
        total = self._joint_log_marginal(X, weighted=True)
        for view in self.views.values():
            total = total + view.log_prior()
        return -total

    def log_likelihood(self) -> float:
        """Joint log marginal likelihood ``sum_v log p(Y_v | X, Phi_v)`` at the fitted parameters."""
        self._check_fitted()
        with torch.no_grad():
            X = self._latent_train()
            return float(self._joint_log_marginal(X))
