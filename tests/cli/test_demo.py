"""``rehabgp-demo`` end to end on a shrunk configuration."""
from __future__ import annotations

import json

import pytest
from cli_helpers import SMALL_JOB, artifact_paths, mlflow_client, run_cli, runs_named


@pytest.fixture(scope="module")
def demo(launch_dir):
    run_dir = launch_dir / "demo_run"
    proc = run_cli("rehabgp-demo", "experiments=[mapping]", *SMALL_JOB, f"hydra.run.dir={run_dir}", cwd=launch_dir)
    assert proc.returncode == 0, proc.stderr
    return proc, run_dir


def test_demo_writes_results_with_the_mapping(demo):
    proc, run_dir = demo
    results_path = run_dir / "results.json"
    assert results_path.is_file() and (run_dir / "model.pt").is_file()
    results = json.loads(results_path.read_text())
    assert {"train", "mapping", "seconds"} <= set(results)
    mapping = results["mapping"]
    assert list(mapping) == ["CTK"]  # data.exercises=[CTK]
    for role in ("therapist", "patient"):
        entry = mapping["CTK"][role]
        assert set(entry) == {"rmse_deg", "nrmse", "mean_pose_rmse_deg"}
        assert 0 < entry["rmse_deg"] < 0.5 * entry["mean_pose_rmse_deg"], entry
    assert results["train"]["train_frames"] > 0
    assert f"results written to {results_path}" in proc.stdout


def test_demo_prints_its_table(demo):
    proc, run_dir = demo
    out = proc.stdout
    assert "Human -> robot mapping of held-out sequences" in out
    header = next(line for line in out.splitlines() if "RMSE (deg)" in line)
    assert "exercise" in header and "mean-pose RMSE (deg)" in header
    results = json.loads((run_dir / "results.json").read_text())
    rows = [line.split() for line in out.splitlines() if line.startswith("CTK")]
    assert len(rows) == 2
    patient = next(r for r in rows if r[1] == "patient")
    assert patient[-3] == f"{results['mapping']['CTK']['patient']['rmse_deg']:.2f}"


def test_demo_run_is_tracked(demo, launch_dir):
    _, run_dir = demo
    runs = runs_named(launch_dir, "demo")
    assert len(runs) == 1
    run = runs[0]
    assert run.info.status == "FINISHED"
    assert run.data.params["experiments"] == '["mapping"]' and run.data.params["model.max_iter"] == "15"
    results = json.loads((run_dir / "results.json").read_text())
    metrics = run.data.metrics
    assert metrics["mapping.CTK.patient.rmse_deg"] == pytest.approx(results["mapping"]["CTK"]["patient"]["rmse_deg"])
    assert "train.log_likelihood" in metrics and "seconds" in metrics
    assert {"config.yaml", "results.json", "model.pt"} <= artifact_paths(mlflow_client(launch_dir), run.info.run_id)


@pytest.mark.slow
def test_two_experiments_side_by_side_are_tracked_as_one_run(tmp_path):
    """threads=2: the experiments run in two worker processes; their tables print in order, their metrics and
    figures reach the run's store through the parent, and each stage's seconds are recorded."""
    run_dir = tmp_path / "run"
    proc = run_cli("rehabgp-demo", "experiments=[transfer,mapping]", *SMALL_JOB, "threads=2", "data.n_error_reps=1",
                   f"hydra.run.dir={run_dir}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout
    assert out.index("Table 2") < out.index("Human -> robot mapping of held-out sequences")
    results = json.loads((run_dir / "results.json").read_text())
    assert set(results["stage_seconds"]) == {"train", "transfer", "mapping"}
    runs = runs_named(tmp_path, "demo")
    assert len(runs) == 1 and runs[0].info.status == "FINISHED"
    metrics = runs[0].data.metrics
    assert metrics["mapping.CTK.patient.rmse_deg"] == pytest.approx(results["mapping"]["CTK"]["patient"]["rmse_deg"])
    assert any(k.startswith("transfer.CTK.") for k in metrics)
    assert "stage_seconds.transfer" in metrics
    assert "figures/transfer_CTK.png" in artifact_paths(mlflow_client(tmp_path), runs[0].info.run_id)
