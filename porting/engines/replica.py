"""The ArtiSynth-faithful jaw in DART: Peck muscles, ArtiSynth's unilateral TMJ, jaw damping.

The jaw is the only dynamic body of a dartpy skeleton (a FreeJoint). Its body frame is
ArtiSynth's jaw frame: at ICP it coincides with the world origin, and the centre of mass,
mass and inertia are the fact sheet's. Everything inside DART is SI (x anterior, y up,
z right, m), converted once with :mod:`jawport.models.frames`; trajectories come back in
ArtiSynth's frame and millimetres.

Forces, applied each step to the jaw as one external wrench (``setExtForce`` at the body
origin plus ``setExtTorque``, world frame):

- the 24 Peck muscles (:mod:`jawport.muscles.peck`), straight lines from the fixed bodies'
  attachment to the jaw's, excitation used as activation as in ArtiSynth;
- ArtiSynth's frame damping: ``Frame.applyForces`` adds -d_t * v and -d_r * w, where v is the
  velocity of the *body frame origin* (ArtiSynth's FrameState velocity), not of the centre of
  mass. The jaw's frame origin is the world origin at ICP (the meshes are in world
  coordinates and the body pose starts at identity), 85-95 mm from the condyles, so the
  translational damping (403 N*s/m) also resists rotation about the condyles;
- an optional load on the lower incisor;
- the TMJ constraint impulses (below), divided by the step.

Integration and constraints. Each step of size h solves, in DART's generalized
coordinates (DART's mass matrix M, Coriolis-and-gravity vector C, world Jacobian of the
body origin), the velocity update with the damping taken implicitly,

    (M + h D) v+ = M v + h (tau_muscles + tau_load - C) + J^T lambda,

and the frictionless unilateral contact problem of the point-on-surface constraints
(:mod:`jawport.joints.artisynth_tmj`) as a linear complementarity problem on the impulses:
lambda >= 0, J v+ + phi/h >= 0, lambda . (J v+ + phi/h) = 0, where phi is the signed distance
(negative = penetration) of each condyle (or bite) point and J the rows n . (velocity of the
point). Requiring phi + h J v+ >= 0 makes every constraint hold to first order at the end of
the step; the residual is the second-order drift of the curved motion (of order
h^2 * |v|^2 / r), well under 1e-3 mm at the speeds of jaw opening, and it is removed the
next step (measured: under 1e-5 mm of penetration in the passive, maximal-opening and
loaded runs). Surfaces farther than ``CONSTRAINT_MARGIN_MM`` from their point are left out
of the step's problem. The LCP (at most eight rows, one body) is solved exactly as a non-negative least
squares problem (SciPy ``nnls`` on the Cholesky factor of J (M + h D)^-1 J^T). The forces
that realise v+ (muscles, damping at v+, constraint impulses / h) are then handed to DART,
whose semi-implicit Euler step reproduces v+ and integrates the pose on SE(3).

Why implicit damping: the rotary damping over the smallest principal inertia is about
1.2e4 1/s, so an explicit treatment at ArtiSynth's 1e-4 s would sit near its stability
limit; ArtiSynth's RK4 is stable there. The motion is overdamped and close to quasi-static,
so a first-order scheme with the damping implicit converges to the same trajectory at steps
larger than ArtiSynth's: the default 2.5e-4 s (active runs) changes the maximal-opening
incisor path by about 0.005 mm when halved; slower, passive runs use longer steps (see
:data:`STIFFNESS_TIME_STEP_S` and :mod:`jawport.porting.methods.passive_opening`), each with its
step-halving figure in the tests.

Why not DART's own contact: DART's constraint solver needs collision shapes and would treat
the articular surface as a mesh or primitive contact with its own softness and error
reduction; the point-on-surface LCP above is exact for one body and needs none.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from jawport.ground.budget import WallTimeBudget
from jawport.ground.errors import ModelError, SolverError
from jawport.ground.terminal import report_progress
from jawport.joints.artisynth_tmj import (
    ArtisynthTmj,
    PlanarSurface,
    SegmentArrays,
    SegmentedSurface,
    segment_arrays,
    segmented_distance_mm,
)
from jawport.models import frames
from jawport.models.excitations import THESIS_OPENERS, excitation_values
from jawport.models.types import INCISOR, TRACKED_MARKERS, JawModel
from jawport.muscles.peck import PeckArrays, peck_force_n
from jawport.porting.ported.tmj import artisynth_tmj_of

# Step-halving (tests/test_dart_replica.py): maximal opening 2.5e-4 s vs 1.25e-4 s and the
# passive-stiffness load 2e-3 s vs 1e-3 s differ by a few micrometres along the incisor path.
DEFAULT_TIME_STEP_S = 2.5e-4
STIFFNESS_TIME_STEP_S = 2e-3
CONSTRAINT_MARGIN_MM = 2.0
LCP_REGULARISATION = 1e-10


@dataclass(frozen=True)
class ReplicaSettings:
    """Numerical choices of the replica; ``record_every`` steps go into the trajectory."""

    time_step_s: float = DEFAULT_TIME_STEP_S
    include_bite_planes: bool = True
    record_every: int = 10


@dataclass(frozen=True)
class ReplicaGeometry:
    """SI (DART frame) data of the replica, derived once from the neutral model."""

    muscle_names: tuple[str, ...]
    fixed_points_m: np.ndarray
    jaw_points_local_m: np.ndarray
    peck: PeckArrays
    marker_local_m: dict[str, np.ndarray]
    tmj: ArtisynthTmj
    damping_translational_n_s_per_m: float
    damping_rotational_n_m_s_per_rad: float
    surface_names: tuple[str, ...]
    surface_points_local_m: np.ndarray
    planar_index: np.ndarray
    planar_origins_mm: np.ndarray
    planar_normals: np.ndarray
    segmented_index: tuple[int, ...]
    segmented_arrays: tuple[SegmentArrays, ...]


@dataclass
class Replica:
    """A built replica: the dartpy world, skeleton and jaw body plus the geometry."""

    world: Any  # dartpy.simulation.World (dartpy has no type stubs)
    skeleton: Any  # its dartpy.dynamics.Skeleton
    body: Any  # the jaw's dartpy.dynamics.BodyNode
    geometry: ReplicaGeometry
    settings: ReplicaSettings


@dataclass(frozen=True)
class ReplicaResult:
    """A replica run. Trajectories are ArtiSynth frame, mm; ``times_s`` their sample times.

    ``min_distance_mm`` is the smallest signed distance of each TMJ surface's point over
    every step (negative = penetration); ``muscle_lengths_mm`` are the final lengths and
    ``length_history_mm`` the lengths at the sample times (samples x muscles, model order).
    ``surface_forces_n`` holds each surface's force on its point over the step ending at each sample
    (samples x 3, N, SI and OpenSim's frame; zeros at the first sample) and ``surface_points`` the
    point (marker) each surface holds; both are empty where the replica does not record them.
    """

    times_s: np.ndarray
    trajectories_mm: dict[str, np.ndarray]
    muscle_lengths_mm: dict[str, float]
    length_history_mm: np.ndarray
    min_distance_mm: dict[str, float]
    steps: int
    stopped_at_rest: bool = False
    notes: tuple[str, ...] = field(default=())
    surface_forces_n: dict[str, np.ndarray] = field(default_factory=dict)
    surface_points: dict[str, str] = field(default_factory=dict)

    def gape_mm(self) -> np.ndarray:
        """Vertical opening of the lower incisor from its first sample (positive opens)."""
        z = self.trajectories_mm[INCISOR][:, 2]
        return z[0] - z


def _muscle_geometry(model: JawModel):
    ends = [m.ends(model.dynamic_body.name) for m in model.muscles]
    return (frames.point_to_si(np.array([e.fixed_mm for e in ends])),
            frames.point_to_si(np.array([e.jaw_mm for e in ends])))


def replica_geometry(model: JawModel, settings: ReplicaSettings) -> ReplicaGeometry:
    """Everything the replica needs, in SI; jaw-local points equal world points at ICP."""
    fixed, moving = _muscle_geometry(model)
    tmj = artisynth_tmj_of(model, include_bite_planes=settings.include_bite_planes)
    names = set(TRACKED_MARKERS) | set(tmj.markers)
    markers = {name: frames.point_to_si(model.marker(name).position_mm) for name in names}
    return ReplicaGeometry(
        muscle_names=tuple(m.name for m in model.muscles),
        fixed_points_m=fixed,
        jaw_points_local_m=moving,
        peck=PeckArrays.from_parameters([m.peck for m in model.muscles]),
        marker_local_m=markers,
        tmj=tmj,
        damping_translational_n_s_per_m=model.damping_translational,
        damping_rotational_n_m_s_per_rad=model.damping_rotational,
        **_surface_arrays(tmj, markers),
    )


def _surface_arrays(tmj: ArtisynthTmj, markers: dict[str, np.ndarray]) -> dict:
    planar = [i for i, s in enumerate(tmj.surfaces) if isinstance(s, PlanarSurface)]
    segmented = [i for i in range(len(tmj.surfaces)) if i not in planar]
    return dict(
        surface_names=tuple(s.name for s in tmj.surfaces),
        surface_points_local_m=np.array([markers[s.marker] for s in tmj.surfaces]),
        planar_index=np.array(planar, dtype=int),
        planar_origins_mm=np.array([cast(PlanarSurface, tmj.surfaces[i]).origin_mm for i in planar]).reshape(-1, 3),
        planar_normals=np.array([cast(PlanarSurface, tmj.surfaces[i]).normal for i in planar]).reshape(-1, 3),
        segmented_index=tuple(segmented),
        segmented_arrays=tuple(segment_arrays(cast(SegmentedSurface, tmj.surfaces[i])) for i in segmented),
    )


def build_replica(model: JawModel, settings: ReplicaSettings | None = None) -> Replica:
    """A dartpy world with the jaw on a FreeJoint at ICP, gravity on, no collision shapes."""
    import dartpy as dart

    settings = settings or ReplicaSettings()
    body_data = model.dynamic_body
    world = dart.simulation.World()
    world.setTimeStep(settings.time_step_s)
    world.setGravity(frames.vector_to_si(np.array(model.gravity_mm_s2)) * frames.MM_TO_M)
    skeleton = dart.dynamics.Skeleton("artisynth_jaw_replica")
    _, body = skeleton.createFreeJointAndBodyNodePair(
        None, dart.dynamics.FreeJointProperties(), dart.dynamics.BodyNodeProperties())
    body.setName(body_data.name)
    body.setInertia(dart.dynamics.Inertia(
        body_data.mass_kg, frames.point_to_si(body_data.com_mm),
        frames.inertia_to_si(body_data.inertia_kg_mm2)))
    world.addSkeleton(skeleton)
    return Replica(world, skeleton, body, replica_geometry(model, settings), settings)


@dataclass(frozen=True)
class BodyState:
    """Pose and velocity of the jaw in the world (SI): x_w = R x_local + t."""

    rotation: np.ndarray
    translation_m: np.ndarray
    angular_rad_s: np.ndarray
    origin_velocity_m_s: np.ndarray
    jacobian: np.ndarray
    velocities: np.ndarray


def body_state(replica: Replica) -> BodyState:
    transform = replica.body.getWorldTransform()
    jacobian = replica.body.getWorldJacobian(np.zeros(3))
    velocities = replica.skeleton.getVelocities()
    twist = jacobian @ velocities
    return BodyState(transform.rotation(), transform.translation(), twist[:3], twist[3:],
                     jacobian, velocities)


def _check_finite(replica: Replica, state: BodyState, time_s: float) -> None:
    """Refuse a state that went non-finite (a load or excitation that overwhelms the model)."""
    positions = np.asarray(replica.skeleton.getPositions(), dtype=float)
    if not (np.isfinite(positions).all() and np.isfinite(state.velocities).all()):
        raise SolverError(f"replica: the jaw's state went non-finite by t = {time_s:.4g} s: the loads or excitations "
                          "overwhelm the model")


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (..., 3) arrays (numpy.cross is slow on small arrays)."""
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], axis=-1)


