"""jawport.muscles.millard against OpenSim 4.6 itself: curves, rigid-tendon muscle force, activation."""

from __future__ import annotations

import math

import numpy as np
import opensim
import pytest

from jawport.models.ported import MillardParameters
from jawport.muscles import millard

CURVE_TOLERANCE = 1e-6
MUSCLE_TOLERANCE = 0.01

def appendix_a_parameters() -> list[MillardParameters]:
    """The thesis's Appendix A muscles (models/thesis_appendix_a.csv), in file order, with
    OpenSim's default fibre damping (the slider models keep OpenSim's default)."""
    from jawport.porting.formats.muscle_table import read_thesis_appendix_a

    return [MillardParameters(max_isometric_force_n=row.max_force_n,
                              optimal_fiber_length_mm=row.opensim_ofl_mm,
                              tendon_slack_length_mm=row.tendon_slack_mm,
                              pennation_deg=row.pennation_deg,
                              fiber_damping=millard.DEFAULT_FIBER_DAMPING)
            for row in read_thesis_appendix_a().values()]


def appendix_a_names() -> list[str]:
    from jawport.porting.formats.muscle_table import read_thesis_appendix_a

    return list(read_thesis_appendix_a())


def relative_error(ours, reference, floor):
    ours, reference = np.asarray(ours), np.asarray(reference)
    return np.abs(ours - reference) / np.maximum(np.abs(reference), floor)


def opensim_values(curve, xs):
    return np.array([curve.calcValue(float(x)) for x in xs])


def opensim_slopes(curve, xs):
    return np.array([curve.calcDerivative(float(x), 1) for x in xs])


def assert_curve_matches(ours, theirs, xs):
    value, slope = millard.curve_value_and_slope(ours, xs)
    value_error = relative_error(value, opensim_values(theirs, xs), 1e-3)
    slope_error = relative_error(slope, opensim_slopes(theirs, xs), 1e-3)
    print(f"max relative error: value {value_error.max():.2e}, slope {slope_error.max():.2e}")
    assert value_error.max() < CURVE_TOLERANCE
    assert slope_error.max() < CURVE_TOLERANCE


def test_active_force_length_curve_equals_opensim_default():
    xs = np.linspace(0.2, 2.2, 2001)
    assert_curve_matches(millard.active_force_length_curve(), opensim.ActiveForceLengthCurve(), xs)


def test_active_force_length_curve_with_zero_minimum_equals_opensim():
    xs = np.linspace(0.2, 2.2, 2001)
    ours = millard.active_force_length_curve(millard.ActiveForceLengthParameters(minimum_value=0.0))
    theirs = opensim.ActiveForceLengthCurve(0.47 - 0.0259, 0.73, 1.8123, 0.8616, 0.0)
    assert_curve_matches(ours, theirs, xs)


def test_fiber_force_length_curve_equals_opensim_default():
    xs = np.linspace(0.8, 2.0, 2001)
    assert_curve_matches(millard.fiber_force_length_curve(), opensim.FiberForceLengthCurve(), xs)


@pytest.mark.parametrize("strains", [(0.0, 0.3), (0.1, 1.5), (-0.1, 4.5)])
def test_fiber_force_length_curve_with_other_strains_equals_opensim(strains):
    theirs = opensim.FiberForceLengthCurve()
    theirs.setCurveStrains(*strains)
    ours = millard.fiber_force_length_curve(millard.FiberForceLengthParameters(*strains))
    xs = np.linspace(0.8, 1.2 + strains[1], 2001)
    assert_curve_matches(ours, theirs, xs)


@pytest.mark.parametrize("properties", [(0.05, 0.6, 0.3, 4.0, 0.5), (-0.1, 1.5, 0.0075, 40.0, 1.0),
                                        (0.05, 1.2, 0.04, 3.0, 0.0)])
