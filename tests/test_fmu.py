"""The jaw FMU, loaded by real importers: FMPy (FMI 2 and 3), a C host without Python, ecospy.

Each FMU is built once per module. Tolerances: the incisor path of the opener run, and of a
protruder run that leaves the articular cubic for its tangent extension, must match the DART
port to RMSE < 0.2 mm (issue 6); importers of the same binary must agree to 1e-9 m. The TMJ
reaction outputs exclude the jaw damping (ArtiSynth's frame damping, a force from ground on a
jaw point and a torque), and the tests rebuild the balance of the jaw with it. The tests of the
FMI layers and of the damping parameters run on the saloon-door FMU too (``kind_fmus``).
"""

from __future__ import annotations

import ctypes
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmu_instance import FmuInstance
from fmu_probe import compile_probe, run_probe, two_dof_jacobian_probe, two_dof_jacobian_shares, unzip_fmu
from lxml import etree

from jawport.cli import main
from jawport.fmu.build import PLATFORM_FOLDER, build_fmu, compile_library
from jawport.models.excitations import THESIS_OPENERS

OPENERS = dict.fromkeys(THESIS_OPENERS, 1.0)
INCISOR = ("lowerincisor_x", "lowerincisor_y", "lowerincisor_z")
STEP_S = 1e-3


@pytest.fixture(scope="module")
def ported(rest_length_port):
    """The thesis workflow on the rest lengths, two-DOF TMJ (conftest.py, shared with other FMU tests)."""
    return rest_length_port


@pytest.fixture(scope="module")
def fmus(rest_length_fmus):
    """Its FMUs, FMI 2 and 3 (conftest.py)."""
    return rest_length_fmus


@pytest.fixture(scope="module")
def unzipped(fmus, tmp_path_factory):
    return {version: unzip_fmu(build.path, tmp_path_factory.mktemp(f"unzipped{version}"))
            for version, build in fmus.items()}


def _library(unzipped, fmus, version: int) -> Path:
    return unzipped[version] / "binaries" / PLATFORM_FOLDER[version] / f"{fmus[version].model_identifier}.so"


def _simulate(path, start_values=OPENERS, stop_time=1.0, step=STEP_S, outputs=INCISOR):
    import fmpy

    result = fmpy.simulate_fmu(str(path), stop_time=stop_time, step_size=step, output_interval=step,
                               start_values=dict(start_values), output=list(outputs))
    return result


def _references(path, names) -> str:
    """Comma-separated value references of ``names``, read from the FMU's modelDescription.xml."""
    from fmpy import read_model_description

    table = {v.name: v.valueReference for v in read_model_description(str(path)).modelVariables}
    return ",".join(str(table[name]) for name in names)


def _incisor(result) -> np.ndarray:
    return np.column_stack([result[name] for name in INCISOR])


# The tests of the FMI layers and of the parameters that apply to every kind of TMJ the FMU holds
# run on each: conftest.py's kind_fmus (these two-DOF FMUs, then the saloon door's, saloon-path).


@pytest.fixture(scope="module")
def fmpy_runs(fmus):
    return {version: _simulate(build.path) for version, build in fmus.items()}


# ---------------------------------------------------------------- the package


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("configuration", ["jawmodel", "jawdemo"])
def test_fmpy_validate_reports_no_problem(fmus, configuration, version, request):
    """jawmodel's FMUs, and jawdemo's (fit port, with the bite contact: conftest.py's jawdemo_fmus)."""
    from fmpy.validation import validate_fmu

    built = fmus if configuration == "jawmodel" else request.getfixturevalue("jawdemo_fmus")
    assert validate_fmu(str(built[version].path)) == []


