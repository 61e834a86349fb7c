"""The numbers the jaw FMU is built from, in SI, taken from a ported model.

Positions are ICP positions in the SI frame of :mod:`jawport.models.frames`, read from the ported
jaw's SI description (:class:`~jawport.porting.ported.port_spec.PortSpec`). What the FMU
fixes (masses, attachment points, curves) is :class:`JawConstants`; what an importer may set
is :class:`JawParameters`, its defaults: the muscles' Millard parameters, the coordinate laws,
the articular path (the cubic of :class:`~jawport.joints.two_dof.CubicPath` up to its length,
its end tangent beyond), the jaw damping (:class:`~jawport.joints.two_dof.JawDamping`, a force
on the velocity of one jaw point and a torque on the angular velocity), gravity, the point of
the external force, the integrator's substep limits and, with the two-DOF TMJ, the bite contact
(:class:`~jawport.joints.two_dof.BiteContact`: JawModel's bite planes as a stiff one-sided
contact of two bite points with their planes, :class:`BiteParameters`; stiffness 0, the contact
off, for a joint without it). The numbers that follow from the parameters (the fibre width, the shortest
fibre, the path's end, inverse time constants, the bite planes' unit normal, the saloon door's
leak compensation) are computed by the C code from the parameters at initialization, and
nowhere else.

The TMJ is the ported model's (:attr:`PortSpec.tmj <jawport.porting.ported.port_spec.PortSpec>`):
the two-DOF joint, or the saloon door in front of it (:class:`~jawport.joints.saloon.SaloonTmj`,
variants ``saloon`` and ``saloon-path``), whose pins, blend ramp width and path tilt axes
:class:`SaloonData` carries to the C code (SI) and whose lateral coordinate law is a parameter.
The saloon-door FMU has no bite contact: a saloon-door TMJ that carries one (``jawdemo``) is
refused.

The curves are the Millard2012 rigid-tendon curves of :mod:`jawport.muscles.millard` (one entry
per distinct curve), tabulated for the C code: each quintic Bezier segment of a curve is split
into equal pieces, and on each piece the quintic Hermite interpolant of millard.py's exact
value, slope and curvature at its two ends stands in for the curve. A segment gets
:data:`MIN_PIECES` pieces, doubled until the interpolant agrees with millard.py to
:data:`PIECE_TOLERANCE` at the quarter, middle and three-quarter point of every piece.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np

from jawport.ground.errors import ConversionError, ModelError
from jawport.joints.artisynth_tmj import bite_plane
from jawport.joints.kinds import visit
from jawport.joints.saloon import SaloonPin, SaloonTmj
from jawport.joints.two_dof import BiteContact, CoordinateForceLaw, CubicPath, TwoDofTmj
from jawport.models.frames import MM_TO_M, point_to_si, vector_to_si
from jawport.models.types import INCISOR, JAW_BODY, LEFT_CONDYLE, RIGHT_CONDYLE, TRACKED_MARKERS, vec3
from jawport.muscles.millard import SegmentedCurve, bezier_parameter, curve_value, millard_muscle
from jawport.porting.ported.port_spec import PortSpec, SkelMuscle
from jawport.porting.ported.tmj import BITE_MARKERS

MIN_PIECES = 16
MAX_PIECES = 4096
PIECE_TOLERANCE = 1e-12
# Coefficients c0..c5 in t of the quintic Hermite interpolant on [0, 1] from (y, h y', h^2 y'')
# at t = 0 and t = 1; rows: y0, m0, a0, y1, m1, a1.
_QUINTIC_HERMITE = np.array([
    [1.0, 0.0, 0.0, -10.0, 15.0, -6.0],
    [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],
    [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],
    [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
    [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],
    [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],
])
DEFAULT_INTERNAL_STEP_S = 1e-3
DEFAULT_MAX_SUBSTEPS = 100_000

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class CurveSegment:
    """One Bezier segment on [x_start, x_end] as equal pieces; coefficients c0..c5 in t per piece."""

    x_start: float
    x_end: float
    pieces: tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class CurveConstants:
    segments: tuple[CurveSegment, ...]
    x0: float
    x1: float
    y0: float
    y1: float
    dydx0: float
    dydx1: float


@dataclass(frozen=True)
class MuscleData:
    """What the FMU fixes of one muscle (C ``jm_muscle_data``): attachments, curves and the
    Millard constants that are not FMU parameters. Positions at ICP, SI."""

    name: str
    jaw_point_m: Vec3
    fixed_point_m: Vec3
    max_contraction_velocity: float
    fiber_damping: float
    minimum_activation: float
    maximum_pennation_angle_rad: float
    minimum_active_norm_fiber_length: float
    active_curve: int
    passive_curve: int
    velocity_curve: int


@dataclass(frozen=True)
class MuscleParameters:
    """The FMU parameters of one muscle, SI (C ``jm_muscle_parameters``, same member names)."""

    max_isometric_force: float
    optimal_fiber_length: float
    tendon_slack_length: float
    pennation_angle_at_optimal: float
    activation_time_constant: float
    deactivation_time_constant: float


@dataclass(frozen=True)
class LawParameters:
    """A CoordinateForceLaw in SI (rad or m; C ``jm_coordinate_law``, same member names)."""

    lower: float
    upper: float
    stiffness: float
    damping: float


@dataclass(frozen=True)
class BiteParameters:
    """The bite contact in SI (C ``jm_bite_contact``, same member names): a jaw point at ICP
    position p_i meets the plane through p_i of normal n with d_i = n . (x_i - p_i) and is pushed
    by F_i = stiffness max(-d_i, 0)^2 n (stiffness N/m^2; 0: no contact)."""

    stiffness: float
    normal: Vec3
    point: tuple[Vec3, Vec3]


@dataclass(frozen=True)
class JawParameters:
    """Every FMU parameter's default, SI (C ``jm_parameters``, same member names, so that one
    member path such as ``muscle[3].tendon_slack_length`` names a parameter in both).

    The articular path drops ((a s + b) s + c) s (``path_cubic`` = (a, b, c)) up to
    ``path_length`` and follows its end tangent beyond; the jaw damping is a force
    -translational_damping v(damping point) and a torque -rotational_damping omega; the
    external force acts at the jaw point whose ICP position is ``external_force_point``; ``bite``
    is the bite contact (two-DOF TMJ; None for the saloon door, whose C structure has none).
    """

    gravity: float
    translational_damping: float
    rotational_damping: float
    internal_step: float
    initial_activation: float
    max_substeps: float
    external_force_point: Vec3
    opening: LawParameters
    protrusion: LawParameters
    path_cubic: Vec3
    path_length: float
    muscle: tuple[MuscleParameters, ...]
    lateral: LawParameters | None = None  # the saloon door's lateral coordinate (rad); None: two-DOF TMJ
    bite: BiteParameters | None = None  # the two-DOF TMJ's bite contact; None: saloon door


@dataclass(frozen=True)
class PinData:
    """One pin of the saloon door (C ``jm_pin_data``, same member names), SI at ICP: a rotation
    about ``axis`` through ``pivot`` (a condyle point) by ``sign * ramp(sign * lateral)``; with the
    path tilt also a turn about ``tilt_axis`` that keeps ``other`` (the other condyle) on the
    articular path (both zero without the tilt)."""

    pivot: Vec3
    other: Vec3
    axis: Vec3
    tilt_axis: Vec3
    sign: float


@dataclass(frozen=True)
class SaloonData:
    """What the FMU fixes of the saloon-door TMJ (C ``jm_saloon_data``): the pins (left, right,
    in the order of the chain), the blend ramp's width (rad), whether the pins tilt
    (``saloon-path``), and the jaw's inertia components the two-DOF jaw does not need (kg m^2)."""

    pin: tuple[PinData, PinData]
    blend_width: float
    path_tilt: bool
    inertia_xx: float
    inertia_yy: float
    inertia_xy: float


