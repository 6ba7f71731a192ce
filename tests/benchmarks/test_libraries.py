"""benchmarks/libraries.py runs end to end in its quick mode and its comparisons mean what they say."""
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from benchmark_scripts import load_script

pytest.importorskip("sklearn", reason="the GMM comparison needs scikit-learn (the bench extra)")
pytest.importorskip("dtaidistance", reason="the DTW comparison needs dtaidistance (the bench extra)")


@pytest.fixture(scope="module")
def libraries():
    module = load_script("libraries")
    yield module
    sys.path.remove(str(Path(module.__file__).parent))


def test_quick_document(libraries, tmp_path):
    out = tmp_path / "libs.json"
    assert libraries.main(["--quick", "--repeats", "1", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    gmm = doc["gmm"]
    assert gmm["fits"] == 3 and gmm["components"] == [4]  # one case, three left-out demonstrations
    for name in ("rehabgp_time", "sklearn_kmeans", "sklearn_time"):
        assert gmm[name]["seconds_total"] > 0 and np.isfinite(gmm[name]["gmr_mse_mean"])
    # from the same initial parameters both EMs climb to the same optimum
    assert gmm["agreement_same_init"]["median_abs_loglik_diff"] < 1e-2
    assert [(r["n"], r["m"]) for r in doc["dtw"]] == [(200, 300), (600, 400)]
    for row in doc["dtw"]:
        # the project's DTW is optimal for its own cost: no other path can cost less
        assert row["dtaidistance_path_cost_ratio"] >= 1.0 - 1e-9


def test_same_initialisation_helper_reproduces_own_start(libraries):
    rng = np.random.default_rng(0)
    X = np.column_stack([np.linspace(0, 1, 60), rng.normal(size=(60, 2))])
    init = libraries._time_segments(X, 3)
    assert init["means_init"].shape == (3, 3) and np.isclose(init["weights_init"].sum(), 1.0)
    np.testing.assert_allclose(init["means_init"][0], X[:20].mean(axis=0))
