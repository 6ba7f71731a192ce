"""Fixtures of the assessment tests: one shrunk model (CTK, three demonstrations and one labelled error)."""
from __future__ import annotations

from pathlib import Path

import pytest

#: a shrunk demo config: CTK only, three correct demonstrations (left out one at a time) and one error
SHRUNK = ["model.max_iter=30", "data.stride=6", "data.n_train_reps=3", "data.n_error_reps=1", "data.exercises=[CTK]",
          "progress=false", "tracking.enabled=false", "threads=1", "assessment.strategy.candidates=[2,3,4]"]


@pytest.fixture(scope="session")
def shrunk(tmp_path_factory, train_demo):
    """``(cfg, trained, source, model_path)``."""
    out = tmp_path_factory.mktemp("assessment")
    cfg, trained, source = train_demo(SHRUNK, out)
    path = Path(out) / "model.pt"
    trained.save(path)
    return cfg, trained, source, path


@pytest.fixture(scope="session")
def fitted(shrunk):
    """The default assessor fitted on the shrunk model's CTK examples."""
    from rehabgp.assessment import fitted_assessor

    cfg, trained, source, _ = shrunk
    return fitted_assessor(trained, "CTK", cfg.assessment, source=source)
