"""ArtiSynth's Peck axial muscle force law, vectorised over muscles.

With the normalised fibre length n = (l - opt*ratio) / (opt*(1 - ratio)):
active = 0.5*(1 + cos(2*pi*n)) for 0.5 < n < 1.5, else 0;
passive = 0 up to opt, linear to 1 at max, 1 beyond;
F = max_force*(active*excitation + passive*passive_fraction) + damping*ldot.
Lengths in mm, speeds in mm/s, forces in N (tension positive). The excitation is used directly
as the activation, as ArtiSynth does.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from jawport.models.types import PeckParameters

MIN_STRETCH = 0.5
MAX_STRETCH = 1.5


@dataclass(frozen=True)
class PeckArrays:
    """The parameters of several Peck muscles as arrays (one entry per muscle)."""

    max_force_n: np.ndarray
    opt_length_mm: np.ndarray
    max_length_mm: np.ndarray
    tendon_ratio: np.ndarray
    passive_fraction: np.ndarray
    damping_n_s_per_mm: np.ndarray

    @classmethod
    def from_parameters(cls, parameters: Sequence[PeckParameters]) -> "PeckArrays":
        def column(field: str) -> np.ndarray:
            return np.array([getattr(p, field) for p in parameters], dtype=float)

        return cls(*(column(f) for f in (
            "max_force_n", "opt_length_mm", "max_length_mm", "tendon_ratio",
            "passive_fraction", "damping_n_s_per_mm")))


def _as_arrays(parameters) -> PeckArrays:
    if isinstance(parameters, PeckArrays):
        return parameters
    if isinstance(parameters, PeckParameters):
        return PeckArrays.from_parameters([parameters])
    return PeckArrays.from_parameters(list(parameters))


def peck_active_factor(length_mm, parameters) -> np.ndarray:
    """Normalised active force-length factor (0..1)."""
    p = _as_arrays(parameters)
    length = np.asarray(length_mm, dtype=float)
    n = (length - p.opt_length_mm * p.tendon_ratio) / (p.opt_length_mm * (1.0 - p.tendon_ratio))
    inside = (n > MIN_STRETCH) & (n < MAX_STRETCH)
    return np.where(inside, 0.5 * (1.0 + np.cos(2.0 * np.pi * n)), 0.0)


def peck_passive_factor(length_mm, parameters) -> np.ndarray:
    """Normalised passive factor: 0 below opt, linear to 1 at max, 1 above."""
    p = _as_arrays(parameters)
    length = np.asarray(length_mm, dtype=float)
    ramp = (length - p.opt_length_mm) / (p.max_length_mm - p.opt_length_mm)
    return np.clip(ramp, 0.0, 1.0)


def peck_force_n(length_mm, lengthening_speed_mm_s, excitation, parameters) -> np.ndarray:
    """Muscle tension in N for each muscle (arrays broadcast against the parameters)."""
    p = _as_arrays(parameters)
    active = peck_active_factor(length_mm, p) * np.asarray(excitation, dtype=float)
    passive = peck_passive_factor(length_mm, p) * p.passive_fraction
    damping = p.damping_n_s_per_mm * np.asarray(lengthening_speed_mm_s, dtype=float)
    return p.max_force_n * (active + passive) + damping
