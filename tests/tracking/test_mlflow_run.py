"""MLflow tracking against a real SQLite store, read back with ``MlflowClient``."""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from rehabgp.errors import ConfigError
from rehabgp.tracking import default_tracking_uri, flatten_config, prepare_experiment, resolve_tracking_uri, tracked_run
from rehabgp.tracking.mlflow_run import flatten_metrics

mlflow = pytest.importorskip("mlflow")
from mlflow.tracking import MlflowClient  # noqa: E402


@pytest.fixture(autouse=True)
def _restore_tracking_uri():
    """``mlflow.set_tracking_uri`` is process-wide (and exported to the environment): undo it."""
    env = os.environ.get("MLFLOW_TRACKING_URI")
    yield
    if mlflow.active_run() is not None:
        mlflow.end_run()
    mlflow.set_tracking_uri(None)
    if env is not None:
        os.environ["MLFLOW_TRACKING_URI"] = env


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    """One SQLite store for the module's runs (creating its tables takes seconds)."""
    return tmp_path_factory.mktemp("store")


def artifact_paths(client: MlflowClient, run_id: str, path: str | None = None) -> set[str]:
    out = set()
    for info in client.list_artifacts(run_id, path):
        if info.is_dir:
            out |= artifact_paths(client, run_id, info.path)
        else:
            out.add(info.path)
    return out


# ---------------------------------------------------------------------- flattening
def test_flatten_config_nested_mapping():
    flat = flatten_config({"model": {"latent_dim": 2, "kernel": {"name": "rbf", "ard": False}},
                           "seed": 0, "experiments": ["mapping", "adapt"], "note": None})
    assert flat == {"model.latent_dim": "2", "model.kernel.name": "rbf", "model.kernel.ard": "False", "seed": "0",
                    "experiments": '["mapping", "adapt"]', "note": "None"}
    assert all(isinstance(v, str) for v in flat.values())


def test_flatten_config_resolves_interpolations():
    cfg = OmegaConf.create({"seed": 3, "model": {"seed": "${seed}", "tol": 1e-7}, "data": {"stride": 6}})
    flat = flatten_config(cfg)
    assert flat["model.seed"] == "3" and flat["data.stride"] == "6"
    assert float(flat["model.tol"]) == 1e-7


def test_flatten_config_truncates_huge_values():
    flat = flatten_config({"blob": "x" * 10_000})
    assert len(flat["blob"]) <= 6000


def test_flatten_metrics_keeps_numbers_and_splits_pairs():
    flat = flatten_metrics({"mapping": {"CTK": {"rmse_deg": 2.5, "ok": True, "name": "x"}},
                            "pair": [1.0, 0.5], "n": 3})
    assert flat == {"mapping.CTK.rmse_deg": 2.5, "pair.mean": 1.0, "pair.std": 0.5, "n": 3.0}


# ---------------------------------------------------------------------- URIs
def test_default_uri_is_an_absolute_sqlite_file(tmp_path):
    uri = resolve_tracking_uri(None, tmp_path)
    assert uri == f"sqlite:///{tmp_path.resolve() / 'mlflow.db'}"
    assert uri == default_tracking_uri(tmp_path)
    assert resolve_tracking_uri("", tmp_path) == uri
    assert Path(uri[len("sqlite:///"):]).is_absolute()


def test_relative_sqlite_path_is_made_absolute(tmp_path):
    uri = resolve_tracking_uri("sqlite:///runs/store.db", tmp_path)
    assert uri == f"sqlite:///{(tmp_path / 'runs' / 'store.db').resolve()}"
    assert resolve_tracking_uri("sqlite:///../up.db", tmp_path / "sub") == f"sqlite:///{(tmp_path / 'up.db').resolve()}"


def test_relative_sqlite_path_defaults_to_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve_tracking_uri("sqlite:///x.db") == f"sqlite:///{tmp_path.resolve() / 'x.db'}"
    assert resolve_tracking_uri(None) == f"sqlite:///{tmp_path.resolve() / 'mlflow.db'}"


@pytest.mark.parametrize("uri", ["sqlite:////abs/path/mlflow.db", "http://localhost:5000",
                                 "https://mlflow.example.org", "file:///tmp/mlruns", "databricks://profile"])
def test_explicit_uris_are_kept(uri, tmp_path):
    assert resolve_tracking_uri(uri, tmp_path) == uri


@pytest.mark.parametrize("uri", ["mlflow.db", "not a uri", "localhost:5000", "./runs"])
def test_garbage_uri_is_a_config_error(uri, tmp_path):
    with pytest.raises(ConfigError, match="tracking.uri"):
        resolve_tracking_uri(uri, tmp_path)


