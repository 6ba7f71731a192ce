"""KERAAL Poppy movements: ``mov`` keyframe files.

A **mov** file (``poppyMovements/mov/*.json``) maps keyframe numbers ``"1".."N"``
to ``{Dynamixel id (string): degrees}``, plus ``nb_temps`` (N), a per-part
``speed`` dict (``bras_gauche``, ``bras_droit``, ``colonne``, ``tete``: 0.2 or
0.4) and sometimes ``parties``. Ids 31-35 are abs_y abs_x abs_z bust_y bust_x,
36-37 head_z head_y, 41-44 l_shoulder_y l_shoulder_x l_arm_z l_elbow_y, 51-54 the
same on the right; 45-46 and 55-56 are wrist motors Poppy Humanoid lacks: they
are skipped, with one warning per file. Motor names come from the
``poppy_humanoid`` robot spec's ``ids``.

Keyframes are sparse: a keyframe lists only the motors commanded at that step,
and some numbers are absent. The keyframe *number* is the time step: keyframes
were recorded every 0.2 s, and a part whose ``speed`` is 0.4 was recorded every
second step (``colonne`` appears in every other keyframe of ``cacheTeteInspi``,
and its keyframes 19, 21, 23, where only the arms would have been commanded, are
absent). A command is reached at its keyframe, the motor moving to it during the
part's ``speed`` window before (``speed / 0.2`` keyframes: 1 or 2) and holding
its previous value otherwise (``gaps="ramp"``, the default); ``gaps="linear"``
interpolates linearly between a motor's consecutive commands, however far apart;
``gaps="hold"`` keeps the previous command until the next one. Before its first
command in a program a motor is assumed to be at its first commanded value; a
motor the program never commands takes ``initial[motor]``, else 0 degrees, with
a logging warning.

**Timing assumption.** A mov played at speed ``vitesse`` spends ``0.2 * 2.2 / (0.2 * vitesse + 1)`` seconds per
keyframe (0.22 s at vitesse 5): :func:`keyframe_period`. Exo files, which sequence movs:
:mod:`rehabgp_plugins.poppy_humanoid.program`.
"""
from __future__ import annotations

import logging
import math
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from rehabgp.data._common import read_json, to_number
from rehabgp.data.filenames import parse_keraal_name
from rehabgp.data.recording import Recording
from rehabgp.errors import DataError

__all__ = ["WRIST_IDS", "RECORD_PERIOD", "keyframe_period", "load_mov", "mov_from_json"]

# one logger for the robot's programs, mov and exo files alike (users silence or raise it by that name)
logger = logging.getLogger("rehabgp_plugins.poppy_humanoid.program")

#: Dynamixel ids of the KERAAL robot's wrists, which Poppy Humanoid lacks
WRIST_IDS = frozenset({45, 46, 55, 56})
#: seconds between recorded keyframes
RECORD_PERIOD = 0.2
_MAX_KEYFRAME = 100_000


def keyframe_period(vitesse: float) -> float:
    """Seconds per keyframe when played at ``vitesse`` (1-10): ``0.2 * 2.2 / (0.2 * vitesse + 1)``."""
    return RECORD_PERIOD * 2.2 / (RECORD_PERIOD * vitesse + 1.0)


def _check_vitesse(value: Any, path: Any, where: str) -> float:
    v = to_number(value, path, where, "a speed (vitesse) from 1 to 10")
    if not 1.0 <= v <= 10.0:
        raise DataError(f"expected a speed (vitesse) from 1 to 10, got {v:g}", path, where)
    return v


def _spec_motors(motors: Sequence[str] | None) -> tuple[list[str], dict[int, str], dict[str, tuple[float, float]]]:
    from rehabgp.robots import load_robot  # imported late: the registry reads entry points

    spec = load_robot("poppy_humanoid", head=True)
    names = list(spec.motor_names) if motors is None else list(motors)
    unknown = [m for m in names if m not in spec.ids]
    if unknown:
        raise DataError(f"poppy_humanoid has no motors {unknown}; it has {sorted(spec.ids)}")
    return names, spec.id_to_motor, dict(spec.limits)


