"""The ported jaw (Millard muscles, two-DOF TMJ) simulated with DART.

Usage::

    from jawport.porting.engines.dart_port import DartPort, simulate_dart_port
    port = DartPort.from_ported(ported)            # or DartPort.from_skel("out/hannam2008.skel")
    run = simulate_dart_port(port, {"lip": 1.0, "rip": 1.0}, duration_s=1.0)
    run.times_s                    # (n,) s
    run.markers_m["lowerincisor"]  # (n, 3) m, world frame (x anterior, y up, z right)
    run.coordinates["tmj_opening"] # (n,) rad; "tmj_protrusion" in m

Skeleton. The fixed bodies are welded to the world; the jaw hangs on a DART ``PlanarJoint``
(plane x-y of a joint frame at the TMJ centre, rotation about z) with the three degrees of
freedom x = (x, y, phi). The TMJ has two coordinates q = (opening theta [rad], protrusion s
[m]); the joint centre travels forward by s and drops along the cubic path H(s), the jaw
turns by -theta about z (z points right, the opening axis points left):

    x(q) = (s, H(s), -theta),   J = dx/dq = [[0, 1], [0, H'(s)], [-1, 0]],
    Jdot qdot = (0, H''(s) sdot^2, 0).

This map is exact (no linearised mimic coupling), and the planar motion is the whole motion
of the jaw in this TMJ, so the jaw moves on the two-dimensional configuration manifold x(q).

Reduced dynamics. With DART's mass matrix M(x), Coriolis forces C(x, xdot) and gravity
forces g(x) of the skeleton at the mapped state (x(q), J qdot), and tau the generalised
forces of the muscle forces, of the jaw damping and of any external loads (OpenSim's
ExternalLoads convention, :mod:`~jawport.porting.engines.dart_external_loads`) on the planar
coordinates (DART's world Jacobian of the jaw body), d'Alembert's principle on the manifold gives

    (J^T M J) qddot = J^T (tau - C - g - M Jdot qdot) + Q_law(q, qdot),

where Q_law is each coordinate's :class:`~jawport.joints.two_dof.CoordinateForceLaw` (the
law OpenSim realises as ``ExpressionBasedCoordinateForce``; protrusion law in mm and N) and, with
the ``jawdemo`` configuration, the bite contact's generalized force
(:meth:`~jawport.joints.two_dof.TwoDofTmj.contact_generalized_force_si`; OpenSim: an
``ExpressionBasedBushingForce`` per bite point).
The constraint forces that hold the jaw on the manifold do no work along J and drop out.
The jaw damping (:class:`~jawport.joints.two_dof.JawDamping`, ArtiSynth's frame damping) is
the wrench F = -d_t v(p), T = -d_r omega at the damped jaw point p, applied each evaluation
through DART's world Jacobian of the jaw at p (OpenSim: a zero-stiffness ``BushingForce``).
Beyond the cubic's length the path continues along its end tangent (H'' = 0 there).

Muscles: Millard2012 rigid tendon (:mod:`jawport.muscles.millard`), straight from the fixed
point to the jaw point, tension applied to the jaw at its attachment along the line; the
three curves are tabulated once as cubic Hermite interpolants of millard.py's exact values
and slopes on fine uniform grids (:mod:`jawport.muscles.tabulated`; deviation from the
exact force below 1e-8 of the maximum force, checked by the tests). Activations follow OpenSim's first-order
activation dynamics and start at each muscle's minimum activation (OpenSim's
``default_activation`` as jawport writes it).

Integration: the state y = (theta, s, thetadot, sdot, activations) is stiff: the jaw damping
(403 N*s/m at the jaw origin and 1.089 N*m*s/rad on a 0.2 kg jaw) and the force-velocity slope
of active muscles near isometric speed put eigenvalues of d(ydot)/dy between about -4.6e3 1/s
(passive, at ICP) and -2.1e4 1/s (opener set at full excitation, at ICP), so the classical fourth-order
Runge-Kutta method (``method="rk4"``) is stable only below about 1.3e-4 s; it runs at
ArtiSynth's 1e-4 s (:data:`RK4_STEP_S`) as the reference. The default is the two-stage
Rosenbrock-W method ROS2 (Verwer et al. 1999; ``method="ros2"``) at the fixed step
:data:`DEFAULT_STEP_S`: second order for any W = I - gamma h A, L-stable with the exact
Jacobian. A holds the mechanical 4x4 Jacobian by forward differences of the reduced dynamics
(refreshed every step while activations change, every :data:`JACOBIAN_REFRESH_STEPS` steps
once they have settled; a step in which a stop (a coordinate law's limit, the bite contact) engages
is made again in :data:`STOP_SUBSTEPS` steps, A taken at each) and -1/tau on the activations; the
activation-to-motion coupling is left out (allowed for W-methods; activations do not depend on
the motion, so stability is kept). :func:`step_halving_difference_mm` reruns at half the step and returns the largest
incisor-path difference, the accuracy check the tests assert.

Kernels: ROS2 runs in C (:mod:`~jawport.porting.engines.dart_kernel`, ``kernel="c"``; compiled with
the system C compiler at first use) or in numpy (``kernel="numpy"``, the methods of this module);
the default ``"auto"`` takes C where a compiler is found. The C kernel computes exactly this
module's arithmetic (muscle lines, tabulated Millard forces, damping, laws, reduction, activation
dynamics, the stepper) and calls DART back at every evaluation for M and C + g (M only when the
positions changed: it depends on them alone), so both kernels agree to round-off. The numpy path
also serves the RK4 reference and duck-typed ports (objects with their own ``accelerations``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from jawport.ground.budget import WallTimeBudget
from jawport.ground.errors import ModelError, SolverError
from jawport.ground.terminal import report_progress
from jawport.joints.kinds import two_dof_joint
from jawport.joints.two_dof import JOINT_NAME, OPENING, PROTRUSION, CubicPath
from jawport.models.frames import MM_TO_M, gape_mm, point_to_si
from jawport.models.ported import PortedModel
from jawport.models.types import INCISOR, JAW_BODY, TRACKED_MARKERS
from jawport.muscles.millard import activation_derivative, millard_muscles
from jawport.muscles.tabulated import TabulatedMillard
from jawport.porting.formats.skel import PLANAR_DOF_NAMES, read_port_spec
from jawport.porting.ported.port_spec import PortSpec, port_spec

if TYPE_CHECKING:
    from collections.abc import Callable

    from jawport.porting.engines.dart_external_loads import DartExternalLoads
    from jawport.porting.engines.dart_kernel import KernelModel

DEFAULT_STEP_S = 2.5e-3
DEFAULT_METHOD = "ros2"
RK4_STEP_S = 1e-4
DEFAULT_REPORT_STEP_S = 0.005
DEFAULT_MARKERS = TRACKED_MARKERS
COORDINATES = (OPENING, PROTRUSION)
M_TO_MM = 1.0 / MM_TO_M
ROS2_GAMMA = 1.0 + 1.0 / np.sqrt(2.0)
# Forward-difference steps for (opening rad, protrusion m, their speeds).
JACOBIAN_DELTAS = (1e-7, 1e-9, 1e-6, 1e-8)
JACOBIAN_REFRESH_STEPS = 8
# Activations change slower than this (1/s): the Jacobian is refreshed every
# JACOBIAN_REFRESH_STEPS steps only, else at every step.
SETTLED_ACTIVATION_RATE = 0.5
# A step at whose stage or end a stop (a coordinate law's limit, the bite contact) pushes more than
# STOP_GROWTH times as hard as where the Jacobian was taken (a quadratic law's stiffness 2 k d grows with
# the depth d; it is 0 at the limit) is made again in STOP_SUBSTEPS steps, the Jacobian taken at each
# (the jawmodel clench at 2.5 ms: 0.2 mm past the teeth in one step, 0.002 mm in ten).
STOP_SUBSTEPS = 10
STOP_GROWTH = 4.0
METHODS = ("ros2", "rk4")
KERNELS = ("auto", "c", "numpy")
DEFAULT_KERNEL = "auto"


# ---------------------------------------------------------------- building the skeleton


def build_skeleton(spec: PortSpec):
    """A dartpy ``Skeleton`` built in memory from the description (same as the .skel file).

    Markers stay in the description: dartpy cannot create ``Marker`` nodes, so only the
    ``.skel`` file carries them as DART markers as well.
    """
    import dartpy as dart

    skeleton = dart.dynamics.Skeleton(spec.name)
    nodes: dict[str, Any] = {}  # dartpy BodyNodes by name
    for body in spec.bodies:
        parent = nodes.get(body.parent)
        if body.joint_type == "weld":
            joint, node = skeleton.createWeldJointAndBodyNodePair(parent)
        else:
            joint, node = _planar_pair(dart, skeleton, parent, body)
        joint.setName(body.joint_name)
        node.setName(body.name)
        set_body_inertia(node, body)
        nodes[body.name] = node
    skeleton.setGravity(np.asarray(spec.gravity_m_s2, dtype=float))
    return skeleton


def _planar_pair(dart, skeleton, parent, body):
    frame = dart.math.Isometry3()
    frame.set_translation(np.asarray(body.joint_origin_m, dtype=float))
    return planar_joint_pair(dart, skeleton, parent, frame)


def planar_joint_pair(dart, skeleton, parent, frame):
    """A planar joint in the x-y plane at ``frame`` of both bodies (DOFs PLANAR_DOF_NAMES) and its child node."""
    properties = dart.dynamics.PlanarJointProperties()
    properties.mT_ParentBodyToJoint = frame
    properties.mT_ChildBodyToJoint = frame
    joint, node = skeleton.createPlanarJointAndBodyNodePair(parent, properties)
    joint.setXYPlane()
    for index, name in enumerate(PLANAR_DOF_NAMES):
        joint.setDofName(index, name)
    return joint, node


def set_body_inertia(node, body) -> None:
    """Mass, centre of mass and inertia (SI, body frame) of ``body`` on the DART node."""
    matrix = np.asarray(body.inertia_kg_m2, dtype=float)
    node.setMass(body.mass_kg)
    node.setLocalCOM(np.asarray(body.com_m, dtype=float))
    node.setMomentOfInertia(matrix[0, 0], matrix[1, 1], matrix[2, 2], matrix[0, 1], matrix[0, 2], matrix[1, 2])


def read_skel_skeleton(path: Path):
    """The skeleton of a ``.skel`` file as DART's own ``SkelParser`` reads it.

    DART is given the plain absolute path: it does not decode a ``file:`` URI's percent escapes, so a
    path with spaces or non-ASCII characters would not be found by its URI."""
    import dartpy as dart

    world = dart.utils.SkelParser.readWorld(str(Path(path).resolve()))
    if world is None or world.getNumSkeletons() != 1:
        raise ModelError(f"{path}: DART's SkelParser did not read one skeleton")
    skeleton = world.getSkeleton(0)
    skeleton.setGravity(world.getGravity())
    return skeleton


# ---------------------------------------------------------------- the reduced dynamics


@dataclass(frozen=True)
class PlanarMap:
    """x(q), J and Jdot qdot of the TMJ on the planar joint (SI; path coefficients in mm).

    Beyond ``length_mm`` the path is the cubic's end tangent (:class:`~jawport.joints.two_dof.CubicPath`).
    """

    a: float
    b: float
    c: float
    length_mm: float = math.inf

    @classmethod
    def of(cls, path: CubicPath) -> "PlanarMap":
        return cls(*path.coefficients, path.length_mm)

    def height_slope_curvature(self, s: float) -> tuple[float, float, float]:
        """H (mm), H' and H'' (1/mm) at forward travel s (mm)."""
        a, b, c = self.a, self.b, self.c
        if s <= self.length_mm:
            return ((a * s + b) * s + c) * s, (3 * a * s + 2 * b) * s + c, 6 * a * s + 2 * b
        end = self.length_mm
        end_slope = (3 * a * end + 2 * b) * end + c
        return ((a * end + b) * end + c) * end + end_slope * (s - end), end_slope, 0.0

    def positions(self, opening_rad: float, protrusion_m: float) -> np.ndarray:
        height_mm = self.height_slope_curvature(protrusion_m * M_TO_MM)[0]
        return np.array([protrusion_m, height_mm / M_TO_MM, -opening_rad])

    def jacobian(self, protrusion_m: float) -> np.ndarray:
        slope = self.height_slope_curvature(protrusion_m * M_TO_MM)[1]
        return np.array([[0.0, 1.0], [0.0, slope], [-1.0, 0.0]])

    def bias_acceleration(self, protrusion_m: float, protrusion_speed: float) -> np.ndarray:
        curvature_per_m = self.height_slope_curvature(protrusion_m * M_TO_MM)[2] * M_TO_MM
        return np.array([0.0, curvature_per_m * protrusion_speed**2, 0.0])


