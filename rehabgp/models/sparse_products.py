"""The ``N``-sized products of the sparse bound, forward and backward by hand, in NumPy on the CPU.

For an RBF view, the VFE bound (:mod:`rehabgp.models.sparse`) reads the ``N`` training frames only through

    E = exp(2 Zs Xs^T - |Zs|^2 - |Xs|^2)     (M x N; Zs, Xs the inputs over l sqrt(2))
    A = L^-1 E                                (M x N; L the scaled factor of K_uu)
    A A^T  (M x M)   and   P = A Y  (M x D)

and everything after is ``M x M``. Autograd differentiates these through five ``M x M x N`` products (two
forward, three backward) and a dozen ``M x N`` temporaries; by hand the backward needs one, because with
``E = L A`` the factor's gradient ``G_A E^T`` is ``(G_s A A^T + g_P P^T) L^T``, all ``M x M``:

    G_A = G_s A + g_P Y^T,      G_s = g_AAt + g_AAt^T
    dE  = L^-T G_A = (L^-T G_s) A + (L^-T g_P) Y^T
    dL^-1 = G_A E^T = (G_s A A^T + g_P P^T) L^T

The forward products are the same as autograd's path (``A`` from ``L^-1 E``, never ``A A^T`` from
``E E^T``, which squares the conditioning), so the bound keeps its digits; NumPy's BLAS runs these shapes about
twice as fast as torch's on the project machine (``A A^T`` as a symmetric rank-k update), and every step
writes in place: inside a fit (:func:`~rehabgp.models.fused.workspace`) into the four ``M x N`` blocks of the
evaluation before, lent to one forward and its backward at a time.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import torch

from rehabgp.models.fused import current_workspace

__all__ = ["inducing_products", "uses_numpy_products"]


def uses_numpy_products(*tensors: torch.Tensor) -> bool:
    """Whether :func:`inducing_products` runs for these tensors: all float64 on the CPU."""
    return all(t.device.type == "cpu" and t.dtype == torch.float64 for t in tensors)


def _array(t: torch.Tensor) -> np.ndarray:
    return t.detach().numpy()


class _Blocks:
    """A view's four ``M x N`` arrays, kept by the running :func:`~rehabgp.models.fused.workspace` and lent to one
    forward and its backward at a time (an evaluation whose backward has not run yet keeps them)."""

    def __init__(self, shape: tuple[int, int]):
        self.arrays = [np.empty(shape) for _ in range(4)]
        self.lent = False


class _Lease:
    """The loan of a :class:`_Blocks` to one forward: returned by its backward, or when its graph is freed without
    one (an evaluation abandoned by a failed objective), so that the next evaluations reuse the blocks again."""

    def __init__(self, entry: _Blocks):
        self.entry: _Blocks | None = entry
        entry.lent = True

    def end(self) -> None:
        if self.entry is not None:
            self.entry.lent = False
            self.entry = None

    def __del__(self) -> None:
        self.end()


def _borrow(key: Any, shape: tuple[int, int]) -> _Blocks | None:
    blocks = current_workspace()
    if blocks is None:
        return None
    entry = blocks.get(key)
    if entry is None or entry.arrays[0].shape != shape:
        entry = blocks[key] = _Blocks(shape)
    return None if entry.lent else entry


class _InducingProducts(torch.autograd.Function):
    @staticmethod
    def forward(ctx: Any, Zs: torch.Tensor, Xs: torch.Tensor, L_inv: torch.Tensor, L: torch.Tensor,
                Y: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        zs, xs, linv, y = _array(Zs), _array(Xs), _array(L_inv), _array(Y)
        shape = (zs.shape[0], xs.shape[0])
        # inside a fit, the blocks of the evaluation before are written into (no M x N block mapped afresh)
        entry = _borrow(("sparse_products", y.ctypes.data, y.shape), shape)
        E, A = (None, None) if entry is None else entry.arrays[:2]
        # the exponent 2 zs.xs - |zs|^2 - |xs|^2 as one product of (Q + 2)-column blocks: one pass over M x N
        left = np.concatenate([zs, -(zs * zs).sum(1, keepdims=True), -np.ones((zs.shape[0], 1))], axis=1)
        right = np.concatenate([2.0 * xs, np.ones((xs.shape[0], 1)), (xs * xs).sum(1, keepdims=True)], axis=1)
        E = np.matmul(left, right.T, out=E)
        torch.exp(torch.from_numpy(E), out=torch.from_numpy(E))  # torch's vectorised exp: 2.5x NumPy's here
        A = np.matmul(linv, E, out=A)
        AAt = A @ A.T  # NumPy sees the transpose of the same buffer: a symmetric rank-k update
        P = A @ y
        if any(ctx.needs_input_grad):
            ctx.arrays = (zs, xs, linv, _array(L), y, E, A, AAt, P)
            ctx.entry = entry
            ctx.lease = None if entry is None else _Lease(entry)
        return torch.from_numpy(AAt), torch.from_numpy(P)

    @staticmethod
    def backward(ctx: Any, g_AAt: torch.Tensor | None, g_P: torch.Tensor | None) -> tuple[Any, ...]:
        zs, xs, linv, L, y, E, A, AAt, P = ctx.arrays
        entry = ctx.entry
        dE, extra = (None, None) if entry is None else entry.arrays[2:]
        M, D = A.shape[0], y.shape[1]
        Gs = np.zeros((M, M)) if g_AAt is None else _array(g_AAt)
        Gs = Gs + Gs.T
        gp = np.zeros((M, D)) if g_P is None else _array(g_P)
        dE = np.matmul(linv.T @ Gs, A, out=dE)
        dE += np.matmul(linv.T @ gp, y.T, out=extra)
        d_linv = (Gs @ AAt + gp @ P.T) @ L.T
        dE *= E  # through the exp: d arg
        row, col = dE.sum(1), dE.sum(0)
        d_zs = 2.0 * (dE @ xs) - 2.0 * zs * row[:, None]
        d_xs = 2.0 * (dE.T @ zs) - 2.0 * xs * col[:, None]
        ctx.arrays = None
        if ctx.lease is not None:
            ctx.lease.end()
        return (torch.from_numpy(d_zs), torch.from_numpy(d_xs), torch.from_numpy(d_linv), None, None)


def inducing_products(Zs: torch.Tensor, Xs: torch.Tensor, L_inv: torch.Tensor, L: torch.Tensor,
                      Y: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """``(A A^T, A Y, tr(A A^T))`` with ``A = L^-1 exp(2 Zs Xs^T - |Zs|^2 - |Xs|^2)``, differentiable in ``Zs``,
    ``Xs`` and ``L_inv`` (``L`` is ``L_inv``'s inverse, read only to form the factor's gradient; ``Y`` is constant).

    :param Zs: ``(M, Q)`` inducing inputs over ``l sqrt(2)``.
    :param Xs: ``(N, Q)`` latent points over ``l sqrt(2)``.
    :param L_inv: ``(M, M)`` inverse of the lower factor ``L``.
    :param Y: ``(N, D)`` targets.
    """
    AAt, P = _InducingProducts.apply(Zs, Xs, L_inv, L, Y)
    return AAt, P, AAt.diagonal().sum()
