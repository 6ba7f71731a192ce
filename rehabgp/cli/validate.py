"""Checks of a command line before Hydra starts a run, and the defaults every command shares.

:func:`prepare` composes the command's config with the user's overrides once, in the launching
process, and raises :class:`~rehabgp.errors.ConfigError` with one line naming the key and what
it accepts for: an unknown key (with the keys of its node and the closest match), an unknown
option of a config group (with the group's options), a value of the wrong type (judged against
the type the command's schema gives the key, :mod:`rehabgp.schema`, else against the default's
type: a number or a mapping), an added top-level key (the schema fixes them), an added key
(``+key=value``) that the class its node builds does not take (or any added key of a node that
builds no class), and any other composition error. It works for every command, since it reads
nothing but the composed config.

It also returns the overrides that give every command the same layout, unless the command's
config or the user set them:

* ``hydra.run.dir=outputs/<command>/<date>/<time>`` and ``hydra.sweep.dir=multirun/<command>/<date>/<time>``;
* for a single run, the callback that notes which folders of the run directory are new, so that a
  failed run removes only what it created (:func:`rehabgp.paths.discard_run_dir`);
* the job named after the command (its log ``<command>.log``), the log file created only when written to;
* with ``-m``: the joblib launcher (``hydra/launcher=local``, ``cores // n_jobs`` threads per job,
  see :func:`rehabgp.workflow.configure_threads`) and, for a command that tracks its runs, the
  callback that creates the MLflow store before parallel jobs race to it.
"""
from __future__ import annotations

import difflib
import re
from typing import Any, Iterable, Sequence

from rehabgp.errors import ConfigError
from rehabgp.paths import RECORD_RUN_DIR

__all__ = ["prepare", "overrides_of", "DEFAULT_LAUNCHER"]

DEFAULT_LAUNCHER = "local"
_CONFIG_MODULE = "rehabgp_conf"
_HYDRA_DEFAULT_DIR = re.compile(r"^(outputs|multirun)/\d{4}-\d{2}-\d{2}/\d{2}-\d{2}-\d{2}$")
_DATE_TIME = "${now:%Y-%m-%d}/${now:%H-%M-%S}"
_TRACKING_CALLBACK = "rehabgp.tracking.callbacks.PrepareTracking"
# flags whose value is the next argument
_FLAGS_WITH_VALUE = {"--config-path", "-cp", "--config-name", "-cn", "--config-dir", "-cd", "--experimental-rerun",
                     "--shell-completion", "-sc", "--package", "-p"}
_NO_RUN_FLAGS = {"--help", "-h", "--hydra-help", "--version", "--info", "-i", "--cfg", "-c", "--shell-completion",
                 "-sc", "--resolve", "--experimental-rerun"}


def overrides_of(argv: Sequence[str]) -> tuple[list[str], set[str]]:
    """The overrides and the flags of a Hydra command line (without the program name)."""
    overrides: list[str] = []
    flags: set[str] = set()
    skip = False
    for arg in argv:
        if skip:
            skip = False
            continue
        if arg.startswith("-") and not arg.startswith(("~", "+")):
            flag = arg.split("=", 1)[0]
            flags.add(flag)
            skip = flag in _FLAGS_WITH_VALUE and "=" not in arg
            continue
        overrides.append(arg)
    return overrides, flags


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


def _fits(default: Any, value: Any) -> bool:
    if value is None or default is None:
        return True
    if isinstance(value, str) and "${" in value:  # an interpolation: judged when resolved
        return True
    if isinstance(default, bool):  # a word may be an option beside true/false (e.g. mirror=auto)
        return isinstance(value, (bool, str))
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


def _values(override: Any) -> list[Any]:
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


def _searchpath_options(parsed: list[Any]) -> dict[str, set[str]]:
    """``{group: options}`` found in the folders of a ``hydra.searchpath=[...]`` override (a user's own
    configs, e.g. ``robot/my_robot.yaml`` for a robot plugin outside the project)."""
    from pathlib import Path

    found: dict[str, set[str]] = {}
    for o in parsed:
        if o.key_or_group != "hydra.searchpath":
            continue
        for entry in _values(o):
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


def _check(loader: Any, cfg: Any, parsed: list[Any], extra: dict[str, set[str]] | None = None) -> None:
    for o in parsed:
        key = o.key_or_group
        options = sorted(set(loader.get_group_options(key)) | (extra or {}).get(key, set()))
        if options:  # a config group
            if o.is_delete():
                continue
            for value in _values(o):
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
        for value in _values(o):
            if declared is not None and not _converts(cfg, key, value):
                _fail(f"{key}={value}: expected {declared} (default {default!r})")
            if not _fits(default, value):
                _fail(f"{key}={value}: expected {_type_name(default)} (default {default!r})")


