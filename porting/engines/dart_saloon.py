"""The saloon-door TMJ (:mod:`jawport.joints.saloon`) in DART, in reduced coordinates.

dartpy's mimic couplings are linear, and the coupling of the pins to the phantom coordinate
is not (zero on one side, linear on the other, a quartic blend between). So the coupling is
not left to DART's constraint solver: the skeleton carries the whole chain as real DART
joints, and the motion is integrated in the three independent coordinates

    q = (opening [rad], protrusion s [m], lateral phi [rad]),

with every joint position an exact function of q:

- ``tmj_lateral`` (revolute, ground -> lateral phantom): phi;
- ``tmj_pin_left`` (revolute; universal with the path tilt for ``saloon-path``):
  theta_L = ramp(phi) [, gamma_L = tilt(theta_L)];
- ``tmj_pin_right``: theta_R = -ramp(-phi) [, gamma_R = tilt(theta_R)]; its child frame on
  phantom body 2 holds the leak compensation;
- ``tmj`` (planar, phantom 2 -> jaw): (s, H(s), -opening) as in :mod:`jawport.porting.engines.dart_port`.

Forces: the muscles and the jaw damping (F = -d_t v at the damped point, T = -d_r omega) of
:class:`~jawport.porting.engines.dart_port.DartPort` through DART's world Jacobian of the jaw, and the
coordinate laws (opening, protrusion, lateral soft limits).

With x(q) the DART positions, J = dx/dq and Jdot qdot from the ramp's and tilt's exact first
and second derivatives, DART's M(x), Coriolis-and-gravity C(x, xdot) and the generalised
forces tau of the muscles and condyle dampers give the reduced dynamics

    (J^T M J) qddot = J^T (tau - C - M Jdot qdot) + Q_law(q, qdot).

Why this is sound: the couplers are holonomic, scleronomic constraints x = x(q) and J has
full column rank (d theta_L/d phi + d theta_R/d phi = 1, so phi always moves a pin), so by
d'Alembert the constraint forces do no work along J and drop out; the coupling holds to
rounding error at every step (no drift, no Baumgarte terms, no approximation of the
coupling), so its error is that of evaluating ramp(phi) in floating point.
:func:`coupling_error_rad` measures it on a run; :func:`kinematic_error_m` compares the DART
skeleton's markers with the neutral spec's jaw transform.

Integration: classical RK4 at a fixed step, as the two-DOF DART port.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.ground.budget import WallTimeBudget
from jawport.ground.errors import ConversionError, ModelError, SolverError
from jawport.ground.terminal import report_progress
from jawport.joints.kinds import saloon_door
from jawport.joints.saloon import LATERAL, LATERAL_PHANTOM, PHANTOM_1, PHANTOM_2, SaloonPin, SaloonTmj
from jawport.joints.two_dof import JOINT_NAME
from jawport.models import frames
from jawport.models.frames import transform_to_si
from jawport.models.ported import PortedModel
from jawport.models.types import JAW_BODY, TRACKED_MARKERS
from jawport.muscles.millard import activation_derivative, millard_muscles
from jawport.porting.engines.dart_port import (
    M_TO_MM,
    DartPort,
    DartRun,
    PlanarMap,
    TabulatedMillard,
    activation_constants,
    excitation_vector,
    planar_joint_pair,
    read_skel_skeleton,
    rk4_step,
    set_body_inertia,
)
from jawport.porting.formats.skel import read_port_spec
from jawport.porting.ported.port_spec import PortSpec, port_spec

COORDINATES = ("tmj_opening", "tmj_protrusion", LATERAL)
DEFAULT_STEP_S = 1e-4
DEFAULT_REPORT_STEP_S = 0.005
DEFAULT_MARKERS = TRACKED_MARKERS


def _isometry(dart, transform: np.ndarray):
    isometry = dart.math.Isometry3()
    isometry.set_rotation(np.asarray(transform[:3, :3], dtype=float))
    isometry.set_translation(np.asarray(transform[:3, 3], dtype=float))
    return isometry


def _translation_si(point_mm) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, 3] = frames.point_to_si(point_mm)
    return transform


def _set_phantom_inertia(node, saloon: SaloonTmj, point_mm) -> None:
    moment = saloon.phantom.inertia_kg_mm2 * frames.KG_MM2_TO_KG_M2
    node.setMass(saloon.phantom.mass_kg)
    node.setLocalCOM(frames.point_to_si(point_mm))
    node.setMomentOfInertia(moment, moment, moment, 0.0, 0.0, 0.0)


def _pin_pair(dart, skeleton, parent, pin: SaloonPin, child_transform_si: np.ndarray):
    """A revolute (or, with the path tilt, universal) joint about the pin's pivot."""
    kind = "Universal" if pin.tilt is not None else "Revolute"
    properties = getattr(dart.dynamics, f"{kind}JointProperties")()
    properties.mT_ParentBodyToJoint = _isometry(dart, _translation_si(pin.pivot_mm))
    properties.mT_ChildBodyToJoint = _isometry(dart, child_transform_si)
    joint, node = getattr(skeleton, f"create{kind}JointAndBodyNodePair")(parent, properties)
    axis = frames.vector_to_si(pin.axis)
    if pin.tilt is None:
        joint.setAxis(axis)
    else:
        joint.setAxis1(axis)
        joint.setAxis2(frames.vector_to_si(pin.tilt.tilt_axis))
    joint.setName(pin.name)
    return joint, node


