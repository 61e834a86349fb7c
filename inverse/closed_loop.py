"""The jaw QP in closed loop on a forward plant (:mod:`~.plants`).

Each step the controller's rigid body is put where the plant's jaw is (pose and velocity, the
plant's own state), the backward-Euler step affine in the exciters is assembled on it and the
QP solved (:class:`~.controller.InverseRun`). The muscles' net excitations (the sum of
their exciters', clipped to [0, 1]) are the activations the QP's model needs over the step; the
plant turns them into the excitations whose mean activation over the step they are, through its
own activation dynamics (Millard's first-order law in the ports, none in the replica). A plant
with activation dynamics bounds each muscle's activation in the QP to the mean it can reach over
the step from its present activation (excitation 0 to 1), as CMC bounds its controls: a muscle
that cannot relax within the step is not asked to, and the QP meets the target with the others.
The plant then integrates the step with its own dynamics:
its muscles (Millard activation dynamics and tendons in the ports, Peck in the replica), TMJ,
limits, damping and contacts. The tracked point is read from the plant after the step. The
reaction forces reported are the controller's prediction for the step (the plant's own TMJ
forces are its ``simulate`` output's business).

The controller's model is what :func:`~.controller.run_inverse` steps by itself ("affine"
plant): there the body moves exactly as the QP predicted, so its tracking error measures how
well the QP meets its own model; here it measures the loop on another engine's dynamics.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from jawport.ground.errors import ModelError
from jawport.inverse.controller import InverseResult, InverseRun, collect_result, warn_if_missed
from jawport.inverse.qp import DEFAULT_SOLVER, ActivationQp, QpSolution, QpValues
from jawport.inverse.scenario import InverseScenario
from jawport.inverse.targets import force_goals, movement_position
from jawport.muscles.millard import excitation_for_mean_activation, mean_activation_range

AFFINE = "affine"
AFFINE_LABEL = "the QP's own affine prediction (no forward simulation)"


def plant_order(scenario: InverseScenario, plant_muscles) -> np.ndarray:
    """For each of the plant's muscles, its row in the scenario's muscles."""
    names = scenario.muscle_names
    missing = sorted(set(names) ^ set(plant_muscles))
    if missing:
        raise ModelError(f"the plant's muscles differ from the controller's: {', '.join(missing)}")
    return np.array([names.index(name) for name in plant_muscles], dtype=int)


def sync_body(run: InverseRun, plant) -> None:
    """The controller's body at the plant's jaw motion."""
    motion = plant.motion()
    run.plant.set_motion(motion.rotation, motion.translation_m, motion.angular_velocity_rad_s,
                         motion.origin_velocity_m_s)


def net_excitations(run: InverseRun, controls: np.ndarray) -> np.ndarray:
    """Each muscle's excitation: the sum of its exciters', within [0, 1]."""
    return np.clip(run.excitation_map @ controls, 0.0, 1.0)


def plant_excitations(plant, activations: np.ndarray, step_s: float) -> np.ndarray:
    """The excitations whose mean activation over the step is ``activations`` under the plant's
    activation law (Millard's first-order dynamics), or ``activations`` when it has none."""
    if plant.activation_law is None:
        return np.asarray(activations, dtype=float)
    return excitation_for_mean_activation(activations, plant.activations(), *plant.activation_law, step_s)  # type: ignore[call-arg]  # a 3-tuple; mypy spreads *Any over every remaining parameter


def reachable_values(values: QpValues, plant, order: np.ndarray, step_s: float) -> QpValues:
    """``values`` with each muscle's activation bounded to the mean its plant can reach over the
    step (excitation 0 to 1 under its activation law), in the controller's muscle order; as they
    are for a plant whose excitation is its activation."""
    if plant.activation_law is None:
        return values
    lowest, highest = mean_activation_range(plant.activations(), *plant.activation_law, step_s)  # type: ignore[call-arg]  # a 3-tuple; mypy spreads *Any over every remaining parameter
    lower, upper = np.empty(len(order)), np.empty(len(order))
    lower[order], upper[order] = lowest, highest
    return dataclasses.replace(values, reachable_lower=lower, reachable_upper=upper)


def solve_within_reach(qp: ActivationQp, values: QpValues) -> QpSolution:
    """The QP's solution within each muscle's reachable range; where no exciters meet every
    muscle's lowest reachable activation at once (an exciter shared by muscles that deactivate
    from far apart), within the highest only: the plant then holds more activation than asked."""
    solution = qp.solve(values)
    if values.reachable_lower.size and "infeasible" in solution.status:
        return qp.solve(dataclasses.replace(values, reachable_lower=np.zeros_like(values.reachable_lower)))
    return solution


def closed_loop_step(run: InverseRun, plant, order: np.ndarray) -> dict:
    """One step: solve on the plant's state, advance the plant, read it back (the row keeps the
    step's QP values, which the solver benchmark solves again)."""
    h = run.scenario.step_s
    began = time.perf_counter()
    step = run.assemble()
    values = reachable_values(run.qp_values(step), plant, order, h)
    assembled = time.perf_counter()
    solution = solve_within_reach(run.qp, values)
    solved = time.perf_counter()
    excitations = plant_excitations(plant, net_excitations(run, solution.activations)[order], h)
    plant.advance(excitations, h)
    run.time_s += h
    affine = step.affine
    run.normal_forces_n = (affine.impulses0 + affine.impulse_matrix @ solution.activations) / h
    sync_body(run, plant)
    s = run.scenario
    received = np.empty(len(order))
    received[order] = excitations
    assert run.track_offset is not None  # closed_loop refuses a scenario without a movement target
    return {"time": run.time_s, "activations": solution.activations, "forces": run.normal_forces_n,
            "excitations": received,
            "tracked": run.plant.point_position(run.track_offset), "target": movement_position(s, run.time_s),
            "goals": force_goals(s, run.time_s), "status": solution.status, "slack": solution.bound_slack,
            "assembly": assembled - began, "solve": solved - assembled, "values": values}


def with_plant_muscles(scenario: InverseScenario, plant) -> InverseScenario:
    """The scenario with the controller modelling the plant's muscles (a port's Millard
    muscles), where the plant names them; else as it is (the replica's Peck muscles)."""
    if plant.muscles is None:
        return scenario
    by_name = {m.name: m for m in plant.muscles}
    plant_order(scenario, tuple(by_name))
    return dataclasses.replace(scenario, muscles=tuple(by_name[name] for name in scenario.muscle_names))


def closed_loop_run(scenario: InverseScenario, plant, solver: str = DEFAULT_SOLVER) -> tuple[InverseRun, np.ndarray]:
    """The controller of ``scenario`` bound to ``plant`` (its muscles, its displacement rule, its
    state), and the plant's muscle order."""
    if scenario.movement is None:
        raise ModelError(f"{scenario.name}: a closed loop needs a movement target")
    scenario = with_plant_muscles(scenario, plant)
    run = InverseRun(scenario, solver, plant.displacement, reachable=plant.activation_law is not None)
    order = plant_order(scenario, plant.muscle_names)
    sync_body(run, plant)
    return run, order


def run_closed_loop(scenario: InverseScenario, plant, solver: str = DEFAULT_SOLVER) -> InverseResult:
    """The whole scenario with ``plant`` integrating; warns (InverseWarning) when targets are missed."""
    run, order = closed_loop_run(scenario, plant, solver)
    steps = int(round(scenario.duration_s / scenario.step_s))
    rows = [closed_loop_step(run, plant, order) for _ in range(steps)]
    result = collect_result(run, rows, plant.name)
    warn_if_missed(result, run.scenario)
    return result
