"""The QP on an OpenSim model: assemble the affine step from OpenSim, solve, let OpenSim simulate.

Per step h from the plant's state (q, u, t), with M, the bias c - f, B = R diag(F), G and the
constraint errors read from OpenSim (:mod:`jawport.inverse.opensim.plant`), the constrained
backward-Euler step of :func:`jawport.inverse.step.affine_step` gives the end-of-step speeds
and constraint impulses affine in the activations. The same :class:`ActivationQp` as the jaw's
then weighs

* a coordinate goal (rows of u+ against the goal speeds) and/or a station goal (J u+ against
  the goal velocity of a body point), each with position feedback;
* reaction-force targets on one-row constraints, in OpenSim's multiplier (its sign:
  M udot + G^T lambda = f; the jaw's impulses l are -h lambda);
* L2/L1 regularisation, within each muscle's own [min control, max control].

Forward runs hand the tensions a_i F_i to OpenSim's Manager for the step and read the plant's
multipliers after it; ``prescribed`` runs set each motion frame's state instead (the problem
of OpenSim's Static Optimization) and read the multipliers at it.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from jawport.ground.errors import ModelError, SolverError
from jawport.inverse.controller import InverseWarning
from jawport.inverse.opensim.model_builder import build_model
from jawport.inverse.opensim.motion import (
    CoordinateTrajectory,
    check_coordinates,
    coordinate_trajectory,
    read_motion,
)
from jawport.inverse.opensim.plant import NOTHING, OpenSimPlant
from jawport.inverse.opensim.scenario import OpenSimScenario
from jawport.inverse.qp import DEFAULT_SOLVER, ActivationQp, QpSizes, QpSolution, QpValues
from jawport.inverse.step import AffineStep, affine_step

# OSQP's tolerance: on the CMC tutorial's frames its polished solutions equal those at 1e-9
# (the jaw's) to rounding, with a third of the iterations.
OSQP_TOLERANCE = 1e-7
FORCE_MISS_N = 1.0
FORCE_MISS_FRACTION = 0.05
NO_STATION = np.full(3, np.nan)  # (read-only, shared by the steps without a station goal)
NO_STATION.flags.writeable = False


@dataclass(frozen=True)
class OpenSimResult:
    """Time series of one run; rows are the ends of the steps (or the frames, when prescribed)."""

    scenario: str
    times_s: np.ndarray
    muscle_names: tuple[str, ...]
    activations: np.ndarray
    multiplier_names: tuple[str, ...]
    reaction_forces_n: np.ndarray
    coordinate_names: tuple[str, ...]
    coordinates: np.ndarray
    coordinate_targets: np.ndarray
    station_m: np.ndarray
    station_target_m: np.ndarray
    force_goal_names: tuple[str, ...]
    force_goals_n: np.ndarray
    load_names: tuple[str, ...]
    loads_n: np.ndarray
    statuses: tuple[str, ...]
    assembly_times_s: np.ndarray
    solve_times_s: np.ndarray
    plant_times_s: np.ndarray
    stopped: str | None

    def activation(self, muscle: str) -> np.ndarray:
        return self.activations[:, self.muscle_names.index(muscle)]

    def force(self, multiplier: str) -> np.ndarray:
        return self.reaction_forces_n[:, self.multiplier_names.index(multiplier)]

    def coordinate(self, name: str) -> np.ndarray:
        return self.coordinates[:, self.coordinate_names.index(name)]

    def station_error_m(self) -> np.ndarray:
        return np.linalg.norm(self.station_m - self.station_target_m, axis=1)


@dataclass(frozen=True)
class OpenSimStep:
    """One assembled step: the affine response, the muscles' full-activation forces, the goals."""

    affine: AffineStep
    forces_at_full_activation_n: np.ndarray
    values: QpValues
    station_target_m: np.ndarray


