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

import re
from typing import Any, Sequence

from rehabgp.cli.override_checks import check_overrides, override_values, searchpath_options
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


def _first_values(parsed: list[Any]) -> list[str]:
    """The overrides with each sweep reduced to its first value (to compose one job)."""
    out = []
    for o in parsed:
        if not o.is_sweep_override():
            out.append(o.input_line)
            continue
        values = [v for v in o.sweep_string_iterator()] if override_values(o) else []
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
    missing = re.search(r"Could not load 'hydra/(launcher|sweeper)/(\w+)'", text)
    if missing:  # a Hydra plugin that is not installed: say which package brings it
        package = next((p for prefix, p in _HYDRA_PLUGINS.items() if missing.group(2).startswith(prefix)), None)
        message += (f" (Hydra's {missing.group(2)} {missing.group(1)} is not installed"
                    + (f": pip install {package}" if package else "") + "; docs/cluster.md)")
    # Hydra suggests '+key=value' for an unknown key, which only moves the error into the class
    return re.sub(r"\s*To append to your config use \+\S+", "", message)


#: the packages of Hydra's launcher and sweeper plugins, by the prefix of their config names
_HYDRA_PLUGINS = {"submitit": "hydra-submitit-launcher", "ray": "hydra-ray-launcher", "joblib": "hydra-joblib-launcher",
                  "rq": "hydra-rq-launcher", "optuna": "hydra-optuna-sweeper", "ax": "hydra-ax-sweeper",
                  "nevergrad": "hydra-nevergrad-sweeper"}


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
            extra = searchpath_options(parsed)
            search = _first_values([o for o in parsed if o.key_or_group == "hydra.searchpath"])
            groups = [o.input_line for o in parsed
                      if loader.get_group_options(o.key_or_group) or o.key_or_group in extra]
            check_overrides(loader, _compose(compose, config_name, search),
                            [o for o in parsed if o.input_line in groups], extra)
            cfg = _compose(compose, config_name, search + _first_values([o for o in parsed if o.input_line in groups]))
            check_overrides(loader, cfg, [o for o in parsed if o.input_line not in groups], extra)
            full = _compose(compose, config_name, _first_values(parsed), hydra=True)
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(_composition_message(exc)) from None
    if multirun:
        _check_sweep_outputs(config_name, parsed)
    return _layout(config_name, full, {o.key_or_group for o in parsed}, multirun)


def _check_sweep_outputs(config_name: str, parsed: list[Any]) -> None:
    """An ``output=`` (or ``output_dir=``) every job of a sweep would write: refused before the jobs run (one job
    would write it, the others fail on it once their work was done)."""
    import os

    from rehabgp.schema import SCHEMAS

    swept = [o.key_or_group for o in parsed if o.is_sweep_override() and not o.key_or_group.startswith("hydra")]
    if not swept:
        return
    schema = SCHEMAS.get(config_name)
    in_run_dir = bool(getattr(schema, "OUTPUT_IN_RUN_DIR", False))
    named_by = tuple(getattr(schema, "DEFAULT_OUTPUT_FROM", ()))
    given = {o.key_or_group for o in parsed}
    if named_by and "output" not in given and not set(named_by) & set(swept):
        raise ConfigError(f"every job of the sweep over {', '.join(swept)} would write the default output (named "
                          f"after {', '.join(named_by)} alone): give output=... with ${{hydra:job.num}} in it")
    for o in parsed:
        if o.key_or_group not in ("output", "output_dir") or o.is_sweep_override():
            continue
        value = str(o.value())
        if "${" in value or (in_run_dir and not os.path.isabs(os.path.expanduser(value))):
            continue  # an interpolation, or a path inside each job's own run directory
        raise ConfigError(f"{o.key_or_group}={value} is the same for every job of the sweep over "
                          f"{', '.join(swept)}: sweep it too, or name each job's (e.g. "
                          f"{o.key_or_group}=job${{hydra:job.num}}_{os.path.basename(value) or 'out'})")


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
