"""The device a model's tensors live on: ``cpu`` (default), ``cuda``, ``cuda:N`` or ``auto``.

Everything stays float64 whatever the device. The public API takes and returns numpy arrays on any device
(:func:`to_numpy` copies a tensor to the host first); the numpy path for a few points always runs on the CPU.
"""
from __future__ import annotations

import re
from typing import Any

import numpy as np
import torch

from rehabgp.errors import ConfigError

__all__ = ["DEVICE_CHOICES", "resolve_device", "to_numpy", "as_tensor"]

#: what the ``device`` setting accepts (``cuda:N``: the N-th GPU)
DEVICE_CHOICES = "'cpu', 'cuda', 'cuda:N' or 'auto' (cuda where torch sees a GPU, else cpu)"


def resolve_device(device: Any = "cpu") -> torch.device:
    """The ``torch.device`` of a ``device`` setting; ``ConfigError`` (one line) for an unknown one or a GPU
    that torch does not see."""
    if isinstance(device, torch.device):
        text = str(device)
    elif isinstance(device, str):
        text = device.strip().lower()
    else:
        raise ConfigError(f"device must be {DEVICE_CHOICES}, got {device!r}")
    if text == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if text == "cpu":
        return torch.device("cpu")
    match = re.fullmatch(r"cuda(?::(\d+))?", text)
    if match is None:
        raise ConfigError(f"device must be {DEVICE_CHOICES}, got {device!r}")
    if not torch.cuda.is_available():
        raise ConfigError(f"device={device!r}: torch sees no CUDA device on this machine; use device=cpu "
                          f"(or device=auto)")
    index = 0 if match.group(1) is None else int(match.group(1))
    if index >= torch.cuda.device_count():
        raise ConfigError(f"device={device!r}: torch sees {torch.cuda.device_count()} CUDA device(s) "
                          f"(cuda:0 to cuda:{torch.cuda.device_count() - 1})")
    return torch.device("cuda", index)


def to_numpy(t: torch.Tensor) -> np.ndarray:
    """``t`` as a numpy array (a host copy for a GPU tensor; the tensor's own memory on the CPU)."""
    return t.detach().cpu().numpy()


def as_tensor(a: Any, device: torch.device | str = "cpu") -> torch.Tensor:
    """A float64 tensor of array-like ``a`` on ``device``."""
    return torch.as_tensor(np.asarray(a, dtype=np.float64), dtype=torch.float64, device=device)
