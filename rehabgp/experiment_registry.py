"""Experiments a command runs, registered by name and found through entry points.

An experiment is a function ``evaluate(cfg, trained, source, logger=None, out_dir=None) ->
(results, table)`` (see ``experiments/imitation.py``). Packages declare theirs as
``[project.entry-points."rehabgp.experiments"] name = "module:evaluate"``; entry points are read
lazily, on the first look-up, so the commands import no experiment they do not run.
"""
from __future__ import annotations

from typing import Any, Callable

from rehabgp.entry_points import EntryPointRegistry
from rehabgp.errors import ConfigError

__all__ = ["ENTRY_POINT_GROUP", "EXPERIMENTS", "register_experiment", "registered_experiments", "load_experiment"]

ENTRY_POINT_GROUP = "rehabgp.experiments"
#: the experiments' registry: name -> ``evaluate`` function (an unknown name is the user's error)
EXPERIMENTS: EntryPointRegistry[Any] = EntryPointRegistry("experiment", ENTRY_POINT_GROUP, unknown_error=ConfigError)


def register_experiment(name: str, target: Callable[..., Any] | str, overwrite: bool = False) -> None:
    """Register an experiment's ``evaluate`` function (or ``"module:attr"``) under ``name``."""
    EXPERIMENTS.register(name, target, overwrite)


def registered_experiments() -> list[str]:
    """Names of every known experiment (entry points included)."""
    return EXPERIMENTS.names()


def load_experiment(name: str) -> Callable[..., Any]:
    """The ``evaluate`` function registered as ``name``.

    :raises ConfigError: no experiment of that name (the message lists the registered ones).
    :raises PluginError: its module fails to import or does not hold a callable.
    """
    return EXPERIMENTS.resolve(name)
