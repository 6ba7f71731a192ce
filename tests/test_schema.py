"""rehabgp.schema: each command's top-level settings are typed once, in its dataclass, and its YAML
file names the schema and the shared base defaults instead of restating them."""
from __future__ import annotations

import dataclasses
import subprocess
import sys
from importlib import resources

import pytest
import yaml
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf
from hydra.core.config_store import ConfigStore
from hydra.errors import ConfigCompositionException
from omegaconf.errors import OmegaConfBaseException

from rehabgp.schema import SCHEMAS, register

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


def _stored() -> set[str]:
    return {key[:-len("_schema.yaml")] for key in ConfigStore.instance().repo if key.endswith("_schema.yaml")}


@pytest.fixture
def no_schema_stored():
    """Hydra's ConfigStore without the schemas (the tests' conftest registers them all), restored after."""
    repo = ConfigStore.instance().repo
    saved = dict(repo)
    for name in _stored():
        del repo[f"{name}_schema.yaml"]
    yield
    repo.clear()
    repo.update(saved)


def test_register_stores_only_the_schemas_named(no_schema_stored):
    register("train")
    assert _stored() == {"train"}
    assert OmegaConf.get_type(_compose("train")) is SCHEMAS["train"]
    with pytest.raises(ConfigCompositionException, match="demo_schema"):
        _compose("demo")
    register()
    assert _stored() == set(SCHEMAS)


def test_register_refuses_a_name_without_a_schema(no_schema_stored):
    with pytest.raises(ValueError, match="no schema for tain"):
        register("train", "tain")
    assert not _stored()


def test_a_command_registers_only_its_own_schema():
    """``rehabgp-train --help`` composes its config with only ``train_schema`` stored (each schema stored
    slows every composition)."""
    script = ("import atexit, sys\n"
              "from hydra.core.config_store import ConfigStore\n"
              "atexit.register(lambda: print('stored:', sorted(k for k in ConfigStore.instance().repo"
              " if k.endswith('_schema.yaml'))))\n"
              "sys.argv = ['rehabgp-train', '--help']\n"
              "from rehabgp.cli.train import main\n"
              "main()\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "== Config ==" in done.stdout and "\nseed: 0\n" in done.stdout
    assert done.stdout.rstrip().endswith("stored: ['train_schema.yaml']")
