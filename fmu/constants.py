"""The numbers the jaw FMU is built from, in SI, taken from a ported model.

Positions are ICP positions in the SI frame of :mod:`jawport.models.frames`; the articular
path is the cubic of :class:`~jawport.joints.two_dof.CubicPath` up to ``path_length_m`` and its
end tangent beyond; the jaw damping is :class:`~jawport.joints.two_dof.JawDamping` (a force on
the velocity of one jaw point, a torque on the angular velocity); the curves are
the Millard2012 rigid-tendon curves of :mod:`jawport.muscles.millard` (one entry per distinct
curve), tabulated for the C code: each quintic Bezier segment of a curve is split into
equal pieces, and on each piece the quintic Hermite interpolant of millard.py's exact value,
slope and curvature at its two ends stands in for the curve. A segment gets
:data:`MIN_PIECES` pieces, doubled until the interpolant agrees with millard.py to
:data:`PIECE_TOLERANCE` at the quarter, middle and three-quarter point of every piece.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jawport.errors import ModelError
from jawport.joints.two_dof import CoordinateForceLaw, CubicPath
from jawport.muscles.millard import SegmentedCurve, bezier_parameter, curve_value, millard_muscle
from jawport.models.types import INCISOR, JAW_BODY, LEFT_CONDYLE, RIGHT_CONDYLE, TRACKED_MARKERS
from jawport.porting.port_spec import PortSpec, SkelMuscle
from jawport.models.frames import MM_TO_M, point_to_si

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
class MuscleConstants:
    name: str
    jaw_point_m: Vec3
    fixed_point_m: Vec3
    max_isometric_force_n: float
    optimal_fiber_length_m: float
    tendon_slack_length_m: float
    parallelogram_height_m: float
    minimum_fiber_length_m: float
    minimum_fiber_length_along_tendon_m: float
    max_contraction_velocity: float
    fiber_damping: float
    activation_time_constant_s: float
    deactivation_time_constant_s: float
    minimum_activation: float
    active_curve: int
    passive_curve: int
    velocity_curve: int


@dataclass(frozen=True)
class LawConstants:
    """A CoordinateForceLaw in SI (rad or m)."""

    lower: float
    upper: float
    stiffness: float
    damping: float


@dataclass(frozen=True)
class PathConstants:
    """The articular path in SI: drop = ((a s + b) s + c) s up to length_m, then the end tangent."""

    cubic: Vec3
    length_m: float
    end_drop_m: float
    end_slope: float


@dataclass(frozen=True)
class DampingConstants:
    """ArtiSynth's frame damping of the jaw: F = -translational v(point_m), T = -rotational omega."""

    point_m: Vec3
    translational_n_s_per_m: float
    rotational_n_m_s_per_rad: float


@dataclass(frozen=True)
class JawConstants:
    model_name: str
    mass_kg: float
    com_m: Vec3
    inertia_zz_kg_m2: float
    inertia_xz_kg_m2: float
    inertia_yz_kg_m2: float
    centre_m: Vec3
    path: PathConstants
    damping: DampingConstants
    left_condyle_m: Vec3
    right_condyle_m: Vec3
    incisor_m: Vec3
    gravity_direction: Vec3
    gravity_m_s2: float
    internal_step_s: float
    initial_activation: float
    opening: LawConstants
    protrusion: LawConstants
    muscles: tuple[MuscleConstants, ...]
    curves: tuple[CurveConstants, ...]

    @property
    def muscle_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.muscles)


def _vec(values) -> Vec3:
    return tuple(float(v) for v in np.ravel(values))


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
    ends = np.column_stack([y[:-1], h * slope[:-1], h * h * curvature[:-1], y[1:], h * slope[1:], h * h * curvature[1:]])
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


def _law(law: CoordinateForceLaw, scale: float) -> LawConstants:
    """A law written for a coordinate in units u, for the coordinate in u * scale (SI)."""
    return LawConstants(law.lower * scale, law.upper * scale, law.stiffness / scale**2, law.damping / scale)


