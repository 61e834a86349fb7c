"""ArtiSynth's recorded runs: the ``.art`` probe file and the probes' data, as ArtiSynth reads them.

An ``.art`` file (``docs/artisynth.md``) is a bracketed list of probes, each a type name and a
block of ``key=value`` entries, where a value is a word, a quoted string, a bracketed list or a
typed block. :func:`read_art_file` parses it whole (errors name the file and line) into
:class:`ArtProbe` records. :func:`read_recording` reads a recording of the lower incisor
under an incisor load (``stiffness/``): the conditions come from the ``.art`` file (which
property the load drives and on which marker, its data file, start, stop and time scale; which
property is recorded, how often), the knots and the recorded displacements from the probes'
files.

Times: a time token without a decimal point is in nanoseconds, one with a decimal point in
seconds (ArtiSynth's ``Probe.scanTimeQuantity``); a probe read from an ``.art`` file takes its
start, stop and time scale from the ``.art``, its interpolation and knots from its data file.
Units are ArtiSynth's: mm, and mN (kg*mm/s^2) for forces; the frame is ArtiSynth's world
(x left, y posterior, z up). The recording starts from the model as it is built (ICP, at
rest): the ``.art`` sets no state.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from jawport.errors import ConversionError
from jawport.text_lines import read_text

NANOSECONDS = 1e-9
TOKEN = re.compile(r'"[^"]*"|\[|\]|=|[^\s\[\]=]+')
CubicEnds = Literal["pre2014", "current"]
MN_TO_N = 1e-3


@dataclass(frozen=True)
class ArtProbe:
    """One probe of an ``.art`` file: its type, name, times (s), bound properties and data file."""

    kind: str
    name: str
    start_s: float
    stop_s: float
    time_scale: float
    properties: tuple[str, ...]
    attached_file: str | None
    update_interval_s: float | None
    active: bool
    model: str | None


@dataclass(frozen=True)
class _Token:
    text: str
    line: int


def _tokens(path: Path) -> list[_Token]:
    tokens = []
    for number, line in enumerate(read_text(path).splitlines(), start=1):
        tokens.extend(_Token(m.group(0), number) for m in TOKEN.finditer(line))
    return tokens


class _Parser:
    """Recursive descent over the tokens of an ``.art`` file."""

    def __init__(self, path: Path):
        self.path, self.tokens, self.at = path, _tokens(path), 0

    def error(self, expected: str) -> ConversionError:
        token = self.tokens[min(self.at, len(self.tokens) - 1)] if self.tokens else _Token("end of file", 1)
        found = "end of file" if self.at >= len(self.tokens) else repr(token.text)
        return ConversionError(f"expected {expected}, found {found}", self.path, token.line)

    def peek(self, offset: int = 0) -> str | None:
        index = self.at + offset
        return self.tokens[index].text if index < len(self.tokens) else None

    def take(self, expected: str | None = None) -> _Token:
        if self.at >= len(self.tokens) or (expected is not None and self.peek() != expected):
            raise self.error(repr(expected) if expected else "a token")
        self.at += 1
        return self.tokens[self.at - 1]

    def items(self) -> list:
        """``[ ... ]``: a list of values, or (key, value) pairs when the items are ``key=value``."""
        self.take("[")
        items = []
        while self.peek() != "]":
            if self.peek() is None:
                raise self.error("']'")
            if self.peek(1) == "=":
                key = self.take().text
                self.take("=")
                items.append((key, self.value()))
            else:
                items.append(self.value())
        self.take("]")
        return items

    def value(self):
        if self.peek() == "[":
            return self.items()
        word = self.take()
        if word.text in ("]", "="):
            raise ConversionError(f"expected a value, found {word.text!r}", self.path, word.line)
        if self.peek() == "[":
            return (word.text, self.items())
        return word.text.strip('"')


def _time_s(text: str, path: Path) -> float:
    """ArtiSynth's rule: an integer token is nanoseconds, one with a decimal point seconds."""
    try:
        return int(text) * NANOSECONDS if text.lstrip("+-").isdigit() else float(text)
    except ValueError:
        raise ConversionError(f"expected a time, found {text!r}", path) from None


