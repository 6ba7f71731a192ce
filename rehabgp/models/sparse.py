"""The sparse variant: one inducing-point GP per view with Titsias' variational free energy bound.

Each view ``v`` keeps ``M`` inducing inputs ``Z_v`` (``M x Q``, learned in the latent space with
everything else) and replaces the exact log marginal by the collapsed VFE bound (Titsias 2009,
as Pyro's ``SparseGPRegression(approx="VFE")`` and GPflow's ``SGPR``)::

    F = sum_d log N(y_d | 0, Q_ff + s^2 I) - D / (2 s^2) tr(K_ff - Q_ff),   Q_ff = K_fu K_uu^-1 K_uf

computed through ``A = L_uu^-1 K_uf / s`` and ``B = I + A A^T`` in ``O(N M^2 + N M D)``. With the
back constraint over ``M`` centres (see :mod:`rehabgp.models.backconstraint`) no step of an
evaluation grows as ``N^2``. Prediction uses the optimal variational posterior:
``mean(x) = k(x, Z) L_uu^-T L_B^-T c`` and ``var(x) = k(x, x) - |L_uu^-1 k_u|^2 + |L_B^-1 L_uu^-1 k_u|^2``.
"""
from __future__ import annotations

import math
from typing import Any

import torch
from pyro.contrib.gp.parameterized import Parameterized
from pyro.nn.module import PyroParam
from torch import nn
from torch.distributions import constraints

from rehabgp.errors import ConfigError, DataError
from rehabgp.models.fused import fused_kind
from rehabgp.models.kernels import hyper_log_prior, make_prior
from rehabgp.models.linalg import cholesky_with_jitter
from rehabgp.models.sparse_products import inducing_products, uses_numpy_products

__all__ = ["SparseGPView", "kmeans", "inducing_points", "UU_JITTER", "AUTO_BUDGET", "AUTO_MIN", "AUTO_MAX",
           "KMEANS_MAX_POINTS"]

_LOG_2PI = math.log(2.0 * math.pi)
#: relative jitter always added to ``K_uu`` (times the kernel variance)
UU_JITTER = 1e-6
#: ``inducing="auto"``: ``M = sqrt(AUTO_BUDGET / N)`` inducing points per view, within ``[AUTO_MIN, AUTO_MAX]``. An
#: evaluation costs ``O(N M^2)``, so its cost stays near that of ``N = 1,000, M = 192`` (4.2 % over the exact model's
#: held-out error on the benchmark, M = 64 there: 12.6 %) until the floor; more frames need no more points to cover
#: the same motions, so past the floor the cost grows linearly in N
AUTO_BUDGET = 1000 * 192 ** 2
AUTO_MIN, AUTO_MAX = 64, 256
#: :func:`kmeans` of more rows than this runs on this many evenly spaced ones (its cost is rows x centres x columns)
KMEANS_MAX_POINTS = 16384


def inducing_points(n: int, inducing: int | str | None) -> int | None:
    """The number of inducing points per view of a fit on ``n`` frames: ``inducing`` itself where it is a number
    (``None``: the exact model), for ``"auto"`` ``sqrt(AUTO_BUDGET / n)`` rounded to a multiple of 8 and clipped to
    ``[AUTO_MIN, AUTO_MAX]`` (more inducing points where they are cheap), at most ``n``."""
    if inducing != "auto":
        return inducing
    m = 8 * round(math.sqrt(AUTO_BUDGET / max(int(n), 1)) / 8)
    return max(1, min(int(n), max(AUTO_MIN, min(AUTO_MAX, m))))


def kmeans(X: torch.Tensor, k: int, seed: int = 0, iterations: int = 25) -> torch.Tensor:
    """``k`` cluster centres of the rows of ``X`` (k-means++ seeding, then Lloyd iterations); deterministic.

    Returns all rows if ``k >= len(X)``; an empty cluster keeps its previous centre.
    """
    X = X.detach()
    n = X.shape[0]
    if k < 1:
        raise ConfigError(f"need at least one centre, got {k}")
    if k >= n:
        return X.clone(memory_format=torch.contiguous_format)
    if n > KMEANS_MAX_POINTS:
        # consecutive frames of a recording are near copies: evenly spaced frames place the centres as well
        X = X[torch.linspace(0, n - 1, KMEANS_MAX_POINTS, dtype=torch.float64).round().long().to(X.device)]
        n = X.shape[0]
    gen = torch.Generator().manual_seed(int(seed))
    first = int(torch.randint(n, (1,), generator=gen, device="cpu"))
    C = [X[first]]
    d2 = ((X - X[first]) ** 2).sum(1)
    diff, d2_new = torch.empty_like(X), torch.empty_like(d2)  # written in place: no N x D block per centre
    for _ in range(1, k):
        total = float(d2.sum())
        if total <= 0.0:  # fewer distinct rows than centres
            idx = int(torch.randint(n, (1,), generator=gen, device="cpu"))
        else:
            idx = int(torch.multinomial((d2 / total).cpu(), 1, generator=gen))  # the generator is the CPU's
        C.append(X[idx])
        torch.sub(X, X[idx], out=diff).square_()
        torch.minimum(d2, torch.sum(diff, 1, out=d2_new), out=d2)
    centres = torch.stack(C)
    for _ in range(int(iterations)):
        x2 = (X * X).sum(1, keepdim=True)
        dist = x2 - 2.0 * X @ centres.T + (centres * centres).sum(1)[None, :]
        assign = dist.argmin(1)
        sums = torch.zeros_like(centres).index_add_(0, assign, X)
        counts = torch.bincount(assign, minlength=k).to(X.dtype)
        new = torch.where(counts[:, None] > 0, sums / counts.clamp_min(1.0)[:, None], centres)
        if torch.allclose(new, centres, rtol=0.0, atol=1e-10):
            centres = new
            break
        centres = new
    return centres


