"""Fixtures of the model tests (helpers live in :mod:`gp_helpers`)."""
from __future__ import annotations

import pytest
from gp_helpers import fitted_body_parts, fitted_gplvm


@pytest.fixture(scope="module")
def gplvm():
    return fitted_gplvm()


@pytest.fixture(scope="module")
def body_parts():
    return fitted_body_parts()


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    """Tiny matrices: one thread is faster than several on shared cores (restored afterwards)."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)
