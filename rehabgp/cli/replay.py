"""``rehabgp-replay``: play a robot trajectory in PyBullet; write a GIF (and MP4) and a JSON report.

    rehabgp-replay input=poppyMovements/exo/cacheTeteKine.json output_dir=out/
    rehabgp-replay input=G3-Kinect-CTK-P1T1-Unknown-C-0.txt          # retargeted, human beside
    rehabgp-replay input=predicted.npz skeleton=subject.txt skeleton_mode=overlay
    rehabgp-replay input=move.json robot=<other robot> gui=true

The input is a pypot Move JSON, a KERAAL ``mov``/``exo`` program, a predicted trajectory
(``.npz``/``.csv``, see :mod:`rehabgp.sim.inputs`) or a skeleton recording, which is
retargeted to the robot first and shown beside it. Outputs go to ``output_dir``:
``<name>.gif``, ``<name>.mp4`` (where an encoder is installed) and ``<name>_report.json``
(frames, duration, per-motor min/max, every joint-limit violation, self-collisions,
maximum speeds against the rated speeds); the run is logged to MLflow.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from rehabgp.cli.app import hydra_command
from rehabgp.paths import input_file, launch_dir, resolve_input
from rehabgp.errors import ConfigError, DataError

__all__ = ["run", "main", "robot_from_config"]


def robot_from_config(cfg: DictConfig, launch_relative=None):
    """The robot spec of ``cfg.robot`` (``name`` plus the factory's own options, e.g. ``urdf``, ``head``)."""
    from rehabgp.robots import resolve_robot

    if cfg.get("robot") is None:
        raise ConfigError("robot= is missing: a robot config (conf/robot/) or a registered robot name")
    return resolve_robot(cfg.robot, resolve_path=launch_relative)


def run(cfg: DictConfig) -> dict:
    from rehabgp.sim.inputs import load_input, to_robot_recording
    from rehabgp.sim.replay import SKELETON_MODES
    from rehabgp.io import check_output

    src = input_file(cfg, "input", "file",
                     "a Move JSON, a Poppy mov/exo, a .npz/.csv trajectory or a skeleton recording")
    out = Path(str(cfg.output_dir))
    if out.exists() and not out.is_dir():
        raise DataError("output_dir= names a file; expected a directory", out)
    if str(cfg.skeleton_mode) not in SKELETON_MODES:
        raise ConfigError(f"skeleton_mode={cfg.skeleton_mode}: expected one of {', '.join(SKELETON_MODES)}")
    name = str(cfg.name or src.stem)
    overwrite = bool(cfg.overwrite)
    outputs = [out / f"{name}_report.json"] + [out / f"{name}.{ext}" for ext in ("gif", "mp4") if cfg[ext]]
    for path in outputs:
        check_output(path, overwrite)
    spec = robot_from_config(cfg, lambda p: resolve_input(cfg, p))
    recording = load_input(src, exo_fps=float(cfg.exo_fps))
    robot_rec, skeleton = to_robot_recording(recording, spec)
    if cfg.skeleton:
        skel_path = input_file(cfg, "skeleton", "skeleton recording",
                               "Kinect or Vicon .txt, BlazePose or OpenPose .json")
        skeleton = load_input(skel_path)
        if skeleton.kind != "skeleton":
            raise DataError("skeleton= must be a skeleton recording", skel_path)
    if cfg.motors:
        robot_rec = robot_rec.select(list(cfg.motors))
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    try:
        return _replay(cfg, out, name, src, spec, robot_rec, skeleton, overwrite)
    except BaseException:
        if created and out.is_dir() and not any(out.iterdir()):  # a failed replay leaves no empty folder
            out.rmdir()
        raise


def _replay(cfg: DictConfig, out: Path, name: str, src: Path, spec: Any, robot_rec: Any, skeleton: Any,
            overwrite: bool) -> dict:
    """The replay into ``out`` (made), tracked as an MLflow run; its summary metrics."""
    from rehabgp.sim.replay import replay
    from rehabgp.sim.report import summary_line, summary_metrics
    from rehabgp.tracking.mlflow_run import tracked_run

    camera = dict(OmegaConf.to_container(cfg.camera, resolve=True))
    camera["width"], camera["height"] = int(cfg.width), int(cfg.height)
    with tracked_run(cfg, run_name=f"replay {name}", base_dir=launch_dir(cfg), output_dir=out) as log:
        result = replay(
            robot_rec, None, spec,
            render_fps=float(cfg.fps),
            camera=camera,
            skeleton=skeleton,
            skeleton_mode=str(cfg.skeleton_mode),
            gif_path=out / f"{name}.gif" if cfg.gif else None,
            mp4_path=out / f"{name}.mp4" if cfg.mp4 else None,
            report_path=out / f"{name}_report.json",
            frame_dir=out / f"{name}_frames" if cfg.frames else None,
            gui=bool(cfg.gui),
            renderer=str(cfg.renderer),
            check_collisions=bool(cfg.collisions),
            progress=cfg.progress,
            overwrite=overwrite,
            source_name=str(src),
        )
        report = result.report
        log.metrics(summary_metrics(report))
        log.tags({"robot": spec.name, "input": str(src)})
        for path in (result.gif, result.mp4, result.report_path):
            if path is not None:
                log.artifact(path)
    written = " ".join(str(p) for p in (result.gif, result.mp4, result.report_path) if p is not None)
    print(f"{summary_line(report)}; wrote {written}", file=sys.stderr)
    return summary_metrics(report)


main = hydra_command("replay", run, prog="rehabgp-replay")
