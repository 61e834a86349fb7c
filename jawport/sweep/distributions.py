"""Probability distributions of sweep parameters, as maps from the unit interval.

Every sampling design draws points in the unit hypercube (Sobol' and Morris through SALib,
Monte Carlo through numpy) and maps each column through the inverse CDF of its parameter's
distribution, so a distribution means the same thing whatever the design.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

# The smallest and largest doubles strictly inside (0, 1): unbounded distributions map the
# closed unit interval through these so that no design point becomes +-inf.
_TINY = 2.0**-53
_ALMOST_ONE = 1.0 - 2.0**-53

# name -> the fields a spec gives it
DISTRIBUTION_FIELDS: dict[str, tuple[str, ...]] = {
    "uniform": ("range",),
    "normal": ("mean", "sd"),
    "truncnormal": ("mean", "sd", "range"),
    "lognormal": ("median", "sigma"),
    "triangular": ("range", "mode"),
}


@dataclass(frozen=True)
class Distribution:
    """One parameter's distribution; ``kind`` is a key of :data:`DISTRIBUTION_FIELDS`."""

    kind: str
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    sd: float = math.nan
    mode: float = math.nan
    median: float = math.nan
    sigma: float = math.nan

    @property
    def bounded(self) -> bool:
        """Whether every value lies in [low, high] (Morris needs it: its levels include 0 and 1)."""
        return self.kind in ("uniform", "truncnormal", "triangular")

    def _frozen(self):
        if self.kind == "uniform":
            return stats.uniform(loc=self.low, scale=self.high - self.low)
        if self.kind == "normal":
            return stats.norm(loc=self.mean, scale=self.sd)
        if self.kind == "truncnormal":
            a = (self.low - self.mean) / self.sd
            b = (self.high - self.mean) / self.sd
            return stats.truncnorm(a, b, loc=self.mean, scale=self.sd)
        if self.kind == "lognormal":
            return stats.lognorm(s=self.sigma, scale=self.median)
        if self.kind == "triangular":
            c = (self.mode - self.low) / (self.high - self.low)
            return stats.triang(c, loc=self.low, scale=self.high - self.low)
        raise ValueError(f"unknown distribution {self.kind!r}")

    def ppf(self, unit: np.ndarray) -> np.ndarray:
        """Map points of [0, 1] to parameter values (the inverse CDF)."""
        unit = np.asarray(unit, dtype=float)
        if self.kind == "uniform":
            # Exact end points, and no scipy round trip for the common case.
            return self.low + unit * (self.high - self.low)
        if not self.bounded:
            unit = np.clip(unit, _TINY, _ALMOST_ONE)
        return np.asarray(self._frozen().ppf(unit), dtype=float)

    def describe(self) -> str:
        """A short text of the distribution, e.g. ``U(0.8, 1.2)``."""
        if self.kind == "uniform":
            return f"U({self.low:g}, {self.high:g})"
        if self.kind == "normal":
            return f"N({self.mean:g}, {self.sd:g})"
        if self.kind == "truncnormal":
            return f"TN({self.mean:g}, {self.sd:g}; {self.low:g}, {self.high:g})"
        if self.kind == "lognormal":
            return f"LogN(median {self.median:g}, sigma {self.sigma:g})"
        return f"Tri({self.low:g}, {self.mode:g}, {self.high:g})"
