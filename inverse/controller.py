"""The inverse-dynamics loop: assemble the affine step, solve the QP, simulate forward.

Per step: read M, c and point Jacobians from DART, build (u0, Hu, l0, Hl) with one
factorisation, fill the QP parameters, solve, then advance DART with the chosen activations.
Static friction (ch. 4), mu*|N| with N from the previous step against the current point
velocity, is never an optimisation variable. By default it is a known external force of the
step, so the QP accounts for it (ArtiSynth's tracking controller likewise sees the external
force left on the jaw by the previous step); with ``solver_sees_it=False`` only the forward
step applies it (the QP's prediction then misses it and position feedback corrects the motion
later).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from jawport.ground.budget import WallTimeBudget
from jawport.inverse.muscles import MuscleSet
from jawport.inverse.plant import RigidBodyPlant
from jawport.inverse.qp import DEFAULT_SOLVER, ActivationQp, QpSizes, QpSolution, QpValues
from jawport.inverse.scenario import InverseScenario
from jawport.inverse.step import AffineStep, PlaneConstraints, affine_step, unilateral_step
from jawport.inverse.targets import check_scenario, force_goals, movement_position

SPEED_EPSILON_M_S = 1e-9
# How a step's end velocity moves the tracked point: p+ = p + h v+ (backward Euler: the
# controller's own step and the replica's) or p + h (v + v+) / 2 (a plant integrating the step
# continuously: the ports)
BACKWARD_EULER = "backward-euler"
TRAPEZOID = "trapezoid"
DISPLACEMENTS = (BACKWARD_EULER, TRAPEZOID)


class InverseWarning(UserWarning):
    """A target was not reached or the solver did not report an optimal solution."""


@dataclass(frozen=True)
class InverseResult:
    """Time series of one run (rows are the ends of the steps)."""

    scenario: str
    times_s: np.ndarray
    muscle_names: tuple[str, ...]
    activations: np.ndarray
    constraint_names: tuple[str, ...]
    constraint_forces_n: np.ndarray
    tracked_m: np.ndarray
    target_m: np.ndarray
    force_goal_names: tuple[str, ...]
    force_goals_n: np.ndarray
    statuses: tuple[str, ...]
    assembly_times_s: np.ndarray
    solve_times_s: np.ndarray
    plant: str = "affine"  # what moved the body: the QP's own affine prediction, or a named plant
    excitations: np.ndarray | None = None  # (steps, muscles): what a closed loop's plant received
    excitation_names: tuple[str, ...] = ()  # its muscles

    def activation(self, muscle: str) -> np.ndarray:
        return self.activations[:, self.muscle_names.index(muscle)]

    def force(self, constraint: str) -> np.ndarray:
        return self.constraint_forces_n[:, self.constraint_names.index(constraint)]


@dataclass(frozen=True)
class StepFrame:
    """One assembled step: the affine response and the data the QP and forward step need."""

    affine: AffineStep
    system: np.ndarray
    rhs: np.ndarray
    active_columns: np.ndarray
    rows: np.ndarray
    row_rhs: np.ndarray
    friction: np.ndarray


class InverseRun:
    """A scenario bound to a DART plant and a compiled QP."""

    def __init__(self, scenario: InverseScenario, solver: str = DEFAULT_SOLVER, displacement: str = BACKWARD_EULER,
                 reachable: bool = False):
        """``displacement``: how the step's end velocity moves the tracked point (:data:`DISPLACEMENTS`);
        ``reachable``: each step's values bound every muscle's activation to the range its plant can
        reach over the step (``QpValues.reachable_lower`` and ``reachable_upper``)."""
        if displacement not in DISPLACEMENTS:
            raise ValueError(f"unknown displacement rule {displacement!r}; expected one of {', '.join(DISPLACEMENTS)}")
        check_scenario(scenario)
        self.displacement = displacement
        self.scenario = scenario
        self.plant = RigidBodyPlant(scenario.body)
        self.muscles = MuscleSet(scenario.muscles, self.plant)
        self.constraints = PlaneConstraints(scenario.constraints, self.plant)
        self.force_rows = [scenario.constraint_names.index(f.constraint) for f in scenario.forces]
        self.lower = [(scenario.constraint_names.index(b.constraint), b.lower_n)
                      for b in scenario.bounds if b.lower_n is not None]
        self.upper = [(scenario.constraint_names.index(b.constraint), b.upper_n)
                      for b in scenario.bounds if b.upper_n is not None]
        self.track_offset = self.plant.offset(scenario.movement.point_m) if scenario.movement else None
        self.excitation_map = scenario.excitation_map()
        sizes = QpSizes(len(scenario.control_names), 3 if scenario.movement else 0, len(self.force_rows),
                        len(self.lower), len(self.upper))
        self.qp = ActivationQp(sizes, precondition_matrix(scenario), solver,
                               muscle_map=self.excitation_map if reachable else None)
        self.normal_forces_n = np.zeros(len(scenario.constraints))
        self.time_s = 0.0

    def assemble(self) -> StepFrame:
        h = self.scenario.step_s
        state = self.plant.state()
        frame = self.muscles.frame(state.velocities)
        system = state.mass_matrix + h * (frame.damping_matrix + self._body_damping())
        seen, unseen = self._friction_forces(state.velocities)
        external = frame.passive_forces - state.bias_forces + seen
        rhs = state.mass_matrix @ state.velocities + h * external
        rows = self.constraints.rows()
        row_rhs = -self.scenario.constraint_stabilisation * self.constraints.errors() / h
        columns = frame.active_columns @ self.excitation_map
        affine = affine_step(system, rhs, columns, rows, row_rhs, h, h * unseen)
        return StepFrame(affine, system, rhs, columns, rows, row_rhs, h * unseen)

    def _body_damping(self) -> np.ndarray:
        body = self.scenario.body
        point = np.zeros(3) if body.damping_point_m is None else self.plant.offset(body.damping_point_m)
        linear = self.plant.point_jacobian(point)
        angular = self.plant.angular_jacobian()
        return (body.damping_translational_n_s_per_m * linear.T @ linear
                + body.damping_rotational_n_m_s * angular.T @ angular)

    def _friction_forces(self, velocities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Generalized friction forces (seen by the QP, applied only in the forward step)."""
        seen, unseen = np.zeros(6), np.zeros(6)
        names = self.scenario.constraint_names
        for friction in self.scenario.friction:
            k = names.index(friction.constraint)
            offset = self.constraints.offsets[k]
            jacobian = self.plant.point_jacobian(offset)
            velocity = jacobian @ velocities
            normal = self.constraints.normals[k]
            sliding = velocity - normal * (normal @ velocity)
            speed = np.linalg.norm(sliding)
            if speed > SPEED_EPSILON_M_S:
                force = -friction.coefficient * abs(self.normal_forces_n[k]) * sliding / speed
                if friction.solver_sees_it:
                    seen += jacobian.T @ force
                else:
                    unseen += jacobian.T @ force
        return seen, unseen

    def qp_values(self, step: StepFrame) -> QpValues:
        s, h, a = self.scenario, self.scenario.step_s, step.affine
        movement_matrix, movement_offset = _normalised(s, *self._movement_rows(a))
        force_weights = np.sqrt([f.weight for f in s.forces])
        goals = force_goals(s, self.time_s + h)
        force_matrix, force_offset = _normalised(
            s, a.impulse_matrix[self.force_rows], a.impulses0[self.force_rows] - h * goals)
        lower_rows = [k for k, _ in self.lower]
        upper_rows = [k for k, _ in self.upper]
        n = len(s.control_names)
        w = np.asarray(s.regularisation.l2_per_muscle or np.ones(n), dtype=float)
        trace = float(w.sum()) if s.normalise_terms else 1.0
        return QpValues(
            movement_matrix=movement_matrix,
            movement_offset=movement_offset,
            force_matrix=force_weights[:, None] * force_matrix,
            force_offset=force_weights * force_offset,
            l2_sqrt_weights=np.sqrt(s.regularisation.l2 * w / trace),
            l1_weights=s.regularisation.l1 / trace * np.ones(n),
            lower_matrix=a.impulse_matrix[lower_rows] / h,
            lower_offset=a.impulses0[lower_rows] / h - np.array([v for _, v in self.lower]),
            upper_matrix=a.impulse_matrix[upper_rows] / h,
            upper_offset=a.impulses0[upper_rows] / h - np.array([v for _, v in self.upper]),
        )

    def _movement_rows(self, a: AffineStep):
        target = self.scenario.movement
        if target is None:
            return np.zeros((0, len(self.scenario.muscles))), np.zeros(0)
        h = self.scenario.step_s
        assert self.track_offset is not None
        jacobian = self.plant.point_jacobian(self.track_offset)
        now, ahead = movement_position(self.scenario, self.time_s), movement_position(self.scenario, self.time_s + h)
        goal_velocity = (ahead - now) / h
        position, gain = self.plant.point_position(self.track_offset), target.position_gain_per_s
        scale = target.velocity_scale * np.sqrt(target.weight)
        if self.displacement == TRAPEZOID:
            # the end-of-step error (v+ - v_d) + K (p+ - p_d(t + h)) with p+ = p + h (v + v+) / 2
            factor = 1.0 + 0.5 * gain * h
            offset = gain * (position + 0.5 * h * jacobian @ self.plant.velocities() - ahead) - goal_velocity
            return (scale * factor * jacobian @ a.velocity_matrix,
                    scale * (factor * jacobian @ a.velocities0 + offset))
        goal_velocity = goal_velocity + gain * (now - position)
        return scale * jacobian @ a.velocity_matrix, scale * (jacobian @ a.velocities0 - goal_velocity)

    def advance(self, step: StepFrame, activations: np.ndarray) -> np.ndarray:
        """Simulate the step forward with the chosen activations; returns the normal forces."""
        h = self.scenario.step_s
        if self.constraints.unilateral.any():
            rhs = step.rhs + h * step.active_columns @ activations + step.friction
            velocities, impulses = unilateral_step(step.system, rhs, step.rows, step.row_rhs,
                                                   self.constraints.unilateral)
        else:
            velocities = step.affine.velocities0 + step.affine.velocity_matrix @ activations
            impulses = step.affine.impulses0 + step.affine.impulse_matrix @ activations
            if step.friction.any():
                velocities = velocities + step.affine.extra_velocities
                impulses = impulses + step.affine.extra_impulses
        self.plant.advance(velocities, h)
        self.time_s += h
        self.normal_forces_n = impulses / h
        return self.normal_forces_n


