"""The observation-space protocol: how raw recordings become model features and back."""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Mapping, Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import ConfigError

__all__ = ["ObservationSpace"]


class ObservationSpace(ABC):
    """A view of the shared model: a feature vector per frame.

    Subclasses give the feature names, the encoding of a :class:`Recording` into a
    ``(T, D)`` feature array and its decoding, and the map from the space's items
    (joints or motors) to feature columns, which body-part configs use.

    :param name: the space's name (e.g. ``"kinect_v2"``).
    """

    name: str = "space"

    @property
    @abstractmethod
    def feature_names(self) -> list[str]:
        """Names of the ``D`` feature columns, in order."""

    @property
    @abstractmethod
    def items(self) -> list[str]:
        """Joint or motor names of this space."""

    @abstractmethod
    def item_columns(self, item: str) -> list[int]:
        """Feature columns that belong to one joint or motor."""

    @abstractmethod
    def encode(self, recording: Recording) -> np.ndarray:
        """``(T, D)`` features of a recording."""

    @abstractmethod
    def decode(self, features: np.ndarray, fps: float = 30.0, metadata: dict | None = None) -> Recording:
        """A recording from ``(T, D)`` features (the inverse of :meth:`encode` up to its invariances)."""

    @property
    def dim(self) -> int:
        return len(self.feature_names)

    def columns(self, items: Sequence[str]) -> list[int]:
        """Feature columns of ``items`` in order; unknown names raise :class:`ConfigError`."""
        unknown = [i for i in items if i not in self.items]
        if unknown:
            raise ConfigError(f"space {self.name!r} has no {unknown}; it has {self.items}")
        cols: list[int] = []
        for item in items:
            cols.extend(self.item_columns(item))
        return cols

    def part_columns(self, parts: Mapping[str, Sequence[str]]) -> dict[str, list[int]]:
        """``{part: columns}`` from ``{part: [joint or motor names]}`` (a body-part config)."""
        return {part: self.columns(list(items)) for part, items in parts.items()}

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, dim={self.dim})"
