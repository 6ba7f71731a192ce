"""rehabgp-samples writes the embedded default's recordings and a manifest, so every README command runs on
a file: train on the manifest, predict a patient's recording (familiar: no warning), adapt to a patient's error."""
from __future__ import annotations

import csv
from pathlib import Path

import pytest
from cli_helpers import SMALL_JOB, run_cli

from rehabgp.data.loaders import load_recording
from rehabgp.data.manifest import ManifestSource
from rehabgp.data.move import load_move

KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal"


@pytest.fixture(scope="module")
def samples(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("samples")
    done = run_cli("rehabgp-samples", "output_dir=s", "data.exercises=[CTK]", cwd=root)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "listed in" in done.stdout and "data=manifest" in done.stdout
    return root / "s"


def test_samples_hold_every_role_and_label_as_files(samples):
    rows = list(csv.DictReader((samples / "manifest.csv").open()))
    kinds = {(r["role"], r["label"], r["split"]) for r in rows}
    assert {("therapist", "correct", "train"), ("therapist", "correct", "test"), ("therapist", "arms_not_raised",
            "train"), ("patient", "correct", "test"), ("patient", "arms_not_raised", "test")} <= kinds
    for r in rows:
        human = load_recording(samples / r["human"])
        assert human.kind == "skeleton" and human.frames.shape[1:] == (25, 3)
        robot = load_move(samples / r["robot"])
        assert len(robot.frames) == len(human.frames)
    source = ManifestSource(manifest=samples / "manifest.csv")
    assert source.exercises == ["CTK"] and len(source.sequences()) == len(rows)


def test_refuses_to_write_into_a_folder_that_is_not_empty(samples):
    done = run_cli("rehabgp-samples", f"output_dir={samples}", cwd=samples.parent)
    assert done.returncode == 2 and "not empty; pass overwrite=true" in done.stderr


@pytest.mark.slow
def test_every_command_runs_on_the_samples(samples, tmp_path):
    root = samples.parent
    small = [a for a in SMALL_JOB if not a.startswith(("data.n_", "data.exercises"))]
    trained = run_cli("rehabgp-train", "data=manifest", f"data.manifest={samples / 'manifest.csv'}", *small,
                      "tracking.enabled=false", f"hydra.run.dir={tmp_path / 'train'}", cwd=root)
    assert trained.returncode == 0, trained.stderr[-3000:]
    model = tmp_path / "train" / "model.pt"
    patient = samples / "kinect" / "patient_CTK_correct_0.txt"
    predicted = run_cli("rehabgp-predict", f"model_path={model}", f"input={patient}", f"output={tmp_path / 'move.json'}",
                        "threads=1", "tracking.enabled=false", cwd=root)
    assert predicted.returncode == 0, predicted.stderr[-3000:]
    assert "outside the model's training data" not in predicted.stderr  # the same subjects and sensor
    adapted = run_cli("rehabgp-adapt", f"model_path={model}", "exercise=CTK", "threads=1", "tracking.enabled=false",
                      f"patient={samples / 'kinect/patient_CTK_arms_not_raised_0.txt'}",
                      f"hydra.run.dir={tmp_path / 'adapt'}", cwd=root, timeout=600)
    assert adapted.returncode == 0, adapted.stderr[-3000:]
    assert "discrepancy to the ideal" in adapted.stdout and "in noise variances" in adapted.stdout
    assert (tmp_path / "adapt" / "adapted.pt").is_file()


def test_repeated_warnings_of_a_keraal_training_are_folded_and_its_model_knows_keraal(tmp_path):
    if not KERAAL.is_dir():
        pytest.skip(f"KERAAL samples not found at {KERAAL.resolve()} (shared, read-only data)")
    done = run_cli("rehabgp-train", "data=keraal", f"data.root={KERAAL.resolve()}", "model.max_iter=2",
                   "progress=false", "threads=1", "tracking.enabled=false", cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    text = done.stdout + done.stderr
    warnings = [ln for ln in text.splitlines() if "[WARNING]" in ln]
    wrists = [ln for ln in warnings if "skipped wrist motors" in ln]
    assert len(wrists) == 2, warnings  # the first, and one line counting the others
    assert "more warning(s) of the kind of" in wrists[1]
    assert len(warnings) <= 4, warnings
    # the model trained on the sample knows its recordings: no warning on the CTK one
    model = next((tmp_path / "outputs" / "train").glob("*/*/model.pt"))
    ctk = KERAAL.resolve() / "group3" / "kinect" / "G3-Kinect-CTK-P1T1-Unknown-C-0.txt"
    predicted = run_cli("rehabgp-predict", f"model_path={model}", f"input={ctk}", "output=ctk.json", "threads=1",
                        "tracking.enabled=false", cwd=tmp_path)
    assert predicted.returncode == 0, predicted.stderr[-3000:]
    assert "outside the model's training data" not in predicted.stderr
    assert any(ln.startswith("safety: ") for ln in predicted.stderr.splitlines())