def _mov_table(doc: Any, path: Any, motors: list[str], id_to_motor: dict[int, str]) -> tuple[np.ndarray, dict]:
    """``(N, M)`` commanded angles (NaN where a keyframe does not command a motor) and facts."""
    if not isinstance(doc, dict):
        raise DataError(f"expected a JSON object of keyframes '1'..'N' (a Poppy mov file), got a JSON "
                        f"{type(doc).__name__}", path)
    frames: dict[int, dict] = {}
    for key, value in doc.items():
        if key.isdigit():
            number = int(key)
            if not 1 <= number <= _MAX_KEYFRAME:
                raise DataError(f"expected keyframe numbers from 1 to {_MAX_KEYFRAME}, got {key}", path,
                                f"keyframe {key}")
            if not isinstance(value, dict):
                raise DataError(f"expected keyframe {key} to map motor ids to degrees, got a JSON "
                                f"{type(value).__name__}", path, f"keyframe {key}")
            frames[number] = value
    if not frames:
        hint = " (an exo file? use load_exo)" if "nb_fichiers" in doc or doc.get("type") == "exo" else ""
        raise DataError(f"expected keyframes '1'..'N' of a Poppy mov file; the object has keys "
                        f"{list(doc)[:6]}{hint}", path, "keyframes")
    n = max(frames)
    column = {m: j for j, m in enumerate(motors)}
    table = np.full((n, len(motors)), np.nan)
    wrists: set[int] = set()
    ignored: set[str] = set()
    for number in sorted(frames):
        for key, value in frames[number].items():
            where = f"keyframe {number}, motor id {key}"
            try:
                motor_id = int(key)
            except ValueError:
                raise DataError(f"expected a Dynamixel motor id, got {key!r}", path, where) from None
            if motor_id in WRIST_IDS:
                to_number(value, path, where, "an angle in degrees")
                wrists.add(motor_id)
                continue
            if motor_id not in id_to_motor:
                raise DataError(f"unknown motor id {motor_id}: Poppy Humanoid's ids are "
                                f"{sorted(id_to_motor)} (and the wrists {sorted(WRIST_IDS)}, skipped)",
                                path, where)
            angle = to_number(value, path, where, "an angle in degrees")
            motor = id_to_motor[motor_id]
            if motor in column:
                table[number - 1, column[motor]] = angle
            else:
                ignored.add(motor)
    if wrists:
        logger.warning("%s: skipped wrist motors %s (Poppy Humanoid has no wrists)", path, sorted(wrists))
    facts: dict[str, Any] = {"keyframes": n, "skipped_wrist_ids": sorted(wrists), "ignored_motors": sorted(ignored)}
    speed = doc.get("speed")
    if isinstance(speed, dict):
        facts["part_speed"] = {str(k): v for k, v in speed.items() if isinstance(v, (int, float))}
    nb = doc.get("nb_temps")
    if isinstance(nb, int) and not isinstance(nb, bool):
        facts["nb_temps"] = nb
    return table, facts


def _fill(times: np.ndarray, table: np.ndarray, start: np.ndarray | None, start_time: float, gaps: str,
          ramps: np.ndarray) -> np.ndarray:
    """Fill the NaNs of ``table`` (rows at ``times``) per column from the commands it holds.

    :param start: the pose at ``start_time`` (the value before a column's first command);
        without it, a column starts at its first command.
    :param ramps: per column, how long (in ``times`` units) a motor takes to reach a command
        (``gaps="ramp"``).
    """
    out = np.full(table.shape, np.nan)
    for j in range(table.shape[1]):
        col = table[:, j]
        known = ~np.isnan(col)
        t_c, v_c = times[known], col[known]
        if t_c.size == 0 and start is None:
            continue
        if start is not None:
            t_k, v_k = [start_time], [float(start[j])]
        else:
            t_k, v_k = [float(t_c[0]) - 1.0], [float(v_c[0])]
        if gaps == "hold":
            t_all = np.concatenate([t_k, t_c])
            v_all = np.concatenate([v_k, v_c])
            idx = np.searchsorted(t_all, times, side="right") - 1
            out[:, j] = v_all[np.clip(idx, 0, None)]
            continue
        for t, v in zip(t_c, v_c):
            if gaps == "ramp":
                ramp_start = max(float(t) - float(ramps[j]), t_k[-1])
                if ramp_start > t_k[-1]:
                    t_k.append(ramp_start)
                    v_k.append(v_k[-1])
            t_k.append(float(t))
            v_k.append(float(v))
        out[:, j] = np.interp(times, t_k, v_k)
    return out


_PART_OF_ID = {3: "colonne", 4: "bras_gauche", 5: "bras_droit"}


