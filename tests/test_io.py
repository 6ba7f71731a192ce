"""Safe output: refused before any work where it cannot or must not be written, atomic where it is."""
from __future__ import annotations

import pytest

from rehabgp.errors import ConfigError, OutputExistsError
from rehabgp.io import atomic_write_text, check_output


def test_outputs_that_cannot_be_written_are_refused_first(tmp_path):
    (tmp_path / "rec.txt").write_text("a recording")
    with pytest.raises(ConfigError, match="rec.txt is a file, not a folder"):
        check_output(tmp_path / "rec.txt" / "out.json", overwrite=True)
    with pytest.raises(ConfigError, match="rec.txt is a file, not a folder"):
        check_output(tmp_path / "rec.txt" / "deeper" / "out.json")
    (tmp_path / "folder").mkdir()
    with pytest.raises(ConfigError, match="output is a folder"):
        check_output(tmp_path / "folder", overwrite=True)
    with pytest.raises(OutputExistsError):
        check_output(tmp_path / "rec.txt")
    assert check_output(tmp_path / "new" / "out.json") == tmp_path / "new" / "out.json"


def test_atomic_writes_replace_only_when_asked(tmp_path):
    out = tmp_path / "sub" / "out.txt"
    atomic_write_text(out, "one")
    with pytest.raises(OutputExistsError):
        atomic_write_text(out, "two")
    atomic_write_text(out, "two", overwrite=True)
    assert out.read_text() == "two" and sorted(p.name for p in out.parent.iterdir()) == ["out.txt"]


def test_json_text_is_strict_json():
    import json

    import numpy as np

    from rehabgp.io import json_text

    value = {"auc": float("nan"), "n": np.int64(3), "scores": np.array([1.5, np.inf]), "pair": (1, 2.0),
             "ok": True, 7: "seven"}
    text = json_text(value)
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text, parse_constant=lambda c: pytest.fail(f"bare {c}")) == \
        {"auc": None, "n": 3, "scores": [1.5, None], "pair": [1, 2.0], "ok": True, "7": "seven"}


def test_an_output_is_named_for_what_it_holds(tmp_path):
    from rehabgp.errors import ConfigError
    from rehabgp.io import check_suffix

    assert check_suffix(tmp_path / "model.PT", ".pt", "a model file").name == "model.PT"
    with pytest.raises(ConfigError, match=r"output=model.json: writes a model file \(name it <something>.pt\)"):
        check_suffix(tmp_path / "model.json", ".pt", "a model file")
    assert check_suffix(tmp_path, ".pt", "a model file") == tmp_path  # a folder: check_output's to refuse
