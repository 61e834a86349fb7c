"""ArtiSynth NumericProbe data files (``.txt`` beside an ``.art`` file), read as ArtiSynth reads them.

Line 1: ``start stop scale``; a time token with a decimal point is in seconds, an integer one in
nanoseconds (ArtiSynth's older format); ``scale`` is a time scale: the probe is evaluated at
the local time (t - start) / scale. Line 2: ``ORDER N explicit``, the interpolation (Step,
Linear, Cubic, ...) and the values per row; then rows ``t v1 ... vN`` (knot times local).
``Cubic`` is ArtiSynth's Catmull-Rom Hermite cubic: interior tangents (v[k+1] - v[k-1]) /
(t[k+1] - t[k-1]), one-sided tangents at the ends; before the first and after the last knot
the end values hold (ArtiSynth's ``extendData``). Errors name the file and line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.errors import ConversionError
from jawport.text_lines import read_lines

NANOSECONDS = 1e-9
ORDERS = ("step", "linear", "cubic")


@dataclass(frozen=True)
class NumericProbe:
    """Knots (local times, values) and the probe's start, stop and time scale (s)."""

    path: Path
    start_s: float
    stop_s: float
    time_scale: float
    order: str
    knot_times_s: np.ndarray
    values: np.ndarray

    def __call__(self, time_s: float) -> np.ndarray:
        """The probe's value at ``time_s`` (global time)."""
        local = (float(time_s) - self.start_s) / self.time_scale
        times, values = self.knot_times_s, self.values
        if local <= times[0]:
            return values[0].copy()
        if local >= times[-1]:
            return values[-1].copy()
        k = int(np.searchsorted(times, local, side="right") - 1)
        if self.order == "step":
            return values[k].copy()
        fraction = (local - times[k]) / (times[k + 1] - times[k])
        if self.order == "linear" or len(times) == 2:
            return (1 - fraction) * values[k] + fraction * values[k + 1]
        return self._hermite(k, fraction)

    def _hermite(self, k: int, s: float) -> np.ndarray:
        times, values = self.knot_times_s, self.values
        width = times[k + 1] - times[k]
        m0, m1 = self._tangent(k), self._tangent(k + 1)
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        return h00 * values[k] + h10 * width * m0 + h01 * values[k + 1] + h11 * width * m1

    def _tangent(self, k: int) -> np.ndarray:
        times, values = self.knot_times_s, self.values
        low, high = max(k - 1, 0), min(k + 1, len(times) - 1)
        return (values[high] - values[low]) / (times[high] - times[low])


def read_numeric_probe(path: Path) -> NumericProbe:
    path = Path(path)
    text_lines = read_lines(path)
    lines = [(n, line.split()) for n, line in enumerate(text_lines, start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if len(lines) < 3:
        raise ConversionError("expected 'start stop scale', 'ORDER N explicit' and knot rows", path,
                              max(len(text_lines), 1))
    (first, header), (second, layout) = lines[0], lines[1]
    if len(header) != 3:
        raise ConversionError(f"expected 'start stop scale', found {' '.join(header)!r}", path, first)
    start, stop, scale = (_time(path, first, header[0]), _time(path, first, header[1]),
                          _number(path, first, header[2]))
    if not scale > 0:
        raise ConversionError(f"expected a positive time scale, found {header[2]!r}", path, first)
    order, width = _layout(path, second, layout)
    rows = [_row(path, number, fields, width) for number, fields in lines[2:]]
    times = np.array([r[0] for r in rows])
    if np.any(np.diff(times) <= 0):
        raise ConversionError("knot times must increase", path, lines[2 + int(np.argmin(np.diff(times)))][0] + 1)
    return NumericProbe(path, start, stop, scale, order, times, np.array([r[1:] for r in rows]))


def _time(path: Path, line: int, token: str) -> float:
    """ArtiSynth's rule: an integer token is nanoseconds, one with a decimal point seconds."""
    digits = token[1:] if token[:1] in "+-" else token
    if digits.isascii() and digits.isdigit():
        return _number(path, line, token) * NANOSECONDS
    return _number(path, line, token)


def _number(path: Path, line: int, token: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise ConversionError(f"expected a number, found {token!r}", path, line) from None
    if not np.isfinite(value):
        raise ConversionError(f"expected a finite number, found {token!r}", path, line)
    return value


def _layout(path: Path, line: int, fields: list[str]) -> tuple[str, int]:
    if len(fields) != 3 or fields[0].lower() not in ORDERS or not (fields[1].isascii() and fields[1].isdigit()) \
            or fields[2] != "explicit":
        raise ConversionError(f"expected 'Step|Linear|Cubic N explicit', found {' '.join(fields)!r}", path, line)
    return fields[0].lower(), int(fields[1])


def _row(path: Path, line: int, fields: list[str], width: int) -> list[float]:
    if len(fields) != width + 1:
        raise ConversionError(f"expected a time and {width} values, found {len(fields)} fields", path, line)
    return [_number(path, line, field) for field in fields]
