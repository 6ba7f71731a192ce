"""The imitation-gap benchmark runs end to end on a shrunk model and writes its JSON document."""
import importlib.util
import json
import math
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "imitation_gap.py"
ROWS = ["latent_gmr", "latent_gmr_known_phase", "mean_demo", "mean_demo_known_phase", "part_gpr_own",
        "part_gpr_all", "demo_robot_mean", "robot_gmr"]


@pytest.fixture(scope="module")
def imitation_gap():
    if not SCRIPT.exists():
        pytest.skip(f"{SCRIPT} is not in this checkout")
    spec = importlib.util.spec_from_file_location("imitation_gap", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_imitation_gap_writes_every_row(imitation_gap, tmp_path, capsys):
    out = tmp_path / "gap.json"
    code = imitation_gap.main(["--seed", "0", "--json", str(out), "model.max_iter=3", "data.stride=12",
                               "data.exercises=[CTK,ELK]", "threads=1"])
    assert code == 0
    doc = json.loads(out.read_text())
    assert json.loads(capsys.readouterr().out) == doc
    assert set(doc["nrmse"]) == set(ROWS)
    for row in ROWS:
        values = doc["nrmse"][row]
        assert set(values) == {"CTK", "ELK", "mean"}
        assert all(math.isfinite(v) and v > 0 for v in values.values())
        assert values["mean"] == pytest.approx((values["CTK"] + values["ELK"]) / 2, abs=1e-4)
    assert set(doc["reconstruction_deg"]) == {"left_arm", "right_arm", "spine"}



def test_imitation_gap_refuses_data_without_known_phases(imitation_gap, tmp_path):
    manifest = tmp_path / "pairs.csv"
    manifest.write_text("sequence,exercise,role,label,human,robot\n")
    with pytest.raises(SystemExit, match="synthetic"):
        imitation_gap.measure(0, ["data=manifest", f"data.manifest={manifest}"], None)
