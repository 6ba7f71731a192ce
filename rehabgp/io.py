"""Safe output: atomic writes that never leave a half-written file and never overwrite by accident."""
from __future__ import annotations

import json
import math
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from rehabgp.errors import ConfigError, OutputExistsError

__all__ = ["check_output", "check_suffix", "check_parent", "atomic_path", "atomic_write_text", "atomic_write_bytes",
           "json_safe", "json_text"]


def check_output(path: str | os.PathLike, overwrite: bool = False) -> Path:
    """The output file's path, refused before any work: with :class:`OutputExistsError` if it exists and
    ``overwrite`` is false, with :class:`ConfigError` if it is a folder or a folder above it is a file."""
    path = check_parent(path)
    if path.is_dir():
        raise ConfigError(f"{path}: output is a folder; expected a file path")
    if path.exists() and not overwrite:
        raise OutputExistsError(f"{path}: output exists; pass overwrite=true to replace it")
    return path


def check_suffix(path: str | os.PathLike, suffix: str, what: str, key: str = "output") -> Path:
    """``path``, refused with :class:`ConfigError` unless its name ends in ``suffix`` (any case): a model file
    named ``.json``, or a Move JSON named ``.txt``, would be taken for another kind of file by the commands
    that read it back.

    :param what: what the file holds, for the message (``"a model file"``).
    """
    path = Path(path)
    if path.suffix.lower() != suffix and not path.is_dir():  # a folder: check_output says that, more plainly
        raise ConfigError(f"{key}={path.name}: writes {what} (name it <something>{suffix})")
    return path


def check_parent(path: str | os.PathLike) -> Path:
    """``path``, refused with :class:`ConfigError` where the nearest existing folder above it is a file (the
    output could never be created there)."""
    path = Path(path)
    above = next((p for p in path.parents if p.exists()), None)
    if above is not None and not above.is_dir():
        raise ConfigError(f"{path}: output cannot be written, {above} is a file, not a folder")
    return path


@contextmanager
def atomic_path(path: str | os.PathLike, overwrite: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``, else delete it."""
    path = check_output(path, overwrite)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp creates 0600; outputs get the usual permissions
    try:
        yield tmp_path
        if path.exists() and not overwrite:  # appeared meanwhile
            raise OutputExistsError(f"{path}: output exists; pass overwrite=true to replace it")
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def atomic_write_text(path: str | os.PathLike, text: str, overwrite: bool = False) -> Path:
    with atomic_path(path, overwrite) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def atomic_write_bytes(path: str | os.PathLike, data: bytes, overwrite: bool = False) -> Path:
    with atomic_path(path, overwrite) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def json_safe(value: Any) -> Any:
    """``value`` with what JSON cannot hold made plain: NaN and infinities become ``null`` (a metric undefined on
    the data, e.g. an AUC without incorrect cases), numpy scalars and arrays numbers and lists, tuples lists."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):  # numpy arrays and scalars
        return json_safe(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(value: Any, indent: int | None = 2, default: Any = None) -> str:
    """Strict JSON text of ``value`` (:func:`json_safe`; no bare ``NaN``, which strict parsers refuse)."""
    return json.dumps(json_safe(value), indent=indent, allow_nan=False, default=default)
