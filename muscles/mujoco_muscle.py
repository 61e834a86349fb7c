"""MuJoCo's built-in muscle, fitted per muscle to the ported rigid-tendon Millard muscle.

MuJoCo's ``muscle`` actuator (gain, bias and dynamics types ``muscle``) computes, on a tendon of
length L (m) and lengthening speed V (m/s),

    force = -F0 (a FL(l) FV(v) + fpmax FP(l)),   l = r0 + (L - LR0) / L0,   v = V / (L0 vmax),

with L0 = (LR1 - LR0) / (r1 - r0), FL a piecewise-quadratic bump that is 0 outside [lmin, lmax]
and 1 at l = 1, FV rising from 0 at v = -1 through 1 at v = 0 to ``fvmax``, and FP 0 up to l = 1,
quadratic to (1 + lmax) / 2 and linear beyond (MuJoCo's documentation and ``mju_muscleGain`` /
``mju_muscleBias``; :func:`mujoco_force_n` evaluates the same in numpy, and the tests check it
against MuJoCo's own functions). Its activation dynamics are OpenSim's first-order model with
the same time constants (``dynprm`` = the Millard activation and deactivation constants).

The curves differ from Millard's Bezier curves, MuJoCo's muscle has no pennation, and its
passive curve shares ``lmax`` with the active one, so each Millard muscle becomes two actuators on
its tendon, each with a length scale of its own: the active one (FL, FV; ``fpmax`` 0) fitted by
least squares to the Millard active tendon force (full activation minus passive) over the lengths
the two-DOF TMJ reaches and the speeds of a jaw run (seven numbers: F0, L0, the length offset,
lmin, lmax, vmax, fvmax), and the passive one (bias only) fitted to the Millard passive tendon
force in relative terms (its toe length, toe width and slope). :func:`fit_mujoco_muscle` returns both with
the fits' residuals; :func:`fit_affine_muscle` fits the alternative, a ``general`` actuator with
affine gain and bias (force = a (g0 + g1 L + g2 V) + b0 + b1 L + b2 V), so that the two options
can be compared.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from jawport.models.frames import MM_TO_M
from jawport.models.ported import MillardParameters
from jawport.models.types import vec3
from jawport.muscles.millard import millard_muscle, tendon_force_n

# MuJoCo's normalised operating range of a muscle (its default ``range``).
NORMALISED_RANGE = (0.75, 1.05)
# Fitted speeds: |V| up to this fraction of the muscle's maximal contraction speed, and at most
# that fraction of FITTED_VELOCITY_CAP optimal lengths a second (OpenSim's default maximal
# contraction velocity), the speeds of a jaw run: a muscle whose force-velocity is flat over them
# (porting method peck-law, 10,000 optimal lengths a second) is fitted where the jaw moves.
FITTED_SPEED_FRACTION = 0.15
FITTED_VELOCITY_CAP = 10.0
# MuJoCo's vmax (optimal lengths a second) fitted in [1, this, or three times the Millard one].
FITTED_VMAX_LIMIT = 30.0
LENGTH_SAMPLES = 41
SPEED_SAMPLES = 13
MIN_DENOMINATOR = 1e-15  # MuJoCo's mjMINVAL
# The active actuator has no bias, so its fpmax is never used; MuJoCo requires it positive.
UNUSED_FPMAX = 1.0
# The passive actuator's lmax (its quadratic toe then spans normalised lengths 1 to 2) and the
# force below which passive residuals count in absolute rather than relative terms.
PASSIVE_LMAX = 3.0
PASSIVE_WEIGHT_FLOOR = 1e-3


@dataclass(frozen=True)
class MujocoCurves:
    """One MuJoCo muscle actuator's ``gainprm`` (= ``biasprm``) and ``lengthrange``: the force scale
    F0 (N), the optimal length L0 (m), the length at normalised length 0 (m) and the curve shapes."""

    force_n: float
    optimal_length_m: float
    length_offset_m: float
    lmin: float = 0.5
    lmax: float = 1.6
    vmax: float = 10.0
    fpmax: float = 0.0
    fvmax: float = 1.4

    @property
    def lengthrange_m(self) -> tuple[float, float]:
        r0, r1 = NORMALISED_RANGE
        return (self.length_offset_m + r0 * self.optimal_length_m, self.length_offset_m + r1 * self.optimal_length_m)

    @property
    def gainprm(self) -> tuple[float, ...]:
        return (*NORMALISED_RANGE, self.force_n, 1.0, self.lmin, self.lmax, self.vmax, self.fpmax, self.fvmax)

    def normalised_length(self, length_m) -> np.ndarray:
        return (np.asarray(length_m, dtype=float) - self.length_offset_m) / self.optimal_length_m


@dataclass(frozen=True)
class MujocoMuscle:
    """A Millard muscle as two MuJoCo actuators on its tendon: ``active`` (dynamics, gain and bias
    types ``muscle``, passive part 0) and ``passive`` (bias type ``muscle`` only: MuJoCo's passive
    curve with a length scale of its own), with the fit's residuals (fractions of the maximal
    isometric force, over the fitted samples)."""

    active: MujocoCurves
    passive: MujocoCurves
    activation_time_constant_s: float
    deactivation_time_constant_s: float
    active_rms_error: float = 0.0
    active_max_error: float = 0.0
    passive_rms_error: float = 0.0
    passive_max_error: float = 0.0

    @property
    def dynprm(self) -> tuple[float, float, float]:
        return (self.activation_time_constant_s, self.deactivation_time_constant_s, 0.0)


def _length_curve(length, lmin, lmax):
    """MuJoCo's active force-length bump (4 quadratic pieces, maximum 1 at length 1)."""
    a, b = 0.5 * (lmin + 1.0), 0.5 * (1.0 + lmax)
    rising = 0.5 * ((length - lmin) / max(a - lmin, MIN_DENOMINATOR)) ** 2
    top_low = 1.0 - 0.5 * ((1.0 - length) / max(1.0 - a, MIN_DENOMINATOR)) ** 2
    top_high = 1.0 - 0.5 * ((length - 1.0) / max(b - 1.0, MIN_DENOMINATOR)) ** 2
    falling = 0.5 * ((lmax - length) / max(lmax - b, MIN_DENOMINATOR)) ** 2
    value = np.select([length <= a, length <= 1.0, length <= b], [rising, top_low, top_high], falling)
    return np.where((length >= lmin) & (length <= lmax), value, 0.0)


