"""``rehabgp-predict``: map a human recording to robot angles and write a pypot Move JSON.

Streaming (``stream=true``, ``input=-`` or ``follow=true``): read one frame per line, in the model's
sensor's line format (Kinect or Vicon text), from a file, standard input (``input=-``) or a file that
is still being written (``follow=true``: tail it until it has not grown for ``idle_timeout``
seconds) and emit one JSON line per frame,
``{"t": seconds, "angles": {motor: degrees}}``, to standard output or to ``output`` (JSON lines),
flushed frame by frame. The body scale is fixed by ``scale`` or calibrated on the first
``calibration_frames`` frames (see :class:`rehabgp.models.fastpredict.StreamingPredictor`).
A stream is not recorded in MLflow (standard output carries the angles); its frame count and
latency percentiles go to standard error at the end.

Before any angle is written, the robot's joint limits and speed limits are enforced
(:mod:`rehabgp.robots.safety`: ``max_speed`` deg/s, default the robot's rated speeds; a
zero-phase slew-rate limiter for a file, its causal forward pass for a stream); what was
changed is one line on standard error and ``safety.*`` metrics; ``safety=strict`` refuses
instead. A recording unlike the model's training data (:mod:`rehabgp.evaluation.coverage`)
gets a one-line warning naming what the model was trained on.
"""
from __future__ import annotations

from typing import Any

from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command, required
from rehabgp.paths import input_file, launch_dir, output_dir, resolve_input
from rehabgp.errors import ConfigError, DataError, RehabgpError

__all__ = ["run", "main"]


def _max_speed(cfg: DictConfig) -> Any:
    from rehabgp.workflow import container

    return container(cfg.max_speed)


def _role(cfg: DictConfig, trained: Any, model_path: Any) -> str:
    """The back constraint to read the human with (``role=``, else the model's therapist), refused unless the
    model has it."""
    role = cfg.role or trained.model.human_view
    if role not in trained.model.roles:
        raise ConfigError(f"role {role!r} is not in the model at {model_path} (it has {trained.model.roles}); "
                          "adapt the model with rehabgp-adapt first")
    return str(role)


def familiarity_warning(trained: Any, features: Any, source: str) -> str | None:
    """One line when a recording's features lie outside the model's training data, else ``None``."""
    from rehabgp.evaluation.coverage import FeatureDensity

    meta = trained.metadata or {}
    if "human_density" not in meta:
        return None
    fam = FeatureDensity.from_dict(meta["human_density"]).assess(features)
    if not fam.unfamiliar:
        return None
    known = meta.get("trained_on") or {}
    src = known.get("source", {})
    what = "the embedded synthetic default" if known.get("embedded_default") else (
        src.get("root") or src.get("manifest") or src.get("class") or "unknown data")
    return (f"{source}: {fam.outside} of {fam.frames} frames ({100 * fam.fraction:.0f}%) lie outside the model's "
            f"training data ({what}: {', '.join(known.get('exercises') or [])}, subjects "
            f"{', '.join(known.get('subjects') or []) or '?'}); the angles may be wrong: train on such recordings "
            "(data=keraal data.root=DIR or data=manifest data.manifest=FILE)")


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
    """Frame-by-frame prediction of a line stream in the model's sensor's format; one JSON line per frame."""
    import json
    import os
    import sys
    import time

    import numpy as np

    from rehabgp.data.loaders import line_format
    from rehabgp.io import check_output
    from rehabgp.models.fastpredict import StreamingPredictor
    from rehabgp.robots.safety import StreamGuard, check_mode
    from rehabgp.workflow import configure_threads, load_trained

    configure_threads(cfg)
    if not cfg.get("threads"):  # one frame is a few small products: BLAS threads only add latency
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    overwrite = bool(cfg.overwrite)
    out = None if cfg.output in (None, "", "-") else resolve_input(cfg, str(cfg.output))
    if out is not None:
        check_output(out, overwrite)
    model_path = input_file(cfg, "model_path", "model file", "written by rehabgp-train")
    source = _required(cfg, "input")
    path = None if source == "-" else input_file(cfg, "input", "recording", "a text recording, one frame per line")
    mode = check_mode(str(cfg.safety))
    follow = bool(cfg.follow)
    idle_timeout = float(cfg.idle_timeout or 0.0)
    trained = load_trained(model_path)
    role = _role(cfg, trained, model_path)
    predictor = StreamingPredictor(trained, role=role, scale=cfg.scale, calibration_frames=int(cfg.calibration_frames or 1),
                                   clip_to_limits=False)
    fmt = line_format(trained.human_space)
    fps = float(cfg.fps or fmt.fps or 30.0)
    guard = StreamGuard(trained.robot_space.spec, trained.robot_space.motors, fps, _max_speed(cfg), mode)
    handle, name = (sys.stdin, "<stdin>") if path is None else (open(path, encoding="utf-8"), str(path))
    sink = sys.stdout
    if out is not None:
        check_output(out, overwrite)  # again: it may have appeared while the model loaded
        sink = open(out, "w", encoding="utf-8")
    frames = 0
    latencies = []
    try:
        for lineno, line in enumerate(_lines(handle, follow, idle_timeout), start=1):
            if not line.strip():
                continue
            start = time.perf_counter()
            positions = fmt.parse_line(line, name, lineno)
            angles = guard(predictor.predict_frame(positions))
            latencies.append(time.perf_counter() - start)
            sink.write(json.dumps({"t": round(frames / fps, 6), "angles": predictor.angles_dict(angles)}) + "\n")
            sink.flush()
            frames += 1
        if frames == 0:
            raise DataError(f"no frame to stream: expected {fmt.describe}, one frame a line", name)
    except BrokenPipeError:  # the reader stopped (`| head`): the stream ends there, as a Unix filter's does
        if sink is sys.stdout:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit's flush
        else:
            raise
    except RehabgpError as exc:
        if sink is not sys.stdout:
            sink.close()
            if frames == 0:  # nothing was streamed: no empty file left to block a rerun
                out.unlink(missing_ok=True)
            else:  # the frames before it were sent on: the file is their record, kept and said
                raise type(exc)(f"{exc} (the {frames} frame(s) streamed before it are in {out})") from None
        raise
    finally:
        if handle is not sys.stdin:
            handle.close()
        if sink is not sys.stdout:
            sink.close()
    lat = np.asarray(latencies) * 1e3 if latencies else np.zeros(1)
    metrics = {"frames": float(frames), "latency_p50_ms": float(np.percentile(lat, 50)),
               "latency_p99_ms": float(np.percentile(lat, 99)), **guard.report.metrics()}
    print(guard.report.line(), file=sys.stderr)
    print(f"{frames} frames streamed" + (f" to {out}" if out else "") +
          f" (per frame p50 {metrics['latency_p50_ms']:.3f} ms, p99 {metrics['latency_p99_ms']:.3f} ms)",
          file=sys.stderr)
    return {"output": str(out) if out else "-", **metrics}