@dataclass(frozen=True)
class JawConstants:
    """The fixed data of the jaw FMU (C ``jm_model_data``) and its parameters' defaults."""

    model_name: str
    mass_kg: float
    com_m: Vec3
    inertia_zz_kg_m2: float
    inertia_xz_kg_m2: float
    inertia_yz_kg_m2: float
    centre_m: Vec3
    damping_point_m: Vec3
    left_condyle_m: Vec3
    right_condyle_m: Vec3
    incisor_m: Vec3
    gravity_direction: Vec3
    muscles: tuple[MuscleData, ...]
    curves: tuple[CurveConstants, ...]
    parameters: JawParameters
    tmj_kind: str = "two-dof"
    saloon: SaloonData | None = None

    @property
    def muscle_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.muscles)


def _vec(values) -> Vec3:
    return vec3(np.ravel(values))


def _segment_derivatives(power_x: np.ndarray, power_y: np.ndarray, x: np.ndarray):
    """y, dy/dx and d2y/dx2 of one Bezier segment (power coefficients) at x inside it."""
    u = bezier_parameter(x, np.broadcast_to(power_x, x.shape + (6,)))
    powers = np.polynomial.polynomial
    xu, xuu = powers.polyval(u, powers.polyder(power_x)), powers.polyval(u, powers.polyder(power_x, 2))
    yu, yuu = powers.polyval(u, powers.polyder(power_y)), powers.polyval(u, powers.polyder(power_y, 2))
    return powers.polyval(u, power_y), yu / xu, (yuu * xu - yu * xuu) / xu**3


