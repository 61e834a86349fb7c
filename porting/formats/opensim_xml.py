"""OpenSim XML building blocks shared by the model writers (lxml, no OpenSim import).

Numbers are written in their shortest round-tripping form (never ``-0``); coordinates,
frames, transform axes, functions and coordinate force laws as OpenSim 4 documents hold them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lxml import etree

from jawport.ground.errors import ModelError
from jawport.joints.two_dof import CoordinateForceLaw


def sub_element(parent, tag: str, text: str | None = None, **attributes) -> etree._Element:
    element = etree.SubElement(parent, tag, **attributes)
    if text is not None:
        element.text = text
    return element


@dataclass(frozen=True)
class TmjElements:
    """What a TMJ adds to the document around the two-DOF joint ``tmj``: the frame the joint hangs
    from, bodies (after the jaw), joints (before ``tmj``), constraints and forces (after the
    model's own)."""

    joint_parent: str = "/ground"
    bodies: tuple[etree._Element, ...] = ()
    joints: tuple[etree._Element, ...] = ()
    constraints: tuple[etree._Element, ...] = ()
    forces: tuple[etree._Element, ...] = ()


def object_set(parent, tag: str, name: str) -> etree._Element:
    container = sub_element(parent, tag, name=name)
    sub_element(container, "objects")
    sub_element(container, "groups")
    return container


def format_number(value: float) -> str:
    """A finite number as OpenSim XML text (shortest round-tripping form, no negative zero)."""
    value = float(value)
    if not math.isfinite(value):
        raise ModelError(f"cannot write the non-finite number {value}")
    return repr(value + 0.0)


def format_vector(values) -> str:
    return " ".join(format_number(v) for v in values)


def offset_frame(name: str, parent: str, translation, orientation=(0.0, 0.0, 0.0)) -> etree._Element:
    """A ``PhysicalOffsetFrame`` on ``parent`` (an OpenSim path) at ``translation`` (m) with
    body-fixed X-Y-Z ``orientation`` (rad)."""
    frame = etree.Element("PhysicalOffsetFrame", name=name)
    sub_element(frame, "socket_parent", parent)
    sub_element(frame, "translation", format_vector(translation))
    sub_element(frame, "orientation", format_vector(orientation))
    return frame


def coordinate_element(name: str, value_range) -> etree._Element:
    """A free ``Coordinate`` at 0 with its ``range`` (in the coordinate's SI unit)."""
    coordinate = etree.Element("Coordinate", name=name)
    sub_element(coordinate, "default_value", "0")
    sub_element(coordinate, "default_speed_value", "0")
    sub_element(coordinate, "range", format_vector(value_range))
    sub_element(coordinate, "clamped", "false")
    sub_element(coordinate, "locked", "false")
    return coordinate


def transform_axis(name: str, coordinate: str | None, direction, function) -> etree._Element:
    axis = etree.Element("TransformAxis", name=name)
    sub_element(axis, "coordinates", coordinate or "")
    sub_element(axis, "axis", format_vector(direction))
    axis.append(function)
    return axis


def linear_function() -> etree._Element:
    function = etree.Element("LinearFunction", name="function")
    sub_element(function, "coefficients", "1 0")
    return function


def constant_function() -> etree._Element:
    function = etree.Element("Constant", name="function")
    sub_element(function, "value", "0")
    return function


def simm_spline(x, y, name: str = "function") -> etree._Element:
    """A ``SimmSpline`` through the knots (x, y)."""
    spline = etree.Element("SimmSpline", name=name)
    sub_element(spline, "x", format_vector(x))
    sub_element(spline, "y", format_vector(y))
    return spline


def coordinate_law_si(law: CoordinateForceLaw, metres_per_unit: float) -> CoordinateForceLaw:
    """A law of a coordinate measured in units of ``metres_per_unit`` m (1 for radians) in SI."""
    scale = metres_per_unit
    return CoordinateForceLaw(law.lower * scale, law.upper * scale, law.stiffness / scale**2,
                              law.damping / scale)


def law_expression(law: CoordinateForceLaw) -> str:
    """Lepton expression of ``law`` in the variables ``q`` and ``qdot`` (no whitespace)."""
    k, lower, upper, damping = (format_number(v) for v in (law.stiffness, law.lower, law.upper, law.damping))
    return f"({k})*(max(({lower})-q,0)^2-max(q-({upper}),0)^2)-({damping})*qdot"


def coordinate_force(coordinate: str, law_si: CoordinateForceLaw) -> etree._Element:
    force = etree.Element("ExpressionBasedCoordinateForce", name=f"{coordinate}_law")
    sub_element(force, "coordinate", coordinate)
    sub_element(force, "expression", law_expression(law_si))
    return force
