"""Every command checks its command line before it starts: one line naming the key and what it takes, exit 2,
no run directory; runs land in outputs/<command>/<date>/<time>; the commands import nothing heavy to answer."""
from __future__ import annotations

import subprocess
import sys
from importlib.metadata import entry_points

import pytest
from cli_helpers import assert_one_line_error, run_cli


def commands() -> dict[str, str]:
    """Every installed rehabgp command of the package's CLI layer (new ones included), name -> module."""
    found = {ep.name: ep.value.split(":")[0] for ep in entry_points(group="console_scripts")
             if ep.name.startswith("rehabgp-") and ep.value.startswith("rehabgp.cli.")}
    assert {"rehabgp-train", "rehabgp-predict", "rehabgp-samples", "rehabgp-compare"} <= set(found)
    return found


COMMANDS = sorted(commands())


@pytest.mark.parametrize("command", COMMANDS)
def test_an_unknown_key_is_one_line_and_no_run_directory(command, tmp_path):
    proc = run_cli(command, "nosuchkey=1", cwd=tmp_path, timeout=120)
    assert_one_line_error(proc, command, "nosuchkey: unknown key", "the config has")
    assert not (tmp_path / "outputs").exists() and not list(tmp_path.glob("*.log"))


@pytest.mark.parametrize("command", COMMANDS)
def test_help_answers_without_importing_the_models(command):
    module = commands()[command]
    code = f"import sys, {module}; print(sorted(m for m in ('torch', 'mlflow', 'pybullet') if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]", f"{module} imports {done.stdout.strip()} before it runs"
    helped = run_cli(command, "--help", cwd=".", timeout=120)
    assert helped.returncode == 0 and "Override anything in the config" in helped.stdout


@pytest.mark.parametrize("args, words", [
    (["model.latentdim=3"], ["model.latentdim: unknown key", "did you mean 'latent_dim'", "model has"]),
    (["+model.latentdim=3"], ["SharedGPLVM takes no argument 'latentdim'", "did you mean 'latent_dim'"]),
    (["+kernel.lengthscal=3"], ["kernel takes no key 'lengthscal'", "did you mean 'lengthscale'"]),
    (["+data.foo=1"], ["SyntheticSource takes no argument 'foo'", "n_train_reps"]),
    (["kernel=matern"], ["kernel=matern: no such option of kernel", "choices: matern32, matern52, rbf, rq"]),
    (["-m", "kernel=rbf,materne"], ["kernel=materne: no such option"]),
    (["model.latent_dim=abc"], ["model.latent_dim=abc: expected a number (default 3)"]),
    (["overwrite=7"], ["overwrite=7: expected a boolean"]),
    (["threads=abc"], ["threads=abc: expected an integer or null (default None)"]),
    (["seed=1.5"], ["seed=1.5: expected an integer (default 0)"]),
    (["+outputs=x.pt"], ["+outputs: the config takes no key 'outputs'", "did you mean 'output'"]),
    (["model=nope"], ["model=nope: no such option of model", "shared_gplvm"]),
    (["hydra/launcher=nope"], ["hydra/launcher=nope: no such option", "local"]),
    (["model.max_iter=[1,2"], ["cannot read the overrides"]),
])
def test_config_mistakes_name_the_key_and_the_choices(args, words, tmp_path):
    proc = run_cli("rehabgp-train", *args, cwd=tmp_path, timeout=120)
    assert_one_line_error(proc, "rehabgp-train", *words)
    assert not (tmp_path / "outputs").exists() and not (tmp_path / "multirun").exists()


def test_inputs_are_checked_before_any_work(tmp_path):
    (tmp_path / "model.pt").write_bytes(b"x")
    (tmp_path / "taken.json").write_text("{}")
    cases = [
        ("rehabgp-predict", ["model_path=model.pt", f"input={tmp_path}", "output=a.json"], ["names a directory"]),
        ("rehabgp-predict", ["model_path=nowhere.pt", "input=x.txt", "output=a.json"], ["no such model file"]),
        ("rehabgp-predict", ["model_path=model.pt", "input=x.txt", "output=taken.json"], ["output exists"]),
        ("rehabgp-predict", ["model_path=model.pt", "input=taken.json", "output=b.json", "safety=loose"],
         ["safety='loose': expected one of limit, strict"]),
        ("rehabgp-replay", [f"input={tmp_path}"], ["names a directory"]),
        ("rehabgp-replay", ["input=taken.json", f"output_dir={tmp_path}", "name=taken"], []),
        ("rehabgp-imitate", ["exercise=CTK", "model_path=nowhere.pt"], ["no such model file"]),
        ("rehabgp-adapt", ["model_path=nowhere.pt", "patient=x.txt", "exercise=CTK"], ["no such model file"]),
        ("rehabgp-samples", ["output_dir=taken.json"], ["names a file"]),
    ]
    (tmp_path / "taken_report.json").write_text("{}")  # the replay's report exists: refused before any work
    for command, args, words in cases:
        proc = run_cli(command, *args, cwd=tmp_path, timeout=120)
        assert_one_line_error(proc, command, *words)
    assert not (tmp_path / "outputs").exists()


