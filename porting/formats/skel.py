"""The ``.skel`` file of the ported jaw: DART's SKEL XML plus jawport's own element.

:func:`skel_document` turns a :class:`~jawport.porting.ported.port_spec.PortSpec` (the ported jaw in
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
import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Literal, overload

import numpy as np
from lxml import etree

from jawport.ground.errors import ConversionError, ModelError
from jawport.ground.staging import write_bytes_atomically
from jawport.ground.text_lines import read_xml
from jawport.joints.kinds import saloon_door
from jawport.joints.two_dof import BiteContact, CoordinateForceLaw, CubicPath, JawDamping, TwoDofTmj
from jawport.models.ported import MillardParameters, PortedModel
from jawport.models.types import JAW_BODY
from jawport.porting.formats.skel_saloon import add_saloon_to_skel, read_saloon_element
from jawport.porting.ported.port_spec import PortSpec, SkelBody, SkelMarker, SkelMuscle, port_spec
from jawport.porting.ported.tmj import Tmj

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
    saloon = saloon_door(spec.tmj)
    if saloon is not None:
        add_saloon_to_skel(root, saloon)
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")


def write_skel(spec_or_ported: PortSpec | PortedModel, path: Path) -> Path:
    """Write the ``.skel`` of a ported model (or of a ready description) atomically."""
    spec = spec_or_ported if isinstance(spec_or_ported, PortSpec) else port_spec(spec_or_ported)
    write_bytes_atomically(Path(path), skel_document(spec))
    return Path(path)


# ---------------------------------------------------------------- reading back


# What a reader step may raise on content it did not expect; it becomes a ConversionError at the element.
CONTENT_ERRORS = (ValueError, TypeError, AttributeError, KeyError, IndexError, ArithmeticError, ModelError)


@contextmanager
def _reading(element, path: Path) -> Iterator[None]:
    """Turn an unexpected content error while reading ``element`` into a ConversionError at its line."""
    try:
        yield
    except ConversionError as error:
        if error.path is not None:
            raise
        raise ConversionError(error.message, path, element.sourceline) from None
    except CONTENT_ERRORS as error:
        detail = " ".join(str(error).split()) or type(error).__name__
        raise ConversionError(f"<{element.tag}> cannot be read ({detail})", path, element.sourceline) from None


@overload
def _floats(element, attribute: str, path: Path, count: Literal[2]) -> tuple[float, float]: ...
@overload
def _floats(element, attribute: str, path: Path, count: Literal[3]) -> tuple[float, float, float]: ...
@overload
def _floats(element, attribute: str, path: Path, count: int | None = None) -> tuple[float, ...]: ...
def _floats(element, attribute: str, path: Path, count: int | None = None) -> tuple[float, ...]:
    text = element.get(attribute)
    try:
        values = tuple(float(v) for v in text.split())
    except (AttributeError, ValueError):
        raise ConversionError(f"<{element.tag}> needs numeric attribute {attribute!r}, found {text!r}",
                              path, element.sourceline) from None
    if not all(math.isfinite(v) for v in values):
        raise ConversionError(f"<{element.tag}> attribute {attribute!r} must hold finite numbers, found {text!r}",
                              path, element.sourceline)
    if count is not None and len(values) != count:
        raise ConversionError(f"<{element.tag}> attribute {attribute!r} needs {count} number(s), found {len(values)}",
                              path, element.sourceline)
    return values


@overload
def _text_floats(element, tag: str, path: Path, count: Literal[3]) -> tuple[float, float, float]: ...
@overload
def _text_floats(element, tag: str, path: Path,
                 count: Literal[6]) -> tuple[float, float, float, float, float, float]: ...
@overload
def _text_floats(element, tag: str, path: Path, count: int) -> tuple[float, ...]: ...
def _text_floats(element, tag: str, path: Path, count: int) -> tuple[float, ...]:
    """The numbers of the child element ``tag`` (``count`` of them, finite)."""
    child = _child(element, tag, path)
    text = child.text or ""
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        raise ConversionError(f"<{tag}> must hold numbers, found {text.strip()[:40]!r}", path,
                              child.sourceline) from None
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ConversionError(f"<{tag}> must hold {count} finite number(s), found {text.strip()[:40]!r}", path,
                              child.sourceline)
    return values


def _name(element, path: Path, attribute: str = "name") -> str:
    value = element.get(attribute)
    if not value:
        raise ConversionError(f"<{element.tag}> needs a {attribute!r} attribute", path, element.sourceline)
    return value


def _record(cls, element, path: Path):
    if element is None:
        raise ConversionError(f"missing <{cls.__name__}> element in <jawport>", path)
    values = {}
    for field in dataclasses.fields(cls):
        if element.get(field.name) is None and field.default is None:
            continue
        (values[field.name],) = _floats(element, field.name, path, count=1)
    with _reading(element, path):
        return cls(**values)


def _child(element, tag: str, path: Path):
    found = element.find(tag)
    if found is None:
        raise ConversionError(f"<{element.tag}> has no <{tag}> element", path, element.sourceline)
    return found


def _read_tmj(extension, path: Path) -> TwoDofTmj:
    tmj = _child(extension, "tmj", path)
    with _reading(tmj, path):
        return TwoDofTmj(
            centre_mm=_floats(tmj, "centre_mm", path, count=3),
            jaw_damping=_read_jaw_damping(_child(extension, "jaw_damping", path), path),
            path=_record(CubicPath, _child(extension, "path", path), path),
            opening_range_rad=_floats(tmj, "opening_range_rad", path, count=2),
            protrusion_range_mm=_floats(tmj, "protrusion_range_mm", path, count=2),
            opening_law=_record(CoordinateForceLaw, _child(extension, "opening_law", path), path),
            protrusion_law=_record(CoordinateForceLaw, _child(extension, "protrusion_law", path), path),
            bite_contact=_read_bite_contact(extension.find("bite_contact"), path),
        )


def _read_bite_contact(element, path: Path) -> BiteContact | None:
    if element is None:
        return None
    points = tuple(_floats(p, "position_mm", path, count=3) for p in element.iter("point"))
    if not points:
        raise ConversionError("<bite_contact> needs at least one <point>", path, element.sourceline)
    (stiffness,) = _floats(element, "stiffness_n_per_mm2", path, count=1)
    names = tuple(_name(p, path) for p in element.iter("point"))
    with _reading(element, path):
        return BiteContact(names, points, _floats(element, "normal", path, count=3), stiffness)


def _read_jaw_damping(element, path: Path) -> JawDamping:
    point = _floats(element, "point_mm", path, count=3)
    (translational,) = _floats(element, "translational_n_s_per_m", path, count=1)
    (rotational,) = _floats(element, "rotational_n_m_s_per_rad", path, count=1)
    with _reading(element, path):
        return JawDamping(point, translational, rotational)


def _read_body(skeleton, element, path: Path) -> SkelBody:
    name = _name(element, path)
    joint = next((j for j in skeleton.iter("joint") if j.findtext("child") == name), None)
    if joint is None:
        raise ConversionError(f"body {name!r} has no joint", path, element.sourceline)
    inertia = _child(element, "inertia", path)
    moment = _child(inertia, "moment_of_inertia", path)
    ixx, iyy, izz, ixy, ixz, iyz = (_text_floats(moment, t, path, 1)[0] for t in ("ixx", "iyy", "izz", "ixy", "ixz",
                                                                                  "iyz"))
    matrix = ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))
    transformation = joint.find("transformation")
    origin = _text_floats(joint, "transformation", path, 6)[:3] if transformation is not None else (0.0, 0.0, 0.0)
    (mass,) = _text_floats(inertia, "mass", path, 1)
    with _reading(element, path):
        return SkelBody(name, mass, _text_floats(inertia, "offset", path, 3), matrix,
                        _joint_text(joint, "parent", path), _name(joint, path), _name(joint, path, "type"), origin)


def _joint_text(joint, tag: str, path: Path) -> str:
    text = (_child(joint, tag, path).text or "").strip()
    if not text:
        raise ConversionError(f"<{tag}> of joint {joint.get('name')!r} names no body", path, joint.sourceline)
    return text


def _read_muscle(element, path: Path) -> SkelMuscle:
    with _reading(element, path):
        return SkelMuscle(_name(element, path), _name(element, path, "fixed_body"),
                          _floats(element, "fixed_point_m", path, count=3),
                          _floats(element, "jaw_point_m", path, count=3),
                          _record(MillardParameters, _child(element, "millard", path), path))


def _read_marker(body, element, path: Path) -> SkelMarker:
    return SkelMarker(_name(element, path), _name(body, path), _text_floats(element, "offset", path, 3))


def read_port_spec(path: Path) -> PortSpec:
    """Read a ``.skel`` written by :func:`write_skel` back into its description.

    Whatever it cannot use (not well-formed XML, a missing element or attribute, a number that
    is not finite, a muscle or marker on an unknown body) is a ConversionError at its line.
    """
    path = Path(path)
    root = read_xml(path)
    world, extension = root.find("world"), root.find("jawport")
    if root.tag != "skel" or world is None or extension is None:
        raise ConversionError("not a jawport .skel (needs <skel> with <world> and <jawport>)", path, root.sourceline)
    skeleton = _child(world, "skeleton", path)
    bodies = tuple(b for b in (_read_body(skeleton, e, path) for e in skeleton.iter("body"))
                   if b.joint_type in MODEL_JOINTS)
    markers = tuple(_read_marker(b, m, path) for b in skeleton.iter("body") for m in b.iter("marker"))
    muscles = tuple(_read_muscle(m, path) for m in extension.iter("muscle"))
    gravity = _text_floats(_child(world, "physics", path), "gravity", path, 3)
    tmj: Tmj
    tmj = _read_tmj(extension, path)
    saloon = extension.find("saloon")
    if saloon is not None:
        with _reading(saloon, path):
            tmj = read_saloon_element(saloon, tmj, path)
    _check_references(path, skeleton, extension, bodies, muscles)
    return PortSpec(_name(skeleton, path), bodies, markers, muscles, tmj, gravity)


def _check_references(path: Path, skeleton, extension, bodies, muscles) -> None:
    """A jaw on a planar joint, muscles on known fixed bodies, no name twice."""
    names = [b.name for b in bodies]
    if JAW_BODY not in names or next(b for b in bodies if b.name == JAW_BODY).joint_type != "planar":
        raise ConversionError(f"expected a body {JAW_BODY!r} on a planar joint", path, skeleton.sourceline)
    for kind, elements in (("body", skeleton.iter("body")), ("marker", skeleton.iter("marker")),
                           ("muscle", extension.iter("muscle"))):
        seen: set[str] = set()
        for element in elements:
            if element.get("name") in seen:
                raise ConversionError(f"a second {kind} named {element.get('name')!r}", path, element.sourceline)
            seen.add(element.get("name"))
    for element, muscle in zip(extension.iter("muscle"), muscles):
        if muscle.fixed_body not in names or muscle.fixed_body == JAW_BODY:
            raise ConversionError(f"muscle {muscle.name!r} names the fixed body {muscle.fixed_body!r}, which is not "
                                  f"one of {', '.join(n for n in names if n != JAW_BODY)}", path, element.sourceline)
