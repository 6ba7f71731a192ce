"""The Poppy retargeting's round trip on every KERAAL program, as one JSON document.

    python benchmarks/retarget_round_trip.py --root ../shared/data/keraal

For each ``mov`` and ``exo`` program: its angles (within the motor limits) posed on the
robot's stick figure (:func:`rehabgp_plugins.poppy_humanoid.kinematics.pose_skeleton`) and
retargeted back; per motor the RMSE in degrees, the worst motor, and the largest frame-to-frame
jump of the retargeted angles beside the program's own (a branch flip shows as a jump far
above the program's). The same check, as tests, is ``tests/plugins/poppy_humanoid/test_poppy_round_trip.py``.
"""
from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli import emit_json  # noqa: E402  (a script beside this one)


def round_trips(root: Path) -> dict[str, Any]:
    from rehabgp_plugins.poppy_humanoid.program import load_exo, load_mov
    from rehabgp.errors import DataError
    from rehabgp.robots import load_robot
    from rehabgp_plugins.poppy_humanoid.kinematics import pose_skeleton

    folder = root / "poppyMovements"
    if not folder.is_dir():
        raise DataError("no poppyMovements folder (expected a KERAAL download)", root)
    logging.getLogger("rehabgp_plugins.poppy_humanoid.program").setLevel(logging.ERROR)
    spec = load_robot("poppy_humanoid")
    motors = list(spec.motor_names)
    out: dict[str, Any] = {}
    for kind in ("mov", "exo"):
        for path in sorted((folder / kind).glob("*.json")):
            rec = load_mov(path, motors=motors) if kind == "mov" else load_exo(path, motors=motors)
            truth = spec.clip(rec.frames)
            start = time.perf_counter()
            back = np.asarray(spec.retarget(pose_skeleton(truth, motors)))
            seconds = time.perf_counter() - start
            rmse = np.sqrt(np.mean((back - truth) ** 2, axis=0))
            worst = int(np.argmax(rmse))
            out[f"{kind}/{path.stem}"] = {
                "frames": int(len(truth)), "max_motor_rmse_deg": round(float(rmse[worst]), 2),
                "worst_motor": motors[worst], "rmse_deg": {m: round(float(e), 2) for m, e in zip(motors, rmse)},
                "max_jump_deg": round(float(np.abs(np.diff(back, axis=0)).max()), 1),
                "program_max_jump_deg": round(float(np.abs(np.diff(truth, axis=0)).max()), 1),
                "seconds": round(seconds, 3)}
    return {"programs": out, "within_3_deg": sorted(k for k, v in out.items() if v["max_motor_rmse_deg"] <= 3.0),
            "above_3_deg": sorted(k for k, v in out.items() if v["max_motor_rmse_deg"] > 3.0)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default="../shared/data/keraal", help="the KERAAL folder")
    parser.add_argument("--json", default=None, help="also write the JSON document here")
    args = parser.parse_args(argv)
    return emit_json("retarget_round_trip", lambda: round_trips(Path(args.root)), args.json)


if __name__ == "__main__":
    sys.exit(main())
