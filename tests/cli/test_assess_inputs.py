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
