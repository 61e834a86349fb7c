"""The force-length fit porting method against the thesis workflow, and its parameters in OpenSim."""

from __future__ import annotations

import numpy as np
import pytest

from jawport.muscles import millard
from jawport.porting.methods import fit as muscle_fit
from jawport.porting.methods.thesis import port_thesis_workflow


@pytest.fixture(scope="module")
def lengths(model):
    return muscle_fit.muscle_lengths_mm(model)


@pytest.fixture(scope="module")
def thesis(model):
    return port_thesis_workflow(model, None)


@pytest.fixture(scope="module")
def fitted(fit_port):
    return fit_port


@pytest.fixture(scope="module")
def report(model, fitted, thesis):
    rows = muscle_fit.fit_report(model, fitted, thesis)
    print("\nfit (all passive-curve properties) vs thesis workflow: force-length RMS error / max "
          "force over the range of motion (%):")
    print(muscle_fit.format_fit_report(rows))
    return rows


@pytest.fixture(scope="module")
def strains_only_report(model, thesis):
    rows = muscle_fit.fit_report(model, muscle_fit.port_fit(model, fit_passive_stiffness=False), thesis)
    print("\nfit (passive strains only) vs thesis workflow (%):")
    print(muscle_fit.format_fit_report(rows))
    return rows


def test_muscle_lengths_cover_the_rest_length_and_vary_with_the_pose(model, lengths):
    for muscle in model.muscles:
        samples = lengths[muscle.name]
        assert samples.shape == (muscle_fit.OPENING_SAMPLES * muscle_fit.PROTRUSION_SAMPLES,)
        assert samples.min() <= muscle.rest_length_mm <= samples.max()
        assert samples.max() - samples.min() > 1.0


def test_fit_error_is_below_the_thesis_workflow_for_every_muscle(report):
    assert len(report) == 24
    for row in report:
        assert row.fit_error.rms_fraction < row.thesis_error.rms_fraction, row.muscle


def test_fit_active_and_passive_errors_are_each_below_the_thesis_workflow(report):
    for row in report:
        assert row.fit_error.active_rms_n < row.thesis_error.active_rms_n, row.muscle
        assert row.fit_error.passive_rms_n <= row.thesis_error.passive_rms_n, row.muscle


def test_strains_only_fit_is_also_below_the_thesis_workflow(strains_only_report):
    for row in strains_only_report:
        assert row.fit_error.rms_fraction < row.thesis_error.rms_fraction, row.muscle


def test_fitting_the_passive_stiffness_lowers_the_passive_error(report, strains_only_report):
    for full, strains in zip(report, strains_only_report):
        assert full.fit_error.passive_rms_n <= strains.fit_error.passive_rms_n, full.muscle


def test_fitted_parameters_are_physically_valid(fitted, lengths):
    assert fitted.porting_method == "fit"
    for item in fitted.muscles:
        p, rest = item.millard, item.muscle.rest_length_mm
        assert p.optimal_fiber_length_mm > 0
        assert 0 < p.tendon_slack_length_mm < rest
        assert (lengths[item.name] - p.tendon_slack_length_mm).min() > 0, item.name
        assert p.max_isometric_force_n == item.muscle.peck.max_force_n
        assert p.pennation_deg == item.muscle.pennation_deg
        span = p.passive_strain_at_one_norm_force - p.passive_strain_at_zero_force
        assert span > 0
        assert p.passive_stiffness_at_low_force < 1 / span < p.passive_stiffness_at_one_norm_force
        assert 0 <= p.passive_curviness <= 1
        assert not millard.fiber_state(millard.millard_muscle(p), rest, 0.0).clamped, item.name


def test_fit_is_deterministic(model, fitted, lengths):
    for name in ("lat", "lsp", "lgh"):
        again = muscle_fit.fit_muscle(model.muscle(name), lengths[name])
        assert again == fitted.muscle(name).millard


def test_fitted_passive_curves_evaluate_in_opensim_over_their_whole_domain(fitted):
    import opensim
    for item in fitted.muscles[::2]:
        p = item.millard
        theirs = opensim.FiberForceLengthCurve(
            p.passive_strain_at_zero_force, p.passive_strain_at_one_norm_force,
            p.passive_stiffness_at_low_force, p.passive_stiffness_at_one_norm_force, p.passive_curviness)
        xs = np.linspace(1 + p.passive_strain_at_zero_force, 1 + p.passive_strain_at_one_norm_force, 400)
        reference = np.array([theirs.calcValue(float(x)) for x in xs])
        ours = millard.curve_value(millard.millard_muscle(p).passive_curve, xs)
        np.testing.assert_allclose(ours, reference, rtol=1e-6, atol=1e-12)


def test_fitted_muscle_force_in_opensim_equals_jawport(fitted, lengths):
    import opensim  # noqa: F401
    from test_millard import opensim_tendon_force, slider_model

    for name in ("lat", "lmp", "lad"):
        p = fitted.muscle(name).millard
        slider = slider_model(p)
        for length in np.quantile(lengths[name], [0.0, 0.5, 1.0]):
            for activation in (0.0, 1.0):
                ours = float(millard.tendon_force_n(millard.millard_muscle(p), length, 0.0, activation))
                reference = opensim_tendon_force(slider, float(length), 0.0, activation)
                assert reference == pytest.approx(ours, rel=1e-9, abs=1e-12)


def test_opensim_evaluates_passive_curves_at_the_fit_bounds():
    """The fit may reach its strain bounds; OpenSim must evaluate such curves everywhere."""
    import opensim
    rng = np.random.default_rng(7)
    low, high = muscle_fit.STRAIN_AT_ONE_BOUNDS[True]
    for strain_at_one in (low, 1.5, high):
        for _ in range(5):
            span = rng.uniform(0.05, min(strain_at_one + 0.5, muscle_fit.STRAIN_SPAN_BOUNDS[True][1]))
            p = dict(passive_strain_at_zero_force=strain_at_one - span, passive_strain_at_one_norm_force=strain_at_one,
                     passive_stiffness_at_low_force=rng.uniform(*muscle_fit.LOW_STIFFNESS_BOUNDS) / span,
                     passive_stiffness_at_one_norm_force=rng.uniform(*muscle_fit.ISO_STIFFNESS_BOUNDS) / span,
                     passive_curviness=rng.uniform(0.0, 1.0))
            theirs = opensim.FiberForceLengthCurve(*p.values())
            for x in np.linspace(0.5, 2.0 + strain_at_one, 300):
                assert np.isfinite(theirs.calcValue(float(x)))
                assert np.isfinite(theirs.calcDerivative(float(x), 1))
                assert np.isfinite(theirs.calcIntegral(float(x)))
