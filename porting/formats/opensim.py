"""Write a :class:`~jawport.models.ported.PortedModel` as an OpenSim 4 model document.

The document is built with lxml (no OpenSim import) and loads with ``opensim.Model(path)``.
Everything is converted once, here, through :mod:`jawport.models.frames`: SI units, x
anterior, y up, z to the subject's right, gravity along -y.

Layout of the written model:

- the fixed bodies (cranium, maxilla, hyoid) are ``PhysicalOffsetFrame`` s of ground, named
  after the body, carrying the body's mesh; muscle points and markers on them refer to
  ``/ground/<body>``;
- the jaw is the only ``Body``; its frame coincides with ground at ICP, so every jaw point is
  written at its ICP position and the inertia is expressed in ground axes;
- the two-DOF TMJ is one ``CustomJoint`` between frames at the joint centre: rotation about
  the intercondylar axis for ``tmj_opening`` (rad), translation along x for
  ``tmj_protrusion`` (m) and along y by a ``SimmSpline`` sampled from the articular path
  (the cubic, then its end tangent);
- each coordinate's :class:`~jawport.joints.two_dof.CoordinateForceLaw` is an
  ``ExpressionBasedCoordinateForce`` named ``<coordinate>_law``;
- the jaw damping (:class:`~jawport.joints.two_dof.JawDamping`, ArtiSynth's frame damping) is
  a ``BushingForce`` named ``jaw_damping`` between frames on ground and on the jaw at the
  damped point, stiffness 0 (for ``jawdemo`` at the jaw frame origin, as for ``jawmodel``).
  Simbody's ``LinearBushing`` applies f = -D dqdot, where dqdot is the velocity of the jaw-side
  frame's origin (the damped point) in ground (translations) and the body-fixed X-Y-Z angle
  rates (rotations), as a force at that point and a moment. The jaw turns about
  ground z only, where the Z angle rate is the angular velocity and the moment is the Z
  component, so the bushing is F = -d_t v(point), T = -d_r omega exactly;
- the bite contact (:class:`~jawport.joints.two_dof.BiteContact`, ``jawdemo``): one
  ``ExpressionBasedBushingForce`` per bite point, ``bite_contact_<point>``, between a ground
  frame and a jaw frame both at the point's ICP position with their z axis along the bite
  plane's normal, so that the deflection ``delta_z`` is the point's signed distance from the
  plane; Fz = -k max(-delta_z, 0)^2 (OpenSim applies minus the expressions to the jaw frame),
  no moments, no damping;
- 24 ``Millard2012EquilibriumMuscle`` s with rigid tendon, straight origin-insertion paths,
  ForceSet groups from the muscle groups;
- a saloon-door TMJ (:class:`~jawport.joints.saloon.SaloonTmj`) writes its pins and couplers in
  front of the two-DOF joint, which then hangs from its last phantom body
  (:mod:`jawport.porting.formats.opensim_saloon`).

Meshes are written as OBJ files in SI and the OpenSim frame into ``Geometry/`` next to the
``.osim``. Output is deterministic: the same ported model gives the same bytes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from jawport.ground.errors import ModelError
from jawport.ground.staging import write_bytes_atomically
from jawport.joints.kinds import Tmj, visit
from jawport.joints.saloon import SaloonTmj
from jawport.joints.two_dof import JOINT_NAME, OPENING, PROTRUSION, BiteContact, JawDamping, TwoDofTmj
from jawport.models import frames
from jawport.models.ported import MillardParameters, PortedModel, PortedMuscle
from jawport.models.types import Body, JawModel, Mesh
from jawport.muscles.millard import curve_parameters_for
from jawport.porting.formats.opensim_saloon import refuse_coupler_functions, saloon_elements
from jawport.porting.formats.opensim_xml import (
    TmjElements,
    constant_function,
    coordinate_element,
    coordinate_force,
    coordinate_law_si,
    format_number,
    format_vector,
    linear_function,
    object_set,
    offset_frame,
    simm_spline,
    sub_element,
    transform_axis,
)
from jawport.version import __version__

OPENSIM_DOCUMENT_VERSION = "40600"
GEOMETRY_FOLDER = "Geometry"
DAMPING_NAME = "jaw_damping"
# The spline is sampled past both ends of the protrusion span so that soft-limit overshoot
# stays on the path; OpenSim's SimmSpline reproduces a cubic exactly between samples.
SPLINE_MARGIN_MM = 2.0
SPLINE_STEP_MM = 0.5
SPLINE_END_LEVELS = 10
# ArtiSynth +x (intercondylar axis, to the left) in OpenSim axes.
OPENING_AXIS_SI = tuple(float(v) for v in frames.vector_to_si((1.0, 0.0, 0.0)))


@dataclass(frozen=True)
class WrittenModel:
    """The files :func:`write_opensim_model` wrote."""

    osim: Path
    meshes: tuple[Path, ...]


def write_opensim_model(ported: PortedModel, folder: Path, name: str | None = None) -> WrittenModel:
    """Write ``<folder>/<name>.osim`` and its meshes in ``<folder>/Geometry/``."""
    return write_osim_and_meshes(ported, folder, name, opensim_document(ported))


def write_osim_and_meshes(ported: PortedModel, folder: Path, name: str | None, document: bytes) -> WrittenModel:
    """Write ``document`` as ``<folder>/<name>.osim`` and the bodies' meshes in ``<folder>/Geometry/``."""
    folder = Path(folder)
    osim = folder / f"{name or ported.source.name}.osim"
    write_bytes_atomically(osim, document)
    meshes = []
    for body in ported.source.bodies:
        if body.mesh is not None:
            path = folder / GEOMETRY_FOLDER / mesh_file_name(body)
            write_bytes_atomically(path, mesh_obj_bytes(body.mesh))
            meshes.append(path)
    return WrittenModel(osim, tuple(meshes))