@pytest.mark.parametrize("version", [2, 3])
def test_shared_library_needs_only_libc_and_libm(unzipped, fmus, version):
    dynamic = subprocess.run(["readelf", "-d", str(_library(unzipped, fmus, version))],
                             capture_output=True, text=True, check=True).stdout
    needed = {line.split("[")[1].rstrip("]") for line in dynamic.splitlines() if "(NEEDED)" in line}
    assert needed == {"libc.so.6", "libm.so.6"}
    resolved = subprocess.run(["ldd", str(_library(unzipped, fmus, version))], capture_output=True,
                              text=True, check=True).stdout
    assert "python" not in resolved.lower()


def test_fmi3_sources_rebuild_from_build_description(unzipped, tmp_path):
    sources = unzipped[3] / "sources"
    description = etree.parse(str(sources / "buildDescription.xml"))
    files = [element.get("name") for element in description.iter("SourceFile")]
    assert "fmi3_layer.c" in files and "jaw_model.c" in files
    rebuilt = tmp_path / "rebuilt.so"
    compile_library(sources, files, rebuilt)
    library = ctypes.CDLL(str(rebuilt))
    library.fmi3GetVersion.restype = ctypes.c_char_p
    assert library.fmi3GetVersion() == b"3.0"


def test_model_description_declares_capabilities_and_muscle_inputs(unzipped, ported):
    for version, getstate in ((2, "canGetAndSetFMUstate"), (3, "canGetAndSetFMUState")):
        root = etree.parse(str(unzipped[version] / "modelDescription.xml")).getroot()
        cosim = root.find("CoSimulation")
        assert cosim.get("canHandleVariableCommunicationStepSize") == "true"
        assert cosim.get(getstate) == "true"
        assert cosim.get(getstate.replace("GetAndSet", "Serialize")) == "true"
        tag = "ScalarVariable" if version == 2 else "Float64"
        inputs = [v for v in root.iter(tag) if v.get("causality") == "input"]
        excitations = [m.name for m in ported.muscles]
        assert [v.get("name") for v in inputs] == [*excitations, "external_force_x", "external_force_y",
                                                   "external_force_z"]
        bounds = [v if version == 3 else v.find("Real") for v in inputs[:len(excitations)]]
        assert {(b.get("min"), b.get("max")) for b in bounds} == {("0.0", "1.0")}


# ---------------------------------------------------------------- physics


def _rmse_vs_dart_mm(ported, excitations, incisor):
    """Incisor RMSE and largest error (mm) of a 1 s run against jawport's DART port, and the DART path."""
    from jawport.porting.engines.dart_port import DartPort, simulate_dart_port

    dart = simulate_dart_port(DartPort.from_ported(ported), excitations, 1.0)
    reference = dart.markers_m["lowerincisor"]
    sampled = incisor[::round(0.005 / STEP_S)]
    assert sampled.shape == reference.shape
    error_mm = np.linalg.norm(sampled - reference, axis=1) * 1e3
    return float(np.sqrt(np.mean(error_mm**2))), float(error_mm.max()), dart


def test_opener_run_reproduces_the_dart_port_incisor_path(ported, fmpy_runs):
    for version, result in fmpy_runs.items():
        rmse, largest, dart = _rmse_vs_dart_mm(ported, OPENERS, _incisor(result))
        print(f"FMI {version}: incisor RMSE vs DART {rmse:.4f} mm, max {largest:.4f} mm")
        assert rmse < 0.2
    reference = dart.markers_m["lowerincisor"]
    opening_mm = (reference[0, 1] - reference[-1, 1]) * 1e3
    assert opening_mm > 5.0, "the openers must open the jaw for the comparison to mean something"


PROTRUDERS = {"lip": 1.0, "rip": 1.0}


