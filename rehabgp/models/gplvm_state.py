"""What a :class:`~rehabgp.models.gplvm.SharedGPLVM` model file holds: its configuration, structure and tensors."""
from __future__ import annotations

from typing import Any, Mapping

from torch import nn

from rehabgp.models.backconstraint import RBFBackConstraint
from rehabgp.models.kernels import make_kernel

__all__ = ["GPLVMState"]


class GPLVMState:
    """``state`` / ``from_state`` of the shared GP-LVM (a mixin; :class:`~rehabgp.models.persistence.ModelFile`
    writes and reads them)."""

    def state(self) -> dict[str, Any]:
        """Everything a model file holds for this model: config, tensors and structure."""
        self._check_fitted()
        tensors = {f"param.{k}": v.detach().clone() for k, v in self.state_dict().items()}
        for name in self.view_names:
            tensors[f"mean.{name}"] = self._means[name].clone()
            tensors[f"std.{name}"] = self._stds[name].clone()
        structure = {
            "view_names": self.view_names,
            "view_dims": {k: self.views[k].dim for k in self.view_names},
            "back_view": self.back_view,
            "back_constraints": {k: {"bandwidth": bc.bandwidth, "centres": int(bc.centres.shape[0]),
                                     "source": self.back_data_view(k)} for k, bc in self.back_constraints.items()},
            "n_train": int(self._Yback.shape[0]),
            "inducing": self.fit_inducing,
        }
        return {"config": self.config(), "structure": structure, "tensors": tensors}

    @classmethod
    def from_state(cls, state: Mapping[str, Any]) -> Any:
        config = dict(state["config"])
        structure = state["structure"]
        tensors = state["tensors"]
        model = cls(**config)
        tensors = {k: v.to(model.device) for k, v in tensors.items()}
        model.view_names = list(structure["view_names"])
        model.back_view = structure["back_view"]
        model._means = {k: tensors[f"mean.{k}"] for k in model.view_names}
        model._stds = {k: tensors[f"std.{k}"] for k in model.view_names}
        model.register_buffer("_Yback", tensors["param._Yback"])
        model.fit_inducing = structure.get("inducing", model.inducing)  # sparse where the fit switched to it
        views = nn.ModuleDict()
        for name in model.view_names:
            kernel = make_kernel(input_dim=model.latent_dim, **model.kernel_config)
            views[name] = model._make_view(name, tensors[f"param.views.{name}.Y"], kernel,
                                           tensors.get(f"param.views.{name}.Z"))
        model.views = views
        bcs = nn.ModuleDict()
        sources = {}
        for name, info in structure["back_constraints"].items():
            centres = tensors[f"param.back_constraints.{name}.centres"]
            bcs[name] = RBFBackConstraint(centres, model.latent_dim, info["bandwidth"])
            sources[name] = info.get("source", name)
        model.back_constraints = bcs
        model._back_sources = {k: v for k, v in sources.items() if k != v}
        state_dict = {k[len("param."):]: v for k, v in tensors.items() if k.startswith("param.")}
        missing, unexpected = model.load_state_dict(state_dict, strict=False)
        if missing or unexpected:
            from rehabgp.errors import ModelFileError

            raise ModelFileError(f"model state does not match its structure (missing {missing}, unexpected {unexpected})")
        model._condition()
        return model
