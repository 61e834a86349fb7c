"""The saloon-door TMJ (:mod:`jawport.joints.saloon`) in an OpenSim 4 model document.

:func:`saloon_elements` gives what :mod:`jawport.porting.formats.opensim` writes around the
two-DOF joint ``tmj`` of a saloon door (:class:`~jawport.porting.formats.opensim_xml.TmjElements`):

- bodies ``tmj_phantom_1`` and ``tmj_phantom_2`` (the phantom bodies between the pins) and
  ``tmj_lateral_phantom`` (carrier of the phantom coordinate), each with the tiny mass of
  :class:`~jawport.joints.saloon.PhantomInertia` at its pivot;
- ``CustomJoint`` s ``tmj_pin_left`` (ground -> phantom 1 about the left condyle point),
  ``tmj_pin_right`` (phantom 1 -> phantom 2 about the right one; its child frame holds the
  leak compensation) and ``tmj_lateral`` (ground -> lateral phantom); for ``saloon-path`` each
  pin's second rotation is the path tilt as a ``SimmSpline`` of the pin angle;
- two ``CoordinateCouplerConstraint`` s, pin angle = ``SimmSpline`` of ``tmj_lateral``;
- the ``ExpressionBasedCoordinateForce`` ``tmj_lateral_law`` (soft limits only; the jaw is
  damped by the writer's ``jaw_damping`` bushing between ground and the jaw, whatever the
  joints). With vertical pins the jaw's rotation is R_y(yaw) R_z(-opening), whose body-fixed
  X-Y-Z angle rates (0, yaw rate, -opening rate) carry the same power as the angular velocity,
  so the bushing's rotational damping is exactly -d_r omega; with the path tilt or tilted pin
  axes it differs at second order in the angles;
- the two-DOF joint's parent frame is on ``tmj_phantom_2``, whose frame is ground's at
  ``tmj_lateral = 0``, so every other element is written as for the two-DOF TMJ.

Coupler functions are ``SimmSpline`` s only: :func:`refuse_coupler_functions` rejects a
document whose couplers use ``PiecewiseLinearFunction``, ``MultivariatePolynomialFunction`` or
``ExpressionBasedFunction`` (OpenSim gives them wrong second derivatives inside a coupler).
:func:`spline_errors` measures each spline against the exact function with OpenSim's own
``SimmSpline`` evaluation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from jawport.ground.errors import ConversionError
from jawport.joints.kinds import Tmj, visit
from jawport.joints.saloon import LATERAL, LATERAL_PHANTOM, PHANTOM_1, PHANTOM_2, SaloonPin, SaloonTmj
from jawport.joints.two_dof import TwoDofTmj
from jawport.models import frames
from jawport.models.frames import body_fixed_xyz, transform_to_si
from jawport.porting.formats.opensim_xml import (
    TmjElements,
    constant_function,
    coordinate_element,
    coordinate_force,
    coordinate_law_si,
    format_number,
    format_vector,
    linear_function,
    offset_frame,
    simm_spline,
    sub_element,
    transform_axis,
)

REFUSED_COUPLER_FUNCTIONS = ("PiecewiseLinearFunction", "MultivariatePolynomialFunction",
                             "ExpressionBasedFunction")
# Knot spacing of the coupler splines: blend width / BAND_KNOTS inside [-w, w], coarse outside
# (the ramp is exactly 0 or linear there, which a SimmSpline reproduces).
BAND_KNOTS = 32
OUTSIDE_STEP_RAD = 0.05
TILT_STEP_RAD = 0.001
ERROR_SAMPLES = 8001
TILT_ERROR_SAMPLES = 2001


@dataclass(frozen=True)
class SampledFunction:
    """Knots of one SimmSpline and the exact function (value, first, second derivative) it stands for."""

    name: str
    x: np.ndarray
    y: np.ndarray
    exact: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
    error_samples: int = ERROR_SAMPLES


def coupler_knots(saloon: SaloonTmj) -> np.ndarray:
    """Phantom-coordinate knots: dense over twice the blend band, coarse outside, past the range."""
    width = saloon.ramp.width_rad
    lower, upper = saloon.lateral_range_rad[0] - width, saloon.lateral_range_rad[1] + width
    band = np.linspace(-width, width, 2 * BAND_KNOTS + 1)
    left = -width - OUTSIDE_STEP_RAD * np.arange(1, int(math.ceil((-width - lower) / OUTSIDE_STEP_RAD)) + 1)
    right = width + OUTSIDE_STEP_RAD * np.arange(1, int(math.ceil((upper - width) / OUTSIDE_STEP_RAD)) + 1)
    return np.concatenate([left[::-1], band, right])


def coupler_function(pin: SaloonPin, knots: np.ndarray) -> SampledFunction:
    coupling = pin.coupling
    return SampledFunction(f"{pin.name}_coupling", knots, np.asarray(coupling.value(knots)),
                           lambda x: (coupling.value(x), coupling.first(x), coupling.second(x)))


def tilt_function(pin: SaloonPin) -> SampledFunction:
    """The path tilt of a ``saloon-path`` pin over its angle range."""
    lower, upper = pin.angle_range_rad
    knots = np.linspace(lower, upper, int(math.ceil((upper - lower) / TILT_STEP_RAD)) + 1)
    assert pin.tilt is not None
    values = np.array([pin.tilt.angle(float(t)) for t in knots])

    def exact(x):
        triples = np.array([pin.tilt.angle(float(t)) for t in np.atleast_1d(x)])
        return triples[:, 0], triples[:, 1], triples[:, 2]
    return SampledFunction(f"{pin.name}_tilt", knots, values[:, 0], exact, TILT_ERROR_SAMPLES)


def saloon_functions(saloon: SaloonTmj) -> tuple[SampledFunction, ...]:
    """Every SimmSpline the OpenSim realisation writes."""
    knots = coupler_knots(saloon)
    functions = [coupler_function(saloon.left, knots), coupler_function(saloon.right, knots)]
    if saloon.tilts_along_path:
        functions += [tilt_function(saloon.left), tilt_function(saloon.right)]
    return tuple(functions)


class _Splines:
    def two_dof(self, tmj: TwoDofTmj) -> tuple[SampledFunction, ...]:
        return ()

    def saloon(self, tmj: SaloonTmj) -> tuple[SampledFunction, ...]:
        return saloon_functions(tmj)


def tmj_functions(tmj: Tmj) -> tuple[SampledFunction, ...]:
    """Every SimmSpline the OpenSim realisation of ``tmj`` writes (none for the two-DOF joint)."""
    return visit(tmj, _Splines())


def saloon_elements(saloon: SaloonTmj) -> TmjElements:
    """The saloon door's bodies, joints, couplers and lateral law; the two-DOF joint hangs from
    ``tmj_phantom_2``, whose frame is ground's at ``tmj_lateral = 0``."""
    functions = {f.name: f for f in saloon_functions(saloon)}
    law = coordinate_law_si(saloon.lateral_law, 1.0)
    return TmjElements(
        joint_parent=f"/bodyset/{PHANTOM_2}",
        bodies=tuple(_phantom_bodies(saloon)),
        joints=tuple(_saloon_joints(saloon, functions)),
        constraints=tuple(_coupler(pin, functions[f"{pin.name}_coupling"]) for pin in (saloon.left, saloon.right)),
        forces=(coordinate_force(LATERAL, law),),
    )


