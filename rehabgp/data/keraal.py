"""A KERAAL download folder as a paired source: every recording with its exercise's Poppy program.

The folder is read as the dataset ships it (``readme_files_format.txt``)::

    ROOT/group1A|group1B|group2A|group2B|group3/<modality>/[<exercise>/]<recording file>
    ROOT/poppyMovements/exo/<program>.json      (cacheTeteKine, etirementLaterauxKine, rotationTroncKine)
    ROOT/poppyMovements/mov/<movement>.json     (the movs the exo programs sequence)

Recordings are found per group and modality (``kinect`` ``.txt``, ``vicon`` ``.txt``,
``blazepose`` ``.json``, ``openpose`` ``.json``; any depth below the modality folder) and
described by :func:`~rehabgp.data.filenames.parse_keraal_name`: the exercise (else the
name of an exercise folder above the file), the label (``correct`` for ``C``, the error
code such as ``E1B1`` otherwise; groups 1A/1B/2A/2B name no label in the file name: a
recording the doctors annotated (``groupXX/annotator*/*.anvil``,
:mod:`~rehabgp.data.keraal_annotations`) gets theirs, ``correct``, the error type such as
``Error1``, ``incorrect`` or ``disputed`` where annotators disagree; any other ``"unlabelled"``), the
participant and trial (the subject). Roles: groups 3, 2A and 2B (healthy participants)
are ``therapist`` (split ``train``), groups 1A and 1B (patients) ``patient`` (split ``test``).

Every recording of exercise X is paired with X's exo program, found in
``poppyMovements/exo`` by the exercise its French name gives (``cacheTete`` → CTK,
``etirementLat`` → ELK, ``rotationTronc`` → RTK), or as ``programs: {X: path}`` says,
and time-aligned to it (:mod:`rehabgp.data.pairing`; DTW by default). The ideal robot
motion of X (:meth:`KeraalSource.ideal_robot`) is that program as it is.

**The shared sample** (group 3, participant P1, trial T1, one correct Kinect recording of
each exercise) is short: 197, 193 and 193 frames at the Kinect's 30 Hz, 6.4-6.6 s, while
the programs last 38.5 s (CTK), 43.2 s (ELK) and 38.2 s (RTK). The recordings still hold
the programs' whole structure (CTK: both arm raises of the program's two breathing
repetitions; ELK: one side then the other; RTK: arms out, a turn to each side), about
six times faster than the programs play (whether the participant went that fast or the
sample is decimated is not documented). The participant also imitated the robot as a
mirror in ELK and RTK: they raise their right arm while the robot raises its left, turn
left while it turns right. Hence the defaults: DTW (time normalisation would pair
different phases), on ``pose`` features (the retargeting puts an arm raised overhead on
``shoulder_y`` where the program uses ``shoulder_x``: angle-space DTW then skips whole
program segments), with ``mirror="auto"`` (ELK and RTK are paired with the mirror image of
their programs, so the human's left arm goes with the robot's left arm; CTK, symmetric,
is not mirrored).

Nothing is read in the constructor (Hydra's ``instantiate`` would wrap the error): the
folder is indexed on first use, and a missing or empty folder raises a clear
:class:`~rehabgp.errors.ConfigError` or :class:`~rehabgp.errors.DataError`.
"""
from __future__ import annotations

import logging
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from rehabgp.data.anvil import AnvilAnnotation
from rehabgp.data.datasets import PairedSequence
from rehabgp.data.filenames import EXERCISES, parse_keraal_name
from rehabgp.data.keraal_annotations import annotated_label, annotation_key, index_annotations, read_annotations
from rehabgp.data.aligner import PairAligner
from rehabgp.data.pairing import load_robot_file, resolve_path
from rehabgp.data.recording import Recording
from rehabgp.errors import ConfigError, DataError

__all__ = ["GROUP_ROLES", "MODALITY_FILES", "KeraalEntry", "index_keraal", "KeraalSource"]

log = logging.getLogger(__name__)

#: role of each participant group: healthy (3, 2A, 2B) demonstrate, patients (1A, 1B) are coached
GROUP_ROLES = {"G1A": "patient", "G1B": "patient", "G2A": "therapist", "G2B": "therapist", "G3": "therapist"}
#: modality folder -> file extension of its recordings
MODALITY_FILES = {"kinect": ".txt", "vicon": ".txt", "blazepose": ".json", "openpose": ".json"}
_GROUP_DIR = re.compile(r"^group(\d+[ab]?)$", re.IGNORECASE)
_UNLABELLED = "unlabelled"


@dataclass
class KeraalEntry:
    """One recording of the folder, described by its path and file name."""

    path: Path
    group: str
    exercise: str
    label: str
    subject: str
    role: str
    split: str
    #: the doctors' annotation files of this recording that read (one per annotator; empty where there are none)
    annotations: list[Path] = field(default_factory=list)
    #: what those files say, in the same order (read once, when the folder is indexed)
    doctors: list[AnvilAnnotation] = field(default_factory=list)


