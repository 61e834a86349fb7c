"""Fault injection: outputs survive signals, races, full disks and immutable files.

In the spirit of a Jepsen nemesis, the slow tests end commands with SIGKILL, SIGTERM and SIGINT at
seeded random points, run writers and a reader at once, and check every time that the output is
entirely the old one or entirely the new one, that nothing is left beside it or in ``TMPDIR``, and
that the command said so in one line with its documented exit code. The fast tests check the
machinery itself: the exchange rename, the claim on an output and its work folder, the pre-checks.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from jawport.cli import main
from jawport.ground.errors import EXIT_CLUSTER, EXIT_OUTPUT, EXIT_SOLVER, OutputError, Terminated
from jawport.ground.staging import claimed_output, staged_directory, work_folder

JAWPORT = [str(Path(sys.executable).with_name("jawport"))]  # the console script, as a user starts it
ENDING_CODES = {signal.SIGTERM: 143, signal.SIGINT: 130, signal.SIGHUP: 129}
# Python's own first lines (exit 1) for a Ctrl-C during its start-up, before any code of jawport's
# runs: while it imports io for the standard streams, or its site module (the editable install's
# path finder is imported there). Both measured by signalling `python -c pass` at 0-8 ms.
INTERPRETER_NOT_STARTED = ("Fatal Python error: init_sys_streams: can't initialize sys standard streams",
                           "Fatal Python error: init_import_site: Failed to import the site module")


def tree(folder: Path) -> dict[str, bytes | None]:
    """Every entry below ``folder``: a file's bytes, None for a folder."""
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None) for p in sorted(folder.rglob("*"))}


def one_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


# ---------------------------------------------------------------- the machinery


def test_a_folder_output_is_swapped_in_whole_keeping_the_entries_it_does_not_write(tmp_path):
    out = tmp_path / "out"
    (out / "Geometry").mkdir(parents=True)
    (out / "Geometry" / "old.obj").write_text("old mesh")
    (out / "model.osim").write_text("old model")
    (out / "notes.txt").write_text("the user's own")
    out.chmod(0o750)
    before = out.stat().st_ino
    with staged_directory(out) as staging:
        (staging / "Geometry").mkdir()
        (staging / "Geometry" / "new.obj").write_text("new mesh")
        (staging / "model.osim").write_text("new model")
        assert staging.parent == tmp_path  # beside the output, not in it
    assert tree(out) == {"Geometry": None, "Geometry/new.obj": b"new mesh", "model.osim": b"new model",
                         "notes.txt": b"the user's own"}
    assert out.stat().st_ino != before and out.stat().st_mode & 0o777 == 0o750  # a new folder, the old mode
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_staged_write_that_fails_leaves_the_old_folder_and_no_staging(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "model.osim").write_text("old model")
    with pytest.raises(RuntimeError), staged_directory(out) as staging:
        (staging / "model.osim").write_text("new model")
        raise RuntimeError("the work failed")
    assert tree(out) == {"model.osim": b"old model"} and sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_claimed_output_holds_the_commands_temporary_files_and_refuses_a_second_holder(tmp_path):
    import tempfile

    out = tmp_path / "out"
    stale = work_folder(out) / "tmp" / "jawport-fmu-killed"
    stale.mkdir(parents=True)  # what a SIGKILLed command left
    before = tempfile.gettempdir(), os.environ.get("TMPDIR")
    with claimed_output(out) as work:
        assert not stale.exists() and work == work_folder(out)
        assert Path(tempfile.gettempdir()).parent == work and os.environ["TMPDIR"] == tempfile.gettempdir()
        with pytest.raises(OutputError, match="another jawport command is writing this output now") as second:
            with claimed_output(out):
                pass
        assert second.value.exit_code == EXIT_OUTPUT
        with staged_directory(out) as staging:
            assert staging.parent == work
            (staging / "a.txt").write_text("a")
    assert (tempfile.gettempdir(), os.environ.get("TMPDIR")) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"] and tree(out) == {"a.txt": b"a"}


def test_a_signal_taken_by_another_thread_never_stops_a_held_block_half_way():
    """Ctrl-C at 0.33 s of ``fmu build`` once left ``.jaw.fmu.jawport``: the kernel handed the signal to
    a thread that did not block it, Python's C-level handler marked it for the main thread, and its
    Python handler ran inside the claim, after the claim's folder was made. Here a thread made before
    the block sends the process SIGINT while the main thread is inside it."""
    from jawport.ground.staging import signals_held

    inside, sent = threading.Event(), threading.Event()

    def send() -> None:
        inside.wait(5)
        os.kill(os.getpid(), signal.SIGINT)  # the main thread blocks it: this thread takes it
        sent.set()

    sender = threading.Thread(target=send)
    sender.start()  # before the block: SIGINT is not blocked in it
    entered = finished = False
    with pytest.raises(KeyboardInterrupt):
        with signals_held():
            entered = True
            inside.set()
            sent.wait(5)
            time.sleep(0.05)  # many checks of pending signals
            finished = True
    sender.join()
    assert entered and finished


