"""Fixtures of the data-loader tests: the shared KERAAL samples and synthetic files."""
from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

#: the read-only KERAAL samples (``<project>/../shared/data/keraal``), never copied into the project
KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal"

_counter = itertools.count()


def keraal_files(pattern: str) -> list[Path]:
    """Sample files matching ``pattern`` under the KERAAL folder (empty when it is absent)."""
    return sorted(KERAAL.glob(pattern)) if KERAAL.is_dir() else []


def need(path: Path) -> Path:
    if not path.exists():
        pytest.skip(f"KERAAL sample {path} not found (the shared data folder is absent)")
    return path


@pytest.fixture(scope="session")
def keraal() -> Path:
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    return KERAAL


@pytest.fixture(scope="session")
def scratch(tmp_path_factory) -> Path:
    """A session folder for files written by property tests (hypothesis forbids function fixtures)."""
    return tmp_path_factory.mktemp("scratch")


def write_file(folder: Path, name: str, data: bytes | str) -> Path:
    """Write ``data`` to a fresh sub-folder of ``folder`` under ``name``."""
    sub = folder / f"f{next(_counter)}"
    sub.mkdir()
    path = sub / name
    if isinstance(data, str):
        path.write_text(data, encoding="utf-8")
    else:
        path.write_bytes(data)
    return path


def smooth_skeleton(n_frames: int, n_joints: int, seed: int = 0) -> np.ndarray:
    """``(T, J, 3)`` smooth, non-zero positions (metres)."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(0.2, 1.5, size=(1, n_joints, 3))
    phase = rng.uniform(0, 2 * np.pi, size=(1, n_joints, 3))
    t = np.arange(n_frames)[:, None, None] / 30.0
    return base + 0.05 * np.sin(2 * np.pi * 0.5 * t + phase)


def table_text(rows: np.ndarray, crlf: bool = False) -> str:
    end = "\r\n" if crlf else "\n"
    return "".join(" ".join(f"{v:.6f}" for v in row) + " " + end for row in rows)