def _probe(kind: str, entries: list, path: Path) -> ArtProbe:
    fields = dict(e for e in entries if isinstance(e, tuple))
    properties = fields.get("props", [])
    interval = fields.get("updateInterval")
    return ArtProbe(
        kind=kind, name=str(fields.get("name", "")),
        start_s=_time_s(fields.get("startTime", "0.0"), path),
        stop_s=_time_s(fields.get("stopTime", "0.0"), path),
        time_scale=float(fields.get("scale", "1.0")),
        properties=tuple(p for p in properties if isinstance(p, str)),
        attached_file=fields.get("attachedFile"),
        update_interval_s=None if interval is None else _time_s(interval, path),
        active=fields.get("active", "true") != "false",
        model=fields.get("model"))


def read_art_file(path: Path) -> tuple[ArtProbe, ...]:
    """Every probe of an ArtiSynth ``.art`` file."""
    path = Path(path)
    parser = _Parser(path)
    entries = parser.items()
    if parser.peek() is not None:
        raise parser.error("end of file")
    probes = []
    for entry in entries:
        if not (isinstance(entry, tuple) and isinstance(entry[1], list)):
            raise ConversionError(f"expected a probe (a type name and a [ ] block), found {entry!r}", path)
        probes.append(_probe(entry[0], entry[1], path))
    return tuple(probes)


# ---------------------------------------------------------------- probe data files


@dataclass(frozen=True)
class ProbeKnots:
    """The knots of a probe data file: interpolation order and (local) knot times, values."""

    order: str
    times_s: np.ndarray
    values: np.ndarray


def _read_knots(path: Path) -> ProbeKnots:
    """``start stop scale`` / ``ORDER N explicit`` / rows ``t v1..vN`` (start, stop and scale are
    the ``.art``'s, so line 1 is skipped). To be replaced by the project's probe-file reader."""
    rows = [line.split() for line in read_text(path).splitlines() if line.strip() and not line.startswith("#")]
    if len(rows) < 3 or len(rows[1]) != 3 or rows[1][2] != "explicit":
        raise ConversionError("expected 'start stop scale', 'ORDER N explicit' and knot rows", path)
    width = int(rows[1][1])
    try:
        data = np.array([[float(v) for v in row] for row in rows[2:]])
    except ValueError as error:
        raise ConversionError(f"knot rows must be numbers ({error})", path) from None
    if data.shape[1] != width + 1:
        raise ConversionError(f"expected a time and {width} values a row", path)
    return ProbeKnots(rows[1][0].lower(), data[:, 0], data[:, 1:])


# ---------------------------------------------------------------- ArtiSynth's cubic


@dataclass(frozen=True)
class CubicProbe:
    """A ``Cubic`` input probe: Hermite cubic between knots, Catmull-Rom tangents inside.

    ``ends="pre2014"``: the rule of the ArtiSynth that recorded ``stiffness/`` (tangent 0 at the
    first knot, a phantom knot of value 0 at 2 t_n - t_(n-1) after the last); ``"current"``:
    one-sided end tangents. Before the first and after the last knot the end values hold.
    Values in the probe's units, at global times (``(t - start) / time_scale`` local).
    """

    knots: ProbeKnots
    start_s: float
    time_scale: float
    ends: CubicEnds = "pre2014"

    def tangents(self) -> np.ndarray:
        t, v = self.knots.times_s, self.knots.values
        tangents = np.empty_like(v)
        tangents[1:-1] = (v[2:] - v[:-2]) / (t[2:] - t[:-2])[:, None]
        if self.ends == "current":
            tangents[0] = (v[1] - v[0]) / (t[1] - t[0])
            tangents[-1] = (v[-1] - v[-2]) / (t[-1] - t[-2])
        else:
            tangents[0] = 0.0
            tangents[-1] = (0.0 - v[-2]) / (2 * t[-1] - t[-2] - t[-2])
        return tangents

    def at_times(self, times_s) -> np.ndarray:
        """Values (n x N) at global times."""
        t, v = self.knots.times_s, self.knots.values
        local = np.clip((np.asarray(times_s, dtype=float) - self.start_s) / self.time_scale, t[0], t[-1])
        k = np.clip(np.searchsorted(t, local, side="right") - 1, 0, len(t) - 2)
        width = (t[k + 1] - t[k])[:, None]
        s = ((local - t[k])[:, None]) / width
        m = self.tangents()
        h00, h01 = 2 * s**3 - 3 * s**2 + 1, -2 * s**3 + 3 * s**2
        h10, h11 = (s**3 - 2 * s**2 + s) * width, (s**3 - s**2) * width
        return h00 * v[k] + h01 * v[k + 1] + h10 * m[k] + h11 * m[k + 1]

    def __call__(self, time_s: float) -> np.ndarray:
        return self.at_times([time_s])[0]


