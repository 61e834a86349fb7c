"""Peck (ArtiSynth) to Millard (OpenSim) muscle parameters by fitting force-length behaviour.

The second porting method: per muscle, least squares (scipy) over the muscle's lengths in the
jaw's range of motion (the two-DOF TMJ's opening x protrusion range) chooses the Millard
optimal fibre length, tendon slack length and the passive ``FiberForceLengthCurve``'s
properties, so that the rigid-tendon Millard tension at full activation (active part) and at
zero activation (passive part), both isometric, matches the Peck muscle's. Maximum force and
pennation stay those of the source muscle.

Passive curve: by default the fit sets all five properties OpenSim exposes (strain at zero
force, strain at one norm force, stiffness at low force, stiffness at one norm force,
curviness); with ``fit_passive_stiffness=False`` only the two strains, and OpenSim derives the
rest (stiffness 0.2 and 2 / (e1 - e0), curviness 0.75). The strains alone cannot follow Peck's
soft 1.5 % ramp: that curve's stiffness after the toe is at least 0.2 F_max per unit strain.

Residuals: active difference / F_max at every length, and passive difference /
(passive_fraction * F_max) times ``PASSIVE_WEIGHT`` (so that the small passive force is fitted
too) at the lengths up to Peck's max length only. Above it Peck's passive force stays constant,
a shape no Millard passive curve (stiffening with length) can follow; fitting those lengths
too pulled the fitted curve below Peck's linear ramp where the jaw works (passive opening and
incisor loads: 30-40 % low for the masseter and medial pterygoid in the passive-stiffness run).
The reported figure, the force-length RMS error / max force, is
sqrt((rms_active^2 + rms_passive^2) / 2) / F_max over all lengths.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from jawport.ground.errors import ModelError
from jawport.models.ported import DeGrooteParameters, MillardParameters, PortedModel, PortedMuscle
from jawport.models.types import JawModel, Muscle
from jawport.muscles import millard
from jawport.muscles.millard import ActiveForceLengthParameters
from jawport.muscles.peck import peck_active_factor, peck_passive_factor
from jawport.porting.ported.tmj import Tmj, two_dof_tmj_of

METHOD = "fit"
OPENING_SAMPLES = 9
PROTRUSION_SAMPLES = 5
PASSIVE_WEIGHT = 0.3
# Strain at one norm force e1 (where the passive force would reach F_max) and span e1 - e0,
# keyed by ``fit_passive_stiffness``. Peck's passive force never exceeds passive_fraction *
# F_max (1.5 %), so e1 only shapes the curve's soft toe over the range of motion, and a low
# bound on e1 forces a toe that cannot follow Peck's linear ramp (passive-stiffness incisor
# RMSE vs the replica: 2.10 mm with e1 <= 1.5, 0.168 mm with e1 <= 3, 0.120 mm with e1 <= 4.5,
# 0.121 mm with e1 <= 10 or 30: the fitted tensions stop changing). The span stays below 5 so
# that OpenSim's default stiffness at low force, 0.2, is below 1 / (e1 - e0) whatever order a
# FiberForceLengthCurve's setters are called in; with OpenSim's derived stiffnesses (strains
# only) the former, narrower bounds stay.
STRAIN_AT_ONE_BOUNDS = {True: (0.1, 4.5), False: (0.1, 1.5)}
STRAIN_SPAN_BOUNDS = {True: (0.05, 4.9), False: (0.05, 2.0)}
SLACK_BOUNDS = (0.01, 0.9)  # fractions of the rest length
FIBER_BOUNDS = (0.05, 3.0)  # fractions of the rest length
START_SPANS = (0.7, 1.5)
# With fitted stiffness: stiffness at low force and at one norm force as multiples of
# 1 / (e1 - e0) (OpenSim needs them below and above 1 / (e1 - e0)), then curviness.
LOW_STIFFNESS_BOUNDS = (0.01, 0.95)
ISO_STIFFNESS_BOUNDS = (1.1, 100.0)
# A fitted ActiveForceLengthCurve (rigid tendon, minimum value 0): the transition length x1, the
# minimum length as a fraction of it, the maximum length x3 and the shallow slope as a fraction of
# the steepest (_steepest_slope). OpenSim needs 0 <= x0 < x1 < 1 < x3 and 0 <= slope < 1 / (1 - x1);
# x1 stays below the plateau's start, 0.95.
ACTIVE_BOUNDS = ((0.5, 0.93), (0.3, 0.95), (1.1, 2.5), (0.0, 0.95))
# The tension (N) a parameter set stands for whose active curve OpenSim cannot draw.
INVALID_CURVE_TENSION = 1e6


@dataclass(frozen=True)
class ForceLengthError:
    """How far a Millard muscle's isometric tension is from the Peck muscle's (N and fractions)."""

    muscle: str
    max_force_n: float
    active_rms_n: float
    passive_rms_n: float

    @property
    def rms_fraction(self) -> float:
        """Force-length RMS error / max force (active and passive samples together)."""
        return math.sqrt((self.active_rms_n ** 2 + self.passive_rms_n ** 2) / 2) / self.max_force_n

    @property
    def active_rms_fraction(self) -> float:
        return self.active_rms_n / self.max_force_n

    @property
    def passive_rms_fraction(self) -> float:
        return self.passive_rms_n / self.max_force_n


@dataclass(frozen=True)
class FitReportRow:
    """One muscle: length range, fitted parameters and both methods' errors."""

    muscle: str
    min_length_mm: float
    max_length_mm: float
    fitted: MillardParameters
    fit_error: ForceLengthError
    thesis_error: ForceLengthError