def test_fiber_force_length_curve_with_explicit_stiffness_equals_opensim(properties):
    theirs = opensim.FiberForceLengthCurve(*properties)
    ours = millard.fiber_force_length_curve(millard.FiberForceLengthParameters(*properties))
    assert_curve_matches(ours, theirs, np.linspace(0.8, 2.0 + properties[1], 2001))


def test_force_velocity_curve_equals_opensim_default():
    xs = np.linspace(-1.3, 1.3, 2001)
    assert_curve_matches(millard.force_velocity_curve(), opensim.ForceVelocityCurve(), xs)


def test_stacked_curves_evaluate_like_single_curves():
    strains = [(0.0, 0.7), (0.1, 1.5), (-0.05, 3.0)]
    singles = [millard.fiber_force_length_curve(millard.FiberForceLengthParameters(*s)) for s in strains]
    xs = np.random.default_rng(3).uniform(0.8, 3.0, size=(50, 3))
    stacked = millard.curve_value(millard.stack_curves(singles), xs)
    for column, curve in enumerate(singles):
        np.testing.assert_array_equal(stacked[:, column], millard.curve_value(curve, xs[:, column]))


def test_curves_of_different_segment_counts_stack_to_the_same_bits():
    singles = [millard.active_force_length_curve(), millard.fiber_force_length_curve(),
               millard.force_velocity_curve()]
    assert len({c.control_x.shape[-2] for c in singles}) == 3
    joined = millard.stack_curves(singles)
    xs = np.random.default_rng(4).uniform(-1.5, 2.5, size=(400, 3))
    values, slopes = millard.curve_value_and_slope(joined, xs)
    for column, curve in enumerate(singles):
        value, slope = millard.curve_value_and_slope(curve, xs[:, column])
        np.testing.assert_array_equal(values[:, column], value)
        np.testing.assert_array_equal(slopes[:, column], slope)


def test_one_call_with_two_activations_gives_the_forces_of_two_calls():
    muscle = millard.millard_muscles([MillardParameters(100.0 + 20 * k, 30.0, 25.0 + 2 * k, 10.0 * k)
                                      for k in range(4)])
    lengths = muscle.tendon_slack_length_mm + muscle.optimal_fiber_length_mm * np.array([0.4, 0.9, 1.2, 1.7])
    speeds = np.array([-40.0, 0.0, 25.0, 300.0])
    both = millard.tendon_force_n(muscle, lengths, speeds, np.array([[0.0], [1.0]]))
    np.testing.assert_array_equal(both[0], millard.tendon_force_n(muscle, lengths, speeds, 0.0))
    np.testing.assert_array_equal(both[1], millard.tendon_force_n(muscle, lengths, speeds, 1.0))


def slider_model(parameters: MillardParameters):
    """A one-DOF OpenSim model: a Millard muscle from ground to a body on a slider along x."""
    model = opensim.Model()
    model.setGravity(opensim.Vec3(0))
    body = opensim.Body("slider", 1.0, opensim.Vec3(0), opensim.Inertia(1))
    model.addBody(body)
    joint = opensim.SliderJoint("slide", model.getGround(), opensim.Vec3(0), opensim.Vec3(0),
                                body, opensim.Vec3(0), opensim.Vec3(0))
    model.addJoint(joint)
    muscle = opensim.Millard2012EquilibriumMuscle(
        "muscle", parameters.max_isometric_force_n, parameters.optimal_fiber_length_mm / 1000,
        parameters.tendon_slack_length_mm / 1000, math.radians(parameters.pennation_deg))
    muscle.set_ignore_tendon_compliance(True)
    muscle.set_minimum_activation(parameters.minimum_activation)
    muscle.setMaxContractionVelocity(parameters.max_contraction_velocity)
    passive = opensim.FiberForceLengthCurve()
    passive.setCurveStrains(parameters.passive_strain_at_zero_force,
                            parameters.passive_strain_at_one_norm_force)
    if parameters.passive_curviness is not None:
        passive.setOptionalProperties(parameters.passive_stiffness_at_low_force,
                                      parameters.passive_stiffness_at_one_norm_force,
                                      parameters.passive_curviness)
    muscle.setFiberForceLengthCurve(passive)
    muscle.addNewPathPoint("origin", model.getGround(), opensim.Vec3(0))
    muscle.addNewPathPoint("insertion", body, opensim.Vec3(0))
    model.addForce(muscle)
    state = model.initSystem()
    return model, muscle, joint.getCoordinate(), state


