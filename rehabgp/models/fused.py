"""A fused objective for the exact shared GP-LVM: every view's log marginal and its whole gradient in one pass.

All views read the same latent points ``X``, so the squared distances ``r2 = |x_i - x_j|^2``
are computed once per evaluation and shared by every view whose kernel is isotropic
(RBF, Matern 3/2, Matern 5/2 without ARD). For each view one Cholesky factorisation of
``K_v + s_v^2 I`` gives the value; its inverse gives ``G_v = dL/dK_v = (alpha alpha^T - D K^-1) / 2``,
from which the gradients of the kernel variance, lengthscale and noise are single reductions,
and ``dL/dr2 = sum_v G_v * dk_v/dr2`` gives the latent gradient
``dL/dX = 4 (diag(S 1) X - S X)``. No autograd graph over ``N x N`` matrices is built: one
evaluation costs one Cholesky and one inverse per view plus a few ``N^2`` passes.

Kernels this module does not cover (ARD lengthscales, the rational quadratic, user
kernels) are served by the generic autograd path of :mod:`rehabgp.models.gplvm`.
"""
from __future__ import annotations

import math
import threading
from contextlib import contextmanager
from typing import Any, Iterator, Sequence

import numpy as np
import torch
from pyro.contrib.gp import kernels as gpk

from rehabgp.models.kernels import reads_all_inputs
from rehabgp.models.linalg import cholesky_with_jitter

__all__ = ["fused_kind", "kernel_from_r2", "kernel_vector", "square_distances", "fused_log_marginal", "workspace",
           "current_workspace"]

_LOG_2PI = math.log(2.0 * math.pi)
_SQRT3 = math.sqrt(3.0)
_SQRT5 = math.sqrt(5.0)
_EPS = 1e-12  # pyro's _torch_sqrt epsilon, so the Matern values match pyro's to the last digit


def fused_kind(kernel: Any) -> str | None:
    """``"rbf"``, ``"matern32"`` or ``"matern52"`` for an isotropic Pyro kernel the fused path covers, else ``None``."""
    if not reads_all_inputs(kernel):
        return None
    if kernel.lengthscale.dim() != 0 and kernel.lengthscale.numel() != 1:
        return None
    kind = type(kernel)
    if kind is gpk.RBF:
        return "rbf"
    if kind is gpk.Matern32:
        return "matern32"
    if kind is gpk.Matern52:
        return "matern52"
    return None


#: this thread's blocks of the last evaluation while :func:`workspace` runs (``None`` outside it)
_local = threading.local()


@contextmanager
def workspace() -> Iterator[None]:
    """While the block runs (one fit), each evaluation in this thread writes its ``N x N`` blocks (distances,
    kernel matrices, factors, inverses) into those of the evaluation before, instead of allocating new ones.

    The values are the same (the same kernels write into memory of the same layout); what changes is that an
    evaluation no longer frees and maps seven blocks of 7 MiB each at 944 frames, whose pages the system then
    faults in again zeroed (millions of faults in the default ``rehabgp-train``, and the fitting threads waiting on
    each other's). The blocks are dropped when the block ends.
    """
    previous = getattr(_local, "blocks", None)
    _local.blocks = {}
    try:
        yield
    finally:
        _local.blocks = previous


def current_workspace() -> dict | None:
    """The blocks of the :func:`workspace` running in this thread (``None`` outside one): other objectives keep
    their own reusable blocks there, under keys of their own."""
    return getattr(_local, "blocks", None)


def _reuse(blocks: dict | None, key: Any, X: torch.Tensor) -> Any:
    """The block ``key`` of the last evaluation where it is ``N x N`` (``N`` the rows of ``X``) of ``X``'s dtype and
    device (a ``(block, info)`` pair for a factor), else ``None``."""
    if blocks is None:
        return None
    item = blocks.get(key)
    t = item[0] if isinstance(item, tuple) else item
    n = X.shape[0]
    if t is None or tuple(t.shape) != (n, n) or t.dtype != X.dtype or t.device != X.device:
        return None
    return item


def square_distances(X: torch.Tensor, Z: torch.Tensor | None = None, out: torch.Tensor | None = None
                     ) -> torch.Tensor:
    """``|x_i - z_j|^2`` (``X`` against itself if ``Z`` is ``None``), clamped at zero.

    :param out: an ``(N, N)`` tensor to write ``X``'s own distances into (``Z`` ``None`` only).
    """
    if Z is None:
        x2 = (X * X).sum(-1)
        if out is not None:
            return torch.addmm(x2[:, None], X, X.T, alpha=-2.0, out=out).add_(x2[None, :]).clamp_min_(0.0)
        r2 = torch.addmm(x2[:, None], X, X.T, alpha=-2.0).add_(x2[None, :])
    else:
        r2 = torch.addmm((X * X).sum(-1)[:, None] + (Z * Z).sum(-1)[None, :], X, Z.T, alpha=-2.0)
    return r2.clamp_min_(0.0)