class SparseGPView(Parameterized):
    """One observation space's sparse GP mapping from the shared latent space (VFE bound).

    :param name: the view's name (for errors).
    :param Y: ``(N, D)`` standardised training targets.
    :param kernel: a Pyro kernel over the latent space.
    :param Z: ``(M, Q)`` initial inducing inputs.
    :param noise: initial noise variance (standardised units).
    :param noise_constraint: constraint of the noise variance (default ``> 1e-6``).
    :param noise_prior: optional prior on the noise variance.
    """

    def __init__(self, name: str, Y: torch.Tensor, kernel: nn.Module, Z: torch.Tensor, noise: float = 0.1,
                 noise_constraint: constraints.Constraint | None = None, noise_prior: Any = None):
        super().__init__()
        if Z.ndim != 2 or Z.shape[0] < 1:
            raise DataError(f"view {name!r}: inducing inputs must be an (M, Q) array, got shape {tuple(Z.shape)}")
        self.name = name
        self.register_buffer("Y", Y)
        self.kernel = kernel
        self.Z = nn.Parameter(Z.detach().double().clone(memory_format=torch.contiguous_format))
        self.noise = PyroParam(torch.tensor(float(noise), dtype=torch.float64, device=Y.device),
                               noise_constraint or constraints.greater_than(1e-6))
        self.noise_prior = None if noise_prior is None else make_prior(noise_prior)
        self._cache: dict[str, torch.Tensor] | None = None

    @property
    def dim(self) -> int:
        return int(self.Y.shape[1])

    @property
    def num_inducing(self) -> int:
        return int(self.Z.shape[0])

    def _k(self, X: torch.Tensor, Z: torch.Tensor | None = None, diag: bool = False) -> torch.Tensor:
        # ``forward``, not ``__call__`` (see GPView._k): no sharing through Pyro's global param store
        return self.kernel.forward(X, Z, diag=diag)

    def _scaled(self, Z: torch.Tensor, X: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``Z`` and ``X`` over ``l sqrt(2)`` (RBF kernel): ``k(z, x) = v exp(-|z_s - x_s|^2)``."""
        scale = 1.0 / (self.kernel.lengthscale.reshape(()) * 2.0 ** 0.5)
        return Z * scale, X * scale

    def _k_cross(self, Z: torch.Tensor, X: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | float]:
        """``(E, v)`` with ``K(Z, X) = v E`` (``M x N``): for an RBF kernel ``E`` comes from one ``addmm`` and one
        ``exp`` and ``v`` is the variance (fewer ``N x M`` passes forward and backward than the generic kernel
        call); else ``E`` is the kernel's own ``K`` and ``v = 1``."""
        if fused_kind(self.kernel) != "rbf":
            return self._k(Z, X), 1.0
        Zs, Xs = self._scaled(Z, X)
        # -r2 / (2 l^2) = 2 z.x - |z|^2 - |x|^2 in scaled units (a rounding above 0 is harmless in the exp)
        arg = torch.addmm(-(Zs * Zs).sum(1, keepdim=True) - (Xs * Xs).sum(1)[None, :], Zs, Xs.T, alpha=2.0)
        return torch.exp(arg), self.kernel.variance

    def _kuu_factor(self) -> torch.Tensor:
        Kuu = self._k(self.Z)
        jitter = UU_JITTER * Kuu.diagonal().mean()  # differentiable: the bound and its gradient agree
        Kuu = Kuu + jitter * torch.eye(Kuu.shape[0], dtype=Kuu.dtype, device=Kuu.device)
        L, _ = cholesky_with_jitter(Kuu, f"{self.name} (inducing)")
        return L

    def _terms(self, X: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """``(L_uu, L_B, c, s, tr(A A^T))`` of the bound at latent points ``X`` (``A = L_uu^-1 K_uf / s``)."""
        s = self.noise.sqrt()
        Luu = self._kuu_factor()
        # on the CPU an RBF view's N-sized products go through NumPy with a hand-written backward
        by_hand = fused_kind(self.kernel) == "rbf" and uses_numpy_products(X, self.Z, self.Y)
        E, v = (None, self.kernel.variance) if by_hand else self._k_cross(self.Z, X)
        # A = L_uu^-1 K_uf / s through the M x M inverse of the scaled factor: one product over the N frames
        # forward and two backward, where a triangular solve against the (M, N) right-hand side also copies it
        # and solves again backward; within 1e-12 of the solve at cond(K_uu) = 2.6e7. Not A A^T from K_uf K_fu
        # (GPy's order): that squares the conditioning and lost about six digits of the bound (2.5e-8 of it
        # at N = 1,500, M = 64)
        L = Luu * (s / v)
        L_inv = torch.linalg.solve_triangular(L, torch.eye(L.shape[0], dtype=L.dtype, device=L.device), upper=False)
        if by_hand:
            AAt, AY, trace_AAt = inducing_products(*self._scaled(self.Z, X), L_inv, L, self.Y)
        else:
            A = L_inv @ E
            AAt, AY = A @ A.T, A @ self.Y
            trace_AAt = AAt.diagonal().sum()
        B = AAt + torch.eye(AAt.shape[0], dtype=AAt.dtype, device=AAt.device)
        LB, _ = cholesky_with_jitter(B, self.name)
        c = torch.linalg.solve_triangular(LB * s, AY, upper=False)
        return Luu, LB, c, s, trace_AAt

    def log_marginal(self, X: torch.Tensor) -> torch.Tensor:
        """The collapsed VFE lower bound on ``log p(Y | X)``, summed over the ``D`` columns."""
        N, D = self.Y.shape
        Luu, LB, c, s, trace_AAt = self._terms(X)
        noise = self.noise
        kff = N * self.kernel.variance if fused_kind(self.kernel) else self._k(X, diag=True).sum()
        yy = getattr(self, "_yy", None)
        if yy is None:
            yy = self._yy = float((self.Y * self.Y).sum())
        bound = (-0.5 * N * D * _LOG_2PI - D * LB.diagonal().log().sum() - 0.5 * N * D * noise.log()
                 - 0.5 * yy / noise + 0.5 * (c * c).sum()
                 - 0.5 * D * kff / noise + 0.5 * D * trace_AAt)
        return bound

    def log_prior(self) -> torch.Tensor:
        return hyper_log_prior(self.kernel, self.noise, self.noise_prior)

    def condition(self, X: torch.Tensor) -> None:
        """Cache the variational posterior at the training latent points for prediction."""
        with torch.no_grad():
            Luu, LB, c, s, _ = self._terms(X)
            # mean(x) = k(x, Z) @ alpha with alpha = L_uu^-T L_B^-T c
            alpha = torch.linalg.solve_triangular(Luu.T, torch.linalg.solve_triangular(LB.T, c, upper=True),
                                                  upper=True)
        self._cache = {"Z": self.Z.detach().clone(), "Luu": Luu, "LB": LB, "alpha": alpha}

    @property
    def alpha(self) -> torch.Tensor:
        """``(M, D)`` weights of the predictive mean ``k(x, Z) @ alpha`` (after :meth:`condition`)."""
        if self._cache is None:
            raise ConfigError(f"view {self.name!r} is not conditioned: fit the model first")
        return self._cache["alpha"]

    def mean_support(self) -> tuple[torch.Tensor, torch.Tensor]:
        """``(Z, alpha)``: the posterior mean is ``k(x, Z) alpha`` (standardised units)."""
        if self._cache is None:
            raise ConfigError(f"view {self.name!r} is not conditioned: fit the model first")
        return self._cache["Z"], self._cache["alpha"]

    def predict(self, Xs: torch.Tensor, full_cov: bool = False, include_noise: bool = False, grad: bool = False
                ) -> tuple[torch.Tensor, torch.Tensor]:
        """Posterior mean ``(M, D)`` and variance ``(M,)`` (or covariance ``(M, M)``), standardised units.

        :param grad: keep the graph from ``Xs`` (to differentiate with respect to the inputs, e.g. latent points
            refined on the view: :mod:`rehabgp.models.refine`); without it nothing is recorded.
        """
        if self._cache is None:
            raise ConfigError(f"view {self.name!r} is not conditioned: fit the model first")
        Z, Luu, LB, alpha = (self._cache[k] for k in ("Z", "Luu", "LB", "alpha"))
        with torch.set_grad_enabled(grad):
            E, v = self._k_cross(Z, Xs)
            Kus = E * v
            mean = Kus.T @ alpha
            t1 = torch.linalg.solve_triangular(Luu, Kus, upper=False)
            t2 = torch.linalg.solve_triangular(LB, t1, upper=False)
            if full_cov:
                cov = self._k(Xs) - t1.T @ t1 + t2.T @ t2
                if include_noise:
                    cov = cov + self.noise * torch.eye(Xs.shape[0], dtype=Xs.dtype, device=Xs.device)
                return mean, cov
            var = (self._k(Xs, diag=True) - (t1 ** 2).sum(0) + (t2 ** 2).sum(0)).clamp_min(0.0)
            if include_noise:
                var = var + self.noise
            return mean, var
