"""Which columns each body part reads and predicts: the partition of a ``body_parts`` config through the spaces'
item names (:func:`resolve_parts`), and the checks of a part spec given as column lists."""
from __future__ import annotations

import numbers
from typing import Any, Mapping

from rehabgp.errors import ConfigError

__all__ = ["BodyPart", "resolve_parts", "part_spec"]


class BodyPart(dict):
    """``{"human": [columns], "robot": [columns], "latent_dim": int | None}``."""


def resolve_parts(config: Mapping[str, Any], human_space: Any, robot_space: Any) -> dict[str, dict[str, Any]]:
    """Column lists per part from a ``body_parts`` config.

    Each part gives ``human`` and ``robot`` as a list of joint / motor names, as the name of
    one of the space's own parts (``joint_parts``), or ``all``; optionally ``latent_dim``.
    """
    parts: dict[str, dict[str, Any]] = {}
    for part, spec in config.items():
        if not hasattr(spec, "get"):
            raise ConfigError(f"body part {part!r}: expected a mapping with 'human' and 'robot', got {spec!r}")
        entry: dict[str, Any] = {}
        for role, space in (("human", human_space), ("robot", robot_space)):
            items = spec.get(role, part)
            if isinstance(items, str):
                if items == "all":
                    items = space.items
                elif items in getattr(space, "joint_parts", {}):
                    items = space.joint_parts[items]
                else:
                    raise ConfigError(f"body part {part!r}: space {space.name!r} has no part {items!r} "
                                      f"(has {sorted(getattr(space, 'joint_parts', {}))})")
            entry[role] = space.columns(list(items))
            entry[f"{role}_items"] = list(items)
        entry["latent_dim"] = spec.get("latent_dim")
        parts[str(part)] = entry
    robot_cols = [c for e in parts.values() for c in e["robot"]]
    if len(robot_cols) != len(set(robot_cols)):
        raise ConfigError("body parts share a robot motor: each motor must belong to one part")
    return parts


def _columns(part: str, spec: Mapping[str, Any], key: str, size: int | None) -> list[int]:
    """A part's ``human`` or ``robot`` columns: a non-empty list of distinct integers within ``[0, size)``."""
    cols = spec.get(key) if isinstance(spec, Mapping) else None
    if cols is None or isinstance(cols, (str, bytes)) or not hasattr(cols, "__iter__"):
        raise ConfigError(f"body part {part!r}: expected {{human: [columns], robot: [columns]}}, its {key!r} is "
                          f"{cols!r}")
    cols = list(cols)
    if not cols or not all(isinstance(c, numbers.Integral) and not isinstance(c, bool) for c in cols):
        raise ConfigError(f"body part {part!r}: {key} columns must be a non-empty list of integers, got {cols!r}")
    bad = [int(c) for c in cols if c < 0 or (size is not None and c >= size)]
    if bad or len(set(cols)) != len(cols):
        raise ConfigError(f"body part {part!r}: {key} columns {bad or cols} are not distinct columns of "
                          f"0..{'N-1' if size is None else size - 1}")
    return [int(c) for c in cols]


def part_spec(part: str, spec: Mapping[str, Any], human_dim: int | None, robot_dim: int | None) -> dict[str, Any]:
    """One part's checked spec: ``{"human": [...], "robot": [...], "latent_dim": ...}``."""
    return {"human": _columns(part, spec, "human", human_dim), "robot": _columns(part, spec, "robot", robot_dim),
            "latent_dim": spec.get("latent_dim")}
