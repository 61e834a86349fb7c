"""The replica of a configuration with flat TMJ planes (``jawdemo``), in numpy, stepped two ways.

The jaw is one rigid body whose frame is ArtiSynth's jaw frame (the world frame at ICP). Its
state is the pose (R, p) and the spatial velocity u = (v, w): v the world velocity of the
frame origin, w the angular velocity, both in world axes (ArtiSynth's
``dynamicVelInWorldCoords``). Internally everything is in ArtiSynth's model units, mm, kg, s
and mN (forces kg*mm/s^2), converted once from the neutral model (N, N*s/m, N*m*s) when the
engine is built; results come back in mm, ArtiSynth's frame, as
:class:`~jawport.porting.engines.replica.ReplicaResult`.

Forces: the 24 Peck muscles (passive part, and the active part times the excitation), gravity
at the centre of mass, ArtiSynth's frame damping (-d_t on the velocity of the frame origin,
-d_r on w), an optional load on the lower incisor, and the velocity-product (Coriolis) terms.
Constraints (:mod:`jawport.joints.artisynth_tmj`): the two-sided TMJ planes as equalities and
the one-sided posterior walls, lateral walls and bite planes as inequalities of their points.

One step t0 -> t1 = t0 + h (docs/artisynth.md, "How BackwardEuler steps"):

1. forces at the start state; the unconstrained linearised implicit solve
   S u* = M u0 + h (f + f_mass) - h D u0 with S = M - h D - h^2 K, where D is the frame
   damping and K the Peck passive stiffness dF/dl uu^T and the geometric -F/l (I - uu^T) of
   every muscle, mapped to the frame by G^T K G;
2. the velocity correction u1 = argmin 1/2 (u - u*)^T W (u - u*) subject to G u = 0 (two-sided
   planes) and N u >= 0 (engaged one-sided planes), solved exactly as a small mixed LCP:
   ``stepping="artisynth"`` uses W = M, as ArtiSynth's BackwardEuler does;
   ``stepping="converged"`` uses W = S, so that the constraints are solved together with the
   implicit damping and stiffness (a constraint-coupled backward Euler step, step-converged at
   1 ms: the tests check it by halving the step);
3. p += h v, R <- exp(h [w]) R;
4. one-sided planes engaged where their point has d < 0, then the mass-weighted position
   projection G dq = -g, N dq >= -(d + tol) for points deeper than the penetration tolerance.

At ArtiSynth's 1 ms the mass-only correction of ``"artisynth"`` leaves a first-order step
artefact (a force of about h d_t / m = 5 % of the constraint reaction against the motion along
the planes): it is what ArtiSynth's recordings show, and what the step-converged solution
does not.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Literal, cast

import numpy as np

from jawport.ground.errors import ModelError
from jawport.joints.artisynth_tmj import ArtisynthTmj, PlanarSurface
from jawport.models.excitations import excitation_values
from jawport.models.frames import N_TO_MN
from jawport.models.types import INCISOR, TRACKED_MARKERS, JawModel

Stepping = Literal["artisynth", "converged"]
LoadTiming = Literal["step_end", "step_start"]
STEPPINGS = ("artisynth", "converged")
N_M_S_TO_KG_MM2_S = 1e6
# ArtiSynth's default penetration tolerance: 1e-4 times the model radius (docs/artisynth.md).
PENETRATION_TOL_MM = 1e-4
LCP_TOLERANCE = 1e-12
# Relative diagonal added to the contact matrix: more planes may hold than the jaw has degrees of
# freedom (a condyle on its TMJ plane, posterior and lateral wall at once, and both bite points).
LCP_REGULARISATION = 1e-10


@dataclass(frozen=True)
class PlanarReplicaSettings:
    """How the planar replica steps and what it records.

    ``stepping``: ``"artisynth"`` (BackwardEuler's mass-only velocity correction) or
    ``"converged"`` (constraint-coupled). ``load_at``: the incisor load of a step is its value
    at the step's end (ArtiSynth's current ``RootModel``) or start. ``record_every`` steps go
    into the trajectory.
    """

    stepping: Stepping = "artisynth"
    time_step_s: float = 1e-3
    load_at: LoadTiming = "step_end"
    penetration_tol_mm: float = PENETRATION_TOL_MM
    record_every: int = 10


@dataclass(frozen=True)
class JawInertia:
    """Mass (kg), centre of mass (mm, jaw frame) and inertia about it (kg*mm^2, jaw axes)."""

    mass_kg: float
    com_mm: np.ndarray
    inertia_kg_mm2: np.ndarray


@dataclass(frozen=True)
class MuscleArrays:
    """The Peck muscles as arrays in model units (mm, mN, mN*s/mm); jaw points in the jaw frame."""

    names: tuple[str, ...]
    fixed_mm: np.ndarray
    jaw_mm: np.ndarray
    max_force_mn: np.ndarray
    opt_length_mm: np.ndarray
    max_length_mm: np.ndarray
    tendon_ratio: np.ndarray
    passive_fraction: np.ndarray
    damping_mn_s_per_mm: np.ndarray
    damped: bool


@dataclass(frozen=True)
class PlaneArrays:
    """The TMJ planes as arrays: held jaw points (jaw frame), origins, unit normals, sides."""

    names: tuple[str, ...]
    points_mm: np.ndarray
    origins_mm: np.ndarray
    normals: np.ndarray
    two_sided: np.ndarray


@dataclass(frozen=True)
class PlanarJaw:
    """Everything one step needs, in model units (mm, kg, s, mN)."""

    inertia: JawInertia
    muscles: MuscleArrays
    planes: PlaneArrays
    markers_mm: Mapping[str, np.ndarray]
    gravity_mm_s2: np.ndarray
    frame_damping_kg_s: float
    rotary_damping_kg_mm2_s: float


def _muscle_arrays(model: JawModel) -> MuscleArrays:
    ends = [m.ends(model.dynamic_body.name) for m in model.muscles]
    peck = [m.peck for m in model.muscles]

    def column(field: str, scale: float = 1.0) -> np.ndarray:
        return np.array([getattr(p, field) * scale for p in peck], dtype=float)

    return MuscleArrays(tuple(m.name for m in model.muscles), np.array([e.fixed_mm for e in ends], dtype=float),
                        np.array([e.jaw_mm for e in ends], dtype=float), column("max_force_n", N_TO_MN),
                        column("opt_length_mm"), column("max_length_mm"), column("tendon_ratio"),
                        column("passive_fraction"), column("damping_n_s_per_mm", N_TO_MN),
                        any(p.damping_n_s_per_mm for p in peck))


def _plane_arrays(tmj: ArtisynthTmj, model: JawModel) -> PlaneArrays:
    curved = [s.name for s in tmj.surfaces if not isinstance(s, PlanarSurface)]
    if curved:
        raise ModelError(f"the planar replica holds flat TMJ planes only; {', '.join(curved)} is curved "
                         f"(configuration {model.artisynth.name!r}: use the DART replica)")
    surfaces = cast(tuple[PlanarSurface, ...], tmj.surfaces)  # all flat, as checked above
    return PlaneArrays(tuple(s.name for s in surfaces),
                       np.array([model.marker(s.marker).position_mm for s in surfaces], dtype=float),
                       np.array([s.origin_mm for s in surfaces], dtype=float),
                       np.array([s.normal for s in surfaces], dtype=float),
                       np.array([s.two_sided for s in surfaces], dtype=bool))


def planar_jaw(model: JawModel, include_bite_planes: bool = True) -> PlanarJaw:
    """The planar replica's data of ``model`` (its configuration's damping and planes)."""
    from jawport.porting.ported.tmj import artisynth_tmj_of

    body = model.dynamic_body
    inertia = JawInertia(body.mass_kg, np.array(body.com_mm, dtype=float), np.array(body.inertia_kg_mm2, dtype=float))
    planes = _plane_arrays(artisynth_tmj_of(model, include_bite_planes), model)
    markers = {name: np.array(model.marker(name).position_mm, dtype=float) for name in TRACKED_MARKERS}
    return PlanarJaw(inertia, _muscle_arrays(model), planes, markers, np.array(model.gravity_mm_s2, dtype=float),
                     float(model.damping_translational),
                     float(model.damping_rotational) * N_M_S_TO_KG_MM2_S)


# ---------------------------------------------------------------- small linear algebra
# The step runs 20 000 times for a 20 s recording: 3-vectors go through Python floats and the
# small systems through LAPACK's dgesv, whose call costs a fraction of numpy.linalg's.


def _skew(a) -> np.ndarray:
    x, y, z = (float(v) for v in a)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _cross3(a, b) -> np.ndarray:
    (ax, ay, az), (bx, by, bz) = a.tolist(), b.tolist()
    return np.array([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx])


def _cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (numpy.cross is slow on small arrays)."""
    return a[:, _NEXT] * b[:, _LAST] - a[:, _LAST] * b[:, _NEXT]