def world_points(state: BodyState, local_m: np.ndarray) -> np.ndarray:
    return local_m @ state.rotation.T + state.translation_m


def point_velocities(state: BodyState, points_m: np.ndarray) -> np.ndarray:
    return state.origin_velocity_m_s + _cross(state.angular_rad_s, points_m - state.translation_m)


def muscle_lengths_mm(replica: Replica, state: BodyState) -> np.ndarray:
    jaw = world_points(state, replica.geometry.jaw_points_local_m)
    return np.linalg.norm(jaw - replica.geometry.fixed_points_m, axis=1) / frames.MM_TO_M


def muscle_wrench(replica: Replica, state: BodyState, activation: np.ndarray) -> np.ndarray:
    """World wrench [moment about the body origin; force] of all Peck muscles (N*m, N)."""
    geometry = replica.geometry
    jaw = world_points(state, geometry.jaw_points_local_m)
    span = jaw - geometry.fixed_points_m
    length = np.linalg.norm(span, axis=1)
    unit = span / length[:, None]
    speed = np.einsum("ij,ij->i", point_velocities(state, jaw), unit)
    tension = peck_force_n(length / frames.MM_TO_M, speed / frames.MM_TO_M, activation, geometry.peck)
    forces = -tension[:, None] * unit
    moment = _cross(jaw - state.translation_m, forces).sum(axis=0)
    return np.concatenate([moment, forces.sum(axis=0)])


