"""The KERAAL table's rows and scores, shared by its in-sample evaluation (:mod:`rehabgp_experiments.keraal`) and
its hold-out protocols (:mod:`rehabgp_experiments.keraal_holdout`)."""
from __future__ import annotations

from typing import Any

import numpy as np

from rehabgp.data.datasets import PairedSequence
from rehabgp.errors import ConfigError
from rehabgp.evaluation import format_table, normalised_rmse, rmse

__all__ = ["METHODS", "FRAMEWISE", "option", "plain", "retarget_angles", "fit_gpr", "scores", "entry", "with_mean",
           "format_results"]

#: table rows: result key -> label
METHODS = {
    "gplvm_gmr": "shared GP-LVM + GMR",
    "retargeting": "retargeting baseline",
    "gpr": "direct GP regression",
    "gplvm_framewise": "shared GP-LVM (frame-wise)",
    "gplvm_refined": "shared GP-LVM (latent refined on the human GP)",
    "reference_model": "reference_model= (frame-wise)",
}
#: the frame-wise GP-LVM rows: result key -> the mapping's ``refine`` (the back constraint's latent points, or
#: each frame's refined from there on the human GP: :func:`rehabgp.models.refine.refine_latent`'s defaults)
FRAMEWISE = {"gplvm_framewise": None, "gplvm_refined": True}


def option(cfg: Any, key: str, default: Any = None) -> Any:
    """``cfg[key]``, or ``default`` where the node or the key is absent or null."""
    value = cfg.get(key, default) if cfg is not None else default
    return default if value is None else value


def plain(node: Any) -> dict[str, Any]:
    """A config node as a plain dict (empty for null)."""
    from rehabgp.workflow import container

    return dict(container(node) or {})


def retarget_angles(trained: Any, sequence: PairedSequence) -> np.ndarray:
    """The retargeting baseline's angles on the robot space's motors."""
    spec = trained.robot_space.spec
    if spec.retarget is None:
        raise ConfigError(f"robot {spec.name!r} has no geometric retargeting (the baseline)")
    from rehabgp.data.pairing import _takes_space

    space = trained.human_space
    angles = np.asarray(spec.retarget(sequence.human, space=space) if _takes_space(spec.retarget)
                        else spec.retarget(sequence.human), dtype=np.float64)
    names = list(spec.motor_names)
    return angles[:, [names.index(m) for m in trained.robot_space.motors]]


def fit_gpr(cfg: Any, H: np.ndarray, R: np.ndarray) -> Any:
    """The direct GP regression baseline (``cfg.gpr``'s options), fitted from human features to robot angles."""
    from rehabgp.models.gpr import GPRegressor

    opts = plain(option(cfg, "gpr", {}))
    return GPRegressor(seed=int(option(cfg, "seed", 0)), **opts).fit(H, R)


def scores(pred: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """``(RMSE in degrees, normalised RMSE)`` of one recording's mapping."""
    return rmse(pred, truth), normalised_rmse(pred, truth)


def entry(values: list[tuple[float, float]]) -> dict[str, float]:
    """One table cell: the recordings' scores averaged."""
    return {"rmse_deg": float(np.mean([v[0] for v in values])), "nrmse": float(np.mean([v[1] for v in values]))}


def with_mean(results: dict[str, dict[str, dict[str, float]]], exercises: list[str]) -> None:
    """Add each method's ``"mean"`` over the exercises it has, in place."""
    for method, per_ex in results.items():
        done = [per_ex[e] for e in exercises if e in per_ex]
        if done:
            per_ex["mean"] = {k: float(np.mean([d[k] for d in done])) for k in ("rmse_deg", "nrmse")}


def format_results(results: dict[str, dict[str, dict[str, float]]], exercises: list[str], title: str) -> str:
    """Table 1 layout: one row per method; RMSE (degrees) then normalised RMSE per exercise and their mean."""
    cols = list(exercises) + ["mean"]
    header = ["method"] + [f"{c} RMSE" for c in cols] + [f"{c} nRMSE" for c in cols]
    rows = []
    for method, per_ex in results.items():
        if not per_ex:
            continue
        label = METHODS.get(method, method)
        rows.append([label] + [per_ex[c]["rmse_deg"] if c in per_ex else "-" for c in cols]
                    + [per_ex[c]["nrmse"] if c in per_ex else "-" for c in cols])
    return format_table(header, rows, title=f"{title}\nRMSE in degrees over Poppy's motors; nRMSE = RMSE / the "
                                            f"program's spread")
