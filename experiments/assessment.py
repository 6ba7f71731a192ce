"""Movement assessment: Table 3 (KERAAL's four tasks) and the adapted patient's check.

For every exercise of the source, the assessor (``cfg.assessment``, default ``ideal_pose``) is
calibrated on the therapist's correct training demonstrations alone and told the error kinds the
training data labels; then it assesses a labelled test set of its own
(:func:`rehabgp.data.synthetic_assessment.generate_assessment_set`: correct repetitions, and every
error kind at several severities, on all its parts or one, over the whole movement or half of
it; kinds training has no example of included). Reported per exercise: AUC and balanced accuracy
(task 1), error accuracy (task 2, over the kinds training has examples of), body-part accuracy
(task 3), temporal IoU of the flagged spans (task 4). The baselines (``baselines``, the
``conf/assessment`` files of the same names: KERAAL's GMM over time and pose features, the DTW
distance to the mean demonstration) are calibrated and scored the same way.

Patient (``patient``): the model is adapted (``cfg.adaptation``) to the patient's repetitions of
one error of one exercise (``adapted``, as Table 2 does); fresh patient repetitions of that error
and of another one (``other``) are assessed through the therapist's and through the patient's
back constraint: the flag rates before and after.

Results: ``{"assessment": {"tables": {method: {exercise: metrics}}, "patient": {...}, ...}}``.

Recorded data (a KERAAL folder, ``data=keraal``): no labelled test set can be generated, so every
recording of the folder is assessed against the correct recordings training read (train with
``data.labels=[correct]``), and those training did not read are scored against what is known of them
(``agreement``, per exercise and over all): the doctors' Anvil annotations where the recording has any
(groups 1A and 2A of the full dataset: label, error, body part, time spans; ``doctor_parts`` maps their
``bodyPart`` onto the model's parts), else the label in the file name (group 3: task 1 only). The
annotations found under the folder are also parsed into the report's format:
``{"assessment": {"recordings": {name: report}, "annotations": {name: {...}}, "agreement": {...}}}``::

    python experiments/assessment.py data=keraal data.root=../shared/data/keraal data.modality=vicon \
        sensor=vicon data.alignment=resample "data.labels=[correct]"

Run alone: ``python experiments/assessment.py`` (trains, then this experiment only). Settings
(``cfg.assessment_eval``, all optional; :data:`DEFAULTS`).
"""
from __future__ import annotations

import logging
from importlib import resources
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf, open_dict

from rehabgp.assessment import build_assessor, training_examples
from rehabgp.assessment.metrics import task_metrics
from rehabgp.evaluation import format_table
from rehabgp.workflow import TrainedModel, container

__all__ = ["evaluate", "run", "main", "DEFAULTS", "METRICS", "baseline_node"]

log = logging.getLogger("rehabgp.assessment")

DEFAULTS: dict[str, Any] = {
    "seed": 0,                      # the assessment set's seed (its own stream; added to cfg.seed)
    "n_correct": 10,                # correct test repetitions per exercise
    "severities": [0.3, 0.6, 1.0],  # fractions of each error kind's deviation
    "baselines": ["data_gmm", "dtw_mean"],
    "patient": {"exercise": "RTK", "adapted": "arms_not_raised", "other": "arms_not_outstretched", "n_reps": 10},
    "figures": True,
    # recorded data: the doctors' bodyPart values -> the model's parts (null: rehabgp.data.keraal_annotations')
    "doctor_parts": None,
}
METRICS = {"auc": "AUC", "balanced_accuracy": "balanced accuracy", "error_accuracy": "error accuracy",
           "body_part_accuracy": "body-part accuracy", "temporal_iou": "temporal IoU"}


def settings(cfg: DictConfig) -> dict[str, Any]:
    st = dict(DEFAULTS)
    st.update({k: v for k, v in (container(cfg.get("assessment_eval")) or {}).items() if v is not None})
    return st


def baseline_node(name: str) -> dict[str, Any]:
    """The ``conf/assessment/<name>.yaml`` node."""
    path = resources.files("rehabgp_conf").joinpath("assessment", f"{name}.yaml")
    if not path.is_file():
        from rehabgp.errors import ConfigError

        raise ConfigError(f"assessment baseline {name!r}: no conf/assessment/{name}.yaml")
    return OmegaConf.to_container(OmegaConf.create(path.read_text()), resolve=True)