def _required(cfg: DictConfig, key: str) -> Any:
    return str(required(cfg, key, "rehabgp-predict model_path=model.pt input=rec.txt output=move.json"))


def run(cfg: DictConfig) -> dict[str, Any]:
    """Map ``cfg.input`` through the model at ``cfg.model_path`` and write ``cfg.output``."""
    if cfg.stream or cfg.follow or str(cfg.get("input")) == "-":  # input may be missing: refused below
        if cfg.refine:
            from rehabgp.errors import ConfigError

            raise ConfigError("refine=true refines a whole recording's latent points (batch); a stream is mapped "
                              "frame by frame through the back constraint: drop refine or stream")
        return run_stream(cfg)
    import sys

    from rehabgp.io import check_output, check_suffix
    from rehabgp.robots.safety import check_mode, make_safe

    out = check_suffix(resolve_input(cfg, _required(cfg, "output")), ".json", "a pypot Move JSON")
    overwrite = bool(cfg.overwrite)
    check_output(out, overwrite)
    model_path = input_file(cfg, "model_path", "model file", "written by rehabgp-train")
    input_path = input_file(cfg, "input", "recording", "Kinect or Vicon .txt, BlazePose or OpenPose .json")
    mode = check_mode(str(cfg.safety))

    import numpy as np  # the heavy imports once the inputs are known to be there

    from rehabgp.data.loaders import load_recording
    from rehabgp.data.move import save_move
    from rehabgp.tracking import tracked_run
    from rehabgp.workflow import configure_threads, load_trained

    configure_threads(cfg)
    trained = load_trained(model_path)
    role = _role(cfg, trained, model_path)
    recording = load_recording(input_path)
    features = trained.human_space.encode(recording)
    warning = familiarity_warning(trained, features, str(input_path))
    if warning:  # on standard error beside the safety line (Hydra's log goes to standard output)
        print(f"warning: {warning}", file=sys.stderr)
    mean, var = trained.model.map_to_robot(features, role, refine=bool(cfg.refine) or None)
    fps = float(cfg.fps or recording.fps)
    spec = trained.robot_space.spec
    mean, report = make_safe(mean, trained.robot_space.motors, spec, fps, _max_speed(cfg), mode)
    print(report.line(), file=sys.stderr)
    with tracked_run(cfg, run_name="predict", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
        save_move(mean, trained.robot_space.motors, out, fps=fps, overwrite=overwrite)
        metrics = {"frames": float(mean.shape[0]), "clipped_angles": float(sum(report.limit_angles.values())),
                   "mean_predictive_std_deg": float(np.sqrt(var).mean()), "unfamiliar": float(bool(warning)),
                   **report.metrics()}
        logger.metrics(metrics)
        logger.json(report.as_dict(), "safety.json")
        logger.artifact(out)
    print(f"{mean.shape[0]} frames of {len(trained.robot_space.motors)} motors written to {out}")
    return {"output": str(out), **metrics}


main = hydra_command("predict", run, prog="rehabgp-predict")
