"""``rehabgp-predict`` streaming: Kinect lines in (a file, standard input, a file still being written),
one JSON line of robot angles out per frame, as the frames arrive."""
from __future__ import annotations

import json
import shutil
import subprocess
import threading
import time

import numpy as np
import pytest
from cli_helpers import assert_one_line_error, run_cli

from rehabgp.data.datasets import SyntheticSource, select
from rehabgp.data.kinect import save_kinect

SMALL = ["model.max_iter=10", "data.stride=8", "data.n_train_reps=1", "data.n_error_reps=0", "data.exercises=[CTK]",
         "progress=false", "tracking.enabled=false", "threads=1"]


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    from hydra import compose, initialize_config_module

    from rehabgp.models.fastpredict import StreamingPredictor
    from rehabgp.workflow import load_trained, train

    root = tmp_path_factory.mktemp("stream")
    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("train", overrides=SMALL)
    trained, _, _ = train(cfg, progress=False)
    model = root / "model.pt"
    trained.save(model)
    source = SyntheticSource(seed=0, n_train_reps=1, n_error_reps=0, exercises=["CTK"])
    seq = select(source.sequences(), role="patient", label="correct", exercise="CTK")[0]
    kinect = root / "patient.txt"
    save_kinect(seq.human.slice(0, 40), kinect)
    lines = [ln for ln in kinect.read_text().splitlines() if ln.strip()]
    loaded = load_trained(model)
    reference = StreamingPredictor(loaded, scale=0.5)  # the CLI below runs with scale=0.5
    from rehabgp.data.kinect import parse_kinect_frame
    from rehabgp.robots.safety import StreamGuard

    # the CLI sends each frame through the robot's joint and speed limits (30 Hz, rated speeds)
    guard = StreamGuard(loaded.robot_space.spec, loaded.robot_space.motors, 30.0)
    expected = np.array([guard(reference.predict_frame(parse_kinect_frame(ln))) for ln in lines])
    return {"root": root, "model": model, "kinect": kinect, "lines": lines, "expected": expected,
            "motors": list(trained.robot_space.motors)}


def parse(stdout: str) -> list[dict]:
    return [json.loads(ln) for ln in stdout.splitlines() if ln.strip()]


def check(records, setup):
    assert len(records) == len(setup["lines"])
    for k, rec in enumerate(records):
        assert rec["t"] == pytest.approx(k / 30.0, abs=1e-6)
        assert list(rec["angles"]) == setup["motors"]
    got = np.array([[r["angles"][m] for m in setup["motors"]] for r in records])
    np.testing.assert_allclose(got, setup["expected"], rtol=1e-9, atol=1e-9)


def common(setup, *extra):
    return [f"model_path={setup['model']}", "scale=0.5", "threads=1", f"hydra.run.dir={setup['root'] / 'run'}", *extra]


def test_standard_input_to_standard_output(setup):
    exe = shutil.which("rehabgp-predict")
    assert exe, "rehabgp-predict is not installed"
    proc = subprocess.run([exe, *common(setup, "input=-")], input="\n".join(setup["lines"]) + "\n",
                          capture_output=True, text=True, cwd=setup["root"], timeout=120)
    assert proc.returncode == 0, proc.stderr
    check(parse(proc.stdout), setup)
    assert "40 frames streamed" in proc.stderr and "p99" in proc.stderr


def test_a_reader_that_stops_early_ends_the_stream_quietly(setup):
    """``rehabgp-predict input=- | head -3``: the stream stops when the reader does, no BrokenPipeError traceback."""
    exe = shutil.which("rehabgp-predict")
    assert exe, "rehabgp-predict is not installed"
    long = setup["root"] / "long.txt"  # more than a pipe's buffer of output, so that the writes do meet the close
    long.write_text("\n".join(setup["lines"] * 25) + "\n")
    command = " ".join([exe, *common(setup, "input=-")]) + f" < {long} | head -3"
    proc = subprocess.run(["bash", "-o", "pipefail", "-c", command], capture_output=True, text=True,
                          cwd=setup["root"], timeout=120)
    assert len(parse(proc.stdout)) == 3
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr, proc.stderr
    assert proc.returncode == 0, proc.stderr


