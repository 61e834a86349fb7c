"""The replica of the whole jaw-and-hyoid model (``jawlarynxdemo``), in numpy, stepped as ArtiSynth's
SymplecticEuler steps it.

Bodies: every dynamic body of the model (jaw, hyoid, thyroid, cricoid), each with ArtiSynth's
state: the pose (R, p) of its frame (the world frame at ICP) and the spatial velocity (v, w) of its
frame origin in world axes. Internally mm, kg, s and mN (model units), converted once.

Forces, at the step's start state: gravity at each centre of mass; every Peck muscle between any
two bodies (ground for the fixed ones), its excitation the input of the step; every membrane strand
and spring (linear, with damping); ArtiSynth's frame damping of each body (-d_t on the velocity of
its frame origin, -d_r on w); the food boluses (``FoodBolus.applyForces``: crushed at the start,
uncrushed once the bite point is farther than the diameter from its bite plane, then
k (diameter - distance) minus damping times the closing speed, crushed again within 0.001 mm); and
the velocity-product (Coriolis) forces of the frame-origin formulation.

Constraints: the cricothyroid hinge (five bilateral rows: the joint point and the axis), and the
jaw's one-sided surfaces (:mod:`jawport.joints.artisynth_tmj`: the curved articular surfaces, the
posterior and lateral walls, the bite planes), engaged where their point went through them.

One step t0 -> t0 + h (C14 ``MechSystemSolver.symplecticEuler``, docs/artisynth.md):

1. u* = u0 + h M^-1 f(q0, u0, t0), every force explicit;
2. the velocity correction u1 = argmin 1/2 (u - u*)^T M (u - u*) subject to the hinge's rows = 0
   and the engaged surfaces' rows >= 0, a mixed LCP solved exactly;
3. p += h v, R <- exp(h [w]) R for every body;
4. surfaces engaged where their point has d < 0, and the mass-weighted position projection onto
   the hinge and onto the surfaces deeper than the penetration tolerance.

``medial_walls`` adds the medial walls, disabled in ArtiSynth's model (the rows in question when
asking which constraint rows the recordings' older JawModel had).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from jawport.ground.errors import ModelError, SolverError
from jawport.joints.artisynth_tmj import (
    ArtisynthTmj,
    PlanarSurface,
    SegmentArrays,
    segment_arrays,
    segmented_distance_mm,
)
from jawport.models.frames import N_TO_MN
from jawport.models.types import HYOID_REFERENCE, INCISOR, JawModel
from jawport.muscles.peck import PeckArrays, peck_force_n
from jawport.porting.engines.planar_replica import (
    PENETRATION_TOL_MM,
    JawInertia,
    mass_matrix,
    project,
    rotation_of,
    solve_mixed_lcp,
    velocity_product_wrench,
)

N_M_S_TO_KG_MM2_S = 1e6
TRACKED = (INCISOR, HYOID_REFERENCE, "ltmj", "rtmj")
ExcitationFunction = Callable[[float], np.ndarray]


@dataclass(frozen=True)
class LarynxReplicaSettings:
    """``time_step_s`` (ArtiSynth's 0.1 ms), ``record_every`` steps per sample, the penetration
    tolerance and the lateral wall offset (None: the configuration's), and whether the medial
    walls (disabled in ArtiSynth) hold the condyles too."""

    time_step_s: float = 1e-4
    record_every: int = 10
    penetration_tol_mm: float = PENETRATION_TOL_MM
    lateral_wall_offset_mm: float | None = None
    medial_walls: bool = False


@dataclass(frozen=True)
class PointElements:
    """Two-point force elements (muscles or springs): each end's body (index; the last index is
    ground) and its point in that body's frame (mm)."""

    names: tuple[str, ...]
    body_a: np.ndarray
    local_a: np.ndarray
    body_b: np.ndarray
    local_b: np.ndarray


@dataclass(frozen=True)
class Surface:
    """One of the jaw's one-sided surfaces: its name, the jaw point it holds (jaw frame, mm) and
    either a plane (origin, normal) or ArtiSynth's segmented articular surface."""

    name: str
    point_mm: np.ndarray
    origin_mm: np.ndarray | None
    normal: np.ndarray | None
    segments: SegmentArrays | None

    def distance(self, point_mm: np.ndarray) -> tuple[float, np.ndarray]:
        if self.segments is not None:
            distance, normal = segmented_distance_mm(self.segments, point_mm)
            return float(distance), normal
        assert self.origin_mm is not None and self.normal is not None  # a plane
        return float((point_mm - self.origin_mm) @ self.normal), self.normal


@dataclass(frozen=True)
class Hinge:
    """The revolute joint: its two bodies, the joint point and the axis in each body's frame."""

    body_a: int
    body_b: int
    point_a_mm: np.ndarray
    point_b_mm: np.ndarray
    axis_a: np.ndarray
    axis_b: np.ndarray


@dataclass(frozen=True)
class Bolus:
    """An active food bolus: its name, contact point (jaw frame), bite plane and law (mm, N, s)."""

    name: str
    point_mm: np.ndarray
    plane: Surface
    diameter_mm: float
    stiffness_n_per_mm: float
    damping_n_s_per_mm: float
    crush_distance_mm: float
    crush_force_n: float | None = None


@dataclass(frozen=True)
class LarynxSystem:
    """Everything a step needs, in model units (mm, kg, s, mN)."""

    body_names: tuple[str, ...]
    inertias: tuple[JawInertia, ...]
    frame_damping_kg_s: np.ndarray
    rotary_damping_kg_mm2_s: np.ndarray
    gravity_mm_s2: np.ndarray
    muscles: PointElements
    peck: PeckArrays
    springs: PointElements
    spring_stiffness_mn_per_mm: np.ndarray
    spring_damping_mn_s_per_mm: np.ndarray
    spring_rest_mm: np.ndarray
    surfaces: tuple[Surface, ...]
    hinges: tuple[Hinge, ...]
    boluses: tuple[Bolus, ...]
    tracked: dict[str, tuple[int, np.ndarray]]

    @property
    def body_count(self) -> int:
        return len(self.body_names)

    @cached_property
    def surface_points_mm(self) -> np.ndarray:
        return np.array([surface.point_mm for surface in self.surfaces]).reshape(-1, 3)

    @cached_property
    def planar_surfaces(self) -> np.ndarray:
        return np.array([surface.segments is None for surface in self.surfaces], dtype=bool)

    @cached_property
    def planar_normals(self) -> np.ndarray:
        return np.array([s.normal for s in self.surfaces if s.segments is None]).reshape(-1, 3)

    @cached_property
    def planar_origins_mm(self) -> np.ndarray:
        return np.array([s.origin_mm for s in self.surfaces if s.segments is None]).reshape(-1, 3)


def larynx_system(model: JawModel, settings: LarynxReplicaSettings = LarynxReplicaSettings()) -> LarynxSystem:
    """The replica's data of the whole model ``model``."""
    if model.artisynth.larynx is None:
        raise ModelError(f"the jaw-and-hyoid replica runs the whole model (jawlarynxdemo), not {model.artisynth.name}")
    bodies = model.dynamic_bodies
    index = {b.name: k for k, b in enumerate(bodies)}
    larynx = model.artisynth.larynx
    inertias = tuple(JawInertia(b.mass_kg, np.array(b.com_mm, float), np.array(b.inertia_kg_mm2, float))
                     for b in bodies)
    frame = np.array([model.damping_translational if b.name == "jaw" else larynx.damping_translational_n_s_per_m
                      for b in bodies])
    rotary = np.array([model.damping_rotational if b.name == "jaw" else larynx.damping_rotational_n_m_s_per_rad
                       for b in bodies]) * N_M_S_TO_KG_MM2_S
    surfaces = _surfaces(model, settings)
    by_name = {s.name: s for s in surfaces}
    return LarynxSystem(
        body_names=tuple(index), inertias=inertias, frame_damping_kg_s=frame, rotary_damping_kg_mm2_s=rotary,
        gravity_mm_s2=np.array(model.gravity_mm_s2, float),
        muscles=_elements([(m.name, m.origin_body, m.origin_mm, m.insertion_body, m.insertion_mm)
                           for m in model.muscles], index),
        peck=PeckArrays.from_parameters([m.peck for m in model.muscles]),
        springs=_elements([(s.name, s.body_a, s.point_a_mm, s.body_b, s.point_b_mm) for s in model.springs], index),
        spring_stiffness_mn_per_mm=np.array([s.stiffness_n_per_m for s in model.springs]),
        spring_damping_mn_s_per_mm=np.array([s.damping_n_s_per_m for s in model.springs]),
        spring_rest_mm=np.array([s.rest_length_mm for s in model.springs]),
        surfaces=surfaces,
        hinges=tuple(_hinge(j, index) for j in model.joints),
        boluses=tuple(_bolus(b, model, by_name) for b in model.boluses if b.active),
        tracked={name: (index[model.marker(name).body], np.array(model.marker(name).position_mm, float))
                 for name in TRACKED},
    )


def _elements(rows, index: dict[str, int]) -> PointElements:
    ground = len(index)
    return PointElements(tuple(r[0] for r in rows),
                         np.array([index.get(r[1], ground) for r in rows], dtype=int),
                         np.array([r[2] for r in rows], float).reshape(-1, 3),
                         np.array([index.get(r[3], ground) for r in rows], dtype=int),
                         np.array([r[4] for r in rows], float).reshape(-1, 3))


def _surfaces(model: JawModel, settings: LarynxReplicaSettings) -> tuple[Surface, ...]:
    import dataclasses

    from jawport.joints.artisynth_tmj import medial_wall
    from jawport.porting.ported.tmj import artisynth_tmj_of

    configured = model
    if settings.lateral_wall_offset_mm is not None:
        configured = dataclasses.replace(model, artisynth=dataclasses.replace(
            model.artisynth, lateral_wall_offset_mm=settings.lateral_wall_offset_mm))
    tmj: ArtisynthTmj = artisynth_tmj_of(configured)
    surfaces = list(tmj.surfaces)
    if settings.medial_walls:
        surfaces += [medial_wall("LMED", "ltmj", model.marker("ltmj").position_mm, "left"),
                     medial_wall("RMED", "rtmj", model.marker("rtmj").position_mm, "right")]
    return tuple(_surface(s, model) for s in surfaces)


def _surface(surface, model: JawModel) -> Surface:
    point = np.array(model.marker(surface.marker).position_mm, float)
    if isinstance(surface, PlanarSurface):
        return Surface(surface.name, point, np.array(surface.origin_mm, float), np.array(surface.normal, float), None)
    return Surface(surface.name, point, None, None, segment_arrays(surface))


def _hinge(joint, index: dict[str, int]) -> Hinge:
    point, axis = np.array(joint.point_mm, float), np.array(joint.axis, float)
    return Hinge(index[joint.body_a], index[joint.body_b], point, point.copy(), axis, axis.copy())


def _bolus(bolus, model: JawModel, surfaces: dict[str, Surface]) -> Bolus:
    if bolus.plane not in surfaces:
        raise ModelError(f"bolus {bolus.name!r} names bite plane {bolus.plane!r}, which the model does not have")
    crush_force = None if bolus.crush_force_fraction is None else bolus.crush_force_fraction * bolus.max_resistance_n
    return Bolus(bolus.name, np.array(model.marker(bolus.contact_marker).position_mm, float), surfaces[bolus.plane],
                 bolus.diameter_mm, bolus.stiffness_n_per_mm, bolus.damping_n_s_per_mm, bolus.crush_distance_mm,
                 crush_force)


# ---------------------------------------------------------------- state and forces


@dataclass
class BodyStates:
    """Poses and velocities of the dynamic bodies, with ground appended as the last entry."""

    rotations: np.ndarray
    translations: np.ndarray
    velocities: np.ndarray  # (n + 1, 6): v, w

    @classmethod
    def at_rest(cls, count: int) -> "BodyStates":
        return cls(np.repeat(np.eye(3)[None], count + 1, axis=0), np.zeros((count + 1, 3)), np.zeros((count + 1, 6)))

    def world(self, bodies: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World points and their levers from their bodies' frame origins."""
        levers = np.einsum("nij,nj->ni", self.rotations[bodies], local)
        return levers + self.translations[bodies], levers

    def point_velocity(self, bodies: np.ndarray, levers: np.ndarray) -> np.ndarray:
        velocity = self.velocities[bodies]
        return velocity[:, :3] + _cross(velocity[:, 3:], levers)


def _element_geometry(states: BodyStates, elements: PointElements):
    xa, ra = states.world(elements.body_a, elements.local_a)
    xb, rb = states.world(elements.body_b, elements.local_b)
    span = xb - xa
    length = np.linalg.norm(span, axis=1)
    unit = span / length[:, None]
    speed = ((states.point_velocity(elements.body_b, rb) - states.point_velocity(elements.body_a, ra)) * unit).sum(1)
    return length, speed, unit, ra, rb


def _add_tensions(wrench: np.ndarray, elements: PointElements, tension_mn, unit, ra, rb) -> None:
    """A tension pulls each end toward the other: +T u on end a, -T u on end b."""
    force = tension_mn[:, None] * unit
    np.add.at(wrench[:, :3], elements.body_a, force)
    np.add.at(wrench[:, 3:], elements.body_a, _cross(ra, force))
    np.add.at(wrench[:, :3], elements.body_b, -force)
    np.add.at(wrench[:, 3:], elements.body_b, -_cross(rb, force))


@dataclass
class BolusState:
    crushed: bool = True
    force_n: float = 0.0


def bolus_force_n(bolus: Bolus, state: BolusState, distance_mm: float, speed_mm_s: float) -> float:
    """FoodBolus.applyForces: the force norm (N) along the bite plane's normal, updating ``state``."""
    if state.crushed:
        state.crushed = not distance_mm > bolus.diameter_mm
        state.force_n = 0.0
        return 0.0
    if distance_mm >= bolus.diameter_mm:
        state.force_n = 0.0
    elif distance_mm < bolus.crush_distance_mm:
        state.crushed, state.force_n = True, 0.0
    else:
        squeeze = bolus.stiffness_n_per_mm * (bolus.diameter_mm - distance_mm)
        state.force_n = squeeze - bolus.damping_n_s_per_mm * speed_mm_s if speed_mm_s < 0 else squeeze
        if bolus.crush_force_n is not None and state.force_n > bolus.crush_force_n:
            state.crushed = True  # after this step's force
    return state.force_n


# ---------------------------------------------------------------- the stepper


@dataclass
class StepRecord:
    """What one step leaves to record: tensions (N) and constraint forces (N) by surface."""

    muscle_tension_n: np.ndarray
    surface_force_n: np.ndarray


class LarynxReplica:
    """One run's state (bodies, engaged surfaces, boluses) and its SymplecticEuler step."""

    def __init__(self, system: LarynxSystem, settings: LarynxReplicaSettings):
        if not settings.time_step_s > 0:
            raise ModelError(f"time step must be positive, got {settings.time_step_s}")
        self.system, self.settings = system, settings
        self.states = BodyStates.at_rest(system.body_count)
        self.boluses = [BolusState() for _ in system.boluses]
        self.engaged = np.zeros(len(system.surfaces), dtype=bool)
        self.velocity_active = np.zeros(0, dtype=bool)
        self.position_active = np.zeros(0, dtype=bool)
        self.surface_force_n = np.zeros(len(system.surfaces))

    # -- forces

    def wrenches(self, excitation: np.ndarray, masses) -> tuple[np.ndarray, np.ndarray]:
        """[force; moment about the frame origin] on each body (mN, mN*mm) and the muscle tensions (N)."""
        system, states = self.system, self.states
        n = system.body_count
        wrench = np.zeros((n + 1, 6))
        length, speed, unit, ra, rb = _element_geometry(states, system.muscles)
        tension_n = peck_force_n(length, speed, excitation, system.peck)
        _add_tensions(wrench, system.muscles, tension_n * N_TO_MN, unit, ra, rb)
        length, speed, unit, ra, rb = _element_geometry(states, system.springs)
        spring = (system.spring_stiffness_mn_per_mm * (length - system.spring_rest_mm)
                  + system.spring_damping_mn_s_per_mm * speed)
        _add_tensions(wrench, system.springs, spring, unit, ra, rb)
        for k, ((matrix, com), inertia) in enumerate(zip(masses, system.inertias)):
            weight = inertia.mass_kg * system.gravity_mm_s2
            u = states.velocities[k]
            wrench[k, :3] += weight - system.frame_damping_kg_s[k] * u[:3]
            wrench[k, 3:] += _cross(com, weight) - system.rotary_damping_kg_mm2_s[k] * u[3:]
            wrench[k] += velocity_product_wrench(inertia.mass_kg, matrix, com, u)
        self._add_boluses(wrench)
        return wrench[:n], tension_n

    def _add_boluses(self, wrench: np.ndarray) -> None:
        states = self.states
        for bolus, state in zip(self.system.boluses, self.boluses):
            lever = states.rotations[0] @ bolus.point_mm
            point = lever + states.translations[0]
            distance, normal = bolus.plane.distance(point)
            velocity = states.velocities[0, :3] + _cross(states.velocities[0, 3:], lever)
            force = bolus_force_n(bolus, state, distance, float(velocity @ normal)) * N_TO_MN * normal
            wrench[0, :3] += force
            wrench[0, 3:] += _cross(lever, force)

    # -- constraints

    def _surface_rows(self, which: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distances and rows (over all bodies' velocities) of the chosen jaw surfaces."""
        distances, rows = self._all_surface_rows()
        return distances[which], rows[which]

    def _all_surface_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """Every jaw surface's signed distance (mm) and row [n, r x n] on the jaw's velocity."""
        system, states = self.system, self.states
        levers = system.surface_points_mm @ states.rotations[0].T
        points = levers + states.translations[0]
        distances = np.empty(len(levers))
        normals = np.empty_like(levers)
        planar = system.planar_surfaces
        normals[planar] = system.planar_normals
        distances[planar] = ((points[planar] - system.planar_origins_mm) * system.planar_normals).sum(1)
        for k in np.flatnonzero(~planar):
            distances[k], normals[k] = system.surfaces[k].distance(points[k])
        rows = np.zeros((len(levers), 6 * system.body_count))
        rows[:, :3], rows[:, 3:6] = normals, _cross(levers, normals)
        return distances, rows

    def _hinge_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """The hinges' rows (the joint point's three velocities, the two angular velocities across
        the axis) and their position errors (rows dq = -error corrects them)."""
        states, n = self.states, self.system.body_count
        rows, errors = np.zeros((5 * len(self.system.hinges), 6 * n)), np.zeros(5 * len(self.system.hinges))
        for h, hinge in enumerate(self.system.hinges):
            a, b = 6 * hinge.body_a, 6 * hinge.body_b
            ra = states.rotations[hinge.body_a] @ hinge.point_a_mm
            rb = states.rotations[hinge.body_b] @ hinge.point_b_mm
            axis_a = states.rotations[hinge.body_a] @ hinge.axis_a
            axis_b = states.rotations[hinge.body_b] @ hinge.axis_b
            block = rows[5 * h:5 * h + 5]
            block[:3, a:a + 3] += _EYE3
            block[:3, a + 3:a + 6] -= _skew(ra)
            block[:3, b:b + 3] -= _EYE3
            block[:3, b + 3:b + 6] += _skew(rb)
            across = np.array(_perpendiculars(axis_a))
            block[3:, a + 3:a + 6] += across
            block[3:, b + 3:b + 6] -= across
            errors[5 * h:5 * h + 3] = ra + states.translations[hinge.body_a] - rb - states.translations[hinge.body_b]
            errors[5 * h + 3:5 * h + 5] = -(across @ _cross(axis_a, axis_b))
        return rows, errors

    # -- the step

    def step(self, excitation: np.ndarray) -> StepRecord:
        h = self.settings.time_step_s
        states, n = self.states, self.system.body_count
        masses = [mass_matrix(inertia, states.rotations[k]) for k, inertia in enumerate(self.system.inertias)]
        inverse = [np.linalg.inv(matrix) for matrix, _ in masses]
        wrench, tension_n = self.wrenches(excitation, masses)
        free_velocity = states.velocities[:n] + h * np.array([inv @ w for inv, w in zip(inverse, wrench)])
        velocity = self._corrected_velocity(free_velocity.reshape(-1), inverse, h)
        states.velocities[:n] = velocity.reshape(n, 6)
        states.translations[:n] += h * states.velocities[:n, :3]
        for k in range(n):
            states.rotations[k] = rotation_of(h * states.velocities[k, 3:]) @ states.rotations[k]
        self._corrected_position(inverse)
        return StepRecord(tension_n, self.surface_force_n.copy())

    def _constraints(self, surfaces: tuple[np.ndarray, np.ndarray] | None = None):
        """The hinge's rows and the engaged surfaces' (from ``surfaces``, every surface's distances and
        rows, when given), with which rows are bilateral, the hinge errors and the surfaces' distances."""
        hinge_rows, hinge_errors = self._hinge_rows()
        distances, surface_rows = (self._surface_rows(self.engaged) if surfaces is None
                                   else (surfaces[0][self.engaged], surfaces[1][self.engaged]))
        rows = np.vstack([hinge_rows, surface_rows])
        free = np.concatenate([np.ones(len(hinge_rows), bool), np.zeros(len(surface_rows), bool)])
        return rows, free, hinge_errors, distances

    def _corrected_velocity(self, free_velocity: np.ndarray, inverse, h: float) -> np.ndarray:
        """u1 from u*: the mass-weighted correction onto the hinge and the engaged surfaces; the
        surfaces' impulses over the step are their constraint forces."""
        rows, free, _, _ = self._constraints()
        self.surface_force_n = np.zeros(len(self.system.surfaces))
        if not len(rows):
            return free_velocity
        mapped = _block_solve(inverse, rows.T)
        guess = self.velocity_active if len(self.velocity_active) == len(rows) else free.copy()
        impulses, self.velocity_active = solve_mixed_lcp(rows @ mapped, rows @ free_velocity, free, guess)
        self.surface_force_n[self.engaged] = impulses[~free] / h / N_TO_MN
        return free_velocity + mapped @ impulses

    def _corrected_position(self, inverse) -> None:
        surfaces = self._all_surface_rows()
        self.engaged = surfaces[0] < 0.0
        rows, free, hinge_errors, held = self._constraints(surfaces)
        if not len(rows):
            return
        tol = self.settings.penetration_tol_mm
        rhs = np.concatenate([-hinge_errors, np.where(held < -tol, -(held + tol), 0.0)])
        guess = self.position_active if len(self.position_active) == len(rows) else free.copy()
        shift, active = project(_block_solve(inverse, rows.T), np.zeros(rows.shape[1]), rows, rhs, free, guess)
        self.position_active = active
        states, n = self.states, self.system.body_count
        shift = shift.reshape(n, 6)
        states.translations[:n] += shift[:, :3]
        for k in range(n):
            states.rotations[k] = rotation_of(shift[k, 3:]) @ states.rotations[k]

    def tracked_mm(self) -> dict[str, np.ndarray]:
        out = {}
        for name, (body, local) in self.system.tracked.items():
            out[name] = self.states.rotations[body] @ local + self.states.translations[body]
        return out


_NEXT, _LAST = np.array([1, 2, 0]), np.array([2, 0, 1])
_EYE3 = np.eye(3)


def _skew(a: np.ndarray) -> np.ndarray:
    """[a]x: _skew(a) @ b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors or row-wise for (n, 3) arrays (numpy.cross is slow on small arrays)."""
    return a[..., _NEXT] * b[..., _LAST] - a[..., _LAST] * b[..., _NEXT]


def _pair_row(n: int, hinge: Hinge, row_a: np.ndarray, row_b: np.ndarray) -> np.ndarray:
    row = np.zeros(6 * n)
    row[6 * hinge.body_a:6 * hinge.body_a + 6] += row_a
    row[6 * hinge.body_b:6 * hinge.body_b + 6] -= row_b
    return row


def _perpendiculars(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    first = _cross(axis, helper)
    first /= np.linalg.norm(first)
    return first, _cross(axis, first)


def _block_solve(inverse, columns: np.ndarray) -> np.ndarray:
    """M^-1 columns for the block-diagonal M whose blocks' inverses are ``inverse``."""
    out = np.empty_like(columns)
    for k, inv in enumerate(inverse):
        out[6 * k:6 * k + 6] = inv @ columns[6 * k:6 * k + 6]
    return out


# ---------------------------------------------------------------- runs


@dataclass(frozen=True)
class LarynxResult:
    """A run: sample times (s); displacements from ICP of the tracked markers (mm, ArtiSynth frame);
    the active boluses' force norms (N); the jaw surfaces' constraint forces (N, by name); the
    muscle tensions (N, by name); each dynamic body's pose, (n, 3, 3) rotations and (n, 3)
    translations (mm) that take its points from where they are at ICP to where they are
    (x = R x_ICP + t)."""

    times_s: np.ndarray
    displacements_mm: dict[str, np.ndarray]
    bolus_force_n: dict[str, np.ndarray]
    surface_force_n: dict[str, np.ndarray]
    muscle_tension_n: dict[str, np.ndarray]
    rotations: dict[str, np.ndarray]
    translations_mm: dict[str, np.ndarray]
    notes: tuple[str, ...] = field(default=())


def simulate_larynx(model: JawModel, excitations: ExcitationFunction, duration_s: float,
                    settings: LarynxReplicaSettings = LarynxReplicaSettings()) -> LarynxResult:
    """The whole model from ICP at rest for ``duration_s``; ``excitations(t)`` gives every muscle's
    excitation (model order); a step from t0 takes the value at t0, as the ArtiSynth of the chewing
    recordings applied its input probes (their recorded net excitation at t is the probes' value at
    t - 0.1 ms). An object with ``at(times)`` is evaluated at every step's start at once."""
    system = larynx_system(model, settings)
    replica = LarynxReplica(system, settings)
    h = settings.time_step_s
    steps = int(round(duration_s / h))
    schedule = excitations.at(h * np.arange(steps)) if hasattr(excitations, "at") else None
    start = replica.tracked_mm()
    tracks: list | np.ndarray
    boluses: list | np.ndarray
    surfaces: list | np.ndarray
    tensions: list | np.ndarray
    times, tracks, boluses, surfaces, tensions, rotations, translations = [], [], [], [], [], [], []
    bodies = system.body_count
    for k in range(1, steps + 1):
        excitation = schedule[k - 1] if schedule is not None else np.asarray(excitations((k - 1) * h), float)
        record = replica.step(excitation)
        if k % settings.record_every:
            continue
        now = replica.tracked_mm()
        if not all(np.isfinite(v).all() for v in now.values()):
            raise SolverError(f"the jaw-and-hyoid replica went non-finite at t={k * h:.4f} s")
        times.append(k * h)
        tracks.append([now[name] - start[name] for name in TRACKED])
        boluses.append([state.force_n for state in replica.boluses])
        surfaces.append(record.surface_force_n)
        tensions.append(record.muscle_tension_n)
        rotations.append(replica.states.rotations[:bodies].copy())
        translations.append(replica.states.translations[:bodies].copy())
    tracks, boluses = np.array(tracks), np.array(boluses).reshape(len(times), -1)
    poses = np.array(rotations).reshape(-1, bodies, 3, 3), np.array(translations).reshape(-1, bodies, 3)
    surfaces, tensions = np.array(surfaces), np.array(tensions)
    return LarynxResult(
        times_s=np.array(times),
        displacements_mm={name: tracks[:, k] for k, name in enumerate(TRACKED)},
        bolus_force_n={b.name: boluses[:, k] for k, b in enumerate(system.boluses)},
        surface_force_n={s.name: surfaces[:, k] for k, s in enumerate(system.surfaces)},
        muscle_tension_n={name: tensions[:, k] for k, name in enumerate(system.muscles.names)},
        rotations={name: poses[0][:, k] for k, name in enumerate(system.body_names)},
        translations_mm={name: poses[1][:, k] for k, name in enumerate(system.body_names)},
    )