def test_a_successful_run_leaves_one_run_directory_named_after_its_command(tmp_path):
    done = run_cli("rehabgp-samples", "output_dir=s", "data.exercises=[CTK]", cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr
    runs = list((tmp_path / "outputs").glob("*/*/*"))
    assert [r.relative_to(tmp_path / "outputs").parts[0] for r in runs] == ["samples"]
    assert (runs[0] / ".hydra" / "config.yaml").is_file()


def test_a_refused_run_leaves_an_earlier_runs_record_as_it_was(tmp_path):
    """Reusing an earlier run's directory: Hydra rewrites its .hydra record before the command can refuse (here:
    model.pt exists); the refused run puts the earlier record back, so the model beside it keeps its config."""
    run_dir = tmp_path / "earlier"
    record = run_dir / ".hydra"
    record.mkdir(parents=True)
    (record / "config.yaml").write_text("kernel: rbf  # the earlier run's\n")
    (record / "overrides.yaml").write_text("[]\n")
    (run_dir / "model.pt").write_bytes(b"the earlier run's model")
    proc = run_cli("rehabgp-train", f"hydra.run.dir={run_dir}", "kernel=matern52", "tracking.enabled=false",
                   cwd=tmp_path, timeout=120)
    assert_one_line_error(proc, "rehabgp-train", "model.pt", "exists")
    assert sorted(p.name for p in record.iterdir()) == ["config.yaml", "overrides.yaml"]
    assert (record / "config.yaml").read_text() == "kernel: rbf  # the earlier run's\n"
    assert (record / "overrides.yaml").read_text() == "[]\n"
    assert (run_dir / "model.pt").read_bytes() == b"the earlier run's model"


def test_arguments_are_read_from_the_source_without_importing_it():
    code = ("import sys; from rehabgp.cli.signature import source_arguments as a; "
            "print(a('rehabgp.models.SharedGPLVM')[:2], a('rehabgp.spaces.SensorSpace')[:2], "
            "a('rehabgp.spaces.registry.load_space'), a('nowhere.X'), "
            "'torch' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "('latent_dim', 'kernel') ('sensor', 'feature_joints') ('**',) None False"


def test_a_launcher_plugin_that_is_not_installed_names_its_package():
    from hydra.errors import MissingConfigException

    from rehabgp.cli.validate import _composition_message

    exc = MissingConfigException("In 'hydra/launcher/slurm': Could not load 'hydra/launcher/submitit_slurm'.")
    message = _composition_message(exc)
    assert "Could not load 'hydra/launcher/submitit_slurm'" in message
    assert "pip install hydra-submitit-launcher" in message and "docs/cluster.md" in message
    assert _composition_message(ValueError("some other problem")) == "some other problem"


def test_a_sweep_whose_jobs_would_write_one_file_is_refused_before_they_run(tmp_path):
    """Every job of the sweep writing the same output: refused before any job (one wrote it, the others failed on
    it once their work was done). A model file's relative output lies in each job's own run directory: allowed."""
    fixed = run_cli("rehabgp-train", "-m", "seed=0,1", f"output={tmp_path / 'm.pt'}", cwd=tmp_path, timeout=120)
    assert_one_line_error(fixed, "rehabgp-train", f"output={tmp_path / 'm.pt'} is the same for every job of the sweep "
                          "over seed", "${hydra:job.num}")
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    from rehabgp.cli.validate import prepare

    prepare("train", ["-m", "seed=0,1", "output=model.pt"])  # each job's run directory: no error
    prepare("train", ["-m", "seed=0,1", f"output={tmp_path}/m${{hydra:job.num}}.pt"])  # named per job


def test_a_sweep_of_imitate_without_an_output_must_vary_the_exercise():
    """rehabgp-imitate's default output is named after the exercise alone (ideal_CTK.json): a sweep over anything
    else would write it from every job."""
    from rehabgp.cli.validate import prepare
    from rehabgp.errors import ConfigError

    with pytest.raises(ConfigError, match="every job of the sweep over rate would write the default output"):
        prepare("imitate", ["-m", "exercise=CTK", "rate=10,30"])
    prepare("imitate", ["-m", "exercise=CTK,ELK"])
    prepare("imitate", ["-m", "rate=10,30", "output=ideal${hydra:job.num}.json"])