def point_wrench(state: BodyState, point_m: np.ndarray, force_n: np.ndarray) -> np.ndarray:
    return np.concatenate([_cross(point_m - state.translation_m, force_n), force_n])


def damping_matrix(replica: Replica, state: BodyState) -> np.ndarray:
    """Generalized damping J^T diag(d_r I, d_t I) J of ArtiSynth's frame damping."""
    geometry = replica.geometry
    diagonal = np.repeat([geometry.damping_rotational_n_m_s_per_rad,
                          geometry.damping_translational_n_s_per_m], 3)
    return state.jacobian.T @ (diagonal[:, None] * state.jacobian)


@dataclass(frozen=True)
class SurfaceDistances:
    """Signed distance (mm, negative = penetration) of each TMJ surface's point, its SI
    normal and the point's world position (m), in the order of the surfaces."""

    names: tuple[str, ...]
    distance_mm: np.ndarray
    normals: np.ndarray
    points_m: np.ndarray


def surface_distances(replica: Replica, state: BodyState) -> SurfaceDistances:
    geometry = replica.geometry
    points = world_points(state, geometry.surface_points_local_m)
    points_mm = frames.point_from_si(points)
    distance = np.empty(len(points))
    normals = np.empty((len(points), 3))
    planar = geometry.planar_index
    distance[planar] = np.einsum("ij,ij->i", points_mm[planar] - geometry.planar_origins_mm,
                                 geometry.planar_normals)
    normals[planar] = geometry.planar_normals
    for index, arrays in zip(geometry.segmented_index, geometry.segmented_arrays):
        d, n = segmented_distance_mm(arrays, points_mm[index])
        distance[index], normals[index] = d, n
    return SurfaceDistances(geometry.surface_names, distance, frames.vector_to_si(normals), points)


