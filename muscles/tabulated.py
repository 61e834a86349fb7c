"""Rigid-tendon Millard muscle forces as the DART port applies them, fast enough per step.

:class:`TabulatedMillard` computes the tendon force of all muscles in one vectorised call,
exactly as :func:`jawport.muscles.millard.tendon_force_n` defines it (fibre kinematics of the
fixed-width pennation model, clamping at the minimum fibre length, fibre damping) except that
the three curves (active force-length, passive force-length, force-velocity) are read from
:class:`HermiteTable` s: cubic Hermite interpolants of millard.py's exact values and slopes on
uniform grids of :data:`HERMITE_KNOTS` knots, continued by the curves' own linear extensions.
The exact curves need a bisection per evaluation; the tables need a few array operations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jawport.muscles.millard import EPS, SIGNIFICANT_REAL, MillardMuscle, SegmentedCurve, curve_value_and_slope

HERMITE_KNOTS = 4001


@dataclass(frozen=True, eq=False)
class HermiteTable:
    """A stacked segmented curve (batch shape (rows,)) as cubic Hermite pieces on uniform grids.

    Knot values and slopes are the exact curve's; outside its domain the curve's linear
    extension holds, as in :func:`jawport.muscles.millard.curve_value_and_slope`.
    """

    x_start: np.ndarray
    spacing: np.ndarray
    values: np.ndarray
    slopes: np.ndarray
    slope_start: np.ndarray
    slope_end: np.ndarray
    knots: int

    @classmethod
    def from_curve(cls, curve: SegmentedCurve, knots: int = HERMITE_KNOTS) -> "HermiteTable":
        if len(curve.batch_shape) != 1:
            raise ValueError("HermiteTable needs a stacked curve of batch shape (rows,)")
        distinct, rows = _distinct_rows(curve)
        start, end = distinct.x_start, distinct.x_end
        grid = start[:, None] + (end - start)[:, None] * np.linspace(0.0, 1.0, knots)
        values, slopes = curve_value_and_slope(distinct, grid.T)
        return cls(curve.x_start, (curve.x_end - curve.x_start) / (knots - 1), values.T[rows].ravel(),
                   slopes.T[rows].ravel(), curve.slope_start, curve.slope_end, knots)

    @classmethod
    def joined(cls, tables) -> "HermiteTable":
        """One table whose rows are the rows of ``tables`` in order (same knot count)."""
        knots = {t.knots for t in tables}
        if len(knots) != 1:
            raise ValueError("joined tables need the same number of knots")
        arrays = {name: np.concatenate([getattr(t, name) for t in tables])
                  for name in ("x_start", "spacing", "values", "slopes", "slope_start", "slope_end")}
        return cls(**arrays, knots=knots.pop())

    def __call__(self, x: np.ndarray) -> np.ndarray:
        position = (x - self.x_start) / self.spacing
        index = np.minimum(np.maximum(np.floor(position), 0), self.knots - 2).astype(np.intp)
        t = position - index
        flat = index + np.arange(self.x_start.size) * self.knots
        y0, y1 = self.values[flat], self.values[flat + 1]
        m0, m1 = self.slopes[flat] * self.spacing, self.slopes[flat + 1] * self.spacing
        t2, t3 = t * t, t * t * t
        inside = (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * m1
        end = self.x_start + self.spacing * (self.knots - 1)
        below = self.values[flat] + self.slope_start * (x - self.x_start)
        above = self.values[flat + 1] + self.slope_end * (x - end)
        return np.where(position < 0, below, np.where(position > self.knots - 1, above, inside))


_CURVE_FIELDS = ("control_x", "control_y", "x_start", "x_end", "y_start", "y_end", "slope_start", "slope_end")


def _distinct_rows(curve: SegmentedCurve) -> tuple[SegmentedCurve, np.ndarray]:
    """The distinct rows of a stacked curve, and for each row the index of its distinct row."""
    rows = curve.x_start.size
    key = np.concatenate([np.asarray(getattr(curve, name)).reshape(rows, -1) for name in _CURVE_FIELDS], axis=1)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    distinct = SegmentedCurve(*(getattr(curve, name)[first] for name in _CURVE_FIELDS))
    return distinct, inverse.ravel()


@dataclass(frozen=True, eq=False)
class TabulatedMillard:
    """Rigid-tendon Millard tendon forces of all muscles at once.

    The fibre kinematics are millard.py's (:func:`jawport.muscles.millard.fiber_state`) with
    the muscle constants computed once; the active, passive and force-velocity curves of all
    muscles are one :class:`HermiteTable` (rows: active, passive, velocity, muscle by muscle)
    evaluated in one call.
    """

    muscle: MillardMuscle
    curves: HermiteTable
    fiber_width_mm: np.ndarray
    pennation_min_fiber_mm: np.ndarray
    min_fiber_mm: np.ndarray
    min_along_tendon_mm: np.ndarray
    max_sin_pennation: np.ndarray
    pennated: np.ndarray
    speed_scale_mm_s: np.ndarray

    @classmethod
    def of(cls, muscle: MillardMuscle) -> "TabulatedMillard":
        tables = [HermiteTable.from_curve(c) for c in (muscle.active_curve, muscle.passive_curve,
                                                        muscle.velocity_curve)]
        pen_min = muscle.pennation_min_fiber_length_mm
        return cls(muscle, HermiteTable.joined(tables), muscle.fiber_width_mm, pen_min,
                   muscle.min_fiber_length_mm, pen_min * np.cos(muscle.maximum_pennation_rad),
                   np.sin(muscle.maximum_pennation_rad), muscle.pennation_rad > EPS,
                   muscle.optimal_fiber_length_mm * muscle.max_contraction_velocity)

    def tendon_force_n(self, length_mm, speed_mm_s, activation) -> np.ndarray:
        """Tension (N) as :func:`jawport.muscles.millard.tendon_force_n` computes it."""
        muscle = self.muscle
        along = length_mm - muscle.tendon_slack_length_mm
        fiber = np.where(along >= self.min_along_tendon_mm, np.sqrt(self.fiber_width_mm**2 + along**2),
                         self.pennation_min_fiber_mm)
        fiber = np.maximum(fiber, self.min_fiber_mm)
        sin_phi = np.where(fiber > self.pennation_min_fiber_mm,
                           np.minimum(self.fiber_width_mm / fiber, self.max_sin_pennation), self.max_sin_pennation)
        cos_phi = np.where(self.pennated, np.sqrt(1.0 - sin_phi**2), 1.0)
        tendon_short = length_mm - fiber * cos_phi < muscle.tendon_slack_length_mm - SIGNIFICANT_REAL
        velocity = np.where(tendon_short, 0.0, speed_mm_s * cos_phi)
        clamped = ((fiber <= self.min_fiber_mm) & (velocity <= 0)) | (fiber < self.min_fiber_mm)
        norm_velocity = np.where(clamped, 0.0, velocity / self.speed_scale_mm_s)
        norm_length = fiber / muscle.optimal_fiber_length_mm
        count = norm_length.size
        curves = self.curves(np.concatenate([norm_length, norm_length, norm_velocity]))
        active, passive, fv = curves[:count], curves[count:2 * count], curves[2 * count:]
        a = np.minimum(np.maximum(activation, muscle.minimum_activation), 1.0)
        parts = a * active * np.where(clamped, 1.0, fv) + passive + muscle.fiber_damping * norm_velocity
        fiber_force = np.where(clamped, 0.0, muscle.max_isometric_force_n * parts)
        return np.maximum(fiber_force, 0.0) * cos_phi
