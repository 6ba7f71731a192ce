"""The latent points a shared GP-LVM fit starts from: principal components of its (standardised) views."""
from __future__ import annotations

import math
from typing import Mapping

import torch

__all__ = ["pca_latent"]


def pca_latent(data: Mapping[str, torch.Tensor], latent_dim: int, seed: int,
               view_weights: Mapping[str, float] | None = None, only: str | None = None, restart: int = 0,
               restart_scale: float = 0.5) -> torch.Tensor:
    """``(N, Q)`` latent points: the leading principal components of the views, a deterministic sign and unit
    variance per dimension.

    :param data: ``{view: (N, D_v) standardised data}``.
    :param view_weights: each view's factor in the objective (1 where unnamed): the views are concatenated,
        each scaled so that it counts equally whatever its dimension, times its weight.
    :param only: a view whose components alone are taken (``init: pca_back``).
    :param restart: ``k > 0``: the ``k``-th other start, the PCA solution plus a seeded random mix of the
        leading components scaled by ``restart_scale`` (a smooth function of the data, which a back constraint
        can follow).
    """
    weights = dict(view_weights or {})
    if only is not None:
        Ycat = data[only]
    else:  # scaling a view by sqrt(w) is what weighting its log likelihood by w does to PCA
        Ycat = torch.cat([Y * math.sqrt(weights.get(name, 1.0) / Y.shape[1]) for name, Y in data.items()], dim=1)
    Yc = Ycat - Ycat.mean(0)
    U, S, _ = torch.linalg.svd(Yc, full_matrices=False)
    Q = int(latent_dim)
    X = U[:, :Q] * S[:Q]
    if X.shape[1] < Q:  # fewer data dimensions than latent ones
        gen = torch.Generator().manual_seed(seed)
        noise = torch.randn(X.shape[0], Q - X.shape[1], generator=gen, dtype=X.dtype, device="cpu").to(X.device)
        X = torch.cat([X, 1e-2 * noise], 1)
    signs = torch.sign(X[X.abs().argmax(0), torch.arange(Q, device=X.device)])
    X = X * torch.where(signs == 0, torch.ones_like(signs), signs)
    X = X / X.std(0).clamp_min(1e-8)
    if restart:
        k = min(Q + 3, S.shape[0])
        P = U[:, :k] * S[:k]
        P = P / P.std(0).clamp_min(1e-8)
        gen = torch.Generator().manual_seed(seed + 7919 * restart)
        mix = torch.randn(k, Q, generator=gen, dtype=X.dtype, device="cpu").to(X.device) / math.sqrt(k)
        X = X + restart_scale * (P @ mix)
        X = X / X.std(0).clamp_min(1e-8)
    return X