def _normalised(scenario: InverseScenario, matrix: np.ndarray, offset: np.ndarray):
    """Divide a least-squares term by the Frobenius norm of its matrix when asked to."""
    norm = np.linalg.norm(matrix)
    if not scenario.normalise_terms or norm == 0.0:
        return matrix, offset
    return matrix / norm, offset / norm


def precondition_matrix(scenario: InverseScenario) -> np.ndarray:
    names = scenario.control_names
    matrix = np.zeros((len(scenario.preconditions), len(names)))
    for row, precondition in enumerate(scenario.preconditions):
        for name, coefficient in precondition.coefficients:
            matrix[row, names.index(name)] = coefficient
    return matrix


def run_inverse(scenario: InverseScenario, solver: str = DEFAULT_SOLVER) -> InverseResult:
    """Run a whole scenario; warns (InverseWarning) when targets are missed."""
    run = InverseRun(scenario, solver)
    steps = int(round(scenario.duration_s / scenario.step_s))
    budget = WallTimeBudget("inverse")
    rows = []
    for index in range(steps):
        rows.append(_one_step(run))
        budget.check((index + 1) * scenario.step_s)
    result = collect_result(run, rows)
    warn_if_missed(result, scenario)
    return result


@dataclass(frozen=True)
class TimedStep:
    """One advanced step of a run: what was assembled and solved, and the wall time of each part."""

    step: StepFrame
    values: QpValues
    solution: QpSolution
    normal_forces_n: np.ndarray
    assembly_s: float
    solve_s: float


