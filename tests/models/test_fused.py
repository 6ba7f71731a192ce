"""The fused exact objective against the generic autograd path it replaces: same value, same gradients."""
from __future__ import annotations

import pytest
import torch
from gp_helpers import paired_views

from rehabgp.models import SharedGPLVM
from rehabgp.models.fused import fused_kind


def value_and_grads(model, fused):
    model.fused = fused
    model.zero_grad()
    loss = model.objective()
    loss.backward()
    return float(loss.detach()), {n: p.grad.detach().clone() for n, p in model.named_parameters() if p.requires_grad}


def assert_fused_matches_autograd(model, seed: int) -> float:
    """Perturb ``model`` away from its optimum (so every gradient is sizeable); both paths must agree there."""
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for p in model.parameters():
            p.add_(0.1 * torch.randn(p.shape, generator=gen, dtype=p.dtype))
    fused, gf = value_and_grads(model, True)
    plain, gp = value_and_grads(model, False)
    assert fused == pytest.approx(plain, rel=1e-10)
    for name in gp:
        torch.testing.assert_close(gf[name], gp[name], rtol=1e-7, atol=1e-8, msg=name)
    return plain


@pytest.mark.parametrize("kernel", ["rbf", "matern32", "matern52"])
def test_fused_objective_equals_the_autograd_one(kernel):
    model = SharedGPLVM(latent_dim=2, kernel=kernel, max_iter=4).fit(paired_views(30), back_view="human")
    assert model._fused_kinds() == [kernel, kernel]
    plain = assert_fused_matches_autograd(model, seed=1)
    with torch.no_grad():
        model.fused = True
        assert model.log_likelihood() == pytest.approx(-plain, rel=1e-10)


def test_ard_and_rational_quadratic_kernels_take_the_autograd_path():
    from rehabgp.models.kernels import make_kernel

    assert fused_kind(make_kernel("rbf", ard=True)) is None
    assert fused_kind(make_kernel("rq")) is None
    model = SharedGPLVM(latent_dim=2, kernel={"name": "rbf", "ard": True}, max_iter=2).fit(paired_views(12))
    assert model._fused_kinds() is None and model.fit_result.evaluations >= 1


@pytest.mark.parametrize("kernel", ["rbf", "matern52"])
def test_weighted_fused_objective_equals_the_weighted_autograd_one(kernel):
    model = SharedGPLVM(latent_dim=2, kernel=kernel, max_iter=3, view_weights={"robot": 3.5})
    model.fit(paired_views(25), back_view="human")
    objective = assert_fused_matches_autograd(model, seed=2)
    with torch.no_grad():  # the weights shape the objective only, never the reported likelihood
        X = model._latent_train()
        views = list(model.views.values())
        unweighted = float(sum(v.log_marginal(X) for v in views))
        robot = float(model.views["robot"].log_marginal(X))
        priors = float(sum(v.log_prior() for v in views))
    assert model.log_likelihood() == pytest.approx(unweighted, rel=1e-10)
    assert -objective == pytest.approx(unweighted + 2.5 * robot + priors, rel=1e-10)


@pytest.mark.parametrize("kernel", ["rbf", "matern32"])
def test_the_workspace_changes_no_bit_of_the_objective_or_its_gradients(kernel):
    """Evaluations that write into the last one's blocks (rehabgp.models.fused.workspace), also after a change of
    the number of frames (a warm start's subset, then every frame), give exactly the values and gradients of
    evaluations that allocate theirs."""
    from rehabgp.models import fused
    from rehabgp.models.training import subset_objective

    views = paired_views(40)
    model = SharedGPLVM(latent_dim=2, kernel=kernel, max_iter=3).fit(views, back_view="human")
    objectives = [subset_objective(model, torch.arange(0, 40, 2)), model.objective, model.objective]
    gen = torch.Generator().manual_seed(3)
    steps = [0.05 * torch.randn(p.shape, generator=gen, dtype=p.dtype) for p in model.parameters()]

    def run(with_workspace):
        out = []
        start = [p.detach().clone() for p in model.parameters()]
        context = fused.workspace() if with_workspace else torch.enable_grad()
        with context:
            for objective in objectives:
                model.zero_grad()
                loss = objective()
                loss.backward()
                out.append((float(loss), [p.grad.clone() for p in model.parameters() if p.grad is not None]))
                with torch.no_grad():
                    for p, step in zip(model.parameters(), steps):
                        p.add_(step)
        with torch.no_grad():
            for p, s in zip(model.parameters(), start):
                p.copy_(s)
        return out

    plain, reused = run(False), run(True)
    assert getattr(fused._local, "blocks", None) is None  # dropped when the block ends
    for (a, ga), (b, gb) in zip(plain, reused):
        assert a == b
        assert all(torch.equal(x, y) for x, y in zip(ga, gb))
