"""The thin layer between a console script and an experiment's pure ``run(cfg) -> metrics``.

Each command is a Hydra app over the installed ``rehabgp_conf`` package. Before Hydra starts,
the command line is checked against the composed config (:func:`rehabgp.cli.validate.prepare`:
unknown keys, options and wrong types are one line) and given the shared layout: runs in
``outputs/<command>/<date>/<time>``, sweeps in ``multirun/<command>/...`` through the joblib
launcher. A :class:`~rehabgp.errors.RehabgpError` becomes one line on stderr and exit status 2,
and a run directory that this run created and that holds nothing but Hydra's own files is
removed (:func:`rehabgp.paths.discard_run_dir`); ``--debug`` (or
``hydra.verbose=true``) shows the traceback instead and keeps the directory.
"""
from __future__ import annotations

import logging
import os
import sys
from pathlib import Path
from typing import Any, Callable

from hydra.errors import CompactHydraException
from omegaconf import DictConfig, OmegaConf

from rehabgp.errors import RehabgpError
from rehabgp.paths import discard_run_dir, input_file, launch_dir, output_dir, output_path, resolve_input  # re-exported

__all__ = ["hydra_command", "output_dir", "output_path", "launch_dir", "resolve_input", "input_file", "required",
           "to_stderr"]

CONFIG_PATH = "pkg://rehabgp_conf"


def to_stderr(message: str) -> None:
    """A note for the user on standard error (where a command's one-line notes go, beside its safety line)."""
    print(message, file=sys.stderr)


def required(cfg: DictConfig, key: str, example: str) -> Any:
    """``cfg.<key>``, refused in one line when it is missing, empty or an empty list.

    :param example: a whole command line that gives it, for the message.
    """
    from rehabgp.errors import ConfigError

    value = cfg.get(key)
    if value in (None, "", "???") or (OmegaConf.is_list(value) or isinstance(value, list)) and len(value) == 0:
        raise ConfigError(f"{key}=... is required (e.g. {example})")
    return value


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

    :param config_name: the primary config in ``conf/`` (e.g. ``"train"``); its schema, and only it, is
        registered in Hydra's ConfigStore (:func:`rehabgp.schema.register`).
    :param run: the experiment function.
    :param prog: the command's name for error messages.
    """

    def main() -> None:
        from rehabgp.threadpolicy import passive_wait

        passive_wait()  # before torch loads: OpenMP threads then sleep, not spin, while they wait on a busy machine
        from rehabgp.cli.validate import prepare
        from rehabgp.schema import register

        register(config_name)  # its schema only: each one stored slows every composition (rehabgp.schema.register)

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
                discard_run_dir()
                job = _sweep_job()
                if job is None:
                    print(f"{name}: error: {exc}", file=sys.stderr)
                    sys.exit(2)
                # one job of a sweep: said here (its log), then raised for Hydra to keep in the job's result, so the
                # other jobs go on (an exit here stopped the launcher's pool, and the other jobs' runs with it)
                print(f"{name}: error: job #{job}: {exc}", file=sys.stderr)
                raise SweepJobFailed(f"{name}: error: the sweep stopped: job #{job} failed ({exc}); the other jobs "
                                     "of its batch ran to their end") from None
            finally:
                for handler in handlers:
                    handler.removeFilter(fold)

        if any(a in ("-m", "--multirun") for a in sys.argv[1:]):
            # a failed job's error comes back here (SweepJobFailed) to be said in one line, not after Hydra's
            # hint about HYDRA_FULL_ERROR; any other failure of a sweep is a bug, shown with its traceback
            os.environ["HYDRA_FULL_ERROR"] = "1"
        try:
            _task()
        except SweepJobFailed as exc:
            print(str(exc), file=sys.stderr)
            sys.exit(2)

    return main


class SweepJobFailed(CompactHydraException):
    """A job of a sweep refused by a :class:`~rehabgp.errors.RehabgpError`: kept by Hydra in the job's result and
    raised in the launching process once the job's batch has run; the command says it in one line and exits 2."""


def _sweep_job() -> int | None:
    """This job's number in a sweep (Hydra's multirun), ``None`` in a single run."""
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        hc = HydraConfig.get()
        return int(hc.job.num) if hc.mode == RunMode.MULTIRUN else None
    except Exception:  # not under Hydra
        return None
