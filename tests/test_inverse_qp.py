"""The per-step QP: DPP, one compilation per run, bounds, preconditions, bad targets."""

from __future__ import annotations

import dataclasses
import warnings

import cvxpy  # noqa: F401 - a test dependency: its absence fails the run
import daqp  # noqa: F401 - a test dependency: its absence fails the run
import dartpy  # noqa: F401 - a test dependency: its absence fails the run
import numpy as np
import pytest
from cvxpy.reductions.solvers.solving_chain import SolvingChain  # noqa: E402

from jawport.ground.errors import ModelError  # noqa: E402
from jawport.inverse.controller import InverseRun, InverseWarning, run_inverse  # noqa: E402
from jawport.inverse.qp import COMPILED_SOLVERS  # noqa: E402
from jawport.inverse.scenario import (  # noqa: E402
    ForceBound,
    ForceTarget,
    LinearPrecondition,
    MovementTarget,
)
from jawport.inverse.studies.toy import toy_scenario  # noqa: E402


def short_toy(**changes):
    return dataclasses.replace(toy_scenario(step_s=0.01), duration_s=0.5, **changes)


def test_problem_is_dpp():
    assert InverseRun(short_toy()).qp.is_dpp()


def test_problem_is_compiled_once_per_run(monkeypatch):
    calls = []
    original = SolvingChain.apply

    def counting(self, problem, verbose=False):
        calls.append(problem)
        return original(self, problem, verbose)

    monkeypatch.setattr(SolvingChain, "apply", counting)
    result = run_inverse(short_toy())
    assert len(result.times_s) == 50
    assert len(calls) == 1


def test_clarabel_gives_the_same_activations_as_osqp():
    osqp = run_inverse(short_toy(), solver="OSQP")
    clarabel = run_inverse(short_toy(), solver="CLARABEL")
    np.testing.assert_allclose(osqp.activations, clarabel.activations, atol=2e-3)


def bounded_toy_run(solver: str = "OSQP") -> InverseRun:
    """A toy run whose QP has every kind of term: movement, force goal, force bounds (slack)."""
    return InverseRun(short_toy(bounds=(ForceBound("plane", 0.0, 30.0),)), solver=solver)


def test_parameter_map_gives_cvxpy_s_own_problem_data():
    from jawport.inverse.compiled_qp import parameter_vector

    qp = bounded_toy_run().qp
    layout, parameter_map = qp.compiled.map.layout, qp.compiled.map
    for seed in range(3):
        rng = np.random.default_rng(seed)
        for parameter in qp.problem.parameters():
            value = rng.normal(size=parameter.shape)
            parameter.value = np.abs(value) if parameter.is_nonneg() else value
        vector = parameter_vector(qp.problem)
        data, _, _ = qp.problem.get_problem_data("OSQP", solver_opts=qp._options())
        np.testing.assert_allclose(parameter_map.base + parameter_map.matrix @ vector, layout.flatten(data),
                                   rtol=0, atol=1e-12)


@pytest.mark.parametrize("solver", ["OSQP", "DAQP"])
def test_a_compiled_solver_solves_as_cvxpy_solves_the_same_problem(solver):
    run = bounded_toy_run(solver)
    for _ in range(20):
        step = run.assemble()
        values = run.qp_values(step)
        found = run.qp.solve(values)
        run.qp.problem.solve(solver=solver, **run.qp._options())
        assert found.status == "optimal"
        np.testing.assert_allclose(found.activations, np.clip(run.qp.activations.value, 0, 1), atol=1e-6)
        assert found.bound_slack == pytest.approx(float(np.sum(run.qp.slack.value)), abs=1e-6)
        run.advance(step, found.activations)


def test_unreachable_force_returns_best_solution_with_warning():
    scenario = short_toy(forces=(ForceTarget("plane", lambda t: 500.0, weight=100.0),))
    with pytest.warns(InverseWarning, match="not reached"):
        result = run_inverse(scenario)
    assert set(result.statuses) <= {"optimal", "optimal_inaccurate"}
    # the best the muscles can do: both pushing muscles saturated
    assert result.activation("muscle3")[-1] == pytest.approx(1.0, abs=1e-3)
    assert result.activation("muscle6")[-1] == pytest.approx(1.0, abs=1e-3)
    assert 50.0 < result.force("plane")[-1] < 500.0


def test_upper_force_bound_caps_the_reaction_force():
    scenario = dataclasses.replace(toy_scenario(step_s=0.01), bounds=(ForceBound("plane", 0.0, 30.0),))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)
        result = run_inverse(scenario)
    force = result.force("plane")
    assert force.max() <= 30.0 + 1e-3
    assert force.max() > 29.0
    assert force.min() >= -1e-3


def test_compressive_bound_keeps_a_pulling_goal_at_zero():
    scenario = short_toy(forces=(ForceTarget("plane", lambda t: -20.0, weight=100.0),),
                         bounds=(ForceBound("plane", lower_n=0.0),))
    with pytest.warns(InverseWarning, match="not reached"):
        result = run_inverse(scenario)
    assert result.force("plane").min() >= -1e-3


def test_unreachable_bound_gives_best_solution_and_warning():
    scenario = short_toy(forces=(), bounds=(ForceBound("plane", lower_n=500.0),))
    with pytest.warns(InverseWarning, match="bound"):
        result = run_inverse(scenario)
    assert result.activation("muscle3")[-1] == pytest.approx(1.0, abs=1e-3)


