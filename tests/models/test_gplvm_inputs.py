"""The shared GP-LVM refuses what it cannot fit or answer, in one clear error, and copes with degenerate data."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from gp_helpers import paired_views

from rehabgp.errors import ConfigError, DataError
from rehabgp.models import SharedGPLVM


@pytest.mark.parametrize("views, error", [
    ({}, DataError),
    ({"human": np.zeros((15, 3)), "robot": np.zeros((14, 2))}, DataError),
    ({"human": np.full((15, 3), np.nan), "robot": np.zeros((15, 2))}, DataError),
    ({"human": np.r_[np.zeros((14, 3)), [[0.0, np.inf, 0.0]]], "robot": np.zeros((15, 2))}, DataError),
    ({"human": np.zeros(15), "robot": np.zeros((15, 2))}, DataError),
    ({"human": np.zeros((15, 3, 1)), "robot": np.zeros((15, 2))}, DataError),
    ({"human": np.zeros((2, 3)), "robot": np.zeros((2, 2))}, DataError),
    ({"robot": np.zeros((15, 2))}, ConfigError),  # no "human" view to back-constrain
])
def test_fit_rejects_bad_views(views, error):
    with pytest.raises(error):
        SharedGPLVM(max_iter=2).fit(views, back_view="human")


def test_view_weights_naming_no_view_are_refused():
    with pytest.raises(ConfigError, match="view_weights names \\['robt'\\]"):
        SharedGPLVM(max_iter=2, view_weights={"robt": 8}).fit(paired_views(15), back_view="human")


def test_mismatched_rows_message_names_the_view():
    with pytest.raises(DataError, match="robot.*14 rows"):
        SharedGPLVM(max_iter=2).fit({"human": np.ones((15, 3)), "robot": np.ones((14, 2))})


@pytest.mark.parametrize("kwargs", [{"latent_dim": 0}, {"optimizer": "sgd"}, {"init": "random"},
                                    {"kernel": "nope"}, {"kernel": 3}, {"view_weights": {"robot": 0}},
                                    {"view_weights": {"robot": -1.0}}, {"view_weights": {"robot": "x"}},
                                    {"view_weights": [8]}, {"restarts": 0}, {"restarts": 1.5},
                                    {"restart_scale": -1.0}])
def test_constructor_rejects_bad_config(kwargs):
    with pytest.raises(ConfigError):
        SharedGPLVM(**kwargs)


def test_inference_rejects_bad_queries(gplvm):
    model, views = gplvm
    with pytest.raises(ConfigError):
        model.latent({"robot": views["robot"]})  # not back-constrained
    with pytest.raises(ConfigError):
        model.latent({"human": views["human"], "robot": views["robot"]})
    with pytest.raises(DataError):
        model.latent({"human": views["human"][:, :2]})
    with pytest.raises(ConfigError):
        model.predict("elbow", model.X_train)
    with pytest.raises(DataError):
        model.predict("robot", np.zeros((4, 3)))
    with pytest.raises(ConfigError):
        model.add_back_constraint("patient", source="robot")


def test_unfitted_model_refuses_inference():
    model = SharedGPLVM()
    assert not model.is_fitted
    for call in (lambda: model.predict("robot", np.zeros((2, 2))), lambda: model.latent({"human": np.zeros((1, 3))}),
                 model.log_likelihood, lambda: model.X_train, model.state):
        with pytest.raises(ConfigError):
            call()


def test_constant_column_is_not_divided_by_zero():
    views = paired_views()
    views["human"] = np.c_[views["human"], np.full(15, 2.5)]
    model = SharedGPLVM(max_iter=4).fit(views)
    assert math.isfinite(model.log_likelihood())
    mean, _ = model.predict("human", model.X_train)
    np.testing.assert_allclose(mean[:, -1], 2.5, atol=1e-9)


def test_duplicate_rows_fit():
    views = paired_views(10)
    views = {k: np.r_[v, v] for k, v in views.items()}  # every frame twice
    model = SharedGPLVM(max_iter=5).fit(views)
    assert math.isfinite(model.log_likelihood())


def test_non_finite_queries_are_refused_not_answered_with_nan(gplvm):
    """A NaN or infinite feature or latent coordinate is a DataError naming its row, on the small-batch numpy path
    and on the torch path alike (it came out as NaN latent points and robot angles)."""
    model, views = gplvm
    Y = views["human"][:40].copy()
    Y[3, 1] = np.nan
    for rows in (Y[:5], Y):  # a few frames (numpy path), more than SMALL_BATCH (torch path)
        with pytest.raises(DataError, match="NaN or infinite values \\(first at row 3\\)"):
            model.latent({"human": rows})
    with pytest.raises(DataError, match="latent points: NaN or infinite"):
        model.predict("robot", np.array([[np.inf, 0.0]]))


def test_an_iteration_cap_below_one_is_refused():
    with pytest.raises(ConfigError, match="max_iter must be an integer >= 1, got 0"):
        SharedGPLVM(max_iter=0)
    with pytest.raises(ConfigError, match="max_iter must be an integer >= 1, got -3"):
        SharedGPLVM(max_iter=5).fit(paired_views(15), back_view="human", max_iter=-3)
    with pytest.raises(ConfigError, match="latent_dim must be an integer >= 1, got 2.5"):
        SharedGPLVM(latent_dim=2.5)


def test_views_that_are_no_arrays_of_numbers_are_a_data_error():
    with pytest.raises(DataError, match="view 'human': expected an \\(N, D\\) array of numbers"):
        SharedGPLVM(max_iter=2).fit({"human": [["a", "b"]] * 15, "robot": np.zeros((15, 2))}, back_view="human")
    with pytest.raises(DataError, match=re.escape("view 'human': expected an (N, D) array with D >= 1, got shape "
                                                  "(15, 0)")):
        SharedGPLVM(max_iter=2).fit({"human": np.zeros((15, 0)), "robot": np.zeros((15, 2))}, back_view="human")


@pytest.mark.parametrize("noise", [0, -1.0, float("nan"), "loud", True])
def test_the_initial_noise_must_be_a_positive_number(noise):
    with pytest.raises(ConfigError, match="noise \\(the initial noise variance\\) must be a positive number"):
        SharedGPLVM(noise=noise)


def test_a_back_view_that_never_moves_is_named(gplvm):
    views = paired_views(15)
    views["human"] = np.ones_like(views["human"])  # it diverged as 'parameters diverged'
    with pytest.raises(DataError, match="view 'human': every frame is the same"):
        SharedGPLVM(max_iter=2).fit(views, back_view="human")
    model, _ = gplvm
    with pytest.raises(ConfigError, match="n_samples must be an integer >= 1, got -1"):
        model.sample("robot", model.X_train[:4], n_samples=-1)
