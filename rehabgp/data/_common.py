"""Helpers shared by the file loaders: reading, number checks, and the skeleton finishing step.

Private to :mod:`rehabgp.data`; every failure is a :class:`~rehabgp.errors.DataError`.
"""
from __future__ import annotations

import json
import logging
import math
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from rehabgp.data.filenames import parse_keraal_name
from rehabgp.data.recording import Recording
from rehabgp.data.repair import missing_mask, repair_gaps
from rehabgp.errors import DataError

__all__ = ["read_bytes", "read_text", "read_json", "to_number", "name_metadata", "parse_row", "read_rows",
           "pose_frames", "check_aspect", "finish_skeleton"]

logger = logging.getLogger("rehabgp.data")

PathLike = str | os.PathLike


def read_bytes(path: PathLike) -> bytes:
    """The file's bytes; a missing or unreadable file is a :class:`DataError`."""
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise DataError("file not found", path) from None
    except OSError as exc:
        raise DataError(f"cannot read the file: {exc.strerror or exc}", path) from None


def read_text(path: PathLike) -> str:
    """The file decoded as UTF-8 (a BOM is dropped); other bytes are a :class:`DataError`."""
    data = read_bytes(path)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise DataError(f"expected a UTF-8/ASCII text file, found undecodable bytes at offset {exc.start}",
                        path) from None


def read_json(path: PathLike) -> Any:
    """The parsed JSON document; invalid JSON is a :class:`DataError` naming the line."""
    text = read_text(path)
    if not text.strip():
        raise DataError("empty file: expected a JSON document", path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"invalid JSON: {exc.msg} (column {exc.colno})", path, f"line {exc.lineno}") from None
    except (ValueError, RecursionError) as exc:
        raise DataError(f"invalid JSON: {exc}", path) from None