@pytest.mark.parametrize("command", ("fmu build", "sweep", "convert"))
def test_a_second_command_on_an_output_in_use_is_refused_in_one_line_before_any_work(
        command, tmp_path, converted_folder, capsys):
    out = tmp_path / ("jaw.fmu" if command == "fmu build" else "out")
    arguments = {"fmu build": ["fmu", "build", str(converted_folder), "-o", str(out)],
                 "sweep": ["sweep", "--example", "gape", "--workers", "0", "-o", str(out)],
                 "convert": ["convert", "-o", str(out)]}[command]
    began = time.perf_counter()
    with claimed_output(out):  # another command holds it
        assert main(arguments) == EXIT_OUTPUT
    line = one_line(capsys.readouterr().err)
    assert "another jawport command is writing this output now" in line and time.perf_counter() - began < 2.0
    assert sorted(p.name for p in tmp_path.iterdir()) == []


@pytest.mark.parametrize("ending, code, fragment", ((KeyboardInterrupt(), 130, "interrupted (Ctrl-C)"),
                                                    (None, 143, "terminated (SIGTERM)")))
def test_a_signal_that_stops_a_compiled_module_loading_is_the_signal_not_an_internal_error(
        ending, code, fragment, converted_folder, tmp_path, monkeypatch, capsys):
    """pybind11 (dartpy) turns an exception raised while its module initialises into ImportError
    "initialization failed", caused by the exception: a Ctrl-C or SIGTERM at that moment."""
    import jawport.api as command  # the simulate command's API function
    from jawport.ground.errors import Terminated

    cause = Terminated(signal.SIGTERM) if ending is None else ending

    def loading(*args, **kwargs):
        raise ImportError("initialization failed") from cause

    monkeypatch.setattr(command, "simulate", loading)
    assert main(["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.01", "-o",
                 str(tmp_path / "out")]) == code
    assert fragment in one_line(capsys.readouterr().err) and list(tmp_path.iterdir()) == []


def test_a_signal_a_compiled_library_replaced_by_its_own_error_is_still_the_signal(
        converted_folder, tmp_path, monkeypatch, capsys):
    """Ctrl-C at 0.08 s of ``convert`` ended in numpy's ImportError advice (exit 1): numpy's C extension,
    stopped while it loaded, raised an ImportError of its own that keeps no trace of the Ctrl-C."""
    import jawport.api as command  # the simulate command's API function

    def loading(*args, **kwargs):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
        except KeyboardInterrupt:
            pass  # the library's C code drops it...
        raise ImportError("IMPORTANT: PLEASE READ THIS FOR ADVICE ON HOW TO SOLVE THIS ISSUE!")  # ...for its own

    monkeypatch.setattr(command, "simulate", loading)
    assert main(["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.01", "-o",
                 str(tmp_path / "out")]) == 130
    assert "interrupted (Ctrl-C)" in one_line(capsys.readouterr().err) and list(tmp_path.iterdir()) == []
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored after the command

@pytest.mark.parametrize("ending", (KeyboardInterrupt(), "SIGTERM"))
def test_a_signal_behind_a_report_figures_error_stops_the_report_instead_of_failing_the_figure(ending):
    """A figure's step that fails because a signal stopped a module loading must not become a failed
    figure (the report would go on and end in exit 6): the signal is raised again."""
    from jawport.ground.errors import Terminated
    from jawport.report.guard import guarded

    cause = Terminated(signal.SIGTERM) if ending == "SIGTERM" else ending

    def loading():
        raise ImportError("initialization failed") from cause

    with pytest.raises(type(cause)):
        guarded(loading)
    assert guarded(lambda: 1 / 0)["failed"] is True  # any other error is a failed figure still


def test_a_signal_behind_a_sweep_samples_error_stops_the_sweep_instead_of_failing_the_sample(monkeypatch):
    import jawport.sweep.sample as sample

    def loading(task):
        raise ImportError("initialization failed") from KeyboardInterrupt()

    monkeypatch.setattr(sample, "evaluate_sample", loading)
    with pytest.raises(KeyboardInterrupt):
        sample.evaluate_batch((dataclasses.make_dataclass("Task", ["digest"])("a"),))
    monkeypatch.setattr(sample, "evaluate_sample", lambda task: 1 / 0)
    assert sample.evaluate_batch((dataclasses.make_dataclass("Task", ["digest"])("a"),)) == [
        {"hash": "a", "error": "ZeroDivisionError: division by zero"}]


@pytest.mark.parametrize("signum, code, fragment", ((signal.SIGINT, 130, "interrupted (Ctrl-C)"),
                                                    (signal.SIGTERM, 143, "terminated (SIGTERM)")))
