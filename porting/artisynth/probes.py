"""ArtiSynth numeric probe data files (input probes' ``.txt``, output probes' ``.raw``).

Usage::

    from jawport.porting.artisynth.probes import read_probe
    probe = read_probe("recordings/stiffness/incforce.txt")
    probe.times_s                     # knot times on ArtiSynth's timeline (s)
    probe.values                      # (knots, N), in the file's units (ArtiSynth: mm, kg, s; force mN)
    probe.values_at([0.25, 0.75], rule="pre2014")   # interpolated as ArtiSynth does

The format, as ArtiSynth reads it (``NumericProbeBase.read``, ``Probe.scanTimeQuantity``):

- line 1 ``start stop scale``: a time token without a decimal point is an integer number of
  nanoseconds, one with a decimal point seconds; ``scale`` stretches time: knot (local) time
  tau is timeline time ``start + scale * tau``;
- line 2 ``ORDER N STEP``: the interpolation order (``Step``, ``Linear`` or ``Cubic`` in any
  case; ArtiSynth's ``Parabolic``, ``CubicStep``, ``SphericalLinear`` and ``SphericalCubic``
  are recognised and refused), the number N of values per knot, then ``explicit`` (every row
  starts with its knot time) or a knot time step (rows hold N values; knot k at k * STEP);
- then one knot a line: ``t v1 ... vN`` or ``v1 ... vN``; ``#`` starts a comment.

Output probes write the same layout (``Linear N explicit``); ArtiSynth's headerless text
exports of output probes (``.raw`` files whose first line is already a row ``t v1 ... vN``,
e.g. the chewing recordings) are read as Linear probes starting at 0 with scale 1.

Stricter than ArtiSynth, which reads a token stream: a knot must sit on one line, a truncated
last row is an error (ArtiSynth silently drops it), and knot times must strictly increase
(ArtiSynth sorts them and lets a repeated time replace the earlier knot). Every error is a
:class:`~jawport.ground.errors.ConversionError` naming the file and line.

When a probe is loaded from an ``.art`` file, the ``.art``'s startTime, stopTime and scale
replace the header's (:func:`ProbeData.with_timing`); what the values drive or record comes from
the ``.art`` too (:mod:`jawport.porting.artisynth.probe_bindings`), as ``channels``.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from jawport.ground.errors import ConversionError
from jawport.ground.text_lines import SourceLine, last_line, parse_float, read_lines
from jawport.porting.artisynth.probe_interpolation import DEFAULT_RULE, KnotInterpolant

NANOSECONDS_TO_S = 1e-9
SUPPORTED_ORDERS = ("step", "linear", "cubic")
# Interpolation.Order names ArtiSynth accepts (exact case) that jawport does not interpolate.
UNSUPPORTED_ORDERS = ("Parabolic", "CubicStep", "SphericalLinear", "SphericalCubic")
INTEGER_TOKEN = re.compile(r"[+-]?[0-9]+")


@dataclass(frozen=True)
class ProbeChannel:
    """What a run of a probe's values drives (input probe) or records (output probe).

    ``property`` is ArtiSynth's property path (``models/jawmodel/frameMarkers/lowerincisor:externalForce``),
    ``component`` its component name (``lowerincisor``), ``quantity`` one of ``force``,
    ``position``, ``displacement``, ``velocity``, ``excitation`` or ``unknown``; vectors are in
    ArtiSynth's world frame (x left, y posterior, z up), in ``unit`` (``mN``, ``mm``, ``mm/s``,
    ``1``; None when unknown). The channel holds values ``first_column .. first_column + size``.
    """

    property: str
    component: str
    quantity: str
    unit: str | None
    first_column: int
    size: int

    @property  # type: ignore[operator]  # the field named property is an annotation: the builtin is not shadowed
    def columns(self) -> slice:
        return slice(self.first_column, self.first_column + self.size)


@dataclass(frozen=True, eq=False)
class ProbeData:
    """One probe file: timing (s), interpolation order, knots (local times, file units)."""

    path: Path
    start_s: float
    stop_s: float
    time_scale: float
    interpolation: str
    knot_times_s: np.ndarray
    values: np.ndarray
    time_step_s: float | None
    knot_lines: tuple[int, ...]
    has_header: bool = True
    channels: tuple[ProbeChannel, ...] = ()
    role: str = "input"

    @property
    def is_output(self) -> bool:
        """An output probe's record (``.raw``, or a NumericOutputProbe of the ``.art``)."""
        return self.role == "output"

    @property
    def value_count(self) -> int:
        return int(self.values.shape[1])

    @property
    def times_s(self) -> np.ndarray:
        """Knot times on ArtiSynth's timeline: start + scale * local time."""
        return self.start_s + self.time_scale * self.knot_times_s

    def local_times_s(self, times_s) -> np.ndarray:
        """ArtiSynth's virtual time (t - start) / scale at which a probe evaluates its knots."""
        return (np.asarray(times_s, dtype=float) - self.start_s) / self.time_scale

    def values_at(self, times_s, rule: str = DEFAULT_RULE) -> np.ndarray:
        """(len(times_s), N) values at timeline times, interpolated as ArtiSynth does.

        Outside the knots the end values hold (ArtiSynth's ``extendData``); ``rule`` chooses
        the cubic's end tangents (:mod:`~jawport.porting.artisynth.probe_interpolation`).
        """
        return self.interpolant(rule)(times_s)

    def interpolant(self, rule: str = DEFAULT_RULE) -> Callable[[Any], np.ndarray]:
        """:meth:`values_at` as a function of the timeline times, its knots prepared once (for
        a probe read at one time after another)."""
        if len(self.knot_times_s) == 0:
            raise ConversionError("the probe has no knots to interpolate", self.path)
        knots = KnotInterpolant.of(self.knot_times_s, self.values, self.interpolation, rule)
        return lambda times_s: knots(self.local_times_s(times_s))

    def with_timing(self, start_s: float, stop_s: float, time_scale: float) -> "ProbeData":
        """The same knots placed on the timeline by an ``.art`` file's startTime, stopTime, scale."""
        return dataclasses.replace(self, start_s=start_s, stop_s=stop_s, time_scale=time_scale)

    def with_channels(self, channels: tuple[ProbeChannel, ...]) -> "ProbeData":
        return dataclasses.replace(self, channels=tuple(channels))

    def with_role(self, role: str) -> "ProbeData":
        return dataclasses.replace(self, role=role)


