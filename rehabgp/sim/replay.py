"""Replay a robot trajectory in PyBullet: frames, an animated GIF (and MP4), and a report.

:func:`replay` is the full tool behind ``rehabgp-replay``; :func:`replay_to_gif` is the
one-call form the demo and the experiments use to attach the motion they generated to
their MLflow runs::

    report = replay_to_gif(recording, None, "my_robot", out_dir / "ideal.gif")
    logger.artifact(out_dir / "ideal.gif")
"""
from __future__ import annotations

import logging
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from rehabgp.data.recording import Recording
from rehabgp.errors import ConfigError, DataError, PluginError
from rehabgp.io import atomic_write_text, check_output, json_text
from rehabgp.robots.spec import RobotSpec
from rehabgp.sim.camera import Camera
from rehabgp.sim.report import motion_report
from rehabgp.sim.trajectory import sample_rows, sim_converter, skeleton_placement, trajectory

__all__ = ["ReplayResult", "replay", "replay_to_gif", "resolve_robot", "trajectory", "skeleton_placement",
           "DEFAULT_RENDER_FPS"]

logger = logging.getLogger(__name__)

DEFAULT_RENDER_FPS = 10.0
#: where a human skeleton is drawn: a panel beside the robot, or over it
SKELETON_MODES = ("side", "overlay")
#: replays with more rendered frames than this show a progress bar by default
PROGRESS_THRESHOLD = 150


@dataclass
class ReplayResult:
    """What :func:`replay` produced."""

    report: dict
    gif: Path | None = None
    mp4: Path | None = None
    report_path: Path | None = None
    frames: list[np.ndarray] = field(default_factory=list)


def resolve_robot(robot: Any, **kwargs: Any) -> RobotSpec:
    """A :class:`RobotSpec` from a spec, a registered name (``kwargs`` go to its factory) or a config node."""
    from rehabgp.robots import load_robot
    from rehabgp.robots import resolve_robot as resolve

    if robot is None:
        raise ConfigError("replay needs a robot: a RobotSpec or a registered robot name")
    if isinstance(robot, str) and kwargs:
        return load_robot(robot, **kwargs)
    return resolve(robot)


def _progress(total: int, enabled: bool | None, desc: str):
    # by default only on a terminal: redirected to a file, a bar's redraws are noise
    show = (total > PROGRESS_THRESHOLD and sys.stderr.isatty()) if enabled is None else bool(enabled)
    if not show:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="frame", file=sys.stderr, leave=False, mininterval=0.5)


