"""Inputs that would never end or never start are refused before they are read, fast, in bounded memory."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from jawport.cli import main
from jawport.models.shipped import hannam2008_folder

# Runs the command given after it and writes its largest resident memory (kB) to the file named first.
# A process's peak memory starts at its parent's size when it forks (Linux carries the parent's
# high-water mark over exec), so the command is forked by this small interpreter, not by the test's.
PEAK_OF_CHILD = ("import resource, subprocess, sys; code = subprocess.run(sys.argv[2:]).returncode; "
                 "open(sys.argv[1], 'w').write(str(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)); "
                 "sys.exit(code)")


def _convert_with_body_list(body_list: str, out, env=None):
    """``jawport convert --body-list BODY_LIST`` in a process of its own: exit code, stderr, seconds, and
    its largest resident memory (MB)."""
    peak = Path(out).parent / "peak_kb.txt"
    command = [sys.executable, "-c", PEAK_OF_CHILD, str(peak), sys.executable, "-m", "jawport", "convert",
               "--body-list", body_list, "-o", str(out)]
    began = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, timeout=60, env={**os.environ, **(env or {})})
    seconds = time.perf_counter() - began
    peak_mb = int(peak.read_text()) / 1024
    peak.unlink()
    return done.returncode, done.stderr, seconds, peak_mb


@pytest.mark.parametrize("kind", ("device", "fifo"))
def test_a_device_or_a_fifo_as_input_is_refused_at_once(kind, tmp_path):
    path = "/dev/zero" if kind == "device" else str(tmp_path / "fifo")
    if kind == "fifo":
        os.mkfifo(path)
    code, stderr, seconds, peak_mb = _convert_with_body_list(path, tmp_path / "out")
    print(f"{kind}: exit {code} in {seconds:.2f} s (interpreter start included), peak {peak_mb:.0f} MB")
    assert code == 2 and stderr.count("\n") == 1 and "not a regular file" in stderr
    assert seconds < 5.0 and peak_mb < 1000 and not (tmp_path / "out").exists()


def test_an_input_over_the_size_limit_is_refused_naming_the_limit_and_how_to_raise_it(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("JAWPORT_MAX_INPUT_MB", "0.001")
    assert main(["convert", "--body-list", str(hannam2008_folder() / "bodyList.txt"), "-o", str(tmp_path / "o")]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "over the 0.001 MB input limit" in error and "$JAWPORT_MAX_INPUT_MB" in error
    monkeypatch.setenv("JAWPORT_MAX_INPUT_MB", "lots")
    assert main(["convert", "-o", str(tmp_path / "o")]) == 2
    assert "must be a number of megabytes" in capsys.readouterr().err


def test_an_fmu_of_more_muscles_than_its_layout_holds_is_refused_as_bad_input(thesis_port, tmp_path):
    import dataclasses

    from jawport.fmu.build import build_fmu
    from jawport.fmu.variables import MAX_MUSCLES
    from jawport.ground.errors import EXIT_INPUT, ModelError
    from jawport.porting.ported.port_spec import port_spec

    spec = port_spec(thesis_port)
    many = tuple(dataclasses.replace(spec.muscles[k % len(spec.muscles)], name=f"m{k}") for k in range(MAX_MUSCLES + 1))
    with pytest.raises(ModelError, match=f"at most {MAX_MUSCLES} muscles") as raised:
        build_fmu(dataclasses.replace(spec, muscles=many), tmp_path / "jaw.fmu")
    assert raised.value.exit_code == EXIT_INPUT and not list(tmp_path.iterdir())


def test_the_attachment_margin_can_be_widened_for_a_deliberately_odd_model(tmp_path, monkeypatch):
    from conftest import model_folder_with

    from jawport.porting.artisynth.model import read_artisynth_model

    folder = model_folder_with(tmp_path, "landmark_typo")
    monkeypatch.setenv("JAWPORT_ATTACHMENT_MARGIN_MM", "inf")
    model = read_artisynth_model(folder)
    assert max(m.rest_length_mm for m in model.muscles) > 50_000  # the 58 m muscle, taken as asked


GAPE = Path(__file__).resolve().parents[1] / "jawport" / "sweep" / "examples" / "gape.toml"


@pytest.mark.parametrize("design", ('method = "morris"\nsamples = 3', 'method = "sobol"\nsamples = 4',
                                    'method = "sobol"\nsamples = 4\nsecond_order = false',
                                    'method = "montecarlo"\nsamples = 7'))
def test_the_sweep_counts_its_samples_before_drawing_them(design, tmp_path):
    from jawport.sweep.design import build_design, sample_count
    from jawport.sweep.spec import load_spec

    text = GAPE.read_text().replace('method = "morris"\nsamples = 100\nlevels = 4', design + "\nlevels = 4"
                                    if "morris" in design else design)
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(text)
    spec = load_spec(spec_path)
    assert sample_count(spec) == build_design(spec).unit.shape[0]


def test_counts_over_the_limit_are_refused_before_the_work(tmp_path, capsys):
    spec = tmp_path / "big.toml"
    spec.write_text(GAPE.read_text().replace("samples = 100", "samples = 100000000"))
    assert main(["sweep", str(spec), "-o", str(tmp_path / "sweep"), "--workers", "0"]) == 2
    assert "samples of the sweep's design: 1e+09, over the limit" in capsys.readouterr().err
    probe = Path(__file__).resolve().parents[1] / "models" / "artisynth_recordings" / "stiffness" / "incforce.txt"
    assert main(["artisynth-probe", str(probe), "-o", str(tmp_path / "p.mot"), "--step", "1e-6"]) == 2
    assert "rows of the probe's samples (its span / --step): 2e+07" in capsys.readouterr().err
    assert main(["inverse", "toy", "--step", "1e-7", "-o", str(tmp_path / "inverse")]) == 2
    assert "steps of the inverse run" in capsys.readouterr().err
    assert main(["simulate", str(hannam2008_folder()), "--engine", "replica", "--duration", "1", "--report-step",
                 "1e-9", "-o", str(tmp_path / "run")]) == 2
    assert "samples of the outputs (--duration / --report-step): 1e+09" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.toml"]


@pytest.fixture(scope="module")
def overwhelming_load(tmp_path_factory):
    """A 1e4 N downward force on the lower incisor for 1 s, as OpenSim's ExternalLoads."""
    import numpy as np

    from jawport.porting.formats.external_loads import ExternalLoad, ExternalLoads, write_external_loads

    folder = tmp_path_factory.mktemp("load")
    times = np.array([0.0, 1.0])
    load = ExternalLoad("bite", "jaw", "ground", "jaw", times, np.array([[0.0, -1e4, 0.0]] * 2),
                        np.array([[0.0479584, 0.0417642, 0.0]] * 2))
    xml, _ = write_external_loads(folder / "big.xml", ExternalLoads("big", "big", (load,)), folder / "big.mot")
    return xml