def read_probe(path: Path) -> ProbeData:
    """Read an ArtiSynth numeric probe file; see the module docstring."""
    path = Path(path)
    lines = _content_lines(path)
    if not lines:
        raise ConversionError("expected 'start stop scale' on the first line, found an empty file", path,
                              last_line(path))
    if path.suffix == ".raw" and _is_row(lines[0]) and (len(lines) < 2 or _is_row(lines[1])):
        return _headerless(path, lines)
    start_s, stop_s, scale = _header(lines[0])
    if len(lines) < 2:
        raise ConversionError("expected 'ORDER N explicit|STEP' after the header, found the end of the file",
                              path, lines[0].number + 1)
    order, count, step = _layout(lines[1])
    if len(lines) < 3:
        raise ConversionError("expected knot rows after this line, found the end of the file", path, lines[1].number)
    times, values = _knots(lines[2:], count, step)
    return ProbeData(path, start_s, stop_s, scale, order, times, values, step,
                     tuple(line.number for line in lines[2:]), role=_role(path))


def _role(path: Path) -> str:
    return "output" if path.suffix == ".raw" else "input"


def _content_lines(path: Path) -> list[SourceLine]:
    """Non-empty lines with ``#`` comments removed, split on white space."""
    lines = []
    for number, raw in enumerate(read_lines(path), start=1):
        fields = tuple(raw.split("#", 1)[0].split())
        if fields:
            lines.append(SourceLine(path, number, fields))
    return lines


def _is_row(line: SourceLine) -> bool:
    try:
        [float(field) for field in line.fields]
    except ValueError:
        return False
    return len(line.fields) >= 2


