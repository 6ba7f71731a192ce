"""A paired training set described by a CSV manifest.

The manifest has a header line and one row per sequence::

    sequence,exercise,role,label,human,robot[,split][,subject]
    ctk-1,CTK,therapist,correct,kinect/G3-Kinect-CTK-P1T1-Unknown-C-0.txt,exo/cacheTeteKine.json
    ctk-p1,CTK,patient,correct,kinect/patient-ctk.txt,

* ``sequence``: a unique name;
* ``exercise``: the exercise code (``CTK``, ``ELK``, ``RTK`` or any other name);
* ``role``: ``therapist`` or ``patient``;
* ``label``: ``correct`` or the name of an error (e.g. ``E1B1``);
* ``human``: the human recording, any format :func:`rehabgp.data.load_recording` reads
  (Kinect, Vicon, BlazePose, OpenPose);
* ``robot``: its robot counterpart, a pypot Move JSON or a KERAAL Poppy ``mov`` or
  ``exo`` program, or empty (a sequence with no robot side is never trained on);
* ``split`` (optional column): ``train`` or ``test``; empty or absent: ``train`` for
  therapist rows, ``test`` for patient rows;
* ``subject`` (optional column): the participant (default: from a KERAAL file name).

Paths are relative to the manifest's folder (or absolute; ``~`` is expanded). Other
columns are kept in :attr:`PairedSequence.extra <rehabgp.data.datasets.PairedSequence>`.
Blank lines and lines whose first cell starts with ``#`` are skipped.

Human and robot sequences of unequal length are time-aligned when loaded
(:func:`rehabgp.data.pairing.align_pair`): ``alignment="resample"`` (time
normalisation; right when both were recorded together) or ``"dtw"`` (DTW between the
human retargeted to the robot's motors and the robot's angles; right when a human
imitated a robot program at their own pace).

**The ideal robot motion of an exercise** (:meth:`ManifestSource.ideal_robot`) is the
robot file of the exercise's first ``correct`` therapist row that has one, loaded as it
is (not aligned to any human).

**Validation.** The manifest is read and checked on first use (when the sources'
sequences or exercises are first asked for, so that the error reaches the command line
as it is): a missing column, an unknown role or split, an empty required cell, a row of
the wrong width, a duplicate sequence name, or a row naming a file that does not exist
raise a :class:`~rehabgp.errors.DataError` naming the manifest, the line and the path.
A file that exists but is malformed raises its loader's error (naming that file and its
line or key), with the manifest line added to the message.
"""
from __future__ import annotations

import csv
import io
import logging
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rehabgp.data._common import read_text
from rehabgp.data.datasets import PairedSequence
from rehabgp.data.filenames import parse_keraal_name
from rehabgp.data.aligner import PairAligner
from rehabgp.data.pairing import load_robot_file, resolve_path
from rehabgp.data.recording import Recording
from rehabgp.errors import ConfigError, DataError

__all__ = ["REQUIRED_COLUMNS", "ROLES", "SPLITS", "ManifestRow", "read_manifest", "ManifestSource"]

log = logging.getLogger(__name__)

REQUIRED_COLUMNS = ("sequence", "exercise", "role", "label", "human", "robot")
OPTIONAL_COLUMNS = ("split", "subject")
ROLES = ("therapist", "patient")
SPLITS = ("train", "test")
_SKELETONS = ("kinect", "vicon", "blazepose", "openpose")


@dataclass
class ManifestRow:
    """One checked manifest row (paths resolved)."""

    line: int
    sequence: str
    exercise: str
    role: str
    label: str
    human: Path
    robot: Path | None
    split: str
    subject: str
    extra: dict[str, str] = field(default_factory=dict)