def _groups(root: Path) -> dict[str, Path]:
    out = {}
    for child in sorted(root.iterdir()):
        m = _GROUP_DIR.match(child.name)
        if child.is_dir() and m:
            out["G" + m.group(1).upper()] = child
    return out


def _norm_group(name: Any) -> str:
    g = str(name).strip().upper()
    g = g[5:] if g.startswith("GROUP") else g
    return g if g.startswith("G") else "G" + g


def index_keraal(root: str | os.PathLike, modality: str = "kinect", groups: list[str] | None = None,
                 exercises: list[str] | None = None, labels: list[str] | None = None) -> list[KeraalEntry]:
    """The recordings of ``modality`` under a KERAAL folder, in a stable order.

    :param groups: e.g. ``["3", "2A"]`` or ``["G3", "group2A"]`` (default: every group present).
    :param exercises: keep only these exercise codes.
    :param labels: keep only these labels (``correct``, ``E1B1``, ``unlabelled``...).
    :raises DataError: an unknown group, no recordings at all.
    """
    root = Path(root)
    modality = modality.lower()
    ext = MODALITY_FILES[modality]
    present = _groups(root)
    wanted = list(present) if groups is None else [_norm_group(g) for g in groups]
    unknown = [g for g in wanted if g not in GROUP_ROLES]
    if unknown:
        raise ConfigError(f"unknown KERAAL groups {unknown}; the dataset has {sorted(GROUP_ROLES)}")
    entries: list[KeraalEntry] = []
    doctors = index_annotations(root)
    keep = None if exercises is None else {str(e).upper() for e in exercises}
    for group in wanted:
        if group not in present:
            log.warning("%s: no folder group%s", root, group[1:])
            continue
        folder = next((d for d in present[group].iterdir() if d.is_dir() and d.name.lower() == modality), None)
        if folder is None:
            continue
        for path in sorted(folder.rglob("*")):
            if not path.is_file() or path.suffix.lower() != ext or path.name.startswith("."):
                continue
            fields = parse_keraal_name(path)
            exercise = fields.get("exercise")
            if exercise is None:
                exercise = next((p.name.upper() for p in path.relative_to(folder).parents
                                 if p.name.upper() in EXERCISES), None)
            if exercise is None:
                log.warning("%s: no exercise code in the name or the folders; skipped", path)
                continue
            if keep is not None and exercise not in keep:  # before its annotations are read
                continue
            annotations = read_annotations(doctors.get(annotation_key(path, exercise) or (), []))
            label = fields.get("label") or annotated_label([a for _, a in annotations]) or _UNLABELLED
            subject = "".join(x for x in (fields.get("participant"), fields.get("trial")) if x) or \
                (fields.get("recording") or "")
            role = GROUP_ROLES[group]
            entries.append(KeraalEntry(path, group, exercise, label, subject, role,
                                       "test" if role == "patient" else "train",
                                       [p for p, _ in annotations], [a for _, a in annotations]))
    if labels is not None:
        keep_l = {"correct" if str(lab).lower() in ("c", "correct") else str(lab) for lab in labels}
        entries = [e for e in entries if e.label in keep_l]
    if not entries:
        raise DataError(f"no {modality} recordings (*{ext}) under {root}/group*/{modality}/ for groups "
                        f"{wanted or '(none present)'}"
                        + ("" if exercises is None else f", exercises {list(exercises)}")
                        + ("" if labels is None else f", labels {list(labels)}"), root)
    return entries


def _programs(root: Path, overrides: Mapping[str, Any] | None) -> dict[str, Path]:
    out: dict[str, Path] = {}
    exo = root / "poppyMovements" / "exo"
    if exo.is_dir():
        for path in sorted(exo.glob("*.json")):
            ex = parse_keraal_name(path).get("exercise")
            if ex and ex not in out:
                out[ex] = path
    for ex, p in dict(overrides or {}).items():
        path = resolve_path(p, root)
        if not path.is_file():
            raise DataError(f"the program of {ex} is not a file (looked for {path})", root, f"programs/{ex}")
        out[str(ex).upper()] = path
    return out


