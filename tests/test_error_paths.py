"""Every error path of the command line: one line on stderr, the documented exit code, no traceback,
no partial output; outputs are checked before the work starts.

The table :data:`CASES` holds one row per case: the arguments (``{out}`` is a fresh output path,
``{file}`` an existing file, ``{folder}`` an existing folder, ``{locked}`` a folder nobody may
write into, ``{model}`` a conversion folder, ``{bad}`` a model folder with one broken file), the
exit code of :data:`jawport.ground.errors.EXIT_CODES` and a fragment of the message. Cases that need
something to go wrong inside a command (Ctrl-C, a bug, a missing engine, a failing report section)
replace one function of the command for the test.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
import time
import weakref
from pathlib import Path

import pytest

from jawport.cli import main
from jawport.ground.errors import (
    EXIT_CLUSTER,
    EXIT_CODES,
    EXIT_HUNG_UP,
    EXIT_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_MISSING_EXTRA,
    EXIT_OUTPUT,
    EXIT_REPORT_INCOMPLETE,
    EXIT_SOLVER,
    EXIT_TERMINATED,
    SolverError,
)
from jawport.models.shipped import hannam2008_folder

ARM26 = hannam2008_folder().parent / "arm26"
FIXTURES = Path(__file__).parent / "fixtures"
SIMULATE = ["simulate", "{model}", "--engine", "dart", "--duration", "0.01"]
CASES = {
    # an existing file where the output goes
    "simulate -o an existing file": ([*SIMULATE, "-o", "{file}"], EXIT_OUTPUT, "exists and is not a folder"),
    "inverse -o an existing file": (["inverse", "toy", "-o", "{file}"], EXIT_OUTPUT, "exists and is not a folder"),
    "report -o an existing file": (["report", "--quick", "-o", "{file}"], EXIT_OUTPUT, "exists and is not a folder"),
    "convert -o an existing file": (["convert", "-o", "{file}"], EXIT_OUTPUT, "exists and is not a folder"),
    "fmu build -o an existing file": (["fmu", "build", "{model}", "-o", "{file}"], EXIT_OUTPUT,
                                      "exists; pass --force"),
    "fmu build -o a folder": (["fmu", "build", "{model}", "-o", "{folder}"], EXIT_OUTPUT, "is a folder"),
    "simulate -o below a file": ([*SIMULATE, "-o", "{file}/out"], EXIT_OUTPUT, "is a file"),
    # an output folder nobody may write into
    "convert into an unwritable folder": (["convert", "-o", "{locked}/out"], EXIT_OUTPUT, "cannot write"),
    "simulate into an unwritable folder": ([*SIMULATE, "-o", "{locked}/out"], EXIT_OUTPUT, "cannot write"),
    "inverse into an unwritable folder": (["inverse", "toy", "-o", "{locked}/out"], EXIT_OUTPUT, "cannot write"),
    "report into an unwritable folder": (["report", "--quick", "-o", "{locked}/out"], EXIT_OUTPUT, "cannot write"),
    "fmu build into an unwritable folder": (["fmu", "build", "{model}", "-o", "{locked}/jaw.fmu"], EXIT_OUTPUT,
                                            "cannot write"),
    # values refused before any work
    "simulate --duration inf": (["simulate", "{model}", "--engine", "dart", "--duration", "inf", "-o", "{out}"],
                                EXIT_INPUT, "expected a finite number"),
    "simulate --duration nan": (["simulate", "{model}", "--engine", "opensim", "--duration", "nan", "-o", "{out}"],
                                EXIT_INPUT, "expected a finite number"),
    "simulate --duration -1": (["simulate", "{model}", "--engine", "dart", "--duration", "-1", "-o", "{out}"],
                               EXIT_INPUT, "expected a positive number"),
    "simulate --report-step 0": ([*SIMULATE, "--report-step", "0", "-o", "{out}"], EXIT_INPUT,
                                 "expected a positive number"),
    "simulate an unknown muscle": ([*SIMULATE, "--excite", "nosuch=1", "-o", "{out}"], EXIT_INPUT,
                                   "no muscle named nosuch"),
    "simulate a missing model": (["simulate", "{out}-absent", "--engine", "dart", "--duration", "1", "-o", "{out}"],
                                 EXIT_INPUT, "no such model file"),
    "fmu build --internal-step inf": (["fmu", "build", "{model}", "--internal-step", "inf", "-o", "{out}.fmu"],
                                      EXIT_INPUT, "--internal-step must be positive"),
    "inverse --step 0": (["inverse", "toy", "--step", "0", "-o", "{out}"], EXIT_INPUT, "expected a positive number"),
    "inverse --weight inf": (["inverse", "toy", "--weight", "inf", "-o", "{out}"], EXIT_INPUT,
                             "--weight must be a non-negative number"),
    "report --converted a missing folder": (["report", "--converted", "{out}-absent", "-o", "{out}"], EXIT_INPUT,
                                            "no such folder"),
    "an unknown command": (["nosuch"], EXIT_INPUT, "invalid choice"),
    "fmu without an action": (["fmu"], EXIT_INPUT, "required: ACTION"),
    "simulate without --engine": (["simulate", "{model}", "--duration", "1", "-o", "{out}"], EXIT_INPUT,
                                  "required: --engine"),
    "inverse with neither a study nor --model": (["inverse", "-o", "{out}"], EXIT_INPUT, "expected a study"),
    "inverse --model a missing file": (["inverse", "--model", "{out}-absent.osim", "--track", "{motion}", "-o",
                                        "{out}"], EXIT_INPUT, "file not found (expected an OpenSim .osim model)"),
    "inverse --track a motion with a nan": (["inverse", "--model", "{arm26}", "--track", "{badmotion}", "-o", "{out}"],
                                            EXIT_INPUT, "bad.mot:5: column 'r_shoulder_elev': expected a finite"),
    "inverse --reaction-force on no constraint": (["inverse", "--model", "{arm26}", "--track", "{motion}",
                                                   "--reaction-force", "nosuch=3", "-o", "{out}"], EXIT_INPUT,
                                                  "has no constraint named 'nosuch'"),
    "inverse --model -o an existing file": (["inverse", "--model", "{arm26}", "--track", "{motion}", "-o", "{file}"],
                                            EXIT_OUTPUT, "exists and is not a folder"),
    "artisynth-probe -o an existing file": (["artisynth-probe", "{probes}/linear_explicit.txt", "-o", "{file}"],
                                            EXIT_OUTPUT, "exists; pass --force"),
    "artisynth-probe into an unwritable folder": (["artisynth-probe", "{probes}/linear_explicit.txt", "-o",
                                                   "{locked}/probe.mot"], EXIT_OUTPUT, "cannot write"),
    "artisynth-probe -o a .txt": (["artisynth-probe", "{probes}/linear_explicit.txt", "-o", "{out}.txt"], EXIT_INPUT,
                                  "the output must be a .mot or .sto file"),
    "artisynth-probe of a probe with a bad header": (["artisynth-probe", "{probes}/bad_header.txt", "-o",
                                                      "{out}.mot"], EXIT_INPUT,
                                                     "bad_header.txt:1: expected the header"),
    "simulate --external-loads not well formed": (["simulate", "{model}", "--engine", "opensim", "--duration", "0.01",
                                                   "--external-loads", "{loads}/not_well_formed.xml", "-o", "{out}"],
                                                  EXIT_INPUT,
                                                  "not_well_formed.xml:8: not well-formed XML"),
    "simulate --engine fmu without an FMU": (["simulate", "{model}", "--engine", "fmu", "--duration", "0.01", "-o",
                                              "{out}"], EXIT_INPUT, "expected one .fmu file in the folder"),
    "simulate --stepping off the replica": ([*SIMULATE, "--stepping", "converged", "-o", "{out}"], EXIT_INPUT,
                                            "--stepping applies to --engine replica only"),
    "convert --artisynth unknown": (["convert", "--artisynth", "jawlarynx", "-o", "{out}"], EXIT_INPUT,
                                    "invalid choice: 'jawlarynx'"),
    "sweep -o an existing file": (["sweep", "--example", "gape", "-o", "{file}"], EXIT_OUTPUT,
                                  "exists and is not a folder"),
    "sweep into an unwritable folder": (["sweep", "--example", "gape", "-o", "{locked}/out"], EXIT_OUTPUT,
                                        "cannot write"),
    "sweep a spec with an unknown parameter": (["sweep", "{sweeps}/unknown_parameter.toml", "-o", "{out}"],
                                               EXIT_INPUT, "unknown_parameter.toml:9: unknown parameter"),
    "sweep on a scheduler nobody listens at": (["sweep", "--example", "gape", "--scheduler", "tcp://127.0.0.1:1",
                                                "-o", "{out}"], EXIT_CLUSTER, "cannot reach the dask scheduler"),
    "fmu crosscheck into an unwritable folder": (["fmu", "crosscheck", "{locked}/out"], EXIT_OUTPUT, "cannot write"),
    "fmu ssp into an unwritable folder": (["fmu", "ssp", "{locked}/jaw.ssp"], EXIT_OUTPUT, "cannot write"),
    "fmu ssp onto an existing folder": (["fmu", "ssp", "{folder}"], EXIT_OUTPUT, "is a folder"),
    "fmu build --platform unknown": (["fmu", "build", "{model}", "--platform", "beos", "-o", "{out}.fmu"], EXIT_INPUT,
                                     "unknown FMU platform beos"),
    # broken inputs, refused with their file and line
    "convert without jawFixedMarkers.landmarkAscii": (["convert", "{bad}", "-o", "{out}"], EXIT_INPUT,
                                                      "jawFixedMarkers.landmarkAscii: file not found"),
    "convert with an OBJ of vertices and no faces": (["convert", "{bad}", "-o", "{out}"], EXIT_INPUT,
                                                     "jaw_smooth.obj:3: expected vertices"),
    "convert with bytes that are not UTF-8": (["convert", "{bad}", "-o", "{out}"], EXIT_INPUT,
                                              "muscleInfo.txt:2: byte 0xff at column 4 is not UTF-8"),
    "convert with a listed muscle's landmark file missing": (["convert", "{bad}", "-o", "{out}"], EXIT_INPUT,
                                                             "muscleList.txt:1: muscle 'at' has no landmark file"),
}
BROKEN = {  # case -> (file of the embedded model, its broken content; None removes it)
    "convert without jawFixedMarkers.landmarkAscii": ("jawFixedMarkers.landmarkAscii", None),
    "convert with an OBJ of vertices and no faces": ("jaw_smooth.obj", b"# only vertices\nv 0 0 0\nv 1 0 0\n"),
    "convert with bytes that are not UTF-8": ("muscleInfo.txt", b"at cranium jaw paired \"Anterior Temporal\"\n"
                                                                b"mt \xff\xfe cranium jaw paired \"Middle\"\n"),
    "convert with a listed muscle's landmark file missing": ("lat.landmarkAscii", None),
}


def snapshot(folder: Path) -> dict:
    """Every entry below ``folder`` with its bytes (files) or None (folders and links)."""
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() and not p.is_symlink() else None)
            for p in sorted(folder.rglob("*"))}


@pytest.fixture
def locked(tmp_path) -> Path:
    """A folder that cannot be written into (as root, where permissions do not stop writes: /sys/kernel)."""
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        (folder / "probe").write_text("")
    except OSError:
        yield folder
        folder.chmod(0o755)
        return
    (folder / "probe").unlink()
    folder.chmod(0o755)
    if not Path("/sys/kernel").is_dir() or os.access("/sys/kernel", os.W_OK) and _writable("/sys/kernel"):
        pytest.skip("no folder that refuses writes to this user")
    yield Path("/sys/kernel")


def _writable(folder: str) -> bool:
    try:
        Path(folder, ".jawport-probe").write_text("")
    except OSError:
        return False
    Path(folder, ".jawport-probe").unlink()
    return True


def broken_model(tmp_path: Path, case: str) -> Path:
    folder = tmp_path / "model"
    folder.mkdir()
    for entry in hannam2008_folder().iterdir():
        (folder / entry.name).symlink_to(entry)
    name, content = BROKEN.get(case, (None, None))
    if name:
        (folder / name).unlink()
        if content is not None:
            (folder / name).write_bytes(content)
    return folder


def assert_one_line(stderr: str, fragment: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr
    assert fragment in lines[0], lines[0]
    return lines[0]


def run_main(arguments: list[str]) -> int:
    try:
        return main(arguments)
    except SystemExit as stop:  # usage errors leave argparse through SystemExit, as from the console script
        return stop.code


@pytest.mark.parametrize("case", sorted(CASES))
def test_error_path_is_one_line_with_its_exit_code_and_leaves_nothing(case, tmp_path, converted_folder, locked,
                                                                      capsys):
    arguments, code, fragment = CASES[case]
    work = tmp_path / "work"
    work.mkdir()
    (work / "existing.txt").write_text("keep me\n")
    (work / "existing-folder").mkdir()
    bad_motion = tmp_path / "bad.mot"
    bad_motion.write_text("arm\nendheader\ntime\tr_shoulder_elev\tr_elbow_flex\n0 1 2\n0.1 nan 2\n")
    values = {"out": str(work / "out"), "file": str(work / "existing.txt"), "folder": str(work / "existing-folder"),
              "locked": str(locked), "model": str(converted_folder), "bad": str(broken_model(tmp_path, case)),
              "arm26": str(ARM26 / "arm26.osim"), "motion": str(ARM26 / "arm26_InverseKinematics.mot"),
              "badmotion": str(bad_motion), "probes": str(FIXTURES / "probes"),
              "loads": str(FIXTURES / "external_loads"), "sweeps": str(FIXTURES / "sweeps")}
    before = snapshot(work)
    assert run_main([a.format(**values) for a in arguments]) == code
    assert_one_line(capsys.readouterr().err, fragment)
    assert snapshot(work) == before
    assert code in EXIT_CODES


# ---------------------------------------------------------------- failures inside a command


def _fail_with(error: BaseException):
    def fail(*args, **kwargs):
        raise error
    return fail


INSIDE = {  # case -> (function replaced, what it raises, exit code, fragment)
    "Ctrl-C during the simulation": ("simulate", KeyboardInterrupt(), EXIT_INTERRUPTED, "interrupted (Ctrl-C)"),
    "a bug during the simulation": ("simulate", ValueError("boom"), EXIT_INTERNAL,
                                    "internal error: ValueError: boom"),
    "OpenSim missing": ("simulate", ModuleNotFoundError("No module named 'opensim'", name="opensim"),
                        EXIT_MISSING_EXTRA, "pip install 'jawport[opensim]'"),
    "DART installed without its system library": (
        "simulate", ImportError("libtbb.so.12: cannot open shared object file", name="dartpy"), EXIT_MISSING_EXTRA,
        "apt-get install libtbb12"),
    "the simulation diverges": ("simulate", SolverError("DART port integration diverged (step 0.001 s)"),
                                EXIT_SOLVER, "integration diverged"),
    "a full disk while writing": ("write_run", OSError(errno.ENOSPC, "No space left on device", "markers.sto"),
                                  EXIT_OUTPUT, "markers.sto: No space left on device"),
}


@pytest.mark.parametrize("case", sorted(INSIDE))
def test_failure_inside_simulate_is_one_line_and_leaves_nothing(case, tmp_path, converted_folder, monkeypatch,
                                                                 capsys):
    import jawport.api as api
    import jawport.commands.simulate as command

    name, error, code, fragment = INSIDE[case]
    original = command.write_run

    def write_part_then_fail(folder, run):
        original(folder, run)  # the staged files exist when the error comes
        raise error

    if name == "write_run":
        monkeypatch.setattr(command, name, write_part_then_fail)
    else:
        monkeypatch.setattr(api, name, _fail_with(error))  # the API function the command calls
    out = tmp_path / "out"
    assert main(["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.01", "-o", str(out)]) == code
    assert_one_line(capsys.readouterr().err, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_ctrl_c_while_the_staged_outputs_are_written_leaves_no_output(tmp_path, converted_folder, monkeypatch, capsys):
    import jawport.commands.simulate as command

    original = command.write_run

    def interrupted(folder, run):
        original(folder, run)
        raise KeyboardInterrupt

    monkeypatch.setattr(command, "write_run", interrupted)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "markers.sto").write_text("an earlier run\n")
    assert main(["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.01", "--force", "-o",
                 str(tmp_path / "out")]) == EXIT_INTERRUPTED
    assert_one_line(capsys.readouterr().err, "interrupted")
    assert snapshot(tmp_path) == {"out": None, "out/markers.sto": b"an earlier run\n"}


def _ended_inside_a_weakref_callback(signum):
    """A run whose signal's handler raises inside a weakref callback (the import machinery's module
    locks have them), where Python prints the exception and drops it; then a wait the signal sent
    again must end."""

    def run(*_args, **_kwargs):
        held = type("Held", (), {})()
        reference = weakref.ref(held, lambda _gone: signal.raise_signal(signum))
        del held
        time.sleep(10)
        raise AssertionError(f"the dropped signal was not sent again ({reference})")

    return run


@pytest.mark.parametrize("signum, code, fragment", [(signal.SIGINT, EXIT_INTERRUPTED, "interrupted (Ctrl-C)"),
                                                    (signal.SIGTERM, EXIT_TERMINATED, "terminated (SIGTERM)")])
def test_a_signal_python_drops_inside_a_callback_is_sent_again_and_ends_the_command_in_one_line(
        signum, code, fragment, tmp_path, converted_folder, monkeypatch, capsys):
    import jawport.api as api

    monkeypatch.setattr(api, "simulate", _ended_inside_a_weakref_callback(signum))
    started = time.monotonic()
    assert main(["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.01", "-o",
                 str(tmp_path / "out")]) == code
    assert time.monotonic() - started < 3.0
    assert_one_line(capsys.readouterr().err, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_fmu_build_without_fmpy_names_the_extra(tmp_path, converted_folder, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "fmpy", None)
    assert main(["fmu", "build", str(converted_folder), "-o", str(tmp_path / "jaw.fmu")]) == EXIT_MISSING_EXTRA
    assert_one_line(capsys.readouterr().err, "pip install 'jawport[fmu]'")
    assert list(tmp_path.iterdir()) == []


def test_fmu_build_with_force_passes_the_output_check(tmp_path):
    from jawport.cli import build_parser, check_declared_output

    (tmp_path / "jaw.fmu").write_bytes(b"old")
    args = build_parser().parse_args(["fmu", "build", "--force", "-o", str(tmp_path / "jaw.fmu")])
    check_declared_output(args)
    assert args.force and args.output_kind == "file"


def test_report_with_a_failing_section_is_written_and_exits_6(tmp_path, monkeypatch, capsys):
    import jawport.report.summary as summary

    monkeypatch.setattr(summary, "compute", _fail_with(RuntimeError("the summary broke")))
    out = tmp_path / "report"
    code = main(["report", "--quick", "--only", "summary", "--no-progress", "-o", str(out)])
    captured = capsys.readouterr()
    assert code == EXIT_REPORT_INCOMPLETE
    line = assert_one_line(captured.err, "1 figure(s) failed: summary")
    assert str(out / "index.html") in line
    assert (out / "index.html").is_file() and "the summary broke" in (out / "index.html").read_text()


def test_every_documented_exit_code_has_a_case():
    used = {code for _, code, _ in CASES.values()} | {code for *_, code, _ in INSIDE.values()}
    used |= {EXIT_REPORT_INCOMPLETE} | {code for _, code, _ in SIGNALS.values()}
    assert set(EXIT_CODES) - {0} <= used


# ---------------------------------------------------------------- through the installed command


SCRIPT = Path(sys.executable).parent / "jawport"
JAWPORT = [str(SCRIPT)] if SCRIPT.is_file() else [sys.executable, "-m", "jawport"]


# Signal -> (its name, the exit code, the line's opening) of a command it ends.
SIGNALS = {"SIGINT": ("SIGINT", EXIT_INTERRUPTED, "jawport: interrupted (Ctrl-C)"),
           "SIGTERM": ("SIGTERM", EXIT_TERMINATED, "jawport: terminated (SIGTERM)"),
           "SIGHUP": ("SIGHUP", EXIT_HUNG_UP, "jawport: hung up (SIGHUP)")}


@pytest.mark.parametrize("name", ("SIGTERM", "SIGHUP"))
def test_a_signal_through_the_installed_command_is_one_line_and_its_exit_code(name, tmp_path):
    _, code, line = SIGNALS[name]
    out = tmp_path / "report"
    process = subprocess.Popen([*JAWPORT, "report", "--quick", "--only", "summary", "-o", str(out)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    first = process.stderr.readline()
    assert first.startswith("[1/1]"), first
    time.sleep(0.5)
    process.send_signal(getattr(signal, name))
    _, rest = process.communicate(timeout=120)
    assert process.returncode == code, rest
    assert_one_line(rest, line)
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_ctrl_c_through_the_installed_command_is_one_line_and_exit_130(tmp_path):
    out = tmp_path / "report"
    process = subprocess.Popen([*JAWPORT, "report", "--quick", "--only", "summary", "-o", str(out)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    first = process.stderr.readline()  # the first step is announced: the work has started
    assert first.startswith("[1/1]"), first
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, rest = process.communicate(timeout=120)
    assert process.returncode == EXIT_INTERRUPTED, rest
    assert_one_line(rest, "jawport: interrupted (Ctrl-C)")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


BLOCKED_IMPORT = ("import sys; sys.modules[{module!r}] = None; from jawport.cli import main; "
                  "sys.exit(main(sys.argv[1:]))")


def test_a_base_install_without_dart_names_the_extra_in_convert(tmp_path):
    """A base install (no extras) converting: the passive opening needs DART (the other engines: INSIDE above)."""
    result = subprocess.run([sys.executable, "-c", BLOCKED_IMPORT.format(module="dartpy"), "convert", "-o",
                             str(tmp_path / "out")], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert result.returncode == EXIT_MISSING_EXTRA, result.stderr
    assert_one_line(result.stderr, "DART is not installed (module 'dartpy'), needed for jawport convert: "
                                   "pip install 'jawport[dart]'")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_simulate_on_opensim_is_quiet_and_writes_nothing_outside_its_output(tmp_path, converted_folder):
    """Must show: 0.5 s on OpenSim prints fewer than 10 lines and writes no file outside -o (no opensim.log)."""
    work = tmp_path / "work"
    work.mkdir()
    model = tmp_path / "model"
    shutil.copytree(converted_folder, model)
    before = snapshot(model)
    result = subprocess.run([*JAWPORT, "simulate", str(model), "--engine", "opensim", "--duration", "0.5",
                             "-o", str(work / "out")], capture_output=True, text=True, timeout=300, cwd=work)
    assert result.returncode == 0, result.stderr
    lines = (result.stdout + result.stderr).splitlines()
    assert len(lines) < 10, lines
    assert sorted(p.name for p in work.iterdir()) == ["out"]
    assert sorted(p.name for p in (work / "out").iterdir()) == ["coordinates.sto", "forces.sto", "markers.sto"]
    assert snapshot(model) == before
