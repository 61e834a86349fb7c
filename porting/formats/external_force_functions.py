"""How OpenSim's ``ExternalForce`` turns a data file's columns into functions of time.

``ExternalForce::extendConnectToModel`` (OpenSim 4.6) fits each force, point and torque
component with, by the number n of rows:

- n = 1: a ``Constant``;
- n = 2 or 3: a ``PiecewiseLinearFunction`` through the rows;
- n >= 4: a ``GCVSpline`` of degree 3 with zero error variance, i.e. the natural cubic spline
  interpolating the rows (second derivative 0 at both ends).

Outside the rows both continue linearly: the end segment's line, the spline's end value plus its
end slope times the distance (checked against ``ExternalForce.getForceAtTime`` in OpenSim 4.6).
:func:`opensim_data_function` evaluates the same functions, so that the DART port and the FMU
see the load OpenSim applies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

SPLINE_MIN_ROWS = 4


@dataclass(frozen=True, eq=False)
class DataFunction:
    """Columns (n, k) of a data file as OpenSim's ExternalForce evaluates them at time t."""

    times_s: np.ndarray
    values: np.ndarray
    spline: CubicSpline | None

    def __call__(self, time_s: float) -> np.ndarray:
        times, values = self.times_s, self.values
        if len(times) == 1:
            return values[0].copy()
        if self.spline is None:
            return _piecewise_linear(times, values, float(time_s))
        return _spline_with_linear_ends(self.spline, times, float(time_s))


def opensim_data_function(times_s, values) -> DataFunction:
    """The function OpenSim's ExternalForce makes of the rows (times (n,), values (n, k))."""
    times = np.asarray(times_s, dtype=float)
    table = np.asarray(values, dtype=float).reshape(len(times), -1)
    spline = CubicSpline(times, table, axis=0, bc_type="natural") if len(times) >= SPLINE_MIN_ROWS else None
    return DataFunction(times, table, spline)


def _piecewise_linear(times: np.ndarray, values: np.ndarray, time_s: float) -> np.ndarray:
    k = int(np.clip(np.searchsorted(times, time_s, side="right") - 1, 0, len(times) - 2))
    fraction = (time_s - times[k]) / (times[k + 1] - times[k])
    return values[k] + fraction * (values[k + 1] - values[k])


def _spline_with_linear_ends(spline: CubicSpline, times: np.ndarray, time_s: float) -> np.ndarray:
    if time_s < times[0]:
        return spline(times[0]) + (time_s - times[0]) * spline(times[0], 1)
    if time_s > times[-1]:
        return spline(times[-1]) + (time_s - times[-1]) * spline(times[-1], 1)
    return spline(time_s)
