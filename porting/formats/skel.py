"""The DART skeleton of the ported jaw, and its ``.skel`` file.

:class:`DartPortSpec` describes the skeleton once, in SI units and the SI frame of
:mod:`jawport.models.frames` (x anterior, y up, z right): the fixed bodies (cranium, maxilla,
hyoid) welded to the world, the jaw on a planar joint (plane x-y, rotation about z) whose
three degrees of freedom the two TMJ coordinates drive (see :mod:`jawport.porting.engines.dart_port`).
Every body frame coincides with the world frame at ICP, so attachment points and markers are
written in body coordinates equal to their ICP world positions.

:func:`skel_document` turns the description into DART's SKEL XML (``<skel><world>`` with
physics, one ``<skeleton>``, ``<body>`` with ``<inertia>`` and ``<marker>``, ``<joint>``);
:func:`write_skel` writes it. What SKEL cannot express (muscles, the TMJ coordinate mapping,
its force laws and the jaw damping) goes into a ``<jawport>`` element beside ``<world>``, which DART's
``SkelParser`` does not read and :func:`read_dart_port_spec` does.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from jawport.errors import ConversionError
from jawport.joints.two_dof import CoordinateForceLaw, CubicPath, JawDamping, TwoDofTmj, two_dof_tmj_for
from jawport.models.ported import MillardParameters, PortedModel
from jawport.models.frames import MM_TO_M, inertia_to_si, point_to_si, vector_to_si
from jawport.staging import write_bytes_atomically

JAW_BODY = "jaw"
TMJ_JOINT = "tmj"
PLANAR_DOF_NAMES = ("tmj_x", "tmj_y", "tmj_rz")
SKEL_FORMAT_VERSION = "1"
# DART refuses zero masses; welded to the world, these bodies carry no degree of freedom, so
# their mass never enters the dynamics.
WELDED_BODY_MASS_KG = 1.0
WELDED_BODY_INERTIA_KG_M2 = 1e-3

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]


@dataclass(frozen=True)
class SkelBody:
    """A body and the joint to its parent (``"world"`` or a body name).

    ``com_m`` and ``inertia_kg_m2`` (about the centre of mass, SI axes) are in the body
    frame; ``joint_origin_m`` places the joint frame in the child body frame.
    """

    name: str
    mass_kg: float
    com_m: Vec3
    inertia_kg_m2: Mat3
    parent: str
    joint_name: str
    joint_type: Literal["weld", "planar"]
    joint_origin_m: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class SkelMarker:
    name: str
    body: str
    position_m: Vec3


@dataclass(frozen=True)
class SkelMuscle:
    """A straight-line Millard muscle between a fixed body and the jaw (points in m)."""

    name: str
    fixed_body: str
    fixed_point_m: Vec3
    jaw_point_m: Vec3
    millard: MillardParameters


@dataclass(frozen=True)
class DartPortSpec:
    """Everything the DART port needs: skeleton, markers, muscles, TMJ, gravity."""

    name: str
    bodies: tuple[SkelBody, ...]
    markers: tuple[SkelMarker, ...]
    muscles: tuple[SkelMuscle, ...]
    tmj: TwoDofTmj
    gravity_m_s2: Vec3

    @property
    def tmj_centre_m(self) -> np.ndarray:
        return point_to_si(self.tmj.centre_mm)

    def marker(self, name: str) -> SkelMarker:
        for marker in self.markers:
            if marker.name == name:
                return marker
        raise KeyError(f"no marker named {name!r}")


def _tuple3(values) -> Vec3:
    return tuple(float(v) for v in values)


def _mat3(matrix) -> Mat3:
    return tuple(_tuple3(row) for row in np.asarray(matrix, dtype=float))


def _skel_body(body, tmj: TwoDofTmj) -> SkelBody:
    if body.dynamic:
        return SkelBody(body.name, body.mass_kg, _tuple3(point_to_si(body.com_mm)),
                        _mat3(inertia_to_si(body.inertia_kg_mm2)), "cranium", TMJ_JOINT,
                        "planar", _tuple3(point_to_si(tmj.centre_mm)))
    return SkelBody(body.name, WELDED_BODY_MASS_KG, (0.0, 0.0, 0.0),
                    _mat3(np.eye(3) * WELDED_BODY_INERTIA_KG_M2), "world", f"{body.name}_weld", "weld")


def _skel_muscle(ported_muscle) -> SkelMuscle:
    muscle = ported_muscle.muscle
    if muscle.insertion_body == JAW_BODY:
        fixed_body, fixed, jaw = muscle.origin_body, muscle.origin_mm, muscle.insertion_mm
    elif muscle.origin_body == JAW_BODY:
        fixed_body, fixed, jaw = muscle.insertion_body, muscle.insertion_mm, muscle.origin_mm
    else:
        raise ConversionError(f"muscle {muscle.name!r} does not attach to the jaw")
    return SkelMuscle(muscle.name, fixed_body, _tuple3(point_to_si(fixed)),
                      _tuple3(point_to_si(jaw)), ported_muscle.millard)


def dart_port_spec(ported: PortedModel) -> DartPortSpec:
    """The DART description of a ported model (two-DOF TMJ), converted to SI once here."""
    if ported.tmj != "two-dof":
        raise ConversionError(f"the DART port realises the two-DOF TMJ only, not {ported.tmj!r}")
    model = ported.source
    if model.dynamic_body.name != JAW_BODY:
        raise ConversionError(f"the dynamic body must be named {JAW_BODY!r}")
    tmj = two_dof_tmj_for(model)
    fixed_first = sorted(model.bodies, key=lambda b: b.dynamic)
    bodies = tuple(_skel_body(b, tmj) for b in fixed_first)
    markers = tuple(SkelMarker(m.name, m.body, _tuple3(point_to_si(m.position_mm)))
                    for b in bodies for m in model.markers if m.body == b.name)
    muscles = tuple(_skel_muscle(m) for m in ported.muscles)
    gravity = _tuple3(vector_to_si(model.gravity_mm_s2) * MM_TO_M)
    return DartPortSpec(model.name, bodies, markers, muscles, tmj, gravity)


# ---------------------------------------------------------------- writing


def _text(value) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.ravel(value))


def _sub(parent, tag: str, text: str | None = None, **attributes):
    from lxml import etree

    element = etree.SubElement(parent, tag, {k: str(v) for k, v in attributes.items()})
    if text is not None:
        element.text = text
    return element


def _write_body(skeleton, body: SkelBody, markers) -> None:
    element = _sub(skeleton, "body", name=body.name)
    _sub(element, "transformation", "0 0 0 0 0 0")
    inertia = _sub(element, "inertia")
    _sub(inertia, "mass", _text(body.mass_kg))
    _sub(inertia, "offset", _text(body.com_m))
    moment = _sub(inertia, "moment_of_inertia")
    matrix = np.asarray(body.inertia_kg_m2)
    for tag, (i, j) in (("ixx", (0, 0)), ("iyy", (1, 1)), ("izz", (2, 2)),
                        ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyz", (1, 2))):
        _sub(moment, tag, _text(matrix[i, j]))
    for marker in markers:
        _sub(_sub(element, "marker", name=marker.name), "offset", _text(marker.position_m))


def _write_joint(skeleton, body: SkelBody) -> None:
    element = _sub(skeleton, "joint", type=body.joint_type, name=body.joint_name)
    _sub(element, "parent", body.parent)
    _sub(element, "child", body.name)
    if body.joint_type == "planar":
        _sub(element, "transformation", _text([*body.joint_origin_m, 0.0, 0.0, 0.0]))
        _sub(element, "plane", type="xy")
        for index, dof_name in enumerate(PLANAR_DOF_NAMES):
            _sub(element, "dof", local_index=index, name=dof_name)


def _write_world(root, spec: DartPortSpec) -> None:
    world = _sub(root, "world", name=spec.name)
    physics = _sub(world, "physics")
    _sub(physics, "time_step", "0.0001")
    _sub(physics, "gravity", _text(spec.gravity_m_s2))
    skeleton = _sub(world, "skeleton", name=spec.name)
    _sub(skeleton, "mobile", "true")
    for body in spec.bodies:
        _write_body(skeleton, body, [m for m in spec.markers if m.body == body.name])
    for body in spec.bodies:
        _write_joint(skeleton, body)


def _record_attributes(record) -> dict[str, str]:
    """Numeric fields as attributes; optional fields that are None are left out."""
    values = {f.name: getattr(record, f.name) for f in dataclasses.fields(record)}
    return {name: f"{float(value):.17g}" for name, value in values.items() if value is not None}


def _write_extension(root, spec: DartPortSpec) -> None:
    extension = _sub(root, "jawport", version=SKEL_FORMAT_VERSION)
    tmj = spec.tmj
    _sub(extension, "tmj", centre_mm=_text(tmj.centre_mm),
         opening_range_rad=_text(tmj.opening_range_rad),
         protrusion_range_mm=_text(tmj.protrusion_range_mm))
    _sub(extension, "path", **_record_attributes(tmj.path))
    _sub(extension, "opening_law", **_record_attributes(tmj.opening_law))
    _sub(extension, "protrusion_law", **_record_attributes(tmj.protrusion_law))
    damping = tmj.jaw_damping
    _sub(extension, "jaw_damping", point_mm=_text(damping.point_mm),
         translational_n_s_per_m=_text(damping.translational_n_s_per_m),
         rotational_n_m_s_per_rad=_text(damping.rotational_n_m_s_per_rad))
    for muscle in spec.muscles:
        element = _sub(extension, "muscle", name=muscle.name, fixed_body=muscle.fixed_body,
                       fixed_point_m=_text(muscle.fixed_point_m), jaw_point_m=_text(muscle.jaw_point_m))
        _sub(element, "millard", **_record_attributes(muscle.millard))


def skel_document(spec: DartPortSpec) -> bytes:
    """The ``.skel`` text (UTF-8 bytes) of a DART port description."""
    from lxml import etree

    root = etree.Element("skel", version="1.0")
    root.append(etree.Comment(" jawport DART port: SI units, x anterior, y up, z right "))
    _write_world(root, spec)
    _write_extension(root, spec)
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")


def write_skel(spec_or_ported: DartPortSpec | PortedModel, path: Path) -> Path:
    """Write the ``.skel`` of a ported model (or of a ready description) atomically."""
    spec = spec_or_ported if isinstance(spec_or_ported, DartPortSpec) else dart_port_spec(spec_or_ported)
    write_bytes_atomically(Path(path), skel_document(spec))
    return Path(path)


# ---------------------------------------------------------------- reading back


def _floats(element, attribute: str, path: Path) -> tuple[float, ...]:
    text = element.get(attribute)
    try:
        return tuple(float(v) for v in text.split())
    except (AttributeError, ValueError):
        raise ConversionError(f"<{element.tag}> needs numeric attribute {attribute!r}, found {text!r}",
                              path, element.sourceline) from None


def _record(cls, element, path: Path):
    if element is None:
        raise ConversionError(f"missing <{cls.__name__}> element in <jawport>", path)
    values = {}
    for field in dataclasses.fields(cls):
        if element.get(field.name) is None and field.default is None:
            continue
        (values[field.name],) = _floats(element, field.name, path)
    return cls(**values)


def _child(element, tag: str, path: Path):
    found = element.find(tag)
    if found is None:
        raise ConversionError(f"<{element.tag}> has no <{tag}> element", path, element.sourceline)
    return found


def _read_tmj(extension, path: Path) -> TwoDofTmj:
    tmj = _child(extension, "tmj", path)
    return TwoDofTmj(
        centre_mm=_floats(tmj, "centre_mm", path),
        path=_record(CubicPath, _child(extension, "path", path), path),
        opening_range_rad=_floats(tmj, "opening_range_rad", path),
        protrusion_range_mm=_floats(tmj, "protrusion_range_mm", path),
        opening_law=_record(CoordinateForceLaw, _child(extension, "opening_law", path), path),
        protrusion_law=_record(CoordinateForceLaw, _child(extension, "protrusion_law", path), path),
        jaw_damping=_read_jaw_damping(_child(extension, "jaw_damping", path), path),
    )


def _read_jaw_damping(element, path: Path) -> JawDamping:
    point = _floats(element, "point_mm", path)
    if len(point) != 3:
        raise ConversionError(f"<jaw_damping> point_mm needs 3 numbers, found {len(point)}", path, element.sourceline)
    (translational,) = _floats(element, "translational_n_s_per_m", path)
    (rotational,) = _floats(element, "rotational_n_m_s_per_rad", path)
    return JawDamping(point, translational, rotational)


def _read_body(skeleton, element, path: Path) -> SkelBody:
    name = element.get("name")
    joint = next((j for j in skeleton.iter("joint") if j.findtext("child") == name), None)
    if joint is None:
        raise ConversionError(f"body {name!r} has no joint", path, element.sourceline)
    inertia = _child(element, "inertia", path)
    moment = _child(inertia, "moment_of_inertia", path)
    ixx, iyy, izz, ixy, ixz, iyz = (float(moment.findtext(t)) for t in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"))
    matrix = ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))
    origin = _tuple3(joint.findtext("transformation", "0 0 0 0 0 0").split()[:3])
    return SkelBody(name, float(inertia.findtext("mass")), _tuple3(inertia.findtext("offset").split()),
                    matrix, joint.findtext("parent"), joint.get("name"), joint.get("type"), origin)


def _read_muscle(element, path: Path) -> SkelMuscle:
    return SkelMuscle(element.get("name"), element.get("fixed_body"),
                      _floats(element, "fixed_point_m", path), _floats(element, "jaw_point_m", path),
                      _record(MillardParameters, element.find("millard"), path))


def read_dart_port_spec(path: Path) -> DartPortSpec:
    """Read a ``.skel`` written by :func:`write_skel` back into its description."""
    from lxml import etree

    path = Path(path)
    try:
        root = etree.parse(str(path)).getroot()
    except (OSError, etree.XMLSyntaxError) as error:
        raise ConversionError(f"cannot read SKEL file: {error}", path) from None
    world, extension = root.find("world"), root.find("jawport")
    if root.tag != "skel" or world is None or extension is None:
        raise ConversionError("not a jawport .skel (needs <skel> with <world> and <jawport>)", path, root.sourceline)
    skeleton = _child(world, "skeleton", path)
    bodies = tuple(_read_body(skeleton, b, path) for b in skeleton.iter("body"))
    markers = tuple(SkelMarker(m.get("name"), b.get("name"), _tuple3(m.findtext("offset").split()))
                    for b in skeleton.iter("body") for m in b.iter("marker"))
    muscles = tuple(_read_muscle(m, path) for m in extension.iter("muscle"))
    gravity = _tuple3(_child(world, "physics", path).findtext("gravity").split())
    return DartPortSpec(skeleton.get("name"), bodies, markers, muscles, _read_tmj(extension, path), gravity)