def _lateral_pair(dart, skeleton, saloon: SaloonTmj):
    properties = dart.dynamics.RevoluteJointProperties()
    centre = _isometry(dart, _translation_si(saloon.two_dof.centre_mm))
    properties.mT_ParentBodyToJoint = centre
    properties.mT_ChildBodyToJoint = centre
    joint, node = skeleton.createRevoluteJointAndBodyNodePair(None, properties)
    joint.setAxis(frames.vector_to_si((0.0, 0.0, 1.0)))
    joint.setName(LATERAL)
    node.setName(LATERAL_PHANTOM)
    _set_phantom_inertia(node, saloon, saloon.two_dof.centre_mm)
    return joint


def _jaw_pair(dart, skeleton, parent, spec: PortSpec):
    body = next(b for b in spec.bodies if b.name == JAW_BODY)
    frame = _isometry(dart, _translation_si(spec.tmj.two_dof.centre_mm))
    joint, node = planar_joint_pair(dart, skeleton, parent, frame)
    joint.setName(JOINT_NAME)
    node.setName(JAW_BODY)
    set_body_inertia(node, body)
    return joint


def build_saloon_skeleton(spec: PortSpec, saloon: SaloonTmj):
    """The dartpy skeleton: fixed bodies welded to the world, then the saloon-door chain and the jaw."""
    import dartpy as dart

    skeleton = dart.dynamics.Skeleton(spec.name)
    for body in spec.bodies:
        if body.name == JAW_BODY:
            continue
        joint, node = skeleton.createWeldJointAndBodyNodePair(None)
        joint.setName(body.joint_name)
        node.setName(body.name)
        node.setMass(body.mass_kg)
    _lateral_pair(dart, skeleton, saloon)
    _, phantom_1 = _pin_pair(dart, skeleton, None, saloon.left, _translation_si(saloon.left.pivot_mm))
    phantom_1.setName(PHANTOM_1)
    _set_phantom_inertia(phantom_1, saloon, saloon.left.pivot_mm)
    child = transform_to_si(np.linalg.inv(saloon.compensation)) @ _translation_si(saloon.right.pivot_mm)
    _, phantom_2 = _pin_pair(dart, skeleton, phantom_1, saloon.right, child)
    phantom_2.setName(PHANTOM_2)
    _set_phantom_inertia(phantom_2, saloon, saloon.right.pivot_mm)
    _jaw_pair(dart, skeleton, phantom_2, spec)
    skeleton.setGravity(np.asarray(spec.gravity_m_s2, dtype=float))
    return skeleton


