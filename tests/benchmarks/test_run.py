"""The benchmark suite runs end to end in its quick mode and writes its JSON document (no timing is judged)."""
import json
import math
import sys
from pathlib import Path

import pytest
from benchmark_scripts import load_script

@pytest.fixture(scope="module")
def suite():
    module = load_script("run")
    yield module
    sys.path.remove(str(Path(module.__file__).parent))  # the suite imports its data helpers from beside it


def test_quick_scaling_and_latency(suite, tmp_path, capsys):
    out = tmp_path / "bench.json"
    result = suite.main(["--quick", "--sections", "scaling,latency", "--threads", "2", "--json", str(out)])
    doc = json.loads(out.read_text())
    assert doc["quick"] is True and list(doc["sections"]) == ["scaling", "latency"]
    assert doc["sections"] == json.loads(json.dumps(result["sections"], default=str))
    scaling = doc["sections"]["scaling"]["rows"]
    assert scaling and all(math.isfinite(r["seconds"]) and r["seconds"] > 0 for r in scaling)
    latency = doc["sections"]["latency"]["rows"]
    assert [r["model"] for r in latency][0] == "exact"
    for row in latency:
        assert 0 < row["frame_p50_ms"] <= row["frame_p99_ms"] <= row["frame_max_ms"]
        # the numpy fast path gives the model's own angles
        assert row["max_abs_diff_deg"] < 1e-6
        assert 0 < row["api_frame_p50_ms"] <= row["api_frame_p99_ms"]  # the documented API, one frame at a time
    printed = capsys.readouterr().out
    assert "(3) inference latency" in printed


def test_unknown_section_is_a_usage_error(suite):
    with pytest.raises(SystemExit) as exc:
        suite.main(["--quick", "--sections", "nonsense"])
    assert exc.value.code == 2


def test_quick_gmr_and_gpy_settings(suite, tmp_path):
    out = tmp_path / "bench.json"
    suite.main(["--quick", "--sections", "gmr", "--threads", "1", "--json", str(out)])
    rows = json.loads(out.read_text())["sections"]["gmr"]["rows"]
    assert [r["cv_frames"] for r in rows] == ["default", "every frame"]
    assert all(r["seconds"] > 0 and len(r["counts"]) == r["parts"] for r in rows)
    assert suite.parse_model_args("default;warm_levels=2,warm_iters=1.0") == [{}, {"warm_levels": 2, "warm_iters": 1.0}]
    with pytest.raises(SystemExit):
        suite.parse_model_args("warm_levels")


def test_quick_api_rows_and_the_variance_within_its_tolerance(suite, tmp_path):
    out = tmp_path / "bench.json"
    suite.main(["--quick", "--sections", "api", "--threads", "1", "--json", str(out)])
    section = json.loads(out.read_text())["sections"]["api"]
    calls = {(r["call"], r["variant"]) for r in section["rows"]}
    assert ("map_to_robot", "fast variance") in calls and ("spine", "torch path") in calls
    assert all(0 < r["p50_ms"] <= r["p99_ms"] for r in section["rows"])
    assert section["within_tol"] and section["max_variance_error_over_signal"] <= section["variance_tol"]


def test_the_busy_neighbour_variant_fits_in_its_own_process():
    import subprocess

    script = Path(__file__).resolve().parents[2] / "benchmarks" / "busy_neighbour.py"
    done = subprocess.run([sys.executable, str(script), "--child", "1 thread", "2"], capture_output=True,
                          text=True, check=True)
    row = json.loads(done.stdout.strip().splitlines()[-1])
    assert row["threads"] == 1 and row["seconds"] > 0 and row["evaluations"] >= 2


def test_quick_gpy_rows_report_the_held_out_error(suite, tmp_path):
    out = tmp_path / "bench.json"
    suite.main(["--quick", "--sections", "gpy", "--threads", "1", "--gpy-data", "tanh_curves", "--json", str(out)])
    rows = json.loads(out.read_text())["sections"]["gpy"]["rows"]
    assert [r["n"] for r in rows] == [150, 300]
    for row in rows:
        # reconstruction of unseen rows through the back constraint: far better than their mean, not perfect
        assert 0.0 < row["rehabgp_held_out"] < 0.5
        if "gpy_nll" in row:
            assert 0.0 < row["gpy_held_out"] < 0.5


def test_held_out_rows_share_the_training_rows_standardisation():
    import numpy as np
    from bench_data import single_view, single_view_held_out, tanh_curves, tanh_curves_held_out

    Y, Yt = tanh_curves(200), tanh_curves_held_out(200)
    assert Yt.shape == (198, 49) and np.isfinite(Yt).all()
    assert not np.isin(Yt, Y).any()  # other rows, fresh noise
    # the same curves and map: the same statistics, to the sampling
    assert np.abs(Yt.mean(0) - Y.mean(0)).max() < 0.05 and abs(Yt.std() / Y.std() - 1.0) < 0.05
    K, Kt = single_view(300), single_view_held_out(300)
    assert Kt.shape[1] == K.shape[1] == 49 and Kt.shape[0] > 300
    assert abs(K.mean()) < 1e-12 and abs(Kt.mean()) > 1e-6  # centred by the training rows, not by their own
