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

import json
import sys
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from rehabgp.cli.app import hydra_command, output_dir, resolve_input
from rehabgp.errors import ConfigError, DataError

__all__ = ["run", "main", "robot_from_config"]


def robot_from_config(cfg: DictConfig, launch_relative=None):
    """The robot spec of ``cfg.robot`` (``name`` plus the factory's own options, e.g. ``urdf``, ``head``)."""
    from rehabgp.robots import load_robot

    rcfg = cfg.get("robot")
    if rcfg is None:
        return load_robot("poppy_humanoid")
    if isinstance(rcfg, str):
        return load_robot(rcfg)
    opts = OmegaConf.to_container(rcfg, resolve=True)
    name = opts.pop("name", None)
    if not name:
        raise ConfigError("robot.name is missing")
    if opts.get("urdf") and launch_relative is not None:
        opts["urdf"] = str(launch_relative(opts["urdf"]))
    opts = {k: v for k, v in opts.items() if v is not None or k == "urdf"}
    if opts.get("urdf") is None:
        opts.pop("urdf", None)
    return load_robot(str(name), **opts)


def run(cfg: DictConfig) -> dict:
    from rehabgp.sim.inputs import load_input, to_robot_recording
    from rehabgp.sim.replay import replay
    from rehabgp.sim.report import summary_metrics
    from rehabgp.tracking.mlflow_run import tracked_run

    if cfg.get("input") in (None, "", "???"):
        raise ConfigError("input=PATH is required (a Move JSON, a Poppy mov/exo, a .npz/.csv trajectory or "
                          "a skeleton recording)")
    spec = robot_from_config(cfg, lambda p: resolve_input(cfg, p))
    src = resolve_input(cfg, cfg.input)
    recording = load_input(src, exo_fps=float(cfg.get("exo_fps", 30.0)))
    robot_rec, skeleton = to_robot_recording(recording, spec)
    if cfg.get("skeleton"):
        skel_path = resolve_input(cfg, cfg.skeleton)
        skeleton = load_input(skel_path)
        if skeleton.kind != "skeleton":
            raise DataError("skeleton= must be a skeleton recording", skel_path)
    if cfg.get("motors"):
        robot_rec = robot_rec.select(list(cfg.motors))
    out = Path(str(cfg.get("output_dir") or output_dir(cfg)))
    out.mkdir(parents=True, exist_ok=True)
    name = str(cfg.get("name") or src.stem)
    overwrite = bool(cfg.get("overwrite", False))
    camera = dict(OmegaConf.to_container(cfg.get("camera") or {}, resolve=True))
    camera["width"], camera["height"] = int(cfg.get("width", 320)), int(cfg.get("height", 240))
    with tracked_run(cfg, run_name=f"replay {name}", base_dir=str(cfg.paths.launch_dir), output_dir=out) as log:
        result = replay(
            robot_rec, None, spec,
            render_fps=float(cfg.get("fps", 20)),
            camera=camera,
            skeleton=skeleton,
            skeleton_mode=str(cfg.get("skeleton_mode", "side")),
            gif_path=out / f"{name}.gif" if cfg.get("gif", True) else None,
            mp4_path=out / f"{name}.mp4" if cfg.get("mp4", True) else None,
            report_path=out / f"{name}_report.json",
            frame_dir=out / f"{name}_frames" if cfg.get("frames", False) else None,
            gui=bool(cfg.get("gui", False)),
            renderer=str(cfg.get("renderer", "auto")),
            check_collisions=bool(cfg.get("collisions", True)),
            progress=cfg.get("progress"),
            overwrite=overwrite,
            source_name=str(src),
        )
        report = result.report
        log.metrics(summary_metrics(report))
        log.tags({"robot": spec.name, "input": str(src)})
        for path in (result.gif, result.mp4, result.report_path):
            if path is not None:
                log.artifact(path)
    ms = report.get("max_speed") or {}
    print(f"{report['frames']} frames, {report['duration_s']:.1f} s; {report['limit_violation_count']} limit "
          f"violation(s) on {report['motors_out_of_limits'] or 'no motor'}; {report['self_collision_count']} "
          f"self-collision(s); max speed {ms.get('max_deg_s', 0):.0f} deg/s ({ms.get('motor')}); "
          f"wrote {result.gif or ''} {result.mp4 or ''} {result.report_path}".rstrip(), file=sys.stderr)
    return summary_metrics(report)


main = hydra_command("replay", run, prog="rehabgp-replay")