def _header(line: SourceLine) -> tuple[float, float, float]:
    if len(line.fields) != 3:
        raise line.error(f"expected the header 'start stop scale' (3 fields), found {len(line.fields)} "
                         f"field(s) {' '.join(line.fields)!r}")
    start_s, stop_s = (time_token_s(token, line, f"the {what} time (integer ns or decimal s)")
                       for token, what in zip(line.fields, ("start", "stop")))
    scale = parse_float(line.fields[2], line, "the time scale")
    if scale <= 0:
        raise line.error(f"expected a positive time scale, found {line.fields[2]!r}")
    if stop_s < start_s:
        raise line.error(f"the stop time {stop_s:g} s is before the start time {start_s:g} s")
    return start_s, stop_s, scale


def time_token_s(token: str, line: SourceLine, what: str) -> float:
    """ArtiSynth's rule (``Probe.scanTimeQuantity``): an integer token is nanoseconds, one with a
    decimal point seconds; ``what`` names the value in the error of a token that is neither."""
    if INTEGER_TOKEN.fullmatch(token):
        return parse_float(token, line, what) * NANOSECONDS_TO_S
    return parse_float(token, line, what)


def _layout(line: SourceLine) -> tuple[str, int, float | None]:
    if len(line.fields) != 3:
        raise line.error(f"expected 'ORDER N explicit' or 'ORDER N STEP' (3 fields), found {len(line.fields)}")
    word, count, step = line.fields
    order = _order(word, line)
    if not (count.isascii() and count.isdigit()) or int(count) < 1:
        raise line.error(f"expected the number of values per knot (a whole number >= 1), found {count!r}")
    if step == "explicit":
        return order, int(count), None
    time_step = parse_float(step, line, "the knot time step (or 'explicit')")
    if time_step <= 0:
        raise line.error(f"expected a positive knot time step or 'explicit', found {step!r}")
    return order, int(count), time_step


def _order(word: str, line: SourceLine) -> str:
    if word.lower() in SUPPORTED_ORDERS:
        return word.lower()
    if word in UNSUPPORTED_ORDERS:
        raise line.error(f"ArtiSynth's {word} interpolation is not supported (jawport interpolates "
                         "Step, Linear and Cubic)")
    raise line.error(f"unknown interpolation {word!r} (expected Step, Linear, Cubic, Parabolic, CubicStep, "
                     "SphericalLinear or SphericalCubic)")


def _knots(rows: list[SourceLine], count: int, step: float | None) -> tuple[np.ndarray, np.ndarray]:
    width = count + (1 if step is None else 0)
    times: list[float]
    values: list[list[float]]
    times, values = [], []
    for index, line in enumerate(rows):
        if len(line.fields) != width:
            raise line.error(_row_count_message(line, width, count, step, index == len(rows) - 1))
        numbers = [parse_float(field, line, _column_name(k, step)) for k, field in enumerate(line.fields)]
        time = numbers[0] if step is None else index * step
        if times and not time > times[-1]:
            raise line.error(f"knot time {time:g} s does not follow the previous knot's {times[-1]:g} s "
                             "(knot times must increase)")
        times.append(time)
        values.append(numbers[1:] if step is None else numbers)
    return np.array(times, dtype=float), np.array(values, dtype=float).reshape(len(rows), count)


def _row_count_message(line: SourceLine, width: int, count: int, step: float | None, last: bool) -> str:
    expected = f"a time and {count} value(s)" if step is None else f"{count} value(s)"
    found = f"found {len(line.fields)} field(s)"
    if last and len(line.fields) < width:
        return f"truncated row: expected {expected}, {found}"
    return f"wrong number of columns: expected {expected} ({width} fields), {found}"


def _column_name(index: int, step: float | None) -> str:
    if step is None:
        return "the knot time" if index == 0 else f"value {index}"
    return f"value {index + 1}"


def _headerless(path: Path, lines: list[SourceLine]) -> ProbeData:
    """A ``.raw`` text export without header: rows ``t v1 ... vN``, Linear, start 0, scale 1."""
    count = len(lines[0].fields) - 1
    times, values = _knots(lines, count, None)
    return ProbeData(path, 0.0, float(times[-1]), 1.0, "linear", times, values, None,
                     tuple(line.number for line in lines), has_header=False, role="output")
