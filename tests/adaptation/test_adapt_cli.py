"""The adapted model on disk: its patient role survives save/load, rehabgp-adapt writes it, rehabgp-predict reads it."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import torch
from adapt_helpers import assert_same, snapshot

from rehabgp.adaptation import PaperAdaptation
from rehabgp.errors import ConfigError, DataError
from rehabgp.models import BodyPartModel


@pytest.fixture(scope="module")
def files(tiny, tmp_path_factory):
    """The tiny model file and the patient's RTK recordings as Kinect files."""
    from rehabgp.data.datasets import select
    from rehabgp.data.kinect import save_kinect

    trained, source, _ = tiny
    root = tmp_path_factory.mktemp("adapt_cli")
    model_path = root / "model.pt"
    trained.save(model_path)
    patient = {}
    for label in ("arms_not_raised", "arms_not_outstretched"):
        seq = select(source.sequences(), role="patient", exercise="RTK", label=label)[0]
        patient[label] = root / f"patient_RTK_{label}.txt"
        save_kinect(seq.human, patient[label])
    return root, model_path, patient


def test_adapted_model_saves_and_loads_with_its_patient_role(tiny, rtk, targets, tmp_path):
    trained, _, _ = tiny
    adapted = PaperAdaptation(max_iter=30).adapt(trained.model, rtk["arms_not_raised"], targets)
    adapted.save(tmp_path / "adapted.pt", metadata=trained.metadata)
    trained.save(tmp_path / "model.pt")
    loaded = BodyPartModel.load(tmp_path / "adapted.pt")
    original = BodyPartModel.load(tmp_path / "model.pt")
    assert loaded.roles == ["patient", "therapist"] and original.roles == ["therapist"]
    f = rtk["arms_not_outstretched"][0]
    # the file's therapist mapping is the original file's, bit for bit
    assert_same(snapshot(loaded, f), snapshot(original, f))
    # the patient role comes back with its weights (the GP factorisation is recomputed on load, so
    # predictions agree with the in-memory model to rounding)
    for part in loaded.part_names:
        a, b = loaded.parts[part].back_constraints["patient"], adapted.parts[part].back_constraints["patient"]
        assert torch.equal(a.weights, b.weights) and torch.equal(a.bias, b.bias)
    np.testing.assert_allclose(loaded.map_to_robot(f, "patient")[0], adapted.map_to_robot(f, "patient")[0],
                               atol=1e-8)


def _adapt_cfg(root, model_path, patient, out, extra=()):
    from hydra import compose, initialize_config_module

    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        return compose("adapt", overrides=[f"model_path={model_path}", f"patient={patient}", "exercise=RTK",
                                           f"output={out}", "tracking.enabled=false", "adaptation.max_iter=30",
                                           "ideal.n_components=3", f"paths.output_dir={root}",
                                           f"paths.launch_dir={root}", *extra])


def test_rehabgp_adapt_then_predict_role_patient(files):
    from rehabgp.cli.adapt import run

    root, model_path, patient = files
    out = root / "adapted.pt"
    result = run(_adapt_cfg(root, model_path, patient["arms_not_raised"], out))
    assert out.is_file() and result["role"] == "patient"
    assert result["left_arm.discrepancy_after"] < result["left_arm.discrepancy_before"]
    from rehabgp.workflow import load_trained

    adapted = load_trained(out)
    assert "patient" in adapted.model.roles
    entry = adapted.metadata["adaptations"][-1]
    assert entry["exercise"] == "RTK" and entry["strategy"]["name"] == "paper"
    # the therapist's mapping in the adapted file is the input file's, bit for bit
    from rehabgp.data.loaders import load_recording

    f = adapted.human_space.encode(load_recording(patient["arms_not_raised"]))
    assert_same(snapshot(adapted.model, f), snapshot(load_trained(model_path).model, f))

    # rehabgp-predict reads the patient role of the adapted file (a real console-script run)
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    move = root / "move_patient.json"
    proc = subprocess.run([sys.executable, "-c", "from rehabgp.cli.predict import main; main()",
                           f"model_path={out}", f"input={patient['arms_not_raised']}", f"output={move}",
                           "role=patient", "tracking.enabled=false", "threads=1", f"hydra.run.dir={root / 'predict'}"],
                          capture_output=True, text=True, cwd=root, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    from rehabgp.data.move import load_move

    got = load_move(move).select(adapted.robot_space.motors).frames
    # it is the adapted model's mapping through the patient back constraint, not the therapist's
    recording = load_recording(patient["arms_not_raised"])
    from rehabgp.robots.safety import make_safe

    spec, motors = adapted.robot_space.spec, adapted.robot_space.motors
    as_patient = make_safe(adapted.map_recording(recording, role="patient")[0], motors, spec, recording.fps)[0]
    as_therapist = make_safe(adapted.map_recording(recording, role="therapist")[0], motors, spec, recording.fps)[0]
    np.testing.assert_allclose(got, as_patient, atol=1e-3)  # predict writes the safe (limited) motion
    assert np.abs(got - as_therapist).max() > 10.0


def test_rehabgp_adapt_errors(files):
    from rehabgp.cli.adapt import run
    from rehabgp.cli.predict import run as predict_run

    root, model_path, patient = files
    with pytest.raises(DataError, match="no such file"):
        run(_adapt_cfg(root, model_path, root / "missing.txt", root / "x.pt"))
    # a patient recording whose name says another exercise than the one adapted for
    with pytest.raises(ConfigError, match=r"no recording of CTK \(the file names say \['RTK'\]\)"):
        run(_adapt_cfg(root, model_path, patient["arms_not_raised"], root / "y.pt", extra=["exercise=CTK"]))
    unnamed = root / "patient_session.txt"
    unnamed.write_bytes(patient["arms_not_raised"].read_bytes())
    with pytest.raises(ConfigError, match="not in the model's data source"):
        run(_adapt_cfg(root, model_path, unnamed, root / "y.pt", extra=["exercise=CTK"]))
    with pytest.raises(ConfigError, match="therapist's back constraint"):
        run(_adapt_cfg(root, model_path, patient["arms_not_raised"], root / "z.pt", extra=["role=therapist"]))
    # the unadapted model has no patient role: predict says to adapt first
    from hydra import compose, initialize_config_module

    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("predict", overrides=[f"model_path={model_path}", f"input={patient['arms_not_raised']}",
                                            f"output={root / 'm.json'}", "role=patient", "tracking.enabled=false",
                                            f"paths.output_dir={root}", f"paths.launch_dir={root}"])
    with pytest.raises(ConfigError, match="rehabgp-adapt"):
        predict_run(cfg)
