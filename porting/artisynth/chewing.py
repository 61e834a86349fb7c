"""ArtiSynth's chewing recordings (``leftchew/``, ``hingeopenchew/``): the excitations that drove them
and what they recorded.

:func:`probe_excitations` evaluates the active excitation input probes of the recording's ``.art``
file as ArtiSynth applies them: a probe drives its muscle (``axialSprings/<muscle>:excitation``) or
exciter (``exciters/<side><group>``, ``exciters/bi_<group>``: every muscle of the group on that side
or both) between its start and stop times, its knots placed by the ``.art``'s start and scale and
interpolated by the pre-2014 cubic (docs/artisynth.md) and clipped to [0, 1] as ``Muscle.setExcitation``
clips it; outside [start, stop] the muscle has its rest excitation (the recordings show 0 from the
first millisecond after a probe's stop). A muscle's net excitation is its own plus that of every
exciter driving it (``ExcitationUtils.combine``, rule Sum). :func:`read_chewing_recording` reads the
output probes (``.raw``: time, then values, ``%8.2f``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.ground.errors import ConversionError
from jawport.ground.text_lines import SourceLine, parse_float, read_lines
from jawport.models.types import JawModel
from jawport.porting.artisynth.probe_bindings import read_probe_bindings
from jawport.porting.artisynth.probes import ProbeData, read_probe

EXCITATION = ":excitation"
# The chewing recordings and the .art file of each that ArtiSynth can load.
CHEWING_ART = {"leftchew": "leftchew.art", "hingeopenchew": "1hingeopenchewtrans.art"}
# The closers' excitation at rest in the recordings: their recorded force at t = 1 ms is 0.001 of
# their maximal force each (musclesForceNorm.raw); the current sources leave it at 0.
CLOSERS_REST_EXCITATION = 0.001
CLOSER_GROUP = "close"


@dataclass(frozen=True)
class DrivenProbe:
    """One active excitation probe: its data (timing from the ``.art``), the muscles it drives
    (indices into the model's muscles) and whether it drives them through an exciter."""

    probe: ProbeData
    muscles: tuple[int, ...]
    exciter: bool


@dataclass(frozen=True)
class ProbeExcitations:
    """The net excitation of every muscle (model order) over time, as the recording's probes drive it."""

    names: tuple[str, ...]
    rest: np.ndarray
    probes: tuple[DrivenProbe, ...]
    rule: str = "pre2014"

    def __call__(self, time_s: float) -> np.ndarray:
        return self.at(np.array([time_s]))[0]

    def at(self, times_s: np.ndarray) -> np.ndarray:
        """(len(times_s), muscles) net excitations."""
        times = np.asarray(times_s, float)
        own = np.repeat(self.rest[None], len(times), axis=0)
        sources = np.zeros_like(own)
        for driven in self.probes:
            probe = driven.probe
            values = np.clip(probe.values_at(times, self.rule)[:, 0], 0.0, 1.0)
            running = (times >= probe.start_s) & (times <= probe.stop_s)
            for k in driven.muscles:
                if driven.exciter:
                    sources[:, k] += np.where(running, values, 0.0)
                else:
                    own[:, k] = np.where(running, values, own[:, k])
        return own + sources

    def with_sides_exchanged(self) -> "ProbeExcitations":
        """The same probes driving the other side's muscles (``l<muscle>`` for ``r<muscle>`` and the
        reverse): how the chewing recordings' labels are read (docs/artisynth.md)."""
        index = {name: k for k, name in enumerate(self.names)}
        other = [index.get(other_side(name), k) for k, name in enumerate(self.names)]
        probes = tuple(DrivenProbe(d.probe, tuple(other[k] for k in d.muscles), d.exciter) for d in self.probes)
        return ProbeExcitations(self.names, self.rest[other], probes, self.rule)

    def trace(self, times_s: np.ndarray) -> dict[str, np.ndarray]:
        values = self.at(times_s)
        return {name: values[:, k] for k, name in enumerate(self.names)}


def probe_excitations(art: Path, model: JawModel, rest_excitation: float = CLOSERS_REST_EXCITATION,
                      rule: str = "pre2014") -> ProbeExcitations:
    """The excitations the active input probes of ``art`` give ``model``'s muscles; the closers rest
    at ``rest_excitation``."""
    names = tuple(m.name for m in model.muscles)
    index = {name: k for k, name in enumerate(names)}
    closers = next((g.muscles for g in model.groups if g.name == CLOSER_GROUP), ())
    rest = np.array([rest_excitation if name in closers else 0.0 for name in names])
    driven = []
    for binding in read_probe_bindings(art):
        if binding.role != "input" or not binding.active:
            continue
        paths = [path for path in binding.properties if path.endswith(EXCITATION)]
        targets = [k for path in paths for k in _targets(path, model, index)]
        if targets:
            driven.append(DrivenProbe(binding.bind(read_probe(binding.attached_file)), tuple(targets),
                                      any("/exciters/" in path for path in paths)))
    return ProbeExcitations(names, rest, tuple(driven), rule)


def other_side(name: str) -> str:
    """The muscle of the other side: ``l<muscle>`` for ``r<muscle>`` and the reverse."""
    return {"l": "r", "r": "l"}.get(name[:1], name[:1]) + name[1:]


def _targets(path: str, model: JawModel, index: dict[str, int]) -> list[int]:
    """The muscles an excitation property drives (none when the model has no such component)."""
    parts = path[: -len(EXCITATION)].split("/")
    kind, name = (parts[-2], parts[-1]) if len(parts) >= 2 else ("", parts[-1])
    if kind == "axialSprings":
        return [index[name]] if name in index else []
    if kind != "exciters":
        return []
    if name in index:
        return [index[name]]
    side, group = ("", name[3:]) if name.startswith("bi_") else (name[:1], name[1:])
    members = next((g.muscles for g in model.groups if g.name == group), ())
    return [index[m] for m in members if m in index and (not side or m.startswith(side))]


@dataclass(frozen=True)
class RecordedRun:
    """Output probes of a chewing recording: times (s) and the values of each ``.raw`` file."""

    folder: Path
    times_s: dict[str, np.ndarray]
    values: dict[str, np.ndarray]

    def series(self, stem: str) -> tuple[np.ndarray, np.ndarray]:
        return self.times_s[stem], self.values[stem]


RAW_FILES = ("incisorDisp", "hyoidDisp", "ltmjDisp", "rtmjDisp", "rightBolusForce", "leftBolusForce",
             "jawConForces", "musclesExcitation", "musclesForceNorm")


def read_chewing_recording(folder: Path) -> RecordedRun:
    """The ``.raw`` output probes of a chewing recording folder (each a table: time, values)."""
    folder = Path(folder)
    times, values = {}, {}
    for stem in RAW_FILES:
        table = read_raw_table(folder / f"{stem}.raw")
        times[stem], values[stem] = table[:, 0], table[:, 1:]
    return RecordedRun(folder, times, values)


def read_raw_table(path: Path) -> np.ndarray:
    """An output probe's ``.raw`` file: rows of numbers (white-space separated, no quoting), the same
    count on every row; a bad row is refused at its line."""
    path = Path(path)
    rows, width = [], None
    for number, text in enumerate(read_lines(path), start=1):
        fields = text.split()
        if not fields:
            continue
        line = SourceLine(path, number, tuple(fields))
        width = len(fields) if width is None else width
        if len(fields) != width or width < 2:
            raise line.error(f"expected {max(width, 2)} numbers (time, values) as on the first row, "
                             f"found {len(fields)}")
        rows.append([parse_float(f, line, "a number") for f in fields])
    if not rows:
        raise ConversionError("expected rows of numbers (time, values), found none", path, 1)
    return np.array(rows)