def _first_values(parsed: list[Any]) -> list[str]:
    """The overrides with each sweep reduced to its first value (to compose one job)."""
    out = []
    for o in parsed:
        if not o.is_sweep_override():
            out.append(o.input_line)
            continue
        values = [v for v in o.sweep_string_iterator()] if _values(o) else []
        if not values:
            continue
        prefix = o.input_line.split("=", 1)[0]
        out.append(f"{prefix}={values[0]}")
    return out


def _composition_message(exc: Exception) -> str:
    text = str(exc).strip()
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    cause = getattr(exc, "__cause__", None)
    if cause is not None and str(cause).strip():
        lines.append(str(cause).strip().splitlines()[0])
    message = lines[0] if lines else type(exc).__name__
    # Hydra suggests '+key=value' for an unknown key, which only moves the error into the class
    return re.sub(r"\s*To append to your config use \+\S+", "", message)


def prepare(config_name: str, argv: Sequence[str]) -> list[str]:
    """Check the overrides of ``argv`` against the command's config; the overrides to append.

    :param config_name: the command's primary config (e.g. ``"train"``).
    :param argv: the command line without the program name.
    :raises ConfigError: one line naming the key or option and what it accepts.
    """
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    overrides, flags = overrides_of(argv)
    if flags & _NO_RUN_FLAGS:
        return []
    multirun = bool(flags & {"-m", "--multirun"})
    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
    except HydraException as exc:
        raise ConfigError(f"cannot read the overrides: {_composition_message(exc)}") from None
    was_initialised = GlobalHydra.instance().is_initialized()
    if was_initialised:  # pragma: no cover - a test that left Hydra set up
        GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=_CONFIG_MODULE, version_base="1.3"):
            loader = GlobalHydra.instance().config_loader()
            extra = _searchpath_options(parsed)
            search = _first_values([o for o in parsed if o.key_or_group == "hydra.searchpath"])
            groups = [o.input_line for o in parsed
                      if loader.get_group_options(o.key_or_group) or o.key_or_group in extra]
            _check(loader, _compose(compose, config_name, search), [o for o in parsed if o.input_line in groups], extra)
            cfg = _compose(compose, config_name, search + _first_values([o for o in parsed if o.input_line in groups]))
            _check(loader, cfg, [o for o in parsed if o.input_line not in groups], extra)
            full = _compose(compose, config_name, _first_values(parsed), hydra=True)
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(_composition_message(exc)) from None
    return _layout(config_name, full, {o.key_or_group for o in parsed}, multirun)


def _compose(compose: Any, config_name: str, overrides: list[str], hydra: bool = False) -> Any:
    return compose(config_name=config_name, overrides=overrides, return_hydra_config=hydra)


def _layout(config_name: str, cfg: Any, given: set[str], multirun: bool) -> list[str]:
    """Run and sweep directories per command, and the parallel launcher for sweeps."""
    hc = cfg.hydra
    extra = []
    if "hydra.job.name" not in given:  # the log file is <command>.log (Hydra names the job after app.py)
        extra.append(f"hydra.job.name={config_name}")
    handlers = (hc.get("job_logging") or {}).get("handlers") or {}
    if "file" in handlers and "delay" not in handlers["file"]:  # no empty log file where nothing was logged
        extra.append("+hydra.job_logging.handlers.file.delay=true")
    if "hydra.run.dir" not in given and _HYDRA_DEFAULT_DIR.match(str(hc.run.dir)):
        extra.append(f"hydra.run.dir=outputs/{config_name}/{_DATE_TIME}")
    if "hydra.sweep.dir" not in given and _HYDRA_DEFAULT_DIR.match(str(hc.sweep.dir)):
        extra.append(f"hydra.sweep.dir=multirun/{config_name}/{_DATE_TIME}")
    if not multirun and not any(str((c or {}).get("_target_", "")) == RECORD_RUN_DIR
                                for c in (hc.get("callbacks") or {}).values()):
        extra.append(f"+hydra.callbacks.record_run_dir={{_target_: {RECORD_RUN_DIR}}}")
    if multirun:
        launcher = str((hc.get("launcher") or {}).get("_target_", ""))
        if "hydra/launcher" not in given and launcher.endswith("BasicLauncher"):
            extra.append(f"hydra/launcher={DEFAULT_LAUNCHER}")
        callbacks = hc.get("callbacks") or {}
        tracked = "tracking" in cfg and any(str((c or {}).get("_target_", "")) == _TRACKING_CALLBACK
                                            for c in callbacks.values())
        if "tracking" in cfg and not tracked:
            extra.append(f"+hydra.callbacks.prepare_tracking={{_target_: {_TRACKING_CALLBACK}}}")
    return extra
