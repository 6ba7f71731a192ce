"""Time alignment of a human recording with its robot counterpart.

A human demonstration and the robot program it goes with rarely have the same length
or timing: the KERAAL Kinect samples last about 6.5 s while the Poppy programs they
imitate last 38-43 s (see :mod:`rehabgp.data.keraal`). :func:`align_pair` returns the
robot recording resampled onto the human's frames (same number of frames, the
human's frame rate), so that frame ``t`` of both is one training pair:

``method="resample"``
    linear time normalisation: the robot recording is stretched to the human's
    duration (first and last frames kept). Right when both were recorded together.
``method="dtw"``
    dynamic time warping between features both sides share: the human is first
    retargeted to the robot's motors (the robot plugin's geometric retargeting,
    :attr:`RobotSpec.retarget <rehabgp.robots.spec.RobotSpec.retarget>`), then DTW
    matches it with the robot's angles on the motors both sides have; each human frame
    gets the mean of the robot frames the optimal path matches it with.

DTW features (``features``):

``"angles"``
    the motor angles themselves, in degrees.
``"pose"``
    the robot's forward kinematics of those angles (chest up and forward directions,
    upper-arm and forearm directions in the body frame), for robots whose plugin
    provides it (Poppy Humanoid). Redundant angle representations of one pose (an
    arm raised overhead by ``shoulder_y = -180`` or by ``shoulder_x = 180``, an arm
    held sideways with or without ``arm_z``) give different angles but the same
    directions; on the KERAAL samples angle-space DTW skips whole segments of the
    lateral-stretch and trunk-rotation programs for that reason, pose DTW does not.
a callable
    ``(angles (T, M), motor names) -> (T, F)``.

Mirroring (``mirror``): a participant facing the robot may imitate it as in a mirror
(raising their right arm when the robot raises its left). ``mirror=True`` pairs the
human with the left/right mirror image of the robot program (sides swapped, lateral
motors negated), so that the human's left arm is paired with the robot's left arm as the
body-part model needs; ``"auto"`` aligns both the program and its mirror image and keeps
the one of lower DTW cost per path step; ``False`` never mirrors. Mirroring needs the
robot plugin's mirror map (``RobotSpec.mirror``); pose features need its ``pose_features``.

The returned recording's ``metadata["alignment"]`` records the method, the features,
whether the program was mirrored, the DTW cost per path step and ``robot_times``: the
robot time (seconds) each human frame was paired with.
"""
from __future__ import annotations

import logging
import math
import os
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import ConfigError, DataError

__all__ = ["ALIGNMENTS", "align_pair", "resolve_robot", "load_robot_file", "robot_mirror",
           "robot_pose_features"]

log = logging.getLogger(__name__)

ALIGNMENTS = ("resample", "dtw")
_FEATURES = ("angles", "pose")


# --------------------------------------------------------------------------- robot hooks
def resolve_robot(robot: Any = None) -> Any:
    """A :class:`~rehabgp.robots.spec.RobotSpec`, or ``None`` for no robot (see
    :func:`rehabgp.robots.resolve_robot` for the forms accepted)."""
    if robot is None:
        return None
    from rehabgp.robots.registry import resolve_robot as resolve

    return resolve(robot)


def robot_mirror(spec: Any) -> Callable[[np.ndarray, Sequence[str]], np.ndarray] | None:
    """The robot's left/right mirror map ``(angles (T, M), names) -> angles`` (``RobotSpec.mirror``), or ``None``."""
    fn = getattr(spec, "mirror", None) if spec is not None else None
    return fn if callable(fn) else None


def robot_pose_features(spec: Any) -> tuple[Callable[[np.ndarray, Sequence[str]], np.ndarray], list[str]] | None:
    """``(features, motors it reads)`` for ``features="pose"`` (``RobotSpec.pose_features`` and
    ``pose_motors``), or ``None`` if the robot offers none."""
    fn = getattr(spec, "pose_features", None) if spec is not None else None
    if not callable(fn):
        return None
    return fn, list(getattr(spec, "pose_motors", None) or spec.motor_names)


# --------------------------------------------------------------------------- loading
def load_robot_file(path: str | os.PathLike, robot_fps: float | None = 30.0, motors: Sequence[str] | None = None
                    ) -> Recording:
    """A robot recording from a pypot Move JSON or a KERAAL Poppy mov/exo file.

    An exo program is sampled at ``robot_fps``; a mov or a Move is resampled to it (``None``:
    keep the file's rate).

    :raises DataError: the file's own errors, or a file that holds no robot recording.
    """
    from rehabgp.data.loaders import detect_modality, load_recording

    modality = detect_modality(path)
    if modality not in ("move", "mov", "exo"):
        raise DataError(f"expected a robot file (a pypot Move JSON, a Poppy mov or exo program), got a "
                        f"{modality} recording", path)
    kwargs: dict[str, Any] = {}
    if modality == "exo" and robot_fps:
        kwargs["fps"] = float(robot_fps)
    if modality in ("exo", "mov") and motors is not None:
        kwargs["motors"] = list(motors)
    rec = load_recording(path, modality=modality, **kwargs)
    if robot_fps and modality != "exo" and rec.n_frames > 1 and not math.isclose(rec.fps, float(robot_fps)):
        meta = dict(rec.metadata)
        meta["original_fps"] = rec.fps
        rec = rec.resample(fps=float(robot_fps))
        rec.metadata = meta
    return rec


