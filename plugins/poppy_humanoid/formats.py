"""The KERAAL Poppy programs as recording formats ``rehabgp.data.load_recording`` reads and recognises.

Registered under the entry-point group ``rehabgp.formats`` (``mov``, ``exo``): an exo document
sequences movs (``nb_fichiers``, ``fichier1..N``), a mov maps keyframe numbers ``"1".."N"`` to
motor angles (:mod:`rehabgp_plugins.poppy_humanoid.program`).
"""
from __future__ import annotations

from typing import Any

from rehabgp.data.recording import RecordingFormat
from rehabgp_plugins.poppy_humanoid.program import exo_from_json, load_exo, load_mov, mov_from_json

__all__ = ["MOV", "EXO", "is_exo", "is_mov"]


def _program(doc: Any) -> bool:
    return isinstance(doc, dict) and "positions" not in doc and "framerate" not in doc


def is_exo(doc: Any) -> bool:
    """An exo document: ``nb_fichiers``, ``type: exo`` or ``fichierN`` keys."""
    return _program(doc) and ("nb_fichiers" in doc or doc.get("type") == "exo"
                              or any(str(k).startswith("fichier") for k in doc))


def is_mov(doc: Any) -> bool:
    """A mov document: keyframe numbers as keys (and no exo keys)."""
    return _program(doc) and not is_exo(doc) and any(isinstance(k, str) and k.isdigit() for k in doc)


#: a Poppy mov program (``load_recording(path, modality="mov")``)
MOV = RecordingFormat("mov", load_mov, "a Poppy mov (keyframes '1'..'N')", json_detect=is_mov, from_json=mov_from_json,
                      aliases=("poppy_mov",), priority=30)
#: a Poppy exo program (``load_recording(path, modality="exo")``)
EXO = RecordingFormat("exo", load_exo, "a Poppy exo ('nb_fichiers', 'fichier1'..'fichierN')", json_detect=is_exo,
                      from_json=exo_from_json, aliases=("poppy_exo",), priority=20)
