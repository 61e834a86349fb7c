"""The whole jaw-and-hyoid model (``jawlarynxdemo``) as an OpenSim 4 model document.

What :mod:`~jawport.porting.formats.opensim` writes for the jaw (its meshes, the two-DOF TMJ and its
laws, the jaw damping, the bite planes as the bite contact, Millard muscles, markers), plus:

- the hyoid and the thyroid as ``Body`` s on ``FreeJoint`` s to ground, the cricoid on a
  ``PinJoint`` to the thyroid at the cricothyroid articulation (the pin's z axis is OpenSim's z,
  ArtiSynth's x: the hinge axis);
- every muscle between any two bodies (40), ported by the thesis workflow: the 24 jaw muscles from
  the passive opening of the jaw-only configuration (``jawmodel``: the same muscles on the same
  jaw, the hyoid fixed), the others from their rest lengths (no configuration opens the hyoid and
  the larynx passively);
- the frame damping of the laryngeal bodies as zero-stiffness ``BushingForce`` s at their frame
  origins, as the jaw's;
- every membrane strand and spring as a ``PointToPointSpring`` (linear, at its rest length; the
  0.001 N*s/m spring damping is dropped);
- each active food bolus as an ``ExpressionBasedPointToPointForce`` (:func:`_bolus`): the bolus
  law while the bite point closes toward its bite plane, between the crush distance and the
  diameter; without the crush state (OpenSim has no stateful force element without a plugin) it
  acts on every closing within the diameter, where ArtiSynth's crushed bolus waits for the jaw to
  open past the diameter again.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from lxml import etree

from jawport.joints.artisynth_tmj import PlanarSurface
from jawport.joints.two_dof import JawDamping
from jawport.models import frames
from jawport.models.ported import PortedModel
from jawport.models.types import JawModel
from jawport.porting.formats.opensim import (
    OPENSIM_DOCUMENT_VERSION,
    WrittenModel,
    _ground,
    _jaw_body,
    _jaw_damping,
    _marker_set,
    _millard_muscle,
    _tmj_joint,
    body_frame_path,
    tmj_elements,
    tmj_forces,
    write_osim_and_meshes,
)
from jawport.porting.formats.opensim_xml import (
    format_number,
    format_vector,
    object_set,
    offset_frame,
    sub_element,
)
from jawport.version import __version__

FREE_BODIES = ("hyoid", "thyroid")


def write_whole_opensim_model(ported: PortedModel, folder: Path, name: str | None = None) -> WrittenModel:
    """Write ``<folder>/<name>.osim`` of the whole model and its meshes in ``<folder>/Geometry/``."""
    return write_osim_and_meshes(ported, folder, name, whole_model_document(ported))


def whole_model_document(ported: PortedModel) -> bytes:
    """The ``.osim`` document of the whole model, as UTF-8 bytes."""
    source, tmj = ported.source, ported.tmj.two_dof
    around = tmj_elements(ported.tmj)
    root = etree.Element("OpenSimDocument", Version=OPENSIM_DOCUMENT_VERSION)
    model = sub_element(root, "Model", name=source.name)
    sub_element(model, "credits", f"Hannam et al. 2008 ArtiSynth jaw-and-hyoid model, ported by jawport {__version__}")
    sub_element(model, "length_units", "meters")
    sub_element(model, "force_units", "N")
    sub_element(model, "gravity", format_vector(frames.vector_to_si(source.gravity_mm_s2) * frames.MM_TO_M))
    model.append(_ground(source))
    bodies = object_set(model, "BodySet", "bodyset")[0]
    for body in source.dynamic_bodies:
        bodies.append(_jaw_body(body))
    bodies.extend(around.bodies)
    joints = object_set(model, "JointSet", "jointset")[0]
    joints.extend([*around.joints, _tmj_joint(tmj, "jaw", around.joint_parent)])
    joints.extend(_free_joint(name) for name in FREE_BODIES)
    joints.extend(_pin_joint(joint) for joint in source.joints)
    forces = object_set(model, "ForceSet", "forceset")[0]
    forces.extend(_millard_muscle(source, item) for item in ported.muscles)
    forces.extend(tmj_forces(tmj, "jaw"))
    forces.extend(_body_damping(source, body.name) for body in source.dynamic_bodies if body.name != "jaw")
    forces.extend(_spring(source, spring) for spring in source.springs)
    forces.extend(_bolus(source, bolus) for bolus in source.boluses if bolus.active)
    forces.extend(around.forces)
    model.append(_marker_set(source))
    if around.constraints:
        object_set(model, "ConstraintSet", "constraintset")[0].extend(around.constraints)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def _free_joint(body: str) -> etree._Element:
    joint = etree.Element("FreeJoint", name=f"{body}_free")
    sub_element(joint, "socket_parent_frame", "ground_offset")
    sub_element(joint, "socket_child_frame", f"{body}_offset")
    joint_frames = sub_element(joint, "frames")
    joint_frames.append(offset_frame("ground_offset", "/ground", (0.0, 0.0, 0.0)))
    joint_frames.append(offset_frame(f"{body}_offset", f"/bodyset/{body}", (0.0, 0.0, 0.0)))
    return joint


def _pin_joint(hinge) -> etree._Element:
    """The hinge's child (body_a, the cricoid) pinned to its parent (body_b, the thyroid); the axis
    is ArtiSynth's x, OpenSim's z."""
    point = frames.point_to_si(hinge.point_mm)
    joint = etree.Element("PinJoint", name=hinge.name)
    sub_element(joint, "socket_parent_frame", f"{hinge.body_b}_offset")
    sub_element(joint, "socket_child_frame", f"{hinge.body_a}_offset")
    joint_frames = sub_element(joint, "frames")
    joint_frames.append(offset_frame(f"{hinge.body_b}_offset", f"/bodyset/{hinge.body_b}", point))
    joint_frames.append(offset_frame(f"{hinge.body_a}_offset", f"/bodyset/{hinge.body_a}", point))
    return joint


def _body_damping(model: JawModel, body: str) -> etree._Element:
    larynx = model.artisynth.larynx
    assert larynx is not None  # a whole model has its larynx settings
    damping = JawDamping((0.0, 0.0, 0.0), larynx.damping_translational_n_s_per_m,
                         larynx.damping_rotational_n_m_s_per_rad)
    element = _jaw_damping(damping, body)
    element.set("name", f"{body}_damping")
    return element


def _spring(model: JawModel, spring) -> etree._Element:
    element = etree.Element("PointToPointSpring", name=spring.name)
    sub_element(element, "socket_body1", body_frame_path(model, spring.body_a))
    sub_element(element, "socket_body2", body_frame_path(model, spring.body_b))
    sub_element(element, "point1", format_vector(frames.point_to_si(spring.point_a_mm)))
    sub_element(element, "point2", format_vector(frames.point_to_si(spring.point_b_mm)))
    sub_element(element, "stiffness", format_number(spring.stiffness_n_per_m))
    sub_element(element, "rest_length", format_number(spring.rest_length_mm * frames.MM_TO_M))
    return element


# The bolus's ground point lies this far along the bite plane's normal from the bite point, so that
# the point-to-point distance d is BOLUS_LEVER_M minus the plane distance to within s^2 / (2 L) (0.05 mm
# for a 10 mm sideways shift s).
BOLUS_LEVER_M = 1.0
# The bolus acts while the point closes; it is ramped in over the first 1 mm/s of closing speed so
# that OpenSim's error-controlled integrator is not stopped by a switch at rest.
BOLUS_GATE_SPEED_M_S = 1e-3
# The name of a bolus's force element is this prefix and the bolus's name.
BOLUS_FORCE_PREFIX = "bolus_"


def bolus_points_m(model: JawModel, bolus) -> tuple[np.ndarray, np.ndarray]:
    """The bolus force's two points (m, at ICP): the jaw's bite point and the ground point
    :data:`BOLUS_LEVER_M` along its bite plane's normal."""
    from jawport.porting.ported.tmj import artisynth_tmj_of

    plane = next(s for s in artisynth_tmj_of(model).surfaces if s.name == bolus.plane)
    assert isinstance(plane, PlanarSurface)  # a bolus acts along a bite plane
    normal = frames.vector_to_si(np.asarray(plane.normal))
    point = frames.point_to_si(model.marker(bolus.contact_marker).position_mm)
    return point, point + BOLUS_LEVER_M * normal


