"""``rehabgp-imitate exercise=... output=...``: the ideal robot motion of an exercise as a pypot Move JSON.

With ``demos=PATH`` (a recording, a folder of recordings or a glob; human recordings only, in any
format :func:`rehabgp.data.loaders.load_recording` reads) the motion is learned from those new
demonstrations through the trained model, and the run directory gets its figures (each part's
latent space with the demonstrations and the GMR path, the robot motion with its 2-sigma band).
"""
from __future__ import annotations

from typing import Any

from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command, to_stderr
from rehabgp.paths import input_file, launch_dir, output_dir, resolve_input
from rehabgp.errors import ConfigError

__all__ = ["run", "main"]


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train (or load ``model_path``), learn the GMM/GMR ideal motion of ``exercise`` (from ``demos`` if
    given, else from the training data's demonstrations), write it."""
    import sys

    import numpy as np
    from rehabgp.workflow import imitation_settings

    from rehabgp.data.datasets import select
    from rehabgp.data.move import save_move
    from rehabgp.io import check_output, check_suffix
    from rehabgp.motion import ideal_robot_motion
    from rehabgp.robots.safety import check_mode, make_safe
    from rehabgp.tracking import tracked_run
    from rehabgp.workflow import build_source, configure_threads, container, load_trained, train, training_source

    exercise = cfg.exercise
    if not exercise:
        raise ConfigError("exercise=... is required (e.g. rehabgp-imitate exercise=CTK output=ideal.json)")
    out = check_suffix(resolve_input(cfg, cfg.output or f"ideal_{exercise}.json"), ".json", "a pypot Move JSON")
    overwrite = bool(cfg.overwrite)
    check_output(out, overwrite)
    rate = cfg.rate
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0 < rate < float("inf"):
        raise ConfigError(f"rate (Hz of the written motion) must be a positive number, got {rate!r}")
    mode = check_mode(str(cfg.safety))
    recordings = _demonstrations(resolve_input(cfg, cfg.demos), exercise) if cfg.demos else None
    model_path = None
    if cfg.model_path:
        model_path = input_file(cfg, "model_path", "model file", "written by rehabgp-train")
    else:
        print("no model_path=: training a model on the configured data first (minutes; rehabgp-train writes one "
              "to reuse)", file=sys.stderr)
    configure_threads(cfg)
    # the inputs are read and checked before the run opens: bad input is said in one line, no failed run left
    trained = source = None
    if model_path is None:
        source = training_source(cfg)
    else:
        trained = load_trained(model_path)
        known = (trained.metadata.get("trained_on") or {}).get("exercises") or []
        if recordings is not None and known and exercise not in known:
            print(f"warning: {cfg.model_path} was not trained on {exercise} (it knows {', '.join(known)}): its "
                  "latent spaces may not hold this movement", file=sys.stderr)
        if recordings is None:  # the demonstrations are the training data's
            data_cfg = trained.metadata.get("config", {}).get("data")
            if not data_cfg:
                raise ConfigError(f"{cfg.model_path}: the model file does not say which data it was trained on")
            source = build_source(data_cfg)
    if recordings is None and exercise not in source.exercises:
        raise ConfigError(f"exercise {exercise!r} is not in the data (it has {source.exercises})")
    with tracked_run(cfg, run_name="imitate", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
        if trained is None:
            trained, _, source = train(cfg, source=source)
        if recordings is not None:
            demos = [trained.human_space.encode(r) for r in recordings]
            seconds = float(np.median([(r.n_frames - 1) / r.fps for r in recordings]))
        else:
            demos = [trained.human_space.encode(s.human) for s in
                     select(source.sequences(), role=trained.model.human_view, exercise=exercise, label="correct",
                            split="train")]
            if not demos:
                raise ConfigError(f"no correct {trained.model.human_view} demonstrations of {exercise} to learn from")
            fps = source.sequences()[0].human.fps
            seconds = float(np.median([(len(d) - 1) / fps for d in demos]))
        rate = float(cfg.rate)
        st = imitation_settings(cfg)
        ideal = ideal_robot_motion(trained.model, demos, n_out=int(round(seconds * rate)) + 1, exercise=exercise,
                                   n_components=st["n_components"], init=st["init"], alignment=st["alignment"],
                                   candidates=st["candidates"], seed=int(st["seed"]),
                                   latent_uncertainty=st["latent_uncertainty"])
        spec = trained.robot_space.spec
        angles, safety = make_safe(ideal.robot_mean, trained.robot_space.motors, spec, rate,
                                   container(cfg.max_speed), mode)
        print(safety.line(), file=sys.stderr)
        save_move(angles, trained.robot_space.motors, out, fps=rate, overwrite=overwrite)
        logger.artifact(out)
        if recordings is not None:
            _figures(trained, ideal, demos, output_dir(cfg), logger)
        metrics = {"frames": float(len(angles)), "seconds": seconds, "demonstrations": float(len(demos)),
                   "mean_std_deg": float(np.sqrt(ideal.robot_var).mean()), **safety.metrics()}
        logger.metrics(metrics)
    print(f"ideal {exercise} motion from {len(demos)} demonstration{'s' * (len(demos) != 1)}: {len(angles)} frames "
          f"at {rate:g} Hz written to {out}")
    return {"output": str(out), **metrics}


def _demonstrations(spec: Any, exercise: str) -> list:
    """The recordings ``demos=`` names, less those whose KERAAL-style file name says another exercise or an
    error (:func:`rehabgp.data.filenames.correct_only`).

    A folder of a KERAAL download holds every exercise's recordings: they are left out, and said so;
    a name that says no exercise is kept. Refused when every recording named is of another exercise.
    """
    from rehabgp.data.filenames import correct_only, of_exercise
    from rehabgp.data.loaders import load_recordings, recording_paths

    option = f"demos={spec}"
    paths = correct_only(of_exercise(recording_paths(spec), exercise, option, to_stderr), option, to_stderr)
    return [rec for p in paths for rec in load_recordings(p)]


def _figures(trained: Any, ideal: Any, demos: list, out_dir: Any, logger: Any) -> None:
    """The imitation's figures, beside each demonstration mapped frame by frame (time-normalised, dashed)."""
    from rehabgp.evaluation import resample_to
    from rehabgp.plots import imitation_figures

    n = ideal.robot_mean.shape[0]
    others = {f"demo {k + 1} frame-wise": resample_to(trained.model.map_to_robot(d)[0], n)
              for k, d in enumerate(demos[:3])}
    for path in imitation_figures(trained.model, trained.robot_space.motors, ideal, out_dir, others=others):
        logger.artifact(path, "figures")


main = hydra_command("imitate", run, prog="rehabgp-imitate")