@pytest.mark.parametrize("engine", ("opensim", "mujoco", "fmu", "dart"))
def test_a_run_an_overwhelming_load_throws_out_of_range_ends_with_exit_3_and_its_time(
        engine, converted_folder, overwhelming_load, tmp_path, capsys):
    model = converted_folder
    if engine == "fmu":
        model = tmp_path / "jaw.fmu"
        assert main(["fmu", "build", str(converted_folder), "-o", str(model)]) == 0
        capsys.readouterr()
    code = main(["simulate", str(model), "--engine", engine, "--duration", "0.5", "--external-loads",
                 str(overwhelming_load), "-o", str(tmp_path / "run")])
    printed = capsys.readouterr().err
    error = printed.strip()
    print(error)
    assert code == 3 and printed.count("\n") == 1 and not (tmp_path / "run").exists()  # DART's own warnings too
    assert {"opensim": "left the model's range at t = 0.01 s", "mujoco": "left the model's range at t = 0.01 s",
            "fmu": "fmu: the lower incisor would be more than 0.2 m from its rest position after t = 0 ",
            "dart": "diverged"}[engine] in error


@pytest.mark.parametrize("case", ("device", "dangling link", "long name"))
def test_an_output_that_cannot_be_one_is_refused_before_any_work(case, converted_folder, tmp_path, capsys):
    if case == "device":
        output, expected = "/dev/null", "is a device, FIFO or socket"
    elif case == "dangling link":
        output, expected = str(tmp_path / "link"), "is a link to nothing"
        os.symlink(tmp_path / "missing" / "target", output)
    else:
        output, expected = str(tmp_path / ("a" * 250)), "bytes long; outputs take at most"
    arguments = (["fmu", "build", str(converted_folder), "-o", output, "--force"] if case == "device"
                 else ["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.1", "-o", output])
    began = time.perf_counter()
    assert main(arguments) == 4
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and expected in error and time.perf_counter() - began < 2.0
    assert os.path.exists("/dev/null") and not os.path.isfile("/dev/null")


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("signal_name, delay_s", (("SIGTERM", 0.9), ("SIGTERM", 1.3), ("SIGHUP", 1.1),
                                                  ("SIGINT", 1.5)))
def test_a_conversion_ended_by_a_signal_leaves_its_old_output_whole_and_nothing_else(
        signal_name, delay_s, converted_folder, tmp_path):
    """An earlier conversion in -o; the new one (another porting method) ended by a signal at a point
    of its run: -o holds the old files or the new ones, whole, and no staging folder is left."""
    import shutil
    import signal

    out = tmp_path / "out"
    shutil.copytree(converted_folder, out)
    old = _files(out)
    done = subprocess.Popen([sys.executable, "-m", "jawport", "convert", "--porting", "fit", "--force", "-o", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    time.sleep(delay_s)
    done.send_signal(getattr(signal, signal_name))
    _, stderr = done.communicate(timeout=120)
    codes = {"SIGTERM": 143, "SIGHUP": 129, "SIGINT": 130}
    assert done.returncode in (0, codes[signal_name], -getattr(signal, signal_name)), stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    now = _files(out)
    assert not [name for name in now if ".staging." in name]
    if done.returncode == 0:
        assert now != old and set(now) == set(old)
    else:
        assert now == old and stderr.count("\n") <= 1
