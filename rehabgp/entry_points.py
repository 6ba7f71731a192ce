"""What the registries share: a ``"module:attr"`` target resolved to the callable it names."""
from __future__ import annotations

from importlib import import_module
from typing import Any, Callable

from rehabgp.errors import PluginError

__all__ = ["resolve_target"]


def resolve_target(kind: str, name: str, target: Callable[..., Any] | str) -> Callable[..., Any]:
    """The callable ``target`` names (a callable is returned as it is).

    :param kind: what is being loaded, for the messages (e.g. ``"robot plugin"``).
    :param name: its registered name.
    :param target: a callable or ``"module:attr[.attr]"``.
    :raises PluginError: the module fails to import, lacks the attribute, or it is not callable.
    """
    if callable(target):
        return target
    module_name, _, attr = str(target).partition(":")
    try:
        obj: Any = import_module(module_name)
        for part in attr.split(".") if attr else []:
            obj = getattr(obj, part)
    except Exception as exc:  # a broken plugin must name itself
        raise PluginError(f"{kind} {name!r} ({target}) failed to load: {type(exc).__name__}: {exc}") from exc
    if not callable(obj):
        raise PluginError(f"{kind} {name!r} ({target}) is not callable")
    return obj
