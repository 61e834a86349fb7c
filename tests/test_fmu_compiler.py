"""``jawport fmu build`` compiles with the C compiler the user names."""

from __future__ import annotations

import sys


def test_fmu_build_compiles_with_the_compiler_named_by_cc(thesis_port, tmp_path, monkeypatch):
    from jawport.fmu.build import build_fmu

    log = tmp_path / "calls.txt"
    wrapper = tmp_path / "my-cc"
    wrapper.write_text(f'#!/bin/sh\necho "$@" >> {log}\nexec gcc "$@"\n')
    wrapper.chmod(0o755)
    monkeypatch.setenv("CC", f"{wrapper}")
    build_fmu(thesis_port, tmp_path / "jaw.fmu")
    assert "-shared" in log.read_text()


def _hanging_compiler(folder, marker: str):
    """A 'compiler' that never ends: a shell whose child sleeps with ``marker`` in its command line."""
    script = folder / "hanging-cc"
    script.write_text(f"#!/bin/sh\n{sys.executable} -c 'import time; time.sleep(600)' {marker} &\nwait\n")
    script.chmod(0o755)
    return script


def _gone(marker: str, within_s: float = 5.0) -> bool:
    """Whether every process with ``marker`` in its command line has ended (killed processes can
    take a moment to be scheduled and die on a loaded machine; one that was never killed lives on)."""
    import time

    import psutil

    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        alive = [p for p in _running(marker) if p.status() != psutil.STATUS_ZOMBIE]
        if not alive:
            return True
        time.sleep(0.05)
    return False


def _running(marker: str) -> list:
    import psutil

    return [p for p in psutil.process_iter(["cmdline"]) if marker in " ".join(p.info["cmdline"] or [])]


def test_a_compiler_that_writes_no_library_is_refused(converted_folder, tmp_path, monkeypatch, capsys):
    from jawport.cli import main

    monkeypatch.setenv("CC", "true")
    assert main(["fmu", "build", str(converted_folder), "-o", str(tmp_path / "jaw.fmu")]) == 3
    assert "reported success but wrote no library" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_a_hanging_compiler_is_ended_whole_at_its_time_limit(converted_folder, tmp_path, monkeypatch, capsys):
    from jawport.cli import main

    marker = f"jawport-test-marker-{tmp_path.name}"
    monkeypatch.setenv("CC", str(_hanging_compiler(tmp_path, marker)))
    monkeypatch.setenv("JAWPORT_COMPILER_TIMEOUT_S", "1")
    assert main(["fmu", "build", str(converted_folder), "-o", str(tmp_path / "jaw.fmu")]) == 3
    assert "took over 1 s and was ended" in capsys.readouterr().err
    assert _gone(marker) and not (tmp_path / "jaw.fmu").exists()


def test_sigterm_during_compilation_leaves_no_compiler_running(converted_folder, tmp_path):
    import os
    import signal
    import subprocess
    import time

    marker = f"jawport-test-marker-{tmp_path.name}"
    environment = {**os.environ, "CC": str(_hanging_compiler(tmp_path, marker))}
    process = subprocess.Popen([sys.executable, "-m", "jawport", "fmu", "build", str(converted_folder), "-o",
                                str(tmp_path / "jaw.fmu")], env=environment, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not _running(marker) and time.monotonic() < deadline:
        time.sleep(0.1)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 143 and "terminated (SIGTERM)" in stderr
    assert _gone(marker) and not (tmp_path / "jaw.fmu").exists()


def _logging_compiler(folder):
    log = folder / "calls.txt"
    wrapper = folder / "logging-cc"
    wrapper.write_text(f'#!/bin/sh\necho "$@" >> {log}\nexec gcc "$@"\n')
    wrapper.chmod(0o755)
    return wrapper, log


def _library(fmu) -> bytes:
    import zipfile

    with zipfile.ZipFile(fmu) as archive:
        return archive.read(next(n for n in archive.namelist() if n.startswith("binaries/") and n.endswith(".so")))


def test_the_same_sources_are_compiled_once_and_copied_from_the_library_cache(thesis_port, fit_port, tmp_path,
                                                                              monkeypatch):
    from jawport.fmu.build import build_fmu

    wrapper, log = _logging_compiler(tmp_path)
    monkeypatch.setenv("CC", str(wrapper))
    monkeypatch.setenv("JAWPORT_CACHE_DIR", str(tmp_path / "cache"))
    first, again = build_fmu(thesis_port, tmp_path / "a.fmu").path, build_fmu(thesis_port, tmp_path / "b.fmu").path
    assert len(log.read_text().splitlines()) == 1
    assert _library(first) == _library(again)
    build_fmu(fit_port, tmp_path / "fit.fmu")  # other constants, other sources: compiled
    build_fmu(thesis_port, tmp_path / "c.fmu", 3)  # FMI 3: other sources
    assert len(log.read_text().splitlines()) == 3
    assert len(list((tmp_path / "cache").glob("hannam2008-*.so"))) == 3
    assert not [p for p in (tmp_path / "cache").iterdir() if p.name.startswith(".")]  # no temporary file left


def test_a_cache_that_cannot_be_written_compiles_in_place(thesis_port, tmp_path, monkeypatch):
    from jawport.fmu.build import build_fmu

    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder\n")
    monkeypatch.setenv("JAWPORT_CACHE_DIR", str(blocked / "cache"))
    fmu = build_fmu(thesis_port, tmp_path / "jaw.fmu").path
    assert _library(fmu)[:4] == b"\x7fELF"


def test_a_stop_that_arrives_while_the_compiler_starts_still_ends_its_group(tmp_path, monkeypatch):
    """SIGTERM between the compiler's start and jawport's hold on it (a loaded machine's race): the
    signal is held until the group is known, and then ends it whole."""
    import signal
    import subprocess
    import time

    import pytest

    from jawport.ground import compiler

    class Stopped(Exception):
        pass

    def stop(signum, _frame):
        raise Stopped()

    marker = f"jawport-test-marker-start-{tmp_path.name}-{time.monotonic_ns()}"
    real_popen = subprocess.Popen

    def popen_then_sigterm(*args, **kwargs):
        started = real_popen(*args, **kwargs)
        deadline = time.monotonic() + 30
        while not _running(marker) and time.monotonic() < deadline:
            time.sleep(0.05)
        signal.raise_signal(signal.SIGTERM)  # the handler would run here, before the caller holds the process
        return started

    monkeypatch.setattr(compiler.subprocess, "Popen", popen_then_sigterm)
    previous = signal.signal(signal.SIGTERM, stop)
    try:
        with pytest.raises(Stopped):
            compiler._run_compiler([str(_hanging_compiler(tmp_path, marker))], ["hanging-cc"])
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert _gone(marker)
