"""The command-line ending the JSON benchmarks share: one document on stdout (and a file), one line on a bad config."""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Callable

__all__ = ["demo_config_parser", "emit_json"]


def emit_json(name: str, compute: Callable[[], dict[str, Any]], json_path: str | None = None) -> int:
    """Run ``compute`` and print its document (also written to ``json_path``); 0, or 2 with one line on stderr.

    :param name: the script's name, at the start of an error line.
    :param compute: builds the document; a :class:`~rehabgp.errors.RehabgpError` it raises is the bad-input case.
    :param json_path: where to write the document too (``None``: nowhere).
    """
    from rehabgp.errors import RehabgpError

    try:
        result = compute()
    except RehabgpError as exc:
        print(f"{name}: {exc}", file=sys.stderr)
        return 2
    text = json.dumps(result, indent=2)
    print(text)
    if json_path:
        with open(json_path, "w") as fh:
            fh.write(text + "\n")
    return 0


def demo_config_parser(description: str) -> argparse.ArgumentParser:
    """A parser with the arguments of a benchmark over the demo config: ``--seed``, ``--json`` and the overrides."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", default=None, help="also write the JSON document here")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of the demo config")
    return parser


def limit_threads(threads: int) -> None:
    """torch and every BLAS library on ``threads`` threads, scipy's own OpenBLAS included: it is loaded
    first (a limit only reaches the libraries already loaded; scipy's wheels ship their own)."""
    import importlib

    import torch
    from threadpoolctl import threadpool_limits

    for name in ("scipy.linalg", "scipy.optimize"):
        importlib.import_module(name)
    torch.set_num_threads(int(threads))
    threadpool_limits(int(threads))
