"""The external point force on the jaw: inputs external_force_x/y/z at the jaw point
external_force_point_x/y/z (default the lower incisor), in the dynamics and the analytic Jacobian.

The FMU and the OpenSim port come from the same conversion (``jawport convert`` and
``jawport fmu build`` port the model the same way); the load ramps to -5 N vertical at the
lower incisor and back, as an FMU input through ``fmpy.simulate_fmu`` and as an OpenSim
``PrescribedForce`` (``MarkerLoad``). Tolerance: incisor path RMSE < 0.2 mm (issue 6's figure
for the FMU against the other engines).
"""

from __future__ import annotations

import numpy as np
import pytest
from fmu_probe import two_dof_jacobian_probe, two_dof_jacobian_shares, unzip_fmu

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


def test_analytic_jacobian_of_the_external_force_matches_finite_differences(conversion, tmp_path):
    """The force's share of d qdd / d (q, qd): the integrator's Jacobian with and without the
    force, against central differences of qdd, on the cubic and on its tangent extension."""
    _, fmus = conversion
    sources = unzip_fmu(fmus[2], tmp_path / "fmu") / "sources"
    probe = two_dof_jacobian_probe(("external_force[0]", "external_force[1]"), sources, tmp_path / "probe")
    forces = ((30.0, -40.0), (0.0, 0.0))
    worst = 0.0
    for share_analytic, share_numeric in two_dof_jacobian_shares(probe, forces):
        assert np.max(np.abs(share_analytic)) > 100.0
        worst = max(worst, float(np.max(np.abs(share_analytic - share_numeric)) / np.max(np.abs(share_analytic))))
    print(f"external force Jacobian vs central differences: worst {worst:.2e} of the largest entry")
    assert worst < 1e-5