def test_protrusion_beyond_the_cubic_follows_its_tangent_as_the_dart_port_does(ported, fmus):
    from jawport.porting.ported.tmj import two_dof_tmj_of

    result = _simulate(fmus[2].path, PROTRUDERS, outputs=(*INCISOR, "tmj_protrusion"))
    rmse, largest, dart = _rmse_vs_dart_mm(ported, PROTRUDERS, _incisor(result))
    reach_mm = float(np.max(result["tmj_protrusion"])) * 1e3
    print(f"protruders: protrusion up to {reach_mm:.2f} mm, incisor RMSE vs DART {rmse:.4f} mm, max {largest:.4f} mm")
    assert reach_mm > two_dof_tmj_of(ported.source).path.length_mm + 0.5, "the run must leave the cubic"
    assert rmse < 0.2


def test_step_halving_shows_second_order_convergence(fmus):
    runs = {h: _incisor(_simulate(fmus[2].path, {**OPENERS, "internal_step": h}, step=2e-3))
            for h in (1e-3, 5e-4, 2.5e-4)}
    coarse = np.max(np.linalg.norm(runs[1e-3] - runs[5e-4], axis=1)) * 1e3
    fine = np.max(np.linalg.norm(runs[5e-4] - runs[2.5e-4], axis=1)) * 1e3
    print(f"step halving: 1 ms -> 0.5 ms {coarse:.4f} mm, 0.5 ms -> 0.25 ms {fine:.4f} mm")
    assert coarse < 0.1
    assert coarse / fine > 3.0


def test_fmi2_and_fmi3_give_the_same_outputs(fmpy_runs):
    assert np.max(np.abs(_incisor(fmpy_runs[2]) - _incisor(fmpy_runs[3]))) < 1e-12


def test_coarser_communication_steps_change_nothing_and_variable_steps_little(fmus, fmpy_runs):
    coarse = _simulate(fmus[2].path, step=1e-2)
    fine = _incisor(fmpy_runs[2])
    assert np.max(np.abs(_incisor(coarse)[-1] - fine[-1])) < 1e-12
    slave = _Slave(fmus, 2, OPENERS)
    time, steps, count = 0.0, (0.0007, 0.0013, 0.0021, 0.0009), 0
    while time < 1.0 - 1e-12:
        step = min(steps[count % len(steps)], 1.0 - time)
        slave.step(time, step)
        time, count = time + step, count + 1
    assert np.linalg.norm(slave.incisor() - fine[-1]) * 1e3 < 0.05
    slave.free()


RETRACTORS = {"lpt": 1.0, "rpt": 1.0, "lad": 1.0, "rad": 1.0}


def _reaction_run(fmus, ported, excitations):
    """TMJ forces and what the test rebuilds from the coordinates: COM, muscle pulls, jaw damping force."""
    from jawport.models.frames import point_to_si
    from jawport.porting.ported.tmj import two_dof_tmj_of

    names = ["tmj_opening", "tmj_protrusion", "tmj_opening_speed", "tmj_protrusion_speed",
             *(f"tmj_{side}_force_{axis}" for side in ("left", "right") for axis in "xyz"),
             *(f"{m.name}_force" for m in ported.muscles)]
    result = _simulate(fmus[2].path, excitations, outputs=names, stop_time=0.4)
    tmj = two_dof_tmj_of(ported.source)
    q = np.column_stack([result["tmj_opening"], result["tmj_protrusion"] * 1e3])
    qdot = np.column_stack([result["tmj_opening_speed"], result["tmj_protrusion_speed"] * 1e3])

    def jaw_points_si(points_mm, coordinates=q):
        return np.array([point_to_si(tmj.move_points(points_mm, *row)) for row in coordinates])

    pulls = np.zeros((len(q), 3))
    for m in ported.muscles:
        jaw_mm, fixed_mm = _jaw_and_fixed_mm(m)
        line = point_to_si(fixed_mm) - jaw_points_si(np.array(jaw_mm))
        pulls += line / np.linalg.norm(line, axis=1)[:, None] * result[f"{m.name}_force"][:, None]
    damping = tmj.jaw_damping
    delta = 1e-6
    point_velocity = (jaw_points_si(np.array(damping.point_mm), q + delta * qdot)
                      - jaw_points_si(np.array(damping.point_mm), q - delta * qdot)) / (2 * delta)
    return {"tmj": tmj, "q": q, "qdot": qdot, "pulls": pulls,
            "total": sum(np.column_stack([result[f"tmj_{side}_force_{a}"] for a in "xyz"])
                         for side in ("left", "right")),
            "com": jaw_points_si(np.array(ported.source.dynamic_body.com_mm)),
            "damping_force": -damping.translational_n_s_per_m * point_velocity}


