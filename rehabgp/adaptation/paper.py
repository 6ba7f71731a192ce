"""The paper's update: gradient descent on the patient's back-constraint weights ``W_P``.

Section 3.3 writes the update as ``W_P* = argmax_{W_P} p(Y_p | X*, Phi_Y)``: the patient's
sequence ``Y_p`` and the ideal latent trajectory ``X*`` under the therapist's human GP
(hyperparameters ``Phi_Y``). Read literally that likelihood does not depend on ``W_P``; what
it asks for is that the patient's sequence, seen through its own back constraint, *is*
the ideal demonstration for the shared model: a patient pose ``y_t`` and the therapist's
ideal pose at the same time must share one latent point. We therefore maximise the
therapist GP's likelihood of the ideal poses at the patient's latent points,

    E_gp(W_P) = 1/(T D) sum_t |mu_Y(h_P(y_t; W_P)) - mu_Y(x*_t)|^2 / (2 s_Y^2),

where ``mu_Y`` is the human GP's posterior mean (standardised units, ``D`` features, noise
``s_Y^2``): the latent points are matched to ``X*`` in the GP's own geometry (directions in
which the human GP does not change cost nothing, its lengthscale sets the scale). The shared
model's likelihood at a latent point is that of both its views, ``p(Y, Z | X) = p(Y | X) p(Z | X)``;
the same term on the robot view (``mu_Z``, ``s_Z^2``) can be added with ``robot_weight`` (off by
default, as the paper names ``Phi_Y`` only; it compares GP means, no ground truth enters). An
optional plain latent term ``latent_weight * 1/T sum_t |(h_P(y_t) - x*_t) / l|^2 / 2`` (``l``: the
human kernel's lengthscale) can be added too.

Two regularisers keep the rest of the therapist's knowledge:

* ``weight_decay * |W_P - W_ref|^2 / |W_ref|^2`` (plus the same on the bias): the pull
  towards the therapist's weights the paper's "update" implies;
* an anchor ``anchor_weight * mean_c a_c |(h_P(c) - h_ref(c)) / l|^2 / 2`` over the back
  constraint's centres ``c`` (the therapist's training poses): the patient's latent map must
  stay the therapist's on every training pose the patient did not show. ``a_c`` is 0 near the
  patient's frames and 1 away from them: ``a_c = 1 - exp(-(d_c / r)^p / 2)`` with ``d_c`` the
  distance of ``c`` to the nearest patient frame in the back constraint's feature space, ``r``
  ``anchor_radius`` back-constraint bandwidths and ``p`` = ``anchor_sharpness`` (4: a sharp
  release, so the centres the patient's frames lie on, about 0.07 bandwidths from them, are
  free while poses a quarter of a bandwidth away are held). ``anchor_space: latent`` measures
  ``d_c`` between ``h_ref(c)`` and the patient's latent points instead (``r``: ``latent_radius``
  human-GP lengthscales), ``both`` takes the larger weight. The RBF features are wide
  (bandwidth: the median pairwise distance), so without the anchor an update for one error
  (RTK "arms not raised") also moves the latent images of other poses (RTK "arms not
  outstretched", about a quarter of a bandwidth away from them): on default-trained models
  their RMSE moved by 30 to 55% without it and by under 4% with it.

``W_ref`` / ``h_ref`` is the therapist's constraint for a new patient role (or the role's
weights before this update when it is adapted further). The objective is minimised per body
part by L-BFGS (default) or Adam over ``W_P`` and ``b_P`` only, in whitened coordinates
(:meth:`PaperAdaptation._whitening`: the regularisers become ``|v|^2``), which converges in
tens of iterations where the raw weights (nearly collinear RBF features) need thousands.
"""
from __future__ import annotations

from typing import Any

import torch

from rehabgp.adaptation.base import AdaptationStrategy, PartProblem, gp_mean
from rehabgp.errors import ConfigError

__all__ = ["PaperAdaptation"]


