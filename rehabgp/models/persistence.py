"""Model files: one file, safe to load, versioned and checksummed.

A model file is a ``torch.save`` archive holding only plain containers, strings and
tensors, read back with ``torch.load(..., weights_only=True)`` so loading never
executes pickled code. It holds a format name and version, the model class, its
config and structure (JSON), the library versions, every tensor (weights,
hyperparameters and the training inputs an exact GP needs) and a SHA-256 checksum
over all of it: a truncated or tampered file gives a :class:`ModelFileError`.

A model loads on the CPU whatever device trained it: the tensors are read with ``map_location="cpu"`` and
every ``device`` its config records is read as ``cpu`` (the recorded one is the model's ``trained_device``;
``model.to_device("cuda")`` moves a model where a GPU is wanted).
"""
from __future__ import annotations

import hashlib
import io
import json
import os
from typing import Any, Mapping

import torch

from rehabgp.errors import ModelFileError
from rehabgp.io import atomic_path

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "READABLE_VERSIONS", "ModelFile", "save_model", "load_model",
           "model_classes"]

FORMAT_NAME = "rehabgp-model"
FORMAT_VERSION = 2
#: versions this rehabgp reads: version 1 files are read unless their kernels name a constraint (version 1
#: ignored kernel constraints, so such a file's hyperparameters mean something else under version 2)
READABLE_VERSIONS = (1, 2)


#: every :class:`ModelFile` subclass by name, the ``kind`` a model file records (filled as the classes are defined)
_MODEL_CLASSES: dict[str, type] = {}


class ModelFile:
    """``save`` and ``load`` for a model class with ``state()`` / ``from_state()`` (one model file each).

    A subclass registers itself under its class name, so loading a file needs no import of the model modules.
    """

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        _MODEL_CLASSES[cls.__name__] = cls

    def save(self, path: str | os.PathLike, overwrite: bool = True, metadata: Mapping[str, Any] | None = None
             ) -> None:
        """Write one model file (see :mod:`rehabgp.models.persistence`).

        :param metadata: extra JSON-serialisable facts (e.g. the Hydra config of the run).
        """
        save_model(self, path, overwrite=overwrite, metadata=metadata)

    @classmethod
    def load(cls, path: str | os.PathLike) -> Any:
        """Read a model file written by :meth:`save`; ``ModelFileError`` if it holds another kind of model."""
        model = load_model(path)
        if not isinstance(model, cls):
            raise ModelFileError(f"{os.fspath(path)}: holds a {type(model).__name__}, not a {cls.__name__}")
        return model


def model_classes() -> dict[str, type]:
    """``{kind: class}`` of every model class a file can hold (the registered :class:`ModelFile` subclasses)."""
    return dict(_MODEL_CLASSES)


def _versions() -> dict[str, str]:
    import numpy
    import pyro

    import rehabgp

    return {"rehabgp": rehabgp.__version__, "torch": torch.__version__, "pyro": pyro.__version__,
            "numpy": numpy.__version__}


def _checksum(meta: str, tensors: Mapping[str, torch.Tensor]) -> str:
    h = hashlib.sha256(meta.encode("utf-8"))
    for name in sorted(tensors):
        t = tensors[name].detach().contiguous().cpu()
        h.update(name.encode("utf-8"))
        h.update(str(t.dtype).encode() + str(tuple(t.shape)).encode())
        h.update(t.numpy().tobytes())
    return h.hexdigest()


def save_model(model: Any, path: str | os.PathLike, overwrite: bool = True,
               metadata: Mapping[str, Any] | None = None) -> None:
    """Write ``model`` (anything with ``state()``) to ``path`` atomically.

    :param metadata: extra JSON-serialisable facts (e.g. the Hydra config of the run).
    """
    state = model.state()
    meta = json.dumps({"config": state["config"], "structure": state["structure"], "versions": _versions(),
                       "metadata": dict(metadata or {})}, sort_keys=True, default=str)
    tensors = {k: v.detach().cpu().contiguous() for k, v in state["tensors"].items()}
    payload = {"format": FORMAT_NAME, "format_version": FORMAT_VERSION, "kind": type(model).__name__,
               "meta": meta, "tensors": tensors, "checksum": _checksum(meta, tensors)}
    with atomic_path(path, overwrite=overwrite) as tmp:
        torch.save(payload, tmp)


