"""The imitation-gap benchmark runs end to end on a shrunk model and writes its JSON document."""
import json
import math

import numpy as np
import pytest
from benchmark_scripts import load_script

ROWS = ["latent_gmr", "latent_gmr_known_phase", "mean_demo", "mean_demo_known_phase", "part_gpr_own",
        "part_gpr_all", "demo_robot_mean", "robot_gmr"]


@pytest.fixture(scope="module")
def imitation_gap():
    return load_script("imitation_gap")


def test_imitation_gap_writes_every_row(imitation_gap, tmp_path, capsys):
    out = tmp_path / "gap.json"
    code = imitation_gap.main(["--seed", "0", "--json", str(out), "model.max_iter=3", "data.stride=12",
                               "data.exercises=[CTK,ELK]", "imitation.candidates=[2,3]", "threads=1"])
    assert code == 0
    doc = json.loads(out.read_text())
    assert json.loads(capsys.readouterr().out) == doc
    assert set(doc["nrmse"]) == set(ROWS)
    for row in ROWS:
        values = doc["nrmse"][row]
        assert set(values) == {"CTK", "ELK", "mean"}
        assert all(math.isfinite(v) and v > 0 for v in values.values())
        assert values["mean"] == pytest.approx((values["CTK"] + values["ELK"]) / 2, abs=1e-4)
    for frames in ("training_frames", "all_frames"):
        per_part = doc["reconstruction_deg"][frames]
        assert set(per_part) == {"left_arm", "right_arm", "spine"}
        assert all(set(v) == {"latent_model", "latent_gpr", "part_gpr_own", "joint_gpr"} for v in per_part.values())
    # GMR over the recorded robot angles with 2-3 components is a cruder average than the plain mean
    assert doc["nrmse"]["robot_gmr"]["mean"] > doc["nrmse"]["demo_robot_mean"]["mean"]


def test_imitation_gap_refuses_data_without_known_phases(imitation_gap, tmp_path, capsys):
    manifest = tmp_path / "pairs.csv"
    manifest.write_text("sequence,exercise,role,label,human,robot\n")
    assert imitation_gap.main(["data=manifest", f"data.manifest={manifest}"]) == 2
    err = capsys.readouterr().err.strip()
    assert "synthetic" in err and len(err.splitlines()) == 1


def test_retime_by_phase_undoes_the_generated_timing(imitation_gap):
    from rehabgp.data.synthetic import generate_dataset
    from rehabgp.errors import DataError
    from rehabgp.evaluation import resample_to, rmse

    data = generate_dataset(seed=0)
    for seq in data.select(role="therapist", label="correct", split="train"):
        # the paired robot angles are the ideal demonstration read at the sequence's phase
        truth = data.ideal_robot(seq.exercise).frames
        aligned = imitation_gap.retime_by_phase(seq.robot.frames, seq.phase, truth.shape[0])
        assert rmse(aligned, truth) < 0.7
        assert rmse(aligned, truth) < 0.6 * rmse(resample_to(seq.robot.frames, truth.shape[0]), truth)
    with pytest.raises(DataError, match="increase"):
        imitation_gap.retime_by_phase(np.zeros((3, 2)), np.array([0.0, 0.5, 0.5]), 4)
    with pytest.raises(DataError, match="does not match"):
        imitation_gap.retime_by_phase(np.zeros((3, 2)), np.array([0.0, 1.0]), 4)
