"""Refining held-out frames' latent points on the human GP (rehabgp.models.refine)."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from gp_helpers import fitted_body_parts, fitted_gplvm, paired_views

from rehabgp.errors import ConfigError, DataError
from rehabgp.models import SharedGPLVM
from rehabgp.models.refine import latent_objective, refine_latent


@pytest.fixture(scope="module")
def problem():
    """A model of 15 frames of a loop and 21 held-out frames of the same loop at other phases, noisier."""
    model, _ = fitted_gplvm(n=15, max_iter=30)
    held = paired_views(21, seed=3)["human"][1:-1]
    held = held + 0.05 * np.random.default_rng(4).standard_normal(held.shape)
    return model, held, model.latent({"human": held})


def _nlpd(model, Y, X):
    Yt = model._standardise("human", torch.as_tensor(Y))
    with torch.no_grad():
        return latent_objective(model, Yt, torch.as_tensor(X), "human", objective="nlpd").numpy()


def _reconstruction(model, Y, X):
    return np.sqrt(((model.reconstruct("human", X) - Y) ** 2).sum(1))


def test_refinement_lowers_the_held_out_frames_reconstruction_error_and_nlpd(problem):
    model, held, X0 = problem
    # the default, squared-distance objective lowers every frame's reconstruction error
    X = refine_latent(model, held, X0, "human", anchor=0.0)
    before, after = _reconstruction(model, held, X0), _reconstruction(model, held, X)
    assert np.all(after <= before + 1e-9) and after.mean() < 0.9 * before.mean()
    # the predictive density's objective lowers every frame's negative log predictive density
    Xn = refine_latent(model, held, X0, "human", objective="nlpd", anchor=0.0)
    before, after = _nlpd(model, held, X0), _nlpd(model, held, Xn)
    assert np.all(after <= before + 1e-9) and after.mean() < before.mean() - 1e-3
    assert _reconstruction(model, held, Xn).mean() < _reconstruction(model, held, X0).mean()


def test_the_pull_to_the_start_keeps_points_nearer_it(problem):
    model, held, X0 = problem
    free = refine_latent(model, held, X0, "human", anchor=0.0)
    pulled = refine_latent(model, held, X0, "human", anchor=100.0)
    assert np.linalg.norm(pulled - X0, axis=1).sum() < np.linalg.norm(free - X0, axis=1).sum()


def test_no_steps_is_a_no_op_and_a_copy(problem):
    model, held, X0 = problem
    X = refine_latent(model, held, X0, "human", steps=0)
    assert np.array_equal(X, X0) and X is not X0
    assert refine_latent(model, held[:0], X0[:0], "human").shape == (0, model.latent_dim)


def test_deterministic_shaped_and_independent_of_the_batch(problem):
    model, held, X0 = problem
    for objective in ("sse", "nlpd"):
        X = refine_latent(model, held, X0, objective=objective)  # the model's back view by default
        assert X.shape == X0.shape and X.dtype == np.float64 and not np.allclose(X, X0)
        assert np.array_equal(X, refine_latent(model, held, X0, objective=objective))
        # each frame's refinement is its own: the same point alone or among others
        assert np.allclose(refine_latent(model, held[3:5], X0[3:5], objective=objective), X[3:5], atol=1e-10)


def test_the_sparse_model_refines_too():
    model = SharedGPLVM(latent_dim=2, max_iter=15, inducing=8).fit(paired_views(30), back_view="human")
    held = paired_views(17, seed=5)["human"][1:-1]
    X0 = model.latent({"human": held})
    X = refine_latent(model, held, X0, "human", objective="nlpd", anchor=0.0)
    assert X.shape == X0.shape and _nlpd(model, held, X).mean() < _nlpd(model, held, X0).mean()
    X = refine_latent(model, held, X0, "human")
    assert _reconstruction(model, held, X).mean() < _reconstruction(model, held, X0).mean()


def test_bad_arguments_are_refused(problem):
    model, held, X0 = problem
    with pytest.raises(ConfigError, match="objective"):
        refine_latent(model, held, X0, objective="mse")
    with pytest.raises(ConfigError, match="steps"):
        refine_latent(model, held, X0, steps=-1)
    with pytest.raises(ConfigError, match="anchor"):
        refine_latent(model, held, X0, anchor=-1.0)
    with pytest.raises(ConfigError, match="no view"):
        refine_latent(model, held, X0, view="nope")
    with pytest.raises(DataError, match="starting latent points"):
        refine_latent(model, held, X0[:3])
    with pytest.raises(DataError, match="features"):
        refine_latent(model, held[:, :2], X0)
    corrupt = held.copy()
    corrupt[2, 0] = np.nan  # a NaN frame is refused, not refined to a finite point as if nothing were wrong
    with pytest.raises(DataError, match="view 'human': NaN or infinite values \\(first at row 2\\)"):
        refine_latent(model, corrupt, X0)


def test_body_part_model_refines_only_when_asked():
    model, human, _ = fitted_body_parts()
    new = human[::3] + 0.05
    plain = model.latent(new)
    assert all(np.array_equal(plain[p], x) for p, x in model.latent(new, refine=None).items())
    assert all(np.array_equal(plain[p], x) for p, x in model.latent(new, refine=False).items())
    refined = model.latent(new, refine=True)
    assert {p: x.shape for p, x in refined.items()} == {p: x.shape for p, x in plain.items()}
    assert any(not np.allclose(plain[p], refined[p]) for p in plain)
    fewer = model.latent(new, refine={"steps": 0})
    assert all(np.array_equal(plain[p], x) for p, x in fewer.items())
    mean, var = model.map_to_robot(new, refine=True)
    assert mean.shape == var.shape == (new.shape[0], model.robot_dim)
    assert np.array_equal(mean, model.predict_robot(refined)[0])
    with pytest.raises(ConfigError, match="refine must be"):
        model.latent(new, refine=3)
