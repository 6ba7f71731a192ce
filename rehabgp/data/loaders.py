"""One entry point for every recording file: the loader is chosen by modality, content or name.

The formats come from the registries: each registered sensor's (:attr:`rehabgp.spaces.SensorSpec.formats`:
Kinect, Vicon, BlazePose, OpenPose), the formats registered under the entry-point group
``rehabgp.formats`` (a robot plugin's programs, e.g. Poppy's mov and exo) and the core's pypot Move.
The content decides, whatever the extension: a text table is the format whose line width it has
(its KERAAL name's modality, ``-Kinect-``, ``-Vicon-``, breaking ties), a JSON document the format
whose detector accepts it (or its name's ``-BP-``/``-OP-``). Anything else is refused in one
message saying what was expected. Anvil files are annotations, not recordings:
:func:`rehabgp.data.anvil.load_anvil` reads them.
"""
from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any, Callable

from rehabgp.data._common import read_json, read_text
from rehabgp.data.filenames import name_words
from rehabgp.data.move import load_move, move_from_json
from rehabgp.data.recording import Recording, RecordingFormat
from rehabgp.entry_points import EntryPointRegistry
from rehabgp.errors import DataError, PluginError

log = logging.getLogger(__name__)

__all__ = ["FORMATS", "recording_formats", "modality_loaders", "expected_formats", "line_format",
           "RECORDING_SUFFIXES", "load_recording", "detect_modality", "recording_paths", "load_recordings"]


#: recording formats other than the sensors' (entry-point group ``rehabgp.formats``; the core's Move)
FORMATS: EntryPointRegistry[RecordingFormat] = EntryPointRegistry("recording format", "rehabgp.formats",
                                                                  expected=RecordingFormat)
FORMATS.register("move", RecordingFormat("move", load_move, "a pypot Move ('framerate', 'positions')",
                                         json_detect=lambda doc: "framerate" in doc, from_json=move_from_json,
                                         aliases=("pypot",), priority=0))


def recording_formats() -> dict[str, RecordingFormat]:
    """``{modality: format}`` of every registered sensor's formats and every registered format."""
    from rehabgp.spaces.registry import load_sensor, registered_sensors  # the spaces import the data layer

    table: dict[str, RecordingFormat] = {}
    for sensor in registered_sensors():
        try:
            formats = load_sensor(sensor).formats
        except PluginError as exc:  # one broken plugin must not stop every other format from loading
            _skip_broken("sensor", sensor, exc)
            continue
        for fmt in formats:
            table.setdefault(fmt.name, fmt)
    for name in FORMATS.names():
        try:
            fmt = FORMATS.build(name)
        except PluginError as exc:
            _skip_broken("recording format", name, exc)
            continue
        table.setdefault(fmt.name, fmt)
    return table


_BROKEN: set[tuple[str, str]] = set()


def _skip_broken(kind: str, name: str, exc: Exception) -> None:
    if (kind, name) not in _BROKEN:  # said once per process
        _BROKEN.add((kind, name))
        log.warning("%s plugin %r skipped: %s", kind, name, exc)


def modality_loaders() -> dict[str, Callable[..., Recording]]:
    """The loader of each modality name :func:`load_recording` accepts (from the registries)."""
    return {name: fmt.load for name, fmt in recording_formats().items()}


def expected_formats(formats: dict[str, RecordingFormat] | None = None) -> str:
    """What :func:`load_recording` reads, for the message when a file is none of it."""
    formats = recording_formats() if formats is None else formats
    text = [f.describe for f in formats.values() if f.text_widths]
    json = [f.describe for f in sorted(formats.values(), key=lambda f: f.priority) if f.is_json]
    return f"{', '.join(text) or 'no text format'} or JSON ({'; '.join(json) or 'none'})"


def line_format(space: Any) -> RecordingFormat:
    """The format of one frame a line a skeleton space's sensor writes (what a stream reads).

    :raises DataError: the space has no sensor spec or its sensor writes no such format.
    """
    spec = getattr(space, "spec", None)
    formats = list(getattr(spec, "formats", ()))
    for fmt in formats:
        if fmt.parse_line is not None:
            return fmt
    raise DataError(f"sensor {getattr(space, 'name', space)!r} writes no format of one frame a line to stream "
                    f"(its formats: {', '.join(f.describe for f in formats) or 'none'}); predict the whole file "
                    "instead (stream=false)")


def _json_modality(doc: Any, path: Any, formats: dict[str, RecordingFormat]) -> str:
    if not isinstance(doc, dict):
        raise DataError(f"a JSON {type(doc).__name__} is no recording format rehabgp knows: expected "
                        f"{expected_formats(formats)}", path)
    for fmt in sorted((f for f in formats.values() if f.is_json), key=lambda f: f.priority):
        if fmt.json_detect(doc):
            return fmt.name
    if "positions" in doc:
        known = " nor ".join(f.describe for f in sorted(formats.values(), key=lambda f: f.priority) if f.is_json)
        raise DataError(f"a 'positions' object that is neither {known}", path, "positions")
    raise DataError(f"no recording format rehabgp knows has keys {list(doc)[:6]} (expected "
                    f"{expected_formats(formats)})", path)


def detect_modality(path: str | os.PathLike) -> str:
    """The modality :func:`load_recording` would use for ``path`` (reads the file if the name is silent)."""
    return _detect(path, recording_formats())[0]


