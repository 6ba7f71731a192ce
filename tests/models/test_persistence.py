"""Model files: identical predictions after a round trip, safe loading, and refusal of bad files."""
from __future__ import annotations

import json
import pathlib
import struct
import zipfile

import numpy as np
import pyro
import pytest
import torch
from gp_helpers import fitted_body_parts, fitted_gplvm, paired_views

from rehabgp.errors import ModelFileError, OutputExistsError
from rehabgp.models import BodyPartModel, SharedGPLVM, load_model
from rehabgp.models.persistence import FORMAT_NAME, FORMAT_VERSION, read_model_file


@pytest.fixture(scope="module")
def saved(tmp_path_factory, gplvm):
    model, views = gplvm
    path = tmp_path_factory.mktemp("models") / "shared.pt"
    model.save(path, metadata={"note": "unit test", "numbers": [1, 2]})
    return model, views, path


def tensor_entries(path: pathlib.Path) -> list[tuple[int, int]]:
    """``(data offset, size)`` of every tensor storage stored in a torch.save zip archive."""
    out = []
    with zipfile.ZipFile(path) as z:
        infos = [i for i in z.infolist() if "/data/" in i.filename and i.file_size >= 8]
    raw = path.read_bytes()
    for info in infos:
        assert info.compress_type == zipfile.ZIP_STORED
        h = info.header_offset
        assert raw[h:h + 4] == b"PK\x03\x04"
        name_len, extra_len = struct.unpack("<HH", raw[h + 26:h + 30])
        out.append((h + 30 + name_len + extra_len, info.file_size))
    return out


def assert_refused(path, *words):
    with pytest.raises(ModelFileError) as info:
        load_model(path)
    msg = str(info.value)
    assert str(path) in msg
    assert any(w in msg for w in words), msg
    assert "\n" not in msg
    return msg


# ---------------------------------------------------------------------- round trips
def test_shared_gplvm_round_trip_gives_identical_predictions(saved):
    model, views, path = saved
    loaded = SharedGPLVM.load(path)
    assert loaded.view_names == model.view_names and loaded.back_view == "human"
    np.testing.assert_array_equal(loaded.X_train, model.X_train)
    np.testing.assert_array_equal(loaded.latent({"human": views["human"]}), model.latent({"human": views["human"]}))
    Xs = model.X_train + 0.1
    for view in ("human", "robot"):
        for a, b in zip(loaded.predict(view, Xs), model.predict(view, Xs)):
            np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(loaded.sample("robot", Xs, n_samples=3, seed=2),
                                  model.sample("robot", Xs, n_samples=3, seed=2))
    assert loaded.log_likelihood() == model.log_likelihood()
    assert loaded.config() == model.config()
    assert loaded.file_metadata == {"note": "unit test", "numbers": [1, 2]}
    assert set(loaded.file_versions) >= {"rehabgp", "torch", "pyro", "numpy"}


def test_round_trip_after_other_models_were_fitted(saved):
    model, views, path = saved
    expected = model.predict("robot", model.X_train)[0]
    pyro.clear_param_store()  # whatever Pyro's global param store holds must not matter
    fitted_gplvm(n=12, max_iter=5, kernel="matern32")  # a different model in the same process
    np.testing.assert_array_equal(SharedGPLVM.load(path).predict("robot", model.X_train)[0], expected)


def test_file_loads_with_weights_only(saved):
    _, _, path = saved
    payload = torch.load(path, weights_only=True)
    assert payload["format"] == FORMAT_NAME and payload["format_version"] == FORMAT_VERSION
    assert payload["kind"] == "SharedGPLVM"
    assert all(isinstance(t, torch.Tensor) for t in payload["tensors"].values())
    meta = json.loads(payload["meta"])
    assert meta["config"]["latent_dim"] == 2
    assert len(payload["checksum"]) == 64