class PaperAdaptation(AdaptationStrategy):
    """Optimise ``W_P`` (and ``b_P``) so the patient's sequence maps onto ``X*`` (module docstring).

    :param gp_weight: weight of the GP-likelihood term ``E_gp``.
    :param robot_weight: weight of the same term on the robot view (the other view of the shared
        model: ``mu_Z`` and ``s_Z^2`` for ``mu_Y`` and ``s_Y^2``; 0: off).
    :param latent_weight: weight of the plain latent distance term (0: off).
    :param weight_decay: pull of ``W_P`` towards the reference weights (relative squared norm).
    :param anchor_weight: weight of the anchor on the therapist's training poses (0: off).
    :param anchor_radius: the anchor is released within about this many back-constraint
        bandwidths of the patient's frames (feature-space distance).
    :param latent_radius: the same in human-GP lengthscales around the patient's therapist-latent
        points (``anchor_space: latent`` or ``both``).
    :param anchor_space: ``features``, ``latent`` or ``both`` (anchored where either says far).
    :param anchor_sharpness: exponent ``p`` of the release ``1 - exp(-(d / r)^p / 2)`` (2: Gaussian).
    :param optimizer: ``lbfgs`` or ``adam``.
    :param max_iter: optimiser iterations per body part.
    :param lr: learning rate (Adam) or initial step (L-BFGS), in the whitened parameters.
    :param tol: L-BFGS tolerance on the change of the objective.
    :param adapt_bias: also fit the bias ``b_P``.
    :param threads: torch threads while adapting (``None``: torch's setting); see
        :func:`~rehabgp.adaptation.base.torch_threads`.
    """

    name = "paper"

    def __init__(self, gp_weight: float = 1.0, robot_weight: float = 0.0, latent_weight: float = 0.0,
                 weight_decay: float = 0.01, anchor_weight: float = 30.0, anchor_radius: float = 0.15,
                 optimizer: str = "lbfgs", max_iter: int = 200, lr: float = 1.0, tol: float = 1e-10,
                 adapt_bias: bool = True, threads: int | None = 1, anchor_space: str = "features",
                 latent_radius: float = 1.0, anchor_sharpness: float = 4.0):
        super().__init__()
        self.anchor_sharpness = float(anchor_sharpness)
        if anchor_space not in ("features", "latent", "both"):
            raise ConfigError(f"anchor_space must be 'features', 'latent' or 'both', got {anchor_space!r}")
        self.anchor_space = anchor_space
        self.latent_radius = float(latent_radius)
        if optimizer not in ("lbfgs", "adam"):
            raise ConfigError(f"optimizer must be 'lbfgs' or 'adam', got {optimizer!r}")
        if min(gp_weight, robot_weight, latent_weight, weight_decay, anchor_weight) < 0:
            raise ConfigError("adaptation weights must be >= 0")
        if gp_weight == 0 and robot_weight == 0 and latent_weight == 0:
            raise ConfigError("gp_weight, robot_weight and latent_weight are all 0: nothing pulls the patient "
                              "towards X*")
        if anchor_radius <= 0 or latent_radius <= 0 or anchor_sharpness <= 0:
            raise ConfigError(f"anchor_radius, latent_radius and anchor_sharpness must be > 0, got {anchor_radius}, "
                              f"{latent_radius}, {anchor_sharpness}")
        self.gp_weight = float(gp_weight)
        self.robot_weight = float(robot_weight)
        self.latent_weight = float(latent_weight)
        self.weight_decay = float(weight_decay)
        self.anchor_weight = float(anchor_weight)
        self.anchor_radius = float(anchor_radius)
        self.optimizer = optimizer
        self.max_iter = int(max_iter)
        self.lr = float(lr)
        self.tol = float(tol)
        self.adapt_bias = bool(adapt_bias)
        self.threads = None if not threads else int(threads)

    def config(self) -> dict[str, Any]:
        return {"name": self.name, "gp_weight": self.gp_weight, "robot_weight": self.robot_weight,
                "latent_weight": self.latent_weight,
                "weight_decay": self.weight_decay, "anchor_weight": self.anchor_weight,
                "anchor_radius": self.anchor_radius, "optimizer": self.optimizer, "max_iter": self.max_iter,
                "lr": self.lr, "tol": self.tol, "adapt_bias": self.adapt_bias, "threads": self.threads,
                "anchor_space": self.anchor_space, "latent_radius": self.latent_radius,
                "anchor_sharpness": self.anchor_sharpness}

    # ------------------------------------------------------------------ objective
    def _anchor_weights(self, problem: PartProblem) -> torch.Tensor:
        """``a_c``: 0 at the patient's frames, 1 far from them (``anchor_space``: where distances are measured)."""
        ref = problem.reference
        with torch.no_grad():
            weights = []
            if self.anchor_space in ("latent", "both"):
                # in the therapist's latent space, in units of the human GP's lengthscale
                scale = problem.view.kernel.lengthscale.detach().mean()
                hC = ref.features(ref.centres) @ ref.weights + ref.bias
                hP = torch.cat([problem.reference_latent(k) for k in range(len(problem.inputs))])
                d = torch.cdist(hC / scale, hP / scale).min(1).values
                weights.append(1.0 - torch.exp(-0.5 * (d / self.latent_radius) ** self.anchor_sharpness))
            if self.anchor_space in ("features", "both"):
                d = torch.cdist(ref.centres, torch.cat(problem.inputs)).min(1).values
                r = self.anchor_radius * ref.bandwidth
                weights.append(1.0 - torch.exp(-0.5 * (d / r) ** self.anchor_sharpness))
            return torch.stack(weights).max(0).values

    def _data_term(self, problem: PartProblem) -> Any:
        """``data(k, h)``: the pull of sequence ``k``'s latent points ``h`` towards ``X*``."""
        lengthscale = problem.view.kernel.lengthscale.detach()
        terms = []
        if self.gp_weight:
            terms.append((self.gp_weight, problem.view))
        if self.robot_weight:
            robot = problem.model.views[[n for n in problem.model.view_names if n != problem.view.name][0]]
            terms.append((self.robot_weight, robot))
        pulls = []
        with torch.no_grad():
            for weight, view in terms:
                pulls.append((weight, view, float(view.noise.detach()), [gp_mean(view, x) for x in problem.targets]))

        def data(k: int, h: torch.Tensor) -> torch.Tensor:
            total = torch.zeros((), dtype=torch.float64)
            for weight, view, noise, ideal in pulls:
                total = total + weight * ((gp_mean(view, h) - ideal[k]) ** 2).mean() / (2.0 * noise)
            if self.latent_weight:
                total = total + self.latent_weight * (((h - problem.targets[k]) / lengthscale) ** 2).sum(1).mean() / 2.0
            return total

        return data

    def objective(self, problem: PartProblem) -> Any:
        """``loss(W, b)``: the objective of the module docstring for one part, in ``(W_P, b_P)``."""
        view = problem.view
        lengthscale = view.kernel.lengthscale.detach()
        ref = problem.reference
        W_ref, b_ref = ref.weights.detach(), ref.bias.detach()
        w_norm = float((W_ref ** 2).sum()) + float((b_ref ** 2).sum()) + 1e-12
        data = self._data_term(problem)
        a = self._anchor_weights(problem) if self.anchor_weight else None
        Phi_C = ref.features(ref.centres) if self.anchor_weight else None

        def loss(W: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
            total = sum(data(k, problem.latent(W, b, k)) for k in range(len(problem.targets))) / len(problem.targets)
            if self.weight_decay:
                total = total + self.weight_decay * (((W - W_ref) ** 2).sum() + ((b - b_ref) ** 2).sum()) / w_norm
            if a is not None:
                dh = Phi_C @ (W - W_ref) + (b - b_ref)
                total = total + self.anchor_weight * (a[:, None] * (dh / lengthscale) ** 2).sum(1).mean() / 2.0
            return total

        return loss

    def _whitening(self, problem: PartProblem) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        """Per latent column ``q``: ``P_q`` with ``theta_q = P_q v_q`` and the regulariser's gain in ``v``.

        ``theta_q = [dW[:, q]; db_q]``; both regularisers are one quadratic form
        ``sum_q theta_q^T H_q theta_q``, ``H_q = wd / |W_ref|^2 I + anchor / (2 l_q^2) J_C^T diag(a) J_C / M``
        (``J_C = [K(C, C), 1]``). With ``P_q = H_q^{-1/2}`` it is ``|v|^2``: L-BFGS then sees a
        well-conditioned problem (the raw weights are very ill-conditioned: the RBF features of
        nearby centres are nearly collinear).
        """
        ref = problem.reference
        W_ref, b_ref = ref.weights.detach(), ref.bias.detach()
        M, Q = W_ref.shape
        n = M + 1 if self.adapt_bias else M
        lengthscale = problem.view.kernel.lengthscale.detach().reshape(-1).expand(Q)   # scalar or ARD
        w_norm = float((W_ref ** 2).sum()) + float((b_ref ** 2).sum()) + 1e-12
        with torch.no_grad():
            if self.anchor_weight:
                J_C = ref.features(ref.centres)
                if self.adapt_bias:
                    J_C = torch.cat([J_C, torch.ones(M, 1, dtype=J_C.dtype)], 1)
                a = self._anchor_weights(problem)
                A = J_C.T @ (a[:, None] * J_C) / M
                s, U = torch.linalg.eigh(0.5 * (A + A.T))
                s = s.clamp_min(0.0)
            else:
                s, U = torch.zeros(n, dtype=torch.float64), torch.eye(n, dtype=torch.float64)
            scales, gains = [], []
            for q in range(Q):
                lam = self.weight_decay / w_norm + self.anchor_weight / (2.0 * float(lengthscale[q]) ** 2) * s
                floor = 1e-10 * max(float(lam.max()), 1e-12)
                safe = torch.where(lam > floor, lam, torch.ones_like(lam))
                scales.append(U * safe.rsqrt()[None, :])        # P_q = U diag(safe^-1/2)
                gains.append(torch.where(lam > floor, torch.ones_like(lam), torch.zeros_like(lam)))
        return scales, gains

    # ------------------------------------------------------------------ optimisation
    def adapt_part(self, problem: PartProblem) -> dict[str, Any]:
        ref = problem.reference
        W_ref, b_ref = ref.weights.detach(), ref.bias.detach()
        M, Q = W_ref.shape
        scales, gains = self._whitening(problem)
        data = self._data_term(problem)
        K = len(problem.targets)
        with torch.no_grad():
            h_ref = [problem.reference_latent(k) for k in range(K)]
            J = [torch.cat([F, torch.ones(F.shape[0], 1, dtype=F.dtype)], 1) if self.adapt_bias else F
                 for F in problem.features]
            JP = [torch.stack([Jk @ scales[q] for q in range(Q)]) for Jk in J]      # (Q, T_k, n)
        gain = torch.stack(gains, 1)                                                # (n, Q)
        v = torch.zeros(gain.shape[0], Q, dtype=torch.float64, requires_grad=True)

        def loss_v(v: torch.Tensor) -> torch.Tensor:
            total = sum(data(k, h_ref[k] + torch.einsum("qtn,nq->tq", JP[k], v)) for k in range(K)) / K
            return total + (gain * v ** 2).sum()

        with torch.no_grad():
            initial = float(loss_v(v))
        evaluations = 0
        if self.optimizer == "lbfgs":
            opt = torch.optim.LBFGS([v], lr=self.lr, max_iter=self.max_iter, max_eval=int(self.max_iter * 1.5) + 10,
                                    tolerance_grad=1e-9, tolerance_change=self.tol, history_size=50,
                                    line_search_fn="strong_wolfe")

            def closure() -> torch.Tensor:
                nonlocal evaluations
                opt.zero_grad()
                value = loss_v(v)
                value.backward()
                evaluations += 1
                return value

            opt.step(closure)
            iterations = int(opt.state[opt._params[0]].get("n_iter", 0))
        else:
            opt = torch.optim.Adam([v], lr=self.lr)
            for _ in range(self.max_iter):
                opt.zero_grad()
                value = loss_v(v)
                value.backward()
                opt.step()
                evaluations += 1
            iterations = self.max_iter
        with torch.no_grad():
            final = float(loss_v(v))
            theta = torch.stack([scales[q] @ v[:, q] for q in range(Q)], 1)        # (n, Q)
            W = W_ref + theta[:M]
            b = b_ref + theta[M] if self.adapt_bias else b_ref.clone()
            if not (torch.isfinite(W).all() and torch.isfinite(b).all()) or not final <= initial:
                # a diverged run: keep the reference (never worse than no update)
                W, b, final = W_ref.clone(), b_ref.clone(), initial
            problem.constraint.weights.copy_(W)
            problem.constraint.bias.copy_(b)
        return {"loss_before": initial, "loss_after": final, "iterations": iterations, "evaluations": evaluations}