def opensim_document(ported: PortedModel) -> bytes:
    """The ``.osim`` document of a ported jaw model (with its TMJ), as UTF-8 bytes."""
    check_that_model_is_osimable(ported)
    tmj = ported.tmj.two_dof
    around = tmj_elements(ported.tmj)
    source = ported.source
    jaw = source.dynamic_body.name
    root = etree.Element("OpenSimDocument", Version=OPENSIM_DOCUMENT_VERSION)
    model = sub_element(root, "Model", name=source.name)
    sub_element(model, "credits", f"Hannam et al. 2008 ArtiSynth jaw model, ported by jawport {__version__}")
    sub_element(model, "publications", "Hannam AG, Stavness I, Lloyd JE, Fels S. A dynamic model of jaw and "
         "hyoid biomechanics during chewing. IEEE Trans Biomed Eng 55(4), 2008")
    sub_element(model, "length_units", "meters")
    sub_element(model, "force_units", "N")
    sub_element(model, "gravity", format_vector(frames.vector_to_si(source.gravity_mm_s2) * frames.MM_TO_M))
    model.append(_ground(source))
    object_set(model, "BodySet", "bodyset")[0].extend([_jaw_body(source.dynamic_body), *around.bodies])
    object_set(model, "JointSet", "jointset")[0].extend([*around.joints, _tmj_joint(tmj, jaw, around.joint_parent)])
    forces = _force_set(ported, tmj)
    forces[0].extend(around.forces)
    model.append(forces)
    model.append(_marker_set(source))
    if around.constraints:
        object_set(model, "ConstraintSet", "constraintset")[0].extend(around.constraints)
    document = etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
    refuse_coupler_functions(document)
    return document


class _AroundTheJoint:
    def two_dof(self, tmj: TwoDofTmj) -> TmjElements:
        return TmjElements()

    def saloon(self, tmj: SaloonTmj) -> TmjElements:
        return saloon_elements(tmj)


def tmj_elements(tmj: Tmj) -> TmjElements:
    """What the ported model's TMJ writes around its two-DOF joint (nothing for the two-DOF TMJ)."""
    return visit(tmj, _AroundTheJoint())


def check_that_model_is_osimable(ported: PortedModel) -> None:
    """Refuse, before writing, what this writer cannot express."""
    jaw = ported.source.dynamic_body
    names = {b.name for b in ported.source.bodies}
    for item in ported.muscles:
        muscle = item.muscle
        for body in (muscle.origin_body, muscle.insertion_body):
            if body not in names:
                raise ModelError(f"muscle {muscle.name!r} names unknown body {body!r}")
        if jaw.name not in (muscle.origin_body, muscle.insertion_body):
            raise ModelError(f"muscle {muscle.name!r} does not attach to the jaw")
    if len({m.name for m in ported.muscles}) != len(ported.muscles):
        raise ModelError("muscle names are not unique")