def bolus_tension_n(bolus, distance_m, distance_rate_m_s):
    """The bolus law the ``.osim``'s expression writes (:func:`_bolus`), at the points' distances d and
    their rates (arrays): F = k (D - delta) + c ddot for crush <= delta <= D while the point closes,
    delta = L - d."""
    stiffness, damping, diameter, crush = _bolus_constants(bolus)
    delta = BOLUS_LEVER_M - np.asarray(distance_m, dtype=float)
    rate = np.asarray(distance_rate_m_s, dtype=float)
    gate = np.clip(rate / BOLUS_GATE_SPEED_M_S, 0.0, 1.0)
    acting = (delta >= crush) & (diameter >= delta)
    return np.where(acting, gate * (stiffness * (diameter - delta) + damping * rate), 0.0)


def _bolus_constants(bolus) -> tuple[float, float, float, float]:
    """Stiffness (N/m), damping (N*s/m), diameter and crush distance (m) of a bolus."""
    return (bolus.stiffness_n_per_mm / frames.MM_TO_M, bolus.damping_n_s_per_mm / frames.MM_TO_M,
            bolus.diameter_mm * frames.MM_TO_M, bolus.crush_distance_mm * frames.MM_TO_M)


def _bolus(model: JawModel, bolus) -> etree._Element:
    """The bolus law as an ``ExpressionBasedPointToPointForce`` between the jaw's bite point and a ground
    point 1 m along the bite plane's normal (a positive expression pulls the points together, so it
    pushes the jaw along the normal); it acts only while the point closes toward the plane (ddot > 0,
    ramped in over 1 mm/s) between the crush distance and the diameter: F = k (D - delta) + c (closing
    speed), delta = L - d."""
    point, ground = bolus_points_m(model, bolus)
    stiffness, damping, diameter, crush = _bolus_constants(bolus)
    delta = f"({format_number(BOLUS_LEVER_M)}-d)"
    element = etree.Element("ExpressionBasedPointToPointForce", name=f"{BOLUS_FORCE_PREFIX}{bolus.name}")
    sub_element(element, "body1", "ground")
    sub_element(element, "point1", format_vector(ground))
    sub_element(element, "body2", "jaw")
    sub_element(element, "point2", format_vector(point))
    gate = f"max(0,min(1,ddot/{format_number(BOLUS_GATE_SPEED_M_S)}))"
    sub_element(element, "expression",
                f"{gate}*step({delta}-{format_number(crush)})*step({format_number(diameter)}-{delta})"
                f"*({format_number(stiffness)}*({format_number(diameter)}-{delta})+{format_number(damping)}*ddot)")
    return element
