"""The external point force on the jaw: inputs external_force_x/y/z at the jaw point
external_force_point_x/y/z (default the lower incisor), in the dynamics and the analytic Jacobian.

The FMU and the OpenSim port come from the same conversion (``jawport convert`` and
``jawport fmu build`` port the model the same way); the load ramps to -5 N vertical at the
lower incisor and back, as an FMU input through ``fmpy.simulate_fmu`` and as an OpenSim
``PrescribedForce`` (``MarkerLoad``). Tolerance: incisor path RMSE < 0.2 mm (issue 6's figure
for the FMU against the other engines).
"""

from __future__ import annotations

import subprocess
import zipfile

import numpy as np
import pytest

from jawport.cli import main

RAMP_TIMES_S = (0.0, 0.5, 1.0)
RAMP_FORCE_Y_N = (0.0, -5.0, 0.0)
DURATION_S = 1.5
STEP_S = 1e-3
REPORT_STEP_S = 0.005
INCISOR = ("lowerincisor_x", "lowerincisor_y", "lowerincisor_z")


@pytest.fixture(scope="module")
def conversion(converted_folder, tmp_path_factory):
    """The .osim of ``jawport convert`` and the FMUs (FMI 2 and 3) ``jawport fmu build`` makes of it."""
    folder = tmp_path_factory.mktemp("fmus")
    fmus = {}
    for version in (2, 3):
        fmus[version] = folder / f"jaw{version}.fmu"
        assert main(["fmu", "build", str(converted_folder), "--fmi", str(version), "-o", str(fmus[version])]) == 0
    return converted_folder / "hannam2008.osim", fmus


def _ramp_signal():
    """The load as FMPy input samples: linear between them, held after the last."""
    times = (*RAMP_TIMES_S, DURATION_S)
    forces = (*RAMP_FORCE_Y_N, RAMP_FORCE_Y_N[-1])
    return np.array(list(zip(times, forces)), dtype=[("time", np.float64), ("external_force_y", np.float64)])


def _simulate(path, signal=None, start_values=None, outputs=INCISOR):
    import fmpy

    return fmpy.simulate_fmu(str(path), stop_time=DURATION_S, step_size=STEP_S, output_interval=STEP_S,
                             input=signal, start_values=start_values or {}, output=list(outputs))


def _incisor(result) -> np.ndarray:
    return np.column_stack([result[name] for name in INCISOR])


def _opensim_incisor(osim_path) -> np.ndarray:
    import opensim  # noqa: F401 - a test dependency

    from jawport.porting.engines.opensim import MarkerLoad, simulate_constant_excitations

    load = MarkerLoad("lowerincisor", RAMP_TIMES_S, tuple((0.0, f, 0.0) for f in RAMP_FORCE_Y_N))
    run = simulate_constant_excitations(osim_path, {}, DURATION_S, report_step_s=REPORT_STEP_S, load=load)
    return run.markers_m["lowerincisor"]


def test_incisor_under_a_vertical_ramp_load_follows_the_opensim_port(conversion):
    osim, fmus = conversion
    loaded = {version: _incisor(_simulate(path, _ramp_signal())) for version, path in fmus.items()}
    unloaded = _incisor(_simulate(fmus[2]))
    reference = _opensim_incisor(osim)
    sampled = loaded[2][::round(REPORT_STEP_S / STEP_S)]
    assert sampled.shape == reference.shape
    error_mm = np.linalg.norm(sampled - reference, axis=1) * 1e3
    rmse, largest = float(np.sqrt(np.mean(error_mm**2))), float(error_mm.max())
    effect_mm = float(np.max(np.linalg.norm(loaded[2] - unloaded, axis=1)) * 1e3)
    print(f"ramp to -5 N at the incisor: FMU vs OpenSim incisor RMSE {rmse:.2e} mm, max {largest:.2e} mm; "
          f"the load moves the incisor up to {effect_mm:.2f} mm")
    assert effect_mm > 1.0, "the load must move the jaw for the comparison to mean something"
    assert rmse < 0.2
    assert np.max(np.abs(loaded[2] - loaded[3])) < 1e-12


def test_the_force_point_defaults_to_the_lower_incisor_marker(conversion):
    from fmpy import read_model_description

    _, fmus = conversion
    for path in fmus.values():
        starts = {v.name: float(v.start) for v in read_model_description(str(path)).modelVariables
                  if v.name.startswith("external_force")}
        first = _incisor(_simulate(path))[0]
        point = [starts[f"external_force_point_{axis}"] for axis in "xyz"]
        np.testing.assert_allclose(point, first, rtol=0, atol=1e-15)
        assert [starts[f"external_force_{axis}"] for axis in "xyz"] == [0.0, 0.0, 0.0]


