"""Every sensor's KERAAL sample through train, predict, imitate (demos=) and replay with ``sensor=...``."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import run_cli

from rehabgp.data.move import load_move

KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal"
SAMPLES = {"kinect": "kinect/G3-Kinect-CTK-P1T1-Unknown-C-0.txt", "vicon": "vicon/G3-Vicon-CTK-P1T1-Unknown-C-0.txt",
           "blazepose": "blazepose/G3-BP-CTK-P1T1-Unknown-C-0.json",
           "openpose": "openpose/G3-OP-CTK-P1T1-Unknown-C-0.json"}


@pytest.mark.slow
@pytest.mark.parametrize("sensor", ["vicon", "blazepose", "openpose"])
def test_a_sensor_end_to_end(launch_dir, sensor):
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    root = KERAAL.resolve()
    sample = root / "group3" / SAMPLES[sensor]
    sensor_name = "kinect_v2" if sensor == "kinect" else sensor
    common = ["tracking.enabled=false"]
    run = launch_dir / f"e2e_{sensor}"
    steps = [
        ("rehabgp-train", "data=keraal", f"data.root={root}", f"data.modality={sensor}", f"sensor={sensor_name}",
         "model.max_iter=20", "data.stride=4", "progress=false", "threads=1", f"hydra.run.dir={run / 'train'}"),
        ("rehabgp-predict", f"model_path={run / 'train' / 'model.pt'}", f"input={sample}",
         f"output={run / 'move.json'}", "threads=1", f"hydra.run.dir={run / 'predict'}"),
        ("rehabgp-imitate", f"model_path={run / 'train' / 'model.pt'}", "exercise=CTK", f"demos={sample}",
         f"output={run / 'ideal.json'}", "progress=false", "threads=1", f"hydra.run.dir={run / 'imitate'}"),
        ("rehabgp-replay", f"input={run / 'ideal.json'}", f"output_dir={run / 'replay'}",
         f"hydra.run.dir={run / 'rep'}"),
    ]
    for command, *args in steps:
        proc = run_cli(command, *args, *common, cwd=launch_dir, timeout=600)
        assert proc.returncode == 0, (command, proc.stderr[-2000:])
    for name in ("move.json", "ideal.json"):
        move = load_move(run / name)
        assert move.frames.shape[1] == 13 and np.all(np.isfinite(move.frames)), name
    report = json.loads((run / "replay" / "ideal_report.json").read_text())
    assert report["frames"] == load_move(run / "ideal.json").n_frames
    assert report["limit_violation_count"] == 0
