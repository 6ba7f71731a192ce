"""The checks :func:`rehabgp.cli.validate.prepare` runs over a command line's overrides against the composed config:
unknown keys and group options (with the closest match), values of the wrong type (the schema's, else the
default's), and added keys the class their node builds does not take. Each failure is one
:class:`~rehabgp.errors.ConfigError` line naming the key and what it accepts."""
from __future__ import annotations

import difflib
from typing import Any, Iterable

from rehabgp.errors import ConfigError

__all__ = ["check_overrides", "override_values", "searchpath_options"]


def _fail(message: str) -> None:
    raise ConfigError(message)


def _choices(options: Iterable[str]) -> str:
    return ", ".join(sorted(options)) or "none"


def _closest(word: str, options: Iterable[str]) -> str:
    match = difflib.get_close_matches(word, list(options), n=1)
    return f" (did you mean {match[0]!r}?)" if match else ""


def _type_name(value: Any) -> str | None:
    """The kind of value a default asks for, or ``None`` where any value goes."""
    if isinstance(value, bool):
        return "a boolean (true or false)"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, dict):
        return "a mapping, e.g. {key: value}"
    return None


#: the switches that take ``auto`` beside true and false (the class they build decides)
AUTO_SWITCHES = frozenset({"data.mirror"})


def _fits(default: Any, value: Any, key: str = "") -> bool:
    if value is None or default is None:
        return True
    if isinstance(value, str) and "${" in value:  # an interpolation: judged when resolved
        return True
    if isinstance(default, bool):
        return isinstance(value, bool) or (value == "auto" and key in AUTO_SWITCHES)
    if isinstance(default, (int, float)):
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if isinstance(default, dict):
        return isinstance(value, dict)
    return True  # lists also take a single item


#: what a schema's typed value (:mod:`rehabgp.schema`) accepts, by OmegaConf node class
_DECLARED = {"BooleanNode": "a boolean (true or false)", "IntegerNode": "an integer", "FloatNode": "a number"}


def _value_node(cfg: Any, key: str) -> Any:
    """The OmegaConf node of a dotted key, or ``None``."""
    from omegaconf import DictConfig

    node: Any = cfg
    for part in key.split("."):
        if not isinstance(node, DictConfig) or part not in node.keys():
            return None
        node = node._get_node(part)
    return node


def _declared_type(cfg: Any, key: str) -> str | None:
    """What a key's schema type accepts, in words (``None`` for an untyped key: judged by its default)."""
    node = _value_node(cfg, key)
    kind = _DECLARED.get(type(node).__name__)
    return None if kind is None else kind + (" or null" if node._is_optional() else "")


def _converts(cfg: Any, key: str, value: Any) -> bool:
    """Whether the key's typed node takes ``value`` (an interpolation is judged when resolved)."""
    node = _value_node(cfg, key)
    if value is None:
        return bool(node._is_optional())
    if isinstance(value, str) and "${" in value:
        return True
    try:
        node.validate_and_convert(value)
    except Exception:  # OmegaConf's ValidationError and the conversion's own errors
        return False
    return True


def override_values(override: Any) -> list[Any]:
    if override.is_sweep_override():
        try:
            return list(override.sweep_iterator())
        except Exception:  # glob and other sweeps that need the config: checked when composed
            return []
    return [override.value()]


def _node_keys(node: Any) -> list[str]:
    from omegaconf import DictConfig

    return [str(k) for k in node.keys()] if isinstance(node, DictConfig) else []


def _default_of(cfg: Any, key: str) -> tuple[bool, Any]:
    """``(exists, plain default)`` of a dotted key of ``cfg``."""
    from omegaconf import DictConfig, ListConfig, OmegaConf

    node: Any = cfg
    for part in key.split("."):
        if not isinstance(node, DictConfig) or part not in node.keys():
            return False, None
        try:
            node = node[part]
        except Exception:  # an interpolation that needs Hydra's runtime: exists, of any type
            return True, None
    if isinstance(node, (DictConfig, ListConfig)):
        return True, OmegaConf.to_container(node, resolve=False)
    return True, node