def test_a_force_along_the_intercondylar_axis_goes_to_the_joint_only(conversion):
    """F_z cannot move the two-DOF jaw: the path is unchanged and the TMJ outputs carry -F_z."""
    _, fmus = conversion
    names = (*INCISOR, *(f"tmj_{side}_force_{axis}" for side in ("left", "right") for axis in "xyz"))
    free = _simulate(fmus[2], outputs=names)
    pushed = _simulate(fmus[2], start_values={"external_force_z": 7.0}, outputs=names)
    assert np.array_equal(_incisor(free), _incisor(pushed))

    def total(result, axis):
        return result[f"tmj_left_force_{axis}"] + result[f"tmj_right_force_{axis}"]

    for axis in "xy":
        assert np.max(np.abs(total(pushed, axis) - total(free, axis))) < 1e-9
    assert np.max(np.abs(total(pushed, "z") - total(free, "z") + 7.0)) < 1e-12


JACOBIAN_PROBE = r"""
#include <stdio.h>
#include "jaw_model.c"
int main(void)
{
    jm_model model;
    jm_evaluation ev;
    double q[2], qd[2], activation[JM_MUSCLE_COUNT];
    int i;
    jm_model_reset(&model);
    for (i = 0; i < JM_MUSCLE_COUNT; i++) activation[i] = model.state.excitation[i] = 0.5;
    while (scanf("%lf %lf %lf %lf %lf %lf", &q[0], &q[1], &qd[0], &qd[1], &model.state.external_force[0],
                 &model.state.external_force[1]) == 6) {
        evaluate(&model.constants, &model.state, q, qd, activation, &ev);
        printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", ev.qdd[0], ev.qdd[1],
               ev.damping[0][0], ev.damping[0][1], ev.damping[1][0], ev.damping[1][1],
               ev.stiffness[0][0], ev.stiffness[0][1], ev.stiffness[1][0], ev.stiffness[1][1]);
    }
    return 0;
}
"""


def test_analytic_jacobian_of_the_external_force_matches_finite_differences(conversion, tmp_path):
    """The force's share of d qdd / d (q, qd): the integrator's Jacobian with and without the
    force, against central differences of qdd, on the cubic and on its tangent extension."""
    _, fmus = conversion
    with zipfile.ZipFile(fmus[2]) as archive:
        archive.extractall(tmp_path / "fmu")
    sources = tmp_path / "fmu" / "sources"
    (tmp_path / "probe.c").write_text(JACOBIAN_PROBE)
    probe = tmp_path / "probe"
    subprocess.run(["gcc", "-std=c99", "-O2", "-I", str(sources), "-o", str(probe), str(tmp_path / "probe.c"),
                    str(sources / "jaw_constants.c"), "-lm"], check=True)
    forces = ((30.0, -40.0), (0.0, 0.0))
    states = [np.array(s) for s in ((0.2, 0.005, 1.5, 0.03), (0.35, 0.014, -2.0, 0.05), (-0.05, -0.001, 0.7, -0.02))]
    steps = np.array([1e-6, 1e-8, 1e-5, 1e-7])
    rows = []
    for state in states:
        for force in forces:
            rows.append((state, force))
            for k in range(4):
                for sign in (1.0, -1.0):
                    rows.append((state + sign * steps[k] * np.eye(4)[k], force))
    text = "\n".join(" ".join(repr(float(v)) for v in (*state, *force)) for state, force in rows)
    run = subprocess.run([str(probe)], input=text, capture_output=True, text=True, check=True)
    table = np.array([[float(v) for v in line.split()] for line in run.stdout.splitlines()]).reshape(len(states), 2, 9, 10)
    worst = 0.0
    for blocks in table:
        analytic = [np.hstack([b[0, 6:].reshape(2, 2), b[0, 2:6].reshape(2, 2)]) for b in blocks]
        numeric = [np.column_stack([(b[1 + 2 * k, :2] - b[2 + 2 * k, :2]) / (2 * steps[k]) for k in range(4)])
                   for b in blocks]
        share_analytic, share_numeric = analytic[0] - analytic[1], numeric[0] - numeric[1]
        assert np.max(np.abs(share_analytic)) > 100.0
        worst = max(worst, float(np.max(np.abs(share_analytic - share_numeric)) / np.max(np.abs(share_analytic))))
    print(f"external force Jacobian vs central differences: worst {worst:.2e} of the largest entry")
    assert worst < 1e-5
