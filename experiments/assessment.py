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
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf, open_dict

from rehabgp.assessment import build_assessor, training_examples
from rehabgp.assessment.annotated import agreement, recorded_case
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
        return _recorded(cfg, trained, source, logger)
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


def _same_file(path: Any) -> tuple[int, int] | str:
    """A key that is equal for two names of the same file (device and inode; the resolved path where not a file)."""
    p = Path(path)
    try:
        st = p.stat()
        return st.st_dev, st.st_ino
    except OSError:
        return str(p.resolve())


def _recorded(cfg: DictConfig, trained: TrainedModel, source: Any, logger: Any) -> tuple[dict[str, Any], str]:
    """A KERAAL folder: its recordings of every exercise assessed, its doctors' annotations parsed, and the
    assessments of the recordings training did not read scored against what is known of them (the doctors'
    annotations, else the label in the file name)."""
    from tqdm import tqdm

    from rehabgp.assessment.report import from_anvil
    from rehabgp.data.keraal import index_keraal
    from rehabgp.data.keraal_annotations import read_annotations
    from rehabgp.data.loaders import load_recording

    if not hasattr(source, "modality"):  # a manifest: its own labels, no folder of recordings to index
        log.warning("assessment: the source is neither synthetic nor a KERAAL folder; nothing to assess")
        return {"assessment": {}}, "Table 3: skipped (the data source is neither synthetic nor a KERAAL folder)"
    root = source.path
    mapping = settings(cfg).get("doctor_parts") or None
    trained_on = {_same_file(s.extra["file"]) for s in source.sequences() if s.split == "train" and "file" in s.extra}
    reports: dict[str, Any] = {}
    rows = []
    scored: dict[str, tuple[list, list, list[str]]] = {}
    read: dict[Path, Any] = {}  # the annotations indexing has read, by file
    for ex in source.exercises:
        entries = index_keraal(root, source.modality, source.groups, [ex], None)
        demos, errors, fps = training_examples(trained, ex, source)
        assessor = build_assessor(cfg.get("assessment")).fit(trained, demos, exercise=ex, fps=fps, errors=errors)
        for entry in tqdm(entries, desc=f"assess {ex}", unit="rec", disable=not bool(cfg.get("progress", False))):
            rec = load_recording(entry.path)
            assessor.fps = float(rec.fps)
            name = entry.path.relative_to(root).as_posix()  # two groups may hold recordings of the same name
            result = assessor.assess(trained.human_space.encode(rec), name=name, frames=rec.source_frames())
            r = result.to_dict()
            r.pop("frame_scores")
            doctors = list(zip(entry.annotations, entry.doctors))
            read.update(doctors)
            r.update({"truth": entry.label, "in_training": _same_file(entry.path) in trained_on,
                      "doctors": {p.name: from_anvil(a) for p, a in doctors}})
            reports[name] = r
            case = None if r["in_training"] else recorded_case(
                name, entry.label, [a for _, a in doctors], rec.source_n_frames, rec.fps,
                assessor.strategy.parts(trained), mapping)
            if case is not None:
                cases, results, _ = scored.setdefault(ex, ([], [], list(errors)))
                cases.append(case)
                results.append(result)
            spans = ", ".join(f"{s['start_s']:.1f}-{s['end_s']:.1f}" for s in r["segments"][:3])
            rows.append([name, entry.label, "yes" if r["in_training"] else "no", f"{r['score']:.2f}",
                         f"{r['threshold']:.2f}", r["label"], r["body_part"] or "-", spans or "-"])
    every = sorted(root.glob("group*/annotator*/**/*.anvil"))  # those of other exercises and sensors too
    read.update(read_annotations([f for f in every if f not in read]))
    annotations = {f.relative_to(root).as_posix(): from_anvil(read[f]) for f in every if f in read}
    table = format_table(["recording", "truth", "trained on", "score", "threshold", "verdict", "part", "spans (s)"],
                         rows, title="Assessment of the recorded data (thresholds from the correct recordings)")
    if annotations:
        table += "\ndoctors' annotations: " + "; ".join(
            f"{n}: {a['label']}" + (f" {a['error']} {a['body_part']}" if a["error"] else "")
            for n, a in annotations.items())
    agreed = _agreement(scored)
    if agreed:
        table += "\n\n" + _agreement_table(agreed)
    if logger is not None:
        logger.metrics({f"assessment.{n}.score": r["score"] for n, r in reports.items()})
        logger.metrics({f"assessment.agreement.{ex}.{k}": v for ex, ms in agreed.items() for k, v in ms.items()
                        if np.isfinite(v)})
    return {"assessment": {"recordings": reports, "annotations": annotations, "agreement": agreed}}, table


def _agreement(scored: dict[str, tuple[list, list, list[str]]]) -> dict[str, dict[str, float]]:
    """The four tasks per exercise and over all (``"all"``) for the recordings of known label training did not
    read (:func:`rehabgp.assessment.annotated.agreement`)."""
    out = {ex: agreement(cases, results, kinds) for ex, (cases, results, kinds) in scored.items()}
    if len(scored) > 1:
        out["all"] = agreement([c for cs, _, _ in scored.values() for c in cs],
                               [r for _, rs, _ in scored.values() for r in rs],
                               sorted({k for _, _, ks in scored.values() for k in ks}))
    return out


def _agreement_table(agreed: dict[str, dict[str, float]]) -> str:
    def cell(v: float) -> str:
        return "-" if not np.isfinite(v) else f"{v:.3f}"

    rows = [[ex, f"{m['n']:.0f}", f"{m['n_incorrect']:.0f}", f"{m['n_annotated']:.0f}",
             *(cell(m[k]) for k in METRICS)] for ex, m in agreed.items()]
    return format_table(["exercise", "recordings", "incorrect", "annotated", *METRICS.values()], rows,
                        title="Against what is known of the recordings training did not read (the doctors' "
                              "annotations, else the file name's label)")


def run(cfg: DictConfig) -> dict[str, Any]:
    """Train on ``cfg.data`` and run this experiment only (the demo with ``experiments=[assessment]``)."""
    from rehabgp.cli.demo import run as demo_run

    with open_dict(cfg):
        cfg.experiments = ["assessment"]
    return demo_run(cfg)


def main() -> None:
    from rehabgp.cli.app import hydra_command

    hydra_command("demo", run, prog="assessment")()


if __name__ == "__main__":
    main()