def test_body_part_model_round_trip(tmp_path, body_parts):
    model, human, robot = body_parts
    path = tmp_path / "parts.pt"
    model.save(path)
    loaded = BodyPartModel.load(path)
    assert loaded.part_names == model.part_names
    assert loaded.robot_names == ["a", "b", "c", "d"] and loaded.human_dim == 6
    assert loaded.parts["right"].latent_dim == 1
    # equal up to rounding: the fitted parts read column slices (strided memory), the loaded ones
    # contiguous copies, so matrix products may differ in the last bits
    for a, b in zip(loaded.map_to_robot(human[::3] + 0.01), model.map_to_robot(human[::3] + 0.01)):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(loaded.predict_human(loaded.latent(human)), model.predict_human(model.latent(human)),
                               rtol=1e-11, atol=1e-11)
    assert loaded.log_likelihood() == pytest.approx(model.log_likelihood(), rel=1e-12)
    torch.load(path, weights_only=True)


def test_adapted_back_constraint_survives_the_round_trip(tmp_path):
    model, human, _ = fitted_body_parts(max_iter=3)
    model.add_back_constraint("patient")
    with torch.no_grad():
        model.parts["left"].back_constraints["patient"].bias.add_(0.25)
    path = tmp_path / "adapted.pt"
    model.save(path)
    loaded = BodyPartModel.load(path)
    assert loaded.roles == ["patient", "therapist"]
    for role in ("therapist", "patient"):
        for a, b in zip(loaded.map_to_robot(human, role), model.map_to_robot(human, role)):
            np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11)
    assert not np.allclose(loaded.map_to_robot(human, "patient")[0], loaded.map_to_robot(human, "therapist")[0])


def test_save_refuses_to_overwrite_unless_asked(tmp_path, gplvm):
    model, _ = gplvm
    path = tmp_path / "m.pt"
    model.save(path, overwrite=False)
    before = path.read_bytes()
    with pytest.raises(OutputExistsError):
        model.save(path, overwrite=False)
    assert path.read_bytes() == before
    model.save(path, overwrite=True)
    assert [p.name for p in tmp_path.iterdir()] == ["m.pt"]  # no temporary file left behind


def test_loading_a_file_of_the_other_class_is_refused(tmp_path, saved, body_parts):
    _, _, shared_path = saved
    with pytest.raises(ModelFileError, match="SharedGPLVM, not a BodyPartModel"):
        BodyPartModel.load(shared_path)
    parts_path = tmp_path / "parts.pt"
    body_parts[0].save(parts_path)
    with pytest.raises(ModelFileError, match="BodyPartModel, not a SharedGPLVM"):
        SharedGPLVM.load(parts_path)