def _velocity_curve(speed, fvmax):
    """MuJoCo's force-velocity curve of the normalised lengthening speed."""
    y = fvmax - 1.0
    eccentric = fvmax - (y - speed) ** 2 / max(y, MIN_DENOMINATOR)
    return np.select([speed <= -1.0, speed <= 0.0, speed <= y], [0.0, (speed + 1.0) ** 2, eccentric], fvmax)


def _passive_curve(length, lmax):
    """MuJoCo's passive force: 0 to 1, quadratic to (1 + lmax) / 2, linear beyond."""
    b = 0.5 * (1.0 + lmax)
    width = max(b - 1.0, MIN_DENOMINATOR)
    return np.select([length <= 1.0, length <= b], [0.0, 0.5 * ((length - 1.0) / width) ** 2],
                     0.5 + (length - b) / width)


def active_force_n(curves: MujocoCurves, length_m, speed_m_s, activation) -> np.ndarray:
    """MuJoCo's muscle gain times activation (N, pulling positive): F0 a FL(l) FV(v)."""
    length = curves.normalised_length(length_m)
    speed = np.asarray(speed_m_s, dtype=float) / (curves.optimal_length_m * curves.vmax)
    shape = _length_curve(length, curves.lmin, curves.lmax) * _velocity_curve(speed, curves.fvmax)
    return curves.force_n * np.asarray(activation, dtype=float) * shape


