"""The FMU's bite contact (``jawdemo``: the bite planes as a stiff one-sided law at two bite points).

The FMU of the ``jawdemo`` fit port (conftest.py's ``jawdemo_fit_port``, shared with
tests/test_artisynth_recordings.py) runs the stiffness recording's incisor load (+-4 N, first
2 s: the gravity drop, one closing peak on the bite planes, one opening peak) through FMPy and
follows the DART port of the same port within 0.2 mm (RMS and maximum), the figure issue 6
set for the FMU against the other engines; measured figures are pinned with their tolerance.
With ``bite_contact_stiffness`` 0 the jaw closes through the planes: the contact is live.
The contact's share of the analytic Jacobian is checked against central differences, and a
saloon-door FMU of a joint with the contact is refused.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fmu_probe import two_dof_jacobian_probe, two_dof_jacobian_shares, unzip_fmu

from jawport.ground.errors import ConversionError
from jawport.models import frames

WINDOW_S = 2.0
TOLERANCE_MM = 0.2
STIFFNESS = "bite_contact_stiffness"
# Closed-jaw states (opening rad, protrusion m, their rates): both bite points pressed into
# their planes (10 to 120 micrometres), at ICP, retruded and slightly protruded.
CLOSED_STATES = ((-0.002, 0.0, 0.4, 0.01), (-0.003, -0.0005, -0.6, 0.02), (-0.0015, 0.00005, 0.2, -0.01))


@pytest.fixture(scope="module")
def recording():
    from jawport.validation.artisynth_recordings import stiffness_recording

    return stiffness_recording()


@pytest.fixture(scope="module")
def dart_run(jawdemo_fit_port, recording):
    from jawport.validation.artisynth_recordings import dart_track

    return dart_track(jawdemo_fit_port, recording, WINDOW_S)


@pytest.fixture(scope="module")
def fmu_runs(jawdemo_fmus, jawdemo_fit_port, recording):
    """FMI version -> (with the contact, with stiffness 0) incisor tracks."""
    from jawport.validation.artisynth_recordings import fmu_track

    return {version: (fmu_track(build.path, jawdemo_fit_port, recording, WINDOW_S),
                      fmu_track(build.path, jawdemo_fit_port, recording, WINDOW_S, {STIFFNESS: 0.0}))
            for version, build in jawdemo_fmus.items()}


def test_the_parameters_hold_the_ported_bite_contact_in_si(jawdemo_fmus, jawdemo_fit_port, rest_length_fmus):
    from fmpy import read_model_description

    contact = jawdemo_fit_port.tmj.bite_contact
    for version in (2, 3):
        starts = {v.name: float(v.start) for v in read_model_description(str(jawdemo_fmus[version].path)).modelVariables
                  if v.name.startswith("bite_contact")}
        assert starts[STIFFNESS] == pytest.approx(contact.stiffness_n_per_mm2 * 1e6, rel=1e-15)
        normal = [starts[f"bite_contact_normal_{axis}"] for axis in "xyz"]
        np.testing.assert_allclose(normal, frames.vector_to_si(contact.normal), rtol=0, atol=1e-15)
        for which, point in zip(("first", "second"), contact.points_mm):
            at = [starts[f"bite_contact_{which}_point_{axis}"] for axis in "xyz"]
            np.testing.assert_allclose(at, frames.point_to_si(point), rtol=0, atol=1e-15)
        variables = read_model_description(str(rest_length_fmus[version].path)).modelVariables
        jawmodel = {v.name: float(v.start) for v in variables if v.name.startswith("bite_contact")}
        assert jawmodel[STIFFNESS] == 1e11 and set(jawmodel) == set(starts)  # jawmodel's teeth: 1e5 N/mm^2


def test_the_fmu_follows_the_dart_port_on_the_bite_planes(fmu_runs, dart_run):
    from jawport.validation.artisynth_recordings import compare_tracks

    figures = {}
    for version, (held, free) in fmu_runs.items():
        figures[version] = compare_tracks(held, dart_run), compare_tracks(free, dart_run)
        with_contact, without = figures[version]
        print(f"\nFMI {version} FMU vs DART port, jawdemo fit, first {WINDOW_S:g} s: with the bite contact "
              f"RMS {with_contact.rmse_mm:.4f} mm, max {with_contact.max_mm:.4f} mm at {with_contact.max_at_s:g} s; "
              f"stiffness 0: RMS {without.rmse_mm:.3f} mm, max {without.max_mm:.3f} mm")
    with_contact, without = figures[2]
    assert with_contact.samples == 200
    assert with_contact.rmse_mm < TOLERANCE_MM and with_contact.max_mm < TOLERANCE_MM
    assert with_contact.rmse_mm == pytest.approx(0.0221, abs=0.005)
    assert with_contact.max_mm == pytest.approx(0.0403, abs=0.01)
    assert without.rmse_mm > 10 * TOLERANCE_MM and without.max_mm == pytest.approx(7.83, abs=0.3)
    np.testing.assert_allclose(fmu_runs[3][0].displacement_mm, fmu_runs[2][0].displacement_mm, rtol=0, atol=1e-9)


def test_closing_presses_the_bite_points_into_their_planes_only_without_the_contact(fmu_runs, jawdemo_fit_port):
    """Under the closing load the incisor rises past ICP by a tenth of a millimetre with the contact,
    by millimetres without."""
    held, free = fmu_runs[2]
    rise = {name: float(np.max(track.displacement_mm[:, 2])) for name, track in (("held", held), ("free", free))}
    print(f"\nincisor rise above ICP under the closing load: {rise['held']:.3f} mm with the contact, "
          f"{rise['free']:.2f} mm without")
    assert 0.0 < rise["held"] < 0.2 < 1.0 < rise["free"]


def test_analytic_jacobian_of_the_bite_contact_matches_finite_differences(jawdemo_fmus, tmp_path):
    """The contact's share of d qdd / d (q, qd): the integrator's Jacobian at stiffness 2e9 N/m^2
    against stiffness 0, against central differences of qdd, with both points in contact."""
    sources = unzip_fmu(jawdemo_fmus[2].path, tmp_path / "fmu") / "sources"
    probe = two_dof_jacobian_probe(("parameters.bite.stiffness",), sources, tmp_path / "probe")
    worst = 0.0
    for share_analytic, share_numeric in two_dof_jacobian_shares(probe, ((2e9,), (0.0,)), CLOSED_STATES):
        assert np.max(np.abs(share_analytic)) > 1e4
        worst = max(worst, float(np.max(np.abs(share_analytic - share_numeric)) / np.max(np.abs(share_analytic))))
    print(f"bite contact Jacobian vs central differences: worst {worst:.2e} of the largest entry")
    assert worst < 1e-5


def test_the_tmj_reaction_leaves_the_bite_contact_out(jawdemo_fmus, jawdemo_fit_port, recording):
    """Along the articular path the TMJ outputs carry the protrusion law only (the constraint
    does no work there), while the bite contact, which acts from ground, pushes along it too."""
    import fmpy

    from jawport.fmu.forward import muscle_inputs
    from jawport.validation.artisynth_recordings import fmu_load_signal

    path = jawdemo_fmus[2].path
    names = ["tmj_opening", "tmj_protrusion", *(f"tmj_{side}_force_{a}" for side in ("left", "right") for a in "xy")]
    result = fmpy.simulate_fmu(str(path), stop_time=1.0, output_interval=1e-3,
                               input=fmu_load_signal(recording, 1.0, 1e-3, tuple(muscle_inputs(path))), output=names)
    tmj = jawdemo_fit_port.tmj
    protrusion_mm = result["tmj_protrusion"] / frames.MM_TO_M
    slope = tmj.path.slope(protrusion_mm)
    along = {axis: result[f"tmj_left_force_{axis}"] + result[f"tmj_right_force_{axis}"] for axis in "xy"}
    law = tmj.protrusion_law.generalized_force(protrusion_mm, 0.0)
    contact = np.array([tmj.contact_generalized_force_si(a, s)[1]
                        for a, s in zip(result["tmj_opening"], protrusion_mm)])
    print(f"\nalong the path: bite contact up to {np.max(np.abs(contact)):.2f} N, protrusion law up to "
          f"{np.max(np.abs(law)):.2f} N")
    assert np.max(np.abs(contact)) > 1.0, "the contact must push along the path for the exclusion to be tested"
    assert np.max(np.abs(along["x"] + slope * along["y"] - law)) < 1e-9 * np.max(np.abs(contact))


def test_a_saloon_door_port_of_jawdemo_is_refused_at_conversion(jawdemo_model, tmp_path, capsys):
    from jawport.cli import main
    from jawport.porting.ported.tmj import saloon_tmj_of

    with pytest.raises(ConversionError, match="the saloon-door TMJ has no bite contact, which the jawdemo"):
        saloon_tmj_of(jawdemo_model, "saloon")
    out = tmp_path / "out"
    assert main(["convert", "--artisynth", "jawdemo", "--tmj", "saloon-path", "-o", str(out)]) == 2
    assert "port it with the two-dof TMJ" in capsys.readouterr().err and not out.exists()


def test_a_saloon_door_fmu_of_a_joint_with_the_bite_contact_is_refused(jawdemo_model, jawdemo_fit_port, tmp_path):
    from jawport.fmu.build import build_fmu
    from jawport.joints.saloon import saloon_tmj
    from jawport.porting.ported.tmj import two_dof_tmj_of

    markers = [jawdemo_model.marker(name).position_mm for name in ("ltmj", "rtmj")]
    saloon = saloon_tmj(two_dof_tmj_of(jawdemo_model), *markers, "saloon")
    assert saloon.two_dof.bite_contact is not None
    with pytest.raises(ConversionError, match="the saloon FMU has no bite contact") as refused:
        build_fmu(dataclasses.replace(jawdemo_fit_port, tmj=saloon), tmp_path / "saloon.fmu", 2)
    assert "\n" not in str(refused.value) and not (tmp_path / "saloon.fmu").exists()


def test_driving_the_fmu_with_the_recording_gives_fmpy_every_input(jawdemo_fmus, jawdemo_fit_port, recording, capfd):
    """FMPy prints a warning for each input a signal leaves out: the excitations are held at 0."""
    from jawport.validation.artisynth_recordings import fmu_track

    fmu_track(jawdemo_fmus[2].path, jawdemo_fit_port, recording, 0.01)
    captured = capfd.readouterr()
    assert "missing input" not in captured.out + captured.err