def read_manifest(path: str | os.PathLike) -> list[ManifestRow]:
    """The checked rows of a manifest file (files are checked to exist, not loaded).

    :raises DataError: naming the manifest, the line and the column or path at fault.
    """
    path = Path(path)
    if path.is_dir():
        raise DataError("expected a CSV manifest file, got a folder", path)
    text = read_text(path)
    base = path.resolve().parent
    reader = csv.reader(io.StringIO(text, newline=""))
    header: list[str] | None = None
    rows: list[ManifestRow] = []
    seen: dict[str, int] = {}
    try:
        for cells in reader:
            line = reader.line_num
            if not cells or all(not c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
                continue
            if header is None:
                header = [c.strip().lower() for c in cells]
                missing = [c for c in REQUIRED_COLUMNS if c not in header]
                if missing:
                    raise DataError(f"missing columns {missing}; expected a header line "
                                    f"{','.join(REQUIRED_COLUMNS)}[,split][,subject], got {','.join(header)}",
                                    path, f"line {line}")
                dupes = sorted({c for c in header if header.count(c) > 1})
                if dupes:
                    raise DataError(f"duplicate columns {dupes}", path, f"line {line}")
                continue
            if len(cells) != len(header):
                raise DataError(f"expected {len(header)} cells ({','.join(header)}), got {len(cells)}", path,
                                f"line {line}")
            rows.append(_row(dict(zip(header, (c.strip() for c in cells))), line, path, base, seen))
    except csv.Error as exc:
        raise DataError(f"invalid CSV: {exc}", path, f"line {reader.line_num}") from None
    if header is None:
        raise DataError(f"empty manifest: expected a header line {','.join(REQUIRED_COLUMNS)} and one row per "
                        "sequence", path)
    if not rows:
        raise DataError("the manifest lists no sequences (only a header)", path)
    return rows


def _row(cells: dict[str, str], line: int, manifest: Path, base: Path, seen: dict[str, int]) -> ManifestRow:
    where = f"line {line}"
    for column in ("sequence", "exercise", "role", "label", "human"):
        if not cells[column]:
            raise DataError(f"empty {column!r} cell", manifest, where)
    name = cells["sequence"]
    if name in seen:
        raise DataError(f"duplicate sequence name {name!r} (first on line {seen[name]})", manifest, where)
    seen[name] = line
    role = cells["role"].lower()
    if role not in ROLES:
        raise DataError(f"unknown role {cells['role']!r}; expected one of {list(ROLES)}", manifest, where)
    label = "correct" if cells["label"].lower() in ("correct", "c") else cells["label"]
    split = cells.get("split", "").lower()
    if not split:
        split = "test" if role == "patient" else "train"
    elif split not in SPLITS:
        raise DataError(f"unknown split {cells['split']!r}; expected one of {list(SPLITS)} (or empty)", manifest,
                        where)
    human = resolve_path(cells["human"], base)
    if not human.is_file():
        raise DataError(f"human file {cells['human']!r} not found (looked for {human})", manifest, where)
    robot = None
    if cells["robot"]:
        robot = resolve_path(cells["robot"], base)
        if not robot.is_file():
            raise DataError(f"robot file {cells['robot']!r} not found (looked for {robot})", manifest, where)
    subject = cells.get("subject", "") or parse_keraal_name(human).get("participant") or ""
    extra = {k: v for k, v in cells.items() if k not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS}
    return ManifestRow(line, name, cells["exercise"], role, label, human, robot, split, subject, extra)


class ManifestSource:
    """The :class:`~rehabgp.data.datasets.PairedSource` of a CSV manifest (see the module docstring).

    :param manifest: the CSV file (relative paths: from the working directory, the launch
        directory of the commands).
    :param alignment: ``"resample"`` or ``"dtw"`` (see :func:`rehabgp.data.pairing.align_pair`).
    :param robot_fps: the frame rate robot files are brought to (an exo program is sampled at
        it; a mov or Move is resampled); ``None`` keeps each file's.
    :param sensor: the skeleton space of the human recordings (a space or its ``_target_``
        config): every human recording is checked to encode in it when loaded, and the
        retargeting reads positions through it; ``None``: no check, Kinect v2 retargeting.
    :param robot: the robot (a name, a config mapping ``{name, ...}`` or a spec; default Poppy
        Humanoid): its retargeting and its motors for DTW.
    :param dtw_features: ``"pose"`` or ``"angles"`` (see :mod:`rehabgp.data.pairing`; ``"pose"`` falls back
        to ``"angles"`` for a robot whose plugin gives no pose features).
    :param mirror: ``False``, ``True`` or ``"auto"``: pair a human who mirrored the robot with the
        mirror image of its program.
    :param window: DTW band half-width in frames.
    :param exercises: keep only these exercises.
    :param max_gap: longest gap of untracked frames the human loaders interpolate (default: each
        loader's own).
    """

    def __init__(self, manifest: str | os.PathLike | None = None, alignment: str = "resample",
                 robot_fps: float | None = 30.0, sensor: Any = None, robot: Any = None,
                 dtw_features: str = "pose", mirror: bool | str = False, window: int | None = None,
                 exercises: list[str] | None = None, max_gap: int | None = None):
        # nothing is read or checked here: Hydra's instantiate would wrap the error
        self.manifest = manifest
        self.robot_fps = robot_fps
        self.exercise_filter = None if exercises is None else [str(e) for e in exercises]
        self.max_gap = None if max_gap is None else int(max_gap)
        # built now, so a bad alignment option fails at construction (the robot spec is resolved on first use)
        self.aligner = PairAligner(alignment=alignment, robot=robot, features=dtw_features, mirror=mirror,
                                   window=window, sensor=sensor)
        self._sensor_cfg = sensor
        self._rows: list[ManifestRow] | None = None
        self._sequences: list[PairedSequence] | None = None
        self._robot_cache: dict[Path, Recording] = {}

    # ------------------------------------------------------------------ index
    @property
    def path(self) -> Path:
        if self.manifest in (None, "", "???"):
            raise ConfigError("data.manifest=PATH is required: a CSV with the columns "
                              f"{','.join(REQUIRED_COLUMNS)} (see rehabgp.data.manifest)")
        return Path(os.path.expanduser(str(self.manifest)))

    @property
    def rows(self) -> list[ManifestRow]:
        if self._rows is None:
            rows = read_manifest(self.path)
            if self.exercise_filter is not None:
                rows = [r for r in rows if r.exercise in self.exercise_filter]
                if not rows:
                    raise DataError(f"no rows of the exercises {self.exercise_filter}", self.path)
            self._rows = rows
        return self._rows

    @property
    def exercises(self) -> list[str]:
        return list(dict.fromkeys(r.exercise for r in self.rows))

    # ------------------------------------------------------------------ loading
    def _robot(self, path: Path, row: ManifestRow | None) -> Recording:
        if path not in self._robot_cache:
            try:
                self._robot_cache[path] = load_robot_file(path, self.robot_fps)
            except DataError as exc:
                raise _listed(exc, self.path, row) from None
        return self._robot_cache[path]

    def _human(self, row: ManifestRow) -> Recording:
        from rehabgp.data.loaders import detect_modality, load_recording

        try:
            modality = detect_modality(row.human)
            kwargs = {} if self.max_gap is None or modality not in _SKELETONS else {"max_gap": self.max_gap}
            rec = load_recording(row.human, modality=modality, **kwargs)
        except DataError as exc:
            raise _listed(exc, self.path, row) from None
        if rec.kind != "skeleton":
            raise DataError(f"the human file {row.human} holds a {rec.kind} recording, expected a skeleton",
                            self.path, f"line {row.line}")
        space = self.aligner.sensor
        if space is not None:
            try:
                space.encode(rec)
            except DataError as exc:
                raise _listed(exc, self.path, row, f"{row.human}: does not fit the sensor space "
                              f"{getattr(space, 'name', type(space).__name__)}: ") from None
        return rec

    def _load(self, row: ManifestRow) -> PairedSequence:
        human = self._human(row)
        robot = None
        if row.robot is not None:
            program = self._robot(row.robot, row)
            try:
                robot = self.aligner(human, program)
            except DataError as exc:
                raise _listed(exc, self.path, row) from None
        meta = {"manifest": str(self.path), "line": row.line, "human_file": str(row.human),
                "robot_file": None if row.robot is None else str(row.robot), **row.extra}
        if robot is not None:
            meta["alignment"] = {k: v for k, v in robot.metadata.get("alignment", {}).items() if k != "robot_times"}
        return PairedSequence(row.exercise, row.role, row.label, row.subject, human, robot, split=row.split,
                              name=row.sequence, extra=meta)

    def sequences(self) -> list[PairedSequence]:
        """Every row's human recording with its aligned robot recording (loaded once)."""
        if self._sequences is None:
            self._sequences = [self._load(r) for r in self.rows]
            n_robot = sum(s.robot is not None for s in self._sequences)
            log.info("%s: %d sequences (%d paired with a robot file)", self.path, len(self._sequences), n_robot)
        return list(self._sequences)

    def ideal_robot(self, exercise: str) -> Recording:
        """The robot file of ``exercise``'s first correct therapist row (not aligned)."""
        for r in self.rows:
            if r.exercise == exercise and r.role == "therapist" and r.label == "correct" and r.robot is not None:
                return self._robot(r.robot, r)
        raise DataError(f"no correct therapist row of exercise {exercise!r} names a robot file (its ideal robot "
                        "motion)", self.path)


def _listed(exc: DataError, manifest: Path, row: ManifestRow | None, prefix: str = "") -> DataError:
    """``exc`` with the manifest line that named the file added to its message."""
    where = "" if row is None else f" (listed on line {row.line} of {manifest})"
    if prefix:
        return DataError(f"{prefix}{exc}{where}", manifest, None if row is None else f"line {row.line}")
    return DataError(f"{exc.reason}{where}", exc.path, exc.where)