def test_a_signal_a_library_drops_still_ends_the_command_as_the_signal_means(signum, code, fragment, tmp_path,
                                                                             monkeypatch, capsys):
    """A sample whose library catches the signal and fails with an error of its own (no trace of the
    signal) is a failed sample to the sweep; the command still ends on the signal, not with exit 3."""
    import jawport.sweep.runner as runner

    def dropping(task, sessions):
        try:
            signal.raise_signal(signum)
        except (KeyboardInterrupt, Terminated):
            pass
        raise ImportError("the library's own advice, and no trace of the signal")

    monkeypatch.setattr(runner, "evaluate_sample", dropping)
    spec = tmp_path / "tiny.toml"
    spec.write_text(SWEEP_SPEC)
    assert main(["sweep", str(spec), "--workers", "0", "--no-plots", "--no-progress", "-o", str(tmp_path / "out")]) \
        == code
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1].startswith(f"jawport: {fragment}") and "Traceback" not in err


@pytest.mark.parametrize("signum, code, fragment", ((signal.SIGINT, 130, "interrupted (Ctrl-C)"),
                                                    (signal.SIGTERM, 143, "terminated (SIGTERM)")))
def test_a_signal_at_the_first_line_of_the_dart_kernels_callback_ends_the_run_in_one_line(
        signum, code, fragment, converted_folder, tmp_path, monkeypatch, capsys):
    """A handler that raises there would be dropped by ctypes (printed, the kernel handed an undefined
    status): the signal is held back until the callback's own error handling can take it."""
    import jawport.porting.engines.dart_kernel as kernel

    made, calls = kernel._dart_callback, []

    def signalled(*args):
        inner = made(*args)

        def entry() -> int:
            calls.append(1)
            if len(calls) == 7:
                signal.raise_signal(signum)
            return inner()
        return kernel._CALLBACK(entry)

    monkeypatch.setattr(kernel, "_dart_callback", signalled)
    assert main(["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.05", "-o",
                 str(tmp_path / "out")]) == code
    err = capsys.readouterr().err
    assert fragment in one_line(err) and "Exception ignored" not in err and list(tmp_path.iterdir()) == []


@pytest.fixture
def immutable(tmp_path):
    """An output folder whose manifest.json is immutable (chattr +i; cleared afterwards)."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "hannam2008.osim").write_text("old model")
    (out / "manifest.json").write_text("{}")
    subprocess.run(["chattr", "+i", str(out / "manifest.json")], check=True)
    yield out
    subprocess.run(["chattr", "-i", str(out / "manifest.json")], check=True)


def test_an_immutable_file_in_the_output_is_refused_before_any_work(immutable, capsys):
    began = time.perf_counter()
    assert main(["convert", "--force", "-o", str(immutable)]) == EXIT_OUTPUT
    line = one_line(capsys.readouterr().err)
    assert "manifest.json: is immutable or append-only" in line and time.perf_counter() - began < 2.0
    assert tree(immutable) == {"hannam2008.osim": b"old model", "manifest.json": b"{}"}
    assert sorted(p.name for p in immutable.parent.iterdir()) == ["out"]


@pytest.fixture
def small_file_system(tmp_path):
    """A 1 MB tmpfs (mounting works here as root; a machine where it does not fails the test)."""
    folder = tmp_path / "small"
    folder.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(folder)], check=True)
    yield folder
    subprocess.run(["umount", str(folder)], check=True)


def test_a_full_file_system_is_refused_before_the_work_or_leaves_nothing(small_file_system, monkeypatch, capsys):
    out = small_file_system / "out"
    began = time.perf_counter()
    assert main(["convert", "-o", str(out)]) == EXIT_OUTPUT
    assert "MB free; the output needs 64 MB" in one_line(capsys.readouterr().err)
    assert time.perf_counter() - began < 2.0
    monkeypatch.setenv("JAWPORT_MIN_FREE_MB", "0")  # let the work start: the disk fills during it
    assert main(["convert", "-o", str(out)]) == EXIT_OUTPUT
    assert "No space left on device" in one_line(capsys.readouterr().err)
    assert list(small_file_system.iterdir()) == []


@pytest.fixture
def silent_scheduler():
    """A TCP server that accepts connections and never answers (a dask scheduler that hangs)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    accepted = []

    def accept():
        while True:
            try:
                accepted.append(server.accept()[0])
            except OSError:
                return

    threading.Thread(target=accept, daemon=True).start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    server.close()
    for connection in accepted:
        connection.close()


def test_a_scheduler_that_never_answers_ends_the_sweep_at_its_worker_timeout(silent_scheduler, tmp_path, capsys):
    began = time.perf_counter()
    code = main(["sweep", "--example", "gape", "--scheduler", silent_scheduler, "--worker-timeout", "2", "-o",
                 str(tmp_path / "sweep")])
    seconds = time.perf_counter() - began
    line = one_line(capsys.readouterr().err)
    print(f"silent scheduler: exit {code} after {seconds:.1f} s (dask's import included): {line}")
    assert code == EXIT_CLUSTER and "no answer within 2 s" in line and seconds < 30.0
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    from jawport.sweep.runner import _answer_within

    began = time.perf_counter()
    with pytest.raises(TimeoutError):
        _answer_within(silent_scheduler, 2.0)
    assert 2.0 <= time.perf_counter() - began < 3.0  # the handshake alone: its timeout, not a hang


# ---------------------------------------------------------------- silent wrong results and hangs (slow)