@pytest.fixture(scope="module")
def slider_models():
    return [slider_model(p) for p in appendix_a_parameters()]


def opensim_tendon_force(slider, length_mm, speed_mm_s, activation):
    model, muscle, coordinate, state = slider
    coordinate.setValue(state, length_mm / 1000)
    coordinate.setSpeedValue(state, speed_mm_s / 1000)
    muscle.setActivation(state, activation)
    model.realizeDynamics(state)
    return muscle.getTendonForce(state)


def random_states(count: int, seed: int = 2026):
    """(muscle index, length mm, lengthening speed mm/s, activation) spread over the curves."""
    rng = np.random.default_rng(seed)
    params = appendix_a_parameters()
    for _ in range(count):
        index = int(rng.integers(len(params)))
        p = params[index]
        length = p.tendon_slack_length_mm + p.optimal_fiber_length_mm * rng.uniform(0.5, 1.7)
        speed = p.optimal_fiber_length_mm * p.max_contraction_velocity * rng.uniform(-1.05, 1.05)
        yield index, length, speed, float(rng.uniform(0.0, 1.0))


def test_opensim_slider_uses_default_damping_with_rigid_tendon(slider_models):
    _, muscle, _, _ = slider_models[0]
    assert muscle.get_fiber_damping() == pytest.approx(millard.DEFAULT_FIBER_DAMPING)
    assert muscle.getActiveForceLengthCurve().getMinValue() == 0.0


def test_millard_muscle_force_at_20_random_states_equals_opensim(slider_models):
    params, names = appendix_a_parameters(), appendix_a_names()
    errors = []
    for index, length, speed, activation in random_states(20):
        reference = opensim_tendon_force(slider_models[index], length, speed, activation)
        ours = float(millard.tendon_force_n(millard.millard_muscle(params[index]), length, speed, activation))
        errors.append(relative_error(ours, reference, 1e-6))
        print(f"{names[index]:>3} L={length:8.3f} mm V={speed:9.2f} mm/s a={activation:.3f} "
              f"OpenSim {reference:10.5f} N  jawport {ours:10.5f} N")
    print(f"max relative error {max(errors):.2e}")
    assert max(errors) < MUSCLE_TOLERANCE
    assert max(errors) < 1e-9


def test_millard_force_parts_include_damping_and_pennation(slider_models):
    p = appendix_a_parameters()[0]
    muscle = millard.millard_muscle(p)
    length = p.tendon_slack_length_mm + 1.2 * p.optimal_fiber_length_mm
    forces = millard.muscle_forces(muscle, length, 100.0, 0.5)
    state = millard.fiber_state(muscle, length, 100.0)
    assert forces.damping_n > 0
    assert float(forces.tendon_n) == pytest.approx(float(forces.fiber_n * state.cos_pennation), rel=1e-12)
    reference = opensim_tendon_force(slider_models[0], length, 100.0, 0.5)
    assert float(forces.tendon_n) == pytest.approx(reference, rel=1e-9)
    undamped = millard.tendon_force_n(millard.millard_muscle(p, fiber_damping=0.0), length, 100.0, 0.5)
    assert abs(float(undamped) - reference) > 0.5 * float(forces.damping_n * state.cos_pennation)


