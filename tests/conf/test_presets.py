"""Experiment presets (``conf/experiment/``) compose into what their overrides spell out."""
from __future__ import annotations

import pytest
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf


def _compose(config: str, overrides: list[str]) -> dict:
    with initialize_config_module(config_module="rehabgp_conf", version_base="1.3"):
        return OmegaConf.to_container(compose(config, overrides=overrides), resolve=False)


@pytest.mark.parametrize("command", ["demo", "train", "imitation"])
def test_paper_preset_is_the_papers_setting(command):
    preset = _compose(command, ["+experiment=paper"])
    spelled = _compose(command, ["body_parts=paper", "model.latent_dim=2"])
    assert preset == spelled
    assert preset["model"]["latent_dim"] == 2 and preset["body_parts"]["left_arm"]["human"] == "left_arm"
    assert preset != _compose(command, [])  # the default is another setting
