"""What the registries share: names bound to ``"module:attr"`` targets, read lazily from an entry-point group.

Robots (``rehabgp.robots``), sensors (``rehabgp.sensors``), recording formats
(``rehabgp.formats``) and experiments (``rehabgp.experiments``) are each an
:class:`EntryPointRegistry`: a package declares ``[project.entry-points."GROUP"] name =
"module:attr"``; the group is read on the first look-up, a target stays a string (nothing is
imported) until its name is asked for, ``name-vN`` asks for version ``N`` of ``name``, and an
unknown name is one error listing the registered ones.
"""
from __future__ import annotations

import re
from importlib import import_module, metadata
from typing import Any, Callable, Generic, TypeVar

from rehabgp.errors import PluginError

__all__ = ["resolve_target", "EntryPointRegistry"]

T = TypeVar("T")
_VERSIONED = re.compile(r"^(?P<name>.+)-v(?P<version>\d+)$")


def resolve_target(kind: str, name: str, target: Any, accept: type | None = None) -> Any:
    """The callable ``target`` names (a callable is returned as it is).

    :param kind: what is being loaded, for the messages (e.g. ``"robot plugin"``).
    :param name: its registered name.
    :param target: a callable or ``"module:attr[.attr]"``.
    :param accept: a type whose instances are accepted as they are (a spec registered as data).
    :raises PluginError: the module fails to import, lacks the attribute, or it is not callable.
    """
    if callable(target) or (accept is not None and isinstance(target, accept)):
        return target
    module_name, _, attr = str(target).partition(":")
    try:
        obj: Any = import_module(module_name)
        for part in attr.split(".") if attr else []:
            obj = getattr(obj, part)
    except Exception as exc:  # a broken plugin must name itself
        raise PluginError(f"{kind} {name!r} ({target}) failed to load: {type(exc).__name__}: {exc}") from exc
    if accept is not None and isinstance(obj, accept):
        return obj
    if not callable(obj):
        raise PluginError(f"{kind} {name!r} ({target}) is not callable")
    return obj


class EntryPointRegistry(Generic[T]):
    """Names bound to callables (factories or functions), filled from an entry-point group on first use.

    A name may also be bound to an instance of ``expected`` itself (a spec written as data):
    :meth:`build` returns it as it is.

    :param kind: what a name stands for, in the messages (``"robot"``, ``"sensor"``).
    :param group: the entry-point group read lazily (``None``: registrations only).
    :param expected: the type :meth:`build` must return (``None``: anything).
    :param unknown_error: the exception an unknown name raises (e.g. ``ConfigError`` for a user's choice).
    """

    def __init__(self, kind: str, group: str | None, expected: type | None = None,
                 unknown_error: type[Exception] = PluginError):
        self.kind, self.group, self.expected, self.unknown_error = kind, group, expected, unknown_error
        self.targets: dict[str, Callable[..., Any] | str] = {}
        self._loaded = group is None

    def register(self, name: str, target: Any, overwrite: bool = False) -> None:
        """Bind ``name`` to a callable, an ``expected`` instance or ``"module:attr"``.

        :raises PluginError: ``name`` is taken and ``overwrite`` is false.
        """
        if name in self.targets and not overwrite:
            raise PluginError(f"{self.kind} {name!r} is already registered")
        self.targets[name] = target

    def _load_entry_points(self) -> None:
        if not self._loaded:
            # filled before it is marked loaded: a second thread looking up meanwhile reads the group again
            # (setdefault keeps what is there) rather than an empty table
            for ep in metadata.entry_points(group=self.group):
                self.targets.setdefault(ep.name, ep.value)
            self._loaded = True

    def names(self) -> list[str]:
        """Every registered name (the entry points included), sorted; imports nothing."""
        self._load_entry_points()
        return sorted(self.targets)

    def split(self, name: str) -> tuple[str, int | None]:
        """``(registered name, version or None)`` of ``name`` or ``name-vN``.

        :raises: :attr:`unknown_error`, listing the registered names, when neither is registered.
        """
        self._load_entry_points()
        if name in self.targets:
            return name, None
        match = _VERSIONED.match(str(name))
        if match and match["name"] in self.targets:
            return match["name"], int(match["version"])
        raise self.unknown_error(f"no {self.kind} named {name!r} (registered: {', '.join(self.names()) or 'none'})")

    def resolve(self, name: str) -> Any:
        """The callable (or ``expected`` instance) registered as ``name`` (imported now, once)."""
        base, _ = self.split(name)
        obj = resolve_target(f"{self.kind} plugin", base, self.targets[base], self.expected)
        self.targets[base] = obj
        return obj

    def build(self, name: str, **kwargs: Any) -> T:
        """Call the factory of ``name`` (or ``name-vN``) with ``kwargs`` and check what it returns.

        :raises PluginError: the factory fails, rejects its arguments, returns another type, or the
            object's ``version`` is not the one ``name-vN`` asks for.
        """
        base, version = self.split(name)
        factory = self.resolve(base)
        if self.expected is not None and isinstance(factory, self.expected) and kwargs:
            raise PluginError(f"{self.kind} {base!r} is registered as data and takes no arguments {sorted(kwargs)}")
        try:
            obj = factory if self.expected is not None and isinstance(factory, self.expected) else factory(**kwargs)
        except PluginError:
            raise
        except TypeError as exc:
            raise PluginError(f"{self.kind} plugin {base!r} rejected its arguments {sorted(kwargs)}: {exc}") from exc
        except Exception as exc:
            raise PluginError(f"{self.kind} plugin {base!r} failed to build: {type(exc).__name__}: {exc}") from exc
        if self.expected is not None and not isinstance(obj, self.expected):
            raise PluginError(f"{self.kind} plugin {base!r} returned {type(obj).__name__}, "
                              f"expected {self.expected.__name__}")
        if version is not None and getattr(obj, "version", None) != version:
            raise PluginError(f"{self.kind} {base!r} is version {getattr(obj, 'version', None)}, asked for v{version}")
        return obj
