"""Rigid-tendon Millard muscle forces as the DART port applies them, fast enough per step.

:class:`TabulatedMillard` computes the tendon force of all muscles in one vectorised call,
exactly as :func:`jawport.muscles.millard.tendon_force_n` defines it (fibre kinematics of the
fixed-width pennation model, clamping at the minimum fibre length, fibre damping) except that
the three curves (active force-length, passive force-length, force-velocity) are read from
:class:`HermiteTable` s: cubic Hermite interpolants of millard.py's exact values and slopes on
uniform grids of :data:`HERMITE_KNOTS` knots, continued by the curves' own linear extensions.
The exact curves need a bisection per evaluation; the tables need a few array operations (each
piece's cubic is kept in power form, so one gather and a Horner step evaluate it).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from jawport.muscles.millard import EPS, SIGNIFICANT_REAL, MillardMuscle, SegmentedCurve, curve_value_and_slope

HERMITE_KNOTS = 4001


@dataclass(frozen=True, eq=False)
class HermiteTable:
    """A stacked segmented curve (batch shape (rows,)) as cubic Hermite pieces on uniform grids.

    Knot values and slopes are the exact curve's; outside its domain the curve's linear
    extension holds, as in :func:`jawport.muscles.millard.curve_value_and_slope`: each row's pieces
    (:attr:`cubic`) are one line before the domain, the ``knots - 1`` cubics, one line after it, and
    the end lines carry on beyond their piece.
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

    @cached_property
    def cubic(self) -> np.ndarray:
        """Per piece (rows x (knots + 1), 4): the coefficients c0..c3 in t of its polynomial."""
        rows, h = self.x_start.size, self.spacing[:, None]
        values, slopes = self.values.reshape(rows, -1), self.slopes.reshape(rows, -1)
        y0, y1 = values[:, :-1], values[:, 1:]
        m0, m1 = slopes[:, :-1] * h, slopes[:, 1:] * h
        inner = np.stack([y0, m0, 3 * (y1 - y0) - 2 * m0 - m1, 2 * (y0 - y1) + m0 + m1], axis=-1)
        zero = np.zeros(rows)
        start_slope, end_slope = self.slope_start * self.spacing, self.slope_end * self.spacing
        before = np.stack([values[:, 0] - start_slope, start_slope, zero, zero], axis=-1)[:, None]
        after = np.stack([values[:, -1], end_slope, zero, zero], axis=-1)[:, None]
        return np.ascontiguousarray(np.concatenate([before, inner, after], axis=1).reshape(-1, 4))

    @cached_property
    def piece_offsets(self) -> np.ndarray:
        """The first piece of each row in :attr:`cubic`."""
        return np.arange(self.x_start.size) * (self.knots + 1)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        position = (x - self.x_start) / self.spacing + 1.0
        index = np.minimum(np.maximum(np.floor(position), 0), self.knots).astype(np.intp)
        t = position - index
        c = self.cubic[index + self.piece_offsets]
        return c[..., 0] + t * (c[..., 1] + t * (c[..., 2] + t * c[..., 3]))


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
        """Tension (N) as :func:`jawport.muscles.millard.tendon_force_n` computes it; the arrays'
        last axis is the muscles' (leading axes are states evaluated at once).

        A clamped fibre has no force, so its speed and force-velocity value need no masking
        before the final one; an unpennated muscle's width is 0, so its cos(phi) is 1 without a
        mask of its own (its shortest fibre of the pennation model is 0).
        """
        along = length_mm - self.muscle.tendon_slack_length_mm
        fiber = np.where(along >= self.min_along_tendon_mm, np.sqrt(self.width_squared_mm2 + along * along),
                         self.pennation_min_fiber_mm)
        fiber = np.maximum(fiber, self.min_fiber_mm)
        sin_phi = np.where(fiber > self.pennation_min_fiber_mm, np.minimum(self.fiber_width_mm / fiber,
                                                                           self.max_sin_pennation),
                           self.max_sin_pennation)
        cos_phi = np.sqrt(1.0 - sin_phi * sin_phi)
        tendon_slack = length_mm - fiber * cos_phi >= self.short_tendon_mm
        velocity = speed_mm_s * cos_phi * tendon_slack
        clamped = (fiber < self.min_fiber_mm) | ((fiber <= self.min_fiber_mm) & (velocity <= 0))
        norm_velocity = velocity / self.speed_scale_mm_s
        norm_length = fiber / self.muscle.optimal_fiber_length_mm
        count = norm_length.shape[-1]
        curves = self.curves(np.concatenate([norm_length, norm_length, norm_velocity], axis=-1))
        a = np.minimum(np.maximum(activation, self.muscle.minimum_activation), 1.0)
        active, passive, velocity_factor = curves[..., :count], curves[..., count:2 * count], curves[..., 2 * count:]
        parts = a * active * velocity_factor + passive + self.damping * norm_velocity
        fiber_force = self.muscle.max_isometric_force_n * parts * ~clamped
        return np.maximum(fiber_force, 0.0) * cos_phi

    @cached_property
    def width_squared_mm2(self) -> np.ndarray:
        return self.fiber_width_mm**2

    @cached_property
    def short_tendon_mm(self) -> np.ndarray:
        """Below this along the path, less the fibre's projection, the tendon is slack (no fibre speed)."""
        return self.muscle.tendon_slack_length_mm - SIGNIFICANT_REAL

    @cached_property
    def damping(self) -> np.ndarray:
        return np.asarray(self.muscle.fiber_damping, dtype=float)