def test_tmj_reaction_forces_balance_the_jaw_and_carry_the_protrusion_law_along_the_path(fmus, ported):
    """The TMJ outputs are constraint plus coordinate-law forces; the jaw damping acts besides them."""
    jaw = ported.source.dynamic_body
    gravity = np.array([0.0, -9.8, 0.0]) * jaw.mass_kg
    largest_law = largest_damping = 0.0
    for excitations in (OPENERS, RETRACTORS):
        run = _reaction_run(fmus, ported, excitations)
        total, com, tmj, q = run["total"], run["com"], run["tmj"], run["q"]
        acceleration = (com[2:] - 2 * com[1:-1] + com[:-2]) / STEP_S**2
        newton = jaw.mass_kg * acceleration - gravity - run["pulls"][1:-1] - run["damping_force"][1:-1]
        settled = slice(50, None)
        scale = np.max(np.linalg.norm(total, axis=1))
        assert scale > 1.0
        assert np.max(np.linalg.norm(newton[settled] - total[1:-1][settled], axis=1)) < 0.01 * scale
        slope = tmj.path.slope(q[:, 1])
        along_path = total[:, 0] + slope * total[:, 1]
        law = tmj.protrusion_law.generalized_force(q[:, 1], run["qdot"][:, 1])
        assert np.max(np.abs(along_path - law)) < 1e-9 * scale
        largest_law = max(largest_law, float(np.max(np.abs(law))))
        damping_along_path = run["damping_force"][:, 0] + slope * run["damping_force"][:, 1]
        largest_damping = max(largest_damping, float(np.max(np.abs(damping_along_path))))
    print(f"along the path: protrusion law up to {largest_law:.1f} N, jaw damping up to {largest_damping:.1f} N")
    assert largest_law > 1.0, "the retractors must drive the protrusion into its soft limit"
    assert largest_damping > 1.0, "the damping must matter for the exclusion to be tested"


@pytest.mark.parametrize("version", [2, 3])
def test_jaw_damping_parameters_default_to_the_models_and_act(kind_fmus, ported, version):
    from fmpy import read_model_description
    from fmpy.fmi1 import FMICallException

    starts = {v.name: float(v.start) for v in read_model_description(str(kind_fmus[version].path)).modelVariables
              if v.causality == "parameter"}
    assert starts["translational_damping"] == ported.source.damping_translational
    assert starts["rotational_damping"] == ported.source.damping_rotational
    damped, undamped = _Slave(kind_fmus, version, OPENERS, "damped"), _Slave(kind_fmus, version, OPENERS, "undamped")
    undamped.set({"translational_damping": 0.0, "rotational_damping": 0.0})
    openings = []
    for slave in (damped, undamped):
        slave.run(0.0, 0.05)
        openings.append(slave.get(["tmj_opening"])[0])
    print(f"tmj_opening after 50 ms: damped {openings[0]:.4f} rad, undamped {openings[1]:.4f} rad")
    assert openings[1] > 1.2 * openings[0] > 0.0, "without damping the openers open the jaw faster"
    for slave in (damped, undamped):
        slave.free()
    slave = _Slave(kind_fmus, version, {})
    with pytest.raises(FMICallException) as caught:
        slave.set({"rotational_damping": -1.0})
    assert caught.value.status == 3
    assert any("rotational_damping" in text and "rejected" in text for status, text in slave.messages)
    assert slave.get(["rotational_damping"])[0] == ported.source.damping_rotational
    slave.free(terminate=False)