class OpenSimRun:
    """A scenario bound to its OpenSim plant, prepared motion and compiled QP."""

    def __init__(self, scenario: OpenSimScenario, solver: str = DEFAULT_SOLVER):
        self.scenario = scenario
        self.plant = OpenSimPlant(build_model(scenario.model))
        self.trajectory = self._trajectory()
        self.step_s, self.steps = self._time_grid()
        self.force_rows = [self._force_row(f.constraint) for f in scenario.forces]
        self.speed_rows = self._speed_rows()
        self._frames = self._prescribed_frames()
        self._start()
        self.station_start_m = self.plant.station_position(scenario.station.station) if scenario.station else None
        coordinate_rows = len(self.plant.coordinate_names) if self.trajectory is not None else 0
        movement = coordinate_rows + (3 if scenario.station else 0)
        sizes = QpSizes(len(self.plant.muscles), movement, len(self.force_rows), 0, 0)
        self.bounds = self.plant.activation_bounds()
        self.qp = ActivationQp(sizes, np.zeros((0, sizes.muscles)), solver, bounds=self.bounds,
                               tolerance=OSQP_TOLERANCE)
        self._constant_values = self._regularisation_values(sizes.muscles)
        self._no_force_rows = (np.zeros((0, sizes.muscles)), NOTHING)
        self._no_force_rows[0].flags.writeable = False
        self._speed_goals = self._prescribed_speed_goals()
        self.frame = 0

    def _regularisation_values(self, n: int) -> QpValues:
        """The parts of every step's QP values that do not change: weights, no force bounds."""
        regularisation, empty = self.scenario.regularisation, np.zeros((0, n))
        return QpValues(empty, np.zeros(0), empty, np.zeros(0), np.full(n, np.sqrt(regularisation.l2)),
                        np.full(n, regularisation.l1), empty, np.zeros(0), empty, np.zeros(0))

    def _prescribed_speed_goals(self) -> np.ndarray | None:
        """Each frame's end-of-step speed goal u_k + h udot_k of a prescribed run (else None)."""
        if not self.scenario.prescribed:
            return None
        assert self.trajectory is not None
        return self.trajectory.speeds + self.step_s * self.trajectory.accelerations

    def _speed_rows(self):
        """The coordinates' mobilities: a slice when they are all of them in order, else an index array."""
        rows = np.array([self.plant.speed_index[name] for name in self.plant.coordinate_names], dtype=int)
        return slice(None) if np.array_equal(rows, np.arange(self.plant.state.getNU())) else rows

    def _trajectory(self) -> CoordinateTrajectory | None:
        goal = self.scenario.coordinates
        if goal is None:
            if self.scenario.prescribed:
                raise ModelError(f"{self.scenario.name}: a prescribed run needs a motion to follow")
            return None
        motion = read_motion(goal.motion)
        check_coordinates(motion, self.plant.model, self.plant.coordinate_names)
        return coordinate_trajectory(self.plant.model, self.plant.state, motion, self.plant.coordinates,
                                     goal.lowpass_hz)

    def _time_grid(self) -> tuple[float, int]:
        s, trajectory = self.scenario, self.trajectory
        if s.prescribed:
            assert trajectory is not None
            return float(np.median(np.diff(trajectory.times_s))), len(trajectory.times_s)
        step = s.step_s if s.step_s is not None else (
            float(np.median(np.diff(trajectory.times_s))) if trajectory is not None else None)
        if step is None or not step > 0.0:
            raise ModelError(f"{s.name}: a run without a motion needs a positive step_s")
        length = trajectory.times_s[-1] - trajectory.start_s if trajectory is not None else None
        duration = s.duration_s if s.duration_s is not None else length
        if duration is None or not duration >= step:
            raise ModelError(f"{s.name}: need 0 < step_s <= duration_s")
        if length is not None and duration > length + 1e-9:
            raise ModelError(f"{s.name}: duration {duration:g} s is longer than the motion ({length:g} s)")
        return step, int(np.floor(duration / step + 1e-9))

    def _force_row(self, name: str) -> int:
        names = [c.name for c in self.plant.constraints]
        if name not in names:
            raise ModelError(f"{self.scenario.name}: model {self.plant.model.getName()!r} has no enforced "
                             f"constraint named {name!r} (its constraints: {', '.join(names) or 'none'})")
        rows = self.plant.constraint(name)
        if rows.rows != 1:
            raise ModelError(f"{self.scenario.name}: constraint {name!r} has {rows.rows} multipliers; "
                             "a reaction-force target needs a one-row constraint (e.g. ConstantDistanceConstraint)")
        return rows.first_row

    def _start(self) -> None:
        """A prescribed run at its first frame, as OpenSim's Static Optimization steps; a tracking run
        where the motion starts, as CMC does (a jaw started at the filtered frame before it would
        stand behind its posterior wall and in its teeth, and the first steps clench)."""
        if self.trajectory is not None and self.scenario.prescribed:
            self._set_frame(0)
        elif self.trajectory is not None:
            self.plant.set_state(*self._motion_start_state())
        else:
            self.plant.set_state(self.plant.positions(), np.zeros(self.plant.state.getNU()), 0.0)

    def _set_frame(self, k: int) -> None:
        """The plant at motion frame k (positions and speeds in mobility order)."""
        if self._frames is not None:
            self.plant.set_state_vectors(*self._frames[k])
            return
        self.plant.set_state(*self._frame_state(k))

    def _motion_start_state(self) -> tuple[np.ndarray, np.ndarray, float]:
        """(q, u, t) at the motion's first time, interpolated between the prepared frames."""
        trajectory, plant = self.trajectory, self.plant
        assert trajectory is not None
        q, u = plant.positions(), np.zeros(plant.state.getNU())
        q[self.speed_rows] = trajectory.positions_at(trajectory.start_s)
        u[self.speed_rows] = trajectory.speeds_at(trajectory.start_s)
        return q, u, trajectory.start_s

    def _frame_state(self, k: int) -> tuple[np.ndarray, np.ndarray, float]:
        """(q, u, t) at motion frame k: the coordinates' rows from the motion, the others as they are."""
        trajectory, plant = self.trajectory, self.plant
        assert trajectory is not None
        q, u = plant.positions(), np.zeros(plant.state.getNU())
        q[self.speed_rows] = trajectory.positions[k]
        u[self.speed_rows] = trajectory.speeds[k]
        return q, u, float(trajectory.times_s[k])

    def _prescribed_frames(self) -> list | None:
        """Every frame's state as OpenSim Vectors, made once, when the run is prescribed (only
        the frames set q then, so the rows of the coordinates outside the motion never change)."""
        if not self.scenario.prescribed:
            return None
        assert self.trajectory is not None
        frames = []
        for k in range(len(self.trajectory.times_s)):
            q, u, time_s = self._frame_state(k)
            frames.append((*self.plant.state_vectors(q, u), time_s))
        return frames

    # -- one step ----------------------------------------------------------------------------
    def assemble(self) -> OpenSimStep:
        plant, h, s = self.plant, self.step_s, self.scenario
        plant.model.realizeVelocity(plant.state)  # (a no-op unless an earlier assembly left it at positions)
        mass, speeds, bias = plant.mass_matrix(), plant.velocities(), plant.bias_forces()
        # last of the velocity-level reads: the state is left realised to positions (the next
        # frame, or the plant's step, realises it again)
        columns, full = plant.muscle_columns(realise_after=False)
        rows = plant.constraint_matrix()
        # the arithmetic after every read from OpenSim (one run of small numpy operations)
        rhs = mass @ speeds - h * bias
        row_rhs = -s.constraint_stabilisation * plant.constraint_errors() / h if rows.shape[0] else NOTHING
        affine = affine_step(mass, rhs, columns, rows, row_rhs, h)
        movement, station_target = self._movement_rows(affine)
        force_matrix, force_offset = self._force_rows(affine)
        constant = self._constant_values
        values = QpValues(movement[0], movement[1], force_matrix, force_offset, constant.l2_sqrt_weights,
                          constant.l1_weights, constant.lower_matrix, constant.lower_offset, constant.upper_matrix,
                          constant.upper_offset)
        return OpenSimStep(affine, full, values, station_target)

    def _movement_rows(self, affine: AffineStep):
        parts = []
        if self.trajectory is not None:
            parts.append(self._coordinate_rows(affine))
        station_target = NO_STATION
        if self.scenario.station is not None:
            matrix, offset, station_target = self._station_rows(affine)
            parts.append((matrix, offset))
        n = len(self.plant.muscles)
        if not parts:
            return (np.zeros((0, n)), np.zeros(0)), station_target
        if len(parts) == 1:
            return parts[0], station_target
        return (np.vstack([p[0] for p in parts]), np.concatenate([p[1] for p in parts])), station_target

    def _coordinate_rows(self, affine: AffineStep):
        goal, h, k = self.scenario.coordinates, self.step_s, self.frame
        rows = self.speed_rows
        assert goal is not None
        scale = math.sqrt(goal.weight)
        if self.scenario.prescribed:
            assert self._speed_goals is not None
            target = self._speed_goals[k]
            return scale * affine.velocity_matrix[rows], scale * (affine.velocities0[rows] - target)
        # end-of-step error e_u + K e_q, with q+ = q + h (u + u+) / 2 (the step at constant acceleration)
        gain = goal.position_gain_per_s
        ahead, speed_ahead = self._desired(self.plant.time_s + h), self._desired_speed(self.plant.time_s + h)
        q, u = self.plant.positions()[rows], self.plant.velocities()[rows]
        factor = 1.0 + 0.5 * gain * h
        offset = gain * (q + 0.5 * h * u - ahead) - speed_ahead
        return (scale * factor * affine.velocity_matrix[rows],
                scale * (factor * affine.velocities0[rows] + offset))

    def _desired(self, time_s: float) -> np.ndarray:
        trajectory = self.trajectory
        assert trajectory is not None
        near = np.nonzero(np.abs(trajectory.times_s - time_s) < 1e-9)[0]
        return trajectory.positions[near[0]] if near.size else trajectory.positions_at(time_s)

    def _desired_speed(self, time_s: float) -> np.ndarray:
        trajectory = self.trajectory
        assert trajectory is not None
        near = np.nonzero(np.abs(trajectory.times_s - time_s) < 1e-9)[0]
        return trajectory.speeds[near[0]] if near.size else trajectory.speeds_at(time_s)

    def _station_rows(self, affine: AffineStep):
        """The end-of-step error as for coordinates: (v+ - v_d) + K (p+ - p_d), p+ = p + h J (u + u+) / 2."""
        goal, plant, h = self.scenario.station, self.plant, self.step_s
        assert goal is not None
        now = plant.time_s
        ahead = self._station_goal(now + h)
        goal_velocity = (ahead - self._station_goal(now)) / h
        jacobian, gain = plant.station_jacobian(goal.station), goal.position_gain_per_s
        factor = 1.0 + 0.5 * gain * h
        offset = gain * (plant.station_position(goal.station) + 0.5 * h * jacobian @ plant.velocities() - ahead)
        scale = np.sqrt(goal.weight)
        return (scale * factor * jacobian @ affine.velocity_matrix,
                scale * (factor * jacobian @ affine.velocities0 + offset - goal_velocity), ahead)

    def _station_goal(self, time_s: float) -> np.ndarray:
        goal = self.scenario.station
        assert goal is not None and self.station_start_m is not None
        if goal.position_m is None:
            return self.station_start_m
        value = np.asarray(goal.position_m(time_s), dtype=float)
        if value.shape != (3,) or not np.all(np.isfinite(value)):
            raise ModelError(f"{self.scenario.name}: station goal is not a finite 3-vector at t={time_s:g} s")
        return value

    def _force_rows(self, affine: AffineStep):
        """sqrt(w) (lambda(a) - goal) with lambda = -(l0 + Hl a) / h (OpenSim's multiplier)."""
        h = self.step_s
        if not self.force_rows:
            return self._no_force_rows
        goals = self.force_goals(self.goal_time_s())
        scale = np.sqrt([f.weight for f in self.scenario.forces])
        matrix = -affine.impulse_matrix[self.force_rows] / h
        offset = -affine.impulses0[self.force_rows] / h - goals
        return scale[:, None] * matrix, scale * offset

    def goal_time_s(self) -> float:
        """When this step's force goals apply: its end, or the frame itself when prescribed."""
        return self.plant.time_s + (0.0 if self.scenario.prescribed else self.step_s)

    def force_goals(self, time_s: float) -> np.ndarray:
        if not self.scenario.forces:
            return NOTHING
        goals = []
        for target in self.scenario.forces:
            value = np.asarray(target.force_n(time_s), dtype=float)
            if value.size != 1 or not np.all(np.isfinite(value)):
                raise ModelError(f"{self.scenario.name}: force target on {target.constraint!r} is not one "
                                 f"finite value at t={time_s:g} s")
            goals.append(float(value.reshape(())))
        return np.array(goals)

    def advance(self, step: OpenSimStep, activations: np.ndarray) -> np.ndarray:
        """Apply the activations over the step (forward) or at the frame (prescribed); multipliers."""
        if self.scenario.prescribed:
            forces = NOTHING
            if self.plant.constraints:
                self.plant.set_tensions(activations * step.forces_at_full_activation_n)
                forces = self.plant.multipliers()
            self.frame += 1
            if self.frame < self.steps:
                self._set_frame(self.frame)
            return forces
        self.plant.advance(activations * step.forces_at_full_activation_n, self.plant.time_s + self.step_s)
        self.frame += 1
        return self.plant.multipliers()


