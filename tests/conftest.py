"""Fixtures shared by every test folder."""
from __future__ import annotations

import logging
import os
import subprocess
import sys
from pathlib import Path
from typing import Callable

import pytest

from rehabgp.schema import register

register()  # every command's schema: the tests compose any command's config (a command registers only its own)

#: the shared KERAAL samples (read-only, beside the project; absent on a user's machine)
KERAAL_ROOT = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "keraal"


@pytest.fixture(scope="session")
def keraal_root() -> Path:
    """The shared KERAAL samples' folder; the test skips, saying why, where it is absent."""
    if not KERAAL_ROOT.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL_ROOT.resolve()} (shared, read-only data)")
    return KERAAL_ROOT


@pytest.fixture(scope="session")
def train_demo() -> Callable[..., tuple]:
    """``train_demo(overrides, out) -> (cfg, trained, source)``: the demo's real config, shrunk by the
    overrides, its outputs under ``out``, trained."""

    def run(overrides: list[str], out) -> tuple:
        from hydra import compose, initialize_config_module

        from rehabgp.workflow import train

        with initialize_config_module("rehabgp_conf", version_base="1.3"):
            cfg = compose("demo", overrides=list(overrides) + [f"paths.output_dir={out}", f"paths.launch_dir={out}"])
        trained, _, source = train(cfg)
        return cfg, trained, source

    return run


@pytest.fixture
def run_main(capfd, monkeypatch) -> Callable[..., subprocess.CompletedProcess]:
    """``run_main(main, prog, *args)``: a command's ``main()`` run in this process, as a CompletedProcess."""

    def run(main: Callable[[], None], prog: str, *args: str) -> subprocess.CompletedProcess:
        capfd.readouterr()
        monkeypatch.setattr(sys, "argv", [prog, *args])
        saved = _logging_state()
        environ = dict(os.environ)
        code = 0
        try:
            main()
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        finally:
            _restore_logging(saved)
            _forget_hydra_job()
            os.environ.clear()
            os.environ.update(environ)  # e.g. the OMP_WAIT_POLICY a command sets for itself
        out, err = capfd.readouterr()
        return subprocess.CompletedProcess([prog, *args], code, out, err)

    return run


def _forget_hydra_job() -> None:
    """Hydra keeps the last job's config in a singleton: code that asks whether it runs under Hydra (the
    tracking's overrides tag, the thread policy's sweep check) would see a finished in-process command's."""
    from hydra.core.hydra_config import HydraConfig

    HydraConfig.instance().cfg = None


def _logging_state() -> dict:
    """Every logger's level, handlers, propagation and disabled flag (Hydra's job logging reconfigures them)."""
    loggers = [logging.getLogger()] + [lg for lg in logging.root.manager.loggerDict.values()
                                       if isinstance(lg, logging.Logger)]
    return {lg: (lg.level, list(lg.handlers), lg.propagate, lg.disabled) for lg in loggers}


def _restore_logging(saved: dict) -> None:
    """Undo an in-process command's logging set-up: its handlers (a log file in a run directory a test
    removes afterwards) closed, every logger as it was."""
    loggers = [logging.getLogger()] + [lg for lg in logging.root.manager.loggerDict.values()
                                       if isinstance(lg, logging.Logger)]
    for lg in loggers:
        level, handlers, propagate, disabled = saved.get(lg, (logging.NOTSET, [], True, False))
        for h in list(lg.handlers):
            if h not in handlers:
                lg.removeHandler(h)
                h.close()
        for h in handlers:
            if h not in lg.handlers:
                lg.addHandler(h)
        lg.setLevel(level)
        lg.propagate, lg.disabled = propagate, disabled
