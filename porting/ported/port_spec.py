"""The ported jaw in SI: what the DART skeleton, the ``.skel`` file and the FMU are built from.

:class:`PortSpec` describes a ported model once, in SI units and the SI frame of
:mod:`jawport.models.frames` (x anterior, y up, z right): the fixed bodies (cranium, maxilla,
hyoid) welded to the world, the jaw on its TMJ (the ported model's joint: two-DOF or saloon
door; joint positions in ArtiSynth mm as :mod:`jawport.joints` keeps them), markers and
muscles. Every body frame coincides with the world frame at ICP, so attachment points and
markers are given at their ICP world positions. Converted here, once, by :func:`port_spec`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np

from jawport.ground.errors import ConversionError
from jawport.joints.two_dof import JOINT_NAME
from jawport.models.frames import MM_TO_M, inertia_to_si, point_to_si, vector_to_si
from jawport.models.ported import MillardParameters, PortedModel
from jawport.models.types import JAW_BODY, vec3
from jawport.porting.ported.tmj import Tmj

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
    joint_type: str  # "weld" or "planar" (a .skel's other joints are read, then dropped)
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
class PortSpec:
    """Everything the DART port needs: skeleton, markers, muscles, TMJ, gravity."""

    name: str
    bodies: tuple[SkelBody, ...]
    markers: tuple[SkelMarker, ...]
    muscles: tuple[SkelMuscle, ...]
    tmj: Tmj
    gravity_m_s2: Vec3

    @property
    def tmj_centre_m(self) -> np.ndarray:
        return point_to_si(self.tmj.two_dof.centre_mm)

    def marker(self, name: str) -> SkelMarker:
        for marker in self.markers:
            if marker.name == name:
                return marker
        raise KeyError(f"no marker named {name!r}")


def _tuple3(values) -> Vec3:
    return vec3(values)


def _mat3(matrix) -> Mat3:
    return cast(Mat3, tuple(_tuple3(row) for row in np.asarray(matrix, dtype=float)))


def _skel_body(body, tmj: Tmj) -> SkelBody:
    if body.dynamic:
        return SkelBody(body.name, body.mass_kg, _tuple3(point_to_si(body.com_mm)),
                        _mat3(inertia_to_si(body.inertia_kg_mm2)), "cranium", JOINT_NAME,
                        "planar", _tuple3(point_to_si(tmj.two_dof.centre_mm)))
    return SkelBody(body.name, WELDED_BODY_MASS_KG, (0.0, 0.0, 0.0),
                    _mat3(np.eye(3) * WELDED_BODY_INERTIA_KG_M2), "world", f"{body.name}_weld", "weld")


def _skel_muscle(ported_muscle) -> SkelMuscle:
    muscle = ported_muscle.muscle
    ends = muscle.ends(JAW_BODY)
    return SkelMuscle(muscle.name, ends.fixed_body, _tuple3(point_to_si(ends.fixed_mm)),
                      _tuple3(point_to_si(ends.jaw_mm)), ported_muscle.millard)


def port_spec(ported: PortedModel) -> PortSpec:
    """The SI description of a ported model and its TMJ, converted once here."""
    model = ported.source
    if model.dynamic_body.name != JAW_BODY:
        raise ConversionError(f"the dynamic body must be named {JAW_BODY!r}")
    tmj = ported.tmj
    fixed_first = sorted(model.bodies, key=lambda b: b.dynamic)
    bodies = tuple(_skel_body(b, tmj) for b in fixed_first)
    markers = tuple(SkelMarker(m.name, m.body, _tuple3(point_to_si(m.position_mm)))
                    for b in bodies for m in model.markers if m.body == b.name)
    muscles = tuple(_skel_muscle(m) for m in ported.muscles)
    gravity = _tuple3(vector_to_si(model.gravity_mm_s2) * MM_TO_M)
    return PortSpec(model.name, bodies, markers, muscles, tmj, gravity)
