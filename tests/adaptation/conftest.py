"""A tiny trained model of one exercise (RTK) and the patient's sequences, shared by the adaptation tests."""
from __future__ import annotations

import pytest

SHRINK = ["model.max_iter=15", "data.stride=12", "data.exercises=[RTK]", "progress=false", "tracking.enabled=false"]


def compose_demo(tmp_dir, extra=()):
    from hydra import compose, initialize_config_module

    with initialize_config_module("rehabgp_conf", version_base="1.3"):
        return compose("demo", overrides=[*SHRINK, f"paths.output_dir={tmp_dir}", f"paths.launch_dir={tmp_dir}",
                                          *extra])


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    """``(trained, source, cfg)``: the shrunk default trained on the therapist's RTK sequences."""
    from rehabgp.workflow import train

    tmp = tmp_path_factory.mktemp("tiny_model")
    cfg = compose_demo(tmp)
    trained, _, source = train(cfg)
    return trained, source, cfg


@pytest.fixture(scope="session")
def rtk(tiny):
    """Encoded RTK sequences: ``{"correct", "arms_not_raised", "arms_not_outstretched": [(T, D)], "demos": [...]}``."""
    from rehabgp.data.datasets import select

    trained, source, _ = tiny
    enc = trained.human_space.encode
    out = {}
    for label in ("correct", "arms_not_raised", "arms_not_outstretched"):
        out[label] = [enc(s.human) for s in select(source.sequences(), role="patient", exercise="RTK", label=label)]
    out["demos"] = [enc(s.human) for s in select(source.sequences(), role="therapist", exercise="RTK",
                                                 label="correct", split="train")]
    out["truth"] = trained.robot_space.encode(source.ideal_robot("RTK"))
    return out


@pytest.fixture(scope="session")
def ideal(tiny, rtk):
    from rehabgp.adaptation import fit_ideal

    trained, _, _ = tiny
    return fit_ideal(trained.model, rtk["demos"], exercise="RTK", n_components=3)


@pytest.fixture(scope="session")
def targets(ideal, rtk):
    from rehabgp.adaptation import align_ideal

    return align_ideal(ideal, rtk["arms_not_raised"])