@dataclass(frozen=True, eq=False)
class PlanarGeometry:
    """The muscle and damping points relative to the joint centre, for the two-DOF port's fast path.

    The planar joint's frames both sit at the TMJ centre c (body frame = world frame at ICP), so a
    jaw point p is at c + t + R(phi) (p - c) for the planar positions x = (t_x, t_y, phi): DART's
    PlanarJoint transform, written out (the tests check it against DART's world transform). Jaw
    points only turn about z, so each muscle's z span is fixed.
    """

    jaw_x: np.ndarray        # (muscles,) m, jaw points - c
    jaw_y: np.ndarray
    fixed_x: np.ndarray      # (muscles,) m, fixed points - c
    fixed_y: np.ndarray
    span_z_squared: np.ndarray  # (muscles,) m^2
    damping_x: float         # m, damped jaw point - c
    damping_y: float

    @classmethod
    def of(cls, centre_m: np.ndarray, fixed_m: np.ndarray, jaw_m: np.ndarray, damping_m: np.ndarray):
        jaw, fixed, damping = jaw_m - centre_m, fixed_m - centre_m, damping_m - centre_m
        return cls(jaw[:, 0].copy(), jaw[:, 1].copy(), fixed[:, 0].copy(), fixed[:, 1].copy(),
                   (fixed[:, 2] - jaw[:, 2]) ** 2, float(damping[0]), float(damping[1]))


