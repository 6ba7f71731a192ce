"""Tolerant parsing of KERAAL file names.

The samples are named ``G3-Kinect-CTK-P1T1-Unknown-C-0.txt`` (group, modality,
exercise, participant+trial, site, label, recording id) and, for the annotations,
``G1A-CTK-R1-Brest-022.anvil`` (group, exercise, subject, site, recording id).
The dataset's readme documents two other patterns,
``G3_Modality_Exercise_ParticipantTrial_label_Recording`` and
``GroupId-Modality-ExerciseName-SubjectId-RecordingId``; all of them are read
here by classifying each ``-`` or ``_`` separated token by its shape, so the
order of the tokens does not matter. A token that fits no field is kept in
``"unparsed"``; a field that is absent is ``None``; nothing raises.

The Poppy programs (``cacheTeteKine.json``, ``etirementLatGT.json``,
``rotationTroncGRev.json``) are named after the exercise in French; their
exercise code is recognised from the prefix.
"""
from __future__ import annotations

import logging
import os
import re
from pathlib import PurePath
from typing import Any, Callable, Sequence

__all__ = ["MODALITIES", "EXERCISES", "name_words", "parse_keraal_name", "of_exercise", "said_incorrect", "correct_only"]

log = logging.getLogger("rehabgp.data")

#: modality codes of the file names, and the long names they may be written as
MODALITIES = {
    "kinect": "Kinect", "vicon": "Vicon",
    "op": "OP", "openpose": "OP",
    "bp": "BP", "blazepose": "BP",
    "ap": "AP", "alphapose": "AP",
}
#: exercise codes: hiding the face, lateral stretch, trunk rotation
EXERCISES = {"CTK": "hiding the face", "ELK": "lateral stretch", "RTK": "trunk rotation"}
_PROGRAM_PREFIXES = {"cachetete": "CTK", "etirementlat": "ELK", "rotationtronc": "RTK"}

_GROUP = re.compile(r"^G(\d+)([AB]?)$", re.IGNORECASE)
_PARTICIPANT_TRIAL = re.compile(r"^P(\d+)T(\d+)$", re.IGNORECASE)
_SUBJECT = re.compile(r"^([A-Z])(\d+)$", re.IGNORECASE)
_ERROR = re.compile(r"^E(\d+)(?:B(\d+))?$", re.IGNORECASE)
_NUMBER = re.compile(r"^\d+$")
_WORD = re.compile(r"^[A-Za-z][A-Za-z]+$")
_UNKNOWN = {"unknown", "na", "none"}

_KEYS = ("group", "modality", "exercise", "participant", "trial", "site", "label", "error",
         "error_type", "body_part", "recording")


def _stem_and_extension(name: str) -> tuple[str, str | None]:
    suffix = PurePath(name).suffix
    if len(suffix) > 1 and suffix[1:].isalnum() and not suffix[1:].isdigit():
        return name[: -len(suffix)], suffix[1:].lower()
    return name, None


def name_words(name: str) -> list[str]:
    """The words of a file name's stem (its extension off), split at ``-``, ``_`` and spaces, as written."""
    return [t for t in re.split(r"[-_\s]+", _stem_and_extension(name)[0]) if t]


