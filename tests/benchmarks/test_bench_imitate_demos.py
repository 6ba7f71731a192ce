"""The imitation benchmark writes long demonstrations, runs rehabgp-imitate on them and times it."""
import json
import tempfile

from benchmark_scripts import load_script

SHRUNK = ["model.max_iter=10", "data.stride=8", "data.exercises=[CTK]", "data.n_train_reps=2", "threads=1"]


def test_imitate_demos_document(tmp_path, capsys, monkeypatch):
    bench = load_script("imitate_demos")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))  # the demonstrations, the model and the runs
    monkeypatch.setenv("TMPDIR", str(scratch))
    out = tmp_path / "imitate.json"
    assert bench.main(["--demos", "2", "--seconds", "8", "--json", str(out), "--cli-args", "threads=1",
                       "imitation.candidates=[2,3]", "--", *SHRUNK]) == 0
    doc = json.loads(out.read_text())
    assert json.loads(capsys.readouterr().out) == doc
    assert doc["demonstrations"] == 2 and doc["frames_each"] == 240 and doc["ideal_written"]
    assert len(doc["wall_s"]) == 1 and doc["median_s"] == doc["wall_s"][0] > 0
    assert list(scratch.iterdir()) == []  # the folder is removed


def test_the_demonstrations_are_as_long_as_asked(tmp_path):
    from rehabgp.data.loaders import load_recording

    bench = load_script("imitate_demos")
    paths = bench.write_demonstrations(tmp_path, "RTK", 2, 20.0, seed=3)
    assert [p.name for p in paths] == ["therapist_RTK_0.txt", "therapist_RTK_1.txt"]
    recordings = [load_recording(p) for p in paths]
    assert all(r.n_frames == 600 and r.fps == 30.0 for r in recordings)
    assert not (recordings[0].frames == recordings[1].frames).all()


def test_a_missing_model_file_is_one_line(tmp_path, capsys):
    bench = load_script("imitate_demos")
    assert bench.main(["--model", str(tmp_path / "none.pt"), "--demos", "1", "--seconds", "2"]) == 2
    assert "none.pt: no such model file" in capsys.readouterr().err
