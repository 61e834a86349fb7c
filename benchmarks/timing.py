"""The benchmarks' one timing rule: the fastest of a few repeats (wall time, ``time.perf_counter``)."""

from __future__ import annotations

import time


def fastest(function, repeats: int) -> float:
    """The shortest wall time (s) of ``repeats`` calls of ``function``."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best
