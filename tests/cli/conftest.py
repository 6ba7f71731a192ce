"""Fixtures of the command-line tests (helpers live in :mod:`cli_helpers`)."""
from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def launch_dir(tmp_path_factory) -> Path:
    """The directory every command of the session is launched from (its MLflow store lives there)."""
    return tmp_path_factory.mktemp("launch")
