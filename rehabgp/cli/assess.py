"""``rehabgp-assess``: judge repetitions of an exercise against what the model learned from the therapist.

    rehabgp-assess model_path=model.pt exercise=CTK input=rec.txt output=rec.json [role=patient]
    rehabgp-assess model_path=model.pt exercise=CTK input=recordings/ output=assessed/

``input`` is a recording (any format :func:`~rehabgp.data.loaders.load_recording` reads), a
directory of them or a glob. One input: ``output`` is its JSON report, with the Anvil annotation
(``.anvil``) and the figure (``.png``) beside it under the same stem. Several: ``output`` is a
folder of ``<stem>.json``, ``<stem>.anvil`` and ``<stem>.png`` per recording, ``summary.csv`` and
``report.html``. Every recording is read and assessed before anything is written, and the
outputs are moved into place at the end, so a bad input leaves nothing behind.

The assessor (``assessment``, default ``ideal_pose``) is calibrated on the therapist's correct
demonstrations of the exercise: ``demonstrations=`` (recordings) or else the training data the
model file records (the embedded synthetic default is regenerated from its seed), whose
labelled incorrect sequences give the error kinds it can recognise.
"""
from __future__ import annotations

import glob
import logging
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command, launch_dir, output_dir, required, resolve_input, to_stderr
from rehabgp.errors import ConfigError, DataError, OutputExistsError
from rehabgp.io import check_parent, json_text

__all__ = ["run", "main", "input_paths"]

log = logging.getLogger("rehabgp.assess")



def _within(path: Path, folder: Path) -> bool:
    """Whether ``path`` is ``folder`` or lies under it (links resolved)."""
    return Path(path).resolve().is_relative_to(Path(folder).resolve())


def _previous_report(path: Path) -> bool:
    """Whether ``path`` is a report an earlier run wrote (``<stem>.json`` beside its ``<stem>.anvil``, in a folder
    holding ``summary.csv`` and ``report.html``): not a recording to assess."""
    folder = path.parent
    return (path.suffix.lower() == ".json" and path.with_suffix(".anvil").is_file()
            and (folder / "summary.csv").is_file() and (folder / "report.html").is_file())


def input_paths(cfg: DictConfig, value: str) -> tuple[list[Path], bool]:
    """The recordings ``input`` names and whether it names several (a directory or a glob; a file whose name
    holds ``[``, ``*`` or ``?`` is one input). In a folder or a glob, the reports of an earlier assessment (an
    output folder inside the recordings' folder) are left out."""
    from rehabgp.data.loaders import recording_paths

    path = resolve_input(cfg, value)
    found = recording_paths(path)
    several = path.is_dir() or (glob.has_magic(str(value)) and not path.is_file())
    if several:
        found = [p for p in found if not _previous_report(p)]
        if not found:
            raise DataError(f"input={value}: no recordings besides the reports of an earlier assessment")
        stems: dict[str, Path] = {}
        for p in found:  # each report is <stem>.json in one folder: two inputs must not share a stem
            if p.stem in stems:
                raise DataError(f"input={value}: {stems[p.stem]} and {p} would both write {p.stem}.json; "
                                "assess them separately")
            stems[p.stem] = p
    return found, several


def _named(stem: Path, suffix: str) -> Path:
    """``stem`` + ``suffix`` (``Path.with_suffix`` would cut a stem such as ``rec.report`` at its dot)."""
    return stem.parent / (stem.name + suffix)


def _write(result: Any, figure: bytes | None, stem: Path, duration_s: float, video: str, json_suffix: str = ".json"
           ) -> list[Path]:
    from rehabgp.assessment.report import to_anvil
    from rehabgp.data.anvil import save_anvil

    paths = [_named(stem, json_suffix), _named(stem, ".anvil")]
    paths[0].write_text(json_text(result.to_dict(), indent=1), encoding="utf-8")
    save_anvil(to_anvil(result, duration_s, video=video), paths[1], overwrite=True)
    if figure is not None:  # PNG bytes
        paths.append(_named(stem, ".png"))
        paths[-1].write_bytes(figure)
    return paths