class KeraalSource:
    """The :class:`~rehabgp.data.datasets.PairedSource` of a KERAAL folder (see the module docstring).

    :param root: the KERAAL folder (required; relative: from the working directory).
    :param modality: ``kinect``, ``vicon``, ``blazepose`` or ``openpose``.
    :param groups: participant groups to read (default: all present).
    :param exercises: exercise codes to keep (default: all found).
    :param labels: labels to keep (default: all, errors included: every recording of an
        exercise is paired with its program).
    :param alignment: ``"dtw"`` or ``"resample"``.
    :param robot_fps: the frame rate the programs are sampled at.
    :param sensor: the skeleton space (or its config) of the recordings, for the retargeting.
    :param robot: the robot (name, config mapping or spec; default Poppy Humanoid).
    :param dtw_features: ``"pose"`` or ``"angles"``.
    :param mirror: ``"auto"``, ``True`` or ``False``.
    :param window: DTW band half-width (frames).
    :param programs: ``{exercise: exo path}`` overriding the programs found (relative to ``root``).
    :param max_recordings: read at most this many recordings per exercise (quick runs).
    """

    def __init__(self, root: str | os.PathLike | None = None, modality: str = "kinect",
                 groups: list[str] | None = None, exercises: list[str] | None = None,
                 labels: list[str] | None = None, alignment: str = "dtw", robot_fps: float = 30.0,
                 sensor: Any = None, robot: Any = None, dtw_features: str = "pose", mirror: bool | str = "auto",
                 window: int | None = None, programs: Mapping[str, Any] | None = None,
                 max_recordings: int | None = None):
        self.root = root
        self.modality = str(modality).lower()
        self.groups = None if groups is None else list(groups)
        self.exercise_filter = None if exercises is None else list(exercises)
        self.label_filter = None if labels is None else list(labels)
        self.robot_fps = float(robot_fps)
        self.program_overrides = None if programs is None else dict(programs)
        self.max_recordings = None if max_recordings is None else int(max_recordings)
        # built now, so a bad alignment option fails at construction (the robot spec is resolved on first use)
        self.aligner = PairAligner(alignment=alignment, robot=robot, features=dtw_features, mirror=mirror,
                                   window=window, sensor=sensor)
        self._entries: list[KeraalEntry] | None = None
        self._programs: dict[str, Path] | None = None
        self._program_cache: dict[str, Recording] = {}
        self._sequences: list[PairedSequence] | None = None

    @property
    def path(self) -> Path:
        if self.root in (None, "", "???"):
            raise ConfigError("data.root=PATH is required: a KERAAL folder (groupN/<modality>/..., "
                              "poppyMovements/exo), e.g. data.root=../shared/data/keraal")
        path = Path(os.path.expanduser(str(self.root)))
        if not path.is_dir():
            raise ConfigError(f"data.root={self.root}: not a folder (expected a KERAAL download: groupN/, "
                              "poppyMovements/)")
        return path

    @property
    def entries(self) -> list[KeraalEntry]:
        if self._entries is None:
            if self.modality not in MODALITY_FILES:
                raise ConfigError(f"data.modality={self.modality!r}: expected one of {sorted(MODALITY_FILES)}")
            entries = index_keraal(self.path, self.modality, self.groups, self.exercise_filter, self.label_filter)
            if self.max_recordings is not None:
                kept: dict[str, int] = {}
                out = []
                for e in entries:
                    if kept.get(e.exercise, 0) < self.max_recordings:
                        kept[e.exercise] = kept.get(e.exercise, 0) + 1
                        out.append(e)
                entries = out
            programs = self.programs
            lacking = sorted({e.exercise for e in entries} - set(programs))
            if lacking:
                raise DataError(f"no Poppy exo program for exercises {lacking} in "
                                f"{self.path / 'poppyMovements' / 'exo'} (found {sorted(programs)}); "
                                "name one with data.programs", self.path)
            self._entries = entries
        return self._entries

    @property
    def programs(self) -> dict[str, Path]:
        if self._programs is None:
            self._programs = _programs(self.path, self.program_overrides)
        return self._programs

    @property
    def exercises(self) -> list[str]:
        order = {code: i for i, code in enumerate(EXERCISES)}
        return sorted(dict.fromkeys(e.exercise for e in self.entries), key=lambda x: (order.get(x, 99), x))

    def program(self, exercise: str) -> Recording:
        """``exercise``'s exo program at ``robot_fps``, as it is."""
        if exercise not in self._program_cache:
            if exercise not in self.programs:
                raise DataError(f"no Poppy exo program for exercise {exercise!r} (found {sorted(self.programs)})",
                                self.path)
            self._program_cache[exercise] = load_robot_file(self.programs[exercise], self.robot_fps)
        return self._program_cache[exercise]

    def ideal_robot(self, exercise: str) -> Recording:
        return self.program(exercise)

    def _load(self, entry: KeraalEntry) -> PairedSequence:
        from rehabgp.data.loaders import load_recording

        human = load_recording(entry.path, modality=self.modality)
        robot = self.aligner(human, self.program(entry.exercise))
        info = {k: v for k, v in robot.metadata.get("alignment", {}).items() if k != "robot_times"}
        if info.get("method") == "dtw":
            log.info("%s: paired with %s by DTW%s", entry.path.name, Path(self.programs[entry.exercise]).name,
                     " (mirror image)" if info.get("mirrored") else "")
        return PairedSequence(entry.exercise, entry.role, entry.label, entry.subject, human, robot, split=entry.split,
                              name=entry.path.stem,
                              extra={"group": entry.group, "file": str(entry.path), "alignment": info,
                                     "program": str(self.programs[entry.exercise])})

    def sequences(self) -> list[PairedSequence]:
        """Every indexed recording with its exercise's program aligned onto it (loaded once)."""
        if self._sequences is None:
            self._sequences = [self._load(e) for e in self.entries]
        return list(self._sequences)
