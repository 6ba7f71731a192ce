"""rehabgp.schema: each command's top-level settings are typed once, in its dataclass, and its YAML
file names the schema and the shared base defaults instead of restating them."""
from __future__ import annotations

import dataclasses
from importlib import resources

import pytest
import yaml
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf
from hydra.errors import ConfigCompositionException
from omegaconf.errors import OmegaConfBaseException

from rehabgp.schema import SCHEMAS

GROUPS = {"paths", "tracking", "data", "sensor", "robot", "body_parts", "kernel", "model", "imitation",
          "adaptation", "assessment"}


def _compose(name: str, overrides: list[str] | None = None):
    with initialize_config_module(config_module="rehabgp_conf", version_base="1.3"):
        return compose(name, overrides=overrides or [])


def _primary(name: str) -> dict:
    return yaml.safe_load(resources.files("rehabgp_conf").joinpath(f"{name}.yaml").read_text()) or {}


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_a_command_config_is_its_schema_with_the_groups_filled(name):
    cfg = _compose(name)
    fields = {f.name for f in dataclasses.fields(SCHEMAS[name])}
    assert set(cfg.keys()) == fields
    assert OmegaConf.get_type(cfg) is SCHEMAS[name]
    for key in fields & GROUPS:
        assert OmegaConf.is_dict(cfg[key]) and len(cfg[key]) > 0, f"{name}: group {key} is not filled"


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_the_yaml_names_its_schema_first_and_restates_no_setting(name):
    primary = _primary(name)
    assert primary["defaults"][0] == f"{name}_schema"
    assert any("base/" in str(d) for d in primary["defaults"])
    restated = set(primary) - {"defaults", "hydra"} - GROUPS - {"gmr", "gpr"}
    assert not restated, f"conf/{name}.yaml sets {sorted(restated)}: their defaults belong in rehabgp.schema"


@pytest.mark.parametrize("name, override", [("train", "threads=abc"), ("predict", "fps=fast"),
                                            ("adapt", "ideal.window=abc"), ("compare", "limit=ten")])
def test_a_value_of_the_wrong_type_fails_when_composed(name, override):
    with pytest.raises((ConfigCompositionException, OmegaConfBaseException)):
        _compose(name, [override])


def test_a_key_no_schema_names_fails_when_composed():
    with pytest.raises((ConfigCompositionException, OmegaConfBaseException)):
        _compose("train", ["outputs=x.pt"])


def test_the_training_commands_share_the_base_defaults():
    train = OmegaConf.to_container(_compose("train"), resolve=False)
    for name in ("demo", "imitate", "imitation"):
        other = OmegaConf.to_container(_compose(name), resolve=False)
        assert {k: other[k] for k in GROUPS & set(train)} == {k: train[k] for k in GROUPS & set(train)}