def _check_output(out: Path, targets: list[Path], inputs: list[Path], several: bool, overwrite: bool) -> None:
    """Refuse, before any work, an output that exists (without ``overwrite``) or whose replacement would lose a
    recording or a folder this command did not write."""
    check_parent(out)
    sources = {p.resolve() for p in inputs}
    for target in targets:
        if target.resolve() in sources:
            raise ConfigError(f"output={target} is one of the recordings to assess; write the report elsewhere")
        if not several and target.is_dir():
            raise ConfigError(f"{target}: a folder is in the way of the report's file; remove it or choose another "
                              "output")
        if target.exists() and not overwrite:
            raise OutputExistsError(f"{target} exists; pass overwrite=true to replace it")
    if not several:
        return
    inside = [p for p in inputs if _within(p, out)]
    if inside:
        raise ConfigError(f"output={out} holds recordings to assess ({inside[0]}); the folder is replaced as a "
                          "whole, so write the reports to a folder outside the recordings")
    if out.is_symlink():
        raise ConfigError(f"output={out} is a symbolic link; name the folder itself")
    if out.exists() and not out.is_dir():
        raise ConfigError(f"output={out} is a file; several inputs write a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / "summary.csv").is_file():
        raise ConfigError(f"output={out} is a folder rehabgp-assess did not write (no summary.csv); overwrite=true "
                          "replaces only an earlier assessment's folder, so choose another")


def _required(cfg: DictConfig, key: str) -> Any:
    return str(required(cfg, key, "rehabgp-assess model_path=model.pt exercise=CTK input=rec.txt output=rec.json"))


def run(cfg: DictConfig) -> dict[str, Any]:
    """Assess ``cfg.input`` with the model at ``cfg.model_path`` for ``cfg.exercise``; write ``cfg.output``."""
    from rehabgp.assessment import fitted_assessor, training_examples
    from rehabgp.assessment.report import figure, html_page, png_bytes, write_summary
    from rehabgp.cli.adapt import recording_paths
    from rehabgp.data.loaders import load_recording
    from rehabgp.tracking import tracked_run
    from rehabgp.workflow import configure_threads, load_trained

    configure_threads(cfg)
    model_path = resolve_input(cfg, _required(cfg, "model_path"))
    exercise = _required(cfg, "exercise")
    out = resolve_input(cfg, _required(cfg, "output"))
    inputs, several = input_paths(cfg, _required(cfg, "input"))
    overwrite = bool(cfg.overwrite)
    if not several and out.suffix.lower() != ".json":
        raise ConfigError(f"output={out.name}: one input writes a JSON report (name it <something>.json)")
    targets = [out] if several else [out] + [_named(out.parent / out.stem, s) for s in (".anvil", ".png")]
    _check_output(out, targets, inputs, several, overwrite)
    trained = load_trained(model_path)
    role = cfg.role or None
    if role is not None and role not in trained.model.roles:
        raise ConfigError(f"role {role!r} is not in the model at {model_path} (it has {trained.model.roles}); "
                          "adapt the model with rehabgp-adapt first")
    recordings = [load_recording(p) for p in inputs]  # every input is read before anything is written
    if cfg.demonstrations:
        from rehabgp.data.filenames import correct_only

        demo_recordings = [load_recording(p) for p in correct_only(
            recording_paths(cfg, cfg.demonstrations, "demonstrations"), f"demonstrations={cfg.demonstrations}",
            to_stderr)]
        demos = [trained.human_space.encode(r) for r in demo_recordings]
        errors, fps = {}, float(demo_recordings[0].fps)  # calibration smooths at the demonstrations' rate
    else:
        demos, errors, fps = training_examples(trained, exercise)
    assessor = fitted_assessor(trained, exercise, cfg.assessment, demonstrations=demos, errors=errors, fps=fps)
    draw = bool(cfg.figures)
    results, figures = [], []
    with tracked_run(cfg, run_name="assess", base_dir=launch_dir(cfg), output_dir=output_dir(cfg)) as logger:
        from tqdm import tqdm

        show = several and bool(cfg.progress)
        for path, rec in tqdm(list(zip(inputs, recordings)), desc="assess", disable=not show, unit="rep"):
            assessor.fps = float(rec.fps)
            features = trained.human_space.encode(rec)
            result = assessor.assess(features, role=role, name=str(path), frames=rec.source_frames())
            ideal = assessor.strategy.ideal_features(assessor.reference, trained, features, result.worst_frame, role)
            results.append(result)
            if draw:  # drawn, kept as PNG bytes and closed: a long batch holds no open figure
                import matplotlib.pyplot as plt

                drawn = figure(result, rec, ideal, trained.human_space)
                figures.append(png_bytes(drawn))
                plt.close(drawn)
            else:
                figures.append(None)
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)  # the folder moved into place is readable as any folder the user makes
        try:
            for path, rec, result, fig in zip(inputs, recordings, results, figures):
                stem = staging / (path.stem if several else out.stem)
                _write(result, fig, stem, rec.source_n_frames / rec.fps, str(path), ".json" if several else out.suffix)
            if several:
                write_summary(results, staging / "summary.csv")
                (staging / "report.html").write_text(html_page(results, figures, f"Assessment of {exercise}"),
                                                     encoding="utf-8")
            if several:
                if out.exists():
                    shutil.rmtree(out) if out.is_dir() else out.unlink()
                os.replace(staging, out)
            else:
                for f in staging.iterdir():
                    os.replace(f, out.parent / f.name)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
        flagged = [r.label == "incorrect" for r in results]
        metrics = {"inputs": float(len(results)), "incorrect": float(sum(flagged)),
                   "mean_score": float(np.mean([r.score for r in results])), "threshold": float(assessor.threshold),
                   **{f"threshold.{p}": v for p, v in assessor.part_thresholds.items()}}
        logger.metrics(metrics)
        for f in sorted(out.iterdir()) if several else [t for t in targets if t.exists()]:
            logger.artifact(f, artifact_path="assessment")
    for r in results:
        verdict = r.label + (f" ({r.body_part}" + (f", {r.error}" if r.error else "") + ")" if r.body_part else "")
        print(f"{Path(r.input).name}: {verdict}, score {r.score:.2f} (threshold {r.threshold:.2f}; raw per part: "
              + ", ".join(f"{p} {v:.3g}" for p, v in r.part_thresholds.items()) + ")")
    print(f"{len(results)} repetition(s) of {exercise} assessed, {sum(flagged)} incorrect; written to {out}")
    return {"output": str(out), **metrics}


main = hydra_command("assess", run, prog="rehabgp-assess")