def muscle_lengths_mm(model: JawModel, tmj: Tmj | None = None,
                      opening_samples: int = OPENING_SAMPLES,
                      protrusion_samples: int = PROTRUSION_SAMPLES) -> dict[str, np.ndarray]:
    """Each muscle's length at every pose of an opening x protrusion grid over the TMJ range."""
    tmj = (tmj or two_dof_tmj_of(model)).two_dof
    ends = [m.ends(model.dynamic_body.name) for m in model.muscles]
    jaw_points, fixed_points = np.array([e.jaw_mm for e in ends]), np.array([e.fixed_mm for e in ends])
    openings = np.linspace(*tmj.opening_range_rad, opening_samples)
    protrusions = np.linspace(*tmj.protrusion_range_mm, protrusion_samples)
    lengths = [np.linalg.norm(tmj.move_points(jaw_points, opening, protrusion) - fixed_points, axis=1)
               for opening in openings for protrusion in protrusions]
    table = np.array(lengths).T
    return {m.name: table[k] for k, m in enumerate(model.muscles)}


def peck_tension_n(muscle: Muscle, lengths_mm) -> tuple[np.ndarray, np.ndarray]:
    """(active at full excitation, passive) isometric tension of the Peck muscle."""
    p = muscle.peck
    active = p.max_force_n * peck_active_factor(lengths_mm, p)
    passive = p.max_force_n * p.passive_fraction * peck_passive_factor(lengths_mm, p)
    return active, passive


def millard_tension_n(parameters: MillardParameters, lengths_mm) -> tuple[np.ndarray, np.ndarray]:
    """(active at full activation, passive) isometric tension along the path, rigid tendon."""
    muscle = millard.millard_muscle(parameters)
    forces = millard.muscle_forces(muscle, lengths_mm, 0.0, 1.0)
    state = millard.fiber_state(muscle, lengths_mm, 0.0)
    return forces.active_n * state.cos_pennation, forces.passive_elastic_n * state.cos_pennation


def force_length_error(muscle: Muscle, parameters: MillardParameters, lengths_mm) -> ForceLengthError:
    peck_active, peck_passive = peck_tension_n(muscle, lengths_mm)
    active, passive = millard_tension_n(parameters, lengths_mm)
    return ForceLengthError(
        muscle=muscle.name, max_force_n=muscle.peck.max_force_n,
        active_rms_n=float(np.sqrt(np.mean((active - peck_active) ** 2))),
        passive_rms_n=float(np.sqrt(np.mean((passive - peck_passive) ** 2))))