@dataclass(frozen=True, eq=False)
class DartPort:
    """A DART skeleton of the port plus its muscles, TMJ map and coordinate laws."""

    spec: PortSpec
    skeleton: Any  # dartpy.dynamics.Skeleton (dartpy has no type stubs)
    jaw: Any  # its jaw dartpy.dynamics.BodyNode
    muscles: TabulatedMillard | None
    fixed_points_m: np.ndarray
    jaw_points_m: np.ndarray
    planar: PlanarMap
    damping_point_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    external_loads: DartExternalLoads | None = None  # time-dependent point forces
    geometry: PlanarGeometry | None = None

    @classmethod
    def from_spec(cls, spec: PortSpec, skeleton=None) -> "DartPort":
        tmj = two_dof_joint(spec.tmj)
        if tmj is None:
            raise ModelError(f"the two-DOF DART port cannot realise the {spec.tmj.kind} TMJ; use DartSaloon")
        skeleton = build_skeleton(spec) if skeleton is None else skeleton
        _check_skeleton(skeleton)
        muscles = TabulatedMillard.of(millard_muscles([m.millard for m in spec.muscles])) if spec.muscles else None
        fixed = np.array([m.fixed_point_m for m in spec.muscles]).reshape(-1, 3)
        jaw = np.array([m.jaw_point_m for m in spec.muscles]).reshape(-1, 3)
        damping = point_to_si(tmj.jaw_damping.point_mm)
        return cls(spec, skeleton, skeleton.getBodyNode(JAW_BODY), muscles, fixed, jaw, PlanarMap.of(tmj.path),
                   damping, geometry=PlanarGeometry.of(spec.tmj_centre_m, fixed, jaw, damping))

    @classmethod
    def from_ported(cls, ported: PortedModel) -> "DartPort":
        return cls.from_spec(port_spec(ported))

    @classmethod
    def from_skel(cls, path: Path) -> "DartPort":
        """The port of a ``.skel`` file, with the skeleton DART's SkelParser reads from it."""
        return cls.from_spec(read_port_spec(path), read_skel_skeleton(path))

    @property
    def muscle_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.spec.muscles)

    def set_state(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Put the skeleton at x(q), J qdot; returns J."""
        jacobian = self.planar.jacobian(q[1])
        self.skeleton.setPositions(self.planar.positions(q[0], q[1]))
        self.skeleton.setVelocities(jacobian @ qdot)
        return jacobian

    def _muscle_lines(self, xdot: np.ndarray):
        """World Jacobian, lever arms, unit lines, lengths (m) and lengthening speeds (m/s)."""
        transform = self.jaw.getWorldTransform().matrix()
        world_jacobian = self.jaw.getWorldJacobian(np.zeros(3))
        arms = self.jaw_points_m @ transform[:3, :3].T
        velocities = world_jacobian[3:] @ xdot + _cross(world_jacobian[:3] @ xdot, arms)
        lines = self.fixed_points_m - (arms + transform[:3, 3])
        lengths = np.sqrt(np.einsum("ij,ij->i", lines, lines))
        units = lines / lengths[:, None]
        return world_jacobian, arms, units, lengths, -np.einsum("ij,ij->i", units, velocities)

    def muscle_tensions_n(self, q: np.ndarray, qdot: np.ndarray, activations: np.ndarray) -> np.ndarray:
        """Tendon force (N) of every muscle at the TMJ state (q, qdot)."""
        jacobian = self.set_state(q, qdot)
        _, _, _, lengths, speeds = self._muscle_lines(jacobian @ qdot)
        assert self.muscles is not None
        return self.muscles.tendon_force_n(lengths * M_TO_MM, speeds * M_TO_MM, activations)

    def muscle_generalized_forces(self, activations: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """Planar generalised forces of all muscle tensions (skeleton state already set)."""
        if self.muscles is None:
            return np.zeros(3)
        world_jacobian, arms, units, lengths, speeds = self._muscle_lines(xdot)
        tensions = self.muscles.tendon_force_n(lengths * M_TO_MM, speeds * M_TO_MM, activations)
        forces = units * tensions[:, None]
        return world_jacobian[3:].T @ forces.sum(axis=0) + world_jacobian[:3].T @ _cross(arms, forces).sum(axis=0)

    def damping_generalized_forces(self, xdot: np.ndarray) -> np.ndarray:
        """Planar generalised forces of the jaw damping wrench (skeleton state already set).

        Body frame = world frame at ICP, so the damped point's body coordinates are its ICP
        world position.
        """
        damping = self.spec.tmj.two_dof.jaw_damping
        world_jacobian = self.jaw.getWorldJacobian(self.damping_point_m)
        velocity = world_jacobian @ xdot
        wrench = np.concatenate([-damping.rotational_n_m_s_per_rad * velocity[:3],
                                 -damping.translational_n_s_per_m * velocity[3:]])
        return world_jacobian.T @ wrench

    def law_forces(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """The coordinate laws and (``jawdemo``) the bite contact, in (N*m, N)."""
        tmj = self.spec.tmj.two_dof
        opening = tmj.opening_law.generalized_force(q[0], qdot[0])
        protrusion = tmj.protrusion_law.generalized_force(q[1] * M_TO_MM, qdot[1] * M_TO_MM)
        laws = np.array([float(opening), float(protrusion)])
        if tmj.bite_contact is not None:
            laws += tmj.contact_generalized_force_si(float(q[0]), float(q[1]) * M_TO_MM)
        return laws

    def accelerations(self, q: np.ndarray, qdot: np.ndarray, activations: np.ndarray,
                      time_s: float = 0.0) -> np.ndarray:
        """qddot of the reduced dynamics (module docstring) at ``time_s`` (the external loads' time).

        DART gives the mass matrix and the Coriolis and gravity forces at the mapped state; the
        muscle, damping and law forces and the 2x2 reduction are written out for the planar joint
        (:meth:`planar_forces`), in floats where they are scalars: no per-evaluation Jacobians.
        """
        theta, travel, theta_dot, travel_dot = float(q[0]), float(q[1]), float(qdot[0]), float(qdot[1])
        height_mm, slope, curvature_per_mm = self.planar.height_slope_curvature(travel * M_TO_MM)
        x, xdot = (travel, height_mm / M_TO_MM, -theta), (travel_dot, slope * travel_dot, -theta_dot)
        if not all(map(math.isfinite, (*x, *xdot))):
            raise SolverError("DART port integration diverged (a non-finite state; DART is not given it)")
        self.skeleton.setPositions(np.array(x))
        self.skeleton.setVelocities(np.array(xdot))
        mass = self.skeleton.getMassMatrix()
        bias = self.skeleton.getCoriolisAndGravityForces()
        lift = curvature_per_mm * M_TO_MM * travel_dot * travel_dot  # y of Jdot qdot
        applied = self.planar_forces(x, xdot, activations)
        if self.external_loads is not None:
            applied = applied + self.external_loads.generalized_forces(self.jaw, time_s)
        f0, f1, f2 = (applied[k] - bias[k] - mass[k, 1] * lift for k in range(3))
        opening, protrusion = self.law_forces_of(theta, theta_dot, travel, travel_dot)
        return np.array(_reduced_solve(mass, slope, -f2 + opening, f0 + slope * f1 + protrusion))

    def planar_forces(self, x, xdot, activations) -> np.ndarray:
        """Generalised forces of the muscles and the jaw damping on the planar positions
        x = (t_x, t_y, phi) at speeds ``xdot`` (floats)."""
        g = self.geometry
        assert g is not None
        c, s = math.cos(x[2]), math.sin(x[2])
        forces = (0.0, 0.0, 0.0)
        if self.muscles is not None:
            rx, ry = c * g.jaw_x - s * g.jaw_y, s * g.jaw_x + c * g.jaw_y
            dx, dy = (g.fixed_x - x[0]) - rx, (g.fixed_y - x[1]) - ry
            lengths = np.sqrt(dx * dx + dy * dy + g.span_z_squared)
            ux, uy = dx / lengths, dy / lengths
            speeds = -(ux * (xdot[0] - xdot[2] * ry) + uy * (xdot[1] + xdot[2] * rx))
            tensions = self.muscles.tendon_force_n(lengths * M_TO_MM, speeds * M_TO_MM, activations)
            forces = (float(tensions @ ux), float(tensions @ uy), float(tensions @ (rx * uy - ry * ux)))
        damping = self.spec.tmj.two_dof.jaw_damping
        px, py = c * g.damping_x - s * g.damping_y, s * g.damping_x + c * g.damping_y
        fx = -damping.translational_n_s_per_m * (xdot[0] - xdot[2] * py)
        fy = -damping.translational_n_s_per_m * (xdot[1] + xdot[2] * px)
        return np.array((forces[0] + fx, forces[1] + fy,
                         forces[2] + px * fy - py * fx - damping.rotational_n_m_s_per_rad * xdot[2]))

    def law_forces_of(self, theta: float, theta_dot: float, travel_m: float, travel_speed_m_s: float):
        """The coordinate laws' (and the bite contact's) generalised forces (N*m, N), in floats."""
        tmj = self.spec.tmj.two_dof
        opening = law_force(tmj.opening_law, theta, theta_dot)
        protrusion = law_force(tmj.protrusion_law, travel_m * M_TO_MM, travel_speed_m_s * M_TO_MM)
        if tmj.bite_contact is not None:
            contact = tmj.contact_generalized_force_si(theta, travel_m * M_TO_MM)
            opening, protrusion = opening + float(contact[0]), protrusion + float(contact[1])
        return opening, protrusion

    def tmj_reaction(self, state: np.ndarray, time_s: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The TMJ's wrench on the jaw at the state (q, qdot, activations): (force N, moment N*m about
        the moving joint centre), ground frame. It is what holds the jaw on its planar joint and path
        beside the applied forces: M xddot + C + g less the muscles, the damping, the external loads
        and the bite contact, with xddot = J qddot + Jdot qdot (the coordinate laws are the joint's)."""
        q, qdot, activations = state[:2], state[2:4], state[4:]
        qddot = self.accelerations(q, qdot, activations, time_s)
        jacobian = self.set_state(q, qdot)
        x, xdot = self.skeleton.getPositions(), jacobian @ qdot
        xddot = jacobian @ qddot + self.planar.bias_acceleration(q[1], qdot[1])
        total = self.skeleton.getMassMatrix() @ xddot + self.skeleton.getCoriolisAndGravityForces()
        applied = self.planar_forces(tuple(x), tuple(xdot), activations)
        if self.external_loads is not None:
            applied = applied + self.external_loads.generalized_forces(self.jaw, time_s)
        planar = total - applied - self._bite_planar_forces()
        return np.array([planar[0], planar[1], 0.0]), np.array([0.0, 0.0, planar[2]])

    def _bite_planar_forces(self) -> np.ndarray:
        """The bite contact's forces as generalised forces on the planar joint (pose already set)."""
        from jawport.models.frames import point_from_si, vector_to_si

        contact = self.spec.tmj.two_dof.bite_contact
        if contact is None:
            return np.zeros(3)
        points = self.marker_positions_m(contact.names)
        forces = vector_to_si(contact.forces_n(point_from_si(np.array([points[n] for n in contact.names]))))
        transform = self.jaw.getWorldTransform().matrix()
        centre = transform[:3, :3] @ self.spec.tmj_centre_m + transform[:3, 3]
        moments = [np.cross(points[n] - centre, f)[2] for n, f in zip(contact.names, forces)]
        return np.array([forces[:, 0].sum(), forces[:, 1].sum(), float(np.sum(moments))])

    def marker_positions_m(self, names) -> dict[str, np.ndarray]:
        """World positions of jaw (or fixed) markers at the skeleton's current pose."""
        transform = self.jaw.getWorldTransform().matrix()
        positions = {}
        for name in names:
            marker = self.spec.marker(name)
            point = np.asarray(marker.position_m)
            positions[name] = transform[:3, :3] @ point + transform[:3, 3] if marker.body == JAW_BODY else point
        return positions


def _reduced_solve(mass: np.ndarray, slope: float, r0: float, r1: float) -> tuple[float, float]:
    """(J^T M J)^-1 (r0, r1) for the planar map's J = [[0, 1], [0, slope], [-1, 0]], in floats."""
    m00 = mass[2, 2]
    m01 = -(mass[2, 0] + slope * mass[2, 1])
    m10 = -(mass[0, 2] + slope * mass[1, 2])
    m11 = mass[0, 0] + slope * (mass[0, 1] + mass[1, 0]) + slope * slope * mass[1, 1]
    determinant = m00 * m11 - m01 * m10
    return (m11 * r0 - m01 * r1) / determinant, (m00 * r1 - m10 * r0) / determinant


def law_force(law, q: float, qdot: float) -> float:
    """:meth:`~jawport.joints.two_dof.CoordinateForceLaw.generalized_force` in floats."""
    below, above = max(law.lower - q, 0.0), max(q - law.upper, 0.0)
    return law.stiffness * (below * below - above * above) - law.damping * qdot


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product (numpy's ``cross`` is slow on small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _check_skeleton(skeleton) -> None:
    joint = skeleton.getJoint(JOINT_NAME)
    if joint is None or skeleton.getNumDofs() != 3 or joint.getType() != "PlanarJoint":
        raise ModelError("the DART port needs one planar joint 'tmj' and no other degree of freedom")
    if skeleton.getBodyNode(JAW_BODY) is None:
        raise ModelError(f"the DART skeleton has no body {JAW_BODY!r}")


# ---------------------------------------------------------------- integration


@dataclass(frozen=True)
class DartRun:
    """Sampled results of one DART port simulation (SI, world frame), like OpenSim's runs."""

    times_s: np.ndarray
    markers_m: Mapping[str, np.ndarray]
    coordinates: Mapping[str, np.ndarray]
    activations: np.ndarray
    step_s: float
    method: str
    force_samples: tuple[DartPort, np.ndarray, np.ndarray] | None = None  # what :attr:`forces` is computed from

    @functools.cached_property
    def forces(self) -> Mapping[str, np.ndarray]:
        """``forces.sto``'s columns (:func:`dart_forces`), computed when first asked for: they cost an
        evaluation of the dynamics per sample, several times the C kernel's whole run."""
        if self.force_samples is None:
            return {}
        return dart_forces(*self.force_samples, self.times_s)

    def marker_displacement_m(self, name: str) -> np.ndarray:
        track = self.markers_m[name]
        return track - track[0]

    def gape_mm(self) -> np.ndarray:
        """Vertical opening of the lower incisor from its start (mm, positive down)."""
        return gape_mm(self.markers_m[INCISOR])


def excitation_vector(port: DartPort, excitations: Mapping[str, float]) -> np.ndarray:
    from jawport.models.excitations import excitation_values

    return excitation_values(port.muscle_names, excitations)


def _derivative(port: DartPort, state: np.ndarray, excitation: np.ndarray, constants,
                time_s: float = 0.0) -> np.ndarray:
    q, qdot, activations = state[:2], state[2:4], state[4:]
    qddot = port.accelerations(q, qdot, activations, time_s)
    activation_rate = activation_derivative(excitation, activations, *constants)
    return np.concatenate([qdot, qddot, activation_rate])


def rk4_step(derivative, system, state, step, excitation, constants, time_s: float | None = None) -> np.ndarray:
    """One classical Runge-Kutta step of ``derivative(system, state, excitation, constants)``;
    with ``time_s`` the derivative also takes the stage time (the step starting at ``time_s``)."""
    def rate(y, offset):
        extra = () if time_s is None else (time_s + offset,)
        return derivative(system, y, excitation, constants, *extra)

    k1 = rate(state, 0.0)
    k2 = rate(state + 0.5 * step * k1, 0.5 * step)
    k3 = rate(state + 0.5 * step * k2, 0.5 * step)
    k4 = rate(state + step * k3, step)
    return state + step / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def _mechanical_jacobian(port, state, rate, time_s: float = 0.0) -> np.ndarray:
    """d(qdot, qddot)/d(q, qdot) (4x4) by forward differences of the reduced dynamics."""
    jacobian = np.zeros((4, 4))
    jacobian[:2, 2:] = np.eye(2)
    q, qdot, activations = state[:2], state[2:4], state[4:]
    for column, delta in enumerate(JACOBIAN_DELTAS):
        shifted = np.array((*q, *qdot))
        shifted[column] += delta
        jacobian[2:, column] = (port.accelerations(shifted[:2], shifted[2:], activations, time_s) - rate[2:4]) / delta
    return jacobian


class _Ros2Stepper:
    """The two-stage Rosenbrock-W method ROS2 (Verwer et al. 1999), order 2 for any W.

    W = I - gamma h A, with A the mechanical Jacobian (forward differences; a W-method keeps
    its order with any A, so A is refreshed at every step while activations still change and
    every ``refresh_steps`` steps once they have settled) and -1/tau on the activations (the
    activation-to-motion coupling is left out of A, which a W-method allows). A stop (a coordinate
    law's limit, the bite contact) that pushes at a step's stage or end more than ``STOP_GROWTH``
    times as hard as where A was taken (its stiffness grows with depth and is 0 at its limit, so A
    lacks it) makes the step be made again in ``stop_substeps`` steps with A taken at each, and A is
    taken at its end. A time-dependent
    load is evaluated at the stage times t and t + h: the method applied to the autonomous system
    with time as a state, A leaving out d/dt (again allowed), so the order stays 2.
    """

    mechanical: np.ndarray | None  # (I - gamma h A)^-1 of the mechanical states, from the first step on

    def __init__(self, port, step: float, excitation, constants, refresh_steps: int,
                 stop_substeps: int = STOP_SUBSTEPS):
        self.port, self.step, self.excitation, self.constants = port, step, excitation, constants
        self.refresh_steps, self.steps, self.mechanical = refresh_steps, 0, None
        self.stop_substeps, self.stops_in_jacobian = stop_substeps, np.zeros(2)

    def __call__(self, state: np.ndarray, time_s: float = 0.0) -> np.ndarray:
        port, step, excitation, constants = self.port, self.step, self.excitation, self.constants
        k1_rate = _derivative(port, state, excitation, constants, time_s)
        settled = np.max(np.abs(k1_rate[4:]), initial=0.0) < SETTLED_ACTIVATION_RATE
        if self.steps % (self.refresh_steps if settled else 1) == 0:
            self._take_jacobian(state, k1_rate, time_s)
        self.steps += 1
        activation = 1.0 + ROS2_GAMMA * step / activation_time_constant(excitation, state[4:], constants)

        def solve(vector):
            return np.concatenate([self.mechanical @ vector[:4], vector[4:] / activation])

        k1 = solve(k1_rate)
        k2 = solve(_derivative(port, state + step * k1, excitation, constants, time_s + step) - 2.0 * k1)
        result = state + step * (1.5 * k1 + 0.5 * k2)
        if self.stop_substeps and self._stops_outgrew_jacobian(state + step * k1, result):
            result = self._substeps(state, time_s)
        return result

    def _stops_outgrew_jacobian(self, *states) -> bool:
        """Whether a stop pushes at any of the states more than STOP_GROWTH times as hard as where the
        Jacobian was taken."""
        return any(np.any(_stop_forces(self.port, s) > STOP_GROWTH * self.stops_in_jacobian) for s in states)

    def _substeps(self, state: np.ndarray, time_s: float) -> np.ndarray:
        """The step made again in ``stop_substeps`` steps, A taken at each; then A at its end."""
        count = self.stop_substeps
        inner = _Ros2Stepper(self.port, self.step / count, self.excitation, self.constants, 1, stop_substeps=0)
        for index in range(count):
            state = inner(state, time_s + index * inner.step)
        end_s = time_s + self.step
        self._take_jacobian(state, _derivative(self.port, state, self.excitation, self.constants, end_s), end_s)
        return state

    def _take_jacobian(self, state: np.ndarray, rate: np.ndarray, time_s: float) -> None:
        """W^-1 at ``state`` (whose derivative is ``rate``), and the stops' forces there."""
        jacobian = _mechanical_jacobian(self.port, state, rate, time_s)
        self.mechanical = np.linalg.inv(np.eye(4) - ROS2_GAMMA * self.step * jacobian)
        self.stops_in_jacobian = _stop_forces(self.port, state)


def _stop_forces(port, state: np.ndarray) -> np.ndarray:
    """The stops' forces on (opening, protrusion) at the state's coordinates: |the coordinate law's
    stiffness part| + |the bite contact's| (0 off the limits and off contact, where their stiffness
    is 0 too, so a Jacobian taken there lacks it)."""
    spec = getattr(port, "spec", None)
    if spec is None:
        return np.zeros(2)
    return stop_forces_of(spec.tmj.two_dof, float(state[0]), float(state[1]))


def stop_forces_of(tmj, theta: float, travel_m: float) -> np.ndarray:
    """:func:`_stop_forces` of a two-DOF TMJ at opening ``theta`` (rad) and protrusion ``travel_m``."""
    travel_mm = travel_m * M_TO_MM
    laws = np.abs([law_force(tmj.opening_law, theta, 0.0), law_force(tmj.protrusion_law, travel_mm, 0.0)])
    if tmj.bite_contact is None:
        return laws
    return laws + np.abs(tmj.contact_generalized_force_si(theta, travel_mm))


def _stepper(method: str, port, step: float, excitation, constants, kernel_model=None):
    """The stepper of ``method``; with a :class:`~jawport.porting.engines.dart_kernel.KernelModel`,
    ROS2 runs in the C kernel."""
    if method == "ros2" and kernel_model is not None:
        return kernel_model.ros2_stepper(step, float(ROS2_GAMMA), SETTLED_ACTIVATION_RATE, JACOBIAN_DELTAS,
                                         JACOBIAN_REFRESH_STEPS, STOP_SUBSTEPS, STOP_GROWTH)
    if method == "rk4":
        return lambda state, time_s=0.0: rk4_step(_derivative, port, state, step, excitation, constants, time_s)
    if method == "ros2":
        return _Ros2Stepper(port, step, excitation, constants, JACOBIAN_REFRESH_STEPS)
    raise ModelError(f"unknown integration method {method!r} (known: {', '.join(METHODS)})")


def port_stepper(port: DartPort, step_s: float, excitation: np.ndarray, method: str = DEFAULT_METHOD):
    """One step of ``method`` (numpy path) at fixed excitations: ``stepper(state, time_s)`` gives
    the state (q, qdot, activations) ``step_s`` later; for a caller that changes the excitations
    from step to step."""
    return _stepper(method, port, step_s, np.asarray(excitation, dtype=float), activation_constants(port.spec))


def resolve_kernel(kernel: str, method: str) -> str:
    """The kernel that runs: ``"auto"`` is ``"c"`` for ROS2 where a C compiler is found, else ``"numpy"``."""
    if kernel not in KERNELS:
        raise ModelError(f"unknown kernel {kernel!r} (known: {', '.join(KERNELS)})")
    if kernel == "c" and method != "ros2":
        raise ModelError(f"the C kernel runs ROS2 only, not {method!r}")
    if kernel == "auto":
        from jawport.porting.engines.dart_kernel import kernel_available

        return "c" if method == "ros2" and kernel_available() else "numpy"
    return kernel


def _kernel_model(port: DartPort, kernel: str, method: str, excitation, constants):
    """The C kernel's model of the port at these excitations, or None for the numpy path."""
    if resolve_kernel(kernel, method) != "c":
        return None
    from jawport.porting.engines.dart_kernel import KernelModel

    return KernelModel.of(port, excitation, constants, M_TO_MM)


def _advance(stepper, state: np.ndarray, count: int, start_s: float, step_s: float) -> np.ndarray:
    """``count`` steps from ``start_s``: in one call of a kernel stepper, else step by step."""
    if hasattr(stepper, "advance"):
        return stepper.advance(state, count, start_s)
    for index in range(count):
        state = stepper(state, start_s + index * step_s)
    return state


@dataclass(frozen=True)
class _ExcitationSetter:
    """Sets the excitations a stepper reads (the numpy steppers' array, the C kernel's) to a schedule's."""

    excitation: np.ndarray
    kernel_model: KernelModel | None
    excitation_at: Callable[[float], np.ndarray]

    def at(self, time_s: float) -> None:
        self.excitation[:] = self.excitation_at(time_s)
        if self.kernel_model is not None:
            self.kernel_model.set_excitation(self.excitation)


def _advance_controlled(stepper, state: np.ndarray, count: int, start_s: float, step_s: float,
                        setter: _ExcitationSetter) -> np.ndarray:
    """``count`` steps from ``start_s``, each with the excitations at its middle."""
    for index in range(count):
        time_s = start_s + index * step_s
        setter.at(time_s + 0.5 * step_s)
        state = _advance(stepper, state, 1, time_s, step_s)
    return state


def activation_time_constant(excitation, activation, constants) -> np.ndarray:
    rising, falling, minimum = constants
    a = np.minimum(np.maximum(activation, minimum), 1.0)
    scale = 0.5 + 1.5 * a
    return np.where(excitation > a, rising * scale, falling / scale)


def activation_constants(spec: PortSpec | PortedModel):
    """Activation and deactivation time constants (s) and minimum activation, one entry a muscle."""
    millard = [m.millard for m in spec.muscles]
    return (np.array([p.activation_time_constant_s for p in millard]),
            np.array([p.deactivation_time_constant_s for p in millard]),
            np.array([p.minimum_activation for p in millard]))


def _sample(port: DartPort, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """DART's world transform of the jaw (4x4) at the state's positions x(q), and the state."""
    port.skeleton.setPositions(port.planar.positions(state[0], state[1]))
    return port.jaw.getWorldTransform().matrix(), state


def marker_tracks_m(port: DartPort, transforms: np.ndarray, names) -> dict[str, np.ndarray]:
    """World tracks (n, 3) of jaw (or fixed) markers over the jaw's world transforms (n, 4, 4), as
    :meth:`DartPort.marker_positions_m` gives them pose by pose."""
    tracks = {}
    for name in names:
        marker = port.spec.marker(name)
        point = np.asarray(marker.position_m, dtype=float)
        tracks[name] = transforms[:, :3, :3] @ point + transforms[:, :3, 3] if marker.body == JAW_BODY \
            else np.tile(point, (len(transforms), 1))
    return tracks


def report_times(duration_s: float, step_s: float, report_step_s: float) -> np.ndarray:
    """Sample times 0, report step, ... up to the duration (the last interval may be shorter)."""
    if not duration_s > 0:
        raise ModelError(f"simulation duration must be positive, got {duration_s}")
    if not (step_s > 0 and 0 < report_step_s <= duration_s):
        raise ModelError(f"need step ({step_s}) > 0 and 0 < report step ({report_step_s}) <= duration ({duration_s})")
    count = int(np.ceil(duration_s / report_step_s - 1e-9))
    return np.minimum(np.arange(count + 1) * report_step_s, duration_s)


def steps_within(interval_s: float, step_s: float) -> tuple[int, float]:
    """Number and length of equal steps, none longer than ``step_s``, that fill an interval."""
    count = max(1, int(np.ceil(interval_s / step_s - 1e-9)))
    return count, interval_s / count


def simulate_dart_port(port: DartPort, excitations: Mapping[str, float], duration_s: float,
                       step_s: float = DEFAULT_STEP_S, report_step_s: float = DEFAULT_REPORT_STEP_S,
                       markers=DEFAULT_MARKERS, method: str = DEFAULT_METHOD, external_loads=None,
                       kernel: str = DEFAULT_KERNEL, controls=None) -> DartRun:
    """Constant excitations from ICP at rest, activations at their minimum.

    ``controls`` (a :class:`~jawport.porting.formats.controls.Controls`, in place of ``excitations``):
    each step takes the excitations at its middle (:meth:`Controls.values_at`'s rule).

    ``method`` integrates at fixed steps of at most ``step_s`` that divide each report interval.
    ``kernel`` (:data:`KERNELS`) chooses where ROS2 runs: ``"c"`` in the C kernel
    (:mod:`~jawport.porting.engines.dart_kernel`), ``"numpy"`` in Python, ``"auto"`` the C kernel
    where a C compiler is found; both give the same results to round-off.
    ``external_loads`` (an :class:`~jawport.porting.formats.external_loads.ExternalLoads`) adds
    its point forces and torques on the jaw (:mod:`~jawport.porting.engines.dart_external_loads`).
    """
    if external_loads is not None:
        from jawport.porting.engines.dart_external_loads import DartExternalLoads

        port = dataclasses.replace(port, external_loads=DartExternalLoads.of(external_loads))
    times = report_times(duration_s, step_s, report_step_s)
    excitation_at = None if controls is None else controls.schedule(port.muscle_names)
    excitation = excitation_vector(port, excitations) if excitation_at is None else excitation_at(0.0)
    constants = activation_constants(port.spec)
    state = np.concatenate([np.zeros(4), constants[2]])
    kernel_model = _kernel_model(port, kernel, method, excitation, constants)
    samples, steppers = [_sample(port, state)], {}
    budget = WallTimeBudget("DART port")
    for start, interval in zip(times[:-1], np.diff(times)):
        count, step = steps_within(float(interval), step_s)
        key = round(step, 15)
        if key not in steppers:
            steppers[key] = _stepper(method, port, step, excitation, constants, kernel_model)
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging step: the check below names it
            if excitation_at is None:
                state = _advance(steppers[key], state, count, float(start), step)
            else:
                state = _advance_controlled(steppers[key], state, count, float(start), step,
                                            _ExcitationSetter(excitation, kernel_model, excitation_at))
        if not np.isfinite(state).all():
            raise SolverError(f"DART port integration diverged by t = {start + interval:.4g} s (step {step:g} s): "
                              "pass simulate --step S with a smaller S (e.g. 0.001)")
        samples.append(_sample(port, state))
        report_progress(float(times[len(samples) - 1]), duration_s)
        budget.check(float(times[len(samples) - 1]))
    port.set_state(state[:2], state[2:4])
    return _run(port, samples, markers, times, steps_within(report_step_s, step_s)[1], method)


def _run(port: DartPort, samples, markers, times: np.ndarray, step_s: float, method: str) -> DartRun:
    states = np.array([s[1] for s in samples])
    tracks = marker_tracks_m(port, np.array([s[0] for s in samples]), markers)
    coordinates = {COORDINATES[0]: states[:, 0], COORDINATES[1]: states[:, 1]}
    return DartRun(times, tracks, coordinates, states[:, 4:], step_s, method,
                   (port, states, np.array([s[0] for s in samples])))


def dart_forces(port: DartPort, states: np.ndarray, transforms: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    """``forces.sto``'s columns (:mod:`jawport.porting.ported.forces`: muscles, bite contact, TMJ reaction)
    of sampled states (q, qdot, activations) at ``times`` and the jaw's world transforms there."""
    from jawport.porting.ported.forces import bite_contact_columns, millard_fiber_lengths_m, muscle_columns

    if port.muscles is None:
        return {}
    jaw_points = np.einsum("nij,mj->nmi", transforms[:, :3, :3], port.jaw_points_m) + transforms[:, None, :3, 3]
    lengths = np.linalg.norm(port.fixed_points_m[None] - jaw_points, axis=2)
    tensions = np.array([port.muscle_tensions_n(s[:2], s[2:4], s[4:]) for s in states])
    fibers = millard_fiber_lengths_m([m.millard for m in port.spec.muscles], lengths)
    columns = muscle_columns(port.muscle_names, tensions, states[:, 4:], fibers)
    contact = port.spec.tmj.two_dof.bite_contact
    if contact is not None:
        tracks = marker_tracks_m(port, transforms, contact.names)
        columns.update(bite_contact_columns(contact, tracks))
    columns.update(_tmj_columns(port, states, times))
    if port.external_loads is not None:
        columns.update(_external_columns(port, transforms, times))
    return columns


def _external_columns(port: DartPort, transforms: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    from jawport.porting.ported.forces import vector_columns

    assert port.external_loads is not None
    loads = port.external_loads.loads
    totals = [np.sum([f for f, _ in loads.point_forces_on(JAW_BODY, float(t), m[:3, :3], m[:3, 3])] or [np.zeros(3)],
                     axis=0) for t, m in zip(times, transforms)]
    return vector_columns("external_force", totals, magnitude=False)


def _tmj_columns(port: DartPort, states: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    from jawport.porting.ported.forces import split_between_condyles, tmj_columns

    sides = []
    for state, time_s in zip(states, times):
        force, moment = port.tmj_reaction(state, float(time_s))
        condyles = port.marker_positions_m(("ltmj", "rtmj"))
        sides.append(split_between_condyles(force, moment, condyles["ltmj"], condyles["rtmj"]))
    return tmj_columns(sides)


def step_halving_difference_mm(port: DartPort, excitations: Mapping[str, float], duration_s: float,
                               step_s: float = DEFAULT_STEP_S, method: str = DEFAULT_METHOD,
                               kernel: str = DEFAULT_KERNEL) -> float:
    """Largest incisor-position difference (mm) between runs at ``step_s`` and ``step_s / 2``."""
    coarse = simulate_dart_port(port, excitations, duration_s, step_s, method=method, kernel=kernel)
    fine = simulate_dart_port(port, excitations, duration_s, step_s / 2, method=method, kernel=kernel)
    difference = coarse.markers_m[INCISOR] - fine.markers_m[INCISOR]
    return float(np.max(np.linalg.norm(difference, axis=1)) * M_TO_MM)