# ---------------------------------------------------------------------- refused files
def test_flipped_byte_in_a_tensor_is_detected(tmp_path, saved):
    _, _, path = saved
    raw = bytearray(path.read_bytes())
    entries = tensor_entries(path)
    assert len(entries) >= 5
    for k, (offset, size) in enumerate(entries[:3]):
        bad = bytearray(raw)
        bad[offset + size // 2] ^= 0x01
        target = tmp_path / f"flipped{k}.pt"
        target.write_bytes(bytes(bad))
        assert_refused(target, "checksum", "corrupted", "truncated")


def test_rewritten_tensor_is_detected(tmp_path, saved):
    _, _, path = saved
    payload = torch.load(path, weights_only=True)
    name = next(k for k in payload["tensors"] if k.endswith("weights"))
    payload["tensors"][name] = payload["tensors"][name] + 1e-9
    target = tmp_path / "rewritten.pt"
    torch.save(payload, target)
    torch.load(target, weights_only=True)  # a valid archive...
    msg = assert_refused(target, "checksum")  # ...whose content was modified
    assert "modified or corrupted" in msg


def test_rewritten_config_is_detected(tmp_path, saved):
    _, _, path = saved
    payload = torch.load(path, weights_only=True)
    meta = json.loads(payload["meta"])
    meta["config"]["latent_dim"] = 3
    payload["meta"] = json.dumps(meta, sort_keys=True)
    target = tmp_path / "config.pt"
    torch.save(payload, target)
    assert_refused(target, "checksum")


@pytest.mark.parametrize("fraction", [0.0, 0.01, 0.5, 0.99])
def test_truncated_file_is_refused(tmp_path, saved, fraction):
    _, _, path = saved
    raw = path.read_bytes()
    target = tmp_path / "truncated.pt"
    target.write_bytes(raw[: int(len(raw) * fraction)])
    assert_refused(target, "truncated", "checksum")


def test_files_of_other_formats_are_refused(tmp_path):
    text = tmp_path / "notes.pt"
    text.write_text("not a model\n")
    assert_refused(text, "another format", "truncated")
    js = tmp_path / "move.json"
    js.write_text(json.dumps({"framerate": 30, "positions": {}}))
    assert_refused(js, "another format", "truncated")
    plain = tmp_path / "weights.pt"
    torch.save({"weight": torch.zeros(3)}, plain)
    assert_refused(plain, "format marker")
    tensor = tmp_path / "tensor.pt"
    torch.save(torch.zeros(3), tensor)
    assert_refused(tensor, "format marker")
    npy = tmp_path / "array.npy"
    np.save(npy, np.zeros(3))
    assert_refused(npy, "another format", "truncated")
    assert_refused(tmp_path / "missing.pt", "no such model file")
    assert_refused(tmp_path, "no such model file")  # a directory


class _Payload:
    """Unpickling this would touch a file: a model file must never run pickled code."""

    def __init__(self, marker: pathlib.Path):
        self.marker = marker

    def __reduce__(self):
        return (pathlib.Path.touch, (self.marker,))


def test_pickled_code_is_never_executed(tmp_path):
    marker = tmp_path / "executed"
    target = tmp_path / "evil.pt"
    torch.save({"format": FORMAT_NAME, "format_version": FORMAT_VERSION, "kind": "SharedGPLVM",
                "payload": _Payload(marker)}, target)
    assert_refused(target, "another format", "truncated")
    assert not marker.exists()


def test_other_format_versions_and_kinds_are_refused(tmp_path, saved):
    _, _, path = saved
    payload = torch.load(path, weights_only=True)
    future = dict(payload, format_version=FORMAT_VERSION + 1)
    target = tmp_path / "future.pt"
    torch.save(future, target)
    assert f"version {FORMAT_VERSION + 1}" in assert_refused(target, "version")
    other = dict(payload, kind="Pickle")
    target = tmp_path / "kind.pt"
    torch.save(other, target)
    assert_refused(target, "unknown model kind")
    missing = {k: v for k, v in payload.items() if k != "tensors"}
    target = tmp_path / "no_tensors.pt"
    torch.save(missing, target)
    assert_refused(target, "lacks")


def test_read_model_file_returns_verified_content(saved):
    model, _, path = saved
    content = read_model_file(path)
    assert content["kind"] == "SharedGPLVM"
    assert content["meta"]["structure"]["back_view"] == "human"
    torch.testing.assert_close(content["tensors"]["param.back_constraints.human.weights"],
                               model.back_constraints["human"].weights.detach())


def test_objective_options_survive_the_round_trip(tmp_path):
    model = SharedGPLVM(latent_dim=2, max_iter=5, view_weights={"robot": 4}, restarts=2)
    model.fit(paired_views(15), back_view="human")
    model.save(tmp_path / "weighted.pt")
    loaded = SharedGPLVM.load(tmp_path / "weighted.pt")
    assert loaded.config()["view_weights"] == {"robot": 4.0} and loaded.config()["restarts"] == 2
    with torch.no_grad():
        assert float(loaded.objective()) == float(model.objective())


def test_version_1_files_load_unless_they_name_a_kernel_constraint(tmp_path, saved):
    """Version 1 ignored kernel constraints: its files load, except those whose kernels named one."""
    model, views, path = saved
    old = dict(torch.load(path, weights_only=True), format_version=1)
    target = tmp_path / "v1.pt"
    torch.save(old, target)
    X = model.latent({"human": views["human"][:4]})
    np.testing.assert_allclose(load_model(target).predict("robot", X)[0], model.predict("robot", X)[0])

    constrained = SharedGPLVM(max_iter=3, kernel={"name": "rbf", "variance_constraint": {"greater_than": 0.01}})
    constrained.fit(views, "human")
    source = tmp_path / "constrained.pt"
    constrained.save(source)
    assert isinstance(load_model(source), SharedGPLVM)  # written by this version: fine
    torch.save(dict(torch.load(source, weights_only=True), format_version=1), target)
    assert_refused(target, "did not apply")
