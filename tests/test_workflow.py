"""rehabgp.workflow helpers that do not need a trained model."""
from __future__ import annotations

import torch
from omegaconf import OmegaConf

from rehabgp.threadpolicy import available_cores
from rehabgp.workflow import configure_threads


def test_configure_threads_sets_torch_and_follows_the_thread_policy_when_unset():
    before = torch.get_num_threads()
    try:
        assert configure_threads(OmegaConf.create({"threads": 1})) == 1
        assert torch.get_num_threads() == 1
        auto = configure_threads(OmegaConf.create({"threads": None}))  # rehabgp.threadpolicy.auto_threads
        assert 1 <= auto <= available_cores() and torch.get_num_threads() == auto
    finally:
        torch.set_num_threads(before)
