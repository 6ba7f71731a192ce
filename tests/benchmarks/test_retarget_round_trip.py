"""benchmarks/retarget_round_trip.py: one JSON document over every KERAAL program; one line on a bad folder."""
import json
from pathlib import Path

import pytest
from benchmark_scripts import load_script

KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal"


def test_every_program_round_trips(tmp_path, capsys):
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    script = load_script("retarget_round_trip")
    assert script.main(["--root", str(KERAAL), "--json", str(tmp_path / "rt.json")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc == json.loads((tmp_path / "rt.json").read_text())
    assert len(doc["programs"]) == 18
    # every program but the two that twist sideways arms (see tests/plugins/poppy_humanoid) within 3 degrees
    assert doc["above_3_deg"] == ["mov/ecarteBras", "mov/ecarteBrasRev"]
    for entry in doc["programs"].values():
        assert entry["max_jump_deg"] <= entry["program_max_jump_deg"] + 1.0


def test_a_folder_without_programs_is_one_line(tmp_path, capsys):
    script = load_script("retarget_round_trip")
    assert script.main(["--root", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no poppyMovements folder" in err[0]