def refuse_coupler_functions(document: bytes, path: str | Path | None = None) -> None:
    """Raise ConversionError (path:line) for a coupler whose function is not a SimmSpline."""
    try:
        root = etree.fromstring(document)
    except etree.XMLSyntaxError as error:
        raise ConversionError(f"not an XML document: {error}", path, error.lineno) from None
    for coupler in root.iter("CoordinateCouplerConstraint"):
        holder = coupler.find("coupled_coordinates_function")
        for function in (holder if holder is not None else []):
            if not isinstance(function.tag, str):
                continue
            if function.tag != "SimmSpline":
                refused = " (OpenSim returns wrong second derivatives for it in a coupler)" \
                    if function.tag in REFUSED_COUPLER_FUNCTIONS else ""
                raise ConversionError(f"coupler {coupler.get('name')!r} uses {function.tag}{refused}; "
                                      "saloon-door couplers must be SimmSpline", path, function.sourceline)


def _phantom_bodies(saloon: SaloonTmj) -> list[etree._Element]:
    centre = saloon.two_dof.centre_mm
    places = ((PHANTOM_1, saloon.left.pivot_mm), (PHANTOM_2, saloon.right.pivot_mm), (LATERAL_PHANTOM, centre))
    return [_phantom_body(name, point, saloon) for name, point in places]


