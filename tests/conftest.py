"""Fixtures shared by every test folder."""
from __future__ import annotations

import subprocess
import sys
from typing import Callable

import pytest


@pytest.fixture
def run_main(capfd, monkeypatch) -> Callable[..., subprocess.CompletedProcess]:
    """``run_main(main, prog, *args)``: a command's ``main()`` run in this process, as a CompletedProcess."""

    def run(main: Callable[[], None], prog: str, *args: str) -> subprocess.CompletedProcess:
        capfd.readouterr()
        monkeypatch.setattr(sys, "argv", [prog, *args])
        code = 0
        try:
            main()
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        out, err = capfd.readouterr()
        return subprocess.CompletedProcess([prog, *args], code, out, err)

    return run