def replay(source: Recording | np.ndarray, motor_names: Sequence[str] | None = None,
           robot: RobotSpec | str | None = None, *, fps: float | None = None,
           render_fps: float = DEFAULT_RENDER_FPS, camera: Camera | Mapping | None = None,
           skeleton: Recording | None = None, skeleton_mode: str = "side",
           skeleton_trunk_length: float | None = None, skeleton_origin: Sequence[float] | None = None,
           gif_path: str | os.PathLike | None = None, mp4_path: str | os.PathLike | None = None,
           report_path: str | os.PathLike | None = None, frame_dir: str | os.PathLike | None = None,
           gui: bool = False, renderer: str = "auto", floor: bool = True, check_collisions: bool = True,
           progress: bool | None = None, overwrite: bool = False, keep_frames: bool = False,
           source_name: str | None = None) -> ReplayResult:
    """Play motor angles on the robot's URDF in PyBullet and report on them.

    :param source: a robot :class:`Recording` or ``(T, M)`` motor angles in degrees.
    :param motor_names: the ``M`` motors of an array (for a recording: ``None`` or a selection).
    :param robot: a :class:`RobotSpec` or a registered robot name.
    :param fps: the trajectory's frame rate (default: the recording's, else 30).
    :param render_fps: frames per second rendered into the GIF/MP4 (the report checks every
        trajectory frame whatever this is).
    :param camera: a :class:`Camera` or a mapping of its fields (default: front, slightly from above, 320x240).
    :param skeleton: a human skeleton recording to show with the robot (a mapped sequence: it is
        played over the same duration).
    :param skeleton_mode: ``side`` (a second panel beside the robot, same camera) or ``overlay``.
    :param skeleton_trunk_length: metres of robot trunk one skeleton trunk length becomes
        (default, like ``skeleton_origin``: :func:`skeleton_placement`).
    :param skeleton_origin: where the skeleton's root goes (default: from the robot's shoulders
        and spine at its zero pose).
    :param gif_path: where to write the animated GIF (``None``: no GIF).
    :param mp4_path: where to write an MP4, if an encoder (``imageio-ffmpeg``) is installed.
    :param report_path: where to write the JSON report.
    :param frame_dir: write every rendered frame there as ``frame_00000.png``.
    :param gui: show the replay in PyBullet's GUI, in real time (needs a display).
    :param renderer: ``auto`` (TinyRenderer on CPU, EGL with a GPU), ``tiny`` or ``egl``.
    :param floor: draw a floor under the robot's feet.
    :param check_collisions: report self-collisions (every trajectory frame).
    :param progress: show a tqdm bar (default: for long replays).
    :param overwrite: replace existing output files.
    :param keep_frames: return the rendered frames in the result.
    :param source_name: a name for the input in the report.
    """
    from rehabgp.sim.world import SimWorld

    spec = resolve_robot(robot)
    if spec.urdf_path is None:
        raise PluginError(f"robot {spec.name!r} has no URDF: it cannot be replayed")
    angles, names, fps, meta = trajectory(source, motor_names, fps)
    if angles.shape[0] == 0:
        raise DataError("the trajectory has no frames")
    if skeleton_mode not in SKELETON_MODES:
        raise DataError(f"skeleton_mode must be 'side' or 'overlay', got {skeleton_mode!r}")
    known = [m for m in names if m in spec.limits]
    ignored = [m for m in names if m not in spec.limits]
    if not known:
        raise DataError(f"none of the motors {names} belongs to robot {spec.name!r}")
    cols = [names.index(m) for m in known]
    angles = angles[:, cols]
    camera = Camera.from_config(camera)
    for path in (gif_path, mp4_path, report_path):     # refuse before the work, not after it
        if path is not None:
            check_output(path, overwrite)
    to_sim = sim_converter(spec)
    t0 = time.perf_counter()

    # the pose of the motors the trajectory leaves out: 0 degrees
    rest_motors = [m for m in list(spec.motor_names) + list(spec.extra_motors) if m not in known]
    rest = {k: float(v[0]) for k, v in to_sim(np.zeros((1, len(rest_motors))), rest_motors).items()} \
        if rest_motors else {}
    joints_traj = to_sim(angles, known)
    joint_names = list(joints_traj)
    joint_matrix = np.stack([np.asarray(joints_traj[j], dtype=np.float64) for j in joint_names], axis=1)

    floor_height = None
    world = SimWorld(spec.urdf_path, gui=gui, renderer=renderer, floor_height=None)
    try:
        missing = [j for j in joint_names + list(rest) if j not in world.joint_index]
        if missing:
            raise PluginError(f"robot {spec.name!r}: its URDF {spec.urdf_path} lacks joints {missing}")
        world.set_joints(rest)
        if skeleton is not None:
            world.set_joints({k: float(v[0]) for k, v in to_sim(np.zeros((1, len(known))), known).items()})
            origin, trunk = skeleton_placement(world, spec)
            origin = origin if skeleton_origin is None else np.asarray(skeleton_origin, dtype=np.float64)
            trunk = trunk if skeleton_trunk_length is None else float(skeleton_trunk_length)
        if camera.distance is None or camera.target is None:
            world.set_joints({k: float(v[0]) for k, v in to_sim(np.zeros((1, len(known))), known).items()})
            lows, highs = zip(*(world.pb.getAABB(world.body, i, physicsClientId=world.client)
                                for i in world.link_index.values()))
            camera = camera.framed(min(p[2] for p in lows), max(p[2] for p in highs))
        if floor:
            world.set_joints(dict(zip(joint_names, joint_matrix[0])))
            floor_height = world.add_floor()

        # -- every trajectory frame: self-collisions --------------------------------------------------------
        collisions = None
        if check_collisions:
            collisions = []
            bar = _progress(len(joint_matrix), progress, "collisions")
            for t, row in enumerate(joint_matrix):
                world.set_joints(dict(zip(joint_names, row)))
                found = world.self_collisions()
                if found:
                    collisions.append((t, found))
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
        report = motion_report(angles, known, spec, fps, collisions)

        # -- rendered frames -------------------------------------------------------------------------------------
        duration = (len(angles) - 1) / fps
        n_render = max(1, int(np.floor(duration * render_fps + 1e-9)) + 1)
        times = np.arange(n_render) / render_fps
        render_rows = sample_rows(joint_matrix, fps, times)
        track = None
        if skeleton is not None:
            from rehabgp.sim.overlay import SkeletonTrack
            from rehabgp.spaces.registry import space_of_recording

            # the sensor whose format read it: its joints, and its bones (SkeletonTrack's default)
            track = SkeletonTrack(skeleton, trunk_length=trunk, origin=origin, space=space_of_recording(skeleton))
        want_frames = gif_path is not None or mp4_path is not None or keep_frames or frame_dir is not None
        frames: list[np.ndarray] = []
        if want_frames or gui:
            bar = _progress(n_render, progress, "render")
            panel = None
            if track is not None and skeleton_mode == "side":
                from rehabgp.sim.overlay import blank_panel

                panel = blank_panel(camera, floor_height)
            wall0 = time.perf_counter()
            for k, row in enumerate(render_rows):
                world.set_joints(dict(zip(joint_names, row)))
                if gui:
                    delay = times[k] - (time.perf_counter() - wall0)
                    if delay > 0:
                        time.sleep(delay)
                if want_frames:
                    img = world.render(camera)
                    if track is not None:
                        from rehabgp.sim.overlay import draw_skeleton

                        u = times[k] / duration if duration > 0 else 0.0
                        pts = track.at(u)
                        if skeleton_mode == "overlay":
                            img = draw_skeleton(img, pts, track, camera, alpha=0.85)
                        else:
                            img = np.concatenate([img, draw_skeleton(panel, pts, track, camera)], axis=1)
                    frames.append(img)
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
    finally:
        world.close()

    result = ReplayResult(report=report)
    from rehabgp.sim.video import mp4_available, write_gif, write_mp4, write_png

    if frame_dir is not None:
        fd = Path(frame_dir)
        fd.mkdir(parents=True, exist_ok=True)
        for k, img in enumerate(frames):
            write_png(img, fd / f"frame_{k:05d}.png", overwrite=overwrite)
    if gif_path is not None:
        result.gif = write_gif(frames, gif_path, render_fps, overwrite=overwrite)
        from PIL import Image

        with Image.open(result.gif) as gif:  # the encoder merges identical consecutive frames (durations added)
            gif_frames = int(getattr(gif, "n_frames", 1))
    else:
        gif_frames = None
    mp4_note = None
    if mp4_path is not None:
        if mp4_available():
            result.mp4 = write_mp4(frames, mp4_path, render_fps, overwrite=overwrite)
        else:
            mp4_note = "no MP4 encoder installed (pip install imageio-ffmpeg)"
    elapsed = time.perf_counter() - t0
    h, w = (frames[0].shape[:2] if frames else (camera.height, camera.width))
    report.update({
        "input": source_name or meta.get("source"),
        "robot": spec.name,
        "robot_version": spec.version,
        "urdf": str(spec.urdf_path),
        "motor_names": known,
        "ignored_motors": ignored,
        "render": {"frames": len(frames), "fps": float(render_fps), "width": int(w), "height": int(h),
                   "renderer": world.renderer, "skeleton": None if track is None else skeleton_mode,
                   "seconds": round(elapsed, 3), "gif_frames": gif_frames,
                   "gif_merged_frames": None if gif_frames is None else len(frames) - gif_frames},
        "gif": None if result.gif is None else str(result.gif),
        "mp4": None if result.mp4 is None else str(result.mp4),
    })
    if mp4_note:
        report["mp4_skipped"] = mp4_note
    if report_path is not None:
        result.report_path = atomic_write_text(report_path, json_text(report, indent=1) + "\n", overwrite=overwrite)
    if keep_frames:
        result.frames = frames
    return result