def to_number(value: Any, path: PathLike | None, where: object, what: str = "a number") -> float:
    """``value`` as a finite float, else a :class:`DataError` saying ``what`` was expected."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DataError(f"expected {what}, got {_show(value)}", path, where)
    try:
        out = float(value)
    except OverflowError:
        raise DataError(f"expected {what}, got a number too large for a float", path, where) from None
    if not math.isfinite(out):
        raise DataError(f"expected {what}, got {out}", path, where)
    return out


def _show(value: Any) -> str:
    text = json.dumps(value) if isinstance(value, (str, list, dict, bool)) or value is None else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def name_metadata(path: PathLike, modality: str) -> dict[str, Any]:
    """``source``, ``modality`` and the fields the file name gives (those it gives)."""
    meta: dict[str, Any] = {"source": str(path), "modality": modality}
    fields = parse_keraal_name(path)
    for key in ("group", "exercise", "participant", "trial", "site", "label", "error", "recording"):
        if fields.get(key) is not None:
            meta[key] = fields[key]
    return meta


def parse_row(line: str, allowed: dict[int, str], source: PathLike | None = None,
              lineno: int | None = None) -> np.ndarray:
    """One whitespace-separated line of numbers whose count is one of ``allowed``.

    :param allowed: ``{count: description}``, e.g. ``{175: "25 joints x x y z qx qy qz qw"}``.
    """
    where = None if lineno is None else f"line {lineno}"
    tokens = line.split()
    n = len(tokens)
    if n not in allowed:
        expected = " or ".join(f"{k} values ({d})" for k, d in allowed.items())
        raise DataError(f"expected {expected}, got {n}", source, where)
    values = np.empty(n, dtype=np.float64)
    for i, token in enumerate(tokens):
        try:
            values[i] = float(token)
        except ValueError:
            shown = token if len(token) <= 20 else token[:17] + "..."
            raise DataError(f"expected a number as value {i + 1}, got {shown!r}", source, where) from None
    return values


def read_rows(path: PathLike, allowed: dict[int, str]) -> np.ndarray:
    """A text table of one frame per line, all lines of the same allowed width: ``(T, n)``.

    Trailing blank lines are ignored; an empty file, a blank line inside the table, a line
    of another width, a non-numeric value, or a truncated last line (no final newline and
    fewer values) raise a :class:`DataError` naming the file and the line.
    """
    text = read_text(path)
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        first = next(iter(allowed.items()))
        raise DataError(f"empty file: expected one line per frame of {first[0]} values ({first[1]})", path)
    rows = []
    width = None
    for i, line in enumerate(lines, start=1):
        if not line.strip():
            raise DataError("blank line inside the file: expected one line per frame", path, f"line {i}")
        try:
            row = parse_row(line, allowed, path, i)
        except DataError as exc:
            if width is not None and i == len(lines) and not text.endswith(("\n", "\r")) \
                    and len(line.split()) <= width:
                raise DataError(f"truncated last line: expected {width} values like the lines before, "
                                f"got {len(line.split())} ({exc.reason})", path, f"line {i}") from None
            raise
        if width is None:
            width = row.size
        elif row.size != width:
            raise DataError(f"expected {width} values like the lines before, got {row.size}", path, f"line {i}")
        rows.append(row)
    return np.stack(rows)


def pose_frames(doc: Any, path: PathLike, joints: Sequence[str], dims: int, what: str) -> np.ndarray:
    """``(T, J, dims)`` coordinates from ``{"positions": {frame: {joint: [coords]}}}`` (NaN where absent).

    Frame keys are video frame numbers (``"1.0"``, ``"2"``...); frames absent between the
    first and the last are all-NaN frames, like frames with no detection.

    :param what: the format's name for messages (e.g. ``"BlazePose"``).
    """
    if not isinstance(doc, dict):
        raise DataError(f"expected a JSON object with key 'positions' ({what} frame -> joint -> "
                        f"{dims} coordinates), got a JSON {type(doc).__name__}", path)
    if "positions" not in doc:
        keys = list(doc)[:5]
        raise DataError(f"expected key 'positions' ({what} frame -> joint -> {dims} coordinates); "
                        f"the object has keys {keys}", path, "positions")
    positions = doc["positions"]
    if not isinstance(positions, dict) or not positions:
        raise DataError("expected 'positions' to be a non-empty object of frames", path, "positions")
    numbers = []
    for key in positions:
        try:
            value = float(key)
        except ValueError:
            value = float("nan")
        if not math.isfinite(value) or value != int(value) or abs(value) > 1e9:
            raise DataError(f"expected a frame number as key, got {_show(key)}", path, f"positions/{key}")
        numbers.append(int(value))
    if len(set(numbers)) != len(numbers):
        raise DataError("duplicate frame numbers", path, "positions")
    first, last = min(numbers), max(numbers)
    if last - first + 1 > max(4 * len(numbers), len(numbers) + 1000):
        raise DataError(f"frame numbers {first}..{last} for {len(numbers)} frames: too sparse to be a "
                        f"frame sequence", path, "positions")
    index = {name: j for j, name in enumerate(joints)}
    out = np.full((last - first + 1, len(joints), dims), np.nan)
    for number, (key, frame) in zip(numbers, positions.items()):
        where = f"positions/{key}"
        if not isinstance(frame, dict):
            raise DataError(f"expected frame {key!r} to map joint names to coordinates, got "
                            f"{_show(frame)}", path, where)
        for joint, coords in frame.items():
            if joint not in index:
                raise DataError(f"unknown {what} joint {_show(joint)}; expected one of {list(joints)}",
                                path, f"{where}/{joint}")
            if not isinstance(coords, list) or len(coords) != dims:
                raise DataError(f"expected {dims} coordinates, got {_show(coords)}", path, f"{where}/{joint}")
            for d, c in enumerate(coords):
                if c is None:
                    continue  # undetected: stays NaN
                out[number - first, index[joint], d] = to_number(c, path, f"{where}/{joint}",
                                                                 "a number (coordinate)")
    return out


def check_aspect(aspect: Any) -> float:
    """A positive finite image aspect ratio (width / height), else a :class:`DataError`."""
    value = to_number(aspect, None, "aspect", "a positive aspect ratio (width / height)")
    if value <= 0:
        raise DataError(f"expected a positive aspect ratio (width / height), got {value:g}", where="aspect")
    return value


def finish_skeleton(frames: np.ndarray, names: Sequence[str], fps: float, path: PathLike,
                    metadata: dict[str, Any], repair: bool = True, max_gap: int = 15,
                    min_frames: int = 10, orientations: np.ndarray | None = None,
                    joints: Sequence[str] | None = None) -> Recording:
    """Select joints, repair untracked ones, refuse too-short sequences, build the :class:`Recording`.

    Joints never tracked in the whole recording are dropped (and listed in
    ``metadata["repair"]["dropped_joints"]``): interpolation cannot fill them and
    keeping them would make every frame unusable. The repair report (a dict) goes to
    ``metadata["repair"]`` and, when anything was missing, to a logging warning.

    :param frames: ``(T, J, 3)`` positions, NaN or all-zero where untracked.
    :param joints: keep only these joints (in this order) before repairing.
    """
    frames = np.asarray(frames, dtype=np.float64)
    names = list(names)
    if joints is not None:
        unknown = [j for j in joints if j not in names]
        if unknown:
            raise DataError(f"no joints {unknown} in this file; it has {names}", path)
        idx = [names.index(j) for j in joints]
        frames = frames[:, idx]
        orientations = None if orientations is None else orientations[:, idx]
        names = list(joints)
    n_frames = frames.shape[0]
    if n_frames < min_frames:
        raise DataError(f"{n_frames} frames; need at least {min_frames}", path)
    mask = missing_mask(frames)
    report: dict[str, Any] = {"n_missing": int(mask.sum()), "n_repaired": 0, "n_frames_dropped": 0,
                              "dropped_joints": [], "n_frames_read": int(n_frames)}
    if repair and mask.any():
        never = np.flatnonzero(mask.all(axis=0))
        if never.size:
            report["dropped_joints"] = [names[j] for j in never]
            report["n_missing"] -= int(never.size * n_frames)
            keep_j = np.flatnonzero(~mask.all(axis=0))
            if keep_j.size == 0:
                raise DataError("no joint is tracked in any frame", path)
            frames = frames[:, keep_j]
            orientations = None if orientations is None else orientations[:, keep_j]
            names = [names[j] for j in keep_j]
        frames, kept, rep = repair_gaps(frames, max_gap=max_gap, min_frames=min_frames, source=str(path))
        report["n_repaired"] = rep.n_repaired
        report["n_frames_dropped"] = rep.n_frames_dropped
        if orientations is not None:
            orientations = orientations[kept]
        if rep.n_frames_dropped:
            dropped = np.setdiff1d(np.arange(n_frames), kept)
            report["dropped_frames"] = [int(i) for i in dropped]
            metadata = dict(metadata, source_frames=[int(i) for i in kept], source_n_frames=int(n_frames))
    if report["n_missing"] or report["dropped_joints"]:
        never = report["dropped_joints"]
        logger.warning("%s: %d missing joint samples (untracked or NaN), %d interpolated, %d frames dropped%s",
                       path, report["n_missing"], report["n_repaired"], report["n_frames_dropped"],
                       f", never-tracked joints dropped: {never}" if never else "")
    metadata = dict(metadata)
    metadata["repair"] = report
    return Recording(frames, float(fps), names, kind="skeleton", metadata=metadata, orientations=orientations)