def _methods(cfg: DictConfig, st: dict[str, Any]) -> dict[str, Any]:
    main_node = cfg.get("assessment")
    main = build_assessor(main_node)
    methods = {f"rehabgp_{main.strategy.name}": main_node}  # an MLflow metric name: no parentheses
    for name in st["baselines"]:
        methods[name] = baseline_node(str(name))
    return methods


def _patient(cfg: DictConfig, trained: TrainedModel, source: Any, st: dict[str, Any], node: Any) -> dict[str, Any]:
    from rehabgp.adaptation import align_ideal, build_strategy, fit_ideal
    from rehabgp.data.datasets import select
    from rehabgp.data.synthetic import PATIENT
    from rehabgp.data.synthetic_assessment import error_repetitions

    spec = dict(DEFAULTS["patient"], **(st.get("patient") or {}))
    ex, adapted_label, other = spec["exercise"], spec["adapted"], spec["other"]
    if ex not in source.exercises:
        return {}
    model, encode = trained.model, trained.human_space.encode
    feats = [encode(s.human) for s in select(source.sequences(), role="patient", exercise=ex, label=adapted_label)]
    if not feats:
        log.warning("no patient repetitions of %s %s to adapt to: patient check skipped", ex, adapted_label)
        return {}
    demos, errors, fps = training_examples(trained, ex, source)
    ideal = fit_ideal(model, demos, exercise=ex)
    strategy = build_strategy(cfg.get("adaptation"))
    adapted = strategy.adapt(model, feats, align_ideal(ideal, feats, model), role="patient")
    patient_model = TrainedModel(adapted, trained.human_space, trained.robot_space, trained.metadata)
    assessor = build_assessor(node).fit(patient_model, demos, exercise=ex, fps=fps, errors=errors)
    seed = int(cfg.get("seed", 0)) + int(st["seed"]) + 1
    out: dict[str, Any] = {"exercise": ex, "adapted": adapted_label, "other": other}
    for label in ("correct", adapted_label, other):
        reps = error_repetitions(ex, label, int(spec["n_reps"]), subject=PATIENT, seed=seed)
        for role, key in ((model.human_view, "before"), ("patient", "after")):
            flags = [assessor.assess(encode(c.human), role=role).label == "incorrect" for c in reps]
            out[f"{label}.{key}"] = float(np.mean(flags))
    return out


#: bins of how far an error lies outside the correct repetitions' amplitude spread, degrees
EXCESS_BINS = (0.0, 5.0, 10.0, float("inf"))


def _details(cases: list, results: list, kinds: list[str]) -> dict[str, Any]:
    """Detection rates by severity and by excess over the correct spread; recognition among the flagged."""
    def rate(chosen: list) -> float:
        return float(np.mean([r.label == "incorrect" for _, r in chosen])) if chosen else float("nan")

    wrong = [(c, r) for c, r in zip(cases, results) if c.label != "correct"]
    flagged = [(c, r) for c, r in wrong if c.label in kinds and r.label == "incorrect"]
    return {"cases": len(cases), "error_kinds": kinds,
            "by_severity": {f"{s:g}": rate([(c, r) for c, r in wrong if c.severity == s])
                            for s in sorted({c.severity for c, _ in wrong})},
            "by_excess_deg": {f"{lo:g}-{hi:g}": rate(inside) for lo, hi in zip(EXCESS_BINS[:-1], EXCESS_BINS[1:])
                              if (inside := [(c, r) for c, r in wrong if lo <= c.excess_deg < hi])},
            "cases_by_excess_deg": {f"{lo:g}-{hi:g}": n for lo, hi in zip(EXCESS_BINS[:-1], EXCESS_BINS[1:])
                                    if (n := sum(lo <= c.excess_deg < hi for c, _ in wrong))},
            **({"error_accuracy_flagged": float(np.mean([r.error == c.label for c, r in flagged]))} if flagged else {})}