def mesh_files_of(model: JawModel) -> dict[str, str]:
    """Body name -> the mesh file name in ``Geometry/`` of every body with a mesh."""
    return {body.name: mesh_file_name(body) for body in model.bodies if body.mesh is not None}


def mesh_file_name(body: Body) -> str:
    return body.mesh.source.name if body.mesh is not None else f"{body.name}.obj"


def mesh_obj_bytes(mesh: Mesh) -> bytes:
    """An OBJ file of ``mesh`` in metres and OpenSim axes (the rotation keeps face winding)."""
    vertices = frames.point_to_si(np.asarray(mesh.vertices_mm, dtype=float))
    lines = [f"# {mesh.source.name} in metres, OpenSim frame (x anterior, y up, z right)"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.faces]
    return ("\n".join(lines) + "\n").encode()


def body_frame_path(model: JawModel, body_name: str) -> str:
    """The OpenSim path of the frame a body's points are written in (a dynamic body's own frame)."""
    if model.body(body_name).dynamic:
        return f"/bodyset/{body_name}"
    return f"/ground/{body_name}"


def protrusion_span_mm(tmj: TwoDofTmj) -> tuple[float, float]:
    """The protrusion range joined with the protrusion law's soft limits (mm)."""
    law = tmj.protrusion_law
    return min(tmj.protrusion_range_mm[0], law.lower), max(tmj.protrusion_range_mm[1], law.upper)


def spline_samples_mm(tmj: TwoDofTmj) -> tuple[np.ndarray, np.ndarray]:
    """Forward travel and drop (mm) of the SimmSpline that stands for the articular path.

    The samples cover the protrusion range and the law's soft limits, so the tangent extension
    beyond the cubic is in the spline too. At the cubic's end the path's curvature steps to 0,
    which a (C2) SimmSpline cannot follow: knots graded towards that point (spacing halved
    :data:`SPLINE_END_LEVELS` times) confine the mismatch there (measured: joint centre within
    3e-14 m of the path, slope within 3e-6, at 10 mm within 1e-12).
    """
    low, high = protrusion_span_mm(tmj)
    count = int(round((high - low + 2 * SPLINE_MARGIN_MM) / SPLINE_STEP_MM)) + 1
    travel = np.linspace(low - SPLINE_MARGIN_MM, high + SPLINE_MARGIN_MM, count)
    end = tmj.path.length_mm
    if travel[0] < end < travel[-1]:
        offsets = SPLINE_STEP_MM * 0.5 ** np.arange(1, SPLINE_END_LEVELS + 1)
        travel = np.unique(np.round(np.concatenate([travel, [end], end - offsets, end + offsets]), 12))
    return travel, np.asarray(tmj.path.height_mm(travel), dtype=float)


def _mesh_geometry(body: Body) -> etree._Element:
    geometry = etree.Element("attached_geometry")
    mesh = sub_element(geometry, "Mesh", name=f"{body.name}_mesh")
    sub_element(mesh, "socket_frame", "..")
    sub_element(mesh, "mesh_file", mesh_file_name(body))
    return geometry


def _ground(model: JawModel) -> etree._Element:
    ground = etree.Element("Ground", name="ground")
    components = sub_element(ground, "components")
    for body in model.bodies:
        if body.dynamic:
            continue
        frame = sub_element(components, "PhysicalOffsetFrame", name=body.name)
        if body.mesh is not None:
            frame.append(_mesh_geometry(body))
        sub_element(frame, "socket_parent", "..")
        sub_element(frame, "translation", "0 0 0")
        sub_element(frame, "orientation", "0 0 0")
    return ground


def _jaw_body(body: Body) -> etree._Element:
    element = etree.Element("Body", name=body.name)
    if body.mesh is not None:
        element.append(_mesh_geometry(body))
    sub_element(element, "mass", format_number(body.mass_kg))
    sub_element(element, "mass_center", format_vector(frames.point_to_si(body.com_mm)))
    inertia = frames.inertia_to_si(body.inertia_kg_mm2)
    moments = (inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2])
    sub_element(element, "inertia", format_vector(moments))
    return element


