"""The ``device`` setting: cpu by default and bit-identical to it, ``auto``, refusals, models that load on the CPU
whatever trained them, and (where torch sees a GPU) exact and sparse fits on cuda that match the CPU's."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from gp_helpers import BODY_PARTS, body_part_data, paired_views

import rehabgp.models.gplvm as gplvm_module
from rehabgp.errors import ConfigError
from rehabgp.models import BodyPartModel, SharedGPLVM, load_model
from rehabgp.models.device import resolve_device

#: an exact and a sparse model, small enough for a second each
SETTINGS = {"exact": {}, "sparse": {"inducing": 8, "back_centres": 12}}


def fit(n: int = 30, max_iter: int = 15, **kwargs) -> tuple[SharedGPLVM, dict[str, np.ndarray]]:
    views = paired_views(n)
    return SharedGPLVM(latent_dim=2, max_iter=max_iter, **kwargs).fit(views, back_view="human"), views


def outputs(model: SharedGPLVM, views: dict[str, np.ndarray]) -> list[np.ndarray]:
    """Everything the public API returns: latent points (batch and small), predictions, samples."""
    X = model.latent({"human": views["human"] + 0.05})
    out = [model.X_train, X, model.latent({"human": views["human"][:3]})]
    for view in ("human", "robot"):
        out += list(model.predict(view, X)) + list(model.predict(view, X[:4])) + [model.predict(view, X, True)[1]]
    out.append(model.sample("robot", X[:6], n_samples=2, seed=1))
    out.append(model.predict_expected("robot", X[:4], np.tile(0.01 * np.eye(2), (4, 1, 1))))
    return out


# ---------------------------------------------------------------------- cpu (every machine)
@pytest.mark.parametrize("kind", sorted(SETTINGS))
def test_device_cpu_is_bit_identical_to_the_default(kind):
    default, views = fit(**SETTINGS[kind])
    explicit, _ = fit(device="cpu", **SETTINGS[kind])
    assert explicit.device == torch.device("cpu") and explicit.config()["device"] == "cpu"
    assert default.history == explicit.history
    for a, b in zip(default.state_dict().values(), explicit.state_dict().values()):
        assert torch.equal(a, b)
    for a, b in zip(outputs(default, views), outputs(explicit, views)):
        np.testing.assert_array_equal(a, b)


def test_auto_is_cuda_where_torch_sees_a_gpu_else_cpu():
    expected = "cuda" if torch.cuda.is_available() else "cpu"
    model = SharedGPLVM(device="auto")
    assert model.device.type == expected and model.config()["device"].startswith(expected)
    assert resolve_device("AUTO").type == expected and resolve_device(torch.device("cpu")).type == "cpu"


@pytest.mark.parametrize("bad", ["gpu", "cuda:x", "cuda:-1", "tpu", "", "cpu:0", 0, None])
def test_an_unknown_device_is_one_line_naming_the_setting(bad):
    with pytest.raises(ConfigError) as info:
        SharedGPLVM(device=bad)
    msg = str(info.value)
    assert "device" in msg and "'cpu', 'cuda', 'cuda:N' or 'auto'" in msg and "\n" not in msg


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a CUDA device")
@pytest.mark.parametrize("device", ["cuda", "cuda:0", "cuda:1"])
def test_cuda_without_a_gpu_is_refused_in_one_line(device):
    with pytest.raises(ConfigError, match="no CUDA device") as info:
        SharedGPLVM(device=device)
    assert "\n" not in str(info.value) and f"device={device!r}" in str(info.value)
    with pytest.raises(ConfigError, match="no CUDA device"):  # the body-part model builds its parts at once
        BodyPartModel(BODY_PARTS, {"device": device})


def test_to_device_cpu_keeps_every_output():
    model, views = fit(**SETTINGS["exact"])
    before = outputs(model, views)
    for a, b in zip(before, outputs(model.to_device("cpu"), views)):
        np.testing.assert_array_equal(a, b)


def test_a_file_from_a_gpu_loads_on_the_cpu(tmp_path, monkeypatch):
    """A file whose configs record ``device: cuda`` (written here with the recorded device faked) loads on the CPU,
    the shared model and the body-part model alike, and remembers the device that trained it."""
    model, views = fit(**SETTINGS["sparse"])
    human, robot = body_part_data()
    body = BodyPartModel(BODY_PARTS, {"max_iter": 5}).fit(human, robot)
    real_config = SharedGPLVM.config
    monkeypatch.setattr(SharedGPLVM, "config", lambda self: {**real_config(self), "device": "cuda:0"})
    body.model_config["device"] = "cuda"
    model.save(tmp_path / "shared.pt")
    body.save(tmp_path / "body.pt")
    monkeypatch.undo()
    loaded = load_model(tmp_path / "shared.pt")
    assert loaded.device == torch.device("cpu") and loaded.trained_device == "cuda:0"
    for a, b in zip(outputs(model, views), outputs(loaded, views)):
        np.testing.assert_array_equal(a, b)
    loaded_body = load_model(tmp_path / "body.pt")
    assert loaded_body.trained_device == "cuda"
    assert all(p.device == torch.device("cpu") for p in loaded_body.parts.values())
    for a, b in zip(body.map_to_robot(human), loaded_body.map_to_robot(human)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("kind", sorted(SETTINGS))
def test_every_tensor_a_model_makes_names_its_device(kind, tmp_path, monkeypatch):
    """With torch's default device set to ``meta`` (tensors without data), any tensor the model made without naming
    its device would land there and the first operation beside a cpu tensor would fail: what runs here on a cpu
    model runs on a cuda one. Kernels and priors are made on the CPU by design (then moved), so they are here too."""
    from rehabgp.models import gplvm_state

    def on_cpu(make):
        def made_on_cpu(*args, **kwargs):
            with torch.device("cpu"):
                return make(*args, **kwargs)
        return made_on_cpu

    monkeypatch.setattr(gplvm_module, "make_kernel", on_cpu(gplvm_module.make_kernel))
    monkeypatch.setattr(gplvm_state, "make_kernel", on_cpu(gplvm_state.make_kernel))  # a loaded model's kernels
    for module in ("rehabgp.models.views", "rehabgp.models.sparse"):
        monkeypatch.setattr(f"{module}.make_prior", on_cpu(__import__(module, fromlist=["x"]).make_prior))
    settings = dict(SETTINGS[kind], noise_prior={"name": "Gamma", "args": [2.0, 10.0]}, restarts=2)
    model = SharedGPLVM(latent_dim=2, max_iter=4, device="cpu", **settings)
    torch.set_default_device("meta")
    try:
        model.fit(paired_views(30), back_view="human")
        outputs(model, paired_views(30))
        model.add_back_constraint("patient")
        model.latent({"patient": paired_views(30)["human"]})
        model.save(tmp_path / "m.pt")
        outputs(load_model(tmp_path / "m.pt"), paired_views(30))
        model.to_device("cpu")
    finally:
        torch.set_default_device("cpu")


# ---------------------------------------------------------------------- cuda (where torch sees a GPU)
def _on(model: SharedGPLVM, device: torch.device) -> None:
    """Every parameter, buffer and cache of ``model`` is a float64 tensor on ``device``."""
    tensors = list(model.parameters()) + list(model.buffers()) + [model._X_train]
    tensors += list(model._means.values()) + list(model._stds.values())
    for view in model.views.values():
        cache = view._cache
        tensors += list(cache.values()) if isinstance(cache, dict) else list(cache)
    for t in tensors:
        assert t.device.type == device.type and t.dtype == torch.float64


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device on this machine")
class TestCuda:
    @pytest.mark.parametrize("kind", sorted(SETTINGS))
    def test_a_cuda_fit_matches_the_cpu_fit(self, kind):
        cpu, views = fit(n=40, max_iter=25, **SETTINGS[kind])
        gpu, _ = fit(n=40, max_iter=25, device="cuda", **SETTINGS[kind])
        _on(gpu, torch.device("cuda"))
        for a, b in zip(outputs(cpu, views), outputs(gpu, views)):
            assert isinstance(b, np.ndarray)
            np.testing.assert_allclose(b, a, rtol=1e-6, atol=1e-6 * max(1.0, float(np.abs(a).max())))

    @pytest.mark.parametrize("kind", sorted(SETTINGS))
    def test_a_cpu_model_moved_to_cuda_predicts_the_same(self, kind):
        model, views = fit(**SETTINGS[kind])
        before = outputs(model, views)
        model.to_device("cuda")
        _on(model, torch.device("cuda"))
        for a, b in zip(before, outputs(model, views)):
            np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * max(1.0, float(np.abs(a).max())))

    @pytest.mark.parametrize("kind", sorted(SETTINGS))
    def test_a_cuda_model_saves_and_loads_on_the_cpu(self, kind, tmp_path):
        gpu, views = fit(device="cuda", **SETTINGS[kind])
        gpu.save(tmp_path / "gpu.pt")
        loaded = load_model(tmp_path / "gpu.pt")
        assert loaded.device == torch.device("cpu") and loaded.trained_device.startswith("cuda")
        _on(loaded, torch.device("cpu"))
        for a, b in zip(outputs(gpu, views), outputs(loaded, views)):
            np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * max(1.0, float(np.abs(a).max())))

    def test_a_body_part_model_fits_on_cuda(self):
        human, robot = body_part_data()
        cpu = BodyPartModel(BODY_PARTS, {"max_iter": 10}).fit(human, robot)
        gpu = BodyPartModel(BODY_PARTS, {"max_iter": 10, "device": "cuda"}).fit(human, robot)
        for part in gpu.parts.values():
            _on(part, torch.device("cuda"))
        for a, b in zip(cpu.map_to_robot(human), gpu.map_to_robot(human)):
            np.testing.assert_allclose(b, a, rtol=1e-6, atol=1e-6 * max(1.0, float(np.abs(a).max())))
