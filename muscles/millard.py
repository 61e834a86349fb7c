"""OpenSim 4.6's ``Millard2012EquilibriumMuscle`` with a rigid tendon, in numpy.

The three muscle curves are OpenSim's smooth segmented functions: chains of quintic Bezier
"corner" segments built from a few curve parameters, continued linearly outside their
domain. Evaluating a curve at x means finding the Bezier parameter u with x(u) = x in the
segment that holds x, then returning y(u). This module does that by a fixed procedure that C
code can repeat exactly:

1. segment: the last segment whose first control point is <= x (the first segment for
   smaller x); outside [x_start, x_end] the curve is the straight line of its end value and slope;
2. bracket: ``BISECTION_STEPS`` halvings of [0, 1] keeping x(lo) < x <= x(hi)
   (x(u) rises monotonically in every segment of these curves);
3. refine: ``NEWTON_STEPS`` Newton steps u <- clamp(u - (x(u) - x) / x'(u), 0, 1) from the
   bracket's midpoint (a step is skipped where x'(u) = 0).

Polynomials are evaluated in power form (Horner) from coefficients computed once per curve.
Every midpoint the halvings can visit is a grid point j / 2^BISECTION_STEPS, so each curve also
keeps x at those points (Horner, as the halvings evaluate it): where that table does not fall,
the bracket is read off it with one comparison, to the same bits as the halvings find it.

Muscle (rigid tendon), with L the musculotendon length and V its lengthening speed:
fibre width h = l_opt sin(phi_opt); fibre length l = sqrt(h^2 + (L - l_slack)^2), not below
the minimum fibre length; sin(phi) = h / l; fibre speed v = V cos(phi);
F_fibre = F_max (a f_L(l/l_opt) f_V(v/(l_opt v_max)) + f_PE(l/l_opt) + beta v/(l_opt v_max)),
not below 0; tendon force = F_fibre cos(phi). OpenSim applies the fibre damping beta
(its default 0.1) also with a rigid tendon, and for a rigid tendon it sets the active curve's
minimum value and the force-velocity slopes at v_max to 0.

Lengths are in mm, speeds in mm/s, forces in N, like :mod:`jawport.models.ported`; the curves
are dimensionless, so the same numbers hold in SI.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any, cast

import numpy as np

from jawport.models.ported import MillardParameters

EPS = float(np.finfo(float).eps)
ROOT_EPS = math.sqrt(EPS)
SIGNIFICANT_REAL = EPS ** 0.875
BISECTION_STEPS = 8
NEWTON_STEPS = 4
# OpenSim's default fiber_damping (jawport's MillardParameters default is 0, see there).
DEFAULT_FIBER_DAMPING = 0.1
MIN_NONZERO_DAMPING = 0.001
DEFAULT_MAXIMUM_PENNATION_RAD = math.acos(0.1)

# Power-basis coefficients (ascending powers of u) of the six quintic Bernstein polynomials.
_BERNSTEIN_TO_POWER = np.array([
    [1, -5, 10, -10, 5, -1],
    [0, 5, -20, 30, -20, 5],
    [0, 0, 10, -30, 30, -10],
    [0, 0, 0, 10, -20, 10],
    [0, 0, 0, 0, 5, -5],
    [0, 0, 0, 0, 0, 1],
], dtype=float)
_BERNSTEIN_TO_POWER.setflags(write=False)
# the exponents of a quintic's power terms after the constant, for its derivative
_POWERS = np.arange(1.0, 6.0)
_POWERS.setflags(write=False)
# the midpoints the bisection can visit
_BISECTION_GRID = np.arange(1, 2 ** BISECTION_STEPS) / 2 ** BISECTION_STEPS
_BISECTION_GRID.setflags(write=False)


# ---------------------------------------------------------------- curve parameters


@dataclass(frozen=True)
class ActiveForceLengthParameters:
    """OpenSim ``ActiveForceLengthCurve`` properties (defaults are OpenSim's)."""

    min_norm_active_fiber_length: float = 0.47 - 0.0259
    transition_norm_fiber_length: float = 0.73
    max_norm_active_fiber_length: float = 1.8123
    shallow_ascending_slope: float = 0.8616
    minimum_value: float = 0.1


@dataclass(frozen=True)
class FiberForceLengthParameters:
    """OpenSim ``FiberForceLengthCurve`` properties.

    When the three optional properties are None, OpenSim uses stiffness at one norm force
    2 / (e1 - e0), stiffness at low force 0.2 and curviness 0.75.
    """

    strain_at_zero_force: float = 0.0
    strain_at_one_norm_force: float = 0.7
    stiffness_at_low_force: float | None = None
    stiffness_at_one_norm_force: float | None = None
    curviness: float | None = None

    def resolved(self) -> tuple[float, float, float]:
        """(stiffness at low force, stiffness at one norm force, curviness) in use."""
        optional = (self.stiffness_at_low_force, self.stiffness_at_one_norm_force, self.curviness)
        if all(v is not None for v in optional):
            return cast(tuple[float, float, float], optional)
        if any(v is not None for v in optional):
            raise ValueError("stiffness_at_low_force, stiffness_at_one_norm_force and curviness "
                             "must all be set or all be None")
        return 0.2, 2.0 / (self.strain_at_one_norm_force - self.strain_at_zero_force), 0.75


@dataclass(frozen=True)
class ForceVelocityParameters:
    """OpenSim ``ForceVelocityCurve`` properties (defaults are OpenSim's)."""

    concentric_slope_at_vmax: float = 0.0
    concentric_slope_near_vmax: float = 0.25
    isometric_slope: float = 5.0
    eccentric_slope_at_vmax: float = 0.0
    eccentric_slope_near_vmax: float = 0.15
    max_eccentric_velocity_force_multiplier: float = 1.4
    concentric_curviness: float = 0.6
    eccentric_curviness: float = 0.9


# ---------------------------------------------------------------- segmented curves


@dataclass(frozen=True, eq=False)
class SegmentedCurve:
    """Quintic Bezier segments plus linear extension; arrays may carry a leading batch shape B.

    ``control_x`` and ``control_y`` have shape B + (segments, 6); the end values and slopes
    have shape B. ``power_x`` / ``power_y`` are the same segments as power-basis coefficients.
    """

    control_x: np.ndarray
    control_y: np.ndarray
    x_start: np.ndarray
    x_end: np.ndarray
    y_start: np.ndarray
    y_end: np.ndarray
    slope_start: np.ndarray
    slope_end: np.ndarray
    power_x: np.ndarray = field(init=False)
    power_y: np.ndarray = field(init=False)
    # x(u) at the halvings' grid points u = j / 2^BISECTION_STEPS, 0 < j < 2^BISECTION_STEPS: B + (segments, 2^n - 1)
    bracket_x: np.ndarray = field(init=False)
    bracket_rises: bool = field(init=False)

    def __post_init__(self):
        for name in ("control_x", "control_y", "x_start", "x_end", "y_start", "y_end",
                     "slope_start", "slope_end"):
            value = np.array(getattr(self, name), dtype=float)
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        for name, points in (("power_x", self.control_x), ("power_y", self.control_y)):
            coefficients = points @ _BERNSTEIN_TO_POWER
            coefficients.setflags(write=False)
            object.__setattr__(self, name, coefficients)
        table = _horner(self.power_x[..., None, :], _BISECTION_GRID)
        table.setflags(write=False)
        object.__setattr__(self, "bracket_x", table)
        object.__setattr__(self, "bracket_rises", bool(np.all(np.diff(table, axis=-1) >= 0.0)))

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return self.x_start.shape


def scale_curviness(curviness: float) -> float:
    """OpenSim maps a user curviness in [0, 1] to 0.1 + 0.8 * curviness."""
    return 0.1 + 0.8 * curviness


def corner_control_points(x0, y0, slope0, x1, y1, slope1, curviness):
    """Six control points (xs, ys) of the quintic Bezier corner from (x0, y0) to (x1, y1).

    The end tangents meet at the corner C; the inner points sit at ``curviness`` of the way
    from each end towards C, each doubled.
    """
    if abs(slope0 - slope1) > ROOT_EPS:
        xc = (y1 - y0 - x1 * slope1 + x0 * slope0) / (slope0 - slope1)
    else:
        xc = 0.5 * (x0 + x1)
    yc = (xc - x1) * slope1 + y1
    if not ((x1 - x0) ** 2 + (y1 - y0) ** 2 > max((xc - x0) ** 2 + (yc - y0) ** 2,
                                                   (xc - x1) ** 2 + (yc - y1) ** 2)):
        raise ValueError("the end tangents do not form a C-shaped corner")
    x0m, y0m = x0 + curviness * (xc - x0), y0 + curviness * (yc - y0)
    x1m, y1m = x1 + curviness * (xc - x1), y1 + curviness * (yc - y1)
    return (x0, x0m, x0m, x1m, x1m, x1), (y0, y0m, y0m, y1m, y1m, y1)


def _curve_through(knots: Sequence[tuple[float, float, float]], curviness, y_start, y_end, slope_start,
                   slope_end) -> SegmentedCurve:
    """Chain corners through knots [(x, y, slope), ...]."""
    segments = [corner_control_points(*a, *b, curviness) for a, b in zip(knots[:-1], knots[1:])]
    return SegmentedCurve(
        control_x=[s[0] for s in segments], control_y=[s[1] for s in segments],  # type: ignore[arg-type]  # __post_init__ makes these arrays
        x_start=knots[0][0], x_end=knots[-1][0], y_start=y_start, y_end=y_end,  # type: ignore[arg-type]  # as above
        slope_start=slope_start, slope_end=slope_end)


def active_force_length_curve(p: ActiveForceLengthParameters = ActiveForceLengthParameters()
                              ) -> SegmentedCurve:
    """OpenSim's ``createFiberActiveForceLengthCurve`` (optimal length 1, curviness 1)."""
    x0, x1, x2, x3 = (p.min_norm_active_fiber_length, p.transition_norm_fiber_length, 1.0,
                      p.max_norm_active_fiber_length)
    ylow, slope, c = p.minimum_value, p.shallow_ascending_slope, scale_curviness(1.0)
    x_delta = 0.05 * x2
    xs = x2 - x_delta
    y1 = 1.0 - slope * (xs - x1)
    slope01 = 1.25 * y1 / (x1 - x0)
    x23 = (x2 + x_delta) + 0.5 * (x3 - (x2 + x_delta))
    slope23 = -1.0 / ((x3 - x_delta) - (x2 + x_delta))
    knots = [(x0, ylow, 0.0), (x0 + 0.5 * (x1 - x0), 0.5 * y1, slope01),
             (x1 + 0.5 * (xs - x1), y1 + 0.5 * (1.0 - y1), slope), (x2, 1.0, 0.0),
             (x23, 0.5, slope23), (x3, ylow, 0.0)]
    return _curve_through(knots, c, ylow, ylow, 0.0, 0.0)


def fiber_force_length_curve(p: FiberForceLengthParameters = FiberForceLengthParameters()
                             ) -> SegmentedCurve:
    """OpenSim's ``createFiberForceLengthCurve``: toe from 1+e0 to a linear rise ending at 1+e1."""
    k_low, k_iso, curviness = p.resolved()
    x_zero, x_iso = 1.0 + p.strain_at_zero_force, 1.0 + p.strain_at_one_norm_force
    delta_x = min(0.1 / k_iso, 0.1 * (x_iso - x_zero))
    x_low = x_zero + delta_x
    y_low = k_low * (x_low - (x_zero + 0.5 * delta_x))
    knots = [(x_zero, 0.0, 0.0), (x_low, y_low, k_low), (x_iso, 1.0, k_iso)]
    return _curve_through(knots, scale_curviness(curviness), 0.0, 1.0, 0.0, k_iso)


def force_velocity_curve(p: ForceVelocityParameters = ForceVelocityParameters()) -> SegmentedCurve:
    """OpenSim's ``createFiberForceVelocityCurve`` over normalised fibre velocity [-1, 1]."""
    c_con, c_ecc = scale_curviness(p.concentric_curviness), scale_curviness(p.eccentric_curviness)
    fmax = p.max_eccentric_velocity_force_multiplier
    y_near_c = 0.5 * (p.concentric_slope_near_vmax + p.concentric_slope_at_vmax) * 0.1
    y_near_e = fmax - 0.5 * (p.eccentric_slope_near_vmax + p.eccentric_slope_at_vmax) * 0.1
    knots = [(-1.0, 0.0, p.concentric_slope_at_vmax), (-0.9, y_near_c, p.concentric_slope_near_vmax),
             (0.0, 1.0, p.isometric_slope), (0.9, y_near_e, p.eccentric_slope_near_vmax),
             (1.0, fmax, p.eccentric_slope_at_vmax)]
    concentric = _curve_through(knots[:3], c_con, 0, 0, 0, 0)
    eccentric = _curve_through(knots[2:], c_ecc, 0, 0, 0, 0)
    return SegmentedCurve(
        control_x=np.concatenate([concentric.control_x, eccentric.control_x]),
        control_y=np.concatenate([concentric.control_y, eccentric.control_y]),
        x_start=-1.0, x_end=1.0, y_start=0.0, y_end=fmax,  # type: ignore[arg-type]  # __post_init__ makes these arrays
        slope_start=p.concentric_slope_at_vmax, slope_end=p.eccentric_slope_at_vmax)  # type: ignore[arg-type]  # as above


def stack_curves(curves: Sequence[SegmentedCurve]) -> SegmentedCurve:
    """One curve whose batch shape gains a last axis over ``curves`` (batch shapes must agree).

    A curve with fewer segments than the others repeats its last segment: x there picks the
    copy, whose coefficients are the same, so every value keeps its bits.
    """
    segments = max(c.control_x.shape[-2] for c in curves)

    def padded(points: np.ndarray) -> np.ndarray:
        repeats = np.repeat(points[..., -1:, :], segments - points.shape[-2], axis=-2)
        return np.concatenate([points, repeats], axis=-2)

    def stacked(name: str) -> np.ndarray:
        return np.stack([getattr(c, name) for c in curves], axis=-1)

    return SegmentedCurve(
        np.stack([padded(c.control_x) for c in curves], axis=-3),
        np.stack([padded(c.control_y) for c in curves], axis=-3),
        *(stacked(n) for n in ("x_start", "x_end", "y_start", "y_end", "slope_start", "slope_end")))


# ---------------------------------------------------------------- curve evaluation


def _horner(coefficients: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Sum of coefficients[..., k] * u^k."""
    value = coefficients[..., -1]
    for k in range(coefficients.shape[-1] - 2, -1, -1):
        value = value * u + coefficients[..., k]
    return value


def _derivative_coefficients(coefficients: np.ndarray) -> np.ndarray:
    """The power coefficients of a quintic's derivative."""
    return coefficients[..., 1:] * _POWERS


def _segment_rows(curve: SegmentedCurve, x: np.ndarray):
    """Power coefficients (x and y, shape x.shape + (6,)) of the segment that holds each x, and
    that segment's bracket table (shape x.shape + (2^n - 1,)); x broadcasts against the batch."""
    starts = curve.control_x[..., 1:, 0]
    pick = np.sum(x[..., None] >= starts, axis=-1)
    segments = curve.control_x.shape[-2]
    batch = np.arange(math.prod(curve.batch_shape)).reshape(curve.batch_shape)
    flat = batch * segments + pick

    def row(table: np.ndarray) -> np.ndarray:
        return table.reshape(-1, table.shape[-1])[flat]

    return row(curve.power_x), row(curve.power_y), row(curve.bracket_x)


def bezier_parameter(x, power_x, bracket_x=None):
    """u in [0, 1] with x(u) = x: bisection then Newton, as the module docstring fixes;
    ``bracket_x``, x at the bisection's grid points where it does not fall, gives the bisection's
    bracket in one comparison."""
    x = np.asarray(x, dtype=float)
    if bracket_x is None:
        lo, hi = np.zeros_like(x), np.ones_like(x)
        for _ in range(BISECTION_STEPS):
            mid = 0.5 * (lo + hi)
            below = _horner(power_x, mid) < x
            lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
        u = 0.5 * (lo + hi)
    else:
        u = (np.sum(bracket_x < x[..., None], axis=-1) + 0.5) / 2 ** BISECTION_STEPS
    slope_coefficients = _derivative_coefficients(power_x)
    for _ in range(NEWTON_STEPS):
        dxdu = _horner(slope_coefficients, u)
        step = np.divide(_horner(power_x, u) - x, dxdu, out=np.zeros_like(u), where=dxdu != 0)
        u = np.clip(u - step, 0.0, 1.0)
    return u


def _inside_parameter(curve: SegmentedCurve, x: np.ndarray):
    """x broadcast against the curve's batch, and, at x clamped to the curve's domain, the Bezier
    parameter u and the power coefficients (x and y) of the segment that holds it."""
    x = np.broadcast_to(x, np.broadcast_shapes(x.shape, curve.batch_shape))
    inside_x = np.clip(x, curve.x_start, curve.x_end)
    px, py, bracket = _segment_rows(curve, inside_x)
    return x, bezier_parameter(inside_x, px, bracket if curve.bracket_rises else None), px, py


def _extended(curve: SegmentedCurve, x: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """``inside`` within the domain, the end lines of the curve outside it."""
    below = np.where(x < curve.x_start, curve.y_start + curve.slope_start * (x - curve.x_start), inside)
    return np.where(x > curve.x_end, curve.y_end + curve.slope_end * (x - curve.x_end), below)


def curve_value_and_slope(curve: SegmentedCurve, x) -> tuple[np.ndarray, np.ndarray]:
    """y and dy/dx; x broadcasts against the curve's batch shape."""
    x, u, px, py = _inside_parameter(curve, np.asarray(x, dtype=float))
    slope = _horner(_derivative_coefficients(py), u) / _horner(_derivative_coefficients(px), u)
    slope = np.where(x < curve.x_start, curve.slope_start, np.where(x > curve.x_end, curve.slope_end, slope))
    return _extended(curve, x, _horner(py, u)), slope


def curve_value(curve: SegmentedCurve, x) -> np.ndarray:
    """y; x broadcasts against the curve's batch shape (the y of :func:`curve_value_and_slope`)."""
    x, u, _, py = _inside_parameter(curve, np.asarray(x, dtype=float))
    return _extended(curve, x, _horner(py, u))


# ---------------------------------------------------------------- the muscle


@dataclass(frozen=True)
class MillardCurveParameters:
    """The three curves of one muscle, as written to OpenSim."""

    active: ActiveForceLengthParameters = ActiveForceLengthParameters()
    passive: FiberForceLengthParameters = FiberForceLengthParameters()
    velocity: ForceVelocityParameters = ForceVelocityParameters()

    def as_rigid_tendon(self) -> "MillardCurveParameters":
        """What OpenSim uses with a rigid tendon: active minimum 0, force-velocity end slopes 0."""
        velocity = replace(self.velocity, concentric_slope_at_vmax=0.0, eccentric_slope_at_vmax=0.0)
        return replace(self, active=replace(self.active, minimum_value=0.0), velocity=velocity)


def curve_parameters_for(parameters: MillardParameters) -> MillardCurveParameters:
    """OpenSim's default curves with the passive (and, where set, the active) curve properties of
    ``parameters``."""
    passive = FiberForceLengthParameters(parameters.passive_strain_at_zero_force,
                                         parameters.passive_strain_at_one_norm_force,
                                         parameters.passive_stiffness_at_low_force,
                                         parameters.passive_stiffness_at_one_norm_force,
                                         parameters.passive_curviness)
    if parameters.active_min_norm_fiber_length is None:
        return MillardCurveParameters(passive=passive)
    active = ActiveForceLengthParameters(
        parameters.active_min_norm_fiber_length, cast(float, parameters.active_transition_norm_fiber_length),
        cast(float, parameters.active_max_norm_fiber_length), cast(float, parameters.active_shallow_ascending_slope))
    return MillardCurveParameters(active=active, passive=passive)


@dataclass(frozen=True, eq=False)
class MillardMuscle:
    """One muscle, or several stacked (every field then has shape (muscles,)).

    Built by :func:`millard_muscle` or :func:`millard_muscles`. ``fiber_damping`` is the
    damping actually applied (0 when OpenSim's property is below 0.001).
    """

    max_isometric_force_n: np.ndarray
    optimal_fiber_length_mm: np.ndarray
    tendon_slack_length_mm: np.ndarray
    pennation_rad: np.ndarray
    max_contraction_velocity: np.ndarray
    fiber_damping: np.ndarray
    minimum_activation: np.ndarray
    maximum_pennation_rad: np.ndarray
    active_curve: SegmentedCurve
    passive_curve: SegmentedCurve
    velocity_curve: SegmentedCurve
    min_norm_active_fiber_length: np.ndarray
    # the three curves as one, its batch's last axis (active, passive, velocity): one evaluation a call
    force_curves: SegmentedCurve = field(init=False)

    def __post_init__(self):
        joined = stack_curves([self.active_curve, self.passive_curve, self.velocity_curve])
        object.__setattr__(self, "force_curves", joined)

    @property
    def fiber_width_mm(self) -> np.ndarray:
        """Constant width of the fixed-width pennation model: l_opt * sin(phi_opt)."""
        return self.optimal_fiber_length_mm * np.sin(self.pennation_rad)

    @property
    def pennation_min_fiber_length_mm(self) -> np.ndarray:
        """Shortest fibre of the pennation model (at the maximum pennation angle)."""
        with_angle = self.fiber_width_mm / np.sin(self.maximum_pennation_rad)
        return np.where(self.maximum_pennation_rad > SIGNIFICANT_REAL, with_angle,
                        0.01 * self.optimal_fiber_length_mm)

    @property
    def min_fiber_length_mm(self) -> np.ndarray:
        """The muscle's minimum fibre length: max of the active curve's start and the above."""
        active_min = self.min_norm_active_fiber_length * self.optimal_fiber_length_mm
        return np.maximum(SIGNIFICANT_REAL, np.maximum(active_min, self.pennation_min_fiber_length_mm))


def _applied_damping(fiber_damping: float) -> float:
    return fiber_damping if fiber_damping >= MIN_NONZERO_DAMPING else 0.0


def millard_muscle(parameters: MillardParameters, fiber_damping: float | None = None,
                   curves: MillardCurveParameters | None = None) -> MillardMuscle:
    """The rigid-tendon muscle OpenSim builds from ``parameters`` (curves default to OpenSim's).

    ``fiber_damping`` overrides ``parameters.fiber_damping`` when given.
    """
    fiber_damping = parameters.fiber_damping if fiber_damping is None else fiber_damping
    curves = (curves or curve_parameters_for(parameters)).as_rigid_tendon()
    return MillardMuscle(
        max_isometric_force_n=np.asarray(parameters.max_isometric_force_n, dtype=float),
        optimal_fiber_length_mm=np.asarray(parameters.optimal_fiber_length_mm, dtype=float),
        tendon_slack_length_mm=np.asarray(parameters.tendon_slack_length_mm, dtype=float),
        pennation_rad=np.asarray(math.radians(parameters.pennation_deg)),
        max_contraction_velocity=np.asarray(parameters.max_contraction_velocity, dtype=float),
        fiber_damping=np.asarray(_applied_damping(fiber_damping)),
        minimum_activation=np.asarray(min(max(parameters.minimum_activation, 0.0), 1.0)),
        maximum_pennation_rad=np.asarray(DEFAULT_MAXIMUM_PENNATION_RAD),
        active_curve=active_force_length_curve(curves.active),
        passive_curve=fiber_force_length_curve(curves.passive),
        velocity_curve=force_velocity_curve(curves.velocity),
        min_norm_active_fiber_length=np.asarray(curves.active.min_norm_active_fiber_length))


def millard_muscles(parameters: Sequence[MillardParameters],
                    fiber_damping: float | None = None) -> MillardMuscle:
    """Several muscles stacked for one vectorised call per time step."""
    singles = [millard_muscle(p, fiber_damping) for p in parameters]
    arrays: dict[str, Any] = {f.name: np.stack([getattr(m, f.name) for m in singles])
              for f in fields(MillardMuscle) if f.init and not f.name.endswith("_curve")}
    curves: dict[str, Any] = {name: stack_curves([getattr(m, name) for m in singles])
              for name in ("active_curve", "passive_curve", "velocity_curve")}
    return MillardMuscle(**arrays, **curves)


@dataclass(frozen=True, eq=False)
class FiberState:
    """Rigid-tendon fibre kinematics (arrays, mm and mm/s)."""

    fiber_length_mm: np.ndarray
    norm_fiber_length: np.ndarray
    cos_pennation: np.ndarray
    fiber_velocity_mm_s: np.ndarray
    norm_fiber_velocity: np.ndarray
    clamped: np.ndarray


def fiber_length_mm(muscle: MillardMuscle, length_mm) -> np.ndarray:
    """Fibre length from the musculotendon length (tendon at its slack length)."""
    along_tendon = np.asarray(length_mm, dtype=float) - muscle.tendon_slack_length_mm
    pen_min = muscle.pennation_min_fiber_length_mm
    min_along = pen_min * np.cos(muscle.maximum_pennation_rad)
    length = np.where(along_tendon >= min_along,
                      np.sqrt(muscle.fiber_width_mm ** 2 + along_tendon ** 2), pen_min)
    return np.maximum(length, muscle.min_fiber_length_mm)


def cos_pennation(muscle: MillardMuscle, fiber_length) -> np.ndarray:
    """cos(phi) of the fixed-width model, phi limited to the maximum pennation angle."""
    pen_min = muscle.pennation_min_fiber_length_mm
    safe_length = np.maximum(fiber_length, SIGNIFICANT_REAL)
    sin_phi = np.minimum(muscle.fiber_width_mm / safe_length, np.sin(muscle.maximum_pennation_rad))
    sin_phi = np.where(fiber_length > pen_min, sin_phi, np.sin(muscle.maximum_pennation_rad))
    return np.where(muscle.pennation_rad > EPS, np.sqrt(1.0 - sin_phi ** 2), 1.0)


def fiber_state(muscle: MillardMuscle, length_mm, lengthening_speed_mm_s) -> FiberState:
    """Fibre length, pennation, speed and OpenSim's clamped flag at a musculotendon state."""
    length = np.asarray(length_mm, dtype=float)
    fiber = fiber_length_mm(muscle, length)
    cos_phi = cos_pennation(muscle, fiber)
    tendon_short = length - fiber * cos_phi < muscle.tendon_slack_length_mm - SIGNIFICANT_REAL
    velocity = np.where(tendon_short, 0.0, np.asarray(lengthening_speed_mm_s, dtype=float) * cos_phi)
    min_fiber = muscle.min_fiber_length_mm
    clamped = ((fiber <= min_fiber) & (velocity <= 0)) | (fiber < min_fiber)
    velocity = np.where(clamped, 0.0, velocity)
    norm_velocity = velocity / (muscle.optimal_fiber_length_mm * muscle.max_contraction_velocity)
    return FiberState(fiber, fiber / muscle.optimal_fiber_length_mm, cos_phi, velocity,
                      norm_velocity, clamped)


@dataclass(frozen=True, eq=False)
class MillardForces:
    """Force parts along the fibre (N) and the tendon force along the path (N, tension > 0)."""

    active_n: np.ndarray
    passive_elastic_n: np.ndarray
    damping_n: np.ndarray
    fiber_n: np.ndarray
    tendon_n: np.ndarray


def muscle_forces(muscle: MillardMuscle, length_mm, lengthening_speed_mm_s, activation) -> MillardForces:
    """All force parts at (length, lengthening speed, activation); arrays broadcast (the curves
    are evaluated once however many activations broadcast against the state)."""
    state = fiber_state(muscle, length_mm, lengthening_speed_mm_s)
    a = np.clip(np.asarray(activation, dtype=float), muscle.minimum_activation, 1.0)
    length, velocity = np.broadcast_arrays(state.norm_fiber_length, state.norm_fiber_velocity)
    fal, fpe, fv = np.moveaxis(curve_value(muscle.force_curves, np.stack([length, length, velocity], axis=-1)), -1, 0)
    fv = np.where(state.clamped, 1.0, fv)
    fmax = muscle.max_isometric_force_n
    active = np.where(state.clamped, 0.0, fmax * a * fal * fv)
    elastic = np.where(state.clamped, 0.0, fmax * fpe)
    damping = np.where(state.clamped, 0.0, fmax * muscle.fiber_damping * velocity)
    fiber = np.maximum(active + elastic + damping, 0.0)
    return MillardForces(active, elastic, damping, fiber, fiber * state.cos_pennation)


def tendon_force_n(muscle: MillardMuscle, length_mm, lengthening_speed_mm_s, activation) -> np.ndarray:
    """Tension along the path (N) of the rigid-tendon muscle."""
    return muscle_forces(muscle, length_mm, lengthening_speed_mm_s, activation).tendon_n


def activation_derivative(excitation, activation, activation_time_constant_s: float = 0.01,
                          deactivation_time_constant_s: float = 0.04,
                          minimum_activation: float = 0.0) -> np.ndarray:
    """da/dt of OpenSim's ``MuscleFirstOrderActivationDynamicModel`` (1/s).

    a is first clamped to [minimum, 1]; tau = tau_act (0.5 + 1.5 a) when u > a, else
    tau_deact / (0.5 + 1.5 a); da/dt = (u - a) / tau.
    """
    a = np.clip(np.asarray(activation, dtype=float), minimum_activation, 1.0)
    u = np.asarray(excitation, dtype=float)
    scale = 0.5 + 1.5 * a
    tau = np.where(u > a, activation_time_constant_s * scale, deactivation_time_constant_s / scale)
    return (u - a) / tau


def activation_derivative_for(parameters: MillardParameters, excitation, activation) -> np.ndarray:
    """:func:`activation_derivative` with the time constants of ``parameters``."""
    return activation_derivative(excitation, activation, parameters.activation_time_constant_s,
                                 parameters.deactivation_time_constant_s,
                                 parameters.minimum_activation)


def _mean_fraction(activation, rising: bool, activation_time_constant_s, deactivation_time_constant_s,
                   step_s: float) -> np.ndarray:
    """phi = tau / h (1 - exp(-h / tau)): the start activation's share of the mean over a step at
    constant excitation (a(s) = u + (a0 - u) exp(-s / tau), mean u + (a0 - u) phi), with the
    time constant of :func:`activation_derivative` frozen at the step's start."""
    scale = 0.5 + 1.5 * activation
    tau = np.where(rising, np.asarray(activation_time_constant_s) * scale,
                   np.asarray(deactivation_time_constant_s) / scale)
    return tau / step_s * -np.expm1(-step_s / tau)


def mean_activation_range(activation, activation_time_constant_s, deactivation_time_constant_s,
                          minimum_activation, step_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The lowest and highest mean activation over a step of ``step_s`` from ``activation``: those of
    excitations 0 and 1 held over the step, by the rule :func:`excitation_for_mean_activation`
    inverts."""
    a = np.clip(np.asarray(activation, dtype=float), minimum_activation, 1.0)
    falling = _mean_fraction(a, False, activation_time_constant_s, deactivation_time_constant_s, step_s)
    rising = _mean_fraction(a, True, activation_time_constant_s, deactivation_time_constant_s, step_s)
    return a * falling, 1.0 - (1.0 - a) * rising


def excitation_for_mean_activation(target, activation, activation_time_constant_s, deactivation_time_constant_s,
                                   minimum_activation, step_s: float) -> np.ndarray:
    """The constant excitation over a step of ``step_s`` whose mean activation over the step is
    ``target`` (:func:`_mean_fraction`); within [0, 1]."""
    a = np.clip(np.asarray(activation, dtype=float), minimum_activation, 1.0)
    wanted = np.asarray(target, dtype=float)
    phi = _mean_fraction(a, wanted > a, activation_time_constant_s, deactivation_time_constant_s, step_s)
    return np.clip((wanted - a * phi) / (1.0 - phi), 0.0, 1.0)

