"""Fixtures of the Poppy Humanoid plugin's tests: the shared reference data (read-only, never copied)."""
import logging
from pathlib import Path

import numpy as np
import pytest

#: the read-only reference data (``<project>/../shared/data``), never copied into the project
SHARED = Path(__file__).resolve().parents[3] / ".." / "shared" / "data"
OFFICIAL_URDF = SHARED / "poppy_humanoid_urdf" / "robots" / "Poppy_Humanoid.URDF"
KERAAL = SHARED / "keraal"


@pytest.fixture(scope="session")
def official_urdf() -> Path:
    if not OFFICIAL_URDF.is_file():
        pytest.skip(f"official Poppy URDF not found at {OFFICIAL_URDF.resolve()} (shared, read-only data)")
    return OFFICIAL_URDF.resolve()


@pytest.fixture(scope="session")
def keraal() -> Path:
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    return KERAAL.resolve()


@pytest.fixture(scope="session")
def poppy():
    from rehabgp.robots import load_robot

    return load_robot("poppy_humanoid", head=True)


@pytest.fixture(autouse=True)
def _quiet_wrist_warnings():
    logging.getLogger("rehabgp_plugins.poppy_humanoid.program").setLevel(logging.ERROR)
    yield


@pytest.fixture(scope="session")
def fk():
    """``fk(angles (T, M) degrees, motors) -> {link: (R, p)}`` through the conversion layer (numpy)."""
    from rehabgp_plugins.poppy_humanoid.conversion import to_sim
    from rehabgp_plugins.poppy_humanoid.kinematics import forward_kinematics

    def run(angles, motors):
        return forward_kinematics(to_sim(np.atleast_2d(angles), motors))

    return run
