"""The MuJoCo port (``<model>.xml``, ``jawport simulate --engine mujoco``) checked as the OpenSim and
DART ports are: in stock MuJoCo, on the neutral model's geometry, and against the DART port and the
replica on the same conversion.

Tolerances: the issue's goals (moment arms and lengths 0.05 mm RMS; every forward run within
0.5 mm RMSE of the DART port); the figures of today beside them, so that a regression fails
(measured on the idle machine; the runs are deterministic).
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

import jawport
import jawport.models
from jawport.cli import main
from jawport.joints.two_dof import OPENING, PROTRUSION
from jawport.models.excitations import THESIS_OPENERS
from jawport.models.types import INCISOR
from jawport.muscles.geometry import moment_arm, muscle_length_mm
from jawport.muscles.mujoco_muscle import mujoco_force_n
from jawport.porting.conversion import read_conversion
from jawport.porting.engines.mujoco import MujocoPort
from jawport.porting.formats.mjcf import mjcf_muscles, path_error_mm
from jawport.porting.formats.storage import read_storage_table

STIFFNESS = Path(jawport.models.__file__).parent / "artisynth_recordings" / "stiffness"
RMSE_GOAL_MM = 0.5
GEOMETRY_GOAL_MM = 0.05
DURATION_S = 1.0
STIFFNESS_DURATION_S = 2.0
REPORT_STEP_S = 0.005


def _incisor(folder: Path, engine: str, out: Path, *arguments: str, duration_s: float = DURATION_S) -> np.ndarray:
    step = () if "--report-step" in arguments else ("--report-step", str(REPORT_STEP_S))
    assert main(["simulate", str(folder), "--engine", engine, "--duration", str(duration_s), *step, *arguments,
                 "-o", str(out)]) == 0
    table = read_storage_table(out / "markers.sto")
    return np.column_stack([table.column(f"{INCISOR}_{axis}") for axis in ("tx", "ty", "tz")])


def _rmse_max_mm(track: np.ndarray, reference: np.ndarray) -> tuple[float, float]:
    assert track.shape == reference.shape
    distance = np.linalg.norm((track - track[0]) - (reference - reference[0]), axis=1) * 1e3
    return float(np.sqrt(np.mean(distance**2))), float(distance.max())


@pytest.fixture(scope="module")
def conversion(converted_folder):
    return read_conversion(converted_folder)


@pytest.fixture(scope="module")
def port(conversion):
    return MujocoPort.from_mjcf(conversion.mjcf)


def test_the_conversion_writes_an_mjcf_that_stock_mujoco_loads_without_a_word(conversion, capfd, tmp_path,
                                                                              monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT into the working folder when it warns
    model = mujoco.MjModel.from_xml_path(str(conversion.mjcf))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 100)
    printed = capfd.readouterr()
    assert printed.out == "" and printed.err == ""
    assert not list(tmp_path.iterdir())
    assert (model.nu, model.na, model.ntendon, model.nmeshvert > 0) == (50, 24, 24, True)
    assert conversion.manifest["mjcf"]["written"] is True
    assert {entry["path"] for entry in conversion.manifest["outputs"]} >= {"hannam2008.xml"}


def test_a_ten_second_passive_opening_has_no_nan_and_follows_the_dart_port(converted_folder, tmp_path):
    """MyoConverter's users report models that blow up after conversion; this one runs 10 s passive
    opening (MuJoCo's warnings end a run with exit 3, so a clean exit means none was raised)."""
    arguments = ("--report-step", "0.01")
    mine = _incisor(converted_folder, "mujoco", tmp_path / "mujoco", *arguments, duration_s=10.0)
    dart = _incisor(converted_folder, "dart", tmp_path / "dart", *arguments, duration_s=10.0)
    assert np.isfinite(mine).all()
    rmse, largest = _rmse_max_mm(mine, dart)
    gapes = [(track[0, 1] - track[-1, 1]) * 1e3 for track in (mine, dart)]
    print(f"passive opening, 10 s: gape MuJoCo {gapes[0]:.3f} mm, DART port {gapes[1]:.3f} mm; incisor RMSE "
          f"{rmse:.3f} mm, max {largest:.3f} mm")
    assert rmse <= RMSE_GOAL_MM
    assert rmse == pytest.approx(0.431, abs=0.01)


def test_the_numpy_muscle_curves_are_mujocos_own(conversion):
    fitted = mjcf_muscles(port_spec_of(conversion))[0].actuator
    worst = 0.0
    for length in np.linspace(*fitted.active.lengthrange_m, 9) * np.array([0.9] + [1.0] * 7 + [1.1]):
        for speed in np.linspace(-0.2, 0.2, 9):
            for activation in (0.0, 0.4, 1.0):
                gain = mujoco.mju_muscleGain(length, speed, np.array(fitted.active.lengthrange_m), 0.0,
                                             np.array(fitted.active.gainprm))
                bias = mujoco.mju_muscleBias(length, np.array(fitted.passive.lengthrange_m), 0.0,
                                             np.array(fitted.passive.gainprm))
                theirs = -(gain * activation + bias)
                worst = max(worst, abs(theirs - float(mujoco_force_n(fitted, length, speed, activation))))
    assert worst < 1e-10


def port_spec_of(conversion):
    from jawport.porting.formats.skel import read_port_spec

    return read_port_spec(conversion.skel)


def port_spec_tmj(port: MujocoPort):
    from jawport.porting.formats.skel import read_port_spec

    return read_port_spec(port.path.with_suffix(".skel")).tmj.two_dof


def test_lengths_and_moment_arms_over_the_opening_range_match_the_neutral_model(port, thesis_port):
    """MuJoCo's tendon lengths and its tendon Jacobian (reduced to the two TMJ coordinates:
    dL/ds = dL/dx + H'(s) dL/dy, :func:`jawport.validation.mujoco.mujoco_geometry`) against jawport's
    own kinematics of the neutral model."""
    from jawport.validation.mujoco import mujoco_geometry

    model, tmj = thesis_port.source, thesis_port.tmj
    openings = np.radians(np.linspace(-5.0, 40.0, 10))
    length_errors, arm_errors = {m.name: [] for m in model.muscles}, {m.name: [] for m in model.muscles}
    for protrusion_mm in (0.0, 4.0, 8.0, 12.0):
        curves = mujoco_geometry(port, tmj, openings, protrusion_mm)
        for muscle in model.muscles:
            mine = curves[muscle.name]
            for k, opening in enumerate(openings):
                length_errors[muscle.name].append(
                    mine["length_mm"][k] - muscle_length_mm(model, tmj, muscle, opening, protrusion_mm))
                arm_errors[muscle.name] += [
                    mine["moment_arm_mm"][k] - moment_arm(model, tmj, muscle, OPENING, opening, protrusion_mm),
                    mine["protrusion_moment_arm"][k] - moment_arm(model, tmj, muscle, PROTRUSION, opening,
                                                                  protrusion_mm)]
    worst_length = max(math.sqrt(np.mean(np.square(e))) for e in length_errors.values())
    worst_arm = max(math.sqrt(np.mean(np.square(e))) for e in arm_errors.values())
    print(f"MuJoCo vs the neutral model, worst muscle RMS: length {worst_length:.2e} mm, "
          f"moment arm {worst_arm:.2e} mm")
    assert worst_length <= GEOMETRY_GOAL_MM and worst_arm <= GEOMETRY_GOAL_MM
    assert worst_length < 1e-9 and worst_arm < 1e-6  # today: round-off (1e-12 mm) and central differences


def test_the_path_equality_is_the_cubic_to_its_end_and_drifts_beyond(port):
    tmj = port_spec_tmj(port)
    within = np.abs(path_error_mm(tmj, np.linspace(0.0, tmj.path.length_mm, 49))).max()
    beyond = {s: float(path_error_mm(tmj, s)) for s in (14.0, 16.2, 20.0)}
    print(f"MJCF articular path minus the TMJ's: within the cubic {within:.1e} mm; beyond: {beyond}")
    assert within < 1e-12
    assert beyond[16.2] == pytest.approx(0.278, abs=0.001) and beyond[20.0] == pytest.approx(0.942, abs=0.001)


def test_the_muscle_actuators_fit_millard_better_than_affine_actuators(conversion):
    from jawport.validation.mujoco import actuator_fits

    rows = {name: (fit["muscle"]["active_rms"], fit["affine"]["active_rms"], fit["muscle"]["passive_max"],
                   fit["affine"]["passive_max"]) for name, fit in actuator_fits(port_spec_of(conversion)).items()}
    worst = [max(row[k] for row in rows.values()) for k in range(4)]
    print("Millard fit, worst muscle (fraction of the maximal force): MuJoCo muscle active RMS "
          f"{worst[0]:.4f}, affine active RMS {worst[1]:.4f}; passive max {worst[2]:.4f} vs {worst[3]:.4f}")
    assert all(row[0] < row[1] and row[2] < row[3] for row in rows.values())
    assert worst[0] == pytest.approx(0.0327, abs=0.002) and worst[2] == pytest.approx(0.232, abs=0.01)


@pytest.fixture(scope="module")
def opening_runs(converted_folder, tmp_path_factory):
    """Passive and maximal opening on MuJoCo, the DART port and the step-converged replica."""
    folder = tmp_path_factory.mktemp("mujoco_runs")
    runs = {}
    for scenario, arguments in (("passive", ()), ("maximal", tuple(f"--excite={m}=1" for m in THESIS_OPENERS))):
        for engine in ("mujoco", "dart", "replica"):
            runs[scenario, engine] = _incisor(converted_folder, engine, folder / f"{scenario}_{engine}", *arguments)
    return runs


# Scenario -> (MuJoCo vs DART port RMSE, MuJoCo vs replica RMSE, DART port vs replica RMSE), mm, today.
OPENING_FIGURES_MM = {"passive": (0.211, 2.551, 2.740), "maximal": (0.391, 5.441, 5.282)}


@pytest.mark.parametrize("scenario", sorted(OPENING_FIGURES_MM))
def test_passive_and_maximal_opening_follow_the_dart_port(opening_runs, scenario):
    versus_dart = _rmse_max_mm(opening_runs[scenario, "mujoco"], opening_runs[scenario, "dart"])
    versus_replica = _rmse_max_mm(opening_runs[scenario, "mujoco"], opening_runs[scenario, "replica"])
    dart_replica = _rmse_max_mm(opening_runs[scenario, "dart"], opening_runs[scenario, "replica"])
    print(f"{scenario} opening, {DURATION_S:g} s, incisor RMSE / max (mm): MuJoCo vs DART port "
          f"{versus_dart[0]:.3f} / {versus_dart[1]:.3f}; MuJoCo vs replica {versus_replica[0]:.3f} / "
          f"{versus_replica[1]:.3f}; DART port vs replica {dart_replica[0]:.3f} / {dart_replica[1]:.3f}")
    assert versus_dart[0] <= RMSE_GOAL_MM
    expected = OPENING_FIGURES_MM[scenario]
    assert versus_dart[0] == pytest.approx(expected[0], abs=0.01)
    assert versus_replica[0] == pytest.approx(expected[1], abs=0.05)
    assert dart_replica[0] == pytest.approx(expected[2], abs=0.05)


@pytest.fixture(scope="module")
def jawdemo_stiffness_loads(jawdemo_conversion, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("probe") / "incforce.mot"
    assert main(["artisynth-probe", str(STIFFNESS / "incforce.txt"), "-o", str(out), "--interpolation", "pre2014",
                 "--step", "0.005", "--force-on", INCISOR, "--model", str(jawdemo_conversion)]) == 0
    return out.with_name("incforce_external_loads.xml")


def test_the_stiffness_load_through_external_loads_follows_the_dart_port_and_the_replica(
        jawdemo_conversion, jawdemo_stiffness_loads, jawdemo_fit_port, tmp_path):
    """The DART port at 1 ms (its default 2.5 ms step diverges under this load once the bite
    contact engages) and the step-converged replica, on the recording's own sample times."""
    from jawport.models import frames
    from jawport.validation.artisynth_recordings import (
        IncisorTrack,
        compare_tracks,
        dart_track,
        recording_times,
        replica_track,
        stiffness_recording,
    )

    recording = stiffness_recording()
    incisor = _incisor(jawdemo_conversion, "mujoco", tmp_path / "mujoco", "--external-loads",
                       str(jawdemo_stiffness_loads), duration_s=STIFFNESS_DURATION_S)
    times = np.arange(len(incisor)) * REPORT_STEP_S
    wanted = np.isin(np.round(times, 6), np.round(recording_times(recording, STIFFNESS_DURATION_S), 6))
    points = frames.point_from_si(incisor)
    mine = IncisorTrack("MuJoCo", times[wanted], points[wanted] - points[0])
    versus_dart = compare_tracks(mine, dart_track(jawdemo_fit_port, recording, STIFFNESS_DURATION_S))
    versus_replica = compare_tracks(mine, replica_track(jawdemo_fit_port.source, recording, "converged",
                                                        STIFFNESS_DURATION_S))
    print(f"jawdemo (fit) under ArtiSynth's stiffness load, {STIFFNESS_DURATION_S:g} s, incisor RMSE / max (mm): "
          f"MuJoCo vs DART port {versus_dart.rmse_mm:.3f} / {versus_dart.max_mm:.3f}; MuJoCo vs step-converged "
          f"replica {versus_replica.rmse_mm:.3f} / {versus_replica.max_mm:.3f}")
    assert versus_dart.samples == versus_replica.samples == 200
    assert versus_dart.rmse_mm <= RMSE_GOAL_MM and versus_replica.rmse_mm <= RMSE_GOAL_MM
    assert versus_dart.rmse_mm == pytest.approx(0.187, abs=0.02)
    assert versus_replica.rmse_mm == pytest.approx(0.149, abs=0.02)


def test_the_api_simulates_on_mujoco(converted_folder):
    run = jawport.simulate(converted_folder, engine="mujoco", excitations={"lip": 1.0, "rip": 1.0}, duration_s=0.2)
    assert run.markers_m[INCISOR].shape == (41, 3) and set(run.coordinates) == {OPENING, PROTRUSION}


def test_a_saloon_door_conversion_has_no_mjcf_and_mujoco_says_why_in_one_line(tmp_path, capsys):
    out = tmp_path / "saloon"
    assert main(["convert", "--tmj", "saloon", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "no MuJoCo model: MuJoCo cannot carry the saloon TMJ" in printed
    assert not list(out.glob("*.xml")) and json.loads((out / "manifest.json").read_text())["mjcf"]["written"] is False
    assert main(["simulate", str(out), "--engine", "mujoco", "--duration", "0.1", "-o", str(tmp_path / "run")]) == 2
    error = capsys.readouterr().err.strip()
    assert "\n" not in error and "no MuJoCo model" in error and not (tmp_path / "run").exists()


def test_without_mujoco_the_engine_names_its_extra_and_convert_still_writes_everything(tmp_path):
    script = ("import sys; sys.modules['mujoco'] = None\n"
              "from jawport.cli import main\n"
              f"code = main(['convert', '-o', {str(tmp_path / 'out')!r}])\n"
              f"code2 = main(['simulate', {str(tmp_path / 'out')!r}, '--engine', 'mujoco', '--duration', '0.1', "
              f"'-o', {str(tmp_path / 'run')!r}])\n"
              "print('codes', code, code2)\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert "codes 0 5" in done.stdout, done.stdout + done.stderr
    assert "pip install jawport[mujoco]" in done.stderr or "jawport[mujoco]" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    written = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"hannam2008.osim", "hannam2008.skel", "hannam2008.xml", "manifest.json"} <= written


def test_a_diverging_run_ends_with_one_line_exit_3_and_no_mujoco_log(conversion, tmp_path, monkeypatch, capsys):
    """A time step MuJoCo cannot integrate (50 ms, openers at full excitation): MuJoCo's own warning
    (which it would print and log to MUJOCO_LOG.TXT) becomes the one line of the error."""
    import shutil

    shutil.copytree(conversion.folder / "Geometry", tmp_path / "Geometry")
    text = re.sub(r'timestep="[^"]+"', 'timestep="0.05"', conversion.mjcf.read_text())
    (tmp_path / "coarse.xml").write_text(text)
    monkeypatch.chdir(tmp_path)
    excitations = [f"--excite={name}=1" for name in THESIS_OPENERS]
    code = main(["simulate", str(tmp_path / "coarse.xml"), "--engine", "mujoco", "--duration", "1", "--report-step",
                 "0.05", *excitations, "-o", str(tmp_path / "run")])
    printed = capsys.readouterr()
    assert code == 3 and printed.out == ""
    assert printed.err.count("\n") == 1 and "MuJoCo run diverged by t = " in printed.err and "QACC" in printed.err
    assert not (tmp_path / "run").exists() and not (tmp_path / "MUJOCO_LOG.TXT").exists()
