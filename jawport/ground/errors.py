"""The exceptions jawport raises for problems a user can fix, and the exit codes they map to.

The command line turns each of them into one line on stderr and an exit code; nothing else
in the package should print a traceback for bad input. :data:`EXIT_CODES` is the one list of
exit codes (the README copies it):

====  =====================================================================================
code  meaning
====  =====================================================================================
0     success
1     internal error (a bug): one line naming it; ``JAWPORT_TRACEBACK=1`` shows the traceback
2     bad input or usage: a file that cannot be read (``file:line: ...``), an inconsistent
      model, a bad option or value
3     a simulation, optimisation or compilation could not produce a result
4     an output cannot be written: the path is a file where a folder goes (or the reverse),
      the file exists (``--force`` replaces it), the folder is not writable, another command
      is writing the output, it holds an immutable file, or its file system lacks room
5     an optional engine is not installed; the line names the extra (``pip install 'jawport[dart]'``)
6     the report was written, but some of its figures failed (the line names them)
7     a sweep's dask cluster cannot be reached, or its workers cannot run the sweep
130   interrupted (Ctrl-C); no partial output is left
129   hung up (SIGHUP); no partial output is left
143   terminated (SIGTERM); no partial output is left
====  =====================================================================================
"""

from __future__ import annotations

import signal
from pathlib import Path
from types import MappingProxyType

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_INPUT = 2
EXIT_SOLVER = 3
EXIT_OUTPUT = 4
EXIT_MISSING_EXTRA = 5
EXIT_REPORT_INCOMPLETE = 6
EXIT_CLUSTER = 7
EXIT_INTERRUPTED = 130
EXIT_HUNG_UP = 129  # 128 + SIGHUP, as a shell reports a process that a signal ended
EXIT_TERMINATED = 143  # 128 + SIGTERM

EXIT_CODES = MappingProxyType({
    EXIT_OK: "success",
    EXIT_INTERNAL: "internal error (a bug in jawport): one line naming it; JAWPORT_TRACEBACK=1 shows the traceback",
    EXIT_INPUT: "bad input or usage: an input file that cannot be read or converted (named with its line), "
                "an inconsistent model, a bad option or value",
    EXIT_SOLVER: "a simulation, optimisation or C compilation could not produce a result",
    EXIT_OUTPUT: "an output cannot be written: a file where a folder goes (or the reverse), an existing output "
                 "file or output folder (--force replaces it), a folder that is not writable, an output another "
                 "command is writing, an immutable file, a file system without room",
    EXIT_MISSING_EXTRA: "an optional engine is not installed: the message names the extra to install",
    EXIT_REPORT_INCOMPLETE: "the report was written, but some of its figures failed (the message names them)",
    EXIT_CLUSTER: "a sweep's dask cluster cannot be reached, or its workers cannot run the sweep",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C): nothing partial is left behind",
    EXIT_HUNG_UP: "hung up (SIGHUP, the terminal closed): nothing partial is left behind",
    EXIT_TERMINATED: "terminated (SIGTERM, e.g. kill or a job scheduler): nothing partial is left behind",
})

# Optional imports -> the extra of pyproject.toml that installs them.
EXTRAS = MappingProxyType({
    "opensim": ("opensim", "OpenSim"),
    "dartpy": ("dart", "DART"),
    "mujoco": ("mujoco", "MuJoCo"),
    "fmpy": ("fmu", "FMPy"),
    "cvxpy": ("inverse", "cvxpy"),
    "clarabel": ("inverse", "Clarabel"),
    "osqp": ("inverse", "OSQP"),
    "daqp": ("inverse", "DAQP"),
    "matplotlib": ("report", "matplotlib"),
    "dask": ("sweep", "Dask"),
    "distributed": ("sweep", "dask.distributed"),
    "SALib": ("sweep", "SALib"),
    "pandas": ("sweep", "pandas"),
    "pyarrow": ("sweep", "pyarrow"),
})


class JawportError(Exception):
    """Base of every error caused by input or configuration rather than by a bug."""

    exit_code = EXIT_INTERNAL