def parse_keraal_name(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The fields of a KERAAL file name; unknown or absent fields are ``None``.

    :param path: a file path or name.
    :returns: ``{"group", "modality", "exercise", "participant", "trial", "site",
        "label", "error", "error_type", "body_part", "recording", "extension",
        "unparsed", "raw"}``. ``label`` is ``"correct"`` for ``C`` and the error code
        (e.g. ``"E1B1"``) otherwise; ``error`` is that code or ``None`` for a correct
        recording; ``error_type``/``body_part`` are its ``E``/``B`` halves; ids stay
        strings as written (``"P1"``, ``"T1"``, ``"022"``); a site written ``Unknown``
        is ``None``; ``raw`` is the file name as given.
    """
    try:
        name = PurePath(os.fspath(path)).name
    except TypeError:
        name = str(path)
    out: dict[str, Any] = {k: None for k in _KEYS}
    out["raw"] = name
    out["unparsed"] = []
    stem, ext = _stem_and_extension(name)
    out["extension"] = ext
    tokens = name_words(name)
    label_seen = False
    for i, token in enumerate(tokens):
        low = token.lower()
        upper = token.upper()
        if out["group"] is None and (m := _GROUP.match(token)):
            out["group"] = "G" + m.group(1) + m.group(2).upper()
        elif out["modality"] is None and low in MODALITIES:
            out["modality"] = MODALITIES[low]
        elif out["exercise"] is None and upper in EXERCISES:
            out["exercise"] = upper
        elif out["participant"] is None and (m := _PARTICIPANT_TRIAL.match(token)):
            out["participant"] = "P" + m.group(1)
            out["trial"] = "T" + m.group(2)
        elif not label_seen and token == "C":
            out["label"] = "correct"
            label_seen = True
        elif not label_seen and (m := _ERROR.match(token)):
            code = upper
            out["label"] = code
            out["error"] = code
            out["error_type"] = "E" + m.group(1)
            out["body_part"] = None if m.group(2) is None else "B" + m.group(2)
            label_seen = True
        elif out["participant"] is None and (m := _SUBJECT.match(token)):
            out["participant"] = m.group(1).upper() + m.group(2)
        elif _NUMBER.match(token) and i == len(tokens) - 1:
            out["recording"] = token
        elif low in _UNKNOWN:
            pass  # a field the dataset left unknown (the site of group 3)
        elif out["site"] is None and _WORD.match(token) and i > 0:
            out["site"] = token
        else:
            out["unparsed"].append(token)
    if out["exercise"] is None and len(tokens) <= 1:
        low = stem.lower()
        for prefix, code in _PROGRAM_PREFIXES.items():
            if low.startswith(prefix):
                out["exercise"] = code
                out["site"] = None
                out["unparsed"] = []
                break
    return out


def of_exercise(paths: Sequence[Any], exercise: str, option: str, say: Callable[[str], None] | None = None
                ) -> list[Any]:
    """The ``paths`` whose KERAAL-style name says ``exercise`` or no exercise; those of other exercises are left
    out, said in one line (a KERAAL folder holds every exercise), refused in one line where none is left.

    :param option: the command-line option that named them (``demos=PATH``), for the messages.
    :param say: where the note goes (default: a logging warning; the commands print it on stderr).
    """
    from rehabgp.errors import ConfigError

    said = {p: parse_keraal_name(p).get("exercise") for p in paths}
    others = [p for p in paths if said[p] not in (None, exercise)]
    if others and len(others) == len(paths):
        raise ConfigError(f"{option}: no recording of {exercise} (the file names say "
                          f"{sorted({str(said[p]) for p in paths})})")
    if others:
        (say or log.warning)(f"{option}: {len(others)} recording{'s' * (len(others) != 1)} of other exercises left "
                             f"out ({', '.join(sorted({str(said[p]) for p in others}))} by their names)")
    return [p for p in paths if p not in others]


def said_incorrect(path: Any) -> str | None:
    """What a file's name says is wrong with its movement, or ``None``: a KERAAL error code (``...-E1B1-0.txt``), the
    word ``incorrect``, or an error kind of the embedded default as ``rehabgp-samples`` names its files
    (``patient_CTK_arms_not_raised_0.txt``)."""
    from rehabgp.data.synthetic_exercises import ERRORS

    fields = parse_keraal_name(path)
    if fields.get("error"):
        return str(fields["error"])
    stem = "_" + re.sub(r"[-\s]+", "_", _stem_and_extension(str(fields["raw"]))[0].lower()) + "_"
    if "_incorrect_" in stem:
        return "incorrect"
    return next((kind for kinds in ERRORS.values() for kind in kinds if f"_{kind}_" in stem), None)


def correct_only(paths: Sequence[Any], option: str, say: Callable[[str], None] | None = None) -> list[Any]:
    """The ``paths`` whose name does not say the movement is incorrect (:func:`said_incorrect`); the others are left
    out, said in one line; refused in one line where none is left (demonstrations of an ideal must be correct).

    :param option: the command-line option that named them (``demos=PATH``), for the messages.
    """
    from rehabgp.errors import ConfigError

    said = {p: said_incorrect(p) for p in paths}
    wrong = [p for p in paths if said[p]]
    if wrong and len(wrong) == len(paths):
        raise ConfigError(f"{option}: every recording's name says it is incorrect "
                          f"({', '.join(sorted({str(said[p]) for p in wrong}))}): demonstrations of the ideal "
                          "movement must be correct ones")
    if wrong:
        (say or log.warning)(f"{option}: {len(wrong)} recording{'s' * (len(wrong) != 1)} whose name says an error "
                             f"left out ({', '.join(sorted({str(said[p]) for p in wrong}))})")
    return [p for p in paths if not said[p]]
