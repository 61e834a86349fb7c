"""The system C compiler: which command it is (``$CC``, else ``cc``) and how a shared library is built.

Both compiled parts of jawport use it: the FMU's model library (:mod:`jawport.fmu.build`) and the
DART port's step kernel (:mod:`jawport.porting.engines.dart_kernel`).
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
from pathlib import Path

from jawport.errors import SolverError

DEFAULT_COMPILER = "cc"


def c_compiler() -> list[str]:
    """The C compiler command: ``$CC`` (which may carry arguments, e.g. ``ccache gcc``), else ``cc``."""
    return shlex.split(os.environ.get("CC", "").strip() or DEFAULT_COMPILER)


def compiler_available(compiler: list[str] | None = None) -> bool:
    """Whether the compiler command (default :func:`c_compiler`) is on PATH."""
    compiler = compiler or c_compiler()
    return bool(compiler) and shutil.which(compiler[0]) is not None


def compile_library(sources: Path, files, output: Path, flags, compiler: list[str] | None = None) -> None:
    """Compile ``files`` of the folder ``sources`` with ``flags`` into the shared library ``output``."""
    compiler = compiler or c_compiler()
    if not compiler_available(compiler):
        raise SolverError(f"no C compiler {compiler[0]!r} on PATH (set CC to choose one)")
    output.parent.mkdir(parents=True, exist_ok=True)
    command = [*compiler, *flags, "-I", str(sources), "-o", str(output), *(str(sources / f) for f in files), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        errors = [line for line in result.stderr.splitlines() if "error" in line] or result.stderr.splitlines()
        raise SolverError(f"C compilation failed ({' '.join(compiler)}): {errors[0] if errors else 'no message'}")