@dataclass(frozen=True)
class ScaledLoad:
    """A load in N from a probe in mN (the boundary between ArtiSynth's and jawport's units)."""

    probe: CubicProbe

    def at_times(self, times_s) -> np.ndarray:
        return self.probe.at_times(times_s) * MN_TO_N

    def __call__(self, time_s: float) -> np.ndarray:
        return self.at_times([time_s])[0]


# ---------------------------------------------------------------- a recorded incisor run


@dataclass(frozen=True)
class MarkerLoadRecording:
    """A recorded run of a marker under a point load, its conditions from the ``.art`` file.

    ``load_property`` / ``output_property`` are the ArtiSynth property paths; ``marker`` the
    frame marker both name; ``load`` the load (N, ArtiSynth world axes) as the recording's
    ArtiSynth interpolated it; ``times_s`` and ``displacement_mm`` the recorded marker
    displacement from its ICP position (mm, ArtiSynth frame).
    """

    name: str
    art_file: Path
    model: str
    marker: str
    load_property: str
    output_property: str
    load: ScaledLoad
    duration_s: float
    output_interval_s: float
    times_s: np.ndarray
    displacement_mm: np.ndarray
    initial_pose: str = "ICP, at rest (the .art file sets no state)"
    units: str = "mm; load in mN in the files (N here); ArtiSynth world frame (x left, y posterior, z up)"


def _marker_of(prop: str, suffix: str, path: Path) -> tuple[str, str]:
    match = re.fullmatch(r"(?:(.*)/)?frameMarkers/([^/:]+):" + suffix, prop)
    if not match:
        raise ConversionError(f"expected a frameMarkers/<marker>:{suffix} property, found {prop!r}", path)
    return match.group(1) or "", match.group(2)


def _one(probes, kind: str, suffix: str, path: Path) -> ArtProbe:
    found = [p for p in probes if p.kind.endswith(kind) and p.active
             and len(p.properties) == 1 and p.properties[0].endswith(":" + suffix)]
    if len(found) != 1:
        raise ConversionError(f"expected one active {kind} of a marker's {suffix}, found {len(found)}", path)
    return found[0]


def _recorded(path: Path) -> tuple[np.ndarray, np.ndarray]:
    knots = _read_knots(path)
    return knots.times_s, knots.values


def read_recording(art_file: Path, ends: CubicEnds = "pre2014") -> MarkerLoadRecording:
    """A recording whose ``.art`` drives a marker's ``externalForce`` and records its
    ``displacement`` (``stiffness/0probes.art``)."""
    art_file = Path(art_file)
    probes = read_art_file(art_file)
    load = _one(probes, "NumericInputProbe", "externalForce", art_file)
    output = _one(probes, "NumericOutputProbe", "displacement", art_file)
    model, marker = _marker_of(load.properties[0], "externalForce", art_file)
    if _marker_of(output.properties[0], "displacement", art_file)[1] != marker:
        raise ConversionError("the load and the recorded displacement name different markers", art_file)
    knots = _read_knots(art_file.parent / load.attached_file)
    if knots.order != "cubic":
        raise ConversionError(f"expected a Cubic load, found {knots.order!r}", art_file.parent / load.attached_file)
    times, values = _recorded(art_file.parent / output.attached_file)
    return MarkerLoadRecording(
        name=art_file.parent.name, art_file=art_file, model=load.model or model, marker=marker,
        load_property=load.properties[0], output_property=output.properties[0],
        load=ScaledLoad(CubicProbe(knots, load.start_s, load.time_scale, ends)),
        duration_s=min(load.stop_s, output.stop_s), output_interval_s=output.update_interval_s,
        times_s=times, displacement_mm=values)
