"""``rehabgp-adapt``: fit a patient's own back constraint and write the adapted model.

    rehabgp-adapt model_path=model.pt patient=patient_RTK.txt exercise=RTK [adaptation=paper]

The patient's recordings of one exercise (a file, a directory of recordings or a list)
are encoded with the model's human space; the ideal latent trajectory ``X*`` of the
exercise comes from the therapist's correct demonstrations (GMM/GMR, paper section 3.2),
time-normalised to each patient sequence (``ideal.alignment: dtw`` to warp it). The
demonstrations are, unless ``demonstrations=`` names therapist recordings, regenerated from
the data source the model was trained on, as its file records it
(``metadata.config.data``: the embedded synthetic default is rebuilt from its seed; a
recorded dataset is re-read from its files), taking its therapist's correct training
sequences of ``exercise``.

The strategy (``adaptation``, default the paper's) fits the back constraint ``role``
(``patient``) of every body part; the therapist's constraint and every GP stay as they are.
The output is a model file like ``rehabgp-train``'s, with the patient role in it (use it
with ``rehabgp-predict role=patient``) and the adaptation recorded in its metadata
(``adaptations``: one entry per update). A role that exists in the input model is adapted
further (``reset=true`` restarts from the therapist's constraint), so adapting one exercise
after another keeps every update.
"""
from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, ListConfig

from rehabgp.cli.app import hydra_command, required, to_stderr
from rehabgp.paths import input_file, launch_dir, output_dir, output_path, resolve_input
from rehabgp.errors import ConfigError, DataError

__all__ = ["run", "main", "recording_paths", "therapist_demonstrations"]

log = logging.getLogger("rehabgp.adapt")

_RECORDING_SUFFIXES = (".txt", ".json")


def recording_paths(cfg: DictConfig, value: Any, what: str) -> list[Path]:
    """Files named by ``value``: one path, a directory (its ``.txt``/``.json`` recordings, sorted) or a list."""
    items = list(value) if isinstance(value, (list, tuple, ListConfig)) else [value]
    paths: list[Path] = []
    for item in items:
        p = resolve_input(cfg, str(item))
        if p.is_dir():
            found = sorted(f for f in p.iterdir() if f.is_file() and f.suffix.lower() in _RECORDING_SUFFIXES)
            if not found:
                raise DataError(f"{what}: directory {p} holds no recordings (.txt, .json)")
            paths += found
        elif p.is_file():
            paths.append(p)
        else:
            raise DataError(f"{what}: no such file or directory: {p}")
    return paths


def therapist_demonstrations(trained: Any, exercise: str) -> list[Any]:
    """The therapist's correct training sequences of ``exercise`` (human features), from the model's data source."""
    from rehabgp.data.datasets import select
    from rehabgp.workflow import build_source

    data_cfg = ((trained.metadata or {}).get("config") or {}).get("data")
    if not data_cfg:
        raise ConfigError("the model file does not record its data source; pass demonstrations=... (the therapist's "
                          "correct recordings of the exercise)")
    source = build_source(data_cfg)
    if exercise not in source.exercises:
        raise ConfigError(f"exercise {exercise!r} is not in the model's data source (it has {source.exercises})")
    role = trained.metadata.get("human_role") or trained.model.human_view
    seqs = select(source.sequences(), role=role, exercise=exercise, label="correct", split="train")
    if not seqs:
        raise DataError(f"the model's data source has no correct {role} training sequence of {exercise}")
    return [trained.human_space.encode(s.human) for s in seqs]


def _required(cfg: DictConfig, key: str) -> Any:
    return required(cfg, key, "rehabgp-adapt model_path=model.pt patient=patient.txt exercise=RTK")


