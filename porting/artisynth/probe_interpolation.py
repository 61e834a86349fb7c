"""Interpolation of an ArtiSynth numeric probe's knots, as ArtiSynth evaluates them.

Usage::

    from jawport.porting.artisynth.probe_interpolation import cubic_tangents, interpolate_knots
    values = interpolate_knots(knot_times_s, knot_values, local_times_s, "cubic", rule="pre2014")
    knots = KnotInterpolant.of(knot_times_s, knot_values, "cubic", rule="pre2014")  # the same, tangents once
    values = knots(local_times_s)
    tangents = cubic_tangents(knot_times_s, knot_values, rule="pre2014")   # the cubic's, at each knot

Times are the probe's local (knot) times. ``order`` is ``step``, ``linear`` or ``cubic``;
``knot_values`` is (n, N); the result is (len(local_times_s), N). Every rule holds the first
value before the first knot and the last value after the last one (ArtiSynth's
``extendData``, on by default for input probes); one knot gives a constant.

- ``step``: the value of the last knot at or before t.
- ``linear``: linear between neighbouring knots.
- ``cubic``, rule ``current`` (ArtiSynth since 2014, ``NumericList.interpCubicOld``): on [t_k,
  t_k+1] the cubic Hermite of v_k and v_k+1 with the Catmull-Rom tangents
  m_k = (v_k+1 - v_k-1) / (t_k+1 - t_k-1); at the first and last knot the one-sided difference
  of the end interval. With only two knots ArtiSynth interpolates linearly.
- ``cubic``, rule ``pre2014`` (the older scheme that C14, ArtiSynth's initial import of
  2014-07-09, still kept as ``interpCubicOld`` with ``CubicSpline``): the same interior
  tangents, but the tangent at the first knot is 0, and after the last knot a phantom knot of
  value 0 at max(0, 2 t_n - t_n-1) sets the tangent there, (0 - v_n-1) / (phantom - t_n-1).
  Two knots are linear, as in C14's ``interpolate``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, cast, get_args

import numpy as np

ORDERS = ("step", "linear", "cubic")
CubicRule = Literal["current", "pre2014"]
RULES = get_args(CubicRule)
DEFAULT_RULE: CubicRule = "current"


def interpolate_knots(knot_times_s, knot_values, local_times_s, order: str, rule: str = DEFAULT_RULE) -> np.ndarray:
    """Values (len(local_times_s), N) of the knots at the local times; see the module docstring."""
    return KnotInterpolant.of(knot_times_s, knot_values, order, rule)(local_times_s)


@dataclass(frozen=True, eq=False)
class KnotInterpolant:
    """Knots ready to be evaluated at any local times, the cubic's tangents computed once."""

    times: np.ndarray
    values: np.ndarray
    order: str
    tangents: np.ndarray | None  # the cubic's, at each knot; None for the other orders

    @classmethod
    def of(cls, knot_times_s, knot_values, order: str, rule: str = DEFAULT_RULE) -> "KnotInterpolant":
        if order not in ORDERS:
            raise ValueError(f"unknown interpolation order {order!r} (known: {', '.join(ORDERS)})")
        _check_rule(rule)
        times = np.asarray(knot_times_s, dtype=float)
        values = np.asarray(knot_values, dtype=float).reshape(len(times), -1)
        cubic = order == "cubic" and len(times) > 2
        return cls(times, values, order, cubic_tangents(times, values, cast(CubicRule, rule)) if cubic else None)

    def __call__(self, local_times_s) -> np.ndarray:
        """Values (len(local_times_s), N) at the local times."""
        times, values = self.times, self.values
        wanted = np.atleast_1d(np.asarray(local_times_s, dtype=float))
        if len(times) == 1:
            return np.repeat(values, len(wanted), axis=0)
        interval = np.clip(np.searchsorted(times, wanted, side="right") - 1, 0, len(times) - 2)
        fraction = np.clip((wanted - times[interval]) / (times[interval + 1] - times[interval]), 0.0, 1.0)
        if self.order == "step":
            return values[np.where(fraction >= 1.0, interval + 1, interval)]
        if self.tangents is None:
            return _linear(values, interval, fraction)
        return _hermite(times, values, self.tangents, interval, fraction)


def _check_rule(rule: str) -> None:
    if rule not in RULES:
        raise ValueError(f"unknown cubic rule {rule!r} (known: {', '.join(RULES)})")


def _linear(values: np.ndarray, interval: np.ndarray, fraction: np.ndarray) -> np.ndarray:
    weight = fraction[:, None]
    return (1.0 - weight) * values[interval] + weight * values[interval + 1]


def cubic_tangents(times, values, rule: CubicRule = DEFAULT_RULE) -> np.ndarray:
    """The cubic's tangent at every knot (n, N) under ``rule`` (at least three knots)."""
    _check_rule(rule)
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float).reshape(len(times), -1)
    tangents = np.empty_like(values)
    tangents[1:-1] = (values[2:] - values[:-2]) / (times[2:] - times[:-2])[:, None]
    if rule == "current":
        tangents[0] = (values[1] - values[0]) / (times[1] - times[0])
        tangents[-1] = (values[-1] - values[-2]) / (times[-1] - times[-2])
    else:
        tangents[0] = 0.0
        phantom_s = max(0.0, 2.0 * times[-1] - times[-2])
        tangents[-1] = (0.0 - values[-2]) / (phantom_s - times[-2])
    return tangents


def _hermite(times, values, tangents, interval, fraction) -> np.ndarray:
    """Cubic Hermite on each interval (ArtiSynth's ``VectorNd.hermiteInterpolate``)."""
    s = fraction[:, None]
    width = (times[interval + 1] - times[interval])[:, None]
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return (h00 * values[interval] + h10 * width * tangents[interval]
            + h01 * values[interval + 1] + h11 * width * tangents[interval + 1])