def _pieces(power_x: np.ndarray, power_y: np.ndarray, x_start: float, x_end: float, count: int) -> np.ndarray:
    """Quintic Hermite coefficients (count, 6) of the segment on ``count`` equal pieces."""
    knots = np.linspace(x_start, x_end, count + 1)
    h = (x_end - x_start) / count
    y, slope, curvature = _segment_derivatives(power_x, power_y, knots)
    ends = np.column_stack([y[:-1], h * slope[:-1], h * h * curvature[:-1],
                            y[1:], h * slope[1:], h * h * curvature[1:]])
    return ends @ _QUINTIC_HERMITE


def _piece_error(curve: SegmentedCurve, pieces: np.ndarray, x_start: float, x_end: float) -> float:
    t = np.array([0.25, 0.5, 0.75])
    x = x_start + (np.arange(pieces.shape[0])[:, None] + t) * (x_end - x_start) / pieces.shape[0]
    table = np.polynomial.polynomial.polyval(t, pieces.T, tensor=True)
    return float(np.max(np.abs(table - curve_value(curve, x))))


def _segment(curve: SegmentedCurve, index: int) -> CurveSegment:
    x_start, x_end = float(curve.control_x[index, 0]), float(curve.control_x[index, 5])
    count = MIN_PIECES
    pieces = _pieces(curve.power_x[index], curve.power_y[index], x_start, x_end, count)
    while _piece_error(curve, pieces, x_start, x_end) > PIECE_TOLERANCE and count < MAX_PIECES:
        count *= 2
        pieces = _pieces(curve.power_x[index], curve.power_y[index], x_start, x_end, count)
    return CurveSegment(x_start, x_end, tuple(_vec(row) for row in pieces))


def curve_constants(curve: SegmentedCurve) -> CurveConstants:
    """The C data of one (unbatched) segmented curve."""
    segments = tuple(_segment(curve, i) for i in range(curve.control_x.shape[0]))
    return CurveConstants(segments, float(curve.x_start), float(curve.x_end), float(curve.y_start),
                          float(curve.y_end), float(curve.slope_start), float(curve.slope_end))


def _law(law: CoordinateForceLaw, scale: float) -> LawParameters:
    """A law written for a coordinate in units u, for the coordinate in u * scale (SI)."""
    return LawParameters(law.lower * scale, law.upper * scale, law.stiffness / scale**2, law.damping / scale)


def path_cubic_si(path: CubicPath) -> Vec3:
    """The articular cubic's coefficients (a, b, c) for the travel and the drop in metres."""
    a, b, c = path.coefficients
    return (a / MM_TO_M**2, b / MM_TO_M, c)