def _phantom_body(name: str, point_mm, saloon: SaloonTmj) -> etree._Element:
    body = etree.Element("Body", name=name)
    sub_element(body, "mass", format_number(saloon.phantom.mass_kg))
    sub_element(body, "mass_center", format_vector(frames.point_to_si(point_mm)))
    moment = saloon.phantom.inertia_kg_mm2 * frames.KG_MM2_TO_KG_M2
    sub_element(body, "inertia", format_vector((moment, moment, moment, 0.0, 0.0, 0.0)))
    return body


def _saloon_joints(saloon: SaloonTmj, functions) -> list[etree._Element]:
    left, right = saloon.left, saloon.right
    centre = frames.point_to_si(saloon.two_dof.centre_mm)
    vertical = frames.vector_to_si((0.0, 0.0, 1.0))
    lateral = _custom_joint(LATERAL, ("/ground", centre), (f"/bodyset/{LATERAL_PHANTOM}", centre, np.zeros(3)),
                            coordinate_element(LATERAL, saloon.lateral_range_rad),
                            _pin_transform(LATERAL, vertical, None))
    pins = []
    for pin, parent, child, child_transform in (
            (left, "/ground", PHANTOM_1, np.eye(4)),
            (right, f"/bodyset/{PHANTOM_1}", PHANTOM_2, np.linalg.inv(saloon.compensation))):
        pivot = frames.point_to_si(pin.pivot_mm)
        child_frame = transform_to_si(child_transform @ _translation(pin.pivot_mm))
        pins.append(_custom_joint(pin.name, (parent, pivot),
                                  (f"/bodyset/{child}", child_frame[:3, 3], body_fixed_xyz(child_frame[:3, :3])),
                                  coordinate_element(pin.name, pin.angle_range_rad),
                                  _pin_transform(pin.name, frames.vector_to_si(pin.axis), _tilt(pin, functions))))
    return [lateral, *pins]


def _translation(point_mm) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, 3] = point_mm
    return transform


def _tilt(pin: SaloonPin, functions):
    if pin.tilt is None:
        return None
    return frames.vector_to_si(pin.tilt.tilt_axis), functions[f"{pin.name}_tilt"]


def _custom_joint(name: str, parent, child, coordinate, transform) -> etree._Element:
    joint = etree.Element("CustomJoint", name=name)
    sub_element(joint, "socket_parent_frame", f"{name}_parent")
    sub_element(joint, "socket_child_frame", f"{name}_child")
    sub_element(joint, "coordinates").append(coordinate)
    joint_frames = sub_element(joint, "frames")
    joint_frames.append(offset_frame(f"{name}_parent", parent[0], parent[1], np.zeros(3)))
    joint_frames.append(offset_frame(f"{name}_child", *child))
    joint.append(transform)
    return joint


def _pin_transform(coordinate: str, axis_si, tilt) -> etree._Element:
    """rotation1 about the pin axis (the coordinate), rotation2 the path tilt or 0, rotation3 0."""
    axis = np.asarray(axis_si, dtype=float)
    if tilt is None:
        spare = np.cross(axis, (1.0, 0.0, 0.0))
        if np.linalg.norm(spare) < 1e-6:
            spare = np.cross(axis, (0.0, 1.0, 0.0))
        second, second_function = spare / np.linalg.norm(spare), constant_function()
    else:
        second, second_function = tilt[0], simm_spline(tilt[1].x, tilt[1].y)
    transform = etree.Element("SpatialTransform")
    transform.append(transform_axis("rotation1", coordinate, axis, linear_function()))
    transform.append(transform_axis("rotation2", coordinate if tilt else None, second, second_function))
    transform.append(transform_axis("rotation3", None, np.cross(axis, second), constant_function()))
    for index, direction in enumerate(np.eye(3)):
        transform.append(transform_axis(f"translation{index + 1}", None, direction, constant_function()))
    return transform


def _coupler(pin: SaloonPin, function: SampledFunction) -> etree._Element:
    coupler = etree.Element("CoordinateCouplerConstraint", name=f"{pin.name}_coupler")
    sub_element(coupler, "isEnforced", "true")
    sub_element(coupler, "coupled_coordinates_function").append(simm_spline(function.x, function.y, function.name))
    sub_element(coupler, "independent_coordinate_names", LATERAL)
    sub_element(coupler, "dependent_coordinate_name", pin.name)
    sub_element(coupler, "scale_factor", "1")
    return coupler
