"""``jawport simulate --controls`` on every engine: a constant controls file runs as the same
constant ``--excite``, a time-varying one (the jaw muscles of ArtiSynth's leftchew probes) runs on
OpenSim, the DART port, the FMU and MuJoCo in agreement, and bad files or options are refused in one line."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import jawport
from jawport.cli import main
from jawport.models.shipped import artisynth_recordings_folder
from jawport.porting.artisynth.excitation_probes import art_excitations
from jawport.porting.formats.controls import read_controls, write_controls
from jawport.porting.formats.storage import read_storage

CONSTANT = {"lad": 0.6, "rad": 0.6, "lip": 0.4, "rip": 0.4}
JAW_ONLY_LACKS = ("lpd", "rpd", "lsh", "rsh", "lsteh", "rsteh")
CHEW_S = 0.55  # leftchew's opening and closing until the teeth meet (0.57 s), where the engines' contacts differ
MM = 1e3


def incisor(folder):
    _, columns = read_storage(folder / "markers.sto")
    return np.column_stack([columns[f"lowerincisor_{axis}"] for axis in ("tx", "ty", "tz")])


def rms_mm(a, b) -> float:
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))) * MM)


def largest_mm(a, b) -> float:
    return float(np.max(np.linalg.norm(a - b, axis=1)) * MM)


@pytest.fixture(scope="module")
def constant_controls(tmp_path_factory):
    path = tmp_path_factory.mktemp("controls") / "constant controls.sto"
    return write_controls(path, [0.0, 0.05], {name: [value, value] for name, value in CONSTANT.items()})


@pytest.fixture(scope="module")
def chewing_controls(converted_folder, tmp_path_factory):
    """leftchew's excitations (ArtiSynth's current rules) of the muscles the jaw-only model has
    (``artisynth-probe --art leftchew.art --model OUT``)."""
    path = tmp_path_factory.mktemp("controls") / "leftchew_jaw.sto"
    art = artisynth_recordings_folder() / "leftchew" / "leftchew.art"
    assert main(["artisynth-probe", "--art", str(art), "--model", str(converted_folder), "-o", str(path)]) == 0
    found = art_excitations(art, 0.001)
    controls = read_controls(path)
    assert sorted(controls.labels) == sorted(name for name in found.excitations if name not in JAW_ONLY_LACKS)
    return path


@pytest.fixture(scope="module")
def converted_fmu(converted_folder, tmp_path_factory):
    path = tmp_path_factory.mktemp("fmu") / "hannam2008.fmu"
    assert main(["fmu", "build", str(converted_folder), "-o", str(path)]) == 0
    return path


def simulate(model, engine, out, *arguments, duration="0.1"):
    assert main(["simulate", str(model), "--engine", engine, "--duration", duration, "-o", str(out),
                 *arguments]) == 0
    return incisor(out)


@pytest.mark.parametrize("engine", ["opensim", "dart", "mujoco", "replica", "fmu"])
def test_a_constant_controls_file_runs_as_the_same_constant_excitations(engine, converted_folder, converted_fmu,
                                                                        constant_controls, tmp_path, capfd):
    model = converted_fmu if engine == "fmu" else converted_folder
    excite = [argument for name, value in CONSTANT.items() for argument in ("--excite", f"{name}={value}")]
    from_file = simulate(model, engine, tmp_path / "file", "--controls", str(constant_controls))
    constant = simulate(model, engine, tmp_path / "constant", *excite)
    assert largest_mm(from_file, constant) < (1e-6 if engine == "opensim" else 1e-12)
    assert largest_mm(from_file, from_file[:1]) > 1.0  # the jaw opened
    _, forces = read_storage(tmp_path / "file" / "forces.sto")
    assert forces["lad_activation"][-1] > 0.3 and forces["lat_activation"][-1] < 0.05
    assert "arning" not in capfd.readouterr().err


def test_engines_agree_on_a_time_varying_controls_file_as_on_constant_excitations(
        converted_folder, converted_fmu, chewing_controls, constant_controls, tmp_path):
    def runs(controls, name):
        return {engine: simulate(converted_fmu if engine == "fmu" else converted_folder, engine,
                                 tmp_path / f"{name}_{engine}", "--controls", str(controls), duration=str(CHEW_S))
                for engine in ("opensim", "dart", "fmu", "mujoco")}

    chewing, constant = runs(chewing_controls, "chewing"), runs(constant_controls, "constant")
    assert largest_mm(chewing["opensim"], chewing["opensim"][:1]) > 8.0  # the chewing opening
    varying = {engine: largest_mm(chewing[engine], chewing["opensim"]) for engine in ("dart", "fmu")}
    steady = {engine: largest_mm(constant[engine], constant["opensim"]) for engine in ("dart", "fmu")}
    # Measured, largest incisor distance from OpenSim: the DART port at its default 2.5 ms step 0.265 mm
    # chewing (at 0.55 s, where the closing jaw meets jawmodel's teeth; 0.090 mm before it had them),
    # 0.029 mm constant; the FMU (1 ms steps) 0.054 and 0.007 mm. Both step errors: the DART port's
    # shrinks with its step (next test).
    assert varying["dart"] == pytest.approx(0.265, abs=0.02) and steady["dart"] == pytest.approx(0.029, abs=0.005)
    assert varying["fmu"] == pytest.approx(0.054, abs=0.008) and steady["fmu"] == pytest.approx(0.007, abs=0.003)
    mujoco = {name: rms_mm(run["mujoco"], run["dart"]) for name, run in (("chewing", chewing), ("constant", constant))}
    # MuJoCo's fitted muscles: 0.13 mm RMS from the DART port chewing, 0.36 mm under the constant file.
    assert mujoco["chewing"] == pytest.approx(0.13, abs=0.03) and mujoco["constant"] == pytest.approx(0.36, abs=0.05)


def test_the_dart_port_converges_on_opensim_under_a_time_varying_controls_file(converted_folder, chewing_controls,
                                                                             tmp_path):
    from jawport.porting.engines.dart_port import simulate_dart_port
    from jawport.porting.simulation import load_dart_model

    controls = read_controls(chewing_controls)
    opensim_run = jawport.simulate(converted_folder, "opensim", duration_s=CHEW_S, controls=chewing_controls)
    port = load_dart_model(converted_folder)
    apart = {step: largest_mm(simulate_dart_port(port, {}, CHEW_S, step_s=step, controls=controls)
                              .markers_m["lowerincisor"], opensim_run.markers_m["lowerincisor"])
             for step in (1e-3, 5e-4)}
    # Measured: 0.087 mm at 1 ms, 0.037 mm at 0.5 ms (0.0165 mm at 0.25 ms), largest at 0.55 s where the teeth
    # engage (before the teeth 0.021 and 0.0063 mm); under the constant file 0.0057 and 0.0015 mm.
    assert apart[1e-3] == pytest.approx(0.087, abs=0.008) and apart[5e-4] == pytest.approx(0.037, abs=0.004)


def test_a_column_the_model_lacks_is_one_line_naming_file_line_and_column_exit_2_no_output(
        converted_folder, tmp_path, capsys):
    controls = tmp_path / "leftchew.sto"
    assert main(["artisynth-probe", "--art", str(artisynth_recordings_folder() / "leftchew" / "leftchew.art"),
                 "-o", str(controls)]) == 0
    capsys.readouterr()
    for engine in ("opensim", "dart", "replica"):
        out = tmp_path / f"out_{engine}"
        assert main(["simulate", str(converted_folder), "--engine", engine, "--duration", "0.05",
                     "--controls", str(controls), "-o", str(out)]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and re.match(rf"^jawport: error: {re.escape(str(controls))}:7: column lpd: ", lines[0])
        assert not out.exists()


def test_controls_with_excite_is_refused_in_one_line(converted_folder, constant_controls, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.05", "--excite", "lat=1",
                 "--controls", str(constant_controls), "-o", str(out)]) == 2
    assert capsys.readouterr().err.strip() == ("jawport: error: give the excitations either as --excite (constant) "
                                               "or in --controls (a file), not both")
    assert not out.exists()


def test_the_python_api_takes_the_same_controls(converted_folder, constant_controls):
    from_file = jawport.simulate(converted_folder, "dart", duration_s=0.1, controls=constant_controls)
    constant = jawport.simulate(converted_folder, "dart", excitations=CONSTANT, duration_s=0.1)
    np.testing.assert_array_equal(from_file.markers_m["lowerincisor"], constant.markers_m["lowerincisor"])


def test_the_engines_rule_is_opensims_prescribed_controller_on_the_same_file(converted_folder, chewing_controls):
    from jawport.porting.engines.opensim import opensim_module

    opensim = opensim_module()
    model = opensim.Model(str(converted_folder / "hannam2008.osim"))
    controller = opensim.PrescribedController(str(chewing_controls), 1)
    model.addController(controller)
    model.initSystem()
    controls = read_controls(chewing_controls)
    times = np.concatenate([[-0.5], np.linspace(0.0, 1.252, 2001), [1.3, 5.0]])
    functions = controller.get_ControlFunctions()
    theirs = np.array([[functions.get(controls.labels[k]).calcValue(opensim.Vector([float(t)]))
                        for k in range(len(controls.labels))] for t in times])
    np.testing.assert_allclose(controls.values_at(times), theirs, rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def saloon_folder(saloon_ports, model, tmp_path_factory):
    from jawport.porting.conversion import convert

    return convert(saloon_ports["saloon"], model.sources[0].path.parent, tmp_path_factory.mktemp("saloon")).folder


def test_the_saloon_door_dart_port_runs_a_constant_controls_file_as_the_same_excitations(saloon_folder,
                                                                                          constant_controls):
    from jawport.porting.engines.dart_saloon import simulate_dart_saloon
    from jawport.porting.simulation import load_dart_model

    saloon = load_dart_model(saloon_folder)
    from_file = simulate_dart_saloon(saloon, {}, 0.05, controls=read_controls(constant_controls))
    constant = simulate_dart_saloon(saloon, CONSTANT, 0.05)
    track = from_file.markers_m["lowerincisor"]
    assert largest_mm(track, constant.markers_m["lowerincisor"]) == 0.0 and largest_mm(track, track[:1]) > 0.1


BAD_CONTROLS = {"no_columns.sto": 4, "no_rows.sto": 4, "out_of_range.sto": 6, "named_twice.sto": 4,
                "truncated_row.sto": 6, "unknown_muscle.sto": 4}


@pytest.mark.parametrize("fixture", sorted(BAD_CONTROLS))
def test_a_bad_controls_file_is_one_line_naming_file_and_line_exit_2_and_no_output(fixture, converted_folder,
                                                                                  tmp_path, capsys):
    path = Path(__file__).parent / "fixtures" / "controls" / fixture
    out = tmp_path / "out"
    assert main(["simulate", str(converted_folder), "--engine", "dart", "--duration", "0.05", "--controls", str(path),
                 "-o", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and re.match(rf"^jawport: error: {re.escape(str(path))}:{BAD_CONTROLS[fixture]}: \S",
                                        lines[0])
    assert not out.exists()