def passive_force_n(curves: MujocoCurves, length_m) -> np.ndarray:
    """MuJoCo's muscle bias (N, pulling positive): F0 fpmax FP(l)."""
    return curves.force_n * curves.fpmax * _passive_curve(curves.normalised_length(length_m), curves.lmax)


def mujoco_force_n(muscle: MujocoMuscle, length_m, speed_m_s, activation) -> np.ndarray:
    """The pulling force (N) of both actuators of a muscle at tendon length, speed and activation."""
    return active_force_n(muscle.active, length_m, speed_m_s, activation) + passive_force_n(muscle.passive, length_m)


def millard_force_n(parameters: MillardParameters, length_m, speed_m_s, activation) -> np.ndarray:
    """The ported Millard muscle's tendon force (N) at SI lengths and speeds."""
    return np.asarray(tendon_force_n(millard_muscle(parameters), np.asarray(length_m) / MM_TO_M,
                                     np.asarray(speed_m_s) / MM_TO_M, activation), dtype=float)


def _grid(parameters: MillardParameters, length_span_m: tuple[float, float]):
    """Tendon lengths (m) and speeds (m/s) of the fit: the span with a margin, speeds up to
    :data:`FITTED_SPEED_FRACTION` of the maximal contraction speed."""
    low, high = length_span_m
    margin = 0.05 * (high - low)
    lengths = np.linspace(low - margin, high + margin, LENGTH_SAMPLES)
    velocity = min(parameters.max_contraction_velocity, FITTED_VELOCITY_CAP)
    top_speed = FITTED_SPEED_FRACTION * velocity * parameters.optimal_fiber_length_mm
    speeds = np.linspace(-top_speed, top_speed, SPEED_SAMPLES) * MM_TO_M
    return lengths, speeds


def _summary(residuals: np.ndarray) -> tuple[float, float]:
    return float(np.sqrt(np.mean(residuals**2))), float(np.max(np.abs(residuals)))


def fit_passive(parameters: MillardParameters, lengths_m: np.ndarray) -> tuple[MujocoCurves, np.ndarray]:
    """MuJoCo's passive curve closest to the Millard passive tendon force over ``lengths_m``.

    MuJoCo's passive force is 0 up to a toe length L1, quadratic over a toe width w, then linear
    with slope k; it is fitted in these three numbers (``lmax`` = 3 and L0 = w realise them:
    the quadratic part then spans normalised lengths 1 to 2). Residuals are weighted by
    1 / (|force| + :data:`PASSIVE_WEIGHT_FLOOR` of the maximal force), so that the small passive
    forces near rest (which set the passive gape against gravity) are fitted in relative terms."""
    target = millard_force_n(parameters, lengths_m, 0.0, 0.0)
    scale = parameters.max_isometric_force_n
    span = float(lengths_m[-1] - lengths_m[0])

    def curves(x) -> MujocoCurves:
        toe, width, slope = (float(v) for v in x)
        return MujocoCurves(scale, width, toe - width, lmax=PASSIVE_LMAX, fpmax=slope * width / scale)

    def residuals(x):
        return (passive_force_n(curves(x), lengths_m) - target) / (np.abs(target) + PASSIVE_WEIGHT_FLOOR * scale)

    loaded = np.flatnonzero(target > PASSIVE_WEIGHT_FLOOR * scale)
    toe = float(lengths_m[loaded[0]]) if len(loaded) else float(lengths_m[-1])
    slope = max(float(np.gradient(target, lengths_m)[-1]), 1e-6 * scale / span)
    start = (toe, 0.05 * span, slope)
    bounds = ((float(lengths_m[0]) - span, 1e-4 * span, 1e-9 * scale / span),
              (float(lengths_m[-1]) + span, 10.0 * span, 1e6 * scale / span))
    solution = least_squares(residuals, start, bounds=bounds, x_scale="jac")
    fitted = curves(solution.x)
    return fitted, (passive_force_n(fitted, lengths_m) - target) / scale


