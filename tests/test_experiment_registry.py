"""Experiments are found by name through the registry (entry points, read lazily), not imported by the commands."""
from __future__ import annotations

import subprocess
import sys

import pytest

from rehabgp import experiment_registry as registry
from rehabgp.errors import ConfigError, PluginError


def test_the_project_experiments_are_registered():
    assert {"mapping", "imitation", "transfer", "assessment"} <= set(registry.registered_experiments())
    evaluate = registry.load_experiment("mapping")
    assert callable(evaluate) and evaluate.__module__ == "rehabgp_experiments.mapping"


def test_unknown_and_broken_experiments_name_themselves():
    with pytest.raises(ConfigError, match="no experiment named .nope.*imitation"):
        registry.load_experiment("nope")
    registry.register_experiment("broken_for_test", "no_such_module_xyz:evaluate", overwrite=True)
    with pytest.raises(PluginError, match="broken_for_test.*failed to load"):
        registry.load_experiment("broken_for_test")
    with pytest.raises(PluginError, match="already registered"):
        registry.register_experiment("broken_for_test", "x:y")


def test_nothing_is_imported_before_a_look_up():
    code = ("import sys, rehabgp.experiment_registry as r; r.registered_experiments(); "
            "print(any(m.startswith('rehabgp_experiments') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_the_core_imports_no_experiment_and_no_plugin():
    """Nothing under rehabgp/ imports rehabgp_experiments or rehabgp_plugins (they are found by name)."""
    from pathlib import Path

    root = Path(registry.__file__).resolve().parent
    offenders = [str(p.relative_to(root)) for p in root.rglob("*.py")
                 if any(w in p.read_text() for w in ("import rehabgp_experiments", "from rehabgp_experiments",
                                                     "import rehabgp_plugins", "from rehabgp_plugins"))]
    assert offenders == [], offenders
