"""The thin layer between a console script and an experiment's pure ``run(cfg) -> metrics``.

Each command is a Hydra app over the installed ``rehabgp_conf`` package. A
:class:`~rehabgp.errors.RehabgpError` becomes one line on stderr and exit status 2;
``--debug`` (or ``hydra.verbose=true``) shows the traceback instead.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any, Callable

from omegaconf import DictConfig

from rehabgp.errors import RehabgpError

__all__ = ["hydra_command", "output_dir", "launch_dir", "resolve_input"]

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


def hydra_command(config_name: str, run: Callable[[DictConfig], Any], prog: str | None = None) -> Callable[[], None]:
    """A console-script entry point that runs ``run(cfg)`` as a Hydra app.

    :param config_name: the primary config in ``conf/`` (e.g. ``"train"``).
    :param run: the experiment function.
    :param prog: the command's name for error messages.
    """

    def main() -> None:
        import hydra

        name = prog or Path(sys.argv[0]).name
        debug = "--debug" in sys.argv
        if debug:
            sys.argv.remove("--debug")
        debug = debug or any(a.startswith("hydra.verbose=") and not a.endswith("=false") for a in sys.argv)

        @hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name=config_name)
        def _task(cfg: DictConfig) -> Any:
            try:
                return run(cfg)
            except RehabgpError as exc:
                if debug:
                    raise
                print(f"{name}: error: {exc}", file=sys.stderr)
                sys.exit(2)

        _task()

    return main
