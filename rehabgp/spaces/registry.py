"""Observation-space plugins, found through the entry-point group ``rehabgp.spaces``."""
from __future__ import annotations

from importlib import import_module, metadata
from typing import Any

from rehabgp.errors import PluginError
from rehabgp.spaces.base import ObservationSpace

__all__ = ["SPACE_ENTRY_POINT_GROUP", "load_space", "registered_spaces"]

SPACE_ENTRY_POINT_GROUP = "rehabgp.spaces"


def registered_spaces() -> list[str]:
    return sorted(ep.name for ep in metadata.entry_points(group=SPACE_ENTRY_POINT_GROUP))


def load_space(name: str, **kwargs: Any) -> ObservationSpace:
    """Build the observation space registered as ``name`` (e.g. ``"kinect_v2"``, ``"vicon"``)."""
    eps = {ep.name: ep for ep in metadata.entry_points(group=SPACE_ENTRY_POINT_GROUP)}
    if name not in eps:
        raise PluginError(f"no observation space named {name!r} (registered: {', '.join(sorted(eps)) or 'none'})")
    try:
        cls = eps[name].load()
    except Exception as exc:
        raise PluginError(f"space plugin {name!r} ({eps[name].value}) failed to load: {exc}") from exc
    space = cls(**kwargs)
    if not isinstance(space, ObservationSpace):
        raise PluginError(f"space plugin {name!r} built {type(space).__name__}, not an ObservationSpace")
    return space