def _tmj_joint(tmj: TwoDofTmj, jaw_name: str, parent: str) -> etree._Element:
    centre = frames.point_to_si(tmj.centre_mm)
    joint = etree.Element("CustomJoint", name=JOINT_NAME)
    sub_element(joint, "socket_parent_frame", "ground_offset")
    sub_element(joint, "socket_child_frame", f"{jaw_name}_offset")
    coordinates = sub_element(joint, "coordinates")
    coordinates.append(coordinate_element(OPENING, tmj.opening_range_rad))
    coordinates.append(coordinate_element(PROTRUSION, np.asarray(tmj.protrusion_range_mm) * frames.MM_TO_M))
    joint_frames = sub_element(joint, "frames")
    joint_frames.append(offset_frame("ground_offset", parent, centre))
    joint_frames.append(offset_frame(f"{jaw_name}_offset", f"/bodyset/{jaw_name}", centre))
    joint.append(_spatial_transform(tmj))
    return joint


def _spatial_transform(tmj: TwoDofTmj) -> etree._Element:
    """Rotation axes: the opening axis, then two axes completing an orthogonal set (held at 0)."""
    opening = np.asarray(OPENING_AXIS_SI)
    spare_one = np.array([1.0, 0.0, 0.0])
    spare_two = np.cross(opening, spare_one)
    transform = etree.Element("SpatialTransform")
    transform.append(transform_axis("rotation1", OPENING, opening, linear_function()))
    transform.append(transform_axis("rotation2", None, spare_one, constant_function()))
    transform.append(transform_axis("rotation3", None, spare_two, constant_function()))
    transform.append(transform_axis("translation1", PROTRUSION, (1.0, 0.0, 0.0), linear_function()))
    transform.append(transform_axis("translation2", PROTRUSION, (0.0, 1.0, 0.0), _path_spline(tmj)))
    transform.append(transform_axis("translation3", None, (0.0, 0.0, 1.0), constant_function()))
    return transform


def _path_spline(tmj: TwoDofTmj) -> etree._Element:
    """Height of the joint centre (m) as a function of forward travel (m)."""
    travel_mm, drop_mm = spline_samples_mm(tmj)
    return simm_spline(travel_mm * frames.MM_TO_M, drop_mm * frames.MM_TO_M)


def _force_set(ported: PortedModel, tmj: TwoDofTmj) -> etree._Element:
    forces = object_set(etree.Element("root"), "ForceSet", "forceset")
    objects, groups = forces[0], forces[1]
    for item in ported.muscles:
        objects.append(_millard_muscle(ported.source, item) if item.degroote is None
                       else _degroote_muscle(ported.source, item))
    moco_ready = any(item.degroote is not None for item in ported.muscles)
    objects.extend(tmj_forces(tmj, ported.source.dynamic_body.name, moco_ready))
    written = {m.name for m in ported.muscles}
    for group in ported.source.groups:
        members = [name for name in group.muscles if name in written]
        if members:
            element = sub_element(groups, "ObjectGroup", name=group.name)
            sub_element(element, "members", " ".join(members))
    return forces


def tmj_forces(tmj: TwoDofTmj, jaw_name: str, moco_ready: bool = False) -> list[etree._Element]:
    """The two-DOF joint's coordinate laws, the jaw damping and the bite contact (if the joint has one)."""
    forces = [coordinate_force(OPENING, coordinate_law_si(tmj.opening_law, 1.0)),
              coordinate_force(PROTRUSION, coordinate_law_si(tmj.protrusion_law, frames.MM_TO_M)),
              _jaw_damping(tmj.jaw_damping, jaw_name, moco_ready)]
    return forces if tmj.bite_contact is None else [*forces, *_bite_contact(tmj.bite_contact, jaw_name)]


