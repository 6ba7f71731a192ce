"""A parallel sweep with Hydra's joblib launcher, every job its own MLflow run, listed by rehabgp-compare."""
from __future__ import annotations

import pytest
from cli_helpers import SMALL_JOB, run_cli
from mlflow.tracking import MlflowClient


@pytest.mark.slow
def test_joblib_sweep_then_compare(tmp_path):
    sweep = ["-m", "model.latent_dim=1,2", "experiments=[mapping]", f"hydra.sweep.dir={tmp_path}/multirun",
             "tracking.experiment=sweep", *SMALL_JOB]
    done = run_cli("rehabgp-demo", *sweep, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "joblib" in done.stdout + done.stderr.lower() or (tmp_path / "multirun").is_dir()

    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    exp = client.get_experiment_by_name("sweep")
    runs = client.search_runs([exp.experiment_id])
    assert len(runs) == 2
    assert sorted(r.data.params["model.latent_dim"] for r in runs) == ["1", "2"]
    for r in runs:
        assert r.info.status == "FINISHED"
        assert "model.latent_dim=" in r.data.tags["overrides"]
        assert "mapping.CTK.therapist.rmse_deg" in r.data.metrics

    listed = run_cli("rehabgp-compare", "tracking.experiment=sweep", "metrics=[mapping.CTK.therapist.rmse_deg,seconds]",
                     "sort=mapping.CTK.therapist.rmse_deg", cwd=tmp_path)
    assert listed.returncode == 0, listed.stderr
    assert listed.stdout.count("model.latent_dim=") == 2
    values = [float(line.split()[-2]) for line in listed.stdout.splitlines() if "model.latent_dim=" in line]
    assert values == sorted(values)


def test_compare_unknown_experiment_is_one_line(tmp_path):
    from rehabgp.tracking import prepare_experiment

    prepare_experiment(f"sqlite:///{tmp_path / 'mlflow.db'}", "rehabgp")  # a store, without that experiment
    done = run_cli("rehabgp-compare", "tracking.experiment=nothing_here", cwd=tmp_path)
    assert done.returncode == 2
    assert "no experiment 'nothing_here'" in done.stderr
    assert "Traceback" not in done.stderr


def test_compare_refuses_filters_no_run_can_match(tmp_path):
    """An unknown command, status or sort metric is refused in one line (it listed no runs, or a column of '-',
    with exit 0); a known filter that matches nothing still answers 'no runs'."""
    from rehabgp.tracking import prepare_experiment

    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    prepare_experiment(uri, "rehabgp")
    client = MlflowClient(uri)
    run = client.create_run(client.get_experiment_by_name("rehabgp").experiment_id, run_name="train 2026-12-22")
    client.log_metric(run.info.run_id, "log_likelihood", -12.5)
    client.set_terminated(run.info.run_id)
    for args, words in [(["command=bogus"], "no command logs runs of that name"),
                        (["status=WHATEVER"], "expected one of FINISHED"),
                        (["sort=nonexistent.metric"], "none of the runs listed has that metric; they have "
                                                      "log_likelihood")]:
        done = run_cli("rehabgp-compare", *args, cwd=tmp_path)
        assert done.returncode == 2 and words in done.stderr and "Traceback" not in done.stderr, done.stderr
    done = run_cli("rehabgp-compare", "command=assess", "status=failed", cwd=tmp_path)
    assert done.returncode == 0 and "no runs" in done.stdout
    done = run_cli("rehabgp-compare", "sort=log_likelihood", cwd=tmp_path)
    assert done.returncode == 0 and "-12.5" in done.stdout


@pytest.mark.slow
def test_a_failing_job_of_a_sweep_leaves_the_others_finished(tmp_path):
    """Job #1's bad value is its own failure, said before its run opens: job #0 still saves its model and ends
    FINISHED (the whole pool was stopped, job #0's run left RUNNING), and the sweep exits 2 naming the job."""
    sweep = ["-m", "model.latent_dim=2,0", f"hydra.sweep.dir={tmp_path}/multirun", "tracking.experiment=sweep",
             "model.max_iter=5", "data.stride=16", "progress=false", "threads=1"]
    done = run_cli("rehabgp-train", *sweep, cwd=tmp_path, timeout=300)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "rehabgp-train: error: job #1: latent_dim must be an integer >= 1, got 0" in done.stderr
    assert "rehabgp-train: error: the sweep stopped: job #1 failed" in done.stderr
    assert "Traceback" not in done.stderr and "HYDRA_FULL_ERROR" not in done.stderr
    assert (tmp_path / "multirun" / "0" / "model.pt").is_file()
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    runs = client.search_runs([client.get_experiment_by_name("sweep").experiment_id])
    assert [(r.data.params.get("model.latent_dim"), r.info.status) for r in runs] == [("2", "FINISHED")]
