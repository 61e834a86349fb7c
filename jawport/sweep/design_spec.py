"""The ``[design]`` table of a sweep spec: the sampling method, its size, seed and analysis options."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

METHODS = ("sobol", "morris", "montecarlo")
DESIGN_KEYS = ("method", "samples", "seed", "second_order", "levels", "resamples", "confidence")


@dataclass(frozen=True)
class DesignSpec:
    """``samples``: Sobol' base N (N (D + 2) runs), Morris trajectories (N (D + 1) runs) or
    Monte-Carlo samples; ``levels`` of the Morris grid; bootstrap ``resamples`` and
    ``confidence`` of the indices' intervals."""

    method: str
    samples: int
    seed: int
    second_order: bool = False
    levels: int = 4
    resamples: int = 100
    confidence: float = 0.95


def design_spec(check, value: Any) -> DesignSpec:
    table: Mapping[str, Any] = check.table(value, "design")
    check.known_keys(table, DESIGN_KEYS, "design")
    method = check.choice(table, "method", "montecarlo", METHODS, "design method", "design")
    samples = check.integer(table, "samples", 64, 1, "design")
    if method == "sobol" and samples & (samples - 1):
        raise check.fail(f"Sobol' needs a power of 2 for 'samples' (got {samples}; try {1 << samples.bit_length()})",
                         "design", "samples")
    seed = check.integer(table, "seed", 0, 0, "design")
    if seed >= 2**63:
        raise check.fail("'seed' must be below 2**63", "design", "seed")
    second_order = table.get("second_order", False)
    if not isinstance(second_order, bool):
        raise check.fail("'second_order' must be true or false", "design", "second_order")
    levels = check.integer(table, "levels", 4, 2, "design")
    resamples = check.integer(table, "resamples", 100, 10, "design")
    confidence = table.get("confidence", 0.95)
    if isinstance(confidence, bool) or not isinstance(confidence, float) or not 0 < confidence < 1:
        raise check.fail("'confidence' must be a number between 0 and 1", "design", "confidence")
    return DesignSpec(method, samples, seed, second_order, levels, resamples, confidence)