@dataclass(frozen=True)
class DofLayout:
    """Indices of the saloon-door joints' degrees of freedom in the skeleton."""

    lateral: int
    left: tuple[int, ...]
    right: tuple[int, ...]
    planar: tuple[int, int, int]
    count: int

    @classmethod
    def of(cls, skeleton) -> "DofLayout":
        def indices(name):
            joint = skeleton.getJoint(name)
            return tuple(joint.getIndexInSkeleton(k) for k in range(joint.getNumDofs()))
        return cls(indices(LATERAL)[0], indices("tmj_pin_left"), indices("tmj_pin_right"),
                   indices(JOINT_NAME), skeleton.getNumDofs())


@dataclass(frozen=True, eq=False)
class SaloonMap:
    """x(q), J(q) and Jdot qdot of the saloon-door chain (module docstring)."""

    saloon: SaloonTmj
    layout: DofLayout
    planar: PlanarMap

    def _pin_rows(self, pin: SaloonPin, phi: float):
        """(positions, d/dphi, d2/dphi2) of a pin's dofs."""
        theta, slope, curvature = (float(f(phi)) for f in (pin.coupling.value, pin.coupling.first,
                                                           pin.coupling.second))
        if pin.tilt is None:
            return [theta], [slope], [curvature]
        gamma, tilt_slope, tilt_curvature = pin.tilt.angle(theta)
        return ([theta, gamma], [slope, tilt_slope * slope],
                [curvature, tilt_curvature * slope**2 + tilt_slope * curvature])

    def evaluate(self, q: np.ndarray, qdot: np.ndarray):
        """Positions x, Jacobian J (dofs x 3) and bias acceleration Jdot qdot."""
        layout = self.layout
        x, jacobian, bias = np.zeros(layout.count), np.zeros((layout.count, 3)), np.zeros(layout.count)
        planar = list(layout.planar)
        x[planar] = self.planar.positions(q[0], q[1])
        jacobian[np.ix_(planar, [0, 1])] = self.planar.jacobian(q[1])
        bias[planar] = self.planar.bias_acceleration(q[1], qdot[1])
        x[layout.lateral], jacobian[layout.lateral, 2] = q[2], 1.0
        for pin, dofs in ((self.saloon.left, layout.left), (self.saloon.right, layout.right)):
            values, slopes, curvatures = self._pin_rows(pin, float(q[2]))
            x[list(dofs)] = values
            jacobian[list(dofs), 2] = slopes
            bias[list(dofs)] = np.asarray(curvatures) * qdot[2] ** 2
        return x, jacobian, bias


