"""Bad settings are refused in one line before any work: no run directory, no MLflow store, no model file."""
from __future__ import annotations

import pytest
from cli_helpers import assert_one_line_error


@pytest.mark.parametrize("command, args, words", [
    ("rehabgp-train", ["model.optimizer=sgd"], ["optimizer must be 'lbfgs', 'torch_lbfgs' or 'adam', got 'sgd'"]),
    ("rehabgp-train", ["threads=-3"], ["threads must be an integer >= 1, or null"]),
    ("rehabgp-train", ["data.stride=0"], ["data.stride must be an integer >= 1"]),
    ("rehabgp-train", ["kernel.ard=maybe"], ["kernel.ard=maybe: expected a boolean"]),
    ("rehabgp-train", ["tracking.enabled=maybe"], ["tracking.enabled=maybe: expected a boolean"]),
    ("rehabgp-train", ["kernel.ard=auto"], ["kernel.ard=auto: expected a boolean (true or false)"]),
    ("rehabgp-train", ["data=manifest", "data.mirror=maybe"], ["data.mirror=maybe: expected true, false or auto"]),
    ("rehabgp-train", ["output=model.json"], ["output=model.json: writes a model file (name it <something>.pt)"]),
    ("rehabgp-imitate", ["exercise=CTK", "rate=-5"], ["rate (Hz of the written motion) must be a positive number"]),
    ("rehabgp-imitate", ["exercise=CTK", "output=ideal.txt"], ["output=ideal.txt: writes a pypot Move JSON"]),
    ("rehabgp-predict", ["model_path=m.pt", "input=r.txt", "output=move.txt"], ["output=move.txt: writes a pypot"]),
    ("rehabgp-adapt", ["model_path=m.pt", "patient=r.txt", "exercise=CTK", "output=adapted.json"],
     ["output=adapted.json: writes a model file"]),
])
def test_a_bad_setting_is_one_line_and_leaves_nothing(command, args, words, tmp_path, monkeypatch, run_main):
    """In this process (``main()`` as the console script calls it), from an empty launch folder."""
    import importlib

    monkeypatch.chdir(tmp_path)
    main = importlib.import_module(f"rehabgp.cli.{command.removeprefix('rehabgp-')}").main
    extra = ["model.max_iter=2", "progress=false"] if command == "rehabgp-train" else []
    assert_one_line_error(run_main(main, command, *args, *extra), command, *words)
    assert sorted(p.name for p in tmp_path.iterdir()) == [], "nothing may be written"
