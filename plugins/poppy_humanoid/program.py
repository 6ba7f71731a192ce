"""KERAAL Poppy programs: ``exo`` sequences of ``mov`` keyframe files (:mod:`~rehabgp_plugins.poppy_humanoid.mov`).

An **exo** file (``poppyMovements/exo/*.json``) sequences movs: ``nb_fichiers``
and ``fichier1..N`` (unordered in the JSON, ordered here by their number), each
``{"namefile", "vitesse" (1-10), "pause" (seconds)}``, plus ``nb_temps``,
``description`` (audio cues by step) and ``instructions``.

**Timing assumption.** A mov played at speed ``vitesse`` spends
``0.2 * 2.2 / (0.2 * vitesse + 1)`` seconds per keyframe (0.22 s at vitesse 5):
:func:`keyframe_period`. In an exo, segment *i* starts at ``S_i``, its keyframe
*k* (of ``N_i``) is reached at ``S_i + k * period_i`` (the motors it commands
moving during the period, or the two periods of a 0.4 s part, before), the last
pose is held for ``pause_i`` seconds, and the next segment starts at
``S_i + N_i * period_i + pause_i``. The whole exo lasts the sum over its movs of
``N_i * period_i + pause_i``. The exo's
``nb_temps`` equals the sum of the movs' keyframes and pauses (each pause second
one step): the audio cues of ``description`` are placed on that step scale in
``metadata["cues"]``.
"""
from __future__ import annotations

import logging
import math
import os
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from rehabgp.data._common import read_json, to_number
from rehabgp.data.filenames import parse_keraal_name
from rehabgp.data.recording import Recording
from rehabgp.errors import DataError
from rehabgp_plugins.poppy_humanoid.mov import (RECORD_PERIOD, WRIST_IDS, _check_gaps, _check_vitesse, _fill,
                                                _initial_pose, _limits_report, _mov_table, _ramp_steps, _spec_motors,
                                                keyframe_period, load_mov, mov_from_json)

__all__ = ["WRIST_IDS", "RECORD_PERIOD", "keyframe_period", "load_mov", "load_exo", "mov_from_json",
           "exo_from_json"]

logger = logging.getLogger(__name__)

_MAX_PAUSE = 3600.0
_MAX_OUTPUT_FRAMES = 10_000_000
_EXO_KEY = re.compile(r"^fichier(\d+)$")


def _exo_entries(doc: Any, path: Any) -> list[tuple[int, str, float, float]]:
    if not isinstance(doc, dict):
        raise DataError(f"expected a JSON object with 'nb_fichiers' and 'fichier1'..'fichierN' (a Poppy exo "
                        f"file), got a JSON {type(doc).__name__}", path)
    entries = []
    for key, value in doc.items():
        m = _EXO_KEY.match(key)
        if not m:
            continue
        if not isinstance(value, dict):
            raise DataError("expected {'namefile', 'vitesse', 'pause'}", path, key)
        for field in ("namefile", "vitesse", "pause"):
            if field not in value:
                raise DataError(f"expected key {field!r} in {key}", path, f"{key}/{field}")
        name = value["namefile"]
        if not isinstance(name, str) or not name or "/" in name or "\\" in name or name.startswith("."):
            raise DataError(f"expected a mov file name without folders, got {name!r}", path, f"{key}/namefile")
        vitesse = _check_vitesse(value["vitesse"], path, f"{key}/vitesse")
        pause = to_number(value["pause"], path, f"{key}/pause", "a pause in seconds")
        if not 0 <= pause <= _MAX_PAUSE:
            raise DataError(f"expected a pause from 0 to {_MAX_PAUSE} seconds, got {pause:g}", path, f"{key}/pause")
        entries.append((int(m.group(1)), name, vitesse, pause))
    if not entries:
        hint = " (a mov file? use load_mov)" if any(k.isdigit() for k in doc) else ""
        raise DataError(f"expected keys 'fichier1'..'fichierN' of a Poppy exo file; the object has keys "
                        f"{list(doc)[:6]}{hint}", path, "fichier1")
    entries.sort()
    numbers = [e[0] for e in entries]
    if numbers != list(range(1, len(entries) + 1)):
        raise DataError(f"expected fichier1..fichier{len(entries)}, got {['fichier%d' % n for n in numbers]}",
                        path, "fichier")
    nb = doc.get("nb_fichiers")
    if nb is not None and nb != len(entries):
        raise DataError(f"nb_fichiers says {nb!r} but the file lists {len(entries)} fichierN entries", path,
                        "nb_fichiers")
    return entries


def _cue_times(doc: dict, segments: list[dict]) -> list[dict]:
    description = doc.get("description")
    if not isinstance(description, dict):
        return []
    # step scale: each keyframe is one step, each pause second one step
    starts: list[float] = []
    for seg in segments:
        starts.extend(seg["start"] + k * seg["keyframe_period"] for k in range(seg["keyframes"]))
        motion_end = seg["motion_end"]
        starts.extend(motion_end + q for q in range(int(round(seg["pause"]))))
    cues = []
    for step, sound in description.items():
        try:
            s = int(step)
        except ValueError:
            continue
        if starts and 0 <= s:
            cues.append({"step": s, "time": starts[min(s, len(starts) - 1)], "file": sound})
    return sorted(cues, key=lambda c: c["step"])


