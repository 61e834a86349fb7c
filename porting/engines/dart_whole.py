"""The whole jaw-and-hyoid model (``jawlarynxdemo``) simulated with DART.

Usage::

    from jawport.porting.engines.dart_whole import WholeDartPort, simulate_whole_dart
    port = WholeDartPort.of(ported, Path("whole/hannam2008.skel"))   # a jawlarynxdemo conversion's
    run = simulate_whole_dart(port, {}, 0.5, controls=controls)
    run.markers_m["hyoidRef"]      # (n, 3) m, world frame (x anterior, y up, z right)

Skeleton. DART's ``SkelParser`` reads the conversion's ``.skel``: the fixed bodies welded to the
world, the jaw, the hyoid and the thyroid on ``FreeJoint`` s, the cricoid on a revolute joint to the
thyroid. A free joint's positions are (r, p), the rotation vector of the body's rotation and its
origin; its velocities are (w, v), the body's angular velocity and its origin's velocity, both in
world axes (so dr/dt = Jl(r)^-1 w, dp/dt = v, with Jl SO(3)'s left Jacobian; the tests check this
against DART's own ``integratePositions``).

Reduced coordinates. The jaw moves on the two-DOF TMJ of the ``.osim`` (its opening theta and
protrusion s, :class:`~jawport.joints.two_dof.TwoDofTmj`): its rotation is -theta about z and its
centre c travels along the path, c + (s, H(s), 0), so its free joint is at

    r = (0, 0, -theta),   p = c + (s, H(s), 0) - R c,
    w = (0, 0, -thetadot),   v = (sdot, H'(s) sdot, 0) - thetadot (a_y, -a_x, 0),   a = R c,

and the bias acceleration of that map is (0, 0, 0, thetadot^2 a_x, thetadot^2 a_y + H'' sdot^2, 0).
The other coordinates are DART's own. With DART's mass matrix M, Coriolis and gravity forces b and
the map's Jacobian J (identity beyond the jaw), d'Alembert's principle gives

    (J^T M J) qddot = J^T (tau - b - M Jdot qdot) + Q_law,

tau the generalised forces of the force elements (through each body's world Jacobian) and Q_law the
TMJ's coordinate laws. The force elements are the ``.osim``'s, one for one:

- every muscle between any two bodies: Millard2012, rigid tendon (the jaw-only DART port's tabulated
  curves, :mod:`jawport.muscles.tabulated`), with OpenSim's first-order activation dynamics;
- every membrane strand and spring: linear, k (l - l0), as OpenSim's ``PointToPointSpring``;
- the frame damping of the jaw (at its damping point) and of each laryngeal body (at its origin);
- the bite contact (:class:`~jawport.joints.two_dof.BiteContact`) at the bite points;
- each active food bolus: the ``.osim``'s ``ExpressionBasedPointToPointForce``
  (:func:`~jawport.porting.formats.opensim_whole.bolus_tension_n`), between the bite point and a
  ground point :data:`~jawport.porting.formats.opensim_whole.BOLUS_LEVER_M` along the bite plane's
  normal.

Every evaluation takes a batch of states (leading axis): the forward-difference Jacobian's 30
columns are one batch, numpy's arithmetic done once for all of them, DART called state by state (its
mass matrix, transforms and Jacobians once per distinct positions).

Integration: ROS2 (the jaw-only port's Rosenbrock-W method, :data:`DEFAULT_STEP_S`) with the
mechanical 30x30 Jacobian by forward differences at every step (:class:`WholeRos2Stepper`) and
-1/tau on the activations; a step in which a stop (a coordinate law's limit, the bite contact)
engages is made again in ten steps, as the jaw-only port does.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from jawport.ground.budget import WallTimeBudget
from jawport.ground.errors import ModelError, SolverError
from jawport.ground.terminal import report_progress
from jawport.joints.kinds import two_dof_joint
from jawport.joints.two_dof import OPENING, PROTRUSION, TwoDofTmj
from jawport.models import frames
from jawport.models.ported import PortedModel
from jawport.models.types import JAW_BODY, WRITTEN_MARKERS
from jawport.muscles.millard import activation_derivative, millard_muscles
from jawport.muscles.tabulated import TabulatedMillard
from jawport.porting.engines.dart_port import (
    ROS2_GAMMA,
    STOP_GROWTH,
    STOP_SUBSTEPS,
    activation_constants,
    activation_time_constant,
    law_force,
    read_skel_skeleton,
    report_times,
    steps_within,
    stop_forces_of,
)
from jawport.porting.formats.opensim_whole import bolus_tension_n

DEFAULT_STEP_S = 1e-3
M_TO_MM = 1.0 / frames.MM_TO_M
# Forward-difference steps: angles and rotation vectors (rad), translations (m), then their speeds.
ANGLE_DELTA, LENGTH_DELTA, ANGULAR_SPEED_DELTA, SPEED_DELTA = 1e-7, 1e-9, 1e-6, 1e-8


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products over the last axis (numpy's ``cross`` costs more than the arithmetic)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def rotation_vector_rate(r: np.ndarray, w: np.ndarray) -> np.ndarray:
    """dr/dt of rotation vectors r (..., 3) at world angular velocities w: Jl(r)^-1 w."""
    angle = np.sqrt(np.einsum("...i,...i->...", r, r))
    small = angle < 1e-6
    safe = np.where(small, 1.0, angle)
    factor = np.where(small, 1.0 / 12.0, (1.0 - 0.5 * safe * np.sin(safe) / (1.0 - np.cos(safe))) / safe**2)
    rw = _cross(r, w)
    return w - 0.5 * rw + factor[..., None] * _cross(r, rw)


def _lines(at_a: np.ndarray, at_b: np.ndarray, speed_a: np.ndarray, speed_b: np.ndarray):
    """Unit lines from points a to points b (..., 3), their lengths and their lengthening speeds."""
    span = at_b - at_a
    lengths = np.sqrt(np.einsum("...i,...i->...", span, span))
    units = span / lengths[..., None]
    return units, lengths, np.einsum("...i,...i->...", units, speed_b - speed_a)


def _scatter(indices: np.ndarray, count: int) -> np.ndarray:
    """(count, len(indices)): 1 where an element belongs to a body, to sum the elements body by body."""
    matrix = np.zeros((count, len(indices)))
    matrix[indices, np.arange(len(indices))] = 1.0
    return matrix


@dataclass(frozen=True, eq=False)
class LineElements:
    """Point-to-point elements: each end's body (an index into the port's bodies; the last one is the
    ground) and its point in that body's frame (m; body frames are the world frame at ICP)."""

    body_a: np.ndarray
    point_a_m: np.ndarray
    body_b: np.ndarray
    point_b_m: np.ndarray

    @classmethod
    def of(cls, bodies: tuple[str, ...], ends) -> "LineElements":
        """From (body_a, point_a_mm, body_b, point_b_mm) tuples; a body not in ``bodies`` is ground."""
        ends = list(ends)
        ground = len(bodies)

        def index(name: str) -> int:
            return bodies.index(name) if name in bodies else ground
        return cls(np.array([index(e[0]) for e in ends], dtype=int),
                   np.array([frames.point_to_si(e[1]) for e in ends]).reshape(-1, 3),
                   np.array([index(e[2]) for e in ends], dtype=int),
                   np.array([frames.point_to_si(e[3]) for e in ends]).reshape(-1, 3))