def _jaw_and_fixed_mm(ported_muscle):
    m = ported_muscle.muscle
    return (m.insertion_mm, m.origin_mm) if m.insertion_body == "jaw" else (m.origin_mm, m.insertion_mm)


FIBER_DAMPING = 0.1  # OpenSim's default; the port's muscles have none


@pytest.fixture(scope="module")
def fibre_damped(ported, tmp_path_factory):
    """The ported model with fibre damping in every muscle, and its FMI 2 FMU."""
    from dataclasses import replace

    muscles = tuple(replace(m, millard=replace(m.millard, fiber_damping=FIBER_DAMPING)) for m in ported.muscles)
    model = replace(ported, muscles=muscles)
    return model, build_fmu(model, tmp_path_factory.mktemp("fibre") / "damped.fmu", 2)


@pytest.mark.parametrize("fibres", ["port", "fibre-damped"])
def test_incisor_and_muscle_forces_match_two_dof_tmj_and_millard_py(request, fmus, ported, fibres):
    from jawport.models.frames import point_to_si
    from jawport.muscles.millard import millard_muscle, tendon_force_n
    from jawport.porting.ported.tmj import two_dof_tmj_of

    model, build = (ported, fmus[2]) if fibres == "port" else request.getfixturevalue("fibre_damped")
    path = build.path
    muscles = [m.name for m in model.muscles]
    names = ["tmj_opening", "tmj_protrusion", "tmj_opening_speed", "tmj_protrusion_speed", *INCISOR,
             *(f"{m}_force" for m in muscles), *(f"{m}_activation" for m in muscles)]
    result = _simulate(path, {**OPENERS, "lat": 0.3, "rmt": 0.6}, outputs=names, stop_time=0.3, step=1e-2)
    tmj = two_dof_tmj_of(model.source)
    incisor_mm = model.source.marker("lowerincisor").position_mm
    worst_force = largest_damping = 0.0
    for row in result:
        q = np.array([row["tmj_opening"], row["tmj_protrusion"] * 1e3])
        qdot = np.array([row["tmj_opening_speed"], row["tmj_protrusion_speed"] * 1e3])
        expected = point_to_si(tmj.move_points(incisor_mm, *q))
        assert np.max(np.abs(expected - np.array([row[n] for n in INCISOR]))) < 1e-12
        for item in model.muscles:
            jaw_mm, fixed_mm = _jaw_and_fixed_mm(item)

            def length(qq):
                return np.linalg.norm(tmj.move_points(jaw_mm, *qq) - np.asarray(fixed_mm))

            gradient = [(length(q + d) - length(q - d)) / 2e-6 for d in np.eye(2) * 1e-6]
            arguments = (length(q), float(np.dot(gradient, qdot)), row[f"{item.name}_activation"])
            force = float(tendon_force_n(millard_muscle(item.millard), *arguments))
            undamped = float(tendon_force_n(millard_muscle(item.millard, fiber_damping=0.0), *arguments))
            scale = item.millard.max_isometric_force_n
            worst_force = max(worst_force, abs(force - row[f"{item.name}_force"]) / scale)
            largest_damping = max(largest_damping, abs(force - undamped) / scale)
    print(f"muscle forces vs millard.py ({fibres}): worst {worst_force:.2e} of the maximum isometric force; "
          f"fibre damping up to {largest_damping:.2e} of it")
    assert worst_force < 1e-6
    if fibres == "port":
        assert largest_damping == 0.0
    else:
        assert largest_damping > 1e-3, "the fibre damping must matter for the comparison to test it"


