"""The one error hierarchy of rehabgp.

Every failure that a user can cause (a bad file, a bad config, a broken plugin, a
model file that was tampered with) raises a subclass of :class:`RehabgpError`.
The command-line tools turn it into one line on stderr and exit status 2.
"""
from __future__ import annotations

__all__ = [
    "RehabgpError",
    "DataError",
    "ConfigError",
    "ModelFileError",
    "NumericalError",
    "PluginError",
    "OutputExistsError",
]


class RehabgpError(Exception):
    """Base class of the errors rehabgp raises on purpose."""


class DataError(RehabgpError, ValueError):
    """An input file or array is not what was expected.

    :param message: what was expected.
    :param path: the file, if any.
    :param where: the line, frame or key, if known.
    """

    def __init__(self, message: str, path: object | None = None, where: object | None = None):
        self.path = None if path is None else str(path)
        self.where = where
        self.reason = message
        prefix = ""
        if self.path is not None:
            prefix = self.path
            if where is not None:
                prefix += f":{where}"
            prefix += ": "
        elif where is not None:
            prefix = f"{where}: "
        super().__init__(prefix + message)


class ConfigError(RehabgpError, ValueError):
    """A configuration value is missing or invalid."""


class ModelFileError(RehabgpError):
    """A model file cannot be read: missing, truncated, tampered with or of another format."""


class NumericalError(RehabgpError, RuntimeError):
    """A numerical step failed (e.g. a Cholesky factorisation even with the largest jitter)."""


class PluginError(RehabgpError):
    """A robot or observation-space plugin cannot be found or is broken."""


class OutputExistsError(RehabgpError, FileExistsError):
    """An output file exists and ``overwrite`` was not asked for."""