def kernel_from_r2(kind: str, r2: torch.Tensor, variance: torch.Tensor, lengthscale: torch.Tensor,
                   need_grad: bool = False) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
    """``(K, dK/dr2, l * dK/dl)`` of an isotropic kernel from unscaled squared distances (no autograd)."""
    v = variance
    l2 = lengthscale * lengthscale
    if kind == "rbf":
        K = torch.exp(r2 * (-0.5 / l2)).mul_(v)
        if not need_grad:
            return K, None, None
        dr2 = K * (-0.5 / l2)
        ldl = K * r2 / l2
        return K, dr2, ldl
    s2 = r2 / l2
    r = (s2 + _EPS).sqrt_()
    if kind == "matern32":
        E = torch.exp(r * -_SQRT3)
        K = (1.0 + _SQRT3 * r).mul_(E).mul_(v)
        if not need_grad:
            return K, None, None
        dr2 = E * (-1.5 * v / l2)
        ldl = E * s2 * (3.0 * v)
        return K, dr2, ldl
    if kind == "matern52":
        E = torch.exp(r * -_SQRT5)
        poly = 1.0 + _SQRT5 * r
        K = (poly + (5.0 / 3.0) * s2).mul_(E).mul_(v)
        if not need_grad:
            return K, None, None
        pe = poly.mul_(E)
        dr2 = pe * (-5.0 * v / (6.0 * l2))
        ldl = pe * s2 * (5.0 * v / 3.0)
        return K, dr2, ldl
    raise ValueError(f"no fused kernel {kind!r}")


def kernel_vector(kind: str, r2: np.ndarray, variance: float, lengthscale: float) -> np.ndarray:
    """The kernel of :func:`kernel_from_r2` in numpy (values only), for predictions at a few points."""
    if kind == "rbf":
        return variance * np.exp((-0.5 / lengthscale ** 2) * r2)
    r = np.sqrt(r2 / lengthscale ** 2 + _EPS)
    if kind == "matern32":
        s = _SQRT3 * r
        return variance * (1.0 + s) * np.exp(-s)
    s = _SQRT5 * r
    return variance * (1.0 + s + (5.0 / 3.0) * r * r) * np.exp(-s)


def _factor(K: torch.Tensor, name: str, out: tuple[torch.Tensor, torch.Tensor] | None = None
            ) -> tuple[torch.Tensor, torch.Tensor]:
    """Lower Cholesky factor of ``K``; jitter retries (and their error) only where the plain one fails.

    :param out: ``(L, info)`` of an earlier factorisation of the same shape, written into.
    """
    L, info = torch.linalg.cholesky_ex(K) if out is None else torch.linalg.cholesky_ex(K, out=out)
    if int(info) == 0 and bool(torch.isfinite(L.diagonal()).all()):
        return L, info
    return cholesky_with_jitter(K, name)[0], info