def fit_active(parameters: MillardParameters, lengths_m: np.ndarray, speeds_m_s: np.ndarray):
    """MuJoCo's active force-length-velocity closest to the Millard active tendon force (full
    activation minus passive) over the length and speed grid."""
    length_grid, speed_grid = (g.ravel() for g in np.meshgrid(lengths_m, speeds_m_s))
    target = (millard_force_n(parameters, length_grid, speed_grid, 1.0)
              - millard_force_n(parameters, length_grid, speed_grid, 0.0))
    scale = parameters.max_isometric_force_n
    optimal, slack = parameters.optimal_fiber_length_mm * MM_TO_M, parameters.tendon_slack_length_mm * MM_TO_M

    def curves(x) -> MujocoCurves:
        return MujocoCurves(float(x[0]), float(x[1]), float(x[2]), float(x[3]), float(x[4]), float(x[5]),
                            UNUSED_FPMAX, float(x[6]))

    def residuals(x):
        return (active_force_n(curves(x), length_grid, speed_grid, 1.0) - target) / scale

    start = (scale, optimal, slack, 0.5, 1.6, parameters.max_contraction_velocity, 1.4)
    lower = (0.5 * scale, 0.5 * optimal, 0.0, 0.05, 1.05, 1.0, 1.01)
    upper = (2.0 * scale, 2.0 * optimal, slack + optimal, 0.95, 3.0,
             max(FITTED_VMAX_LIMIT, 3.0 * parameters.max_contraction_velocity), 2.0)
    solution = least_squares(residuals, start, bounds=(lower, upper), x_scale="jac")
    return curves(solution.x), residuals(solution.x)


def fit_mujoco_muscle(parameters: MillardParameters, length_span_m: tuple[float, float]) -> MujocoMuscle:
    """The two MuJoCo actuators closest to the Millard muscle ``parameters`` over tendon lengths
    ``length_span_m`` (the TMJ's reach) and the speeds of a jaw run."""
    lengths, speeds = _grid(parameters, length_span_m)
    passive, passive_residuals = fit_passive(parameters, lengths)
    active, active_residuals = fit_active(parameters, lengths, speeds)
    return MujocoMuscle(active, passive, parameters.activation_time_constant_s,
                        parameters.deactivation_time_constant_s, *_summary(active_residuals),
                        *_summary(passive_residuals))


@dataclass(frozen=True)
class AffineMuscle:
    """A ``general`` actuator with affine gain and bias: force = a (g0 + g1 L + g2 V) + b0 + b1 L + b2 V."""

    gain: tuple[float, float, float]
    bias: tuple[float, float, float]
    active_rms_error: float
    active_max_error: float
    passive_rms_error: float
    passive_max_error: float


def fit_affine_muscle(parameters: MillardParameters, length_span_m: tuple[float, float]) -> AffineMuscle:
    """The affine actuator closest to the Millard muscle on the same grid (linear least squares
    on the passive force and on the active part; residuals in units of the maximal force)."""
    lengths, speeds = _grid(parameters, length_span_m)
    length_grid, speed_grid = (g.ravel() for g in np.meshgrid(lengths, speeds))
    scale = parameters.max_isometric_force_n
    columns = np.column_stack([np.ones_like(length_grid), length_grid, speed_grid])
    passive = millard_force_n(parameters, length_grid, speed_grid, 0.0)
    active = millard_force_n(parameters, length_grid, speed_grid, 1.0) - passive
    bias, *_ = np.linalg.lstsq(columns, passive, rcond=None)
    gain, *_ = np.linalg.lstsq(columns, active, rcond=None)
    return AffineMuscle(vec3(gain), vec3(bias),
                        *_summary((columns @ gain - active) / scale), *_summary((columns @ bias - passive) / scale))