_NEXT, _LAST = np.array([1, 2, 0]), np.array([2, 0, 1])
_EYE3 = np.eye(3)
_EYE3.flags.writeable = False


def _solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    from scipy.linalg.lapack import dgesv

    _, _, solution, info = dgesv(matrix, rhs)
    if info != 0:
        raise ModelError("singular system in the planar replica's step")
    return solution


def rotation_of(vector: np.ndarray) -> np.ndarray:
    """exp([vector]) (Rodrigues), the rotation by |vector| about its direction."""
    x, y, z = vector.tolist()
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-300:
        return np.eye(3)
    x, y, z = x / angle, y / angle, z / angle
    s, c = math.sin(angle), 1.0 - math.cos(angle)
    return np.array([[1.0 - c * (y * y + z * z), c * x * y - s * z, c * x * z + s * y],
                     [c * x * y + s * z, 1.0 - c * (x * x + z * z), c * y * z - s * x],
                     [c * x * z - s * y, c * y * z + s * x, 1.0 - c * (x * x + y * y)]])


def mass_matrix(inertia: JawInertia, rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 6x6 spatial inertia at the frame origin (world axes) and the world COM offset c."""
    m = inertia.mass_kg
    c = rotation @ inertia.com_mm
    cross = _skew(c)
    matrix = np.empty((6, 6))
    matrix[:3, :3] = m * _EYE3
    matrix[:3, 3:] = -m * cross
    matrix[3:, :3] = m * cross
    matrix[3:, 3:] = rotation @ inertia.inertia_kg_mm2 @ rotation.T - m * cross @ cross
    return matrix, c


# ---------------------------------------------------------------- forces


@dataclass(frozen=True)
class MuscleState:
    """Rows [u, r x u] of the muscle lines (lever r from the frame origin), lengths, tensions (mN)
    and the passive slopes dF/dl (mN/mm)."""

    rows: np.ndarray
    lengths_mm: np.ndarray
    tension_mn: np.ndarray
    slope_mn_per_mm: np.ndarray
    levers_mm: np.ndarray


def muscle_state(muscles: MuscleArrays, rotation, translation, velocity, excitation) -> MuscleState:
    levers = muscles.jaw_mm @ rotation.T
    span = levers + translation - muscles.fixed_mm
    lengths = np.sqrt((span * span).sum(1))
    units = span / lengths[:, None]
    rows = np.hstack([units, _cross_rows(levers, units)])
    opt, top = muscles.opt_length_mm, muscles.max_length_mm
    ramp = (lengths - opt) / (top - opt)
    passive = muscles.max_force_mn * muscles.passive_fraction
    tension = passive * np.minimum(np.maximum(ramp, 0.0), 1.0)
    if muscles.damped:
        tension = tension + muscles.damping_mn_s_per_mm * (rows @ velocity)
    if excitation is not None:
        tension = tension + muscles.max_force_mn * excitation * _active_factor(muscles, lengths)
    slope = np.where((ramp > 0.0) & (ramp < 1.0), passive / (top - opt), 0.0)
    return MuscleState(rows, lengths, tension, slope, levers)


def _active_factor(muscles: MuscleArrays, lengths: np.ndarray) -> np.ndarray:
    opt, ratio = muscles.opt_length_mm, muscles.tendon_ratio
    n = (lengths - opt * ratio) / (opt * (1.0 - ratio))
    return np.where((n > 0.5) & (n < 1.5), 0.5 * (1.0 + np.cos(2.0 * np.pi * n)), 0.0)


def muscle_stiffness(state: MuscleState) -> np.ndarray:
    """K = sum G_i^T (a_i I + b_i u_i u_i^T) G_i with a = -F/l, b = F/l - dF/dl, G_i = [I, -[r_i]]."""
    a = -state.tension_mn / state.lengths_mm
    b = -a - state.slope_mn_per_mm
    r = state.levers_mm
    stiffness = state.rows.T @ (b[:, None] * state.rows)
    ar = a[:, None] * r
    cross = _skew(ar.sum(0))
    stiffness[:3, :3] += a.sum() * _EYE3
    stiffness[:3, 3:] -= cross
    stiffness[3:, :3] += cross
    stiffness[3:, 3:] += float((ar * r).sum()) * _EYE3 - r.T @ ar
    return stiffness


def muscle_damping(muscles: MuscleArrays, state: MuscleState) -> np.ndarray:
    """df/du of the muscles' damping (zero in both configurations)."""
    return -state.rows.T @ (muscles.damping_mn_s_per_mm[:, None] * state.rows)


def applied_wrench(jaw: PlanarJaw, com_mm, velocity, state: MuscleState, load_mn, incisor_lever_mm) -> np.ndarray:
    """[force; moment about the frame origin] of gravity, frame damping, muscles and the load."""
    weight = jaw.inertia.mass_kg * jaw.gravity_mm_s2
    wrench = -state.rows.T @ state.tension_mn
    wrench[:3] += weight - jaw.frame_damping_kg_s * velocity[:3]
    wrench[3:] += _cross3(com_mm, weight) - jaw.rotary_damping_kg_mm2_s * velocity[3:]
    if load_mn is not None:
        wrench[:3] += load_mn
        wrench[3:] += _cross3(incisor_lever_mm, load_mn)
    return wrench


def velocity_product_wrench(mass_kg: float, matrix: np.ndarray, com_mm, velocity) -> np.ndarray:
    """The mass (Coriolis, centripetal) forces of the frame-origin formulation."""
    w = velocity[3:]
    return np.concatenate([-mass_kg * _cross3(w, _cross3(w, com_mm)), -_cross3(w, matrix[3:, 3:] @ w)])


# ---------------------------------------------------------------- constraints


def solve_mixed_lcp(matrix: np.ndarray, offset: np.ndarray, free: np.ndarray,
                    guess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """lambda with w = matrix lambda + offset: w = 0 where ``free`` (sign free), and
    lambda >= 0, w >= 0, lambda . w = 0 elsewhere (matrix SPD). Starts from the active set
    ``guess`` (the last step's) and pivots by Murty's least-index rule; returns lambda and
    the active set."""
    count = len(offset)
    active = free | guess
    matrix = matrix + LCP_REGULARISATION * float(np.trace(matrix)) / count * np.eye(count)
    scale = LCP_TOLERANCE * max(1.0, float(np.abs(offset).max()))
    for _ in range(4 * count + 10):
        impulses = _active_solution(matrix, offset, active)
        wrong = (active & ~free & (impulses < -scale)) | (~active & (matrix @ impulses + offset < -scale))
        if not wrong.any():
            return np.maximum(impulses, 0.0, where=~free, out=impulses), active
        index = int(wrong.argmax())
        active[index] = not active[index]
    raise ModelError("the TMJ contact problem did not converge")


def _active_solution(matrix: np.ndarray, offset: np.ndarray, active: np.ndarray) -> np.ndarray:
    """lambda with w = 0 on the active rows and lambda = 0 on the others."""
    if active.all():
        return _solve(matrix, -offset)
    impulses = np.zeros(len(offset))
    if active.any():
        impulses[active] = _solve(matrix[np.ix_(active, active)], -offset[active])
    return impulses


def project(mapped: np.ndarray, target: np.ndarray, rows: np.ndarray, rhs: np.ndarray,
            free: np.ndarray, guess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """argmin 1/2 (x - target)^T W (x - target) s.t. rows x = rhs where ``free``, rows x >= rhs
    elsewhere, given ``mapped`` = W^-1 rows^T; returns x and the rows held as equalities."""
    impulses, active = solve_mixed_lcp(rows @ mapped, rows @ target - rhs, free, guess)
    return target + mapped @ impulses, active


@dataclass(frozen=True)
class PlaneState:
    """Signed distances (mm) of the planes' points and their constraint rows [n, r x n]."""

    distance_mm: np.ndarray
    rows: np.ndarray


def plane_state(planes: PlaneArrays, rotation, translation) -> PlaneState:
    levers = planes.points_mm @ rotation.T
    distance = ((levers + translation - planes.origins_mm) * planes.normals).sum(1)
    return PlaneState(distance, np.hstack([planes.normals, _cross_rows(levers, planes.normals)]))


# ---------------------------------------------------------------- the stepper


class PlanarReplica:
    """The state of one run (pose, velocity, engaged planes) and its step; see the module docstring."""

    def __init__(self, jaw: PlanarJaw, settings: PlanarReplicaSettings):
        if settings.stepping not in STEPPINGS:
            raise ModelError(f"unknown stepping {settings.stepping!r}; expected one of {', '.join(STEPPINGS)}")
        if not settings.time_step_s > 0:
            raise ModelError(f"time step must be positive, got {settings.time_step_s}")
        self.jaw, self.settings = jaw, settings
        self.rotation, self.translation, self.velocity = np.eye(3), np.zeros(3), np.zeros(6)
        self.planes = plane_state(jaw.planes, self.rotation, self.translation)
        self.engaged = ~jaw.planes.two_sided & (self.planes.distance_mm <= 0.0)
        self.velocity_active = self.position_active = np.zeros(len(self.engaged), dtype=bool)
        self.fixed_damping = np.diag(np.repeat([-jaw.frame_damping_kg_s, -jaw.rotary_damping_kg_mm2_s], 3))

    def step(self, load_mn: np.ndarray | None, excitation: np.ndarray | None) -> PlaneState:
        """Advance by one step with the load (mN, world) of that step; returns the planes after it."""
        h = self.settings.time_step_s
        jaw, rotation, u0 = self.jaw, self.rotation, self.velocity
        matrix, com = mass_matrix(jaw.inertia, rotation)
        muscles = muscle_state(jaw.muscles, rotation, self.translation, u0, excitation)
        incisor = None if load_mn is None else rotation @ jaw.markers_mm[INCISOR]
        force = applied_wrench(jaw, com, u0, muscles, load_mn, incisor)
        force += velocity_product_wrench(jaw.inertia.mass_kg, matrix, com, u0)
        damping = self.fixed_damping + muscle_damping(jaw.muscles, muscles) if jaw.muscles.damped \
            else self.fixed_damping
        solve = matrix - h * damping - h * h * muscle_stiffness(muscles)
        self.velocity = self._corrected_velocity(matrix, solve, matrix @ u0 + h * force - h * (damping @ u0))
        self.translation = self.translation + h * self.velocity[:3]
        self.rotation = rotation_of(h * self.velocity[3:]) @ rotation
        self.planes = self._corrected_position(matrix)
        return self.planes

    def _corrected_velocity(self, matrix, solve, momentum) -> np.ndarray:
        """u* = S^-1 momentum, corrected onto the held planes with W = M (ArtiSynth) or S."""
        two_sided = self.jaw.planes.two_sided
        held = two_sided | self.engaged
        rows = self.planes.rows[held]
        if self.settings.stepping == "converged":
            solved = _solve(solve, np.column_stack([momentum, rows.T]))
            free, mapped = solved[:, 0], solved[:, 1:]
        else:
            free, mapped = _solve(solve, momentum), _solve(matrix, np.ascontiguousarray(rows.T))
        if not len(rows):
            return free
        velocity, active = project(mapped, free, rows, np.zeros(len(rows)), two_sided[held],
                                   self.velocity_active[held])
        self.velocity_active = _scatter(held, active)
        return velocity

    def _corrected_position(self, matrix) -> PlaneState:
        """Engage the one-sided planes whose points went through them and project the pose back
        onto the held planes, mass-weighted (the mass matrix of the step's start)."""
        planes = self.jaw.planes
        state = plane_state(planes, self.rotation, self.translation)
        self.engaged = ~planes.two_sided & (state.distance_mm < 0.0)
        held = planes.two_sided | self.engaged
        if not held.any():
            return state
        tol = self.settings.penetration_tol_mm
        distance, two_sided, rows = state.distance_mm[held], planes.two_sided[held], state.rows[held]
        rhs = np.where(two_sided, -distance, np.where(distance < -tol, -(distance + tol), 0.0))
        shift, active = project(_solve(matrix, np.ascontiguousarray(rows.T)), np.zeros(6), rows, rhs, two_sided,
                                self.position_active[held])
        self.position_active = _scatter(held, active)
        self.translation = self.translation + shift[:3]
        self.rotation = rotation_of(shift[3:]) @ self.rotation
        # The shift is of the order of the penetration tolerance: the distances follow to first
        # order and the rows change by under 1e-6 of themselves.
        return PlaneState(state.distance_mm + state.rows @ shift, state.rows)

    def world_points(self, local_mm: np.ndarray) -> np.ndarray:
        return local_mm @ self.rotation.T + self.translation


def _scatter(held: np.ndarray, active: np.ndarray) -> np.ndarray:
    """The active flags of the held rows, as flags of all planes."""
    flags = np.zeros(len(held), dtype=bool)
    flags[held] = active
    return flags


# ---------------------------------------------------------------- runs


LoadFunction = Callable[[float], "np.ndarray | tuple[float, float, float]"]


def load_samples_mn(load: LoadFunction | None, times_s: np.ndarray) -> np.ndarray | None:
    """The load (N, ArtiSynth axes) at each time, in mN; a load with ``at_times(times)`` is
    sampled at once, any other callable time by time."""
    if load is None:
        return None
    if hasattr(load, "at_times"):
        values = np.asarray(load.at_times(times_s), dtype=float)
    else:
        values = np.array([np.asarray(load(float(t)), dtype=float) for t in times_s])
    return values.reshape(len(times_s), 3) * N_TO_MN


def excitation_vector(muscles: MuscleArrays, excitations: Mapping[str, float]) -> np.ndarray | None:
    """Excitation per muscle (:func:`~jawport.models.excitations.excitation_values`); None without any."""
    if not excitations:
        return None
    return excitation_values(muscles.names, excitations)


class _Recorder:
    """Samples of the tracked markers and muscle lengths (mm) and the planes' smallest distances."""

    def __init__(self, replica: PlanarReplica):
        self.replica = replica
        self.times: list[float] = []
        self.points: list[np.ndarray] = []
        self.lengths: list[np.ndarray] = []
        self.tracked = np.array([replica.jaw.markers_mm[m] for m in TRACKED_MARKERS])
        self.min_distance = plane_state(replica.jaw.planes, replica.rotation, replica.translation).distance_mm.copy()

    def distances(self, state: PlaneState) -> None:
        np.minimum(self.min_distance, state.distance_mm, out=self.min_distance)

    def sample(self, time_s: float) -> None:
        replica = self.replica
        self.times.append(time_s)
        self.points.append(replica.world_points(self.tracked))
        self.lengths.append(self._lengths())

    def _lengths(self) -> np.ndarray:
        muscles = self.replica.jaw.muscles
        return np.linalg.norm(self.replica.world_points(muscles.jaw_mm) - muscles.fixed_mm, axis=1)

    def result(self, steps: int, at_rest: bool):
        from jawport.porting.engines.replica import ReplicaResult

        points = np.array(self.points)
        names = self.replica.jaw.muscles.names
        return ReplicaResult(
            times_s=np.array(self.times),
            trajectories_mm={m: points[:, k] for k, m in enumerate(TRACKED_MARKERS)},
            muscle_lengths_mm=dict(zip(names, map(float, self._lengths()))),
            length_history_mm=np.array(self.lengths),
            min_distance_mm=dict(zip(self.replica.jaw.planes.names, map(float, self.min_distance))),
            steps=steps, stopped_at_rest=at_rest,
            notes=(f"planar replica, {self.replica.settings.stepping} stepping at "
                   f"{self.replica.settings.time_step_s:g} s",))


def _tracked_speed_mm_s(replica: PlanarReplica, tracked: np.ndarray) -> float:
    levers = tracked @ replica.rotation.T
    velocity = replica.velocity[:3] + _cross_rows(np.broadcast_to(replica.velocity[3:], levers.shape), levers)
    return float(np.sqrt(np.einsum("ij,ij->i", velocity, velocity)).max())


def run_planar_replica(jaw: PlanarJaw, settings: PlanarReplicaSettings, excitations: Mapping[str, float],
                       duration_s: float, incisor_load_n: LoadFunction | None = None, rest=None, controls=None):
    """Simulate from ICP at rest for ``duration_s`` (or until ``rest``, a
    :class:`~jawport.porting.engines.replica.RestCriterion`); a
    :class:`~jawport.porting.engines.replica.ReplicaResult` (mm, ArtiSynth frame). ``controls`` (a
    :class:`~jawport.porting.formats.controls.Controls`, in place of ``excitations``): each step takes the
    excitations at its end time, where ArtiSynth applies its input probes."""
    h = settings.time_step_s
    steps = int(round(duration_s / h))
    if steps < 1:
        raise ModelError(f"duration {duration_s} s is shorter than one step of {h} s")
    replica = PlanarReplica(jaw, settings)
    offset = 1 if settings.load_at == "step_end" else 0
    loads = load_samples_mn(incisor_load_n, (np.arange(steps) + offset) * h)
    excitation = excitation_vector(jaw.muscles, excitations)
    excitation_at = None if controls is None else controls.schedule(jaw.muscles.names)
    recorder = _Recorder(replica)
    recorder.sample(0.0)
    at_rest, step = False, 0
    for step in range(1, steps + 1):
        if excitation_at is not None:
            excitation = excitation_at(step * h)
        recorder.distances(replica.step(None if loads is None else loads[step - 1], excitation))
        if step % settings.record_every == 0 or step == steps:
            recorder.sample(step * h)
            if rest and step * h >= rest.min_time_s and _tracked_speed_mm_s(replica, recorder.tracked) \
                    < rest.speed_mm_s:
                at_rest = True
                break
    return recorder.result(step, at_rest)


def simulate_planar(model: JawModel, excitations: Mapping[str, float], duration_s: float,
                    incisor_load_n: LoadFunction | None = None,
                    settings: PlanarReplicaSettings | None = None, include_bite_planes: bool = True,
                    controls=None):
    """Run the planar replica of ``model`` from ICP at rest; ``incisor_load_n(t)`` in N, ArtiSynth axes."""
    return run_planar_replica(planar_jaw(model, include_bite_planes), settings or PlanarReplicaSettings(),
                              excitations, duration_s, incisor_load_n, controls=controls)