def _parameters_from(x: np.ndarray, muscle: Muscle, fit_active_curve: bool = False) -> MillardParameters:
    """x = (optimal fibre length mm, tendon slack mm, strain at one norm force e1, span e1 - e0
    [, stiffness at low force * span, stiffness at one norm force * span, curviness]
    [, active curve: transition x1, min x0 / x1, max x3, shallow slope / the steepest])."""
    passive, active = (x[:-len(ACTIVE_BOUNDS)], x[-len(ACTIVE_BOUNDS):]) if fit_active_curve else (x, None)
    stiffness = {}
    if len(passive) == 7:
        span = float(passive[3])
        stiffness = dict(passive_stiffness_at_low_force=float(passive[4]) / span,
                         passive_stiffness_at_one_norm_force=float(passive[5]) / span,
                         passive_curviness=float(passive[6]))
    if active is not None:
        transition = float(active[0])
        shortest = float(active[1]) * transition
        stiffness.update(active_min_norm_fiber_length=shortest, active_transition_norm_fiber_length=transition,
                         active_max_norm_fiber_length=float(active[2]),
                         active_shallow_ascending_slope=float(active[3]) * _steepest_slope(shortest, transition))
    return MillardParameters(
        max_isometric_force_n=muscle.peck.max_force_n, optimal_fiber_length_mm=float(x[0]),
        tendon_slack_length_mm=float(x[1]), pennation_deg=muscle.pennation_deg,
        passive_strain_at_zero_force=float(x[2] - x[3]),
        passive_strain_at_one_norm_force=float(x[2]), **stiffness)


def _steepest_slope(shortest: float, transition: float) -> float:
    """The steepest shallow ascending slope of an active curve from ``shortest`` to ``transition``:
    OpenSim's bound 1 / (1 - x1), and the slope of the curve's rise, 1.25 y1 / (x1 - x0) with
    y1 = 1 - slope (0.95 - x1), which its corners need to be steeper."""
    plateau = 0.95  # where OpenSim's curve reaches its plateau, 1 - 0.05
    return min(1.0 / (1.0 - transition), 1.25 / (transition - shortest + 1.25 * (plateau - transition)))


def _residuals(x: np.ndarray, muscle: Muscle, lengths_mm: np.ndarray,
               peck: tuple[np.ndarray, np.ndarray], fit_active_curve: bool = False) -> np.ndarray:
    try:
        active, passive = millard_tension_n(_parameters_from(x, muscle, fit_active_curve), lengths_mm)
    except ValueError:  # an active curve whose corners OpenSim cannot draw: far from any fit
        active, passive = np.full_like(peck[0], INVALID_CURVE_TENSION), np.full_like(peck[1], INVALID_CURVE_TENSION)
    force = muscle.peck.max_force_n
    passive_scale = force * max(muscle.peck.passive_fraction, 1e-6) / PASSIVE_WEIGHT
    ramp = lengths_mm <= muscle.peck.max_length_mm
    return np.concatenate([(active - peck[0]) / force, (passive[ramp] - peck[1][ramp]) / passive_scale])


def _bounds(muscle: Muscle, fit_passive_stiffness: bool, fit_active_curve: bool = False
            ) -> tuple[np.ndarray, np.ndarray]:
    rest = muscle.rest_length_mm
    strain, span = STRAIN_AT_ONE_BOUNDS[fit_passive_stiffness], STRAIN_SPAN_BOUNDS[fit_passive_stiffness]
    lower = [FIBER_BOUNDS[0] * rest, SLACK_BOUNDS[0] * rest, strain[0], span[0]]
    upper = [FIBER_BOUNDS[1] * rest, SLACK_BOUNDS[1] * rest, strain[1], span[1]]
    if fit_passive_stiffness:
        lower += [LOW_STIFFNESS_BOUNDS[0], ISO_STIFFNESS_BOUNDS[0], 0.0]
        upper += [LOW_STIFFNESS_BOUNDS[1], ISO_STIFFNESS_BOUNDS[1], 1.0]
    if fit_active_curve:
        lower += [low for low, _ in ACTIVE_BOUNDS]
        upper += [high for _, high in ACTIVE_BOUNDS]
    return np.array(lower), np.array(upper)


def _starts(muscle: Muscle, fit_passive_stiffness: bool, fit_active_curve: bool = False) -> list[np.ndarray]:
    """Peck's own split of the rest length into tendon and fibre; passive from the rest length; the
    active curve from OpenSim's default."""
    rest, ratio = muscle.rest_length_mm, muscle.peck.tendon_ratio
    slack = min(max(ratio, 0.1), 0.8) * rest
    fiber = (rest - slack) / math.cos(math.radians(muscle.pennation_deg))
    extra = [0.5, 10.0, 0.5] if fit_passive_stiffness else []
    default = ActiveForceLengthParameters()
    transition = default.transition_norm_fiber_length
    shortest = default.min_norm_active_fiber_length
    active = [transition, shortest / transition, default.max_norm_active_fiber_length,
              default.shallow_ascending_slope / _steepest_slope(shortest, transition)] if fit_active_curve else []
    return [np.array([fiber, slack, span, span] + extra + active) for span in START_SPANS]