def _named_format(path: Path, formats: dict[str, RecordingFormat]) -> RecordingFormat | None:
    """The format the file's name names: its first word (split at ``-``, ``_``, spaces) that is a format's name,
    alias or KERAAL name token (``G3-Vicon-...``, ``..._BP_...``, a plugin's own token), case aside."""
    words = [w.lower() for w in name_words(path.name)]
    names = [(f, {n.lower() for n in (f.name, *f.aliases, *f.name_tokens)}) for f in formats.values()]
    return next((f for w in words for f, known in names if w in known), None)


def _detect(path: str | os.PathLike, formats: dict[str, RecordingFormat]) -> tuple[str, Any]:
    """``(modality, parsed JSON or None)``: from the content, the file's name breaking ties.

    The content decides between a JSON document and a text table whatever the extension (a
    BlazePose file saved as ``.txt`` is still BlazePose); within a kind, the KERAAL name's
    modality (``-Kinect-``, ``-Vicon-``, ``-BP-``, ``-OP-``) is taken where the content fits it, else the
    format the content fits (``ideal_openpose.json`` written by ``rehabgp-imitate`` is a Move file, a BlazePose
    recording named ``post_op.json`` is BlazePose); where the content fits none, the named format's loader says
    what is wrong with it.
    """
    p = Path(path)
    if p.suffix.lower() == ".anvil":
        raise DataError("an Anvil file is an annotation, not a recording: use rehabgp.data.load_anvil", path)
    text = read_text(path)
    head = text.lstrip()[:1]
    if not head:
        raise DataError(f"empty file: expected {expected_formats(formats)}", path)
    named = _named_format(p, formats)
    if head in "{[":
        doc = read_json(path)
        if named is not None and named.is_json:
            if isinstance(doc, dict) and named.json_detect(doc):
                return named.name, doc
            try:
                return _json_modality(doc, path, formats), doc
            except DataError:
                return named.name, doc  # its loader names what the file lacks
        return _json_modality(doc, path, formats), doc
    if head == "<":
        raise DataError(f"an XML document (an Anvil annotation?) is no recording: expected "
                        f"{expected_formats(formats)}", path)
    first = next(line for line in text.splitlines() if line.strip())
    width = len(first.split())
    if named is not None and named.text_widths and width in named.text_widths:
        return named.name, None
    for fmt in formats.values():
        if width in fmt.text_widths:
            return fmt.name, None
    if named is not None and named.text_widths:
        return named.name, None  # its loader names the line that does not fit
    raise DataError(f"a text line of {width} values is no recording format rehabgp knows: expected "
                    f"{expected_formats(formats)}", path, "line 1")


def load_recording(path: str | os.PathLike, modality: str | None = None, **kwargs: Any) -> Recording:
    """Load any supported recording file.

    :param path: the file.
    :param modality: force a loader: a format's name or alias (``kinect``, ``vicon``, ``blazepose``,
        ``openpose``, ``move``, and those of installed plugins, e.g. ``mov``, ``exo``); default: from
        the name and the content.
    :param kwargs: passed to the loader (e.g. ``fps``, ``max_gap``, ``mov_dir``).
    :raises DataError: an unknown type or modality, or the loader's own errors.
    """
    formats = recording_formats()
    if modality is not None:
        key = modality.lower()
        fmt = formats.get(key) or next((f for f in formats.values() if key in f.aliases), None)
        if fmt is None:
            raise DataError(f"unknown modality {modality!r}; expected one of {sorted(formats)}", path)
        return fmt.load(path, **kwargs)
    key, doc = _detect(path, formats)
    fmt = formats[key]
    if doc is not None and fmt.from_json is not None:
        return fmt.from_json(doc, path, **kwargs)
    return fmt.load(path, **kwargs)


#: the file types :func:`load_recordings` reads from a folder
RECORDING_SUFFIXES = (".txt", ".json")


def recording_paths(spec: str | os.PathLike) -> list[Path]:
    """The files a recording argument names: one file, every recording file under a folder, or a glob.

    :raises DataError: nothing matches (the message says what was looked for).
    """
    import glob

    text = os.path.expanduser(str(spec))
    p = Path(text)
    if p.is_file():
        return [p]
    if p.is_dir():
        found = sorted(f for f in p.rglob("*") if f.is_file() and f.suffix.lower() in RECORDING_SUFFIXES)
        if not found:
            raise DataError(f"no recording files ({', '.join(RECORDING_SUFFIXES)}) in this folder", p)
        return found
    if glob.has_magic(text):
        found = sorted(Path(f) for f in glob.glob(text, recursive=True) if Path(f).is_file())
        if not found:
            raise DataError("no file matches this pattern", text)
        return found
    raise DataError("no such file or folder (expected a recording, a folder of recordings or a glob)", text)


def load_recordings(spec: str | os.PathLike, kind: str | None = "skeleton", **kwargs: Any) -> list[Recording]:
    """Every recording :func:`recording_paths` finds, each loaded by :func:`load_recording`.

    :param kind: the kind each must be (``"skeleton"``: human recordings; ``None``: any).
    :raises DataError: naming the first file that does not load or is of another kind.
    """
    out = []
    for path in recording_paths(spec):
        rec = load_recording(path, **kwargs)
        if kind is not None and rec.kind != kind:
            what = "a human skeleton recording" if kind == "skeleton" else f"a {kind} recording"
            raise DataError(f"expected {what}, got a {rec.kind} recording", path)
        out.append(rec)
    return out