def run(cfg: DictConfig) -> dict[str, Any]:
    """Adapt the model at ``cfg.model_path`` to ``cfg.patient`` for ``cfg.exercise``; write ``cfg.output``."""
    from rehabgp.io import check_output, check_suffix

    _required(cfg, "model_path")
    out = check_suffix(output_path(cfg, cfg.output), ".pt", "a model file")
    model_path = input_file(cfg, "model_path", "model file", "written by rehabgp-train")
    exercise = str(_required(cfg, "exercise"))
    from rehabgp.data.filenames import correct_only, of_exercise

    patient_paths = of_exercise(recording_paths(cfg, _required(cfg, "patient"), "patient"), exercise,
                                f"patient={cfg.patient}", to_stderr)
    role = str(cfg.role)
    overwrite = bool(cfg.overwrite)
    check_output(out, overwrite)

    from rehabgp.adaptation import align_ideal, build_strategy, fit_ideal
    from rehabgp.data.loaders import load_recording
    from rehabgp.tracking import tracked_run
    from rehabgp.workflow import configure_threads, container, load_trained

    configure_threads(cfg)
    strategy = build_strategy(cfg.adaptation)
    ideal_cfg = container(cfg.ideal)
    alignment = str(ideal_cfg["alignment"])
    trained = load_trained(model_path)
    if role == trained.model.human_view:
        raise ConfigError(f"role={role!r} is the therapist's back constraint; name the patient's (e.g. role=patient)")
    # every input is read before the run opens: bad input is said in one line, no failed run left behind
    patient = [trained.human_space.encode(load_recording(p)) for p in patient_paths]
    if cfg.demonstrations:
        option = f"demonstrations={cfg.demonstrations}"
        demo_paths = correct_only(of_exercise(recording_paths(cfg, cfg.demonstrations, "demonstrations"), exercise,
                                              option, to_stderr), option, to_stderr)
        demos = [trained.human_space.encode(load_recording(p)) for p in demo_paths]
    else:
        demos = therapist_demonstrations(trained, exercise)
    with tracked_run(cfg, run_name="adapt", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
        ideal = fit_ideal(trained.model, demos, exercise=exercise,
                          n_components=ideal_cfg["n_components"], candidates=ideal_cfg["candidates"],
                          seed=int(ideal_cfg["seed"]))
        targets = align_ideal(ideal, patient, trained.model, alignment=alignment, window=ideal_cfg["window"])
        adapted = strategy.adapt(trained.model, patient, targets, role=role, reset=bool(cfg.reset))
        report = strategy.report
        metadata = dict(trained.metadata)
        entry = {"role": role, "exercise": exercise, "strategy": strategy.config(), "alignment": alignment,
                 "patient": [os.fspath(p) for p in patient_paths], "demonstrations": len(demos),
                 "source_model": os.fspath(model_path), "report": report}
        metadata["adaptations"] = list(metadata.get("adaptations") or []) + [entry]
        adapted.save(out, overwrite=overwrite, metadata=metadata)
        metrics = {"sequences": float(len(patient)), "frames": float(report["frames"]),
                   "seconds": float(report["seconds"])}
        for part, e in report["parts"].items():
            metrics[f"{part}.discrepancy_before"] = float(e["discrepancy_before"])
            metrics[f"{part}.discrepancy_after"] = float(e["discrepancy_after"])
            metrics[f"{part}.adapted"] = float(bool(e["adapted"]))
        logger.metrics(metrics)
        logger.json(entry, "adaptation.json")
        logger.artifact(out)
    print(f"{role!r} back constraint adapted for {exercise} on {len(patient)} sequence(s), {report['frames']} frames, "
          f"strategy {strategy.name}, {report['seconds']:.1f} s")
    for part, e in report["parts"].items():
        state = "adapted" if e["adapted"] else "kept"
        print(f"  {part}: {state}; discrepancy to the ideal {e['discrepancy_before']:.2f} -> "
              f"{e['discrepancy_after']:.2f} (mean squared human-GP difference, in noise variances)")
    print(f"adapted model written to {out} (use it with rehabgp-predict role={role})")
    return {"model_path": os.fspath(out), "role": role, "exercise": exercise,
            **{k: v for k, v in metrics.items()}, "report": json.loads(json.dumps(report))}


main = hydra_command("adapt", run, prog="rehabgp-adapt")