def replay_to_gif(recording_or_angles: Recording | np.ndarray, motor_names: Sequence[str] | None,
                  robot: RobotSpec | str | None, path: str | os.PathLike, *, fps: float | None = None,
                  render_fps: float = DEFAULT_RENDER_FPS, camera: Camera | Mapping | None = None,
                  skeleton: Recording | None = None, skeleton_mode: str = "side", report_path=None,
                  mp4_path=None, check_collisions: bool = True, progress: bool | None = False,
                  overwrite: bool = True) -> dict:
    """Render a trajectory to an animated GIF at ``path`` and return the replay report.

    :param recording_or_angles: a robot :class:`Recording` or ``(T, M)`` motor angles (degrees).
    :param motor_names: the motors of an array (``None`` for a recording: all of its motors).
    :param robot: a :class:`RobotSpec` or registered name (``None``: ``poppy_humanoid``).
    :param path: the GIF to write (replaced if it exists, unless ``overwrite=False``).
    :param fps: the trajectory's frame rate (default: the recording's, else 30).
    :param render_fps: GIF frame rate.
    :param skeleton: the human skeleton to show beside (``skeleton_mode="side"``) or over the robot.
    :param report_path: also write the report as JSON there.
    :returns: the report (see :func:`rehabgp.sim.report.motion_report`) with ``gif`` set.
    """
    result = replay(recording_or_angles, motor_names, robot, fps=fps, render_fps=render_fps, camera=camera,
                    skeleton=skeleton, skeleton_mode=skeleton_mode, gif_path=path, mp4_path=mp4_path,
                    report_path=report_path, check_collisions=check_collisions, progress=progress,
                    overwrite=overwrite)
    return result.report
