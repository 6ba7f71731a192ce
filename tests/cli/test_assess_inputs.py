"""How ``rehabgp-assess`` names its inputs and outputs (no model needed)."""
from __future__ import annotations

from pathlib import Path

import pytest
from omegaconf import OmegaConf

from rehabgp.cli.assess import _named, input_paths
from rehabgp.errors import DataError


def _cfg(tmp_path: Path):
    return OmegaConf.create({"paths": {"launch_dir": str(tmp_path), "output_dir": str(tmp_path / "out")}})


def test_a_dotted_stem_keeps_its_dots():
    assert _named(Path("/x/rec.report"), ".json") == Path("/x/rec.report.json")
    assert _named(Path("/x/rec.report"), ".anvil").name == "rec.report.anvil"


def test_inputs_that_would_write_the_same_report_are_refused(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "rec.txt").write_text("x")
    (tmp_path / "b" / "rec.txt").write_text("x")
    with pytest.raises(DataError, match="would both write rec.json"):
        input_paths(_cfg(tmp_path), "*/rec.txt")
    files, several = input_paths(_cfg(tmp_path), "a")
    assert several and [p.name for p in files] == ["rec.txt"]
    files, several = input_paths(_cfg(tmp_path), "a/rec.txt")
    assert not several and files == [tmp_path / "a" / "rec.txt"]


def test_a_folder_lists_only_recording_files(tmp_path):
    (tmp_path / "manifest.csv").write_text("sequence\n")
    (tmp_path / "rec.txt").write_text("x")
    files, _ = input_paths(_cfg(tmp_path), ".")
    assert [p.name for p in files] == ["rec.txt"]
    with pytest.raises(DataError):
        input_paths(_cfg(tmp_path), "missing.txt")


def test_a_file_whose_name_looks_like_a_glob_is_one_input(tmp_path):
    (tmp_path / "rec[1].txt").write_text("x")
    files, several = input_paths(_cfg(tmp_path), "rec[1].txt")
    assert not several and files == [tmp_path / "rec[1].txt"]


def test_an_earlier_assessments_reports_are_not_inputs(tmp_path):
    (tmp_path / "rec.txt").write_text("x")
    out = tmp_path / "assessed"
    out.mkdir()
    for name in ("old.json", "old.anvil", "summary.csv", "report.html"):
        (out / name).write_text("x")
    files, several = input_paths(_cfg(tmp_path), ".")
    assert several and files == [tmp_path / "rec.txt"]
    (out / "summary.csv").unlink()  # without it the folder is no earlier assessment: its JSON is an input
    files, _ = input_paths(_cfg(tmp_path), ".")
    assert [p.name for p in files] == ["old.json", "rec.txt"]


def test_an_output_whose_replacement_would_lose_files_is_refused(tmp_path):
    from rehabgp.cli.assess import _check_output
    from rehabgp.errors import ConfigError, OutputExistsError

    recs = tmp_path / "recs"
    recs.mkdir()
    rec = recs / "rec.json"
    rec.write_text("x")
    with pytest.raises(ConfigError, match="holds recordings to assess"):  # the folder of the inputs itself
        _check_output(recs, [recs], [rec], True, True)
    with pytest.raises(ConfigError, match="holds recordings to assess"):  # a folder above them
        _check_output(tmp_path, [tmp_path], [rec], True, True)
    with pytest.raises(ConfigError, match="is one of the recordings"):  # a report over its own recording
        _check_output(rec, [rec], [rec], False, True)
    other = tmp_path / "results"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(OutputExistsError):
        _check_output(other, [other], [rec], True, False)
    with pytest.raises(ConfigError, match="did not write"):
        _check_output(other, [other], [rec], True, True)
    (other / "summary.csv").write_text("input\n")  # an earlier assessment's folder may be replaced
    _check_output(other, [other], [rec], True, True)
    link = tmp_path / "link"
    link.symlink_to(other)
    with pytest.raises(ConfigError, match="is a symbolic link"):
        _check_output(link, [link], [rec], True, True)
    (tmp_path / "rep.png").mkdir()  # one input: a folder where a report file goes
    single = [tmp_path / "rep.json", tmp_path / "rep.anvil", tmp_path / "rep.png"]
    with pytest.raises(ConfigError, match="a folder is in the way"):
        _check_output(tmp_path / "rep.json", single, [rec], False, True)
    _check_output(tmp_path / "new", [tmp_path / "new"], [rec], True, False)
