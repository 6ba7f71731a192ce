"""Fixtures of the simulation tests: the shared KERAAL samples (read-only, never copied)."""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest

KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal"


@pytest.fixture(scope="session")
def keraal() -> Path:
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    return KERAAL.resolve()


@pytest.fixture(autouse=True)
def _quiet_wrist_warnings():
    logging.getLogger("rehabgp_plugins.poppy_humanoid.program").setLevel(logging.ERROR)
    yield


def robot_share(img: np.ndarray, background=None) -> float:
    """The share of pixels that differ clearly from the background (the top-left pixel)."""
    img = np.asarray(img, dtype=np.float64)
    bg = img[0, 0] if background is None else np.asarray(background, dtype=np.float64)
    return float(np.mean(np.abs(img - bg).sum(axis=2) > 60))


@pytest.fixture(scope="session")
def share():
    return robot_share