def fit_muscle(muscle: Muscle, lengths_mm, fit_passive_stiffness: bool = True,
               fit_active_curve: bool = False) -> MillardParameters:
    """Millard parameters whose force-length behaviour best matches ``muscle`` over the lengths
    (``fit_active_curve``: the ``ActiveForceLengthCurve``'s properties too)."""
    from scipy.optimize import least_squares

    lengths = np.asarray(lengths_mm, dtype=float)
    peck = peck_tension_n(muscle, lengths)
    lower, upper = _bounds(muscle, fit_passive_stiffness, fit_active_curve)
    best = None
    for start in _starts(muscle, fit_passive_stiffness, fit_active_curve):
        result = least_squares(_residuals, np.clip(start, lower, upper), bounds=(lower, upper),
                               args=(muscle, lengths, peck, fit_active_curve),
                               x_scale=np.maximum(np.abs(start), 0.1), method="trf")
        if best is None or result.cost < best.cost:
            best = result
    assert best is not None
    return _parameters_from(best.x, muscle, fit_active_curve)


def port_fit(model: JawModel, passive_lengths_mm: Mapping[str, float] | None = None,
             tmj: Tmj | None = None, fit_passive_stiffness: bool = True) -> PortedModel:
    """Port every muscle by the force-length fit; passive-opening lengths are only recorded.

    The fit covers the range of motion of ``tmj``'s two-DOF joint; ``tmj`` (default: the two-DOF
    TMJ of ``model``) is the joint the ported model carries."""
    tmj = tmj or two_dof_tmj_of(model)
    passive_lengths_mm = passive_lengths_mm or {m.name: m.rest_length_mm for m in model.muscles}
    missing = [m.name for m in model.muscles if m.name not in passive_lengths_mm]
    if missing:
        raise ModelError(f"no passive-opening length for muscle(s) {', '.join(missing)}")
    fits = fit_muscles(model, muscle_lengths_mm(model, tmj), fit_passive_stiffness)
    muscles = tuple(PortedMuscle(m, fits[m.name], passive_lengths_mm[m.name]) for m in model.muscles)
    fitted_curve = "all passive-curve properties" if fit_passive_stiffness else "passive strains"
    notes = (f"Millard optimal fibre length, tendon slack and {fitted_curve} fitted to the Peck "
             f"force-length curves over a {OPENING_SAMPLES} x {PROTRUSION_SAMPLES} opening x "
             f"protrusion grid of the two-DOF TMJ range; rigid tendon",)
    return PortedModel(model, muscles, porting_method=METHOD, tmj=tmj, notes=notes)


def fit_muscles(model: JawModel, lengths_mm: Mapping[str, np.ndarray], fit_passive_stiffness: bool = True,
                fit_active_curve: bool = False) -> dict[str, MillardParameters]:
    """:func:`fit_muscle` for every muscle; a mirrored twin with the same lengths shares its fit."""
    by_key: dict[tuple, MillardParameters] = {}
    fits = {}
    for m in model.muscles:
        key = (m.peck, m.pennation_deg, np.asarray(lengths_mm[m.name], dtype=float).tobytes())
        if key not in by_key:
            by_key[key] = fit_muscle(m, lengths_mm[m.name], fit_passive_stiffness, fit_active_curve)
        fits[m.name] = by_key[key]
    return fits


def fit_report(model: JawModel, fitted: PortedModel, thesis: PortedModel,
               tmj: Tmj | None = None) -> tuple[FitReportRow, ...]:
    """Per muscle, both porting methods' force-length errors over the range of motion."""
    lengths = muscle_lengths_mm(model, tmj)
    rows = []
    for muscle in model.muscles:
        samples = lengths[muscle.name]
        parameters = fitted.muscle(muscle.name).millard
        rows.append(FitReportRow(
            muscle=muscle.name, min_length_mm=float(samples.min()), max_length_mm=float(samples.max()),
            fitted=parameters, fit_error=force_length_error(muscle, parameters, samples),
            thesis_error=force_length_error(muscle, thesis.muscle(muscle.name).millard, samples)))
    return tuple(rows)


def _curve_cells(p: MillardParameters) -> str:
    stiffness = (p.passive_stiffness_at_low_force, p.passive_stiffness_at_one_norm_force, p.passive_curviness)
    if p.passive_curviness is None:
        return f"{'-':>8}{'-':>7}{'-':>6}"
    return f"{stiffness[0]:>8.4f}{stiffness[1]:>7.2f}{stiffness[2]:>6.2f}"