# ---------------------------------------------------------------------- runs
def test_tracked_run_records_params_metrics_and_artifacts(tmp_path, store):
    cfg = OmegaConf.create({"seed": 4, "model": {"latent_dim": 2, "seed": "${seed}", "kernel": {"name": "rq"}},
                           "experiments": ["mapping"],
                           "tracking": {"uri": "sqlite:///mlflow.db", "experiment": "unit-test", "enabled": True}})
    extra = tmp_path / "model.pt"
    extra.write_bytes(b"weights")
    with tracked_run(cfg, run_name="unit", base_dir=store, output_dir=tmp_path / "out") as logger:
        run_id = logger.run_id
        logger.metrics({"rmse/CTK": 2.5, "skipped": None})
        logger.metrics({"loss": 3.0}, step=0)
        logger.metrics({"loss": 2.0}, step=1)
        logger.artifact(extra)
        logger.artifact(extra, artifact_path="models")
        logger.json({"a": 1}, "results.json")
        logger.tags({"exercise": "CTK"})
    db = store / "mlflow.db"
    assert db.is_file()
    client = MlflowClient(f"sqlite:///{db}")
    experiment = client.get_experiment_by_name("unit-test")
    assert experiment is not None
    run = client.get_run(run_id)
    assert run.info.experiment_id == experiment.experiment_id
    assert run.info.run_name == "unit" and run.info.status == "FINISHED"
    params = run.data.params
    assert params["model.latent_dim"] == "2" and params["model.seed"] == "4"
    assert params["model.kernel.name"] == "rq" and params["experiments"] == '["mapping"]'
    assert params["tracking.experiment"] == "unit-test"
    assert run.data.metrics["rmse.CTK"] == 2.5 and "skipped" not in run.data.metrics
    assert [m.value for m in client.get_metric_history(run_id, "loss")] == [3.0, 2.0]
    assert run.data.tags["exercise"] == "CTK"
    assert run.data.tags["overrides"] == "(defaults)"  # not a Hydra job: no command-line overrides
    assert run.data.tags["output_dir"] == str(tmp_path / "out")
    assert artifact_paths(client, run_id) == {"config.yaml", "model.pt", "models/model.pt", "results.json"}
    local = Path(client.download_artifacts(run_id, "config.yaml", str(tmp_path)))
    saved = OmegaConf.load(local)
    assert saved.model.seed == 4  # resolved
    results = Path(client.download_artifacts(run_id, "results.json", str(tmp_path)))
    assert json.loads(results.read_text()) == {"a": 1}
    # artifacts live beside the database, not in the working directory
    assert (store / "mlartifacts").is_dir()


def test_failed_run_is_marked_failed(store):
    cfg = OmegaConf.create({"tracking": {"uri": None, "experiment": "failing"}})
    with pytest.raises(RuntimeError, match="boom"):
        with tracked_run(cfg, base_dir=store) as logger:
            run_id = logger.run_id
            raise RuntimeError("boom")
    client = MlflowClient(default_tracking_uri(store))
    assert client.get_run(run_id).info.status == "FAILED"


def test_runs_share_one_experiment(store):
    cfg = OmegaConf.create({"tracking": {"uri": None, "experiment": "shared"}})
    ids = []
    for _ in range(2):
        with tracked_run(cfg, base_dir=store) as logger:
            ids.append(logger.run_id)
    client = MlflowClient(default_tracking_uri(store))
    experiment = client.get_experiment_by_name("shared")
    assert prepare_experiment(default_tracking_uri(store), "shared") == experiment.experiment_id
    found = {r.info.run_id for r in client.search_runs([experiment.experiment_id])}
    assert found == set(ids)


def test_disabled_tracking_records_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = OmegaConf.create({"tracking": {"enabled": False, "uri": None}})
    with tracked_run(cfg, base_dir=tmp_path) as logger:
        logger.metrics({"x": 1.0})
        logger.artifact(tmp_path / "does-not-exist")
        logger.json({}, "x.json")
        logger.tags({"a": "b"})
        assert logger.run_id == ""
    assert list(tmp_path.iterdir()) == []


def test_garbage_uri_in_a_run_is_a_config_error(tmp_path):
    cfg = OmegaConf.create({"tracking": {"uri": "nonsense"}})
    with pytest.raises(ConfigError):
        with tracked_run(cfg, base_dir=tmp_path):
            pass