def path_constants(path: CubicPath) -> PathConstants:
    """The articular path in metres (the cubic's coefficients rescaled, its end in metres)."""
    a, b, c = path.coefficients
    end = float(path.length_mm)
    end_drop_mm, end_slope = ((a * end + b) * end + c) * end, (3 * a * end + 2 * b) * end + c
    return PathConstants((a / MM_TO_M**2, b / MM_TO_M, c), end * MM_TO_M, end_drop_mm * MM_TO_M, end_slope)


def _curve_key(curve: SegmentedCurve) -> tuple:
    return tuple(np.asarray(getattr(curve, name), dtype=float).tobytes() for name in (
        "control_x", "control_y", "x_start", "x_end", "y_start", "y_end", "slope_start", "slope_end"))


def _curve_index(curve: SegmentedCurve, curves: dict[tuple, CurveConstants]) -> int:
    """Index of the curve among the distinct curves so far (tabulated once per distinct curve)."""
    key = _curve_key(curve)
    if key not in curves:
        curves[key] = curve_constants(curve)
    return list(curves).index(key)


def _muscle(muscle: SkelMuscle, curves: dict[tuple, CurveConstants]) -> MuscleConstants:
    millard = millard_muscle(muscle.millard)
    p = muscle.millard
    jaw_point, fixed_point = _vec(muscle.jaw_point_m), _vec(muscle.fixed_point_m)
    pen_min_m = float(millard.pennation_min_fiber_length_mm) * MM_TO_M
    return MuscleConstants(
        muscle.name, jaw_point, fixed_point, p.max_isometric_force_n, p.optimal_fiber_length_mm * MM_TO_M,
        p.tendon_slack_length_mm * MM_TO_M, float(millard.fiber_width_mm) * MM_TO_M,
        float(millard.min_fiber_length_mm) * MM_TO_M, pen_min_m * math.cos(float(millard.maximum_pennation_rad)),
        p.max_contraction_velocity, float(millard.fiber_damping), p.activation_time_constant_s,
        p.deactivation_time_constant_s, float(millard.minimum_activation),
        _curve_index(millard.active_curve, curves), _curve_index(millard.passive_curve, curves),
        _curve_index(millard.velocity_curve, curves))


def jaw_constants(spec: PortSpec, internal_step_s: float = DEFAULT_INTERNAL_STEP_S) -> JawConstants:
    """The FMU constants of a ported jaw (SI description) with the two-DOF TMJ."""
    if spec.tmj.kind != "two-dof":
        raise ModelError(f"the FMU generator realises the two-DOF TMJ only, not {spec.tmj.kind!r}")
    jaw = next((b for b in spec.bodies if b.name == JAW_BODY), None)
    if jaw is None:
        raise ModelError(f"the ported model has no dynamic body named {JAW_BODY!r}")
    tmj = spec.tmj
    inertia = np.asarray(jaw.inertia_kg_m2, dtype=float)
    damping = tmj.jaw_damping
    gravity = np.asarray(spec.gravity_m_s2, dtype=float)
    magnitude = float(np.linalg.norm(gravity))
    curves: dict[tuple, CurveConstants] = {}
    muscles = tuple(_muscle(m, curves) for m in spec.muscles)
    markers = {name: _vec(spec.marker(name).position_m) for name in TRACKED_MARKERS}
    return JawConstants(
        spec.name, jaw.mass_kg, _vec(jaw.com_m), float(inertia[2, 2]), float(inertia[0, 2]),
        float(inertia[1, 2]), _vec(point_to_si(tmj.centre_mm)), path_constants(tmj.path),
        DampingConstants(_vec(point_to_si(damping.point_mm)), float(damping.translational_n_s_per_m),
                         float(damping.rotational_n_m_s_per_rad)),
        markers[LEFT_CONDYLE], markers[RIGHT_CONDYLE], markers[INCISOR],
        _vec(gravity / magnitude) if magnitude > 0 else (0.0, -1.0, 0.0), magnitude, internal_step_s,
        muscles[0].minimum_activation if muscles else 0.0, _law(tmj.opening_law, 1.0),
        _law(tmj.protrusion_law, MM_TO_M), muscles, tuple(curves.values()))
