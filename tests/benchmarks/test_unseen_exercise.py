"""The unseen-exercise benchmark leaves an exercise out, trains on the rest and writes its JSON document."""
import json
import math

import pytest
from benchmark_scripts import load_script

SHRUNK = ["model.max_iter=3", "data.stride=12", "data.exercises=[CTK,ELK]", "threads=1"]


@pytest.fixture(scope="module")
def unseen_exercise():
    return load_script("unseen_exercise")


def test_unseen_exercise_writes_each_left_out_exercise(unseen_exercise, tmp_path, capsys):
    out = tmp_path / "unseen.json"
    assert unseen_exercise.main(["--exercise", "ELK", "--json", str(out), *SHRUNK]) == 0
    doc = json.loads(out.read_text())
    assert json.loads(capsys.readouterr().out) == doc
    assert set(doc["left_out"]) == {"ELK"}
    elk = doc["left_out"]["ELK"]
    assert elk["trained_on"] == ["CTK"] and elk["repetitions"] >= 1
    for key in ("latent_model_deg", "gpr_deg"):
        assert set(elk[key]) == {"left_arm", "right_arm", "spine"}
        assert all(math.isfinite(v) and v > 0 for v in elk[key].values())


def test_unseen_exercise_refuses_an_unknown_exercise(unseen_exercise, capsys):
    assert unseen_exercise.main(["--exercise", "XYZ", *SHRUNK]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("unseen_exercise:") and "XYZ" in err and "\n" not in err