def run_opensim_inverse(scenario: OpenSimScenario, solver: str = DEFAULT_SOLVER) -> OpenSimResult:
    """Run a whole scenario; warns (InverseWarning) when targets are missed or the run stops early."""
    run = OpenSimRun(scenario, solver)
    records, stopped = run_steps(run)
    if not records:
        raise SolverError(f"{scenario.name}: no step could be simulated ({stopped})")
    result = _collect(run, records, stopped)
    _warn_if_missed(result)
    return result


def run_steps(run: OpenSimRun) -> tuple[list[dict], str | None]:
    """Every step (or frame) of a prepared run: one record each, and why it stopped early if it did."""
    records = []
    for _ in range(run.steps):
        try:
            records.append(_one_step(run))
        except SolverError as error:
            return records, str(error)
        stopped = _station_stop(run, records[-1])
        if stopped:
            return records, stopped
    return records, None


def _one_step(run: OpenSimRun) -> dict:
    began = time.perf_counter()
    time_s, goal_time_s = run.plant.time_s, run.goal_time_s()
    step = run.assemble()
    assembled = time.perf_counter()
    solution: QpSolution = run.qp.solve(step.values)
    solved = time.perf_counter()
    activations = solution.activations  # within the muscles' bounds (the QP clips its solver's rounding)
    forces = run.advance(step, activations)
    ended = time.perf_counter()
    prescribed = run.scenario.prescribed
    record_time = time_s if prescribed else run.plant.time_s
    return {"time": record_time, "activations": activations, "forces": forces,
            "coordinates": _coordinates(run, prescribed, run.frame - 1),
            "targets": _coordinate_targets(run, record_time, run.frame - 1),
            "station": (run.plant.station_position(run.scenario.station.station)
                        if run.scenario.station and not prescribed else NO_STATION),
            "station_target": step.station_target_m, "goals": run.force_goals(goal_time_s),
            "loads": [load.magnitude_n(record_time) for load in run.scenario.model.loads],
            "status": solution.status, "assembly": assembled - began, "solve": solved - assembled,
            "plant": ended - solved}