def _curve_key(curve: SegmentedCurve) -> tuple:
    return tuple(np.asarray(getattr(curve, name), dtype=float).tobytes() for name in (
        "control_x", "control_y", "x_start", "x_end", "y_start", "y_end", "slope_start", "slope_end"))


def _curve_index(curve: SegmentedCurve, curves: dict[tuple, CurveConstants]) -> int:
    """Index of the curve among the distinct curves so far (tabulated once per distinct curve)."""
    key = _curve_key(curve)
    if key not in curves:
        curves[key] = curve_constants(curve)
    return list(curves).index(key)


def _muscle_data(muscle: SkelMuscle, curves: dict[tuple, CurveConstants]) -> MuscleData:
    millard = millard_muscle(muscle.millard)
    return MuscleData(
        muscle.name, _vec(muscle.jaw_point_m), _vec(muscle.fixed_point_m), muscle.millard.max_contraction_velocity,
        float(millard.fiber_damping), float(millard.minimum_activation), float(millard.maximum_pennation_rad),
        float(millard.min_norm_active_fiber_length), _curve_index(millard.active_curve, curves),
        _curve_index(millard.passive_curve, curves), _curve_index(millard.velocity_curve, curves))


def _muscle_parameters(muscle: SkelMuscle) -> MuscleParameters:
    p = muscle.millard
    return MuscleParameters(p.max_isometric_force_n, p.optimal_fiber_length_mm * MM_TO_M,
                            p.tendon_slack_length_mm * MM_TO_M, math.radians(p.pennation_deg),
                            p.activation_time_constant_s, p.deactivation_time_constant_s)


def _gravity_si(spec: PortSpec) -> tuple[float, Vec3]:
    """Magnitude (m/s^2) and direction of the model's gravity in the SI frame."""
    gravity = np.asarray(spec.gravity_m_s2, dtype=float)
    magnitude = float(np.linalg.norm(gravity))
    return magnitude, _vec(gravity / magnitude) if magnitude > 0 else (0.0, -1.0, 0.0)


def bite_parameters(contact: BiteContact) -> BiteParameters:
    """The bite contact in SI: its stiffness in N/m^2, normal and ICP points in the SI frame."""
    if len(contact.points_mm) != 2:
        raise ModelError(f"the FMU's bite contact has two points, the ported model's {len(contact.points_mm)} "
                         f"({', '.join(contact.names)})")
    points = cast(tuple[Vec3, Vec3], tuple(_vec(point_to_si(point)) for point in contact.points_mm))
    return BiteParameters(contact.stiffness_n_per_mm2 / MM_TO_M**2, _vec(vector_to_si(contact.normal)), points)


def switched_off_bite(spec: PortSpec) -> BiteParameters:
    """No bite contact (stiffness 0), its geometry ArtiSynth's bite planes at the bite markers
    (the origin where the model has none), for an importer to switch it on."""
    names = {m.name for m in spec.markers}
    points = cast(tuple[Vec3, Vec3], tuple(_vec(spec.marker(name).position_m) if name in names else (0.0, 0.0, 0.0)
                                           for name in BITE_MARKERS))
    normal = bite_plane("LBITE", BITE_MARKERS[0], (0.0, 0.0, 0.0)).normal
    return BiteParameters(0.0, _vec(vector_to_si(normal)), points)


@dataclass(frozen=True)
class _TmjParts:
    """What the FMU's constants hold of one TMJ kind: the two-DOF TMJ's bite contact (switched off
    without one), the saloon door's lateral law and pins."""

    bite: BiteParameters | None = None
    lateral: LawParameters | None = None
    saloon: SaloonData | None = None


