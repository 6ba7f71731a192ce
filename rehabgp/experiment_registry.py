"""Experiments a command runs, registered by name and found through entry points.

An experiment is a function ``evaluate(cfg, trained, source, logger=None, out_dir=None) ->
(results, table)`` (see ``experiments/imitation.py``). Packages declare theirs as
``[project.entry-points."rehabgp.experiments"] name = "module:evaluate"``; entry points are read
lazily, on the first look-up, so the commands import no experiment they do not run.
"""
from __future__ import annotations

from importlib import metadata
from typing import Any, Callable

from rehabgp.entry_points import resolve_target
from rehabgp.errors import ConfigError, PluginError

__all__ = ["ENTRY_POINT_GROUP", "register_experiment", "registered_experiments", "load_experiment"]

ENTRY_POINT_GROUP = "rehabgp.experiments"

_targets: dict[str, Callable[..., Any] | str] = {}
_entry_points_loaded = False


def register_experiment(name: str, target: Callable[..., Any] | str, overwrite: bool = False) -> None:
    """Register an experiment's ``evaluate`` function (or ``"module:attr"``) under ``name``."""
    if name in _targets and not overwrite:
        raise PluginError(f"experiment {name!r} is already registered")
    _targets[name] = target


def _load_entry_points() -> None:
    global _entry_points_loaded
    if not _entry_points_loaded:
        _entry_points_loaded = True
        for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
            _targets.setdefault(ep.name, ep.value)


def registered_experiments() -> list[str]:
    """Names of every known experiment (entry points included)."""
    _load_entry_points()
    return sorted(_targets)


def load_experiment(name: str) -> Callable[..., Any]:
    """The ``evaluate`` function registered as ``name``.

    :raises ConfigError: no experiment of that name (the message lists the registered ones).
    :raises PluginError: its module fails to import or does not hold a callable.
    """
    _load_entry_points()
    if name not in _targets:
        raise ConfigError(f"unknown experiment {name!r} (registered: {', '.join(sorted(_targets)) or 'none'})")
    obj = resolve_target("experiment", name, _targets[name])
    _targets[name] = obj
    return obj