@dataclass(frozen=True, eq=False)
class DartSaloon:
    """The DART saloon-door port: skeleton, reduced map, muscles (via :class:`DartPort`), laws, dampers."""

    saloon: SaloonTmj
    port: DartPort
    map: SaloonMap
    jaw_dofs: np.ndarray

    @classmethod
    def from_ported(cls, ported: PortedModel) -> "DartSaloon":
        return cls.from_spec(port_spec(ported))

    @classmethod
    def from_skel(cls, path: Path) -> "DartSaloon":
        """The saloon-door port of a ``.skel`` file, with the skeleton DART's SkelParser reads."""
        spec = read_port_spec(path)
        saloon = saloon_door(spec.tmj)
        if saloon is None:
            raise ConversionError("not a saloon-door .skel (no <jawport><saloon> element)", path)
        skeleton = read_skel_skeleton(path)
        for name in (LATERAL, saloon.left.name, saloon.right.name, JOINT_NAME):
            if skeleton.getJoint(name) is None:
                raise ConversionError(f"the DART skeleton has no joint {name!r}", path)
        return cls.from_spec(spec, skeleton)

    @classmethod
    def from_spec(cls, spec: PortSpec, skeleton=None) -> "DartSaloon":
        saloon = saloon_door(spec.tmj)
        if saloon is None:
            raise ModelError("the DART saloon-door port needs a saloon-door TMJ; use DartPort for the two-DOF TMJ")
        skeleton = build_saloon_skeleton(spec, saloon) if skeleton is None else skeleton
        muscles = TabulatedMillard.of(millard_muscles([m.millard for m in spec.muscles])) if spec.muscles else None
        port = DartPort(spec, skeleton, skeleton.getBodyNode(JAW_BODY), muscles,
                        np.array([m.fixed_point_m for m in spec.muscles]).reshape(-1, 3),
                        np.array([m.jaw_point_m for m in spec.muscles]).reshape(-1, 3),
                        PlanarMap.of(saloon.two_dof.path), frames.point_to_si(saloon.two_dof.jaw_damping.point_mm))
        jaw = port.jaw
        jaw_dofs = np.array([jaw.getDependentGenCoordIndex(k) for k in range(jaw.getNumDependentGenCoords())])
        return cls(saloon, port, SaloonMap(saloon, DofLayout.of(skeleton), port.planar), jaw_dofs)

    @property
    def skeleton(self):
        """The dartpy skeleton (as :class:`DartPort` has it)."""
        return self.port.skeleton

    def set_state(self, q: np.ndarray, qdot: np.ndarray):
        x, jacobian, bias = self.map.evaluate(q, qdot)
        self.port.skeleton.setPositions(x)
        self.port.skeleton.setVelocities(jacobian @ qdot)
        return jacobian, bias

    def law_forces(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        opening = self.saloon.two_dof.opening_law.generalized_force(q[0], qdot[0])
        protrusion = self.saloon.two_dof.protrusion_law.generalized_force(q[1] * M_TO_MM, qdot[1] * M_TO_MM)
        lateral = self.saloon.lateral_law.generalized_force(q[2], qdot[2])
        return np.array([float(opening), float(protrusion), float(lateral)])

    def accelerations(self, q: np.ndarray, qdot: np.ndarray, activations: np.ndarray) -> np.ndarray:
        jacobian, bias = self.set_state(q, qdot)
        skeleton = self.port.skeleton
        mass = skeleton.getMassMatrix()
        jaw_xdot = (jacobian @ qdot)[self.jaw_dofs]
        applied = np.zeros(jacobian.shape[0])
        applied[self.jaw_dofs] = self.port.muscle_generalized_forces(activations, jaw_xdot) + \
            self.port.damping_generalized_forces(jaw_xdot)
        rhs = jacobian.T @ (applied - skeleton.getCoriolisAndGravityForces() - mass @ bias)
        return np.linalg.solve(jacobian.T @ mass @ jacobian, rhs + self.law_forces(q, qdot))


def _derivative(model: DartSaloon, state, excitation, constants) -> np.ndarray:
    q, qdot, activations = state[:3], state[3:6], state[6:]
    qddot = model.accelerations(q, qdot, activations)
    return np.concatenate([qdot, qddot, activation_derivative(excitation, activations, *constants)])


def _steps(duration_s: float, step_s: float, report_step_s: float) -> tuple[int, int]:
    if not 0 < step_s <= report_step_s <= duration_s:
        raise ModelError(f"need 0 < step ({step_s}) <= report step ({report_step_s}) <= duration ({duration_s})")
    substeps, reports = round(report_step_s / step_s), round(duration_s / report_step_s)
    if abs(substeps * step_s - report_step_s) > 1e-9 * report_step_s or \
            abs(reports * report_step_s - duration_s) > 1e-9 * duration_s:
        raise ModelError("the duration must be whole report steps and the report step whole steps")
    return substeps, reports


def simulate_dart_saloon(model: DartSaloon, excitations: Mapping[str, float], duration_s: float,
                         step_s: float = DEFAULT_STEP_S, report_step_s: float = DEFAULT_REPORT_STEP_S,
                         markers=DEFAULT_MARKERS, controls=None) -> DartRun:
    """Constant excitations from ICP at rest, activations at their minimum; RK4 at ``step_s``;
    ``controls`` (a :class:`~jawport.porting.formats.controls.Controls`, in place of ``excitations``):
    each step takes the excitations at its middle."""
    substeps, reports = _steps(duration_s, step_s, report_step_s)
    excitation_at = None if controls is None else controls.schedule(model.port.muscle_names)
    excitation = excitation_vector(model.port, excitations) if excitation_at is None else excitation_at(0.0)
    constants = activation_constants(model.port.spec)
    state = np.concatenate([np.zeros(6), constants[2]])
    samples = [_sample(model, state, markers)]
    budget = WallTimeBudget("DART saloon-door port")
    for report in range(reports):
        for substep in range(substeps):
            if excitation_at is not None:
                excitation = excitation_at(((report * substeps + substep) + 0.5) * step_s)
            state = rk4_step(_derivative, model, state, step_s, excitation, constants)
        if not np.all(np.isfinite(state)):
            raise SolverError(f"DART saloon-door integration diverged by t = {(len(samples)) * report_step_s:.4g} s "
                              f"(step {step_s:g} s): pass simulate --step S with a smaller S")
        samples.append(_sample(model, state, markers))
        report_progress((len(samples) - 1) * report_step_s, duration_s)
        budget.check((len(samples) - 1) * report_step_s)
    return _run(model, samples, markers, report_step_s, step_s)


def _sample(model: DartSaloon, state: np.ndarray, markers):
    model.set_state(state[:3], state[3:6])
    return model.port.marker_positions_m(markers), state


def _run(model: DartSaloon, samples, markers, report_step_s: float, step_s: float) -> DartRun:
    times = np.arange(len(samples)) * report_step_s
    states = np.array([s[1] for s in samples])
    tracks = {name: np.array([s[0][name] for s in samples]) for name in markers}
    coordinates = {name: states[:, k] for k, name in enumerate(COORDINATES)}
    pins = np.array([model.saloon.pin_angles(phi) for phi in states[:, 2]])
    coordinates.update({model.saloon.left.name: pins[:, 0], model.saloon.right.name: pins[:, 1]})
    return DartRun(times, tracks, coordinates, states[:, 6:], step_s, method="rk4")


def coupling_error_rad(model: DartSaloon, phi_values) -> float:
    """Largest |pin angle in the DART skeleton - exact coupling| over the given phantom angles."""
    worst = 0.0
    for phi in np.atleast_1d(phi_values):
        model.set_state(np.array([0.0, 0.0, phi]), np.zeros(3))
        positions = model.port.skeleton.getPositions()
        exact = model.saloon.pin_angles(float(phi))
        got = (positions[model.map.layout.left[0]], positions[model.map.layout.right[0]])
        worst = max(worst, *(abs(g - e) for g, e in zip(got, exact)))
    return worst


def kinematic_error_m(model: DartSaloon, samples) -> float:
    """Largest marker distance, DART skeleton vs the neutral spec, over (opening, protrusion mm, phi) samples."""
    names = TRACKED_MARKERS
    source = [model.port.spec.marker(n).position_m for n in names]
    source_mm = frames.point_from_si(np.array(source))
    worst = 0.0
    for opening, protrusion_mm, phi in samples:
        model.set_state(np.array([opening, protrusion_mm / M_TO_MM, phi]), np.zeros(3))
        got = np.array([model.port.marker_positions_m(names)[n] for n in names])
        expected = frames.point_to_si(model.saloon.move_points(source_mm, opening, protrusion_mm, phi))
        worst = max(worst, float(np.max(np.linalg.norm(got - expected, axis=1))))
    return worst
