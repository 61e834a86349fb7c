"""The exceptions jawport raises for problems a user can fix.

The command line turns each of them into one line on stderr and an exit code; nothing else
in the package should print a traceback for bad input.
"""

from __future__ import annotations

from pathlib import Path


class JawportError(Exception):
    """Base of every error caused by input or configuration rather than by a bug."""

    exit_code = 1


class ConversionError(JawportError):
    """An input file cannot be read or converted; names the file and line when known."""

    exit_code = 2

    def __init__(self, message: str, path: str | Path | None = None, line: int | None = None):
        self.message = message
        self.path = None if path is None else Path(path)
        self.line = line
        super().__init__(self._formatted())

    def _formatted(self) -> str:
        if self.path is None:
            return self.message
        where = str(self.path) if self.line is None else f"{self.path}:{self.line}"
        return f"{where}: {self.message}"


class ModelError(JawportError):
    """A model is inconsistent (unknown body, bad joint parameter, ...)."""

    exit_code = 2


class SolverError(JawportError):
    """A simulation or optimisation could not produce a result."""

    exit_code = 3


class ClusterError(JawportError):
    """A dask cluster cannot be reached, or its workers cannot run a sweep."""

    exit_code = 1