CURVE_PROBE = r"""
#include <stdio.h>
#include "jaw_model.h"
#include "jaw_curves.h"
int main(void)
{
    int curve;
    double x, value, slope;
    while (scanf("%d %lf", &curve, &x) == 2) {
        jm_curve_evaluate(&JM_DATA.curve[curve], x, &value, &slope);
        printf("%.17g %.17g\n", value, slope);
    }
    return 0;
}
"""


def test_c_curve_tables_match_millard_py_within_1e_10(unzipped, ported, tmp_path):
    from jawport.muscles.millard import curve_value_and_slope, millard_muscle

    probe = compile_probe(CURVE_PROBE, unzipped[2] / "sources", tmp_path / "probe")
    muscle = millard_muscle(ported.muscles[0].millard)
    curves = [muscle.active_curve, muscle.passive_curve, muscle.velocity_curve]
    rng = np.random.default_rng(6)
    rows, expected = [], []
    for index, curve in enumerate(curves):
        start, end = float(curve.x_start), float(curve.x_end)
        x = np.concatenate([rng.uniform(start, end, 4000), curve.control_x[:, 0], [end, start - 0.1, end + 0.2]])
        value, slope = curve_value_and_slope(curve, x)
        rows += [f"{index} {float(v)!r}" for v in x]
        expected.append(np.column_stack([value, slope]))
    table = run_probe(probe, "\n".join(rows))
    exact = np.concatenate(expected)
    value_error = np.max(np.abs(table[:, 0] - exact[:, 0]))
    slope_error = np.max(np.abs(table[:, 1] - exact[:, 1]))
    print(f"C curve tables vs millard.py: value {value_error:.2e}, slope {slope_error:.2e}")
    assert value_error < 1e-10
    assert slope_error < 1e-6


def test_analytic_jacobian_of_the_jaw_damping_matches_finite_differences(unzipped, ported, tmp_path):
    """The damping's share of d qdd / d (q, qd): the integrator's Jacobian with and without the jaw
    damping, against central differences of qdd, on the cubic and on its tangent extension."""
    from jawport.porting.ported.tmj import two_dof_tmj_of

    probe = two_dof_jacobian_probe(("parameters.translational_damping", "parameters.rotational_damping"),
                                   unzipped[2] / "sources", tmp_path / "probe")
    damping = two_dof_tmj_of(ported.source).jaw_damping
    dampings = ((damping.translational_n_s_per_m, damping.rotational_n_m_s_per_rad), (0.0, 0.0))
    worst = 0.0
    for share_analytic, share_numeric in two_dof_jacobian_shares(probe, dampings):
        assert np.max(np.abs(share_analytic)) > 100.0
        worst = max(worst, float(np.max(np.abs(share_analytic - share_numeric)) / np.max(np.abs(share_analytic))))
    print(f"jaw damping Jacobian vs central differences: worst {worst:.2e} of the largest entry")
    assert worst < 1e-5


def test_outputs_do_not_depend_on_reads_or_on_rewriting_unchanged_inputs(kind_fmus):
    every_step, rewriting, silent = (_Slave(kind_fmus, 2, OPENERS, name)
                                     for name in ("every", "rewriting", "silent"))
    all_inputs = {**{m: 0.0 for m in ("lat", "rat", "lmt", "rmt")}, **OPENERS}
    for k in range(300):
        if k == 100:
            for slave in (every_step, rewriting, silent):
                slave.set({"lat": 0.5})
                all_inputs["lat"] = 0.5
        rewriting.set(all_inputs)
        for slave in (every_step, rewriting, silent):
            slave.step(k * STEP_S, STEP_S)
        every_step.get(["tmj_left_force_x", "lat_force", *INCISOR])
        rewriting.get(["lat_activation"])
    final = [slave.get(["tmj_opening", "tmj_protrusion_speed", "lat_force", *INCISOR]) for slave in
             (every_step, rewriting, silent)]
    assert np.array_equal(final[0], final[1]) and np.array_equal(final[0], final[2])
    for slave in (every_step, rewriting, silent):
        slave.free()


