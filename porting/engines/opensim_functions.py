"""OpenSim's own evaluation of the functions jawport writes into OpenSim documents.

:func:`spline_errors` measures a written ``SimmSpline`` with OpenSim's ``SimmSpline`` against
the exact function it stands for (value, first and second derivative);
:func:`check_spline_errors` refuses a saloon-door joint whose splines miss by
:data:`MAX_SPLINE_ERROR_RAD` or more.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jawport.ground.errors import ConversionError
from jawport.joints.kinds import Tmj
from jawport.porting.engines.opensim import opensim_module
from jawport.porting.formats.opensim_saloon import SampledFunction, tmj_functions

MAX_SPLINE_ERROR_RAD = 1e-6


@dataclass(frozen=True)
class SplineError:
    """Largest differences, OpenSim's SimmSpline minus the exact function, over the knot range."""

    name: str
    value_rad: float
    first: float
    second: float


def spline_errors(function: SampledFunction) -> SplineError:
    """Measure ``function``'s SimmSpline with OpenSim against the exact function."""
    opensim = opensim_module()

    spline = opensim.SimmSpline()
    for x, y in zip(function.x, function.y):
        spline.addPoint(float(x), float(y))
    xs = np.linspace(function.x[0], function.x[-1], function.error_samples)
    value, first, second = function.exact(xs)
    got = np.array([_spline_derivatives(opensim, spline, float(x)) for x in xs])
    return SplineError(function.name, float(np.max(np.abs(got[:, 0] - value))),
                       float(np.max(np.abs(got[:, 1] - first))), float(np.max(np.abs(got[:, 2] - second))))


def _spline_derivatives(opensim, spline, x: float) -> tuple[float, float, float]:
    point = opensim.Vector(1, x)
    return (spline.calcValue(point), spline.calcDerivative(opensim.StdVectorInt([0]), point),
            spline.calcDerivative(opensim.StdVectorInt([0, 0]), point))


def check_spline_errors(tmj: Tmj) -> tuple[SplineError, ...]:
    """Errors of every spline of ``tmj``'s OpenSim realisation (none for the two-DOF joint); refuses
    the joint when a value error reaches 1e-6 rad."""
    errors = tuple(spline_errors(f) for f in tmj_functions(tmj))
    bad = [e for e in errors if not e.value_rad < MAX_SPLINE_ERROR_RAD]
    if bad:
        raise ConversionError("SimmSpline sampling error too large: " + ", ".join(
            f"{e.name} {e.value_rad:.3g} rad" for e in bad) + f" (limit {MAX_SPLINE_ERROR_RAD:g} rad)")
    return errors