def _jaw_damping(damping: JawDamping, jaw_name: str, moco_ready: bool = False) -> etree._Element:
    """Zero-stiffness ``BushingForce`` from ground to the jaw at the damped point (module docstring);
    ``moco_ready``: the same damping as an ``ExpressionBasedBushingForce`` with zero expressions
    (Moco cannot solve a model with a ``BushingForce``, whose Simbody LinearBushing keeps a
    dissipated-energy state that Moco leaves NaN; both give the same motion to the last bit)."""
    point = frames.point_to_si(damping.point_mm)
    force = etree.Element("ExpressionBasedBushingForce" if moco_ready else "BushingForce", name=DAMPING_NAME)
    sub_element(force, "socket_frame1", "ground_point")
    sub_element(force, "socket_frame2", f"{jaw_name}_point")
    bushing_frames = sub_element(force, "frames")
    bushing_frames.append(offset_frame("ground_point", "/ground", point))
    bushing_frames.append(offset_frame(f"{jaw_name}_point", f"/bodyset/{jaw_name}", point))
    if moco_ready:
        for tag in ("Mx", "My", "Mz", "Fx", "Fy", "Fz"):
            sub_element(force, f"{tag}_expression", "0")
    else:
        sub_element(force, "rotational_stiffness", "0 0 0")
        sub_element(force, "translational_stiffness", "0 0 0")
    sub_element(force, "rotational_damping", format_vector([damping.rotational_n_m_s_per_rad] * 3))
    sub_element(force, "translational_damping", format_vector([damping.translational_n_s_per_m] * 3))
    return force


def _frame_with_z_along(normal_si: np.ndarray) -> np.ndarray:
    """Body-fixed X-Y-Z angles of a rotation whose z axis is ``normal_si`` (a unit vector)."""
    z = normal_si / np.linalg.norm(normal_si)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return frames.body_fixed_xyz(np.column_stack([x, np.cross(z, x), z]))


def _bite_contact(contact: BiteContact, jaw_name: str) -> list[etree._Element]:
    """One ``ExpressionBasedBushingForce`` per bite point (module docstring); k in N/m^2."""
    orientation = _frame_with_z_along(frames.vector_to_si(contact.normal))
    stiffness = contact.stiffness_n_per_mm2 / frames.MM_TO_M**2
    forces = []
    for name, point_mm in zip(contact.names, contact.points_mm):
        point = frames.point_to_si(point_mm)
        force = etree.Element("ExpressionBasedBushingForce", name=f"bite_contact_{name}")
        sub_element(force, "socket_frame1", f"ground_{name}")
        sub_element(force, "socket_frame2", f"{jaw_name}_{name}")
        bushing_frames = sub_element(force, "frames")
        bushing_frames.append(offset_frame(f"ground_{name}", "/ground", point, orientation))
        bushing_frames.append(offset_frame(f"{jaw_name}_{name}", f"/bodyset/{jaw_name}", point, orientation))
        for axis in ("Mx", "My", "Mz", "Fx", "Fy"):
            sub_element(force, f"{axis}_expression", "0")
        sub_element(force, "Fz_expression", f"-{format_number(stiffness)}*max(-delta_z,0)^2")
        sub_element(force, "rotational_damping", "0 0 0")
        sub_element(force, "translational_damping", "0 0 0")
        forces.append(force)
    return forces


def _path_point(name: str, frame: str, point_mm) -> etree._Element:
    point = etree.Element("PathPoint", name=name)
    sub_element(point, "socket_parent_frame", frame)
    sub_element(point, "location", format_vector(frames.point_to_si(point_mm)))
    return point


def _straight_path(element: etree._Element, model: JawModel, muscle) -> None:
    path = sub_element(element, "GeometryPath", name="path")
    points = sub_element(sub_element(path, "PathPointSet"), "objects")
    points.append(_path_point(f"{muscle.name}_origin", body_frame_path(model, muscle.origin_body), muscle.origin_mm))
    points.append(_path_point(f"{muscle.name}_insertion", body_frame_path(model, muscle.insertion_body),
                              muscle.insertion_mm))