def _coordinates(run: OpenSimRun, prescribed: bool, frame: int) -> np.ndarray:
    if prescribed:
        assert run.trajectory is not None
        return run.trajectory.positions[frame]
    return run.plant.positions()[run.speed_rows]


def _coordinate_targets(run: OpenSimRun, time_s: float, frame: int) -> np.ndarray:
    if run.trajectory is None:
        return np.full(len(run.plant.coordinate_names), np.nan)
    return run.trajectory.positions[frame] if run.scenario.prescribed else run._desired(time_s)


def _station_stop(run: OpenSimRun, record: dict) -> str | None:
    limit = run.scenario.stop_station_error_m
    if limit is None or run.scenario.station is None:
        return None
    error = float(np.linalg.norm(record["station"] - record["station_target"]))
    if error > limit:
        return (f"the station left its goal by {1e3 * error:.1f} mm (> {1e3 * limit:g} mm) "
                f"at t={record['time']:.3f} s")
    return None


def multiplier_names(plant: OpenSimPlant) -> tuple[str, ...]:
    """One name per multiplier: the constraint's name, or name_k for its rows."""
    names = []
    for rows in plant.constraints:
        names += [rows.name] if rows.rows == 1 else [f"{rows.name}_{k}" for k in range(rows.rows)]
    return tuple(names)


