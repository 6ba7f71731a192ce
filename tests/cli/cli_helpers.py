"""Running the console scripts for real (imported by name: the test folders are not packages,
so this module's name is unique across them)."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

#: overrides that shrink a training job to seconds (one CTK repetition, every 8th frame, 15 iterations)
SMALL_JOB = ["model.max_iter=15", "data.stride=8", "data.n_train_reps=1", "data.n_error_reps=0",
             "data.exercises=[CTK]", "progress=false", "threads=1"]


def start_cli(command: str, *args: str, cwd: Path) -> subprocess.Popen:
    """Start an installed console script; its environment holds no MLflow or Hydra settings of ours."""
    exe = shutil.which(command)
    if exe is None:
        pytest.fail(f"console script {command!r} is not installed (pip install -e .)")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("MLFLOW_", "HYDRA_"))}
    proc = subprocess.Popen([exe, *args], cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.args_text = " ".join([command, *args])
    return proc


def finish(proc: subprocess.Popen, timeout: float = 300) -> subprocess.CompletedProcess:
    """Wait for a started command (once; later calls return the same result)."""
    done = getattr(proc, "result", None)
    if done is None:
        try:
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
            pytest.fail(f"{proc.args_text} ran over {timeout} s:\n{err}")
        done = proc.result = subprocess.CompletedProcess(proc.args, proc.returncode, out, err)
    return done


def run_cli(command: str, *args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run an installed console script to its end."""
    return finish(start_cli(command, *args, cwd=cwd), timeout)


def stderr_lines(proc: subprocess.CompletedProcess) -> list[str]:
    return [line for line in proc.stderr.splitlines() if line.strip()]


def assert_one_line_error(proc: subprocess.CompletedProcess, command: str, *words: str) -> str:
    """Exit status 2 and exactly one line on stderr naming the problem, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = stderr_lines(proc)
    assert len(lines) == 1, proc.stderr
    line = lines[0]
    assert line.startswith(f"{command}: error: "), line
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    for word in words:
        assert word in line, line
    return line


def mlflow_client(launch: Path):
    from mlflow.tracking import MlflowClient

    db = launch / "mlflow.db"
    assert db.is_file(), "the default store is <launch dir>/mlflow.db"
    return MlflowClient(f"sqlite:///{db}")


def runs_named(launch: Path, name: str) -> list:
    client = mlflow_client(launch)
    experiment = client.get_experiment_by_name("rehabgp")
    assert experiment is not None
    return [r for r in client.search_runs([experiment.experiment_id]) if r.info.run_name == name]


def artifact_paths(client, run_id: str, path: str | None = None) -> set[str]:
    out = set()
    for info in client.list_artifacts(run_id, path):
        out |= artifact_paths(client, run_id, info.path) if info.is_dir else {info.path}
    return out