@dataclass(frozen=True)
class ContactRows:
    """Constraint rows of the surfaces near their points: distances (m) and Jacobian rows."""

    distance_m: np.ndarray
    rows: np.ndarray
    near: np.ndarray
    normals: np.ndarray


def contact_rows(state: BodyState, distances: SurfaceDistances) -> ContactRows:
    near = distances.distance_mm <= CONSTRAINT_MARGIN_MM
    normals = distances.normals[near]
    levers = distances.points_m[near] - state.translation_m
    rows = np.concatenate([_cross(levers, normals), normals], axis=1) @ state.jacobian
    return ContactRows(distances.distance_mm[near] * frames.MM_TO_M, rows, near, normals)


def solve_lcp(matrix: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """lambda >= 0 with w = matrix lambda + offset >= 0 and lambda . w = 0 (matrix SPD).

    Solved as min 0.5 l^T G l + q^T l over l >= 0, i.e. NNLS on the Cholesky factor.
    """
    from scipy.linalg import solve_triangular
    from scipy.optimize import nnls

    if offset.size == 0 or np.all(offset >= 0):
        return np.zeros_like(offset)
    scale = max(float(np.trace(matrix)) / len(offset), 1.0)
    lower = np.linalg.cholesky(matrix + LCP_REGULARISATION * scale * np.eye(len(offset)))
    target = -solve_triangular(lower, offset, lower=True)
    impulses, _ = nnls(lower.T, target)
    return impulses


@dataclass(frozen=True)
class StepForces:
    """What one step hands to DART (``generalized``, the force that realises v+) and the surfaces'
    forces on their points over the step (``surface_n``: surfaces x 3, N, world SI; 0 where apart)."""

    generalized: np.ndarray
    surface_n: np.ndarray


def step_forces(replica: Replica, state: BodyState, activation: np.ndarray,
                load_n: np.ndarray | None, distances) -> StepForces:
    """Generalized force that realises the step's v+ (muscles, load, damping, constraints), and
    each surface's force: its impulse over the step along its normal."""
    h = replica.settings.time_step_s
    mass = replica.skeleton.getMassMatrix()
    bias = replica.skeleton.getCoriolisAndGravityForces()
    wrench = muscle_wrench(replica, state, activation)
    if load_n is not None:
        incisor = world_points(state, replica.geometry.marker_local_m[INCISOR])
        wrench = wrench + point_wrench(state, incisor, load_n)
    applied = state.jacobian.T @ wrench
    damping = damping_matrix(replica, state)
    inverse = np.linalg.inv(mass + h * damping)
    free = inverse @ (mass @ state.velocities + h * (applied - bias))
    contacts = contact_rows(state, distances)
    impulse_force = np.zeros(6)
    surface = np.zeros((len(contacts.near), 3))
    if len(contacts.distance_m):
        inverse_rows = inverse @ contacts.rows.T
        impulses = solve_lcp(contacts.rows @ inverse_rows,
                             contacts.rows @ free + contacts.distance_m / h)
        free = free + inverse_rows @ impulses
        impulse_force = contacts.rows.T @ impulses / h
        surface[contacts.near] = (impulses / h)[:, None] * contacts.normals
    return StepForces(applied - damping @ free + impulse_force, surface)


def apply_generalized_force(replica: Replica, state: BodyState, force: np.ndarray) -> None:
    """Hand a generalized force to DART as a world wrench at the body origin."""
    wrench = np.linalg.solve(state.jacobian.T, force)
    replica.body.setExtForce(wrench[3:], np.zeros(3), False, True)
    replica.body.setExtTorque(wrench[:3], False)


def activation_vector(replica: Replica, excitations: Mapping[str, float]) -> np.ndarray:
    """Excitation per muscle in model order (:func:`~jawport.models.excitations.excitation_values`)."""
    return excitation_values(replica.geometry.muscle_names, excitations)


LoadFunction = Callable[[float], "np.ndarray | tuple[float, float, float]"]


@dataclass(frozen=True)
class RestCriterion:
    """Stop when the fastest tracked point is slower than ``speed_mm_s`` (after ``min_time_s``)."""

    speed_mm_s: float
    min_time_s: float


def _tracked_speed_mm_s(replica: Replica, state: BodyState) -> float:
    local = np.array([replica.geometry.marker_local_m[m] for m in TRACKED_MARKERS])
    speeds = np.linalg.norm(point_velocities(state, world_points(state, local)), axis=1)
    return float(speeds.max()) / frames.MM_TO_M


class _Recorder:
    """Samples of the tracked markers (ArtiSynth mm) and the running minimum distances."""

    def __init__(self, replica: Replica):
        self.replica = replica
        self.times: list[float] = []
        self.points: dict[str, list[np.ndarray]] = {m: [] for m in TRACKED_MARKERS}
        self.lengths: list[np.ndarray] = []
        self.surface_forces: list[np.ndarray] = []
        self.min_distance = np.full(len(replica.geometry.surface_names), np.inf)

    def distances(self, distances: SurfaceDistances) -> None:
        np.minimum(self.min_distance, distances.distance_mm, out=self.min_distance)

    def sample(self, time_s: float, state: BodyState, surface_n: np.ndarray | None = None) -> None:
        """The state at ``time_s`` and the surfaces' forces of the step that ended there (0 at the start)."""
        self.times.append(time_s)
        self.lengths.append(muscle_lengths_mm(self.replica, state))
        self.surface_forces.append(np.zeros((len(self.replica.geometry.surface_names), 3))
                                   if surface_n is None else surface_n)
        for marker, values in self.points.items():
            point = world_points(state, self.replica.geometry.marker_local_m[marker])
            values.append(frames.point_from_si(point))

    def result(self, state: BodyState, steps: int, at_rest: bool) -> ReplicaResult:
        lengths = muscle_lengths_mm(self.replica, state)
        return ReplicaResult(
            times_s=np.array(self.times),
            trajectories_mm={m: np.array(v) for m, v in self.points.items()},
            muscle_lengths_mm=dict(zip(self.replica.geometry.muscle_names, map(float, lengths))),
            length_history_mm=np.array(self.lengths),
            min_distance_mm=dict(zip(self.replica.geometry.surface_names,
                                     map(float, self.min_distance))),
            steps=steps, stopped_at_rest=at_rest,
            surface_forces_n=dict(zip(self.replica.geometry.surface_names, np.stack(self.surface_forces, axis=1))),
            surface_points={s.name: s.marker for s in self.replica.geometry.tmj.surfaces})


def run_replica(replica: Replica, excitations: Mapping[str, float], duration_s: float,
                incisor_load_n: LoadFunction | None = None,
                rest: RestCriterion | None = None, controls=None) -> ReplicaResult:
    """Simulate from the replica's current state; stop at ``duration_s`` or at rest. ``controls`` (a
    :class:`~jawport.porting.formats.controls.Controls`, in place of ``excitations``): each step takes
    the excitations at its end time, where ArtiSynth applies its input probes."""
    activation = activation_vector(replica, excitations)
    excitation_at = None if controls is None else controls.schedule(replica.geometry.muscle_names)
    h = replica.settings.time_step_s
    steps = int(round(duration_s / h))
    if steps < 1:
        raise ModelError(f"duration {duration_s} s is shorter than one step of {h} s")
    recorder = _Recorder(replica)
    state = body_state(replica)
    recorder.sample(0.0, state)
    at_rest = False
    budget = WallTimeBudget("replica")
    for step in range(1, steps + 1):
        time = (step - 1) * h
        distances = surface_distances(replica, state)
        recorder.distances(distances)
        load = None if incisor_load_n is None else frames.vector_to_si(incisor_load_n(time))
        if excitation_at is not None:
            activation = excitation_at(step * h)
        forces = step_forces(replica, state, activation, load, distances)
        apply_generalized_force(replica, state, forces.generalized)
        replica.world.step()
        state = body_state(replica)
        _check_finite(replica, state, step * h)
        if step % replica.settings.record_every == 0 or step == steps:
            recorder.sample(step * h, state, forces.surface_n)
            report_progress(step * h, None if rest else duration_s)
            budget.check(step * h)
            if rest and step * h >= rest.min_time_s and _tracked_speed_mm_s(replica, state) < rest.speed_mm_s:
                at_rest = True
                break
    recorder.distances(surface_distances(replica, state))
    if recorder.times[-1] != step * h:
        recorder.sample(step * h, state, forces.surface_n)
    return recorder.result(state, step, at_rest)


def simulate(model: JawModel, excitations: Mapping[str, float], duration_s: float,
             incisor_load_n: LoadFunction | None = None,
             settings: ReplicaSettings | None = None, controls=None) -> ReplicaResult:
    """Run the replica from ICP (at rest) for ``duration_s``.

    ``excitations`` maps muscle names (``lip``) to 0..1 (groups are expanded at the front door);
    ``incisor_load_n(t)`` gives the force on the lower incisor in N, ArtiSynth axes (z up).
    Results: times in s; ``trajectories_mm`` of ``lowerincisor``, ``ltmj``, ``rtmj`` in the
    ArtiSynth frame, mm (use :func:`jawport.models.frames.point_to_si` for SI).
    """
    replica = build_replica(model, settings)
    return run_replica(replica, excitations, duration_s, incisor_load_n, controls=controls)


def maximal_opening(model: JawModel, duration_s: float = 1.0,
                    settings: ReplicaSettings | None = None, controls=None) -> ReplicaResult:
    """The thesis's opener set (bilateral ip, sp, ad, gh) at full excitation."""
    return simulate(model, dict.fromkeys(THESIS_OPENERS, 1.0), duration_s, settings=settings)


def stiffness_test_load(time_s: float, peak_n: float = 5.0, rise_s: float = 4.5,
                        end_s: float = 10.0) -> tuple[float, float, float]:
    """Downward incisor load: 0 -> ``peak_n`` linearly over ``rise_s``, back to 0 at ``end_s``."""
    if time_s <= rise_s:
        magnitude = peak_n * time_s / rise_s
    else:
        magnitude = peak_n * max(end_s - time_s, 0.0) / (end_s - rise_s)
    return (0.0, 0.0, -magnitude)


def passive_stiffness_run(model: JawModel, duration_s: float = 10.0,
                          settings: ReplicaSettings | None = None, controls=None) -> ReplicaResult:
    """Muscles unexcited, the :func:`stiffness_test_load` on the lower incisor, from ICP at rest."""
    settings = settings or ReplicaSettings(time_step_s=STIFFNESS_TIME_STEP_S, record_every=5)
    return simulate(model, {}, duration_s, stiffness_test_load, settings=settings)
