"""The keyword arguments of a config's ``_target_``, read from its source file without importing it.

Importing a model class to check one added key (``+model.x=1``) would cost the seconds of
importing torch; the source says the same for a class or function defined plainly (its
``__init__`` or its own parameters), following a package's re-exports (``from .m import X``).
"""
from __future__ import annotations

import ast
from importlib.util import find_spec
from pathlib import Path

__all__ = ["ANY", "source_arguments"]

#: the target takes any keyword (``**kwargs``)
ANY = ("**",)


def _module_file(name: str) -> Path | None:
    """The source file of a module, found without importing its parent packages."""
    top, *rest = name.split(".")
    try:
        spec = find_spec(top)
    except (ImportError, ValueError):
        return None
    if spec is None:
        return None
    if not rest:
        return Path(spec.origin) if spec.origin and spec.origin.endswith(".py") else None
    for base in spec.submodule_search_locations or []:
        path = Path(base).joinpath(*rest)
        for candidate in (path.with_suffix(".py"), path / "__init__.py"):
            if candidate.is_file():
                return candidate
    return None


def _definition(module: str, attr: str, hops: int = 4) -> ast.AST | None:
    for _ in range(hops):
        path = _module_file(module)
        if path is None:
            return None
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            if isinstance(node, (ast.ClassDef, ast.FunctionDef)) and node.name == attr:
                return node
        imports = [n for n in tree.body if isinstance(n, ast.ImportFrom) and n.module and not n.level
                   and any((a.asname or a.name) == attr for a in n.names)]
        if not imports:
            return None
        module = imports[-1].module
        attr = next(a.name for a in imports[-1].names if (a.asname or a.name) == attr)
    return None


def source_arguments(target: str) -> tuple[str, ...] | None:
    """The keyword arguments ``target`` (``"pkg.module.Name"``) takes, :data:`ANY`, or ``None`` if unknown."""
    module, _, attr = target.rpartition(".")
    node = _definition(module, attr) if module else None
    if isinstance(node, ast.ClassDef):
        if node.decorator_list:  # a dataclass or another generated __init__
            return None
        node = next((n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == "__init__"), None)
    if not isinstance(node, ast.FunctionDef):
        return None
    args = node.args
    if args.kwarg is not None:
        return ANY
    return tuple(a.arg for a in [*args.posonlyargs, *args.args, *args.kwonlyargs] if a.arg not in ("self", "cls"))
