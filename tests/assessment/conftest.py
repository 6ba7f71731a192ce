"""Fixtures of the assessment tests: one shrunk model (CTK, three demonstrations and one labelled error)."""
from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_module

#: a shrunk demo config: CTK only, three correct demonstrations (left out one at a time) and one error
SHRUNK = ["model.max_iter=30", "data.stride=6", "data.n_train_reps=3", "data.n_error_reps=1", "data.exercises=[CTK]",
          "progress=false", "tracking.enabled=false", "threads=1", "assessment.strategy.candidates=[2,3,4]"]


@pytest.fixture(scope="session")
def shrunk(tmp_path_factory):
    """``(cfg, trained, source, model_path)``."""
    from rehabgp.workflow import train

    out = tmp_path_factory.mktemp("assessment")
    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("demo", overrides=SHRUNK + [f"paths.output_dir={out}", f"paths.launch_dir={out}"])
    trained, _, source = train(cfg)
    path = Path(out) / "model.pt"
    trained.save(path)
    return cfg, trained, source, path


@pytest.fixture(scope="session")
def fitted(shrunk):
    """The default assessor fitted on the shrunk model's CTK examples."""
    from rehabgp.assessment import fitted_assessor

    cfg, trained, source, _ = shrunk
    return fitted_assessor(trained, "CTK", cfg.assessment, source=source)
