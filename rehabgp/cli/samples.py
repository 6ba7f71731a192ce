"""``rehabgp-samples output_dir=DIR``: the embedded default's recordings as files, to try every command on.

    rehabgp-samples output_dir=samples
    rehabgp-train data=manifest data.manifest=samples/manifest.csv
    rehabgp-predict model_path=M input=samples/kinect/patient_CTK_correct_0.txt output=move.json
    rehabgp-adapt model_path=M patient=samples/kinect/patient_CTK_arms_not_raised_0.txt exercise=CTK

Writes every sequence of ``data`` (the synthetic default unless overridden): each human side
as a Kinect v2 text file (``kinect/<role>_<exercise>_<label>_<k>.txt``; the held-out therapist
repetitions are ``therapist-test_...``), each robot side as a pypot Move JSON (``robot/``,
same names), and ``manifest.csv`` listing them (the columns of
:mod:`rehabgp.data.manifest`), which ``data=manifest data.manifest=DIR/manifest.csv`` reads.
"""
from __future__ import annotations

import csv
import io
import os
from collections import Counter
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from rehabgp.cli.app import hydra_command
from rehabgp.paths import resolve_input
from rehabgp.errors import ConfigError, DataError

__all__ = ["run", "main", "write_samples"]

COLUMNS = ("sequence", "exercise", "role", "label", "human", "robot", "split", "subject")


def write_samples(source: Any, out_dir: Path, overwrite: bool = False) -> list[dict[str, str]]:
    """Write the source's sequences and ``manifest.csv`` into ``out_dir``; the manifest rows."""
    from rehabgp.data.kinect import save_kinect
    from rehabgp.data.move import save_move
    from rehabgp.io import atomic_write_text

    rows = []
    counts: Counter = Counter()
    for seq in source.sequences():
        role = seq.role if seq.split == "train" or seq.role != "therapist" else f"{seq.role}-{seq.split}"
        key = (role, seq.exercise, seq.label)
        name = f"{role}_{seq.exercise}_{seq.label}_{counts[key]}"
        counts[key] += 1
        human = Path("kinect") / f"{name}.txt"
        save_kinect(seq.human, out_dir / human, overwrite=overwrite)
        robot = ""
        if seq.robot is not None:
            robot = str(Path("robot") / f"{name}.json")
            save_move(seq.robot, None, out_dir / robot, overwrite=overwrite)
        rows.append({"sequence": name, "exercise": seq.exercise, "role": seq.role, "label": seq.label,
                     "human": str(human), "robot": robot, "split": seq.split, "subject": str(seq.subject)})
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(out_dir / "manifest.csv", text.getvalue(), overwrite=overwrite)
    return rows


def run(cfg: DictConfig) -> dict[str, Any]:
    """Write the samples of ``cfg.data`` into ``cfg.output_dir``."""
    value = cfg.get("output_dir")
    if value in (None, "", "???"):
        raise ConfigError("output_dir=DIR is required (the folder to write the recordings and manifest.csv into)")
    out_dir = resolve_input(cfg, str(value))
    overwrite = bool(cfg.overwrite)
    if out_dir.exists() and not out_dir.is_dir():
        raise DataError("output_dir= names a file; expected a folder", out_dir)
    if out_dir.is_dir() and any(out_dir.iterdir()) and not overwrite:
        raise DataError("output_dir= is not empty; pass overwrite=true to write into it", out_dir)
    from rehabgp.workflow import build_source

    rows = write_samples(build_source(cfg.data), out_dir, overwrite=overwrite)
    kinds = Counter((r["role"], r["label"] == "correct") for r in rows)
    summary = ", ".join(f"{n} {role} {'correct' if ok else 'error'}" for (role, ok), n in sorted(kinds.items()))
    manifest = out_dir / "manifest.csv"
    print(f"{len(rows)} recordings ({summary}) written to {out_dir}/kinect (Kinect text) and {out_dir}/robot "
          f"(Move JSON), listed in {manifest}")
    print(f"try: rehabgp-train data=manifest data.manifest={manifest}")
    return {"output_dir": os.fspath(out_dir), "recordings": len(rows), "manifest": os.fspath(manifest)}


main = hydra_command("samples", run, prog="rehabgp-samples")
