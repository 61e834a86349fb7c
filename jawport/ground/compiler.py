"""The system C compiler: which command it is (``$CC``, else ``cc``) and how a shared library is built.

Both compiled parts of jawport use it: the FMU's model libraries (:mod:`jawport.fmu.build`) and the
DART port's step kernel (:mod:`jawport.porting.engines.dart_kernel`). Both go through the library
cache (:func:`cached_library`): a library is compiled once for each set of sources (the files' bytes
and every header beside them), flags and compiler command, into :func:`cache_folder`, and copied
from there when the same sources are built again, so a changed source, flag or compiler builds
anew. The folder may be deleted at any time; where it cannot be written, the library is compiled
in place.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

from jawport.ground.deferred_signals import signals_deferred
from jawport.ground.errors import SolverError

DEFAULT_COMPILER = "cc"
# A compilation taking longer than this (s) is ended and refused; the variable changes it.
TIMEOUT_VARIABLE = "JAWPORT_COMPILER_TIMEOUT_S"
DEFAULT_TIMEOUT_S = 300.0


def c_compiler(variable: str = "CC", default: str = DEFAULT_COMPILER) -> list[str]:
    """The C compiler command: ``$CC`` (which may carry arguments, e.g. ``ccache gcc``), else ``cc``;
    a cross compiler's from its own variable and default (:mod:`jawport.fmu.platforms`)."""
    return shlex.split(os.environ.get(variable, "").strip() or default)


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
    returncode, stderr = _run_compiler(command, compiler)
    if returncode != 0:
        errors = [line for line in stderr.splitlines() if "error" in line] or stderr.splitlines()
        raise SolverError(f"C compilation failed ({' '.join(compiler)}): {errors[0] if errors else 'no message'}")
    if not output.is_file() or output.stat().st_size == 0:
        raise SolverError(f"the C compiler ({' '.join(compiler)}) reported success but wrote no library {output.name}")


def cache_folder() -> Path:
    """``$JAWPORT_CACHE_DIR``, else ``$XDG_CACHE_HOME/jawport``, else ``~/.cache/jawport``."""
    chosen = os.environ.get("JAWPORT_CACHE_DIR", "").strip()
    if chosen:
        return Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME", "").strip() or Path.home() / ".cache"
    return Path(base) / "jawport"


def cached_library_path(sources: Path, files, flags, compiler: list[str], name: str) -> Path:
    """Where the cache keeps the library ``name`` (e.g. ``jaw.so``) of ``files`` (and the headers of
    ``sources``) built with ``flags`` by ``compiler``: ``<stem>-<hash><suffix>`` in :func:`cache_folder`."""
    digest = hashlib.sha256("\0".join([*compiler, *flags]).encode())
    headers = sorted(path.name for path in sources.glob("*.h"))
    for part in [*files, *headers]:
        digest.update(f"\0{part}\0".encode())
        digest.update((sources / part).read_bytes())
    named = Path(name)
    return cache_folder() / f"{named.stem}-{digest.hexdigest()[:20]}{named.suffix}"


def cached_library(sources: Path, files, output: Path, flags, compiler: list[str] | None = None) -> None:
    """:func:`compile_library` through the library cache: ``output`` a copy of the cached library,
    which is compiled first if the cache lacks it (written whole or not at all)."""
    compiler = compiler or c_compiler()
    cached = cached_library_path(sources, files, flags, compiler, output.name)
    if not cached.is_file():
        try:
            cached.parent.mkdir(parents=True, exist_ok=True)
            handle, temporary = tempfile.mkstemp(prefix=f".{cached.name}.", suffix=output.suffix, dir=cached.parent)
        except OSError:  # a cache that cannot be written: compile in place
            compile_library(sources, files, output, flags, compiler)
            return
        os.close(handle)
        try:
            compile_library(sources, files, Path(temporary), flags, compiler)
            os.replace(temporary, cached)
        finally:
            Path(temporary).unlink(missing_ok=True)
    output.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(cached, output)


def _run_compiler(command: list[str], compiler: list[str]) -> tuple[int, str]:
    """Run the compiler in a process group of its own, which is ended whole (no orphaned compiler or
    linker) when it overruns :func:`compiler_timeout_s` or when jawport itself is stopped."""
    timeout = compiler_timeout_s()
    process: subprocess.Popen | None = None
    try:
        # A stop that arrives while the group starts is held until the group is known, so that it
        # ends the group too (on a loaded machine one came between the two and left it running).
        with signals_deferred() as deferral:
            process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                       start_new_session=True)
            deferral.raise_pending()
        _, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        assert process is not None
        _end_group(process)
        raise SolverError(f"C compilation ({' '.join(compiler)}) took over {timeout:g} s and was ended "
                          f"(${TIMEOUT_VARIABLE} changes the limit)") from None
    except BaseException:
        if process is not None:
            _end_group(process)
        raise
    return process.returncode, stderr


def _end_group(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    process.wait()


def compiler_timeout_s() -> float:
    from jawport.ground.limits import environment_number

    return environment_number(TIMEOUT_VARIABLE, DEFAULT_TIMEOUT_S, "seconds")
