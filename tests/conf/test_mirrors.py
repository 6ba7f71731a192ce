"""Each ``conf/<group>/<option>.yaml`` mirrors the signature of what it builds."""
from __future__ import annotations

import inspect
from importlib import resources
from typing import Any

import pytest
import yaml
from hydra.utils import get_object

from rehabgp.models.kernels import make_kernel

#: keys a group's file may hold beyond its target's parameters: read by the workflow, not the target
WORKFLOW_KEYS = {"data": {"stride"}}


def group_files() -> list[tuple[str, str, dict[str, Any]]]:
    root = resources.files("rehabgp_conf")
    out = []
    for group in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(("_", "hydra"))):
        for option in sorted(f for f in group.iterdir() if f.name.endswith(".yaml")):
            out.append((group.name, option.name, yaml.safe_load(option.read_text()) or {}))
    return out


def parameters(target: Any) -> tuple[set[str], bool]:
    """Named parameters of a callable and whether it still takes arbitrary ``**kwargs``.

    A class whose constructor passes ``**kwargs`` on to its base's takes the base's parameters too.
    """
    constructors = [target]
    if inspect.isclass(target):
        constructors = [c.__init__ for c in target.__mro__ if "__init__" in vars(c) and c is not object]
    names: set[str] = set()
    for constructor in constructors:
        params = inspect.signature(constructor).parameters.values()
        names |= {p.name for p in params if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)} - {"self"}
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            return names, False
    return names, True


TARGETED = [(g, o, c) for g, o, c in group_files() if "_target_" in c]


def test_the_groups_have_targets():
    assert {g for g, _, _ in TARGETED} >= {"model", "data", "sensor", "adaptation"}


@pytest.mark.parametrize("group,option,cfg", TARGETED, ids=[f"{g}/{o}" for g, o, _ in TARGETED])
def test_every_key_is_a_parameter_of_the_target(group, option, cfg):
    names, var_kw = parameters(get_object(cfg["_target_"]))
    keys = set(cfg) - {"_target_", "_partial_"} - WORKFLOW_KEYS.get(group, set())
    assert not var_kw, f"{cfg['_target_']} takes arbitrary keyword arguments: its file cannot be checked"
    assert keys <= names, f"{group}/{option}: {sorted(keys - names)} are not parameters of {cfg['_target_']}"


def test_the_model_file_names_every_constructor_argument():
    cfg = next(c for g, o, c in TARGETED if (g, o) == ("model", "shared_gplvm.yaml"))
    names, _ = parameters(get_object(cfg["_target_"]))
    assert names <= set(cfg), f"conf/model/shared_gplvm.yaml lacks {sorted(names - set(cfg))}"


@pytest.mark.parametrize("option", ["rbf.yaml", "matern32.yaml", "matern52.yaml", "rq.yaml"])
def test_kernel_files_mirror_make_kernel(option):
    cfg = next(c for g, o, c in group_files() if (g, o) == ("kernel", option))
    names, _ = parameters(make_kernel)
    assert set(cfg) <= names
    # every argument but the latent dimension (the model's) and the rational quadratic's own
    assert names - {"input_dim", "scale_mixture"} <= set(cfg), f"conf/kernel/{option} lacks some of {sorted(names)}"
    make_kernel(input_dim=2, **cfg)  # and it builds