def test_follow_a_growing_file_frame_by_frame(setup):
    live = setup["root"] / "live.txt"
    live.write_text("")
    out = setup["root"] / "angles.jsonl"
    exe = shutil.which("rehabgp-predict")
    proc = subprocess.Popen([exe, *common(setup, f"input={live}", "follow=true", "idle_timeout=3",
                                          f"output={out}")],
                            cwd=setup["root"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen_early = []

    def writer():
        with open(live, "a") as fh:
            for k, line in enumerate(setup["lines"]):
                if k == 20:  # the second half arrives after the first half was already answered
                    deadline = time.monotonic() + 60
                    while time.monotonic() < deadline:
                        if out.exists() and len(out.read_text().splitlines()) >= 20:
                            seen_early.append(True)
                            break
                        time.sleep(0.05)
                half = len(line) // 2  # a line written in two pieces is read as one frame
                fh.write(line[:half])
                fh.flush()
                time.sleep(0.005)
                fh.write(line[half:] + "\n")
                fh.flush()

    thread = threading.Thread(target=writer)
    thread.start()
    stdout, stderr = proc.communicate(timeout=120)
    thread.join()
    assert proc.returncode == 0, stderr
    assert seen_early == [True]
    check(parse(out.read_text()), setup)
    assert stdout == ""


def test_a_bad_line_is_one_error_naming_file_and_line(setup):
    bad = setup["root"] / "bad.txt"
    bad.write_text(setup["lines"][0] + "\n" + "1 2 3\n")
    proc = run_cli("rehabgp-predict", *common(setup, f"input={bad}", "stream=true"), cwd=setup["root"])
    assert_one_line_error(proc, "rehabgp-predict", "bad.txt")
    assert len(parse(proc.stdout)) == 1


def test_an_empty_stream_is_one_error_and_leaves_no_file(setup):
    """No frame at all (an empty file, standard input closed at once): one line, and the output file a rerun
    would be refused on is not left behind (was: a KeyError traceback and an empty file)."""
    empty = setup["root"] / "empty.txt"
    empty.write_text("")
    out = setup["root"] / "empty.jsonl"
    proc = run_cli("rehabgp-predict", *common(setup, f"input={empty}", "stream=true", f"output={out}"),
                   cwd=setup["root"])
    assert_one_line_error(proc, "rehabgp-predict", "empty.txt", "no frame to stream", "one frame a line")
    assert not out.exists()
    proc = subprocess.run([shutil.which("rehabgp-predict"), *common(setup, "input=-")], input="", text=True,
                          capture_output=True, cwd=setup["root"], timeout=120)
    assert_one_line_error(proc, "rehabgp-predict", "<stdin>", "no frame to stream")


def test_a_stream_that_fails_on_its_first_line_leaves_no_file_and_a_later_one_keeps_its_frames(setup):
    out = setup["root"] / "first.jsonl"
    bad = setup["root"] / "bad_first.txt"
    bad.write_text("1 2 3\n")
    proc = run_cli("rehabgp-predict", *common(setup, f"input={bad}", "stream=true", f"output={out}"),
                   cwd=setup["root"])
    assert_one_line_error(proc, "rehabgp-predict", "bad_first.txt:line 1")
    assert not out.exists()  # a rerun with a good input is not refused on an empty file
    late = setup["root"] / "bad_late.txt"
    late.write_text("\n".join(setup["lines"][:3]) + "\n1 2 3\n")
    proc = run_cli("rehabgp-predict", *common(setup, f"input={late}", "stream=true", f"output={out}"),
                   cwd=setup["root"])
    assert_one_line_error(proc, "rehabgp-predict", "bad_late.txt:line 4", f"the 3 frame(s) streamed before it are "
                          f"in {out}")
    assert len(parse(out.read_text())) == 3  # what was sent on stays on record


def test_the_batch_move_path_still_needs_an_output(setup):
    proc = run_cli("rehabgp-predict", *common(setup, f"input={setup['kinect']}"), cwd=setup["root"])
    assert_one_line_error(proc, "rehabgp-predict", "output")