def exo_from_json(doc: Any, path: str | os.PathLike, mov_dir: str | os.PathLike | None = None, fps: float = 30.0,
                  motors: Sequence[str] | None = None, gaps: str = "ramp",
                  initial: Mapping[str, float] | None = None) -> Recording:
    """A robot :class:`Recording` from a parsed exo document (see :func:`load_exo`)."""
    _check_gaps(gaps)
    fps = float(fps)
    if not (math.isfinite(fps) and fps > 0):
        raise DataError(f"fps must be a positive number, got {fps}")
    entries = _exo_entries(doc, path)
    folder = Path(path).resolve().parent.parent / "mov" if mov_dir is None else Path(mov_dir)
    names, id_to_motor, limits = _spec_motors(motors)
    motor_ids = {m: i for i, m in id_to_motor.items()}
    tables, facts_list = [], []
    cache: dict[Path, tuple[np.ndarray, dict]] = {}
    for number, name, _, _ in entries:
        mov_path = folder / (name if name.endswith(".json") else name + ".json")
        if mov_path not in cache:
            if not mov_path.is_file():
                raise DataError(f"the mov file {name!r} is not in {folder}", path, f"fichier{number}/namefile")
            cache[mov_path] = _mov_table(read_json(mov_path), mov_path, names, id_to_motor)
        table, facts = cache[mov_path]
        tables.append(table)
        facts_list.append(facts)
    pose = _initial_pose(tables, names, initial, path)
    knot_t: list[np.ndarray] = [np.zeros(1)]
    knot_v: list[np.ndarray] = [pose[None, :]]
    segments = []
    start = 0.0
    for (number, name, vitesse, pause), table, facts in zip(entries, tables, facts_list):
        period = keyframe_period(vitesse)
        n = table.shape[0]
        times = start + period * np.arange(1, n + 1, dtype=np.float64)
        ramps = _ramp_steps(names, motor_ids, facts.get("part_speed", {})) * period
        filled = _fill(times, table, pose, start, gaps, ramps)
        motion_end = start + n * period
        end = motion_end + pause
        knot_t.append(times)
        knot_v.append(filled)
        pose = filled[-1]
        if pause > 0:
            knot_t.append(np.array([end]))
            knot_v.append(pose[None, :])
        segments.append({"name": name, "fichier": number, "start": start, "motion_end": motion_end, "end": end,
                         "vitesse": vitesse, "pause": pause, "keyframes": n, "keyframe_period": period,
                         "skipped_wrist_ids": facts["skipped_wrist_ids"]})
        start = end
    duration = start
    t_all = np.concatenate(knot_t)
    v_all = np.concatenate(knot_v)
    if duration * fps > _MAX_OUTPUT_FRAMES:
        raise DataError(f"a {duration:g} s program at {fps:g} frames per second is more than "
                        f"{_MAX_OUTPUT_FRAMES} frames", path)
    n_out = int(math.floor(duration * fps + 1e-9)) + 1
    grid = np.arange(n_out) / fps
    frames = np.stack([np.interp(grid, t_all, v_all[:, j]) for j in range(len(names))], axis=1)
    meta: dict[str, Any] = {"source": str(path), "modality": "poppy_exo", "name": Path(path).stem,
                            "segments": segments, "duration": duration, "mov_dir": str(folder)}
    exercise = parse_keraal_name(path).get("exercise")
    if exercise:
        meta["exercise"] = exercise
    if isinstance(doc.get("instructions"), list):
        meta["instructions"] = [str(x) for x in doc["instructions"]]
    if isinstance(doc.get("nb_temps"), int):
        meta["nb_temps"] = doc["nb_temps"]
    meta["cues"] = _cue_times(doc, segments)
    meta["outside_limits"] = _limits_report(frames, names, limits)
    return Recording(frames, fps, names, kind="robot", metadata=meta)


def load_exo(path: str | os.PathLike, mov_dir: str | os.PathLike | None = None, fps: float = 30.0,
             motors: Sequence[str] | None = None, gaps: str = "ramp",
             initial: Mapping[str, float] | None = None) -> Recording:
    """Assemble an exo file's movs into one timed trajectory sampled at ``fps`` (linear interpolation).

    :param path: the exo file.
    :param mov_dir: folder of the mov files (default: ``../mov`` beside the exo's folder).
    :param fps: output frame rate.
    :param motors: motor names (default: the 15 of ``poppy_humanoid`` with the head).
    :param gaps: how a motor moves between keyframes that skip it (see :func:`load_mov`).
    :param initial: angles of motors the program never commands (default 0, with a warning).
    :returns: a robot recording; ``metadata["segments"]`` lists each mov's ``name``, ``start``,
        ``motion_end`` and ``end`` (seconds), ``vitesse``, ``pause`` and ``keyframes``;
        ``metadata["duration"]`` is the exact program length (the last frame is at or just
        before it).
    :raises DataError: a malformed exo, a missing mov (naming its ``fichierN``), a bad mov.
    """
    return exo_from_json(read_json(path), path, mov_dir, fps, motors, gaps, initial)
