"""benchmarks/scaling.py runs end to end in its quick mode: one JSON document and a PNG (no timing is judged)."""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from benchmark_scripts import BENCHMARKS, load_script

SCRIPT = BENCHMARKS / "scaling.py"
ROW_KEYS = {"model", "N", "M", "seconds", "cpu_seconds", "iterations", "heldout_rmse_deg", "load"}


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    if not SCRIPT.exists():
        pytest.skip(f"{SCRIPT} is not in this checkout")
    out = tmp_path_factory.mktemp("scaling")
    done = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--plot", str(out / "plot.png")], cwd=out,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout), out


@pytest.mark.slow
def test_quick_rows_have_the_documented_keys(quick_run):
    doc, _ = quick_run
    assert doc["quick"] is True and doc["machine"]["threads"] == 1
    assert doc["machine"]["blas_threads"] == [1]  # every BLAS the fit uses, scipy's own included
    rows = doc["rows"]
    assert rows and all(ROW_KEYS <= set(r) for r in rows)
    assert {r["model"] for r in rows} == {"exact", "sparse"}
    sparse = [r for r in rows if r["model"] == "sparse"]
    assert sparse and all(r["M"] == doc["inducing"] for r in sparse)
    assert all(r["M"] is None for r in rows if r["model"] == "exact")
    for row in rows:
        assert row["seconds"] > 0 and row["cpu_seconds"] > 0 and row["iterations"] >= 1
        assert math.isfinite(row["heldout_rmse_deg"]) and row["heldout_rmse_deg"] > 0
        assert len(row["load"]) == 3
    # the quick lists share one N, where the two models' held-out errors are compared
    assert [g["N"] for g in doc["shared_n"]] == [200]


@pytest.mark.slow
def test_quick_plot_is_a_png(quick_run):
    from PIL import Image

    doc, out = quick_run
    path = Path(doc["plot"])
    assert path == out / "plot.png" and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(path) as image:
        image.verify()
    with Image.open(path) as image:
        assert image.format == "PNG" and image.size[0] > image.size[1] > 100  # two panels side by side


def test_size_lists():
    saved = list(sys.path)
    try:
        module = load_script("scaling")
        assert module.sizes("250, 500", [1]) == [250, 500] and module.sizes(None, [7]) == [7]
        assert module.extend_to([1000, 4000, 16000], 100000) == [1000, 4000, 16000, 64000, 100000]
        assert module.extend_to([1000], None) == [1000] and module.extend_to([1000], 500) == [1000]
        with pytest.raises(SystemExit):
            module.sizes("a,b", [1])
    finally:
        sys.path[:] = saved  # the script (and run.py, which it imports) put benchmarks/ on the path