def timed_step(run: InverseRun) -> TimedStep:
    """Assemble, solve and advance ``run`` by one step, timing assembly and the QP solve."""
    start = time.perf_counter()
    step = run.assemble()
    values = run.qp_values(step)
    assembled = time.perf_counter()
    solution = run.qp.solve(values)
    solved = time.perf_counter()
    forces = run.advance(step, solution.activations)
    return TimedStep(step, values, solution, forces, assembled - start, solved - assembled)


def _one_step(run: InverseRun) -> dict:
    timed = timed_step(run)
    solution = timed.solution
    tracked = run.plant.point_position(run.track_offset) if run.track_offset is not None else np.zeros(3)
    target = movement_position(run.scenario, run.time_s) if run.track_offset is not None else np.zeros(3)
    return {"time": run.time_s, "activations": solution.activations, "forces": timed.normal_forces_n,
            "tracked": tracked, "target": target, "goals": force_goals(run.scenario, run.time_s),
            "status": solution.status, "slack": solution.bound_slack,
            "assembly": timed.assembly_s, "solve": timed.solve_s}


def collect_result(run: InverseRun, rows: list[dict], plant: str = "affine") -> InverseResult:
    s = run.scenario

    def stack(key):
        return np.array([r[key] for r in rows])

    return InverseResult(
        scenario=s.name, times_s=stack("time"), muscle_names=s.control_names,
        activations=stack("activations"), constraint_names=s.constraint_names,
        constraint_forces_n=stack("forces"), tracked_m=stack("tracked"), target_m=stack("target"),
        force_goal_names=tuple(f.constraint for f in s.forces),
        force_goals_n=stack("goals").reshape(len(rows), len(s.forces)),
        statuses=tuple(r["status"] for r in rows),
        assembly_times_s=stack("assembly"), solve_times_s=stack("solve"), plant=plant,
        excitations=stack("excitations") if rows and "excitations" in rows[0] else None,
        excitation_names=s.muscle_names if rows and "excitations" in rows[0] else (),
    )