# --------------------------------------------------------------------------- alignment
def _check_recordings(human: Recording, robot: Recording) -> None:
    if not isinstance(human, Recording) or not isinstance(robot, Recording):
        raise DataError("align_pair needs two Recording objects")
    if robot.kind != "robot":
        raise DataError(f"the robot side must be a robot recording, got a {robot.kind} one",
                        robot.metadata.get("source"))
    if human.n_frames < 2 or robot.n_frames < 2:
        raise DataError(f"cannot align recordings of {human.n_frames} and {robot.n_frames} frames (need 2 or more)",
                        human.metadata.get("source"))


def _retargeted(human: Recording, retarget: Any, retarget_motors: Sequence[str] | None, robot: Recording,
                space: Any = None) -> tuple[np.ndarray, list[str]]:
    """The human's retargeted motor angles and their motor names."""
    from rehabgp.robots.spec import RobotSpec

    if isinstance(retarget, RobotSpec):
        if retarget.retarget is None:
            raise ConfigError(f"robot {retarget.name!r} has no geometric retargeting: use alignment=resample")
        fn, names = retarget.retarget, list(retarget.motor_names)
    elif callable(retarget):
        fn, names = retarget, None
    else:
        raise ConfigError("DTW alignment needs a retargeting (a RobotSpec or a callable Recording -> (T, M) angles)")
    out = fn(human, space=space) if space is not None and _takes_space(fn) else fn(human)
    if isinstance(out, Recording):
        return out.frames, list(out.names)
    angles = np.asarray(out, dtype=np.float64)
    if retarget_motors is not None:
        names = list(retarget_motors)
    elif names is None:
        names = list(robot.names)
    if angles.ndim != 2 or angles.shape != (human.n_frames, len(names)):
        raise DataError(f"the retargeting returned shape {angles.shape}, expected ({human.n_frames}, {len(names)}) "
                        f"angles for motors {names}", human.metadata.get("source"))
    return angles, names


def _takes_space(fn: Callable) -> bool:
    import inspect

    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.name == "space" or p.kind is inspect.Parameter.VAR_KEYWORD for p in params)