class ConversionError(JawportError):
    """An input file cannot be read or converted; names the file and line when known."""

    exit_code = EXIT_INPUT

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

    exit_code = EXIT_INPUT


class SolverError(JawportError):
    """A simulation or optimisation could not produce a result."""

    exit_code = EXIT_SOLVER


class OutputError(JawportError):
    """An output path cannot be written (checked before the work starts)."""

    exit_code = EXIT_OUTPUT

    def __init__(self, message: str, path: str | Path):
        self.path = Path(path)
        super().__init__(f"{self.path}: {message}")


class MissingExtraError(JawportError):
    """An optional engine is not installed; the message names the extra that installs it."""

    exit_code = EXIT_MISSING_EXTRA

    def __init__(self, module: str, needed_for: str = "", load_error: str = ""):
        self.module = module
        extra, label = EXTRAS.get(module, (None, module))
        install = f"pip install 'jawport[{extra}]'" if extra else f"install the Python module {module!r}"
        purpose = f" for {needed_for}" if needed_for else ""
        if load_error:
            super().__init__(f"{label} (module {module!r}) is installed but cannot be loaded{purpose}: {load_error}"
                             f"{_system_package_hint(load_error)}")
        else:
            super().__init__(f"{label} is not installed (module {module!r}), needed{purpose}: {install}")


class ReportIncompleteError(JawportError):
    """The report was written, but figures failed; ``failed`` lists where and why."""

    exit_code = EXIT_REPORT_INCOMPLETE

    def __init__(self, index: Path, failed: list[dict]):
        self.index = Path(index)
        self.failed = failed
        names = ", ".join(entry["where"] for entry in failed[:5]) + (" ..." if len(failed) > 5 else "")
        super().__init__(f"{self.index} written, but {len(failed)} figure(s) failed: {names} "
                         "(the page's 'Not computed' list says why)")


# Shared libraries the engines' wheels load from the system, and the Debian package that has them.
SYSTEM_LIBRARIES = MappingProxyType({"libtbb": "libtbb12", "libgfortran": "libgfortran5", "libgomp": "libgomp1"})


def _system_package_hint(load_error: str) -> str:
    for library, package in SYSTEM_LIBRARIES.items():
        if library in load_error:
            return f" (Debian/Ubuntu: apt-get install {package})"
    return ""


def missing_extra(error: ImportError, needed_for: str = "") -> MissingExtraError | None:
    """The :class:`MissingExtraError` for an optional module that is absent (or installed but not
    loadable, e.g. a missing system library), or None when the module is not an optional one."""
    root = (error.name or "").split(".")[0]
    if root not in EXTRAS:
        return None
    if isinstance(error, ModuleNotFoundError) and error.name == root:
        return MissingExtraError(root, needed_for)
    return MissingExtraError(root, needed_for, " ".join(str(error).split()))


class ClusterError(JawportError):
    """A dask cluster cannot be reached, or its workers cannot run a sweep."""

    exit_code = EXIT_CLUSTER


class Terminated(BaseException):
    """SIGTERM or SIGHUP, raised where the command is, so that its outputs are unwound as on Ctrl-C."""

    CODES: dict[int, tuple[str, int]] = {signal.SIGTERM: ("terminated", EXIT_TERMINATED),
                                         signal.SIGHUP: ("hung up", EXIT_HUNG_UP)}

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
        self.name = signal.Signals(signum).name
        self.word, self.exit_code = self.CODES[signum]


def ending_behind(error: BaseException) -> BaseException | None:
    """The Ctrl-C or termination an error stands for: a compiled module whose loading a signal
    stopped reports an ImportError ("initialization failed", pybind11's) caused by it."""
    seen = error.__cause__ or error.__context__
    while seen is not None:
        if isinstance(seen, (KeyboardInterrupt, Terminated)):
            return seen
        seen = seen.__cause__ or seen.__context__
    return None


def raise_ending_behind(error: BaseException) -> None:
    """Raise the Ctrl-C or termination behind ``error``, if one is: a step that records its
    failures and goes on (a report figure, a sweep sample) must still stop on a signal."""
    behind = ending_behind(error)
    if behind is not None:
        raise behind