def warn_if_missed(result: InverseResult, scenario: InverseScenario) -> None:
    bad = sorted({s for s in result.statuses if s not in ("optimal",)})
    if bad:
        warnings.warn(f"{scenario.name}: solver status {', '.join(bad)} in some steps; "
                      "the best activations found were used", InverseWarning, stacklevel=3)
    for k, name in enumerate(result.force_goal_names):
        achieved = result.force(name)
        goal = result.force_goals_n[:, k]
        miss = np.abs(achieved - goal)
        worst = int(np.argmax(miss))
        if miss[worst] > max(1.0, 0.05 * abs(goal[worst])):
            warnings.warn(
                f"{scenario.name}: force target on {name!r} not reached: {achieved[worst]:.1f} N "
                f"instead of {goal[worst]:.1f} N at t={result.times_s[worst]:.3f} s "
                "(beyond what the muscles can produce, or traded against other terms)", InverseWarning, stacklevel=3)
    for bound in scenario.bounds:
        force = result.force(bound.constraint)
        low = -np.inf if bound.lower_n is None else bound.lower_n
        high = np.inf if bound.upper_n is None else bound.upper_n
        if np.any(force < low - 1e-3) or np.any(force > high + 1e-3):
            warnings.warn(f"{scenario.name}: force bound on {bound.constraint!r} violated "
                          f"(range {force.min():.2f}..{force.max():.2f} N)", InverseWarning, stacklevel=3)
