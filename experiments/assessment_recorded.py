"""Table 3 on recorded data (a KERAAL folder): every recording assessed, the doctors' annotations parsed, the
recordings training did not read scored against what is known of them (:mod:`rehabgp_experiments.assessment`)."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from rehabgp.assessment import build_assessor, training_examples
from rehabgp.assessment.annotated import agreement, recorded_case
from rehabgp.evaluation import format_table
from rehabgp.workflow import TrainedModel
from rehabgp_experiments.assessment import METRICS

__all__ = ["assess_recorded"]

log = logging.getLogger("rehabgp.assessment")


def _same_file(path: Any) -> tuple[int, int] | str:
    """A key that is equal for two names of the same file (device and inode; the resolved path where not a file)."""
    p = Path(path)
    try:
        st = p.stat()
        return st.st_dev, st.st_ino
    except OSError:
        return str(p.resolve())


def assess_recorded(trained: TrainedModel, source: Any, logger: Any, doctor_parts: Any, progress: bool,
                    assessment: Any) -> tuple[dict[str, Any], str]:
    """A KERAAL folder: its recordings of every exercise assessed, its doctors' annotations parsed, and the
    assessments of the recordings training did not read scored against what is known of them (the doctors'
    annotations, else the label in the file name).

    :param doctor_parts: the doctors' ``bodyPart`` values -> the model's parts (``None``: the default mapping).
    :param assessment: the ``assessment`` config node (the strategy and calibration).
    """
    from tqdm import tqdm

    from rehabgp.assessment.report import from_anvil
    from rehabgp.data.keraal import index_keraal
    from rehabgp.data.keraal_annotations import read_annotations
    from rehabgp.data.loaders import load_recording

    if not hasattr(source, "modality"):  # a manifest: its own labels, no folder of recordings to index
        log.warning("assessment: the source is neither synthetic nor a KERAAL folder; nothing to assess")
        return {"assessment": {}}, "Table 3: skipped (the data source is neither synthetic nor a KERAAL folder)"
    root = source.path
    trained_on = {_same_file(s.extra["file"]) for s in source.sequences() if s.split == "train" and "file" in s.extra}
    reports: dict[str, Any] = {}
    rows = []
    scored: dict[str, tuple[list, list, list[str]]] = {}
    read: dict[Path, Any] = {}  # the annotations indexing has read, by file
    for ex in source.exercises:
        entries = index_keraal(root, source.modality, source.groups, [ex], None)
        demos, errors, fps = training_examples(trained, ex, source)
        assessor = build_assessor(assessment).fit(trained, demos, exercise=ex, fps=fps, errors=errors)
        for entry in tqdm(entries, desc=f"assess {ex}", unit="rec", disable=not progress):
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
                assessor.strategy.parts(trained), doctor_parts)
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