def _warp(robot_frames: np.ndarray, path: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean robot frame and mean robot index per human frame along a DTW path."""
    counts = np.bincount(path[:, 0], minlength=n).astype(np.float64)
    frames = np.zeros((n, robot_frames.shape[1]))
    np.add.at(frames, path[:, 0], robot_frames[path[:, 1]])
    index = np.bincount(path[:, 0], weights=path[:, 1].astype(np.float64), minlength=n)
    return frames / counts[:, None], index / counts


def _features(kind: Any, spec: Any, angles: np.ndarray, names: list[str]) -> np.ndarray:
    if callable(kind):
        out = np.asarray(kind(angles, names), dtype=np.float64)
        if out.ndim != 2 or out.shape[0] != angles.shape[0]:
            raise DataError(f"the DTW feature function returned shape {out.shape} for {angles.shape[0]} frames")
        return out
    if kind == "angles":
        return angles
    pose = robot_pose_features(spec) if spec is not None else None
    if pose is None:
        raise ConfigError(f"features='pose' needs a robot whose plugin gives pose features "
                          f"(robot {getattr(spec, 'name', None)!r} has none): use features='angles'")
    return pose[0](angles, names)


def align_pair(human: Recording, robot: Recording, method: str = "resample", retarget: Any = None, *,
               retarget_motors: Sequence[str] | None = None, motors: Sequence[str] | None = None,
               features: str | Callable = "angles", mirror: bool | str = False, window: int | None = None,
               space: Any = None) -> Recording:
    """The robot recording resampled onto the human's frames.

    :param human: the human (skeleton) recording.
    :param robot: its robot counterpart (any length).
    :param method: ``"resample"`` (linear time normalisation) or ``"dtw"``.
    :param retarget: for DTW: a :class:`~rehabgp.robots.spec.RobotSpec` (its ``retarget``,
        motors and, for ``features="pose"``/``mirror``, its plugin's hooks) or a callable
        ``Recording -> (T, M)`` angles (or a robot Recording).
    :param retarget_motors: motor names of a callable's ``(T, M)`` output (default: the spec's
        motors, else the robot recording's).
    :param motors: DTW on these motors only (default: every motor both sides have); for
        ``features="angles"`` or a callable (``"pose"`` reads the motors its robot needs).
    :param features: ``"angles"``, ``"pose"`` or a callable ``(angles, names) -> (T, F)``.
    :param mirror: ``False``, ``True`` or ``"auto"`` (see the module docstring).
    :param window: Sakoe-Chiba half-width of the DTW band, in frames (``None``: no band).
    :param space: the skeleton space passed to the retargeting (``space=``), if any.
    :returns: a robot recording with ``human.n_frames`` frames at ``human.fps``.
    :raises DataError: recordings that cannot be aligned; :class:`ConfigError`: bad options.
    """
    from rehabgp.motion.alignment import dtw, resample
    from rehabgp.robots.spec import RobotSpec

    if method not in ALIGNMENTS:
        raise ConfigError(f"alignment must be one of {list(ALIGNMENTS)}, got {method!r}")
    if mirror not in (True, False, "auto"):
        raise ConfigError(f"mirror must be true, false or 'auto', got {mirror!r}")
    if not callable(features) and features not in _FEATURES:
        raise ConfigError(f"DTW features must be one of {list(_FEATURES)} or a callable, got {features!r}")
    _check_recordings(human, robot)
    n = human.n_frames
    spec = retarget if isinstance(retarget, RobotSpec) else None
    info: dict[str, Any] = {"method": method, "robot_frames": robot.n_frames, "robot_fps": robot.fps,
                            "mirrored": False}
    if method == "resample":
        frames = resample(robot.frames, n)
        info["robot_times"] = np.linspace(0.0, robot.duration, n)
        return _result(robot, frames, human, info)

    angles, names = _retargeted(human, retarget, retarget_motors, robot, space)
    shared = [m for m in names if m in robot.names]
    if motors is not None:
        unknown = [m for m in motors if m not in shared]
        if unknown:
            raise ConfigError(f"DTW motors {unknown} are not on both sides (shared: {shared})")
        shared = list(motors)
    if features == "pose" and spec is not None and robot_pose_features(spec) is not None:
        need = robot_pose_features(spec)[1]
        lacking = [m for m in need if m not in robot.names or m not in names]
        if lacking:
            raise DataError(f"pose features need the motors {lacking} on both sides; use features='angles'",
                            robot.metadata.get("source"))
        shared = list(need)
    if not shared:
        raise DataError(f"the retargeted human motors {names} and the robot's {robot.names} have none in common",
                        robot.metadata.get("source"))
    h_angles = angles[:, [names.index(m) for m in shared]]
    candidates = [False, True] if mirror == "auto" else [bool(mirror)]
    mirror_fn = robot_mirror(spec) if spec is not None else None
    if True in candidates and mirror_fn is None:
        if mirror is True:
            raise ConfigError(f"robot {getattr(spec, 'name', None)!r} has no mirror map: use mirror=false")
        candidates = [False]
    h_feat = _features(features, spec, h_angles, shared)
    best = None
    for mirrored in candidates:
        program = mirror_fn(robot.frames, robot.names) if mirrored else robot.frames
        r_feat = _features(features, spec, program[:, [robot.names.index(m) for m in shared]], shared)
        if h_feat.shape[1] != r_feat.shape[1]:
            raise DataError(f"DTW features of {h_feat.shape[1]} and {r_feat.shape[1]} dimensions")
        cost, path = dtw(h_feat, r_feat, window=window)
        per_step = cost / len(path)
        info["cost_per_step_mirrored" if mirrored else "cost_per_step_direct"] = float(per_step)
        if best is None or per_step < best[0]:
            best = (per_step, mirrored, program, path)
    per_step, mirrored, program, path = best
    frames, index = _warp(program, path, n)
    info.update({"features": features if isinstance(features, str) else getattr(features, "__name__", "custom"),
                 "motors": shared, "mirrored": bool(mirrored), "cost_per_step": float(per_step),
                 "robot_times": index / robot.fps, "window": window})
    log.debug("%s: DTW paired with %s%s (cost %.3g per step)", human.metadata.get("source"),
              robot.metadata.get("source"), " mirrored" if mirrored else "", per_step)
    return _result(robot, frames, human, info)


def _result(robot: Recording, frames: np.ndarray, human: Recording, info: dict[str, Any]) -> Recording:
    meta = dict(robot.metadata)
    meta["alignment"] = info
    meta["paired_with"] = human.metadata.get("source")
    return replace(robot, frames=np.asarray(frames, dtype=np.float64), fps=float(human.fps), orientations=None,
                   metadata=meta)


def resolve_path(path: str | os.PathLike, base: Path) -> Path:
    """``path`` with ``~`` expanded, relative to ``base`` unless absolute."""
    p = Path(os.path.expanduser(str(path)))
    return p if p.is_absolute() else base / p
