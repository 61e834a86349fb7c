"""The ``.skel`` file of the ported jaw: DART's SKEL XML plus jawport's own element.

:func:`skel_document` turns a :class:`~jawport.porting.port_spec.PortSpec` (the ported jaw in
SI) into DART's SKEL XML (``<skel><world>`` with physics, one ``<skeleton>``, ``<body>`` with
``<inertia>`` and ``<marker>``, ``<joint>``); :func:`write_skel` writes it. What SKEL cannot
express (muscles, the TMJ coordinate mapping, its force laws and the jaw damping) goes into a
``<jawport>`` element beside ``<world>``, which DART's ``SkelParser`` does not read and
:func:`read_port_spec` does. The jaw hangs on a planar joint (plane x-y, rotation about z)
whose three degrees of freedom the TMJ coordinates drive; a saloon-door TMJ adds its pins and
phantom bodies in front of it (:mod:`jawport.porting.formats.skel_saloon`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from lxml import etree

from jawport.errors import ConversionError
from jawport.joints.two_dof import BiteContact, CoordinateForceLaw, CubicPath, JawDamping, TwoDofTmj
from jawport.models.ported import MillardParameters, PortedModel
from jawport.porting.formats.skel_saloon import add_saloon_to_skel, read_saloon_element
from jawport.porting.port_spec import PortSpec, SkelBody, SkelMarker, SkelMuscle, port_spec
from jawport.staging import write_bytes_atomically

PLANAR_DOF_NAMES = ("tmj_x", "tmj_y", "tmj_rz")
SKEL_FORMAT_VERSION = "1"
MODEL_JOINTS = ("weld", "planar")


# ---------------------------------------------------------------- writing


def _text(value) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.ravel(value))


def _sub(parent, tag: str, text: str | None = None, **attributes):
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


def _write_world(root, spec: PortSpec) -> None:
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


def _write_extension(root, spec: PortSpec) -> None:
    extension = _sub(root, "jawport", version=SKEL_FORMAT_VERSION)
    tmj = spec.tmj.two_dof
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
    if tmj.bite_contact is not None:
        _write_bite_contact(extension, tmj.bite_contact)
    for muscle in spec.muscles:
        element = _sub(extension, "muscle", name=muscle.name, fixed_body=muscle.fixed_body,
                       fixed_point_m=_text(muscle.fixed_point_m), jaw_point_m=_text(muscle.jaw_point_m))
        _sub(element, "millard", **_record_attributes(muscle.millard))


def _write_bite_contact(extension, contact: BiteContact) -> None:
    element = _sub(extension, "bite_contact", normal=_text(contact.normal),
                   stiffness_n_per_mm2=_text(contact.stiffness_n_per_mm2))
    for name, point in zip(contact.names, contact.points_mm):
        _sub(element, "point", name=name, position_mm=_text(point))


def skel_document(spec: PortSpec) -> bytes:
    """The ``.skel`` text (UTF-8 bytes) of a ported jaw and its TMJ."""
    root = etree.Element("skel", version="1.0")
    root.append(etree.Comment(" jawport DART port: SI units, x anterior, y up, z right "))
    _write_world(root, spec)
    _write_extension(root, spec)
    if spec.tmj.kind != "two-dof":
        add_saloon_to_skel(root, spec.tmj)
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")


def write_skel(spec_or_ported: PortSpec | PortedModel, path: Path) -> Path:
    """Write the ``.skel`` of a ported model (or of a ready description) atomically."""
    spec = spec_or_ported if isinstance(spec_or_ported, PortSpec) else port_spec(spec_or_ported)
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
        jaw_damping=_read_jaw_damping(_child(extension, "jaw_damping", path), path),
        path=_record(CubicPath, _child(extension, "path", path), path),
        opening_range_rad=_floats(tmj, "opening_range_rad", path),
        protrusion_range_mm=_floats(tmj, "protrusion_range_mm", path),
        opening_law=_record(CoordinateForceLaw, _child(extension, "opening_law", path), path),
        protrusion_law=_record(CoordinateForceLaw, _child(extension, "protrusion_law", path), path),
        bite_contact=_read_bite_contact(extension.find("bite_contact"), path),
    )


def _read_bite_contact(element, path: Path) -> BiteContact | None:
    if element is None:
        return None
    points = tuple(_floats(p, "position_mm", path) for p in element.iter("point"))
    if not points or any(len(p) != 3 for p in points) or len(_floats(element, "normal", path)) != 3:
        raise ConversionError("<bite_contact> needs a 3-number normal and points of 3 numbers",
                              path, element.sourceline)
    (stiffness,) = _floats(element, "stiffness_n_per_mm2", path)
    return BiteContact(tuple(p.get("name") for p in element.iter("point")), points,
                       _floats(element, "normal", path), stiffness)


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


def read_port_spec(path: Path) -> PortSpec:
    """Read a ``.skel`` written by :func:`write_skel` back into its description."""
    path = Path(path)
    try:
        root = etree.parse(str(path)).getroot()
    except (OSError, etree.XMLSyntaxError) as error:
        raise ConversionError(f"cannot read SKEL file: {error}", path) from None
    world, extension = root.find("world"), root.find("jawport")
    if root.tag != "skel" or world is None or extension is None:
        raise ConversionError("not a jawport .skel (needs <skel> with <world> and <jawport>)", path, root.sourceline)
    skeleton = _child(world, "skeleton", path)
    bodies = tuple(b for b in (_read_body(skeleton, e, path) for e in skeleton.iter("body"))
                   if b.joint_type in MODEL_JOINTS)
    markers = tuple(SkelMarker(m.get("name"), b.get("name"), _tuple3(m.findtext("offset").split()))
                    for b in skeleton.iter("body") for m in b.iter("marker"))
    muscles = tuple(_read_muscle(m, path) for m in extension.iter("muscle"))
    gravity = _tuple3(_child(world, "physics", path).findtext("gravity").split())
    tmj = _read_tmj(extension, path)
    saloon = extension.find("saloon")
    if saloon is not None:
        tmj = read_saloon_element(saloon, tmj, path)
    return PortSpec(skeleton.get("name"), bodies, markers, muscles, tmj, gravity)


def _tuple3(values) -> tuple[float, float, float]:
    return tuple(float(v) for v in values)