def evaluate(cfg: DictConfig, trained: TrainedModel, source: Any, logger: Any = None, out_dir: Any = None
             ) -> tuple[dict[str, Any], str]:
    """Table 3 and the patient check: ``({"assessment": ...}, table text)``."""
    from rehabgp.data.synthetic_assessment import generate_assessment_set

    st = settings(cfg)
    if not hasattr(source, "dataset"):  # recorded data: no generator to draw a labelled set from
        from rehabgp_experiments.assessment_recorded import assess_recorded

        return assess_recorded(trained, source, logger, settings(cfg).get("doctor_parts") or None,
                               bool(cfg.get("progress", False)), cfg.get("assessment"))
    methods = _methods(cfg, st)
    exercises = [ex for ex in source.exercises]
    cases = generate_assessment_set(seed=int(cfg.get("seed", 0)) + int(st["seed"]), n_correct=int(st["n_correct"]),
                                    severities=[float(s) for s in st["severities"]], exercises=exercises)
    encode = trained.human_space.encode
    tables: dict[str, dict[str, dict[str, float]]] = {m: {} for m in methods}
    details: dict[str, Any] = {}
    for ex in exercises:
        demos, errors, fps = training_examples(trained, ex, source)
        mine = [c for c in cases if c.exercise == ex]
        feats = [encode(c.human) for c in mine]
        for method, node in methods.items():
            assessor = build_assessor(node).fit(trained, demos, exercise=ex, fps=fps, errors=errors)
            results = [assessor.assess(f, name=c.name) for f, c in zip(feats, mine)]
            tables[method][ex] = task_metrics(mine, results, error_kinds=list(errors))
            tables[method][ex]["threshold"] = float(assessor.threshold)
            tables[method][ex].update({f"threshold.{p}": v for p, v in assessor.part_thresholds.items()})
            if method == next(iter(methods)):
                details[ex] = _details(mine, results, list(errors))
                if getattr(assessor, "variant", None) is not None:  # the reference's variant training's errors chose
                    details[ex].update(variant=assessor.variant, variant_margins=dict(assessor.variant_margins))
    patient = _patient(cfg, trained, source, st, cfg.get("assessment"))
    results_out = {"assessment": {"tables": tables, "patient": patient, "details": details,
                                  "strategy": next(iter(methods))}}
    header = ["method", "task"] + exercises + ["mean"]
    rows = []
    for method in methods:
        for key, label in METRICS.items():
            values = [tables[method][ex][key] for ex in exercises]
            rows.append([method if key == "auc" else "", label] + [f"{v:.3f}" for v in values] +
                        [f"{np.nanmean(values):.3f}" if not np.all(np.isnan(values)) else "nan"])
    table = format_table(header, rows, title="Table 3: movement assessment (synthetic labelled test set; thresholds "
                                             "calibrated on the correct demonstrations alone)")
    for ex, d in details.items():
        table += (f"\n{ex} detection by severity " + ", ".join(f"{k}: {v:.2f}" for k, v in d["by_severity"].items())
                  + "; by excess over the correct spread (deg) " + ", ".join(
                      f"{k}: {v:.2f} (n={d['cases_by_excess_deg'][k]})" for k, v in d["by_excess_deg"].items())
                  + (f"; error accuracy among the flagged {d['error_accuracy_flagged']:.2f}"
                     if "error_accuracy_flagged" in d else "")
                  + (f"; spread {d['variant']}" if "variant" in d else ""))
    if patient:
        table += (f"\nadapted patient ({patient['exercise']}): flag rate of {patient['adapted']} "
                  f"{patient[patient['adapted'] + '.before']:.0%} before, {patient[patient['adapted'] + '.after']:.0%}"
                  f" after adaptation; of {patient['other']} {patient[patient['other'] + '.before']:.0%} before, "
                  f"{patient[patient['other'] + '.after']:.0%} after; correct {patient['correct.before']:.0%} / "
                  f"{patient['correct.after']:.0%}")
    if logger is not None:
        flat = {f"assessment.{m}.{ex}.{k}": v for m, t in tables.items() for ex, ms in t.items()
                for k, v in ms.items() if np.isfinite(v)}
        flat.update({f"assessment.patient.{k}": v for k, v in patient.items() if isinstance(v, float)})
        logger.metrics(flat)
    return results_out, table


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data`` and run this experiment only (the demo with ``experiments=[assessment]``)."""
    from rehabgp.cli.demo import run as demo_run

    with open_dict(cfg):
        cfg.experiments = ["assessment"]
    return demo_run(cfg)


def main() -> None:
    from rehabgp.cli.app import hydra_command

    hydra_command("demo", run)()


if __name__ == "__main__":
    main()
