"""Derived joints for sensors without a pelvis or neck-base joint: midpoints of two joints."""
from __future__ import annotations

from dataclasses import replace
from typing import Mapping

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.spaces.skeleton import SkeletonSpace

__all__ = ["with_midpoints", "MidpointSkeletonSpace"]


def with_midpoints(recording: Recording, midpoints: Mapping[str, tuple[str, str]]) -> Recording:
    """The recording with each ``name: (a, b)`` midpoint appended as a joint (if absent and computable)."""
    add = {name: pair for name, pair in midpoints.items()
           if name not in recording.names and all(j in recording.names for j in pair)}
    if not add or recording.kind != "skeleton":
        return recording
    cols = [0.5 * (recording.frames[:, recording.names.index(a)] + recording.frames[:, recording.names.index(b)])
            for a, b in add.values()]
    frames = np.concatenate([recording.frames, np.stack(cols, axis=1)], axis=1)
    ori = recording.orientations
    if ori is not None:
        ori = np.concatenate([ori, np.full((ori.shape[0], len(add), 4), np.nan)], axis=1)
    return replace(recording, frames=frames, names=recording.names + list(add), orientations=ori,
                   metadata=dict(recording.metadata))


class MidpointSkeletonSpace(SkeletonSpace):
    """A :class:`SkeletonSpace` whose joint map includes midpoint joints computed on the fly.

    :param midpoints: ``{derived joint: (joint a, joint b)}``.
    """

    def __init__(self, midpoints: Mapping[str, tuple[str, str]], **kwargs):
        super().__init__(**kwargs)
        self.midpoints = dict(midpoints)

    def with_derived(self, recording: Recording) -> Recording:
        return with_midpoints(recording, self.midpoints)

    def body_positions(self, recording: Recording, scale: float | None = None) -> np.ndarray:
        return super().body_positions(with_midpoints(recording, self.midpoints), scale)

    def encode(self, recording: Recording, scale: float | None = None) -> np.ndarray:
        return super().encode(with_midpoints(recording, self.midpoints), scale)
