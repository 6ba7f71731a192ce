"""The doctors' Anvil annotations of a KERAAL folder, matched with the recordings they judge.

The labelled groups (1A: patients, 2A: healthy adults) ship one annotation per recording and annotator
(``groupXX/annotator*/<name>.anvil``; the full dataset has ``annotatorA`` and ``annotatorB``). A recording's
file name carries no label there, so its label is the doctors' (:func:`annotated_label`). An annotation
judges the recording of the same group, exercise and recording number, whatever the modality (the dataset
numbers a recording once for all its modalities: ``G1A-CTK-R1-Brest-022.anvil`` judges
``G1A-Kinect-CTK-R1-Brest-022.txt`` and ``G1A-BP-CTK-R1-Brest-022.json``); a name without a recording number
is matched by its participant and site instead.
"""
from __future__ import annotations

import logging
import os
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from rehabgp.data.anvil import AnvilAnnotation, load_anvil
from rehabgp.data.filenames import parse_keraal_name
from rehabgp.errors import DataError

__all__ = ["annotation_key", "index_annotations", "read_annotations", "annotated_label", "doctor_truth", "DOCTOR_PARTS",
           "DISPUTED"]

log = logging.getLogger(__name__)

#: the label of a recording whose annotators disagree on whether it is correct (kept out of training and scores)
DISPUTED = "disputed"
#: the doctors' ``bodyPart`` values and the model parts (the default body parts') each one names
DOCTOR_PARTS: dict[str, list[str]] = {"BothArms": ["left_arm", "right_arm"], "LeftArm": ["left_arm"],
                                      "RightArm": ["right_arm"], "Trunk": ["spine"], "Torso": ["spine"],
                                      "Back": ["spine"], "Spine": ["spine"]}


def annotation_key(path: str | os.PathLike, exercise: str | None = None) -> tuple[str, ...] | None:
    """What ties a recording and its annotations: ``(group, exercise, recording number)``, or
    ``(group, exercise, participant, site)`` where the name has no number; ``None`` without group or exercise.

    :param exercise: the exercise where the name does not say it (a recording in an exercise's folder).
    """
    fields = parse_keraal_name(path)
    group, exercise = fields.get("group"), fields.get("exercise") or exercise
    if not group or not exercise:
        return None
    number = fields.get("recording")
    if number:
        return str(group).upper(), str(exercise).upper(), str(int(number)) if str(number).isdigit() else str(number)
    return str(group).upper(), str(exercise).upper(), str(fields.get("participant")), str(fields.get("site"))


def index_annotations(root: str | os.PathLike) -> dict[tuple[str, ...], list[Path]]:
    """``{key: [annotation files]}`` of every ``group*/annotator*/**/*.anvil`` under a KERAAL folder, the
    annotators in name order (an unreadable name is skipped with a warning)."""
    out: dict[tuple[str, ...], list[Path]] = {}
    for path in sorted(Path(root).glob("group*/annotator*/**/*.anvil")):
        key = annotation_key(path)
        if key is None:
            log.warning("%s: no group or exercise in the name; annotation not matched with a recording", path)
            continue
        out.setdefault(key, []).append(path)
    return out


def read_annotations(paths: Sequence[str | os.PathLike]) -> list[tuple[Path, AnvilAnnotation]]:
    """``[(path, annotation)]`` of the Anvil files that read, in the given order; a file that does not is named in
    a warning and left out (the recording keeps its other annotators' annotations)."""
    out = []
    for path in paths:
        try:
            out.append((Path(path), load_anvil(path)))
        except DataError as exc:
            log.warning("%s; annotation left out", exc)
    return out


def annotated_label(annotations: Sequence[AnvilAnnotation]) -> str | None:
    """The label the annotators give a recording: ``"correct"`` when every one says Correct; when every one says
    Incorrect, the error type they all name first (``"Error1"``...) or ``"incorrect"`` where they name different
    ones or none; :data:`DISPUTED` when they disagree; ``None`` when none gives a global evaluation."""
    verdicts = [a.correct for a in annotations if a.correct is not None]
    if not verdicts:
        return None
    if all(verdicts):
        return "correct"
    if any(verdicts):
        return DISPUTED
    types = {a.errors[0] if a.errors else None for a in annotations if a.correct is False}
    return next(iter(types)) if len(types) == 1 and None not in types else "incorrect"


def _doctor_parts(token: str, parts: Sequence[str], mapping: Mapping[str, Sequence[str]]) -> list[str]:
    """The model parts a doctor's ``bodyPart`` names: the mapping's (case-insensitive), else the parts whose names
    hold its words (``LeftArm`` -> ``left_arm``; ``BothArms`` -> every part with ``arm``)."""
    lowered = {str(k).lower(): list(v) for k, v in mapping.items()}
    if token.lower() in lowered:
        return [p for p in lowered[token.lower()] if p in parts]
    words = [w.lower().rstrip("s") for w in re.findall(r"[A-Z]?[a-z]+|[A-Z]+(?![a-z])", token)]
    words = [w for w in words if w not in ("both", "")]
    return [p for p in parts if words and all(w in p.lower() for w in words)]


def doctor_truth(annotations: Sequence[AnvilAnnotation], n_frames: int, fps: float, parts: Sequence[str],
                 mapping: Mapping[str, Sequence[str]] | None = None) -> dict[str, Any]:
    """What the doctors say of one recording, in the assessment's terms: ``label`` (:func:`annotated_label`),
    ``parts`` (the model parts any annotator's ``bodyPart`` names) and ``mask`` ``(n_frames,)`` (the frames inside
    any annotator's error spans, seconds times ``fps``).

    :param mapping: ``{bodyPart: [part, ...]}`` (default :data:`DOCTOR_PARTS`).
    """
    mapping = DOCTOR_PARTS if mapping is None else mapping
    found: list[str] = []
    mask = np.zeros(int(n_frames), dtype=bool)
    times = np.arange(int(n_frames)) / float(fps)
    for annotation in annotations:
        if annotation.correct is not False:
            continue
        for element in annotation.elements:
            attributes = {k.lower(): v for k, v in element.attributes.items()}
            if "error" not in element.track.lower() or attributes.get("type", "").strip().lower() in ("", "none"):
                continue
            mask |= (times >= element.start) & (times < element.end)
            for part in _doctor_parts(attributes.get("bodypart", ""), parts, mapping):
                if part not in found:
                    found.append(part)
    return {"label": annotated_label(annotations), "parts": found, "mask": mask}