def _ramp_steps(motors: list[str], motor_ids: dict[str, int], part_speed: Mapping[str, float]) -> np.ndarray:
    """Keyframes each motor takes to reach a command: its part's ``speed`` / 0.2 (at least 1)."""
    steps = np.ones(len(motors))
    for j, m in enumerate(motors):
        motor_id = motor_ids[m]
        part = "tete" if motor_id in (36, 37) else _PART_OF_ID.get(motor_id // 10)
        speed = part_speed.get(part) if part else None
        if isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0:
            steps[j] = max(1.0, round(speed / RECORD_PERIOD))
    return steps


def _initial_pose(tables: list[np.ndarray], motors: list[str], initial: Mapping[str, float] | None,
                  path: Any) -> np.ndarray:
    """Per motor: its first commanded value in the program, else ``initial`` or 0 (warned)."""
    pose = np.full(len(motors), np.nan)
    for table in tables:
        for j in range(len(motors)):
            if np.isnan(pose[j]):
                known = np.flatnonzero(~np.isnan(table[:, j]))
                if known.size:
                    pose[j] = table[known[0], j]
    never = [motors[j] for j in range(len(motors)) if np.isnan(pose[j])]
    if never:
        initial = dict(initial or {})
        for j, m in enumerate(motors):
            if m in never:
                pose[j] = float(initial.get(m, 0.0))
        unset = [m for m in never if m not in initial]
        if unset:
            logger.warning("%s: motors %s are never commanded; holding them at 0 degrees", path, unset)
    return pose


def _limits_report(frames: np.ndarray, motors: list[str], limits: dict[str, tuple[float, float]]) -> dict:
    report = {}
    for j, m in enumerate(motors):
        lo, hi = float(np.min(frames[:, j])), float(np.max(frames[:, j]))
        low, high = limits[m]
        if lo < low - 1e-9 or hi > high + 1e-9:
            report[m] = {"range": [lo, hi], "limits": [float(low), float(high)]}
    if report:
        logger.info("angles outside the poppy_humanoid limits: %s", report)
    return report


def _check_gaps(gaps: str) -> None:
    if gaps not in ("ramp", "linear", "hold"):
        raise DataError(f"gaps must be 'ramp', 'linear' or 'hold', got {gaps!r}")


def mov_from_json(doc: Any, path: str | os.PathLike, motors: Sequence[str] | None = None, vitesse: float = 5,
                  gaps: str = "ramp", initial: Mapping[str, float] | None = None) -> Recording:
    """A robot :class:`Recording` from a parsed mov document (see :func:`load_mov`)."""
    _check_gaps(gaps)
    v = _check_vitesse(vitesse, path, "vitesse")
    names, id_to_motor, limits = _spec_motors(motors)
    motor_ids = {m: i for i, m in id_to_motor.items()}
    table, facts = _mov_table(doc, path, names, id_to_motor)
    times = np.arange(1, table.shape[0] + 1, dtype=np.float64)
    pose0 = _initial_pose([table], names, initial, path)
    ramps = _ramp_steps(names, motor_ids, facts.get("part_speed", {}))
    frames = _fill(times, table, None, 0.0, gaps, ramps)  # before a motor's first command: that command's value
    frames = np.where(np.isnan(frames), pose0[None, :], frames)  # never commanded: ``initial`` or 0
    period = keyframe_period(v)
    meta: dict[str, Any] = {"source": str(path), "modality": "poppy_mov", "name": Path(path).stem,
                            "vitesse": v, "keyframe_period": period, **facts}
    exercise = parse_keraal_name(path).get("exercise")
    if exercise:
        meta["exercise"] = exercise
    meta["outside_limits"] = _limits_report(frames, names, limits)
    return Recording(frames, 1.0 / period, names, kind="robot", metadata=meta)


def load_mov(path: str | os.PathLike, motors: Sequence[str] | None = None, vitesse: float = 5,
             gaps: str = "ramp", initial: Mapping[str, float] | None = None) -> Recording:
    """Load a mov file: one frame per keyframe number, at ``fps = 1 / keyframe_period(vitesse)``.

    Frame ``i`` is the pose reached at keyframe ``i + 1`` (absent numbers included).

    :param path: the mov file.
    :param motors: motor names (default: the 15 of ``poppy_humanoid`` with the head); the
        program's other Poppy motors are ignored (``metadata["ignored_motors"]``).
    :param vitesse: the playing speed, 1-10 (5: 0.22 s per keyframe).
    :param gaps: how a motor moves between the keyframes that command it: ``"ramp"`` (hold, then
        move during its part's ``speed`` window), ``"linear"`` (between consecutive commands) or
        ``"hold"`` (keep the last command).
    :param initial: angles of motors the file never commands (default 0, with a warning).
    :raises DataError: an unknown motor id (naming the file, keyframe and id), a non-numeric
        angle, a file that is no mov.
    """
    return mov_from_json(read_json(path), path, motors, vitesse, gaps, initial)
