"""The in-memory form of every recording: loaders return it, nothing downstream parses files."""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from rehabgp.errors import DataError

__all__ = ["Recording", "RecordingFormat"]


@dataclass
class Recording:
    """A timed sequence of skeleton frames or robot poses.

    :param frames: ``(T, J, 3)`` joint positions (skeletons, metres) or ``(T, M)`` motor
        angles (robots, degrees).
    :param fps: frames per second.
    :param names: joint names (``J``) or motor names (``M``), in column order.
    :param kind: ``"skeleton"`` or ``"robot"``.
    :param metadata: free-form facts: exercise, role, label, subject, source file, ...; where the loader dropped
        frames, ``source_frames`` (each frame's index in the file) and ``source_n_frames`` (see
        :meth:`source_frames`).
    :param orientations: optional ``(T, J, 4)`` joint orientation quaternions (x, y, z, w).
    """

    frames: np.ndarray
    fps: float
    names: list[str]
    kind: str = "skeleton"
    metadata: dict[str, Any] = field(default_factory=dict)
    orientations: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.frames = np.asarray(self.frames, dtype=np.float64)
        self.names = list(self.names)
        source = self.metadata.get("source")
        if self.kind not in ("skeleton", "robot"):
            raise DataError(f"recording kind must be 'skeleton' or 'robot', got {self.kind!r}", source)
        expected_ndim = 3 if self.kind == "skeleton" else 2
        if self.frames.ndim != expected_ndim:
            raise DataError(
                f"a {self.kind} recording needs frames of {expected_ndim} dimensions, got shape {self.frames.shape}",
                source,
            )
        if self.frames.shape[1] != len(self.names):
            raise DataError(
                f"{len(self.names)} names for {self.frames.shape[1]} columns", source
            )
        if self.kind == "skeleton" and self.frames.shape[2] != 3:
            raise DataError(f"skeleton frames need 3 coordinates, got {self.frames.shape[2]}", source)
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise DataError(f"fps must be a positive number, got {self.fps!r}", source)

    @property
    def n_frames(self) -> int:
        return int(self.frames.shape[0])

    @property
    def duration(self) -> float:
        """Seconds from the first to the last frame."""
        return max(self.n_frames - 1, 0) / self.fps

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.n_frames) / self.fps

    def _source_index(self) -> Any:
        """The loader's ``source_frames``, or ``None``: none, or a recording rebuilt since from other frames."""
        index = self.metadata.get("source_frames")
        return None if index is None or len(index) != self.n_frames else index

    def source_frames(self) -> np.ndarray:
        """Each frame's index in the file it was read from: where the loader dropped frames (an untracked gap too
        long to fill), the indices jump, so that ``source_frames() / fps`` is each frame's time on the file's own
        clock (its video's, its annotations'). ``arange(n_frames)`` where nothing was dropped."""
        index = self._source_index()
        return np.arange(self.n_frames) if index is None else np.asarray(index, dtype=np.int64)

    @property
    def source_n_frames(self) -> int:
        """Frames of the file it was read from (more than :attr:`n_frames` where the loader dropped some)."""
        if self._source_index() is None:
            return self.n_frames
        return int(self.metadata.get("source_n_frames", self.n_frames))

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise DataError(f"no joint or motor named {name!r}; have {self.names}", self.metadata.get("source")) from None

    def select(self, names: list[str]) -> "Recording":
        """The same recording restricted to (and ordered as) ``names``."""
        idx = [self.index(n) for n in names]
        ori = None if self.orientations is None else self.orientations[:, idx]
        return replace(self, frames=self.frames[:, idx], names=list(names), orientations=ori,
                       metadata=dict(self.metadata))

    def slice(self, start: int, stop: int) -> "Recording":
        ori = None if self.orientations is None else self.orientations[start:stop]
        metadata = dict(self.metadata, source_frames=self.source_frames()[start:stop].tolist(),
                        source_n_frames=self.source_n_frames)  # a cut keeps the file's frame numbers
        return replace(self, frames=self.frames[start:stop], orientations=ori, metadata=metadata)

    def resample(self, n_frames: int | None = None, fps: float | None = None) -> "Recording":
        """Linear resampling to ``n_frames`` frames (same duration) or to a new frame rate."""
        if (n_frames is None) == (fps is None):
            raise ValueError("give exactly one of n_frames and fps")
        t_old = self.times
        if fps is not None:
            n_frames = int(round(self.duration * fps)) + 1
        else:
            fps = (n_frames - 1) / self.duration if self.duration > 0 and n_frames > 1 else self.fps
        t_new = np.linspace(0.0, self.duration, n_frames)
        flat = self.frames.reshape(self.n_frames, -1)
        out = np.stack([np.interp(t_new, t_old, flat[:, j]) for j in range(flat.shape[1])], axis=1)
        metadata = {k: v for k, v in self.metadata.items() if k not in ("source_frames", "source_n_frames")}
        return replace(self, frames=out.reshape((n_frames,) + self.frames.shape[1:]), fps=float(fps),
                       orientations=None, metadata=metadata)  # a new clock: the file's frames are gone


@dataclass(frozen=True)
class RecordingFormat:
    """A file format :func:`rehabgp.data.load_recording` reads, and how it recognises one.

    Sensors carry theirs (:attr:`rehabgp.spaces.SensorSpec.formats`); other formats (robot
    programs) are registered under the entry-point group ``rehabgp.formats``.

    :param name: the modality name (``load_recording(path, modality=name)``).
    :param load: ``load(path, **kwargs) -> Recording``.
    :param describe: what the format is, for the message when a file is none of the known ones.
    :param text_widths: a text table: the numbers of values a line it has (detected by the first line).
    :param json_detect: a JSON document: ``json_detect(doc) -> bool``.
    :param from_json: ``from_json(doc, path, **kwargs) -> Recording`` (the document is read once).
    :param name_tokens: the modality tokens of a KERAAL file name (``G3-Vicon-...``) that name it.
    :param aliases: other modality names it answers to.
    :param priority: JSON formats are tried in increasing priority.
    :param parse_line: a format of one frame a line: ``parse_line(line, source, lineno) -> (J, 3)``
        positions, in the sensor's joint order (``rehabgp-predict`` streams such a format).
    :param fps: the format's frame rate, where it has one.
    """

    name: str
    load: Callable[..., Recording]
    describe: str
    text_widths: tuple[int, ...] = ()
    json_detect: Callable[[dict], bool] | None = None
    from_json: Callable[..., Recording] | None = None
    name_tokens: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()
    priority: int = 50
    parse_line: Callable[..., Any] | None = None
    fps: float | None = None

    @property
    def is_json(self) -> bool:
        return self.json_detect is not None