def format_fit_report(rows: Sequence[FitReportRow]) -> str:
    """A plain-text table of :func:`fit_report` (errors in % of max force)."""
    header = (f"{'muscle':<7}{'L range mm':>16}{'OFL mm':>9}{'slack mm':>10}{'e0':>7}{'e1':>7}"
              f"{'k_low':>8}{'k_iso':>7}{'curv':>6}"
              f"{'fit %':>8}{'(act':>7}{'pas)':>7}{'thesis %':>10}{'(act':>7}{'pas)':>7}")
    lines = [header]
    for r in rows:
        f, t, p = r.fit_error, r.thesis_error, r.fitted
        lines.append(
            f"{r.muscle:<7}{r.min_length_mm:>8.2f}-{r.max_length_mm:<7.2f}{p.optimal_fiber_length_mm:>9.3f}"
            f"{p.tendon_slack_length_mm:>10.3f}{p.passive_strain_at_zero_force:>7.3f}"
            f"{p.passive_strain_at_one_norm_force:>7.3f}{_curve_cells(p)}{100 * f.rms_fraction:>8.3f}"
            f"{100 * f.active_rms_fraction:>7.2f}{100 * f.passive_rms_fraction:>7.3f}"
            f"{100 * t.rms_fraction:>10.3f}{100 * t.active_rms_fraction:>7.2f}"
            f"{100 * t.passive_rms_fraction:>7.3f}")
    return "\n".join(lines)


# DeGroote fit: x = (optimal fibre length, tendon slack (fractions of the Millard fit's),
# passive strain at one norm force, active force width scale)
DEGROOTE_STRAIN_BOUNDS = (0.2, 100.0)
DEGROOTE_WIDTH_BOUNDS = (1.0, 3.0)  # OpenSim refuses a scale below 1
DEGROOTE_LENGTH_BOUNDS = (0.5, 2.0)



def _degroote_from(x: np.ndarray, millard: MillardParameters) -> DeGrooteParameters:
    return DeGrooteParameters(
        max_isometric_force_n=millard.max_isometric_force_n,
        optimal_fiber_length_mm=float(x[0]) * millard.optimal_fiber_length_mm,
        tendon_slack_length_mm=float(x[1]) * millard.tendon_slack_length_mm, pennation_deg=millard.pennation_deg,
        max_contraction_velocity=millard.max_contraction_velocity,
        passive_fiber_strain_at_one_norm_force=float(x[2]), active_force_width_scale=float(x[3]),
        activation_time_constant_s=millard.activation_time_constant_s,
        deactivation_time_constant_s=millard.deactivation_time_constant_s)


def _degroote_residuals(x, muscle: Muscle, millard: MillardParameters, lengths_mm, peck) -> np.ndarray:
    from jawport.muscles.degroote import isometric_tension_n

    active, passive = isometric_tension_n(_degroote_from(x, millard), lengths_mm)
    force = muscle.peck.max_force_n
    passive_scale = force * max(muscle.peck.passive_fraction, 1e-6) / PASSIVE_WEIGHT
    ramp = lengths_mm <= muscle.peck.max_length_mm
    return np.concatenate([(active - peck[0]) / force, (passive[ramp] - peck[1][ramp]) / passive_scale])


def fit_degroote_muscle(muscle: Muscle, millard: MillardParameters, lengths_mm) -> DeGrooteParameters:
    """DeGroote parameters whose rigid-tendon force-length behaviour best matches the Peck
    muscle over the lengths (residuals as for Millard), starting from the Millard fit's lengths."""
    from scipy.optimize import least_squares

    lengths = np.asarray(lengths_mm, dtype=float)
    peck = peck_tension_n(muscle, lengths)
    lower = np.array([DEGROOTE_LENGTH_BOUNDS[0], DEGROOTE_LENGTH_BOUNDS[0], DEGROOTE_STRAIN_BOUNDS[0],
                      DEGROOTE_WIDTH_BOUNDS[0]])
    upper = np.array([DEGROOTE_LENGTH_BOUNDS[1], DEGROOTE_LENGTH_BOUNDS[1], DEGROOTE_STRAIN_BOUNDS[1],
                      DEGROOTE_WIDTH_BOUNDS[1]])
    result = least_squares(_degroote_residuals, np.array([1.0, 1.0, 2.0, 1.2]), bounds=(lower, upper),
                           args=(muscle, millard, lengths, peck), method="trf")
    return _degroote_from(result.x, millard)
