"""``rehabgp-predict``: map a human recording to robot angles and write a pypot Move JSON.

Streaming (``stream=true``, ``input=-`` or ``follow=true``): read one Kinect frame per line from a
file, standard input (``input=-``) or a file that is still being written (``follow=true``: tail it
until it has not grown for ``idle_timeout`` seconds) and emit one JSON line per frame,
``{"t": seconds, "angles": {motor: degrees}}``, to standard output or to ``output`` (JSON lines),
flushed frame by frame. The body scale is fixed by ``scale`` or calibrated on the first
``calibration_frames`` frames (see :class:`rehabgp.models.fastpredict.StreamingPredictor`).
A stream is not recorded in MLflow (standard output carries the angles); its frame count and
latency percentiles go to standard error at the end.
"""
from __future__ import annotations

import logging
from typing import Any

import numpy as np
from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command, launch_dir, output_dir, resolve_input
from rehabgp.errors import ConfigError
from rehabgp.io import check_output
from rehabgp.tracking import tracked_run
from rehabgp.workflow import configure_threads, load_trained

__all__ = ["run", "main"]

log = logging.getLogger("rehabgp.predict")


def _required(cfg: DictConfig, key: str) -> str:
    value = cfg.get(key)
    if value in (None, "", "???"):
        raise ConfigError(f"{key}=... is required (e.g. rehabgp-predict model_path=model.pt input=rec.txt "
                          "output=move.json)")
    return str(value)


def _lines(handle: Any, follow: bool, idle_timeout: float, poll: float = 0.01) -> Any:
    """The lines of an open text file; with ``follow``, wait for more until ``idle_timeout`` s without growth."""
    import time

    pending = ""
    idle_since = time.monotonic()
    while True:
        chunk = handle.readline()
        if chunk:
            idle_since = time.monotonic()
            pending += chunk
            if pending.endswith("\n"):
                yield pending
                pending = ""
            continue
        if not follow or time.monotonic() - idle_since >= idle_timeout:
            break
        time.sleep(poll)
    if pending.strip():
        yield pending


def run_stream(cfg: DictConfig) -> dict[str, Any]:
    """Frame-by-frame prediction of a Kinect line stream; one JSON line per frame."""
    import json
    import sys
    import time

    from rehabgp.data.kinect import KINECT_FPS, parse_kinect_frame
    from rehabgp.models.fastpredict import StreamingPredictor

    if not configure_threads(cfg):  # one frame is a few small products: BLAS threads only add latency
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    model_path = resolve_input(cfg, _required(cfg, "model_path"))
    source = _required(cfg, "input")
    follow = bool(cfg.get("follow", False))
    idle_timeout = float(cfg.get("idle_timeout", 2.0) or 0.0)
    trained = load_trained(model_path)
    role = cfg.get("role") or trained.model.human_view
    if role not in trained.model.roles:
        raise ConfigError(f"role {role!r} is not in the model at {model_path} (it has {trained.model.roles}); "
                          "adapt the model with rehabgp-adapt first")
    predictor = StreamingPredictor(trained, role=role, scale=cfg.get("scale"),
                                   calibration_frames=int(cfg.get("calibration_frames", 30) or 1),
                                   clip_to_limits=bool(cfg.get("clip_to_limits", True)))
    fps = float(cfg.get("fps") or KINECT_FPS)
    out_name = cfg.get("output")
    overwrite = bool(cfg.get("overwrite", False))
    if source == "-":
        handle, name = sys.stdin, "<stdin>"
    else:
        path = resolve_input(cfg, source)
        if not path.is_file():
            raise ConfigError(f"{path}: no such input file")
        handle, name = open(path, encoding="utf-8"), str(path)
    sink = sys.stdout
    out = None
    if out_name not in (None, "", "???", "-"):
        out = resolve_input(cfg, str(out_name))
        check_output(out, overwrite)
        sink = open(out, "w", encoding="utf-8")
    frames = 0
    latencies = []
    try:
        for lineno, line in enumerate(_lines(handle, follow, idle_timeout), start=1):
            if not line.strip():
                continue
            start = time.perf_counter()
            positions = parse_kinect_frame(line, name, lineno)
            angles = predictor.predict_frame(positions)
            latencies.append(time.perf_counter() - start)
            sink.write(json.dumps({"t": round(frames / fps, 6), "angles": predictor.angles_dict(angles)}) + "\n")
            sink.flush()
            frames += 1
    finally:
        if handle is not sys.stdin:
            handle.close()
        if sink is not sys.stdout:
            sink.close()
    lat = np.asarray(latencies) * 1e3 if latencies else np.zeros(1)
    metrics = {"frames": float(frames), "latency_p50_ms": float(np.percentile(lat, 50)),
               "latency_p99_ms": float(np.percentile(lat, 99))}
    print(f"{frames} frames streamed" + (f" to {out}" if out else "") +
          f" (per frame p50 {metrics['latency_p50_ms']:.3f} ms, p99 {metrics['latency_p99_ms']:.3f} ms)",
          file=sys.stderr)
    return {"output": str(out) if out else "-", **metrics}


def run(cfg: DictConfig) -> dict[str, Any]:
    """Map ``cfg.input`` through the model at ``cfg.model_path`` and write ``cfg.output``."""
    if cfg.get("stream") or cfg.get("follow") or str(cfg.get("input")) == "-":
        return run_stream(cfg)
    from rehabgp.data.loaders import load_recording
    from rehabgp.data.move import save_move

    configure_threads(cfg)
    model_path = resolve_input(cfg, _required(cfg, "model_path"))
    input_path = resolve_input(cfg, _required(cfg, "input"))
    out = resolve_input(cfg, _required(cfg, "output"))
    overwrite = bool(cfg.get("overwrite", False))
    check_output(out, overwrite)
    trained = load_trained(model_path)
    role = cfg.get("role") or trained.model.human_view
    if role not in trained.model.roles:
        raise ConfigError(f"role {role!r} is not in the model at {model_path} (it has {trained.model.roles}); "
                          "adapt the model with rehabgp-adapt first")
    with tracked_run(cfg, run_name="predict", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
        recording = load_recording(input_path)
        mean, var = trained.map_recording(recording, role=role)
        spec = trained.robot_space.spec
        low, high = spec.limit_arrays(trained.robot_space.motors)
        clipped = int(((mean < low) | (mean > high)).sum())
        if clipped and cfg.get("clip_to_limits", True):
            log.warning("%d predicted angles beyond the robot's limits were clipped", clipped)
            mean = np.clip(mean, low, high)
        fps = float(cfg.get("fps") or recording.fps)
        save_move(mean, trained.robot_space.motors, out, fps=fps, overwrite=overwrite)
        metrics = {"frames": float(mean.shape[0]), "clipped_angles": float(clipped),
                   "mean_predictive_std_deg": float(np.sqrt(var).mean())}
        logger.metrics(metrics)
        logger.artifact(out)
    print(f"{mean.shape[0]} frames of {len(trained.robot_space.motors)} motors written to {out}")
    return {"output": str(out), **metrics}


main = hydra_command("predict", run, prog="rehabgp-predict")
