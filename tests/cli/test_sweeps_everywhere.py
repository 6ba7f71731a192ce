"""Every command sweeps (-m) through the joblib launcher into multirun/<command>/..., each job its own
MLflow run; rehabgp-compare lists any command's runs with their status, its own metrics, and never fails."""
from __future__ import annotations

import pytest
from cli_helpers import SMALL_JOB, mlflow_client, run_cli


@pytest.fixture(scope="module")
def swept(tmp_path_factory):  # about 2 minutes on 2 busy cores: the tests using it are marked slow
    root = tmp_path_factory.mktemp("sweep")
    done = run_cli("rehabgp-train", "-m", "model.latent_dim=1,2", *SMALL_JOB, cwd=root, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return root, done


@pytest.mark.slow
def test_train_sweeps_in_parallel_with_joblib(swept):
    root, done = swept
    sweeps = list((root / "multirun" / "train").glob("*/*"))
    assert len(sweeps) == 1, "one sweep folder under multirun/<command>/<date>/<time>"
    text = (sweeps[0] / "multirun.yaml").read_text()
    assert "JoblibLauncher" in text and "n_jobs: 2" in text
    assert sorted(p.name for p in sweeps[0].iterdir() if p.is_dir()) == ["0", "1"]
    assert all((sweeps[0] / job / "model.pt").is_file() for job in ("0", "1"))
    assert not (root / "outputs").exists()
    client = mlflow_client(root)
    runs = client.search_runs([client.get_experiment_by_name("rehabgp").experiment_id])
    assert sorted(r.data.params["model.latent_dim"] for r in runs) == ["1", "2"]
    assert {r.info.status for r in runs} == {"FINISHED"} and {r.info.run_name for r in runs} == {"train"}


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A real MLflow store with runs of three commands, one of them FAILED (written through MlflowClient)."""
    from mlflow.tracking import MlflowClient

    from rehabgp.tracking import prepare_experiment

    root = tmp_path_factory.mktemp("store")
    uri = f"sqlite:///{root / 'mlflow.db'}"
    exp = prepare_experiment(uri, "rehabgp")
    client = MlflowClient(uri)
    for name, status, metrics, overrides in [
            ("train", "FINISHED", {"log_likelihood": 120.5, "train_frames": 90.0, "train_seconds": 3.0}, "seed=1"),
            ("train", "FINISHED", {"log_likelihood": 80.25, "train_frames": 90.0, "train_seconds": 2.0}, "seed=2"),
            ("predict", "FAILED", {"frames": 12.0}, "input=a.txt"),
            ("replay move", "FINISHED", {"replay.frames": 30.0, "replay.limit_violations": 0.0}, "input=m.json")]:
        run = client.create_run(exp, run_name=name, tags={"overrides": overrides})
        for key, value in metrics.items():
            client.log_metric(run.info.run_id, key, value)
        client.set_terminated(run.info.run_id, status=status)
    return root


@pytest.mark.slow
def test_compare_lists_a_commands_runs_with_status_and_its_metrics(store):
    trained = run_cli("rehabgp-compare", "command=train", cwd=store)
    assert trained.returncode == 0, trained.stderr
    rows = [ln for ln in trained.stdout.splitlines() if "seed=" in ln]
    assert len(rows) == 2 and all(" train " in r and " FINISHED " in r for r in rows)
    header = next(ln for ln in trained.stdout.splitlines() if ln.startswith("run "))
    assert header.split()[:4] == ["run", "command", "status", "overrides"]
    assert "log_likelihood" in header and "train_seconds" in header
    assert all(" - " not in r.split("FINISHED", 1)[1] for r in rows), "train's own metrics are filled in"

    everything = run_cli("rehabgp-compare", cwd=store)
    assert everything.returncode == 0, everything.stderr
    assert " FAILED " in everything.stdout and everything.stdout.count(" FINISHED ") == 3
    assert " replay " in everything.stdout and "replay.frames" in everything.stdout  # every command gets columns
    only_failed = run_cli("rehabgp-compare", "status=FAILED", cwd=store)
    assert only_failed.stdout.count(" FAILED ") == 1 and " FINISHED " not in only_failed.stdout

    ranked = run_cli("rehabgp-compare", "command=train", "sort=log_likelihood", "descending=true", cwd=store)
    assert [ln.split()[3] for ln in ranked.stdout.splitlines() if "seed=" in ln] == ["seed=1", "seed=2"]


def test_compare_on_an_empty_result_is_one_line(store):
    done = run_cli("rehabgp-compare", "command=assess", cwd=store)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("no runs") and len(done.stdout.strip().splitlines()) == 1
    assert "Traceback" not in done.stderr


def test_compare_where_nothing_was_logged_is_one_line_and_creates_no_store(tmp_path):
    done = run_cli("rehabgp-compare", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("no runs (no command has logged one here)")
    assert not (tmp_path / "mlflow.db").exists()