def test_fibre_damping_is_taken_from_the_parameters_and_is_zero_by_default():
    import dataclasses

    p = appendix_a_parameters()[0]
    assert MillardParameters(p.max_isometric_force_n, p.optimal_fiber_length_mm, p.tendon_slack_length_mm,
                             p.pennation_deg).fiber_damping == 0.0
    assert float(millard.millard_muscle(dataclasses.replace(p, fiber_damping=0.0)).fiber_damping) == 0.0
    assert float(millard.millard_muscle(p).fiber_damping) == pytest.approx(millard.DEFAULT_FIBER_DAMPING)
    assert float(millard.millard_muscle(p, fiber_damping=0.3).fiber_damping) == pytest.approx(0.3)
    stacked = millard.millard_muscles([p, dataclasses.replace(p, fiber_damping=0.0)])
    np.testing.assert_array_equal(stacked.fiber_damping, [millard.DEFAULT_FIBER_DAMPING, 0.0])


def test_stacked_muscles_give_the_single_muscle_forces():
    params = appendix_a_parameters()
    stacked = millard.millard_muscles(params)
    lengths = np.array([p.tendon_slack_length_mm + 1.1 * p.optimal_fiber_length_mm for p in params])
    speeds = np.linspace(-200.0, 200.0, len(params))
    forces = millard.tendon_force_n(stacked, lengths, speeds, 0.7)
    singles = [float(millard.tendon_force_n(millard.millard_muscle(p), length, v, 0.7))
               for p, length, v in zip(params, lengths, speeds)]
    np.testing.assert_allclose(forces, singles, rtol=1e-14)


def test_activation_derivative_equals_opensim_first_order_model():
    model = opensim.MuscleFirstOrderActivationDynamicModel()
    model.set_minimum_activation(0.0)
    model.finalizeFromProperties()
    rng = np.random.default_rng(7)
    excitations, activations = rng.uniform(0, 1, 50), rng.uniform(-0.1, 1.1, 50)
    reference = [model.calcDerivative(float(a), float(u)) for u, a in zip(excitations, activations)]
    ours = millard.activation_derivative(excitations, activations)
    np.testing.assert_allclose(ours, reference, rtol=1e-12)


def test_the_reachable_mean_activation_is_that_of_excitations_zero_and_one_held_over_the_step():
    """The range bounds the closed loop's QP: its ends are the means of excitations 0 and 1, and the
    inverse rule maps them back to 0 and 1; a fine integration of the law with the time constant
    frozen at the step's start gives the same means."""
    activations, h = np.array([0.0, 0.05, 0.3, 0.9, 1.0]), 0.005
    lowest, highest = millard.mean_activation_range(activations, 0.01, 0.04, 0.0, h)
    for excitation, mean in ((0.0, lowest), (1.0, highest)):
        scale = 0.5 + 1.5 * activations
        tau = 0.01 * scale if excitation == 1.0 else 0.04 / scale
        s = np.linspace(0.0, h, 20001)[:, None]
        path = excitation + (activations - excitation) * np.exp(-s / tau)
        np.testing.assert_allclose(mean, np.trapezoid(path, s, axis=0) / h, atol=1e-12)
        np.testing.assert_allclose(millard.excitation_for_mean_activation(mean, activations, 0.01, 0.04, 0.0, h),
                                   excitation, atol=1e-12)
    assert np.all(lowest <= activations) and np.all(highest >= activations)
    assert lowest[2] == pytest.approx(0.2829, abs=1e-4) and highest[2] == pytest.approx(0.4557, abs=1e-4)


@pytest.mark.parametrize("make", [millard.active_force_length_curve, millard.fiber_force_length_curve,
                                  millard.force_velocity_curve])
def test_the_tabulated_bracket_gives_the_bisections_parameter_bit_for_bit(make):
    curve = make()
    assert curve.bracket_rises
    x = np.random.default_rng(1).uniform(curve.x_start, curve.x_end, 20000)
    # the knots and the tabulated grid values themselves, where a comparison could tip
    x = np.clip(np.concatenate([x, curve.control_x[..., 0].ravel(), curve.bracket_x.ravel()]),
                curve.x_start, curve.x_end)
    power_x, _, bracket_x = millard._segment_rows(curve, x)
    np.testing.assert_array_equal(millard.bezier_parameter(x, power_x, bracket_x),
                                  millard.bezier_parameter(x, power_x))
