"""Cholesky factorisation with jitter retries and a clear error."""
from __future__ import annotations

from typing import Sequence

import torch

from rehabgp.errors import NumericalError

__all__ = ["DEFAULT_JITTERS", "cholesky", "cholesky_with_jitter", "gaussian_log_marginal", "guarded_loss",
           "fixed_features_map"]

DEFAULT_JITTERS: tuple[float, ...] = (0.0, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2)


def cholesky_with_jitter(K: torch.Tensor, view: str = "?", jitters: Sequence[float] = DEFAULT_JITTERS,
                         ) -> tuple[torch.Tensor, float]:
    """Lower Cholesky factor of ``K``, adding ``jitter * mean(diag K)`` to the diagonal until it succeeds.

    :param K: a symmetric ``(N, N)`` matrix (or a batch).
    :param view: the view or model part named in the error.
    :param jitters: relative jitters tried in order.
    :returns: ``(L, jitter used)``.
    :raises NumericalError: if every jitter fails (names the view and the largest jitter tried).
    """
    if not torch.isfinite(K).all():
        raise NumericalError(f"view {view!r}: kernel matrix holds NaN or inf (parameters diverged)")
    scale = K.diagonal(dim1=-2, dim2=-1).mean().detach().clamp_min(1e-12)
    eye = torch.eye(K.shape[-1], dtype=K.dtype, device=K.device)
    for jitter in jitters:
        Kj = K if jitter == 0.0 else K + (jitter * scale) * eye
        L, info = torch.linalg.cholesky_ex(Kj)
        if not bool((info != 0).any()):
            return L, float(jitter)
    raise NumericalError(
        f"view {view!r}: Cholesky factorisation failed even with jitter {jitters[-1]:g} x mean diagonal "
        f"(tried {', '.join(f'{j:g}' for j in jitters)}); the kernel matrix is not positive definite"
    )


def cholesky(K: torch.Tensor, view: str = "?", jitters: Sequence[float] = DEFAULT_JITTERS) -> torch.Tensor:
    """:func:`cholesky_with_jitter` without the jitter."""
    return cholesky_with_jitter(K, view, jitters)[0]


class _GaussianLogMarginal(torch.autograd.Function):
    """``log N(Y | 0, K)`` summed over columns, with the analytic gradient
    ``dL/dK = (alpha alpha^T - D K^-1) / 2``: one Cholesky and one inverse per evaluation,
    instead of differentiating through the factorisation."""

    @staticmethod
    def forward(ctx, K: torch.Tensor, Y: torch.Tensor, view: str) -> torch.Tensor:  # type: ignore[override]
        L, _ = cholesky_with_jitter(K, view)
        alpha = torch.cholesky_solve(Y, L)
        N, D = Y.shape
        value = -0.5 * (Y * alpha).sum() - D * L.diagonal().log().sum() - 0.5 * N * D * _LOG_2PI
        ctx.save_for_backward(L, alpha)
        ctx.D = D
        return value

    @staticmethod
    def backward(ctx, grad: torch.Tensor):  # type: ignore[override]
        L, alpha = ctx.saved_tensors
        Kinv = torch.cholesky_inverse(L)
        grad_K = 0.5 * (alpha @ alpha.T - ctx.D * Kinv) * grad
        grad_Y = -alpha * grad if ctx.needs_input_grad[1] else None
        return grad_K, grad_Y, None


_LOG_2PI = 1.8378770664093453


def gaussian_log_marginal(K: torch.Tensor, Y: torch.Tensor, view: str = "?") -> torch.Tensor:
    """``sum_d log N(Y[:, d] | 0, K)`` with a Cholesky jitter retry and an analytic gradient in ``K``.

    :param K: ``(N, N)`` covariance (kernel plus noise).
    :param Y: ``(N, D)`` targets.
    :param view: named in the error if the factorisation fails.
    """
    return _GaussianLogMarginal.apply(K, Y, view)


#: the loss returned for parameters where the objective cannot be evaluated
FAILED_LOSS = 1e25


def guarded_loss(objective, params) -> torch.Tensor:
    """``objective()`` with its gradient, or :data:`FAILED_LOSS` with zero gradients where it fails.

    A line search that steps into parameters where the kernel matrix is not positive
    definite (or overflows) sees a very large loss and backtracks, instead of crashing.
    """
    try:
        loss = objective()
        if not torch.isfinite(loss):
            raise NumericalError("objective is not finite")
        loss.backward()
        return loss.detach()
    except NumericalError:
        for p in params:
            if p.grad is not None:
                p.grad.zero_()
        return torch.tensor(FAILED_LOSS, dtype=torch.float64)


class _FixedFeaturesMap(torch.autograd.Function):
    """``bias + Phi @ W`` for constant features ``Phi``; the weights' gradient as ``(dX^T Phi)^T``.

    Autograd's ``Phi^T @ dX`` is the same product, but BLAS runs a tall ``Phi`` transposed against a
    skinny ``dX`` (``Q`` columns) several times slower than the other way round (4.8x at 100,000 x 256,
    ``Q = 3``, one thread), and at large ``N`` that product is the costliest step of a sparse evaluation.
    """

    @staticmethod
    def forward(ctx, phi: torch.Tensor, weights: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
        ctx.save_for_backward(phi)
        return torch.addmm(bias, phi, weights)

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        (phi,) = ctx.saved_tensors
        if phi.device.type == "cpu" and grad.device.type == "cpu":  # NumPy's BLAS: 1.7x torch's on this product
            return None, torch.from_numpy((grad.detach().numpy().T @ phi.numpy()).T), grad.sum(0)
        return None, (grad.T @ phi).T, grad.sum(0)


def fixed_features_map(phi: torch.Tensor, weights: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
    """``bias + phi @ weights`` with no gradient for ``phi`` and a fast one for the weights (see above)."""
    return _FixedFeaturesMap.apply(phi, weights, bias)