def _degroote_muscle(model: JawModel, item: PortedMuscle) -> etree._Element:
    """A rigid-tendon DeGrooteFregly2016Muscle (Moco's muscle) with the port's parameters."""
    muscle, degroote = item.muscle, item.degroote
    assert degroote is not None  # called for the muscles the port set to DeGroote
    element = etree.Element("DeGrooteFregly2016Muscle", name=muscle.name)
    sub_element(element, "min_control", "0")
    sub_element(element, "max_control", "1")
    _straight_path(element, model, muscle)
    values = (
        ("max_isometric_force", degroote.max_isometric_force_n),
        ("optimal_fiber_length", degroote.optimal_fiber_length_mm * frames.MM_TO_M),
        ("tendon_slack_length", degroote.tendon_slack_length_mm * frames.MM_TO_M),
        ("pennation_angle_at_optimal", math.radians(degroote.pennation_deg)),
        ("max_contraction_velocity", degroote.max_contraction_velocity),
    )
    for tag, value in values:
        sub_element(element, tag, format_number(value))
    sub_element(element, "ignore_tendon_compliance", "true")
    sub_element(element, "ignore_activation_dynamics", "false")
    sub_element(element, "activation_time_constant", format_number(degroote.activation_time_constant_s))
    sub_element(element, "deactivation_time_constant", format_number(degroote.deactivation_time_constant_s))
    sub_element(element, "default_activation", "0.01")
    sub_element(element, "active_force_width_scale", format_number(degroote.active_force_width_scale))
    sub_element(element, "passive_fiber_strain_at_one_norm_force",
                format_number(degroote.passive_fiber_strain_at_one_norm_force))
    sub_element(element, "fiber_damping", format_number(degroote.fiber_damping))
    return element


def _millard_muscle(model: JawModel, item: PortedMuscle) -> etree._Element:
    muscle, millard = item.muscle, item.millard
    element = etree.Element("Millard2012EquilibriumMuscle", name=muscle.name)
    sub_element(element, "min_control", format_number(millard.minimum_activation))
    sub_element(element, "max_control", "1")
    _straight_path(element, model, muscle)
    values = (
        ("max_isometric_force", millard.max_isometric_force_n),
        ("optimal_fiber_length", millard.optimal_fiber_length_mm * frames.MM_TO_M),
        ("tendon_slack_length", millard.tendon_slack_length_mm * frames.MM_TO_M),
        ("pennation_angle_at_optimal", math.radians(millard.pennation_deg)),
        ("max_contraction_velocity", millard.max_contraction_velocity),
    )
    for tag, value in values:
        sub_element(element, tag, format_number(value))
    sub_element(element, "ignore_tendon_compliance", "true")
    sub_element(element, "ignore_activation_dynamics", "false")
    sub_element(element, "default_activation", format_number(millard.minimum_activation))
    sub_element(element, "activation_time_constant", format_number(millard.activation_time_constant_s))
    sub_element(element, "deactivation_time_constant", format_number(millard.deactivation_time_constant_s))
    sub_element(element, "minimum_activation", format_number(millard.minimum_activation))
    sub_element(element, "fiber_damping", format_number(millard.fiber_damping))
    _active_force_length_curve(element, muscle.name, millard)
    curve = sub_element(element, "FiberForceLengthCurve", name=f"{muscle.name}_FiberForceLengthCurve")
    sub_element(curve, "strain_at_zero_force", format_number(millard.passive_strain_at_zero_force))
    sub_element(curve, "strain_at_one_norm_force", format_number(millard.passive_strain_at_one_norm_force))
    if millard.passive_curviness is not None:
        assert millard.passive_stiffness_at_low_force is not None
        assert millard.passive_stiffness_at_one_norm_force is not None
        sub_element(curve, "stiffness_at_low_force", format_number(millard.passive_stiffness_at_low_force))
        sub_element(curve, "stiffness_at_one_norm_force", format_number(millard.passive_stiffness_at_one_norm_force))
        sub_element(curve, "curviness", format_number(millard.passive_curviness))
    return element


def _active_force_length_curve(element: etree._Element, name: str, millard: MillardParameters) -> None:
    """The muscle's active curve (OpenSim's default unless fitted) as a rigid tendon uses it (minimum
    value 0), written out so that OpenSim does not change, and announce, it at every load."""
    active = curve_parameters_for(millard).as_rigid_tendon().active
    curve = sub_element(element, "ActiveForceLengthCurve", name=f"{name}_ActiveForceLengthCurve")
    for tag in ("min_norm_active_fiber_length", "transition_norm_fiber_length", "max_norm_active_fiber_length",
                "shallow_ascending_slope", "minimum_value"):
        sub_element(curve, tag, format_number(getattr(active, tag)))


def _marker_set(model: JawModel) -> etree._Element:
    markers = object_set(etree.Element("root"), "MarkerSet", "markerset")
    for marker in model.markers:
        element = sub_element(markers[0], "Marker", name=marker.name)
        sub_element(element, "socket_parent_frame", body_frame_path(model, marker.body))
        sub_element(element, "location", format_vector(frames.point_to_si(marker.position_mm)))
    return markers