def _collect(run: OpenSimRun, records: list[dict], stopped: str | None) -> OpenSimResult:
    def stack(key):
        return np.array([r[key] for r in records])

    s = run.scenario
    return OpenSimResult(
        scenario=s.name, times_s=stack("time"), muscle_names=run.plant.muscle_names,
        activations=stack("activations"), multiplier_names=multiplier_names(run.plant),
        reaction_forces_n=stack("forces").reshape(len(records), -1),
        coordinate_names=run.plant.coordinate_names, coordinates=stack("coordinates"),
        coordinate_targets=stack("targets"), station_m=stack("station"), station_target_m=stack("station_target"),
        force_goal_names=tuple(f.constraint for f in s.forces),
        force_goals_n=stack("goals").reshape(len(records), len(s.forces)),
        load_names=tuple(load.name for load in s.model.loads),
        loads_n=stack("loads").reshape(len(records), len(s.model.loads)),
        statuses=tuple(r["status"] for r in records), assembly_times_s=stack("assembly"),
        solve_times_s=stack("solve"), plant_times_s=stack("plant"), stopped=stopped)


def _warn_if_missed(result: OpenSimResult) -> None:
    bad = sorted({s for s in result.statuses if s != "optimal"})
    if bad:
        warnings.warn(f"{result.scenario}: solver status {', '.join(bad)} in some steps; "
                      "the best activations found were used", InverseWarning, stacklevel=3)
    if result.stopped:
        warnings.warn(f"{result.scenario}: run stopped early: {result.stopped}", InverseWarning, stacklevel=3)
    for k, name in enumerate(result.force_goal_names):
        miss = np.abs(result.force(name) - result.force_goals_n[:, k])
        worst = int(np.argmax(miss))
        if miss[worst] > max(FORCE_MISS_N, FORCE_MISS_FRACTION * abs(result.force_goals_n[worst, k])):
            warnings.warn(f"{result.scenario}: force target on {name!r} not reached: {result.force(name)[worst]:.1f} N "
                          f"instead of {result.force_goals_n[worst, k]:.1f} N at t={result.times_s[worst]:.3f} s",
                          InverseWarning, stacklevel=3)
