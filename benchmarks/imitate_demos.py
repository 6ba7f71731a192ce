"""How long ``rehabgp-imitate model_path=M exercise=EX demos=DIR`` takes on long new demonstrations, end to end.

    python benchmarks/imitate_demos.py --model outputs/.../model.pt               # six 40 s CTK demonstrations
    python benchmarks/imitate_demos.py --model M --cli-args threads=1 --repeats 3  # one thread
    python benchmarks/imitate_demos.py --demos 6 --seconds 40 threads=1           # trains the demo's model first

The demonstrations are correct repetitions of ``--exercise`` from the labelled assessment set's generator
(another stream than training's), laid end to end to ``--seconds`` each and written as Kinect text files in a
temporary folder, as a therapist's new recordings would be. The command runs as a user runs it, in a fresh
process in that folder (imports, reading the files, mapping, GMM/GMR with its cross-validated component count,
the safety check, figures and the MLflow run into the folder's own ``mlflow.db``), ``--repeats`` times; the
wall seconds of each, their median and the machine's load. The folder is removed afterwards. One JSON document.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli import demo_config_parser, emit_json  # noqa: E402  (a script beside this one)
from bench_data import end_to_end  # noqa: E402

__all__ = ["write_demonstrations", "measure", "main"]

#: the command's target for six 40 s demonstrations (issue: speed where users feel it)
TARGET_S = 30.0


def write_demonstrations(folder: Path, exercise: str, n_demos: int, seconds: float, seed: int) -> list[Path]:
    """``n_demos`` Kinect text files of correct ``exercise`` repetitions laid end to end, ``seconds`` each."""
    from rehabgp.data.kinect import save_kinect
    from rehabgp.data.synthetic_assessment import error_repetitions
    from rehabgp.errors import ConfigError

    if n_demos < 1 or seconds <= 0:
        raise ConfigError(f"need at least one demonstration of positive length, got {n_demos} of {seconds} s")
    paths = []
    for i in range(n_demos):
        path = folder / f"therapist_{exercise}_{i}.txt"
        save_kinect(end_to_end(error_repetitions(exercise, "correct", 4, seed=seed + i), seconds), path)
        paths.append(path)
    return paths


def _train(folder: Path, seed: int, overrides: list[str]) -> str:
    """The demo config's model trained and saved in ``folder``, as ``rehabgp-train`` would (minutes)."""
    from hydra import compose, initialize_config_module

    from rehabgp.schema import register
    from rehabgp.workflow import configure_threads, train

    register("demo")
    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("demo", overrides=[f"seed={seed}", "progress=false", "tracking.enabled=false", *overrides])
    configure_threads(cfg)
    trained, _, _ = train(cfg)
    path = folder / "model.pt"
    trained.save(path, overwrite=True)
    return str(path)


def measure(model_path: str | None, exercise: str, n_demos: int, seconds: float, repeats: int, seed: int,
            cli_args: list[str], overrides: list[str]) -> dict[str, Any]:
    """Time ``rehabgp-imitate ... demos=DIR``; the JSON document as a dict."""
    from rehabgp.errors import ConfigError

    if model_path is not None and not Path(model_path).is_file():
        raise ConfigError(f"{model_path}: no such model file")
    with tempfile.TemporaryDirectory(prefix="imitate_demos_") as scratch:
        folder = Path(scratch)
        demos = folder / "demos"
        demos.mkdir()
        write_demonstrations(demos, exercise, n_demos, seconds, seed + 1000)
        model = str(Path(model_path).resolve()) if model_path else _train(folder, seed, overrides)
        load_before, walls = list(os.getloadavg()), []
        for k in range(max(1, repeats)):
            command = ["rehabgp-imitate", f"model_path={model}", f"exercise={exercise}", f"demos={demos}",
                       f"output={folder / f'ideal_{k}.json'}", f"hydra.run.dir={folder / f'run_{k}'}",
                       "progress=false", *cli_args]
            start = time.perf_counter()
            proc = subprocess.run(command, cwd=folder, capture_output=True, text=True)
            walls.append(time.perf_counter() - start)
            if proc.returncode != 0:
                last = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
                raise ConfigError(f"rehabgp-imitate exited {proc.returncode}: {last}")
        written = (folder / "ideal_0.json").is_file()
    median = float(np.median(walls))
    return {"exercise": exercise, "demonstrations": n_demos, "seconds_each": seconds,
            "frames_each": int(round(seconds * 30.0)), "cli_args": list(cli_args),
            "wall_s": [round(w, 3) for w in walls], "median_s": round(median, 3),
            "target_s": TARGET_S, "under_target": bool(median < TARGET_S), "ideal_written": written,
            "load_average_start": load_before, "load_average_end": list(os.getloadavg())}


def main(argv: list[str] | None = None) -> int:
    parser = demo_config_parser(__doc__.splitlines()[0])
    parser.add_argument("--model", default=None, help="a model file (default: train the demo config's model)")
    parser.add_argument("--exercise", default="CTK")
    parser.add_argument("--demos", type=int, default=6)
    parser.add_argument("--seconds", type=float, default=40.0)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--cli-args", nargs="*", default=[], help="extra arguments of rehabgp-imitate, e.g. threads=1")
    args = parser.parse_args(argv)
    return emit_json("imitate_demos", lambda: measure(args.model, args.exercise, args.demos, args.seconds,
                                                      args.repeats, args.seed, list(args.cli_args),
                                                      list(args.overrides)), args.json)


if __name__ == "__main__":
    sys.exit(main())