def read_model_file(path: str | os.PathLike) -> dict[str, Any]:
    """The verified contents of a model file: ``{"kind", "meta" (dict), "tensors"}``."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ModelFileError(f"{path}: no such model file")
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
        payload = torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except Exception as exc:
        raise ModelFileError(f"{path}: not a readable rehabgp model file (truncated or of another format: "
                             f"{type(exc).__name__})") from exc
    if not isinstance(payload, dict) or payload.get("format") != FORMAT_NAME:
        raise ModelFileError(f"{path}: not a rehabgp model file (no '{FORMAT_NAME}' format marker)")
    version = payload.get("format_version")
    if version not in READABLE_VERSIONS:
        raise ModelFileError(f"{path}: model format version {version}, this rehabgp reads versions "
                             f"{', '.join(map(str, READABLE_VERSIONS))}")
    meta, tensors = payload.get("meta"), payload.get("tensors")
    if not isinstance(meta, str) or not isinstance(tensors, dict):
        raise ModelFileError(f"{path}: model file lacks its config or tensors")
    if _checksum(meta, tensors) != payload.get("checksum"):
        raise ModelFileError(f"{path}: checksum mismatch: the model file was modified or corrupted")
    content = json.loads(meta)
    if version == 1 and _names_a_constraint(content.get("config")):
        raise ModelFileError(f"{path}: format version 1 with a kernel constraint, which that version did not apply; "
                             "train the model again")
    return {"kind": payload.get("kind"), "meta": content, "tensors": tensors}


def _names_a_constraint(node: Any) -> bool:
    """Whether a config names a kernel constraint (a non-null ``*_constraint`` key) anywhere."""
    if isinstance(node, dict):
        return any((str(k).endswith("_constraint") and v is not None) or _names_a_constraint(v)
                   for k, v in node.items())
    if isinstance(node, list):
        return any(_names_a_constraint(v) for v in node)
    return False


def _recorded_device(node: Any) -> str:
    """The first ``device`` a config records (``cpu`` where none: files from before the setting)."""
    if isinstance(node, dict):
        if isinstance(node.get("device"), str):
            return node["device"]
        for value in node.values():
            found = _recorded_device(value)
            if found != "cpu":
                return found
    return "cpu"


def _on_cpu(node: Any) -> Any:
    """A config or structure with every ``device`` entry read as ``cpu`` (the file's tensors are on the CPU)."""
    if isinstance(node, dict):
        return {k: "cpu" if k == "device" and isinstance(v, str) else _on_cpu(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_on_cpu(v) for v in node]
    return node


def load_model(path: str | os.PathLike) -> Any:
    """Load a model written by :func:`save_model` (no pickled code is executed), on the CPU whatever device
    trained it (``trained_device``)."""
    content = read_model_file(path)
    classes = model_classes()
    kind = content["kind"]
    if kind not in classes:
        raise ModelFileError(f"{os.fspath(path)}: unknown model kind {kind!r}")
    meta = content["meta"]
    try:
        model = classes[kind].from_state({"config": _on_cpu(meta["config"]), "structure": _on_cpu(meta["structure"]),
                                          "tensors": content["tensors"]})
    except ModelFileError:
        raise
    except Exception as exc:
        raise ModelFileError(f"{os.fspath(path)}: model file is inconsistent: {type(exc).__name__}: {exc}") from exc
    model.file_metadata = meta.get("metadata", {})
    model.file_versions = meta.get("versions", {})
    model.trained_device = _recorded_device(meta["config"])
    return model
