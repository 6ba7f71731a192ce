"""Each argument check of the shared GP-LVM names the argument and what it accepts."""
from __future__ import annotations

import re

import numpy as np
import pytest

from rehabgp.errors import ConfigError
from rehabgp.models.gplvm_settings import (check_choices, check_counts, check_restarts, check_view_weights,
                                           check_warm_start)


@pytest.mark.parametrize("call, words", [
    (lambda: check_choices(0, "lbfgs", "view", "pca"), "latent_dim must be an integer >= 1"),
    (lambda: check_choices(2.5, "lbfgs", "view", "pca"), "latent_dim must be an integer >= 1"),
    (lambda: check_choices("2", "lbfgs", "view", "pca"), "latent_dim must be an integer >= 1"),
    (lambda: check_choices(2, "lbfgs", "view", "pca", max_iter=0), "max_iter must be an integer >= 1"),
    (lambda: check_choices(2, "lbfgs", "view", "pca", max_iter=-3), "max_iter must be an integer >= 1"),
    (lambda: check_choices(2, "sgd", "view", "pca"), "optimizer must be 'lbfgs', 'torch_lbfgs' or 'adam'"),
    (lambda: check_choices(2, "lbfgs", "row", "pca"), "standardise must be 'view' or 'column'"),
    (lambda: check_choices(2, "lbfgs", "view", "random"), "init must be 'pca' or 'pca_back'"),
    (lambda: check_counts("many", None, None), "inducing must be null"),
    (lambda: check_counts(True, None, None), "inducing must be null"),
    (lambda: check_counts(None, 0, None), "back_centres must be null or a positive int"),
    (lambda: check_counts(None, None, False), "max_exact_frames must be null or a positive int"),
    (lambda: check_warm_start(1.5, 2, 0.5), "warm_start must be null, a fraction in (0, 1)"),
    (lambda: check_warm_start(1, 2, 0.5), "warm_start must be null, a fraction in (0, 1)"),
    (lambda: check_warm_start(0.5, 0, 0.5), "warm_levels must be a positive int"),
    (lambda: check_warm_start(0.5, 2, 0.0), "warm_iters must be a fraction in (0, 1]"),
    (lambda: check_restarts(0, 1.0), "restarts must be a positive int"),
    (lambda: check_restarts(2, float("nan")), "restart_scale must be >= 0"),
    (lambda: check_view_weights([8]), "view_weights must be a mapping"),
    (lambda: check_view_weights({"robot": float("inf")}), "view_weights['robot'] must be a positive number"),
])
def test_a_bad_argument_is_named(call, words):
    with pytest.raises(ConfigError, match=re.escape(words)):
        call()


def test_good_arguments_pass():
    check_choices(2, "adam", "column", "pca_back")
    check_choices(np.int64(3), "lbfgs", "view", "pca", max_iter=np.int64(10))
    check_counts("auto", 256, None)
    check_counts(64, None, 2000)
    check_warm_start(None, 1, 1.0)
    check_warm_start(0.5, 2, 0.5)
    check_warm_start(300, 3, 0.25)
    check_restarts(3, 0.0)
    assert check_view_weights({"robot": 8}) == {"robot": 8.0} and check_view_weights(None) == {}