# ---------------------------------------------------------------- other importers


def test_c_host_without_python_runs_one_second(unzipped, fmus, fmpy_runs, tmp_path):
    host = tmp_path / "jaw_host"
    source = Path(__file__).resolve().parents[1] / "benchmarks" / "c" / "jaw_host.c"
    subprocess.run(["gcc", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-O2", "-I", str(unzipped[2] / "sources"),
                    "-o", str(host), str(source), "-ldl"], check=True)
    linked = subprocess.run(["ldd", str(host)], capture_output=True, text=True, check=True).stdout
    assert "python" not in linked.lower()
    inputs, outputs = _references(fmus[2].path, OPENERS), _references(fmus[2].path, INCISOR)
    run = subprocess.run([str(host), str(_library(unzipped, fmus, 2)), fmus[2].guid, "1.0", str(STEP_S), "1",
                          inputs, outputs], capture_output=True, text=True, env={"PATH": "/usr/bin:/bin"}, check=True)
    rows = np.array([[float(v) for v in line.split()] for line in run.stdout.splitlines()])
    assert rows.shape == (1000, 4)
    assert rows[-1, 0] == pytest.approx(1.0)
    np.testing.assert_allclose(rows[:, 1:], _incisor(fmpy_runs[2])[1:], rtol=0, atol=1e-12)


def test_ecospy_importer_gets_the_same_outputs(fmus, fmpy_runs):
    if os.environ.get("CI"):
        import ecospy  # .ci/run installs it and libtbb12: a failed import there is a failure
    else:
        ecospy = pytest.importorskip("ecospy", reason="ecospy (pip) with Debian's libtbb12 is the second importer")
    structure = ecospy.EcosSimulationStructure()
    structure.add_model("jaw", str(fmus[2].path))
    structure.add_parameter_set("openers", {f"jaw::{name}": value for name, value in OPENERS.items()})
    with ecospy.EcosSimulation(structure=structure, step_size=STEP_S) as simulation:
        simulation.init(parameter_set="openers")
        trajectory = []
        for _ in range(1000):
            simulation.step()
            trajectory.append([simulation.get_real(f"jaw::{name}") for name in INCISOR])
        simulation.terminate()
    np.testing.assert_allclose(np.array(trajectory), _incisor(fmpy_runs[2])[1:], rtol=0, atol=1e-9)


# ---------------------------------------------------------------- abuse


class _Slave(FmuInstance):
    """One FMU instance through FMPy's low-level API, recording log messages: its start values
    set and initialized."""

    def __init__(self, fmus, version, start_values, name="jaw"):
        super().__init__(fmus[version], version, name)
        self.set(start_values)
        self.initialize()

    def incisor(self):
        return self.get(INCISOR)

    def run(self, start, stop):
        for k in range(round((stop - start) / STEP_S)):
            self.step(start + k * STEP_S, STEP_S)
        return self.incisor()

    def free(self, terminate=True):
        """Terminate (unless an error has already ended the run) and free the instance."""
        if terminate:
            self.fmu.terminate()
        super().free()


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_excitation_is_an_error_with_a_logged_message(kind_fmus, version, bad):
    from fmpy.fmi1 import FMICallException

    slave = _Slave(kind_fmus, version, {})
    with pytest.raises(FMICallException) as caught:
        slave.set({"lat": bad})
    assert caught.value.status == 3
    assert any(status == 3 and "excitation lat" in text and "non-finite" in text for status, text in slave.messages)
    assert slave.get(["lat"])[0] == 0.0
    slave.free(terminate=False)


