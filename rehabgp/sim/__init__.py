"""Simulation: replaying robot trajectories in PyBullet (frames, GIF/MP4, reports).

Modules load lazily so that importing :mod:`rehabgp.sim.urdfgen` (used by robot plugins
to write their URDFs) does not import PyBullet.

* :func:`replay` / :func:`replay_to_gif` (:mod:`rehabgp.sim.replay`): play motor angles on a robot's URDF.
* :class:`SimWorld` (:mod:`rehabgp.sim.world`): one robot in its own PyBullet client.
* :class:`Camera` (:mod:`rehabgp.sim.camera`): the replay camera.
* :func:`motion_report` (:mod:`rehabgp.sim.report`): limits, speeds, self-collisions of a trajectory.
"""
from __future__ import annotations

import importlib
from typing import Any

__all__ = ["replay", "replay_to_gif", "ReplayResult", "SimWorld", "Camera", "motion_report", "write_gif",
           "write_mp4", "render_pose"]

_WHERE = {
    "replay": "rehabgp.sim.replay", "replay_to_gif": "rehabgp.sim.replay", "ReplayResult": "rehabgp.sim.replay",
    "SimWorld": "rehabgp.sim.world", "Camera": "rehabgp.sim.camera", "motion_report": "rehabgp.sim.report",
    "write_gif": "rehabgp.sim.video", "write_mp4": "rehabgp.sim.video", "render_pose": "rehabgp.sim.pose",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(importlib.import_module(_WHERE[name]), name)
    raise AttributeError(f"module 'rehabgp.sim' has no attribute {name!r}")
