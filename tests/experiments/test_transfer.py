"""The transfer experiment (Table 2 and the specificity line) on a tiny RTK-only model."""
from __future__ import annotations

import json

import pytest
from omegaconf import OmegaConf, open_dict

SHRINK = ["model.max_iter=15", "data.stride=12", "data.exercises=[RTK]", "progress=false", "tracking.enabled=false"]


def _cfg(tmp, adaptation="paper", transfer=None):
    from hydra import compose, initialize_config_module

    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        cfg = compose("demo", overrides=[*SHRINK, f"paths.output_dir={tmp}", f"paths.launch_dir={tmp}"])
        strategy = compose("adapt", overrides=[f"adaptation={adaptation}", "model_path=m", "patient=p",
                                               "exercise=RTK"]).adaptation
    with open_dict(cfg):
        cfg.adaptation = strategy
        cfg.transfer = OmegaConf.create({"n_components": 3, **(transfer or {})})
    return cfg


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    from rehabgp.workflow import train

    tmp = tmp_path_factory.mktemp("transfer")
    trained, _, source = train(_cfg(tmp))
    return trained, source, tmp


class _Logger:
    def __init__(self):
        self.logged, self.figures = {}, []

    def metrics(self, values, step=None):
        self.logged.update(values)

    def figure(self, fig, name):
        self.figures.append(name)


def _pair(value):
    return isinstance(value, list) and len(value) == 2 and all(isinstance(v, float) for v in value)


def test_table_2_results_figure_and_metrics(tiny, tmp_path):
    from rehabgp_experiments.transfer import evaluate

    trained, source, tmp = tiny
    cfg = _cfg(tmp, transfer={"n_samples": 4})
    logger = _Logger()
    results, table = evaluate(cfg, trained, source, logger=logger, out_dir=tmp_path)
    rtk = results["transfer"]["RTK"]
    assert set(rtk) == {"correct", "incorrect_before", "incorrect_after"} and all(_pair(v) for v in rtk.values())
    assert set(results["specificity"]) == {"before", "after"} and all(_pair(v) for v in results["specificity"].values())
    assert rtk["incorrect_after"][0] < rtk["incorrect_before"][0]
    assert results["transfer_details"]["RTK"]["error"] == "arms_not_raised"
    json.dumps(results)                                               # results.json material
    assert "Table 2" in table and "Incorrect after update" in table and "Specificity (RTK" in table
    assert (tmp_path / "transfer_RTK.png").stat().st_size > 10_000
    assert logger.figures == ["figures/transfer_RTK.png"]
    assert "transfer.RTK.incorrect_after.mean" in logger.logged and "specificity.before.std" in logger.logged


def test_none_strategy_changes_nothing(tiny):
    from rehabgp_experiments.transfer import evaluate

    trained, source, tmp = tiny
    results, table = evaluate(_cfg(tmp, adaptation="none", transfer={"n_samples": 3, "figures": False}),
                              trained, source)
    rtk = results["transfer"]["RTK"]
    assert rtk["incorrect_after"] == rtk["incorrect_before"]
    assert results["specificity"]["after"] == results["specificity"]["before"]
    assert "adaptation: none" in table