@pytest.mark.parametrize("version", [2, 3])
def test_a_step_that_would_overflow_is_discarded_with_a_logged_message(kind_fmus, version):
    from fmpy.fmi1 import FMICallException

    slave = _Slave(kind_fmus, version, OPENERS)
    slave.run(0.0, 0.01)
    before = slave.get(["tmj_opening", "tmj_opening_speed"])
    slave.set({"external_force_y": 1e300})  # gravity 1e308 is refused when set (outside its declared range)
    with pytest.raises(FMICallException) as caught:
        slave.step(0.01, STEP_S)
    assert caught.value.status == 2
    assert any(status == 2 and "step discarded" in text for status, text in slave.messages)
    assert np.array_equal(slave.get(["tmj_opening", "tmj_opening_speed"]), before)
    slave.free()


@pytest.mark.parametrize("version", [2, 3])
def test_excitations_outside_unit_interval_are_clamped_with_a_warning(kind_fmus, version):
    """Outside their min 0 and max 1 the FMU handles the excitations itself, as FMI 2 and 3 allow."""
    slave = _Slave(kind_fmus, version, {"lip": 1.7, "rip": -0.3})
    assert list(slave.get(["lip", "rip"])) == [1.0, 0.0]
    warnings = [text for status, text in slave.messages if status == 1]
    assert any("lip = 1.7" in text and "clamped" in text for text in warnings)
    assert any("rip = -0.3" in text for text in warnings)
    clamped = slave.run(0.0, 0.1)
    reference = _Slave(kind_fmus, version, {"lip": 1.0, "rip": 0.0})
    assert np.array_equal(clamped, reference.run(0.0, 0.1))
    slave.free()
    reference.free()


@pytest.mark.parametrize("version", [2, 3])
def test_two_instances_in_one_process_are_identical(kind_fmus, version):
    first, second = _Slave(kind_fmus, version, OPENERS, "first"), _Slave(kind_fmus, version, OPENERS, "second")
    other = _Slave(kind_fmus, version, {"lat": 1.0, "rat": 1.0}, "other")
    for k in range(300):
        for slave in (first, other, second):
            slave.step(k * STEP_S, STEP_S)
        assert np.array_equal(first.incisor(), second.incisor())
    assert not np.array_equal(first.incisor(), other.incisor())
    for slave in (first, second, other):
        slave.free()


@pytest.mark.parametrize("version", [2, 3])
def test_restored_state_reproduces_the_continuation_exactly(kind_fmus, version):
    slave = _Slave(kind_fmus, version, OPENERS)
    slave.run(0.0, 0.2)
    state = slave.fmu.getFMUstate() if version == 2 else slave.fmu.getFMUState()
    serialize = slave.fmu.serializeFMUstate if version == 2 else slave.fmu.serializeFMUState
    blob = serialize(state)
    slave.set({"lat": 0.5})
    first = np.array([slave.run(0.2 + 0.05 * k, 0.25 + 0.05 * k) for k in range(4)])
    if version == 2:
        slave.fmu.setFMUstate(slave.fmu.deSerializeFMUstate(blob))
    else:
        slave.fmu.setFMUState(slave.fmu.deserializeFMUState(blob))
    assert slave.get(["lat"])[0] == 0.0
    slave.set({"lat": 0.5})
    again = np.array([slave.run(0.2 + 0.05 * k, 0.25 + 0.05 * k) for k in range(4)])
    assert np.array_equal(first, again)
    slave.free()


def test_fmu_build_command_writes_a_valid_fmi3_fmu(tmp_path, capsys):
    from fmpy.validation import validate_fmu

    output = tmp_path / "jaw.fmu"
    assert main(["fmu", "build", "--fmi", "3", "-o", str(output)]) == 0
    assert validate_fmu(str(output)) == []
    assert "FMI 3.0" in capsys.readouterr().out


def test_fmu_build_command_reports_a_missing_model_folder(tmp_path, capsys):
    assert main(["fmu", "build", str(tmp_path / "absent"), "-o", str(tmp_path / "x.fmu")]) == 2
    assert "expected a conversion folder, a .skel file or an ArtiSynth model folder" in capsys.readouterr().err
    assert not (tmp_path / "x.fmu").exists()