def test_precondition_ties_activations_exactly():
    scenario = short_toy(preconditions=(LinearPrecondition((("muscle3", 1.0), ("muscle6", -2.0))),))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)
        result = run_inverse(scenario)
    np.testing.assert_allclose(result.activation("muscle3"), 2.0 * result.activation("muscle6"), atol=1e-6)
    assert result.activation("muscle3")[-1] > 0.05


def test_nan_movement_target_is_a_model_error():
    scenario = short_toy(movement=MovementTarget((0.0, 0.0, 0.0), lambda t: np.array([0.0, np.nan, 0.0])))
    with pytest.raises(ModelError, match="not finite"):
        run_inverse(scenario)


def test_movement_target_with_two_coordinates_is_a_model_error():
    scenario = short_toy(movement=MovementTarget((0.0, 0.0, 0.0), lambda t: np.zeros(2)))
    with pytest.raises(ModelError, match="3 coordinates"):
        run_inverse(scenario)


def test_force_target_with_a_vector_goal_is_a_model_error():
    scenario = short_toy(forces=(ForceTarget("plane", lambda t: np.array([1.0, 2.0])),))
    with pytest.raises(ModelError, match="one value"):
        run_inverse(scenario)


def test_nan_force_target_is_a_model_error():
    scenario = short_toy(forces=(ForceTarget("plane", lambda t: float("nan")),))
    with pytest.raises(ModelError, match="not finite"):
        run_inverse(scenario)


def test_force_target_on_unknown_constraint_is_a_model_error():
    scenario = short_toy(forces=(ForceTarget("floor", lambda t: 1.0),))
    with pytest.raises(ModelError, match="unknown constraint 'floor'"):
        run_inverse(scenario)


def pull_off_the_plane(unilateral: bool):
    """Forward steps with muscles 4 (-y) and 5 (+z) fully on: they pull along the normal."""
    base = short_toy()
    plane = dataclasses.replace(base.constraints[0], unilateral=unilateral)
    run = InverseRun(dataclasses.replace(base, constraints=(plane,)))
    activations = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 0.0])
    forces = [run.advance(run.assemble(), activations)[0] for _ in range(10)]
    normal = np.array([0.0, -1.0, 1.0]) / np.sqrt(2.0)
    return np.array(forces), run.plant.point_position(np.zeros(3)) @ normal


def test_unilateral_plane_lets_the_body_leave_and_never_pulls():
    forces, distance = pull_off_the_plane(unilateral=True)
    assert np.all(forces == 0.0)
    assert distance > 0.01


def test_bilateral_plane_holds_the_body_by_pulling():
    forces, distance = pull_off_the_plane(unilateral=False)
    assert forces.max() < -50.0
    assert abs(distance) < 1e-6


def reachable_qp(solver: str):
    """Two exciters, three muscles: the first exciter drives two of them, the second the third; the
    goal asks their sum to be 1."""
    from jawport.inverse.qp import ActivationQp, QpSizes, QpValues

    muscle_map = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    qp = ActivationQp(QpSizes(2, 1, 0, 0, 0), np.zeros((0, 2)), solver, muscle_map=muscle_map)
    empty = np.zeros((0, 2))
    values = QpValues(np.ones((1, 2)), np.array([-1.0]), empty, np.zeros(0), np.full(2, 1e-3), np.zeros(2),
                      empty, np.zeros(0), empty, np.zeros(0))
    return qp, values


@pytest.mark.parametrize("solver", COMPILED_SOLVERS)
def test_each_muscles_reachable_range_bounds_the_qp(solver):
    qp, values = reachable_qp(solver)
    free = qp.solve(dataclasses.replace(values, reachable_lower=np.zeros(3), reachable_upper=np.ones(3)))
    np.testing.assert_allclose(free.activations, [0.5, 0.5], atol=1e-4)
    bounded = qp.solve(dataclasses.replace(values, reachable_lower=np.array([0.1, 0.0, 0.0]),
                                           reachable_upper=np.array([0.2, 0.3, 1.0])))
    assert bounded.status == "optimal"
    np.testing.assert_allclose(bounded.activations, [0.2, 0.8], atol=1e-4)


@pytest.mark.parametrize("solver", COMPILED_SOLVERS)
def test_where_no_exciters_meet_every_lowest_reachable_activation_only_the_highest_bound(solver):
    from jawport.inverse.closed_loop import solve_within_reach

    qp, values = reachable_qp(solver)
    clashing = dataclasses.replace(values, reachable_lower=np.array([0.5, 0.0, 0.0]),
                                   reachable_upper=np.array([0.6, 0.3, 1.0]))
    assert "infeasible" in qp.solve(clashing).status
    solution = solve_within_reach(qp, clashing)
    assert solution.status == "optimal"
    np.testing.assert_allclose(solution.activations, [0.3, 0.7], atol=1e-4)


def test_a_registered_solve_method_is_fed_the_steps_values():
    qp, values = reachable_qp("CLARABEL")
    bounded = dataclasses.replace(values, reachable_lower=np.array([0.1, 0.0, 0.0]),
                                  reachable_upper=np.array([0.2, 0.3, 1.0]))
    calls = []

    def clarabel_with_a_record(problem, **settings):
        calls.append(settings)
        return problem.solve(solver="CLARABEL")

    qp.problem.register_solve("RECORDED", clarabel_with_a_record)
    solution = qp.solve_with("RECORDED", bounded, tol_gap_abs=1e-10)
    assert calls == [{"tol_gap_abs": 1e-10}] and solution.status == "optimal"
    np.testing.assert_allclose(solution.activations, [0.2, 0.8], atol=1e-4)