@pytest.fixture(scope="module")
def stiff_osim(converted_folder, tmp_path_factory) -> Path:
    """The conversion's .osim with every max_isometric_force 1e9 N (no integrator step fits it)."""
    import re

    folder = tmp_path_factory.mktemp("stiff")
    for entry in converted_folder.iterdir():
        if entry.suffix != ".osim":
            (folder / entry.name).symlink_to(entry)
    osim = next(converted_folder.glob("*.osim"))
    text = re.sub(r"<max_isometric_force>[^<]*</max_isometric_force>",
                  "<max_isometric_force>1000000000</max_isometric_force>", osim.read_text())
    (folder / osim.name).write_text(text)
    return folder / osim.name


@pytest.mark.slow
def test_an_osim_too_stiff_to_integrate_ends_at_its_wall_time_budget(stiff_osim, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("JAWPORT_MAX_RUN_S", "3")
    began = time.perf_counter()
    code = main(["simulate", str(stiff_osim), "--engine", "opensim", "--duration", "1", "-o", str(tmp_path / "o")])
    seconds = time.perf_counter() - began
    line = one_line(capsys.readouterr().err)
    print(f"max_isometric_force 1e9: exit {code} after {seconds:.1f} s: {line}")
    assert code == EXIT_SOLVER and "over the limit of 3 s" in line and "$JAWPORT_MAX_RUN_S" in line
    assert seconds < 10.0 and not (tmp_path / "o").exists()


@pytest.mark.slow
@pytest.mark.parametrize("name", ("SIGINT", "SIGTERM"))
def test_a_signal_during_a_stiff_opensim_run_is_handled_within_a_second(name, stiff_osim, tmp_path):
    process = subprocess.Popen([*JAWPORT, "simulate", str(stiff_osim), "--engine", "opensim", "--duration", "1",
                                "-o", str(tmp_path / "o")], stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    time.sleep(4.0)  # the model loaded, the integration under way
    sent = time.perf_counter()
    process.send_signal(getattr(signal, name))
    _, stderr = process.communicate(timeout=60)
    latency = time.perf_counter() - sent
    print(f"{name} during the stiff OpenSim run: exit {process.returncode} {latency:.2f} s after the signal")
    assert process.returncode == ENDING_CODES[getattr(signal, name)] and latency < 1.5
    one_line(stderr)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_an_overwhelming_load_on_the_replica_ends_with_exit_3_and_its_time(converted_folder, tmp_path, capsys):
    import numpy as np

    from jawport.porting.formats.external_loads import ExternalLoad, ExternalLoads, write_external_loads

    load = ExternalLoad("bite", "jaw", "ground", "jaw", np.array([0.0, 1.0]), np.array([[0.0, -1e6, 0.0]] * 2),
                        np.array([[0.0479584, 0.0417642, 0.0]] * 2))
    xml, _ = write_external_loads(tmp_path / "big.xml", ExternalLoads("big", "big", (load,)), tmp_path / "big.mot")
    code = main(["simulate", str(converted_folder), "--engine", "replica", "--duration", "0.3", "--external-loads",
                 str(xml), "-o", str(tmp_path / "run")])
    line = one_line(capsys.readouterr().err)
    assert code == EXIT_SOLVER and "replica: the jaw's state went non-finite by t = 0.00" in line
    assert not (tmp_path / "run").exists()


@pytest.fixture(scope="module")
def built_fmu(converted_folder, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("fmu") / "jaw.fmu"
    assert main(["fmu", "build", str(converted_folder), "-o", str(path)]) == 0
    return path


def _damaged(fmu: Path, folder: Path, case: str) -> Path:
    """The FMU with an edited GUID, a library of random bytes, or cut short."""
    damaged = folder / f"{case.replace(' ', '_')}.fmu"
    if case == "truncated":
        damaged.write_bytes(fmu.read_bytes()[:20_000])
        return damaged
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(damaged, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if case == "edited guid" and item.filename == "modelDescription.xml":
                data = data.replace(b'guid="{', b'guid="{0')
                data = data.replace(b'instantiationToken="{', b'instantiationToken="{0')
            if case == "garbage library" and item.filename.endswith(".so"):
                data = random.Random(5).randbytes(4000)
            target.writestr(item, data)
    return damaged


@pytest.mark.slow
@pytest.mark.parametrize("case, fragment", (("edited guid", "the FMU cannot be run: Failed to instantiate model"),
                                            ("garbage library", "its library hannam2008.so does not load"),
                                            ("truncated", "not an FMU: File is not a zip file")))
def test_an_fmu_that_cannot_be_run_is_bad_input_naming_it(case, fragment, built_fmu, tmp_path, capsys):
    damaged = _damaged(built_fmu, tmp_path, case)
    code = main(["simulate", str(damaged), "--engine", "fmu", "--duration", "0.05", "-o", str(tmp_path / "run")])
    line = one_line(capsys.readouterr().err)
    assert code == 2 and line.startswith(f"jawport: error: {damaged}: ") and fragment in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == [damaged.name]


MEASURED_JAWDEMO_RMS_MM = {"current": (0.0274, 0.0200), "pre2014": (0.0261, 0.0168)}  # (2.5 ms, 1 ms)


@pytest.fixture(scope="module")
def jawdemo_stiffness(tmp_path_factory):
    """``convert --artisynth jawdemo --porting fit`` and ArtiSynth's stiffness load on its incisor, by
    each interpolation rule; the OpenSim port's incisor under each (2 s)."""
    from jawport.porting.formats.storage import read_storage_table

    folder = tmp_path_factory.mktemp("jawdemo")
    model = folder / "model"
    assert main(["convert", "--artisynth", "jawdemo", "--porting", "fit", "-o", str(model)]) == 0
    probe = Path(__file__).resolve().parents[1] / "models" / "artisynth_recordings" / "stiffness" / "incforce.txt"
    loads, opensim = {}, {}
    for rule in ("current", "pre2014"):
        assert main(["artisynth-probe", str(probe), "-o", str(folder / f"{rule}.mot"), "--interpolation", rule,
                     "--step", "0.005", "--force-on", "lowerincisor", "--model", str(model)]) == 0
        loads[rule] = folder / f"{rule}_external_loads.xml"
        assert main(["simulate", str(model), "--engine", "opensim", "--duration", "2", "--external-loads",
                     str(loads[rule]), "-o", str(folder / f"opensim_{rule}")]) == 0
        opensim[rule] = read_storage_table(folder / f"opensim_{rule}" / "markers.sto")
    return model, loads, opensim


@pytest.mark.slow
@pytest.mark.parametrize("rule", ("current", "pre2014"))
def test_the_jawdemo_dart_port_under_the_stiffness_load_follows_opensim_at_its_default_step_and_at_1_ms(
        rule, jawdemo_stiffness, tmp_path):
    """The issue's bar: within 0.2 mm RMS of the OpenSim port, or exit 3. Since a step in which the bite
    contact engages is made again in ten substeps, the default 2.5 ms step no longer diverges (it was exit 3:
    diverged at 0.305 s with the current rule, rattling from 0.34 s with the pre-2014 one)."""
    import numpy as np

    from jawport.porting.formats.storage import read_storage_table

    model, loads, opensim = jawdemo_stiffness
    arguments = ["simulate", str(model), "--engine", "dart", "--duration", "2", "--external-loads", str(loads[rule])]
    axes = [f"lowerincisor_{a}" for a in ("tx", "ty", "tz")]

    def rms_from_opensim(folder) -> float:
        run = read_storage_table(folder / "markers.sto")
        distance_mm = 1e3 * np.linalg.norm(np.column_stack([run.column(a) - opensim[rule].column(a) for a in axes]),
                                           axis=1)
        return float(np.sqrt(np.mean(distance_mm**2)))

    assert main([*arguments, "-o", str(tmp_path / "default")]) == 0
    assert main([*arguments, "--step", "0.001", "-o", str(tmp_path / "fine")]) == 0
    default, fine = rms_from_opensim(tmp_path / "default"), rms_from_opensim(tmp_path / "fine")
    print(f"jawdemo DART port under the stiffness load ({rule}): {default:.4f} mm RMS from the OpenSim port at "
          f"2.5 ms, {fine:.4f} mm at 1 ms")
    assert default <= 0.2 and fine <= 0.2
    assert (default, fine) == pytest.approx(MEASURED_JAWDEMO_RMS_MM[rule], abs=0.005)


# ---------------------------------------------------------------- kill at random points (slow)

# Seeded runs per command: 100 in `make test-slow` (about 13 min), 200 in `make faults`.
RUNS = int(os.environ.get("JAWPORT_FAULT_RUNS", "100"))
NEMESES = (signal.SIGKILL, signal.SIGTERM, signal.SIGINT)


@dataclasses.dataclass
class KillCase:
    """One command under the nemesis: its arguments (``{out}``, ``{model}``), its output's name, how to
    make the old output, and how to tell the new one."""

    arguments: tuple[str, ...]
    output: str
    make_old: Callable[[Path], None]
    is_new: Callable[[Path, dict], bool]


@dataclasses.dataclass
class Tally:
    runs: int = 0
    finished: int = 0
    ended: int = 0
    killed_before_handling: int = 0
    old: int = 0
    new: int = 0
    mixed: int = 0
    lost: int = 0
    leftovers: int = 0
    bad_exit: int = 0
    problems: list = dataclasses.field(default_factory=list)


def _state(output: Path, old: dict, is_new) -> str:
    if not output.exists():
        return "lost" if old else "old"
    now = tree(output) if output.is_dir() else {"": output.read_bytes()}
    if now == old:
        return "old"
    try:
        return "new" if is_new(output, now) else "mixed"
    except Exception:  # noqa: BLE001 - a part that does not parse: a mixed or partial output
        return "mixed"


def _run_once(case: KillCase, model: Path, nemesis: int, delay_s: float, place: Path, old: dict, tally: Tally):
    output, scratch = place / case.output, place.parent / "tmpdir"
    arguments = [a.format(out=output, model=model) for a in case.arguments]
    process = subprocess.Popen([*JAWPORT, *arguments], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                               cwd=place.parent, env={**os.environ, "TMPDIR": str(scratch)})
    time.sleep(delay_s)
    if process.poll() is None:
        process.send_signal(nemesis)
    _, stderr = process.communicate(timeout=600)
    tally.runs += 1
    code = process.returncode
    if code == 0:
        tally.finished += 1
    elif code == -nemesis or stderr.startswith(INTERPRETER_NOT_STARTED):
        tally.killed_before_handling += 1  # SIGKILL, or a signal before the interpreter reached jawport
    elif code == ENDING_CODES.get(nemesis) and _ends_in_one_line(stderr, nemesis):
        tally.ended += 1
    else:
        tally.bad_exit += 1
        tally.problems.append(f"{signal.Signals(nemesis).name} at {delay_s:.2f} s: exit {code}: {stderr[-300:]}")
    state = _state(output, old, case.is_new)
    setattr(tally, state, getattr(tally, state) + 1)
    if state in ("mixed", "lost") or (code == 0 and state != "new"):
        tally.problems.append(f"{signal.Signals(nemesis).name} at {delay_s:.2f} s: exit {code}, output {state}")
    allowed = {case.output} | ({work_folder(output).name} if code == -signal.SIGKILL else set())
    extra = {p.name for p in place.iterdir()} - allowed
    if extra or list(scratch.iterdir()):
        tally.leftovers += 1
        tally.problems.append(f"{signal.Signals(nemesis).name} at {delay_s:.2f} s: left {sorted(extra)} "
                              f"and {sorted(p.name for p in scratch.iterdir())} in TMPDIR")
        for entry in scratch.iterdir():
            shutil.rmtree(entry) if entry.is_dir() else entry.unlink()
    return state


ENDING_LINES = {signal.SIGTERM: "jawport: terminated (SIGTERM)", signal.SIGINT: "jawport: interrupted (Ctrl-C)"}


def _ends_in_one_line(stderr: str, nemesis: int) -> bool:
    """The signal's one line last (a command's own lines before it, e.g. the sweep's notes), no traceback."""
    lines = stderr.strip().splitlines()
    return bool(lines) and lines[-1].startswith(ENDING_LINES[nemesis]) and "Traceback" not in stderr and \
        sum(line.startswith("jawport: ") for line in lines) == 1


def _restore(case: KillCase, place: Path, master: Path) -> None:
    """The old output in place, and no work folder an earlier SIGKILLed run left (allowed to that
    run alone; that the next claim removes it is tested above)."""
    shutil.rmtree(place / work_folder(place / case.output).name, ignore_errors=True)
    output = place / case.output
    if output.is_dir():
        shutil.rmtree(output)
    elif output.exists():
        output.unlink()
    if master.is_dir():
        shutil.copytree(master, output, symlinks=True)
    elif master.exists():
        shutil.copyfile(master, output)


def _convert(*options: str):
    def make(out: Path) -> None:
        assert main(["convert", *options, "-o", str(out)]) == 0
    return make


def _same_as(reference: dict):
    """The first whole run's entries, each with its bytes; a storage file (.sto) with its header and
    its numbers to round-off (a run under a signal that went on from a half-made state would
    differ by far more, and an old file has other rows)."""
    def same(output: Path, now: dict) -> bool:
        return set(now) == set(reference) and all(
            now[name] == reference[name] or (name.endswith(".sto") and _same_storage(now[name], reference[name]))
            for name in reference)
    return same


def _same_storage(found: bytes | None, expected: bytes | None) -> bool:
    head, _, rows = (found or b"").partition(b"endheader")
    expected_head, _, expected_rows = (expected or b"").partition(b"endheader")
    if head != expected_head or rows.split(b"\n", 2)[:2] != expected_rows.split(b"\n", 2)[:2]:
        return False  # other header, or other column labels
    values, expected_values = (np.loadtxt(io.BytesIO(r), skiprows=2, ndmin=2) for r in (rows, expected_rows))
    return values.shape == expected_values.shape and np.allclose(values, expected_values, rtol=1e-9, atol=1e-12)


def _a_whole_fmu(output: Path, now: dict) -> bool:
    with zipfile.ZipFile(output) as archive:
        return archive.testzip() is None and "modelDescription.xml" in archive.namelist()


OLD_REPORT = {"index.html": b"<html>an older report</html>\n", "report.json": b'{"an": "older report"}\n'}


def _a_whole_report(output: Path, now: dict) -> bool:
    """Both files new (an old one beside a new one is a mix), whole."""
    json.loads(now["report.json"])
    return (set(now) == set(OLD_REPORT) and all(now[name] != OLD_REPORT[name] for name in OLD_REPORT)
            and now["index.html"].rstrip().endswith(b"</html>"))


def _a_whole_sweep(output: Path, now: dict) -> bool:
    """A sweep folder is resumable: whatever it holds must be whole (every JSON and table readable)."""
    import pandas

    for name, data in now.items():
        if name.endswith(".json"):
            json.loads(data)
        if name.endswith(".parquet"):
            pandas.read_parquet(output / name)
    return True


SWEEP_SPEC = """engine = "dart"
outputs = ["gape_mm"]
[scenario]
name = "passive-opening"
duration_s = 0.05
[design]
method = "montecarlo"
samples = 3
seed = 7
[parameters.jaw_damping_scale]
distribution = "lognormal"
median = 1.0
sigma = 0.2
"""


def _kill_case(command: str, converted: Path, folder: Path) -> tuple[KillCase, Path]:
    """The case of ``command`` and the folder that holds its new output, made once."""
    if command == "convert":
        return KillCase(("convert", "--force", "-o", "{out}"), "out", _convert("--porting", "fit"), None), converted
    if command == "simulate":
        return KillCase(("simulate", "{model}", "--engine", "dart", "--duration", "0.05", "--force", "-o", "{out}"),
                        "out", _simulation(converted, "0.02"), None), converted
    if command == "fmu build":
        return KillCase(("fmu", "build", "{model}", "--force", "-o", "{out}"), "jaw.fmu",
                        lambda out: _build(converted, out), _a_whole_fmu), converted
    if command == "report":
        return KillCase(("report", "--quick", "--only", "summary", "--no-progress", "--force", "-o", "{out}"), "out",
                        lambda out: _report(out), _a_whole_report), converted
    spec = folder / "tiny.toml"
    spec.write_text(SWEEP_SPEC)
    return KillCase(("sweep", str(spec), "--workers", "0", "--no-plots", "--no-progress", "-o", "{out}"), "out",
                    lambda out: None, _a_whole_sweep), converted


def _simulation(model: Path, duration: str):
    def make(out: Path) -> None:
        assert main(["simulate", str(model), "--engine", "dart", "--duration", duration, "-o", str(out)]) == 0
    return make


def _build(model: Path, out: Path) -> None:
    assert main(["fmu", "build", str(model), "-o", str(out)]) == 0


def _report(out: Path) -> None:
    out.mkdir()
    for name, data in OLD_REPORT.items():
        (out / name).write_bytes(data)


@pytest.mark.slow
@pytest.mark.parametrize("command", ("convert", "simulate", "fmu build", "report", "sweep"))
def test_a_command_killed_at_random_points_leaves_its_old_output_or_its_new_one_whole_and_nothing_else(
        command, converted_folder, tmp_path):
    case, model = _kill_case(command, converted_folder, tmp_path)
    place = tmp_path / "place"
    place.mkdir()
    (tmp_path / "tmpdir").mkdir()
    master = tmp_path / "master" / case.output
    master.parent.mkdir()
    case.make_old(master)
    old = (tree(master) if master.is_dir() else {"": master.read_bytes()}) if master.exists() else {}
    # the new output, whole, and how long the command takes
    _restore(case, place, master)
    began = time.perf_counter()
    finished = subprocess.run([*JAWPORT, *[a.format(out=place / case.output, model=model) for a in case.arguments]],
                              capture_output=True, text=True, cwd=tmp_path)
    full_s = time.perf_counter() - began
    assert finished.returncode == 0, finished.stderr
    output = place / case.output
    if case.is_new is None:
        case = dataclasses.replace(case, is_new=_same_as(tree(output)))
    assert case.is_new(output, tree(output) if output.is_dir() else {"": output.read_bytes()})
    rng = random.Random(f"{command} 2026")
    tally = Tally()
    for _ in range(RUNS):
        _restore(case, place, master)
        _run_once(case, model, rng.choice(NEMESES), rng.uniform(0.0, 1.05 * full_s), place, old, tally)
    work = place / work_folder(place / case.output).name
    assert main([a.format(out=place / case.output, model=model) for a in case.arguments]) == 0  # a whole run
    print(f"{command}: {tally.runs} runs over 0-{1.05 * full_s:.1f} s: {tally.finished} finished, {tally.ended} "
          f"ended in one line, {tally.killed_before_handling} killed (SIGKILL or before jawport's handlers); "
          f"outputs {tally.old} old, {tally.new} new, {tally.mixed} mixed, {tally.lost} lost; {tally.leftovers} "
          f"with leftovers; {tally.bad_exit} bad exits")
    assert not tally.problems, tally.problems[:10]
    assert tally.mixed == tally.lost == tally.leftovers == tally.bad_exit == 0 and tally.runs == RUNS
    assert not work.exists() and sorted(p.name for p in place.iterdir()) == [case.output]


# ---------------------------------------------------------------- writers and a reader at once (slow)

READS = 100_000
READ_FOR_BOTH_S = 1200.0  # the reader reads READS times, and on until it has seen both versions (this long at most)
READER = r'''
import hashlib, json, os, sys, time
out, references, reads = sys.argv[1], json.loads(open(sys.argv[2]).read()), int(sys.argv[3])
deadline = time.monotonic() + float(sys.argv[4])
names = sorted(references["a"])
counts = {"a": 0, "b": 0, "mixed": 0, "vanished": 0}
while sum(counts.values()) < reads or (not (counts["a"] and counts["b"]) and time.monotonic() < deadline):
    try:
        folder = os.open(out, os.O_RDONLY | os.O_DIRECTORY)
    except FileNotFoundError:
        counts["vanished"] += 1
        continue
    try:
        digests = {}
        for name in names:
            handle = os.open(name, os.O_RDONLY, dir_fd=folder)
            with os.fdopen(handle, "rb") as stream:
                digests[name] = hashlib.sha256(stream.read()).hexdigest()
    except FileNotFoundError:
        counts["vanished"] += 1
        continue
    finally:
        os.close(folder)
    found = [key for key in ("a", "b") if digests == references[key]]
    counts[found[0] if found else "mixed"] += 1
print(json.dumps(counts))
'''
READ_FILES = ("hannam2008.osim", "hannam2008.skel", "hannam2008.xml", "manifest.json", "muscle_properties.csv")


def _digests(folder: Path) -> dict[str, str]:
    import hashlib

    return {name: hashlib.sha256((folder / name).read_bytes()).hexdigest() for name in READ_FILES}


@pytest.mark.slow
def test_concurrent_converts_and_a_reader_see_one_conversion_whole(converted_folder, tmp_path):
    fit = tmp_path / "fit"
    assert main(["convert", "--porting", "fit", "-o", str(fit)]) == 0
    references = tmp_path / "references.json"
    references.write_text(json.dumps({"a": _digests(converted_folder), "b": _digests(fit)}))
    out = tmp_path / "place" / "out"
    shutil.copytree(converted_folder, out)
    reader = subprocess.Popen([sys.executable, "-c", READER, str(out), str(references), str(READS),
                               str(READ_FOR_BOTH_S)],
                              stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    codes, lines = [], []

    def write(options: tuple[str, ...]) -> None:
        while reader.poll() is None:
            done = subprocess.run([*JAWPORT, "convert", *options, "--force", "-o", str(out)], capture_output=True,
                                  text=True, cwd=tmp_path)
            codes.append(done.returncode)
            if done.returncode:
                lines.append(one_line(done.stderr))

    writers = [threading.Thread(target=write, args=(options,)) for options in ((), ("--porting", "fit"))]
    for writer in writers:
        writer.start()
    counts = json.loads(reader.communicate(timeout=1800)[0])
    for writer in writers:
        writer.join()
    print(f"{sum(counts.values())} reads: {counts}; converts: {codes.count(0)} written, {codes.count(4)} refused "
          "(another command was writing)")
    assert counts["mixed"] == 0 and sum(counts.values()) >= READS and counts["a"] and counts["b"]
    assert set(codes) <= {0, EXIT_OUTPUT} and codes.count(0) >= 2
    assert all("another jawport command is writing this output now" in line for line in lines)
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]


@pytest.mark.slow
def test_two_fmu_builds_of_one_output_at_once_are_one_build_and_one_refusal(converted_folder, tmp_path):
    out = tmp_path / "jaw.fmu"
    builds = [subprocess.Popen([*JAWPORT, "fmu", "build", str(converted_folder), "-o", str(out)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
              for _ in range(2)]
    results = sorted((b.wait(timeout=600), b.stderr.read()) for b in builds)
    assert [code for code, _ in results] == [0, EXIT_OUTPUT], results
    assert "another jawport command is writing this output now" in one_line(results[1][1])
    with zipfile.ZipFile(out) as archive:
        assert archive.testzip() is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["jaw.fmu"]


@pytest.mark.slow
def test_a_sweep_records_samples_that_leave_the_models_range_as_failed_with_the_reason(tmp_path):
    """gape.toml with maximal forces 50-1000 times the model's on the FMU: such samples once stored a
    gape of 1.7e61 mm as a result; the FMU now refuses their parameters."""
    import pandas

    gape = Path(__file__).resolve().parents[1] / "jawport" / "sweep" / "examples" / "gape.toml"
    spec = tmp_path / "strong.toml"
    spec.write_text(gape.read_text().replace("samples = 100", "samples = 2").replace("range = [0.7, 1.3]",
                                                                                     "range = [50.0, 1000.0]"))
    out = tmp_path / "sweep"
    code = main(["sweep", str(spec), "--workers", "0", "--no-plots", "--no-progress", "-o", str(out)])
    failures = [json.loads(p.read_text())["error"] for p in (out / "failures").glob("*.json")]
    table = pandas.read_parquet(out / "results.parquet")
    gapes = table[[c for c in table.columns if c.endswith("gape_mm")]].to_numpy(dtype=float)
    print(f"exit {code}; {len(failures)} of {len(table)} samples failed; largest stored gape "
          f"{abs(gapes[~pandas.isna(gapes)]).max() if (~pandas.isna(gapes)).any() else float('nan'):.3g} mm")
    assert code == EXIT_SOLVER and len(failures) >= 10
    # the FMU declares each muscle's max_isometric_force at most 1e4 N and refuses a sample above it when it
    # is set (once, such samples ran and left the model's range)
    assert all("max_isometric_force" in reason and "is outside its range" in reason for reason in failures)
    assert not (abs(gapes[~pandas.isna(gapes)]) > 100.0).any()  # no implausible gape stored as a result
