"""The thin layer between a console script and an experiment's pure ``run(cfg) -> metrics``.

Each command is a Hydra app over the installed ``rehabgp_conf`` package. Before Hydra starts,
the command line is checked against the composed config (:func:`rehabgp.cli.validate.prepare`:
unknown keys, options and wrong types are one line) and given the shared layout: runs in
``outputs/<command>/<date>/<time>``, sweeps in ``multirun/<command>/...`` through the joblib
launcher. A :class:`~rehabgp.errors.RehabgpError` becomes one line on stderr and exit status 2,
and a run directory that holds nothing but Hydra's own files is removed; ``--debug`` (or
``hydra.verbose=true``) shows the traceback instead and keeps the directory.
"""
from __future__ import annotations

import logging
import os
import sys
from pathlib import Path
from typing import Any, Callable

from omegaconf import DictConfig, OmegaConf

from rehabgp.errors import RehabgpError

__all__ = ["hydra_command", "output_dir", "output_path", "launch_dir", "resolve_input", "input_file", "required"]

CONFIG_PATH = "pkg://rehabgp_conf"


def output_dir(cfg: DictConfig) -> Path:
    """The run's output directory: ``cfg.paths.output_dir`` (Hydra's runtime output dir by default)."""
    path = Path(str(cfg.paths.output_dir))
    path.mkdir(parents=True, exist_ok=True)
    return path


def launch_dir(cfg: DictConfig) -> Path:
    """The directory the command was launched from (Hydra does not change the working directory)."""
    return Path(str(cfg.paths.launch_dir))


def resolve_input(cfg: DictConfig, path: str | os.PathLike) -> Path:
    """A user-given path, relative to the launch directory unless absolute."""
    p = Path(os.path.expanduser(str(path)))
    return p if p.is_absolute() else launch_dir(cfg) / p


def output_path(cfg: DictConfig, name: str | os.PathLike) -> Path:
    """An output path: absolute, or relative to the run's output directory."""
    p = Path(os.path.expanduser(str(name)))
    return p if p.is_absolute() else output_dir(cfg) / p


def required(cfg: DictConfig, key: str, example: str) -> Any:
    """``cfg.<key>``, refused in one line when it is missing, empty or an empty list.

    :param example: a whole command line that gives it, for the message.
    """
    from rehabgp.errors import ConfigError

    value = cfg.get(key)
    if value in (None, "", "???") or (OmegaConf.is_list(value) or isinstance(value, list)) and len(value) == 0:
        raise ConfigError(f"{key}=... is required (e.g. {example})")
    return value


def input_file(cfg: DictConfig, key: str, what: str = "file", expected: str | None = None) -> Path:
    """The file named by ``cfg.<key>`` (launch-relative), refused in one line if missing or a directory.

    :param what: what the file is, for the message (``"model file"``).
    :param expected: what it should hold, e.g. the formats read.
    """
    from rehabgp.errors import ConfigError, DataError

    hint = f" ({expected})" if expected else ""
    value = cfg.get(key)
    if value in (None, "", "???"):
        raise ConfigError(f"{key}=PATH is required: a {what}{hint}")
    path = resolve_input(cfg, str(value))
    if path.is_dir():
        raise DataError(f"{key}= names a directory, not a {what}{hint}", path)
    if not path.is_file():
        raise DataError(f"no such {what} ({key}=){hint}", path)
    return path


def _discard_run_dir(cfg: DictConfig) -> None:
    """Remove a single run's directory if Hydra's files are all it holds (the run failed before writing)."""
    import shutil

    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    try:
        hc = HydraConfig.get()
        if hc.mode != RunMode.RUN:
            return
        out = Path(hc.runtime.output_dir).resolve()
        keep = {hc.output_subdir or ".hydra", f"{hc.job.name}.log"}
    except Exception:  # not under Hydra
        return
    cwd = Path.cwd().resolve()
    if out == cwd or out in cwd.parents or not out.is_dir() or any(p.name not in keep for p in out.iterdir()):
        return
    shutil.rmtree(out, ignore_errors=True)
    for parent in out.parents:  # the empty <date>/ and <command>/ folders above it
        if parent == cwd or parent in cwd.parents:
            break
        try:
            parent.rmdir()
        except OSError:
            break


class FoldRepeats(logging.Filter):
    """Let the first warning of each kind through (same logger, same message template); count the others.

    :meth:`summary` logs one line per folded kind: how many more there were.
    """

    def __init__(self) -> None:
        super().__init__()
        self.counts: dict[tuple[str, Any], int] = {}
        self.first: dict[tuple[str, Any], logging.LogRecord] = {}

    def filter(self, record: logging.LogRecord) -> bool:
        decided = getattr(record, "_rehabgp_fold", None)
        if decided is not None:  # the same record at the next handler (console, then log file)
            return decided
        if record.levelno < logging.WARNING or getattr(record, "folded", False):
            return True
        key = (record.name, record.msg)
        self.counts[key] = self.counts.get(key, 0) + 1
        self.first.setdefault(key, record)
        record._rehabgp_fold = self.counts[key] == 1
        return record._rehabgp_fold

    def summary(self) -> None:
        for key, n in self.counts.items():
            if n > 1:
                first = self.first[key]
                text = first.getMessage()
                text = text if len(text) <= 100 else text[:97] + "..."
                logging.getLogger(first.name).log(first.levelno, "%d more warning(s) of the kind of: %s", n - 1,
                                                  text, extra={"folded": True})
        self.counts.clear()


def hydra_command(config_name: str, run: Callable[[DictConfig], Any], prog: str | None = None) -> Callable[[], None]:
    """A console-script entry point that runs ``run(cfg)`` as a Hydra app.

    :param config_name: the primary config in ``conf/`` (e.g. ``"train"``).
    :param run: the experiment function.
    :param prog: the command's name for error messages.
    """

    def main() -> None:
        from rehabgp.cli.validate import prepare

        name = prog or Path(sys.argv[0]).name
        debug = "--debug" in sys.argv
        if debug:
            sys.argv.remove("--debug")
        debug = debug or any(a.startswith("hydra.verbose=") and not a.endswith("=false") for a in sys.argv)
        try:
            extra = prepare(config_name, sys.argv[1:])
        except RehabgpError as exc:
            if debug:
                raise
            print(f"{name}: error: {exc}", file=sys.stderr)
            sys.exit(2)
        sys.argv = [sys.argv[0], *sys.argv[1:], *extra]
        import hydra

        @hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name=config_name)
        def _task(cfg: DictConfig) -> Any:
            fold = FoldRepeats()
            handlers = logging.getLogger().handlers
            for handler in handlers:
                handler.addFilter(fold)
            try:
                result = run(cfg)
                fold.summary()
                return result
            except RehabgpError as exc:
                if debug:
                    raise
                _discard_run_dir(cfg)
                print(f"{name}: error: {exc}", file=sys.stderr)
                sys.exit(2)
            finally:
                for handler in handlers:
                    handler.removeFilter(fold)

        _task()

    return main
