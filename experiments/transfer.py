"""Therapist -> patient transfer: the paper's Table 2 and its specificity check (section 4.2).

For every exercise:

1. the therapist's correct training demonstrations give the ideal latent trajectory ``X*``
   of each body part (GMM/GMR, :func:`rehabgp.adaptation.fit_ideal`);
2. the patient's correct sequences and the sequences of the exercise's error (CTK and RTK
   "arms not raised", ELK "arm not tilted"; the first error kind the source has, or
   ``transfer.errors.<exercise>``) are projected into the latent spaces through the
   therapist's back constraint ("before update");
3. the configured strategy (``cfg.adaptation``, default the paper's) fits the patient's own
   back constraint ``W_P`` on the error sequences against ``X*`` at their own length
   (time normalisation; ``transfer.alignment: dtw`` to warp it) and they are projected
   again through it ("after update");
4. ten joint samples of each robot sequence are drawn from the latent-to-robot GP
   (:meth:`~rehabgp.models.body_parts.BodyPartModel.sample_robot`) and their RMSE (degrees,
   over all frames and motors) against the ground truth, the ideal robot demonstration of
   the exercise time-normalised to the sequence's length, is reported as mean and standard
   deviation over the samples (pooled over sequences when there are several).

As in the paper, a strategy is fitted on the patient's sequences it is evaluated on (one
error repetition per exercise in the embedded default).

Specificity: exercise 3's (RTK) other error kind, "arms not outstretched enough", evaluated
with the model updated for "arms not raised enough", before and after that update: the
update for one limitation should not hide another (``transfer.specificity``).

Results: ``{"transfer": {ex: {"correct", "incorrect_before", "incorrect_after": [mean, std]}},
"specificity": {"before", "after": [mean, std]}, "transfer_details": {...}}``; figures
``transfer_<ex>.png`` (the paper's Fig. 3: the wrong exercise in the most affected part's
latent space before (red) and after (green) the update against the ideal (blue), with the
patient's and the robot's poses at marked points).

Run alone: ``python experiments/transfer.py [adaptation=parts] [transfer.alignment=dtw]`` (a
Hydra app over ``conf/demo.yaml`` that trains and runs this experiment only). Settings
(``cfg.transfer``, all optional; :data:`DEFAULTS`): ``n_samples``, ``seed``, ``alignment``,
``window``, ``n_components``, ``candidates``, ``init``, ``errors``, ``specificity``, ``figures``,
``marks``, ``role``.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, open_dict

from rehabgp.adaptation import align_ideal, build_strategy, fit_ideal
from rehabgp.data.datasets import select
from rehabgp.evaluation import format_table, resample_to, rmse
from rehabgp.workflow import TrainedModel, container
from rehabgp_experiments.transfer_figure import pretty, transfer_figure

__all__ = ["evaluate", "run", "main", "transfer_settings", "DEFAULTS"]

log = logging.getLogger("rehabgp.transfer")

DEFAULTS: dict[str, Any] = {
    "role": "patient",
    "n_samples": 10,
    "seed": 0,
    "alignment": "resample",        # X* against the patient's frames: resample (time normalisation) | dtw
    "window": None,                 # Sakoe-Chiba half-width for dtw
    "n_components": "bic",
    "candidates": [2, 3, 4, 5, 6, 7, 8, 9, 10],
    "init": "time",
    "errors": {},                   # {exercise: error label adapted for}; default the first error kind
    "specificity": {"exercise": "RTK", "adapted": "arms_not_raised", "other": "arms_not_outstretched"},
    "figures": True,
    "marks": 3,
}


def transfer_settings(cfg: DictConfig) -> dict[str, Any]:
    """``cfg.transfer`` over :data:`DEFAULTS` (absent keys keep their default)."""
    settings = dict(DEFAULTS)
    settings.update({k: v for k, v in (container(cfg.get("transfer")) or {}).items() if v is not None})
    return settings


def _sample_rmses(model: Any, features: list[np.ndarray], role: str, truth: np.ndarray, n_samples: int,
                  seed: int) -> np.ndarray:
    """RMSE of each of ``n_samples`` joint robot samples per sequence against the time-normalised truth."""
    values = []
    for k, f in enumerate(features):
        latents = model.latent(f, role)
        samples = model.sample_robot(latents, n_samples=n_samples, seed=seed + 104729 * k)
        target = resample_to(truth, f.shape[0])
        values += [rmse(s, target) for s in samples]
    return np.asarray(values)


def _stat(values: np.ndarray) -> list[float]:
    return [float(np.mean(values)), float(np.std(values))]


def _fmt(stat: list[float]) -> str:
    return f"{stat[0]:.2f} ± {stat[1]:.2f}"


def evaluate(cfg: DictConfig, trained: TrainedModel, source: Any, logger: Any = None, out_dir: Any = None
             ) -> tuple[dict[str, Any], str]:
    """Table 2 and the specificity check: ``({"transfer", "specificity", "transfer_details"}, table text)``."""
    st = transfer_settings(cfg)
    strategy = build_strategy(cfg.adaptation)
    model = trained.model
    therapist = model.human_view
    role = str(st["role"])
    n_samples, seed = int(st["n_samples"]), int(st["seed"])
    encode = trained.human_space.encode
    out_dir = Path(out_dir) if out_dir is not None else None
    sequences = source.sequences()
    spec = dict(DEFAULTS["specificity"], **(st.get("specificity") or {}))

    table_rows: dict[str, dict[str, list[float]]] = {}
    details: dict[str, Any] = {}
    adapted_models: dict[tuple[str, str], Any] = {}
    exercises = []
    for ex in source.exercises:
        patient = select(sequences, role="patient", exercise=ex)
        by_label: dict[str, list[np.ndarray]] = {}
        for s in patient:
            by_label.setdefault(s.label, []).append(encode(s.human))
        errors = [label for label in by_label if label != "correct"]
        if "correct" not in by_label or not errors:
            log.warning("exercise %s: the source has no patient correct and incorrect sequences; skipped", ex)
            continue
        demos = [encode(s.human) for s in select(sequences, role=therapist, exercise=ex, label="correct",
                                                split="train")]
        if not demos:
            log.warning("exercise %s: no therapist demonstrations; skipped", ex)
            continue
        exercises.append(ex)
        error = str((st.get("errors") or {}).get(ex) or errors[0])
        if error not in by_label:
            from rehabgp.errors import ConfigError

            raise ConfigError(f"transfer.errors.{ex}={error!r}: the patient has no such sequences (has {errors})")
        ideal = fit_ideal(model, demos, exercise=ex, n_components=st["n_components"], candidates=st["candidates"],
                          init=st["init"], seed=seed)
        truth = trained.robot_space.encode(source.ideal_robot(ex))

        def adapted_for(label: str) -> Any:
            key = (ex, label)
            if key not in adapted_models:
                feats = by_label[label]
                targets = align_ideal(ideal, feats, model, alignment=st["alignment"], window=st["window"])
                adapted_models[key] = (strategy.adapt(model, feats, targets, role=role), dict(strategy.report))
            return adapted_models[key]

        adapted, report = adapted_for(error)
        correct = _sample_rmses(model, by_label["correct"], therapist, truth, n_samples, seed)
        before = _sample_rmses(model, by_label[error], therapist, truth, n_samples, seed)
        after = _sample_rmses(adapted, by_label[error], role, truth, n_samples, seed)
        correct_after = _sample_rmses(adapted, by_label["correct"], role, truth, n_samples, seed)
        table_rows[ex] = {"correct": _stat(correct), "incorrect_before": _stat(before),
                          "incorrect_after": _stat(after)}
        others = {}
        for label in errors:
            if label == error:
                continue
            others[label] = {"before": _stat(_sample_rmses(model, by_label[label], therapist, truth, n_samples, seed)),
                             "after": _stat(_sample_rmses(adapted, by_label[label], role, truth, n_samples, seed))}
        details[ex] = {"error": error, "correct_after": _stat(correct_after), "other_errors": others,
                       "adaptation_seconds": float(report.get("seconds", 0.0)),
                       "parts": {p: {k: v for k, v in e.items() if isinstance(v, (int, float, bool))}
                                 for p, e in report.get("parts", {}).items()}}
        if out_dir is not None and st["figures"]:
            try:
                transfer_figure(trained, adapted, role, ex, error, by_label[error][0], ideal, truth, report,
                                out_dir, logger, int(st["marks"]))
            except Exception as exc:  # a figure must not kill the run
                log.warning("transfer figure of %s failed: %s", ex, exc)

    results: dict[str, Any] = {"transfer": table_rows}
    spec_line = ""
    ex3, adapted_label, other_label = spec.get("exercise"), spec.get("adapted"), spec.get("other")
    if ex3 in table_rows:
        patient = select(sequences, role="patient", exercise=ex3)
        by_label = {}
        for s in patient:
            by_label.setdefault(s.label, []).append(encode(s.human))
        if adapted_label in by_label and other_label in by_label:
            truth = trained.robot_space.encode(source.ideal_robot(ex3))
            if (ex3, adapted_label) in adapted_models:
                adapted, _ = adapted_models[(ex3, adapted_label)]
            else:
                demos = [encode(s.human) for s in select(sequences, role=therapist, exercise=ex3, label="correct",
                                                        split="train")]
                ideal = fit_ideal(model, demos, exercise=ex3, n_components=st["n_components"],
                                  candidates=st["candidates"], init=st["init"], seed=seed)
                feats = by_label[adapted_label]
                targets = align_ideal(ideal, feats, model, alignment=st["alignment"], window=st["window"])
                adapted = strategy.adapt(model, feats, targets, role=role)
            before = _stat(_sample_rmses(model, by_label[other_label], therapist, truth, n_samples, seed))
            after = _stat(_sample_rmses(adapted, by_label[other_label], role, truth, n_samples, seed))
            change = 100.0 * (after[0] / before[0] - 1.0) if before[0] > 0 else float("nan")
            results["specificity"] = {"before": before, "after": after}
            details["specificity"] = {"exercise": ex3, "adapted": adapted_label, "other": other_label,
                                      "change_percent": change}
            spec_line = (f"Specificity ({ex3}, {pretty(other_label)}, with the model updated for "
                         f"{pretty(adapted_label)}): {_fmt(before)} before, {_fmt(after)} after the update "
                         f"({change:+.1f}%)")
    results["transfer_details"] = details

    header = ["Exercise type"] + [f"Exercise {i + 1} ({ex})" for i, ex in enumerate(exercises)]
    rows = [["Correct"] + [_fmt(table_rows[ex]["correct"]) for ex in exercises],
            ["Incorrect before update"] + [_fmt(table_rows[ex]["incorrect_before"]) for ex in exercises],
            ["Incorrect after update"] + [_fmt(table_rows[ex]["incorrect_after"]) for ex in exercises]]
    table = format_table(header, rows, title=f"Table 2: therapist-patient transfer (robot RMSE in degrees, mean ± std "
                                             f"over {n_samples} sampled sequences; adaptation: {strategy.name})")
    table += "\nerrors: " + ", ".join(f"{ex} {pretty(details[ex]['error'])}" for ex in exercises)
    if spec_line:
        table += "\n" + spec_line
    if logger is not None:
        from rehabgp.tracking.mlflow_run import flatten_metrics

        logger.metrics(flatten_metrics({k: results[k] for k in ("transfer", "specificity") if k in results}))
        logger.metrics({f"transfer.{ex}.adaptation_seconds": details[ex]["adaptation_seconds"] for ex in exercises})
    return results, table


# ---------------------------------------------------------------------- figure
def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data`` and run this experiment only (the demo with ``experiments=[transfer]``)."""
    from rehabgp.cli.demo import run as demo_run

    with open_dict(cfg):
        cfg.experiments = ["transfer"]
    return demo_run(cfg)


def main() -> None:
    from rehabgp.cli.app import hydra_command

    hydra_command("demo", run)()


if __name__ == "__main__":
    main()