class _FusedLogMarginal(torch.autograd.Function):
    """``sum_v w_v log N(Y_v | 0, k_v(X, X) + s_v^2 I)``; inputs ``X`` then ``(variance, lengthscale, noise)`` per view.

    Per view and evaluation: one ``N x N`` kernel matrix built in place, one Cholesky factor, one inverse
    (which also gives ``alpha = K^-1 Y``), then ``G = dL/dK`` in place of the inverse and four passes over
    it for every gradient; no ``dL/dr2`` matrix is kept (``dL/dX`` is accumulated from ``G``'s row sums).
    """

    @staticmethod
    def forward(ctx, X: torch.Tensor, meta: tuple, *hyper: torch.Tensor) -> torch.Tensor:  # type: ignore[override]
        kinds, Ys, names, weights = meta
        need = any(ctx.needs_input_grad)
        N = X.shape[0]
        blocks = getattr(_local, "blocks", None)  # the last evaluation's blocks, written into (see workspace)
        r2 = square_distances(X, out=_reuse(blocks, "r2", X))
        total = torch.zeros((), dtype=X.dtype, device=X.device)
        gX = torch.zeros_like(X) if need else None
        grads: list[torch.Tensor] = []
        for k, (kind, Y, name, w) in enumerate(zip(kinds, Ys, names, weights)):
            v, l, s = hyper[3 * k], hyper[3 * k + 1], hyper[3 * k + 2]
            l2 = l * l
            r = None
            if kind == "rbf":
                Kb = _reuse(blocks, (k, "K"), X)
                K = (r2.mul(-0.5 / l2) if Kb is None else torch.mul(r2, -0.5 / l2, out=Kb)).exp_()
            else:
                s2 = r2 / l2
                r = s2.add(_EPS).sqrt_()
                if kind == "matern32":
                    K = (1.0 + _SQRT3 * r).mul_(torch.exp(r * -_SQRT3))
                else:
                    K = s2.mul_(5.0 / 3.0).add_(r, alpha=_SQRT5).add_(1.0).mul_(torch.exp(r * -_SQRT5))
                del s2
            K.mul_(v)
            K.diagonal().add_(s)
            L, info = _factor(K, name, _reuse(blocks, (k, "L"), X))
            D = Y.shape[1]
            if need:
                Gb = _reuse(blocks, (k, "G"), X)
                G = torch.cholesky_inverse(L) if Gb is None else torch.cholesky_inverse(L, out=Gb)
                if blocks is not None:  # LAPACK's column-major result, written into next time
                    blocks.update({"r2": r2, (k, "L"): (L, info), (k, "G"): G})
                    if kind == "rbf":
                        blocks[(k, "K")] = K
                # G becomes dL/dK = (alpha alpha^T - D K^-1) / 2
                if not G.is_contiguous():  # LAPACK's column-major result: the transpose of a symmetric matrix
                    G = G.T if G.T.is_contiguous() else G.contiguous()
                alpha = G @ Y
            else:
                alpha = torch.cholesky_solve(Y, L)
            total = total + w * (-0.5 * (Y * alpha).sum() - D * L.diagonal().log().sum() - 0.5 * N * D * _LOG_2PI)
            del L
            if not need:
                continue
            G.mul_(-0.5 * D * w).addmm_(alpha, alpha.T, alpha=0.5 * w)
            gs = G.diagonal().sum()
            K.diagonal().sub_(s)  # back to the noiseless kernel matrix
            if kind == "rbf":
                H = G.mul_(K)  # G * k
                gv = None
                coef = -0.5 / l2  # dk/dr2 = coef * k
                glf = 1.0 / (l2 * l)  # dk/dl = k r2 / l^3
            elif kind == "matern32":
                gv = torch.dot(G.view(-1), K.view(-1)) / v
                H = G.mul_(torch.exp(r * -_SQRT3))
                coef = -1.5 * v / l2
                glf = 3.0 * v / (l2 * l)
            else:
                gv = torch.dot(G.view(-1), K.view(-1)) / v
                H = G.mul_((1.0 + _SQRT5 * r).mul_(torch.exp(r * -_SQRT5)))
                coef = -5.0 * v / (6.0 * l2)
                glf = (5.0 / 3.0) * v / (l2 * l)
            del K, r
            rows = H.sum(1, keepdim=True)
            if gv is None:
                gv = rows.sum() / v
            gl = glf * torch.dot(H.view(-1), r2.view(-1))
            gX += (4.0 * coef) * (rows * X - H @ X)
            grads.extend([gv.reshape(v.shape), gl.reshape(l.shape), gs.reshape(s.shape)])
            del G, H
        if need:
            ctx.save_for_backward(gX, *grads)
        return total

    @staticmethod
    def backward(ctx, grad: torch.Tensor):  # type: ignore[override]
        gX, *grads = ctx.saved_tensors
        return (gX * grad, None, *[g * grad for g in grads])


def fused_log_marginal(X: torch.Tensor, kinds: Sequence[str], Ys: Sequence[torch.Tensor], names: Sequence[str],
                       hypers: Sequence[torch.Tensor], weights: Sequence[float] | None = None) -> torch.Tensor:
    """The joint log marginal of every view at latent points ``X`` (differentiable in ``X`` and ``hypers``).

    :param kinds: each view's :func:`fused_kind`.
    :param Ys: each view's ``(N, D_v)`` standardised targets.
    :param names: view names (named in a factorisation error).
    :param hypers: ``variance, lengthscale, noise`` of each view in turn (constrained values, 0-dim).
    :param weights: a factor on each view's log marginal (default: 1 each).
    """
    w = tuple(1.0 for _ in kinds) if weights is None else tuple(float(x) for x in weights)
    if len(w) != len(kinds):
        raise ValueError(f"{len(w)} weights for {len(kinds)} views")
    return _FusedLogMarginal.apply(X, (tuple(kinds), tuple(Ys), tuple(names), w), *hypers)
