"""Where a run reads and writes: the launch directory, the run directory, inputs and outputs.

Hydra (>= 1.2, ``hydra.job.chdir: false``) does not change the working directory, so every
user-given input resolves from the launch directory (``cfg.paths.launch_dir``) and every
relative output goes into the run's directory (``cfg.paths.output_dir``, Hydra's
``runtime.output_dir``). A failed run's directory is removed again only where this run created it
(:class:`RecordRunDir` notes, before Hydra creates it, which folders existed).
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

__all__ = ["launch_dir", "output_dir", "resolve_input", "output_path", "input_file", "RecordRunDir",
           "discard_run_dir", "RECORD_RUN_DIR"]

#: the ``_target_`` of :class:`RecordRunDir`, as a command's Hydra config names it
RECORD_RUN_DIR = "rehabgp.paths.RecordRunDir"


def launch_dir(cfg: DictConfig) -> Path:
    """The directory the command was launched from (Hydra does not change the working directory)."""
    return Path(str(cfg.paths.launch_dir))


def output_dir(cfg: DictConfig) -> Path:
    """The run's output directory, created if needed: ``cfg.paths.output_dir`` (Hydra's runtime output dir)."""
    path = Path(str(cfg.paths.output_dir))
    path.mkdir(parents=True, exist_ok=True)
    return path


def resolve_input(cfg: DictConfig, path: str | os.PathLike) -> Path:
    """A user-given path (``~`` expanded), relative to the launch directory unless absolute."""
    p = Path(os.path.expanduser(str(path)))
    return p if p.is_absolute() else launch_dir(cfg) / p


def output_path(cfg: DictConfig, name: str | os.PathLike) -> Path:
    """An output path (``~`` expanded): absolute, or relative to the run's output directory."""
    p = Path(os.path.expanduser(str(name)))
    return p if p.is_absolute() else output_dir(cfg) / p


def input_file(cfg: DictConfig, key: str, what: str = "file", expected: str | None = None) -> Path:
    """The file named by ``cfg.<key>`` (launch-relative), refused in one line if missing or a directory.

    :param what: what the file is, for the message (``"model file"``).
    :param expected: what it should hold, e.g. the formats read.
    """
    from rehabgp.errors import ConfigError, DataError

    hint = f" ({expected})" if expected else ""
    value = OmegaConf.select(cfg, key)  # None where missing (``???``) or absent
    if value in (None, ""):
        raise ConfigError(f"{key}=PATH is required: a {what}{hint}")
    path = resolve_input(cfg, str(value))
    if path.is_dir():
        raise DataError(f"{key}= names a directory, not a {what}{hint}", path)
    if not path.is_file():
        raise DataError(f"no such {what} ({key}=){hint}", path)
    return path


#: the folders the current run's directory brought into being: ``(run dir, the highest one created)``, and
#: ``record``: an earlier run's Hydra record in that directory (its folder and files), put back if this run fails
_created: dict[str, Any] = {}


class RecordRunDir(Callback):
    """Note, before Hydra creates a single run's directory, the highest folder of its path that is new.

    Hydra resolves ``hydra.run.dir`` (its ``${now:...}`` cached on the config) and creates it with its
    missing parents after this callback; :func:`discard_run_dir` removes at most those.
    """

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        _created.clear()
        try:
            from hydra.core.hydra_config import HydraConfig

            HydraConfig.instance().set_config(config)  # for ${hydra:...} in the run dir; run_job sets it again
            run_dir = Path(os.path.abspath(str(OmegaConf.select(config, "hydra.run.dir"))))
        except Exception:  # an unresolvable run dir: Hydra says what is wrong; nothing is recorded
            return
        record = run_dir / str(OmegaConf.select(config, "hydra.output_subdir") or ".hydra")
        if record.is_dir():  # Hydra rewrites it before the command can refuse; a refused run puts it back
            _created["record"] = (record, {p.name: p.read_bytes() for p in record.iterdir() if p.is_file()})
        top = None
        for folder in [run_dir, *run_dir.parents]:
            if folder.exists():
                break
            top = folder
        if top is not None:
            _created.update(run=run_dir, top=top)


def discard_run_dir() -> bool:
    """Remove a single run's directory if this run created it and Hydra's own files are all it holds
    (the run failed before writing), with the empty parents the run created; whether it was removed. In a
    directory an earlier run made, that run's Hydra record (``.hydra/``) is put back as it was."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    record = _created.pop("record", None)
    if record is not None:
        folder, files = record
        if folder.is_dir():
            for p in folder.iterdir():
                if p.is_file() and p.name not in files:
                    p.unlink()
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in files.items():
            (folder / name).write_bytes(data)

    try:
        hc = HydraConfig.get()
        if hc.mode != RunMode.RUN:
            return False
        out = Path(os.path.abspath(hc.runtime.output_dir))
        keep = {hc.output_subdir or ".hydra", f"{hc.job.name}.log"}
    except Exception:  # not under Hydra
        return False
    run, top = _created.get("run"), _created.get("top")
    if run is None or top is None or run != out or not out.is_dir():
        return False
    if any(p.name not in keep for p in out.iterdir()):
        return False
    shutil.rmtree(out, ignore_errors=True)
    if out != top:
        for parent in out.parents:  # the empty parents above it, up to the highest one this run created
            try:
                parent.rmdir()
            except OSError:
                break
            if parent == top:
                break
    return True