@dataclass(frozen=True)
class _TmjPartsOf:
    """The :class:`_TmjParts` of ``spec``'s TMJ for a jaw of inertia ``inertia_kg_m2``; refuses the
    saloon door with a bite contact, which its C model does not carry."""

    spec: PortSpec
    inertia_kg_m2: np.ndarray

    def two_dof(self, tmj: TwoDofTmj) -> _TmjParts:
        contact = tmj.bite_contact
        return _TmjParts(bite=switched_off_bite(self.spec) if contact is None else bite_parameters(contact))

    def saloon(self, tmj: SaloonTmj) -> _TmjParts:
        if tmj.two_dof.bite_contact is not None:
            raise ConversionError(f"the {tmj.kind} FMU has no bite contact, which this conversion's TMJ carries "
                                  "(jawdemo's bite planes): build the FMU of a two-dof conversion")
        return _TmjParts(lateral=_law(tmj.lateral_law, 1.0), saloon=saloon_data(tmj, self.inertia_kg_m2))


def _parameters(spec: PortSpec, parts: _TmjParts, internal_step_s: float, max_substeps: int) -> JawParameters:
    """The defaults of the FMU parameters: the ported model's, the TMJ's and the integrator's."""
    tmj = spec.tmj.two_dof
    damping = tmj.jaw_damping
    first = millard_muscle(spec.muscles[0].millard) if spec.muscles else None
    return JawParameters(
        _gravity_si(spec)[0], float(damping.translational_n_s_per_m), float(damping.rotational_n_m_s_per_rad),
        internal_step_s, float(first.minimum_activation) if first else 0.0, float(max_substeps),
        _vec(spec.marker(INCISOR).position_m), _law(tmj.opening_law, 1.0),
        _law(tmj.protrusion_law, MM_TO_M), path_cubic_si(tmj.path), tmj.path.length_mm * MM_TO_M,
        tuple(_muscle_parameters(m) for m in spec.muscles), parts.lateral, parts.bite)


def _pin_data(pin: SaloonPin) -> PinData:
    none = (0.0, 0.0, 0.0)
    other = none if pin.tilt is None else _vec(point_to_si(pin.tilt.other_mm))
    tilt_axis = none if pin.tilt is None else _vec(vector_to_si(pin.tilt.tilt_axis))
    return PinData(_vec(point_to_si(pin.pivot_mm)), other, _vec(vector_to_si(pin.axis)), tilt_axis,
                   float(pin.coupling.sign))


def saloon_data(saloon: SaloonTmj, inertia_kg_m2) -> SaloonData:
    """The C data of a saloon-door TMJ (SI) for a jaw of inertia ``inertia_kg_m2`` (SI axes)."""
    inertia = np.asarray(inertia_kg_m2, dtype=float)
    return SaloonData((_pin_data(saloon.left), _pin_data(saloon.right)),
                      float(saloon.ramp.width_rad), saloon.tilts_along_path, float(inertia[0, 0]),
                      float(inertia[1, 1]), float(inertia[0, 1]))


def jaw_constants(spec: PortSpec, internal_step_s: float = DEFAULT_INTERNAL_STEP_S,
                  max_substeps: int = DEFAULT_MAX_SUBSTEPS) -> JawConstants:
    """The FMU constants of a ported jaw (its SI description) with its TMJ: two-DOF or saloon door."""
    jaw = next((b for b in spec.bodies if b.name == JAW_BODY), None)
    if jaw is None:
        raise ModelError(f"the ported model has no dynamic body named {JAW_BODY!r}")
    tmj = spec.tmj.two_dof
    inertia = np.asarray(jaw.inertia_kg_m2, dtype=float)
    parts = visit(spec.tmj, _TmjPartsOf(spec, inertia))
    markers = {name: _vec(spec.marker(name).position_m) for name in TRACKED_MARKERS}
    curves: dict[tuple, CurveConstants] = {}
    muscles = tuple(_muscle_data(m, curves) for m in spec.muscles)
    return JawConstants(
        spec.name, jaw.mass_kg, _vec(jaw.com_m), float(inertia[2, 2]), float(inertia[0, 2]),
        float(inertia[1, 2]), _vec(point_to_si(tmj.centre_mm)), _vec(point_to_si(tmj.jaw_damping.point_mm)),
        markers[LEFT_CONDYLE], markers[RIGHT_CONDYLE], markers[INCISOR], _gravity_si(spec)[1], muscles,
        tuple(curves.values()), _parameters(spec, parts, internal_step_s, max_substeps), spec.tmj.kind, parts.saloon)
