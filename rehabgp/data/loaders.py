"""One entry point for every recording file: the loader is chosen by modality, content or name.

The content decides, whatever the extension: a text table is Kinect (175 or 75 values a
line) or Vicon (119), by the name's modality (``-Kinect-``, ``-Vicon-``) or else the first
line's width; a JSON document is BlazePose or OpenPose (by the name's ``-BP-``/``-OP-`` or
else the schema: 3 or 2 coordinates per joint, frame keys ``"1"`` or ``"1.0"``), a pypot
Move (``framerate`` + ``positions``), a Poppy exo (``fichierN``/``nb_fichiers``) or mov
(keyframes ``"1".."N"``). Anything else is refused in one message saying what was expected.
Anvil files are annotations, not recordings: :func:`rehabgp.data.anvil.load_anvil` reads them.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable

from rehabgp.data._common import read_json, read_text
from rehabgp.data.blazepose import blazepose_from_json, load_blazepose
from rehabgp.data.filenames import parse_keraal_name
from rehabgp.data.kinect import load_kinect
from rehabgp.data.move import load_move, move_from_json
from rehabgp.data.openpose import load_openpose, openpose_from_json
from rehabgp.data.poppy_program import exo_from_json, load_exo, load_mov, mov_from_json
from rehabgp.data.recording import Recording
from rehabgp.data.vicon import load_vicon
from rehabgp.errors import DataError

__all__ = ["MODALITY_LOADERS", "EXPECTED_FORMATS", "RECORDING_SUFFIXES", "load_recording", "detect_modality",
           "recording_paths", "load_recordings"]

#: loader of each modality name :func:`load_recording` accepts
MODALITY_LOADERS: dict[str, Callable[..., Recording]] = {
    "kinect": load_kinect,
    "vicon": load_vicon,
    "blazepose": load_blazepose,
    "openpose": load_openpose,
    "move": load_move,
    "mov": load_mov,
    "exo": load_exo,
}
_ALIASES = {"kinect_v2": "kinect", "bp": "blazepose", "op": "openpose", "pypot": "move", "poppy_mov": "mov",
            "poppy_exo": "exo"}
_NAME_MODALITY = {"Kinect": "kinect", "Vicon": "vicon", "BP": "blazepose", "OP": "openpose"}


def _json_modality(doc: Any, path: Any) -> str:
    if not isinstance(doc, dict):
        raise DataError(f"a JSON {type(doc).__name__} is no recording format rehabgp knows (BlazePose, "
                        f"OpenPose, pypot Move, Poppy mov or exo)", path)
    if "framerate" in doc:
        return "move"
    if "positions" in doc:
        positions = doc["positions"]
        if isinstance(positions, dict):
            for frame in positions.values():
                if isinstance(frame, dict) and frame:
                    coords = next(iter(frame.values()))
                    if isinstance(coords, list) and len(coords) == 2:
                        return "openpose"
                    if isinstance(coords, list) and len(coords) == 3:
                        return "blazepose"
                    break
        raise DataError("a 'positions' object that is neither BlazePose (frame -> joint -> [x, y, z]) nor "
                        "OpenPose (frame -> joint -> [x, y]) nor a pypot Move (no 'framerate')", path, "positions")
    if "nb_fichiers" in doc or doc.get("type") == "exo" or any(k.startswith("fichier") for k in doc):
        return "exo"
    if any(isinstance(k, str) and k.isdigit() for k in doc):
        return "mov"
    raise DataError(f"no recording format rehabgp knows has keys {list(doc)[:6]} (expected 'positions', "
                    f"'framerate', 'fichierN' or keyframes '1'..'N')", path)


def detect_modality(path: str | os.PathLike) -> str:
    """The modality :func:`load_recording` would use for ``path`` (reads the file if the name is silent)."""
    return _detect(path)[0]


#: what :func:`load_recording` reads, for the message when a file is none of it
EXPECTED_FORMATS = ("Kinect v2 text (175 or 75 values a line), Vicon text (119 values a line) or JSON "
                    "(BlazePose or OpenPose 'positions', a pypot Move, a Poppy mov or exo)")


def _detect(path: str | os.PathLike) -> tuple[str, Any]:
    """``(modality, parsed JSON or None)``: from the content, the file's name breaking ties.

    The content decides between a JSON document and a text table whatever the extension (a
    BlazePose file saved as ``.txt`` is still BlazePose); within a kind, the KERAAL name's
    modality (``-Kinect-``, ``-Vicon-``, ``-BP-``, ``-OP-``) is trusted, else the content's shape.
    """
    p = Path(path)
    if p.suffix.lower() == ".anvil":
        raise DataError("an Anvil file is an annotation, not a recording: use rehabgp.data.load_anvil", path)
    text = read_text(path)
    head = text.lstrip()[:1]
    if not head:
        raise DataError(f"empty file: expected {EXPECTED_FORMATS}", path)
    named = _NAME_MODALITY.get(parse_keraal_name(p).get("modality") or "")
    if head in "{[":
        doc = read_json(path)
        if named in ("blazepose", "openpose"):
            return named, doc
        return _json_modality(doc, path), doc
    if head == "<":
        raise DataError(f"an XML document (an Anvil annotation?) is no recording: expected {EXPECTED_FORMATS}", path)
    if named in ("kinect", "vicon"):
        return named, None
    first = next(line for line in text.splitlines() if line.strip())
    width = len(first.split())
    if width in (175, 75):
        return "kinect", None
    if width == 119:
        return "vicon", None
    raise DataError(f"a text line of {width} values is no recording format rehabgp knows: expected "
                    f"{EXPECTED_FORMATS}", path, "line 1")


_FROM_JSON: dict[str, Callable[..., Recording]] = {
    "blazepose": blazepose_from_json, "openpose": openpose_from_json, "move": move_from_json,
    "mov": mov_from_json, "exo": exo_from_json,
}


def load_recording(path: str | os.PathLike, modality: str | None = None, **kwargs: Any) -> Recording:
    """Load any supported recording file.

    :param path: the file.
    :param modality: force a loader: ``kinect``, ``vicon``, ``blazepose``, ``openpose``, ``move``,
        ``mov`` or ``exo`` (default: from the extension, the name and the content).
    :param kwargs: passed to the loader (e.g. ``fps``, ``max_gap``, ``mov_dir``).
    :raises DataError: an unknown type or modality, or the loader's own errors.
    """
    if modality is not None:
        key = _ALIASES.get(modality.lower(), modality.lower())
        if key not in MODALITY_LOADERS:
            raise DataError(f"unknown modality {modality!r}; expected one of {sorted(MODALITY_LOADERS)}", path)
        return MODALITY_LOADERS[key](path, **kwargs)
    key, doc = _detect(path)
    if doc is not None:
        return _FROM_JSON[key](doc, path, **kwargs)
    return MODALITY_LOADERS[key](path, **kwargs)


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
