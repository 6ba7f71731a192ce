"""The assessment latency benchmark trains a tiny model, times one recording and writes its JSON document."""
import json
import tempfile

from benchmark_scripts import load_script

SHRUNK = ["model.max_iter=10", "data.stride=8", "data.exercises=[CTK]", "data.n_train_reps=2", "threads=1",
          "assessment.strategy.candidates=[2,3]"]


def test_assess_latency_document(tmp_path, capsys, monkeypatch):
    bench = load_script("assess_latency")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))  # where the benchmark saves the model it trains
    monkeypatch.setenv("TMPDIR", str(scratch))
    out = tmp_path / "latency.json"
    assert bench.main(["--seconds", "12", "--repeats", "2", "--json", str(out), *SHRUNK]) == 0
    doc = json.loads(out.read_text())
    assert json.loads(capsys.readouterr().out) == doc
    assert doc["strategy"] == "ideal_pose" and doc["frames"] == 360 and doc["recording_s"] == 12.0
    assert doc["assess_s"]["repeats"] == 2 and 0 < doc["assess_s"]["median"] <= doc["assess_s"]["max"]
    assert doc["label"] in ("correct", "incorrect") and doc["calibrate_s"] > 0
    assert list(scratch.iterdir()) == []  # the model file it trained is removed


def test_assess_latency_refuses_an_unknown_exercise(capsys):
    bench = load_script("assess_latency")
    assert bench.main(["--exercise", "XYZ", "--repeats", "1", *SHRUNK]) == 2
    assert "XYZ" in capsys.readouterr().err
