"""workflow.build_model builds the model config's ``_target_`` once and gives every body part its arguments."""
from __future__ import annotations

import pytest
from hydra import compose, initialize_config_module

from rehabgp.errors import ConfigError
from rehabgp.workflow import build_human_space, build_model, build_robot_space, container


def _built(overrides: list[str]):
    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    return cfg, build_model(cfg, build_human_space(cfg.sensor), build_robot_space(cfg.robot))


def test_every_part_is_the_configured_model_with_the_files_arguments():
    cfg, model = _built(["model.latent_dim=2", "model.noise=0.05", "kernel=matern52"])
    arguments = {k: v for k, v in container(cfg.model).items() if not k.startswith("_")}
    assert model.model_config == arguments
    assert model.model_config["kernel"]["name"] == "matern52"
    for part in model.parts.values():
        assert part.latent_dim == 2 and part.max_iter == cfg.model.max_iter
    assert model.human_view == cfg.human_role


def test_a_model_target_that_is_not_the_shared_gplvm_is_refused():
    with pytest.raises(ConfigError, match="is not SharedGPLVM"):
        _built(["model._target_=rehabgp.models.gpr.GPRegressor"])
