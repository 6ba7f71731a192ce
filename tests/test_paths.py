"""rehabgp.paths: inputs from the launch directory, outputs into the run directory, and a failed run
removing only the folders it created."""
from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from rehabgp.cli.predict import main as predict_main
from rehabgp.errors import ConfigError, DataError
from rehabgp.paths import input_file, output_path, resolve_input


def _cfg(tmp_path, **keys):
    return OmegaConf.create({"paths": {"launch_dir": str(tmp_path / "launch"), "output_dir": str(tmp_path / "run")},
                             **keys})


def test_inputs_resolve_from_the_launch_dir_and_outputs_into_the_run_dir(tmp_path):
    cfg = _cfg(tmp_path)
    assert resolve_input(cfg, "a/b.txt") == tmp_path / "launch" / "a" / "b.txt"
    assert resolve_input(cfg, tmp_path / "x") == tmp_path / "x"
    assert output_path(cfg, "model.pt") == tmp_path / "run" / "model.pt"
    assert (tmp_path / "run").is_dir()  # the run directory is made on first use
    assert output_path(cfg, tmp_path / "abs.pt") == tmp_path / "abs.pt"


def test_input_file_refuses_what_is_missing_absent_or_a_folder(tmp_path):
    (tmp_path / "launch" / "folder").mkdir(parents=True)
    (tmp_path / "launch" / "rec.txt").write_text("x")
    assert input_file(_cfg(tmp_path, input="rec.txt"), "input") == tmp_path / "launch" / "rec.txt"
    with pytest.raises(ConfigError, match="input=PATH is required"):
        input_file(_cfg(tmp_path, input="???"), "input")
    with pytest.raises(DataError, match="names a directory"):
        input_file(_cfg(tmp_path, input="folder"), "input")
    with pytest.raises(DataError, match="no such recording"):
        input_file(_cfg(tmp_path, input="none.txt"), "input", "recording")


def _fail_predict(run_main, tmp_path, *args):
    done = run_main(predict_main, "rehabgp-predict", f"model_path={tmp_path / 'none.pt'}", "input=x.txt",
                    f"output={tmp_path / 'o.json'}", "tracking.enabled=false", *args)
    assert done.returncode == 2 and "no such model file" in done.stderr
    return done


def test_a_failed_run_removes_the_folders_it_created_and_no_other(run_main, tmp_path):
    user = tmp_path / "user" / "empty"
    user.mkdir(parents=True)
    _fail_predict(run_main, tmp_path, f"hydra.run.dir={user / 'a' / 'b'}")
    assert user.is_dir() and not (user / "a").exists()  # a/b were new; the user's empty folders stay


def test_a_failed_run_keeps_a_folder_that_existed_before_it(run_main, tmp_path):
    user = tmp_path / "existing"
    user.mkdir()
    _fail_predict(run_main, tmp_path, f"hydra.run.dir={user}")
    assert user.is_dir()