def _check_added(cfg: Any, key: str) -> None:
    """An added key must be an argument of the class its node builds (where the node builds one)."""
    import importlib
    import inspect

    parent_key, _, leaf = key.rpartition(".")
    if not parent_key:  # the top level is the command's schema (rehabgp.schema): it takes no other key
        keys = [k for k in _node_keys(cfg) if not k.startswith("_")]
        _fail(f"+{key}: the config takes no key {leaf!r}{_closest(leaf, keys)}; it has {_choices(keys)}")
    exists, parent = _default_of(cfg, parent_key)
    if not exists or not isinstance(parent, dict):
        return
    if "_target_" not in parent:  # a plain node (e.g. kernel): its code reads the keys its file lists, no other
        keys = [k for k in parent if not str(k).startswith("_")]
        _fail(f"+{key}: {parent_key} takes no key {leaf!r}{_closest(leaf, keys)}; it has {_choices(keys)}")
    from rehabgp.cli.signature import ANY, source_arguments

    target = str(parent["_target_"])
    names = source_arguments(target)  # read from the source: importing a model would import torch
    if names is None:
        module_name, _, attr = target.rpartition(".")
        try:
            params = inspect.signature(getattr(importlib.import_module(module_name), attr)).parameters
        except (ImportError, AttributeError, TypeError, ValueError):
            return  # the composition or the run says what is wrong with the target itself
        kinds = {p.kind for p in params.values()}
        names = ANY if inspect.Parameter.VAR_KEYWORD in kinds else tuple(n for n in params if n != "self")
    if names == ANY:
        return
    if leaf not in names:
        _fail(f"+{key}: {target} takes no argument {leaf!r}{_closest(leaf, names)}; it takes {_choices(names)}")


def searchpath_options(parsed: list[Any]) -> dict[str, set[str]]:
    """``{group: options}`` found in the folders of a ``hydra.searchpath=[...]`` override (a user's own
    configs, e.g. ``robot/my_robot.yaml`` for a robot plugin outside the project)."""
    from pathlib import Path

    found: dict[str, set[str]] = {}
    for o in parsed:
        if o.key_or_group != "hydra.searchpath":
            continue
        for entry in override_values(o):
            for item in entry if isinstance(entry, (list, tuple)) else [entry]:
                text = str(item)
                if text.startswith("pkg://"):
                    continue
                folder = Path(text[len("file://"):] if text.startswith("file://") else text)
                for yaml in folder.glob("**/*.yaml") if folder.is_dir() else []:
                    group = yaml.parent.relative_to(folder).as_posix()
                    if group != ".":
                        found.setdefault(group, set()).add(yaml.stem)
    return found


def check_overrides(loader: Any, cfg: Any, parsed: list[Any], extra: dict[str, set[str]] | None = None) -> None:
    for o in parsed:
        key = o.key_or_group
        options = sorted(set(loader.get_group_options(key)) | (extra or {}).get(key, set()))
        if options:  # a config group
            if o.is_delete():
                continue
            for value in override_values(o):
                if value is not None and str(value) not in options:
                    _fail(f"{key}={value}: no such option of {key}{_closest(str(value), options)}; "
                          f"choices: {_choices(options)}")
            continue
        if key.startswith("hydra.") or key == "hydra" or o.is_delete():
            continue
        exists, default = _default_of(cfg, key)
        if o.is_add() or o.is_force_add():
            if not exists:
                _check_added(cfg, key)
            continue
        if not exists:
            parent_key, _, leaf = key.rpartition(".")
            found, parent = _default_of(cfg, parent_key) if parent_key else (True, None)
            siblings = list(parent) if isinstance(parent, dict) else _node_keys(cfg) if not parent_key else []
            siblings = [s for s in siblings if not s.startswith("_")]
            where = f"{parent_key} has" if parent_key else "the config has"
            group = loader.get_group_options(key.replace(".", "/"))
            if group:
                _fail(f"{key}: not a key but a config group; choose with {key.replace('.', '/')}=OPTION "
                      f"({_choices(group)})")
            if parent_key and not found:
                _fail(f"{key}: unknown key ({parent_key} is not in the config)")
            _fail(f"{key}: unknown key{_closest(leaf, siblings)}; {where} {_choices(siblings)}")
        declared = _declared_type(cfg, key)
        for value in override_values(o):
            if declared is not None and not _converts(cfg, key, value):
                _fail(f"{key}={value}: expected {declared} (default {default!r})")
            if not _fits(default, value, key):
                kind = "true, false or auto" if key in AUTO_SWITCHES else _type_name(default)
                _fail(f"{key}={value}: expected {kind} (default {default!r})")