@dataclass(frozen=True, eq=False)
class ForcePoints:
    """Every point a force element pushes at, in one array (muscle ends a then b, spring ends a then b,
    dampers, bite points, bolus points): their bodies, their points in the bodies' frames, the slice of
    each group and the matrix that sums the points' forces body by body."""

    bodies: np.ndarray
    points_m: np.ndarray
    groups: dict  # group -> slice
    scatter: np.ndarray  # (bodies + 1, points)

    @classmethod
    def of(cls, body_count: int, groups: dict[str, tuple[Any, Any]]) -> "ForcePoints":
        """From group -> (bodies, points): the groups in their order, ``body_count`` moving bodies."""
        slices, start = {}, 0
        for name, (bodies, _) in groups.items():
            slices[name] = slice(start, start + len(bodies))
            start += len(bodies)
        bodies = np.concatenate([np.asarray(b, dtype=int) for b, _ in groups.values()])
        points = np.concatenate([np.asarray(p, dtype=float).reshape(-1, 3) for _, p in groups.values()])
        return cls(bodies, points, slices, _scatter(bodies, body_count + 1))


@dataclass(frozen=True, eq=False)
class BodyMotion:
    """Of each of a batch of states: every moving body's pose and world velocities (the ground last, at
    rest) and world Jacobian (the leading axis is the batch's)."""

    rotations: np.ndarray     # (batch, bodies + 1, 3, 3)
    origins: np.ndarray       # (batch, bodies + 1, 3) m
    angular: np.ndarray       # (batch, bodies + 1, 3) rad/s
    linear: np.ndarray        # (batch, bodies + 1, 3) m/s, of the origin
    jacobians: tuple          # per moving body: its DART world Jacobians (batch, 6, k)

    def points(self, bodies: np.ndarray, local_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World points (batch, points, 3), their arms from their body's origin and their velocities."""
        arms = np.einsum("bnij,nj->bni", self.rotations[:, bodies], local_m)
        return arms + self.origins[:, bodies], arms, self.linear[:, bodies] + _cross(self.angular[:, bodies], arms)


@dataclass(frozen=True, eq=False)
class WholeDartPort:
    """The whole model's DART skeleton and the ``.osim``'s force elements beside it."""

    skeleton: Any  # dartpy.dynamics.Skeleton
    bodies: tuple[str, ...]  # the moving bodies, jaw first
    nodes: tuple
    dof_indices: tuple  # per body, the DOFs its world Jacobian's columns belong to
    tmj: TwoDofTmj
    centre_m: np.ndarray
    muscle_names: tuple[str, ...]
    muscles: TabulatedMillard
    millard: tuple
    muscle_lines: LineElements
    activation_constants: tuple  # activation and deactivation time constants (s), minimum activation
    spring_stiffness_n_per_m: np.ndarray
    spring_rest_m: np.ndarray
    damping_bodies: np.ndarray  # body index per damper
    damping_n_s_per_m: np.ndarray
    damping_n_m_s_per_rad: np.ndarray
    boluses: tuple  # (name, FoodBolus, jaw point m, ground point m)
    markers: dict  # name -> (body index, point m)
    force_points: ForcePoints

    @classmethod
    def of(cls, ported: PortedModel, skel: Path) -> "WholeDartPort":
        """The port of the whole model ``ported`` on the skeleton DART's SkelParser reads from ``skel``."""
        source, tmj = ported.source, two_dof_joint(ported.tmj)
        larynx = source.artisynth.larynx
        if larynx is None or tmj is None:
            raise ModelError("the whole-model DART port needs the whole model (jawlarynxdemo) on the two-DOF TMJ")
        skeleton = read_skel_skeleton(skel)
        bodies = (JAW_BODY, *(b.name for b in source.dynamic_bodies if b.name != JAW_BODY))
        nodes = tuple(skeleton.getBodyNode(name) for name in bodies)
        _check_layout(skel, bodies, nodes)
        millard = tuple(m.millard for m in ported.muscles)
        dampers = [(0, frames.point_to_si(tmj.jaw_damping.point_mm), tmj.jaw_damping.translational_n_s_per_m,
                    tmj.jaw_damping.rotational_n_m_s_per_rad)]
        dampers += [(k, np.zeros(3), larynx.damping_translational_n_s_per_m, larynx.damping_rotational_n_m_s_per_rad)
                    for k in range(1, len(bodies))]
        ground = len(bodies)
        lines = LineElements.of(bodies, ((m.muscle.origin_body, m.muscle.origin_mm, m.muscle.insertion_body,
                                          m.muscle.insertion_mm) for m in ported.muscles))
        springs = LineElements.of(bodies, ((s.body_a, s.point_a_mm, s.body_b, s.point_b_mm) for s in source.springs))
        boluses = tuple(_bolus_points(source, bolus) for bolus in source.boluses if bolus.active)
        bite = () if tmj.bite_contact is None else tmj.bite_contact.names
        markers = {m.name: (bodies.index(m.body) if m.body in bodies else ground, frames.point_to_si(m.position_mm))
                   for m in source.markers}
        force_points = ForcePoints.of(len(bodies), {
            "muscle_a": (lines.body_a, lines.point_a_m), "muscle_b": (lines.body_b, lines.point_b_m),
            "spring_a": (springs.body_a, springs.point_a_m), "spring_b": (springs.body_b, springs.point_b_m),
            "damper": ([d[0] for d in dampers], [d[1] for d in dampers]),
            "bite": ([markers[n][0] for n in bite], [markers[n][1] for n in bite]),
            "bolus": ([0] * len(boluses), [b[2] for b in boluses])})
        return cls(
            skeleton=skeleton, bodies=bodies, nodes=nodes, dof_indices=tuple(_dof_indices(node) for node in nodes),
            tmj=tmj, centre_m=frames.point_to_si(tmj.centre_mm),
            muscle_names=tuple(m.name for m in ported.muscles), muscles=TabulatedMillard.of(millard_muscles(millard)),
            millard=millard,
            muscle_lines=lines, activation_constants=activation_constants(ported),
            spring_stiffness_n_per_m=np.array([s.stiffness_n_per_m for s in source.springs]),
            spring_rest_m=np.array([s.rest_length_mm for s in source.springs]) * frames.MM_TO_M,
            damping_bodies=np.array([d[0] for d in dampers]),
            damping_n_s_per_m=np.array([d[2] for d in dampers]),
            damping_n_m_s_per_rad=np.array([d[3] for d in dampers]),
            boluses=boluses, markers=markers, force_points=force_points)

    # ------------------------------------------------------------ state and motion

    @property
    def coordinate_count(self) -> int:
        return 2 + self.skeleton.getNumDofs() - 6

    def dart_state(self, q: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """DART's positions and velocities at reduced positions q and speeds u (batch, coordinates), the
        map's Jacobian (batch, dofs, coordinates) and its bias acceleration (batch, dofs)."""
        theta, travel, theta_dot, travel_dot = q[:, 0], q[:, 1], u[:, 0], u[:, 1]
        path, travel_mm = self.tmj.path, travel * M_TO_MM
        height_mm, slope, curvature_per_mm = path.height_mm(travel_mm), path.slope(travel_mm), path.curvature(travel_mm)
        cos, sin = np.cos(theta), np.sin(theta)
        c = self.centre_m
        a_x, a_y = cos * c[0] + sin * c[1], -sin * c[0] + cos * c[1]  # Rz(-theta) c
        batch, dofs = len(q), self.skeleton.getNumDofs()
        jacobian = np.zeros((batch, dofs, q.shape[1]))
        jacobian[:, 2, 0] = -1.0
        jacobian[:, 3, 0], jacobian[:, 4, 0] = -a_y, a_x
        jacobian[:, 3, 1], jacobian[:, 4, 1] = 1.0, slope
        jacobian[:, 6:, 2:] = np.eye(dofs - 6)
        positions = np.zeros((batch, dofs))
        positions[:, 2] = -theta
        positions[:, 3], positions[:, 4], positions[:, 5] = c[0] + travel - a_x, c[1] + height_mm / M_TO_MM - a_y, 0.0
        positions[:, 6:] = q[:, 2:]
        bias = np.zeros((batch, dofs))
        bias[:, 3], bias[:, 4] = theta_dot**2 * a_x, theta_dot**2 * a_y + curvature_per_mm * M_TO_MM * travel_dot**2
        return positions, np.einsum("bij,bj->bi", jacobian, u), jacobian, bias

    def position_rates(self, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """dq/dt (batch, coordinates): the speeds, with each free joint's rotation-vector rate."""
        rates = np.array(u, dtype=float)
        for start in range(2, q.shape[1] - 1, 6):
            rates[:, start:start + 3] = rotation_vector_rate(q[:, start:start + 3], u[:, start:start + 3])
        return rates

    def dynamics(self, positions: np.ndarray, velocities: np.ndarray) -> tuple[np.ndarray, np.ndarray, BodyMotion]:
        """DART's mass matrices, Coriolis and gravity forces and the bodies' motion at each of a batch of
        DART states."""
        batch, count = len(positions), len(self.nodes) + 1
        mass = np.empty((batch, positions.shape[1], positions.shape[1]))
        bias = np.empty_like(positions)
        rotations, origins = np.tile(np.eye(3), (batch, count, 1, 1)), np.zeros((batch, count, 3))
        twists = np.zeros((batch, count, 6))
        jacobians = [np.empty((batch, 6, len(indices))) for indices in self.dof_indices]
        if not (np.isfinite(positions).all() and np.isfinite(velocities).all()):
            raise SolverError("the whole-model DART port diverged (a non-finite state; DART is not given it)")
        for b in range(batch):
            moved = b == 0 or not np.array_equal(positions[b], positions[b - 1])
            if moved:  # what depends on the positions alone is DART's to compute again
                self.skeleton.setPositions(positions[b])
            self.skeleton.setVelocities(velocities[b])
            mass[b] = self.skeleton.getMassMatrix() if moved else mass[b - 1]
            bias[b] = self.skeleton.getCoriolisAndGravityForces()
            for k, (node, indices) in enumerate(zip(self.nodes, self.dof_indices)):
                if moved:
                    transform = node.getWorldTransform().matrix()
                    rotations[b, k], origins[b, k] = transform[:3, :3], transform[:3, 3]
                    jacobians[k][b] = node.getWorldJacobian(np.zeros(3))
                else:
                    rotations[b, k], origins[b, k], jacobians[k][b] = (rotations[b - 1, k], origins[b - 1, k],
                                                                       jacobians[k][b - 1])
                twists[b, k] = jacobians[k][b] @ velocities[b, indices]
        return mass, bias, BodyMotion(rotations, origins, twists[..., :3], twists[..., 3:], tuple(jacobians))

    def state_dynamics(self, q: np.ndarray, u: np.ndarray):
        """:meth:`dart_state` and :meth:`dynamics` of a batch of reduced states: DART's velocities, the
        map's Jacobian and bias, the mass matrices, the Coriolis and gravity forces and the motion."""
        positions, velocities, jacobian, bias = self.dart_state(q, u)
        mass, coriolis_gravity, motion = self.dynamics(positions, velocities)
        return velocities, jacobian, bias, mass, coriolis_gravity, motion

    # ------------------------------------------------------------ forces

    def muscle_state(self, motion: BodyMotion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each muscle's unit line from end a to end b, length and lengthening speed (SI)."""
        lines = self.muscle_lines
        at_a, _, speed_a = motion.points(lines.body_a, lines.point_a_m)
        at_b, _, speed_b = motion.points(lines.body_b, lines.point_b_m)
        return _lines(at_a, at_b, speed_a, speed_b)

    def muscle_tensions_n(self, motion: BodyMotion, activations: np.ndarray) -> np.ndarray:
        _, lengths, speeds = self.muscle_state(motion)
        return self.muscles.tendon_force_n(lengths * M_TO_MM, speeds * M_TO_MM, activations)

    def bolus_forces_n(self, motion: BodyMotion) -> np.ndarray:
        """Each active bolus's tension (batch, boluses; N, positive pushes the bite point along its
        plane's normal)."""
        if not self.boluses:
            return np.zeros((len(motion.origins), 0))
        at, _, velocity = motion.points(np.zeros(len(self.boluses), dtype=int), np.array([b[2] for b in self.boluses]))
        return self._bolus_pulls(at, velocity)[0]

    def _bolus_pulls(self, at: np.ndarray, velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The boluses' tensions (batch, boluses) and forces on their bite points (batch, boluses, 3), of the
        bite points' positions and velocities."""
        grounds = np.array([b[3] for b in self.boluses]).reshape(-1, 3)
        units, distances, rates = _lines(at, np.broadcast_to(grounds, at.shape), velocity, np.zeros_like(velocity))
        tensions = np.stack([bolus_tension_n(b[1], distances[:, k], rates[:, k])
                             for k, b in enumerate(self.boluses)], axis=1)
        return tensions, units * tensions[..., None]

    def generalized_forces(self, motion: BodyMotion, activations: np.ndarray) -> np.ndarray:
        """tau (batch, dofs): DART's generalised forces of every force element at ``motion`` (every point
        they push at taken, and their forces summed body by body, at once)."""
        points, groups = self.force_points, self.force_points.groups
        at, arms, velocity = motion.points(points.bodies, points.points_m)
        pulls = np.zeros_like(at)
        a, b = groups["muscle_a"], groups["muscle_b"]
        units, lengths, speeds = _lines(at[:, a], at[:, b], velocity[:, a], velocity[:, b])
        tensions = self.muscles.tendon_force_n(lengths * M_TO_MM, speeds * M_TO_MM, activations)
        pulls[:, a], pulls[:, b] = units * tensions[..., None], -units * tensions[..., None]
        a, b = groups["spring_a"], groups["spring_b"]
        units, lengths, _ = _lines(at[:, a], at[:, b], velocity[:, a], velocity[:, b])
        tensions = self.spring_stiffness_n_per_m * (lengths - self.spring_rest_m)
        pulls[:, a], pulls[:, b] = units * tensions[..., None], -units * tensions[..., None]
        damper = groups["damper"]
        pulls[:, damper] = -self.damping_n_s_per_m[:, None] * velocity[:, damper]
        if self.tmj.bite_contact is not None:
            pulls[:, groups["bite"]] = frames.vector_to_si(
                self.tmj.bite_contact.forces_n(frames.point_from_si(at[:, groups["bite"]])))
        if self.boluses:
            bolus = groups["bolus"]
            pulls[:, bolus] = self._bolus_pulls(at[:, bolus], velocity[:, bolus])[1]
        forces = np.einsum("kn,bni->bki", points.scatter, pulls)
        rotary = -self.damping_n_m_s_per_rad[:, None] * motion.angular[:, self.damping_bodies]
        torques = np.einsum("kn,bni->bki", points.scatter, _cross(arms, pulls)) \
            + np.einsum("kn,bni->bki", points.scatter[:, damper], rotary)
        tau = np.zeros((len(at), self.skeleton.getNumDofs()))
        for k, (jacobian, indices) in enumerate(zip(motion.jacobians, self.dof_indices)):
            tau[:, indices] += np.einsum("bji,bj->bi", jacobian, np.concatenate([torques[:, k], forces[:, k]], axis=1))
        return tau

    def law_forces(self, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The TMJ's coordinate laws on (opening, protrusion), in (N*m, N), of each state (the bite contact
        acts through :meth:`generalized_forces`)."""
        found = np.empty((len(q), 2))
        for b in range(len(q)):
            found[b] = (law_force(self.tmj.opening_law, float(q[b, 0]), float(u[b, 0])),
                        law_force(self.tmj.protrusion_law, float(q[b, 1]) * M_TO_MM, float(u[b, 1]) * M_TO_MM))
        return found

    def accelerations(self, q: np.ndarray, u: np.ndarray, activations: np.ndarray) -> np.ndarray:
        """du/dt (batch, coordinates) of the reduced dynamics (module docstring)."""
        return self._accelerations_at(q, u, activations, self.state_dynamics(q, u))[0]

    def _accelerations_at(self, q: np.ndarray, u: np.ndarray, activations: np.ndarray,
                          dynamics) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`accelerations` at the states' :meth:`state_dynamics`, and the force elements' tau there."""
        _, jacobian, bias, mass, coriolis_gravity, motion = dynamics
        applied = self.generalized_forces(motion, activations)
        rhs = applied - coriolis_gravity - np.einsum("bij,bj->bi", mass, bias)
        reduced = np.einsum("bji,bj->bi", jacobian, rhs)
        reduced[:, :2] += self.law_forces(q, u)
        reduced_mass = jacobian.transpose(0, 2, 1) @ mass @ jacobian
        return np.linalg.solve(reduced_mass, reduced[..., None])[..., 0], applied

    def derivatives(self, states: np.ndarray, excitation: np.ndarray) -> np.ndarray:
        """dy/dt of a batch of states (batch, 2 coordinates + muscles) at one excitation."""
        n = self.coordinate_count
        q, u, activations = states[:, :n], states[:, n:2 * n], states[:, 2 * n:]
        return np.concatenate([self.position_rates(q, u), self.accelerations(q, u, activations),
                               activation_derivative(excitation, activations, *self.activation_constants)], axis=1)

    def derivative(self, state: np.ndarray, excitation: np.ndarray) -> np.ndarray:
        return self.derivatives(state[None, :], excitation)[0]

    def initial_state(self) -> np.ndarray:
        """ICP at rest (DART's positions of the bodies as the ``.skel`` has them), activations at their minimum."""
        n = self.coordinate_count
        return np.concatenate([np.zeros(2 * n), self.activation_constants[2]])

    def jacobian_deltas(self) -> np.ndarray:
        """Forward-difference steps for the mechanical state (q, u)."""
        angles = [ANGLE_DELTA, LENGTH_DELTA]
        for _ in range((self.coordinate_count - 3) // 6):
            angles += [ANGLE_DELTA] * 3 + [LENGTH_DELTA] * 3
        angles.append(ANGLE_DELTA)
        speeds = [ANGULAR_SPEED_DELTA if d == ANGLE_DELTA else SPEED_DELTA for d in angles]
        return np.array(angles + speeds)

    def marker_at(self, motion: BodyMotion, name: str) -> np.ndarray:
        """A marker's world position (batch, 3; m) at ``motion``."""
        body, point = self.markers[name]
        return motion.points(np.array([body]), point[None, :])[0][:, 0]

    @property
    def tmj_reaction_markers(self) -> tuple[str, ...]:
        """The condyle markers the TMJ's reaction is split between, and the bite points."""
        bite = () if self.tmj.bite_contact is None else self.tmj.bite_contact.names
        return ("ltmj", "rtmj", *bite)

    def tmj_reactions(self, states: np.ndarray, dynamics) -> list[tuple[np.ndarray, np.ndarray]]:
        """The TMJ's force on the jaw at each condyle (N, ground) of each state, at the states'
        :meth:`state_dynamics`, as :func:`~jawport.porting.ported.forces.split_between_condyles` splits its
        wrench: what holds the jaw on the joint beside the applied forces (M xddot + b less the force
        elements, the bite contact included, on the jaw's free joint: a torque about its origin and a
        force; the coordinate laws are the joint's)."""
        from jawport.porting.ported.forces import split_between_condyles

        n = self.coordinate_count
        q, u, activations = states[:, :n], states[:, n:2 * n], states[:, 2 * n:]
        accelerations, applied = self._accelerations_at(q, u, activations, dynamics)
        _, jacobian, bias, mass, coriolis_gravity, motion = dynamics
        total = np.einsum("bij,bj->bi", mass, np.einsum("bij,bj->bi", jacobian, accelerations) + bias) \
            + coriolis_gravity
        wrenches = (total - applied)[:, :6]
        left, right = self.marker_at(motion, "ltmj"), self.marker_at(motion, "rtmj")
        moments = wrenches[:, :3] - np.cross(0.5 * (left + right) - motion.origins[:, 0], wrenches[:, 3:])
        return [split_between_condyles(w[3:], m, lc, rc) for w, m, lc, rc in zip(wrenches, moments, left, right)]


# The skeleton's joints, in DART's DOF order: what the reduced coordinates take for granted.
LAYOUT = (("jaw", "FreeJoint"), ("hyoid", "FreeJoint"), ("thyroid", "FreeJoint"), ("cricoid", "RevoluteJoint"))


def _check_layout(skel: Path, bodies: tuple[str, ...], nodes: tuple) -> None:
    """The moving bodies' joints are :data:`LAYOUT`'s, their DOFs in that order and no others."""
    if any(node is None for node in nodes):
        raise ModelError(f"{skel}: the skeleton lacks a body of {', '.join(bodies)}")
    found, first = [], 0
    for name, kind in LAYOUT:
        joint = nodes[bodies.index(name)].getParentJoint() if name in bodies else None
        count = 0 if joint is None else joint.getNumDofs()
        if joint is None or joint.getType() != kind or \
                [joint.getIndexInSkeleton(i) for i in range(count)] != list(range(first, first + count)):
            found.append(f"{name} on a {kind}")
        first += count
    if found or first != nodes[0].getSkeleton().getNumDofs():
        raise ModelError(f"{skel}: expected the jaw, the hyoid and the thyroid on free joints and the cricoid on a "
                         f"revolute joint, in that DOF order (the whole model's .skel); not so: "
                         f"{', '.join(found) or 'other DOFs'}")


def _dof_indices(node) -> np.ndarray:
    """The skeleton's DOFs a body's world Jacobian has columns for, in their order."""
    return np.array([node.getDependentGenCoordIndex(i) for i in range(node.getNumDependentGenCoords())])


def _bolus_points(model, bolus):
    """(name, bolus, bite point, ground point): the ``.osim``'s two points of the bolus force (m)."""
    from jawport.porting.formats.opensim_whole import bolus_points_m

    point, ground = bolus_points_m(model, bolus)
    return bolus.name, bolus, point, ground


# ---------------------------------------------------------------- stepping


class WholeRos2Stepper:
    """ROS2 (as :class:`~jawport.porting.engines.dart_port._Ros2Stepper`) with the mechanical Jacobian by
    forward differences at every step: a W-method keeps its order with any Jacobian, but not its
    accuracy here (on ``hingeopenchew/`` at 1 ms, a Jacobian kept 2 steps puts the incisor 0.24 mm
    from OpenSim's, kept 4 steps 2.3 mm; taken at every step 0.10 mm). A step in which a stop engages
    is made again in :data:`STOP_SUBSTEPS` steps. ``excitation`` is read at every step: set it in place."""

    def __init__(self, port: WholeDartPort, step_s: float, excitation: np.ndarray, stop_substeps: int = STOP_SUBSTEPS):
        self.port, self.step, self.excitation, self.stop_substeps = port, step_s, excitation, stop_substeps
        self.deltas = port.jacobian_deltas()

    def __call__(self, state: np.ndarray) -> np.ndarray:
        port, step, n = self.port, self.step, 2 * self.port.coordinate_count
        rate = port.derivative(state, self.excitation)
        inverse, stops = self._inverse_w(state, rate), self._stops(state)
        activation = 1.0 + ROS2_GAMMA * step / activation_time_constant(self.excitation, state[n:],
                                                                         port.activation_constants)

        def solve(vector):
            return np.concatenate([inverse @ vector[:n], vector[n:] / activation])

        k1 = solve(rate)
        k2 = solve(port.derivative(state + step * k1, self.excitation) - 2.0 * k1)
        result = state + step * (1.5 * k1 + 0.5 * k2)
        outgrown = any(np.any(self._stops(s) > STOP_GROWTH * stops) for s in (state + step * k1, result))
        if self.stop_substeps and outgrown:
            inner = WholeRos2Stepper(self.port, step / self.stop_substeps, self.excitation, stop_substeps=0)
            result = state
            for _ in range(self.stop_substeps):
                result = inner(result)
        return result

    def _stops(self, state: np.ndarray) -> np.ndarray:
        return stop_forces_of(self.port.tmj, float(state[0]), float(state[1]))

    def _inverse_w(self, state: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """(I - gamma h A)^-1 of the mechanical Jacobian A, its columns evaluated as one batch."""
        n = 2 * self.port.coordinate_count
        shifted = np.tile(state, (n, 1))
        shifted[np.arange(n), np.arange(n)] += self.deltas
        jacobian = ((self.port.derivatives(shifted, self.excitation)[:, :n] - rate[:n]) / self.deltas[:, None]).T
        return np.linalg.inv(np.eye(n) - ROS2_GAMMA * self.step * jacobian)


@dataclass(frozen=True)
class WholeDartRun:
    """A run of the whole-model DART port: SI, OpenSim's frame."""

    times_s: np.ndarray
    markers_m: dict
    coordinates: dict
    forces: dict
    step_s: float


def simulate_whole_dart(port: WholeDartPort, excitations: Mapping[str, float], duration_s: float,
                        step_s: float = DEFAULT_STEP_S, report_step_s: float = 0.005, markers=WRITTEN_MARKERS,
                        controls=None) -> WholeDartRun:
    """From ICP at rest under constant ``excitations`` or ``controls`` (each step takes the excitations
    at its middle), fixed steps of at most ``step_s`` that divide each report interval."""
    from jawport.models.excitations import excitation_values

    times = report_times(duration_s, step_s, report_step_s)
    excitation_at = (lambda _t: excitation_values(port.muscle_names, excitations)) if controls is None \
        else controls.schedule(list(port.muscle_names))
    state = port.initial_state()
    states, steppers = [state], dict[float, WholeRos2Stepper]()
    budget = WallTimeBudget("DART port")
    for start, interval in zip(times[:-1], np.diff(times)):
        count, step = steps_within(float(interval), step_s)
        stepper = steppers.setdefault(round(step, 15), WholeRos2Stepper(port, step, np.zeros(len(port.muscle_names))))
        for index in range(count):
            stepper.excitation[:] = excitation_at(float(start) + (index + 0.5) * step)
            with np.errstate(over="ignore", invalid="ignore"):
                state = stepper(state)
        if not np.isfinite(state).all():
            raise SolverError(f"DART port integration diverged by t = {start + interval:.4g} s (step {step:g} s): "
                              "pass simulate --step S with a smaller S (e.g. 0.0005)")
        states.append(state)
        report_progress(float(start + interval), duration_s)
        budget.check(float(start + interval))
    return _whole_run(port, times, np.array(states), markers, steps_within(report_step_s, step_s)[1])


def _whole_run(port: WholeDartPort, times, states: np.ndarray, markers, step_s: float) -> WholeDartRun:
    from jawport.porting.ported.forces import (
        bite_contact_columns,
        bolus_column,
        millard_fiber_lengths_m,
        muscle_columns,
        tmj_columns,
    )

    n = port.coordinate_count
    dynamics = port.state_dynamics(states[:, :n], states[:, n:2 * n])
    motion = dynamics[-1]
    names = [name for name in {*markers, *port.tmj_reaction_markers} if name in port.markers]
    found = {name: port.marker_at(motion, name) for name in names}
    _, lengths, _ = port.muscle_state(motion)
    tensions, boluses = port.muscle_tensions_n(motion, states[:, 2 * n:]), port.bolus_forces_n(motion)
    sides = port.tmj_reactions(states, dynamics)
    forces = muscle_columns(list(port.muscle_names), tensions, states[:, 2 * n:],
                            millard_fiber_lengths_m(port.millard, lengths))
    forces.update(tmj_columns(sides))
    if port.tmj.bite_contact is not None:
        forces.update(bite_contact_columns(port.tmj.bite_contact, found))
    for k, (name, *_rest) in enumerate(port.boluses):
        forces[bolus_column(name)] = boluses[:, k]
    coordinates = {OPENING: states[:, 0], PROTRUSION: states[:, 1]}
    return WholeDartRun(np.asarray(times), {name: found[name] for name in markers if name in found}, coordinates,
                        forces, step_s)
