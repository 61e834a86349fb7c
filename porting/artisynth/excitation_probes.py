"""The excitation input probes of an ``.art`` file as each muscle's net excitation over time.

Usage::

    from jawport.porting.artisynth.excitation_probes import art_excitations
    found = art_excitations("leftchew/leftchew.art", step_s=0.001, rule="pre2014")
    found.times_s                  # 0, 0.001, ... up to the latest stop time of an active probe
    found.excitations["rsm"]       # its net excitation at those times
    found.skipped                  # the probes left out: inactive, or driving something else

As ArtiSynth runs them (``docs/artisynth.md``): an active input probe sets its property at each
step's end time t when start <= t <= stop, interpolating its knots (the probe's order and the cubic
``rule``); outside that window the property keeps the value last set (0 before any probe set it),
so after its stop a probe's last value holds; probes later in the file set theirs after earlier
ones. An inactive probe (``active=false``) sets nothing. A probe drives a muscle
(``axialSprings/<muscle>:excitation``) or an exciter (``exciters/<exciter>:excitation``) of the
model; the exciters are expanded to their muscles by :mod:`~jawport.porting.artisynth.exciters`.
A probe naming a muscle or exciter that ArtiSynth's JawModel does not build is refused at its line
in the ``.art``, as ArtiSynth would fail to load it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.ground.errors import ConversionError
from jawport.ground.limits import MAX_ROWS_VARIABLE, max_rows
from jawport.models.shipped import hannam2008_folder
from jawport.porting.artisynth.exciters import Exciters, jaw_model_exciters, net_excitations
from jawport.porting.artisynth.probe_bindings import ProbeBinding, read_probe_bindings
from jawport.porting.artisynth.probe_interpolation import DEFAULT_RULE
from jawport.porting.artisynth.probes import ProbeData, read_probe

EXCITATION = "excitation"
DRIVEN_LISTS = {"axialSprings": "muscle", "exciters": "exciter"}
TIME_TOLERANCE_S = 1e-9
# Whether a probe's last value holds after its stop time (current ArtiSynth), or the property reads 0
# from the first step after it (the ArtiSynth that recorded the chewing runs, seen in the recordings).
HOLDS_AFTER_STOP = {"current": True, "pre2014": False}


@dataclass(frozen=True, eq=False)
class ArtExcitations:
    """Net excitations of the muscles an ``.art``'s active probes reach, sampled on ``times_s``."""

    art: Path
    times_s: np.ndarray
    excitations: dict[str, np.ndarray]
    probes: tuple[ProbeBinding, ...]
    skipped: tuple[tuple[ProbeBinding, str], ...]
    exciters: Exciters


def art_excitations(art: Path, step_s: float = 0.001, rule: str = DEFAULT_RULE,
                    model_folder: Path | None = None, rest: Mapping[str, float] | None = None) -> ArtExcitations:
    """Every active excitation input probe of ``art`` applied as ArtiSynth applies it, every ``step_s``
    from 0 to the latest stop, expanded to net muscle excitations by the exciters of ``model_folder``'s
    tables (default: the embedded model's); ``rest``: a muscle's own excitation where no probe sets it
    (default 0)."""
    art = Path(art)
    exciters = jaw_model_exciters(model_folder or hannam2008_folder())
    chosen, skipped = _excitation_probes(art, read_probe_bindings(art), exciters)
    if not chosen:
        raise ConversionError("no active input probe of this file drives a muscle or exciter excitation", art,
                              skipped[0][0].line if skipped else 1)
    latest = max((binding for binding, _, _ in chosen), key=lambda binding: binding.stop_s)
    stop_s = latest.stop_s
    if not stop_s / step_s <= max_rows():
        raise ConversionError(f"probe {latest.name.strip()!r} stops at {stop_s:g} s: {stop_s / step_s:.3g} rows at "
                              f"a step of {step_s:g} s, over the limit of {max_rows():g} (${MAX_ROWS_VARIABLE})",
                              art, latest.line)
    times = np.arange(int(np.floor(stop_s / step_s + TIME_TOLERANCE_S)) + 1) * step_s
    own = _applied_values(chosen, times, rule, rest or {})
    return ArtExcitations(art, times, net_excitations(exciters, own), tuple(b for b, _, _ in chosen),
                          tuple(skipped), exciters)


def _excitation_probes(art: Path, bindings, exciters: Exciters):
    """(binding, its data, the muscles or exciters it drives) of the active probes that drive excitations;
    (binding, why) of the others."""
    chosen, skipped = [], []
    for binding in bindings:
        targets = [_driven(binding, path, exciters) for path in binding.properties]
        if binding.role != "input" or not targets or None in targets:
            skipped.append((binding, "drives no muscle or exciter excitation"))
        elif not binding.active:
            skipped.append((binding, "inactive"))
        elif not binding.identity_drivers:
            raise ConversionError(f"probe {binding.name.strip()!r} passes its values through driver expressions; "
                                  "jawport reads probes whose drivers are their variables (\"V0\" ...)",
                                  binding.art, binding.line)
        else:
            chosen.append((binding, _probe_data(binding, len(targets)), tuple(targets)))
    return chosen, skipped


def _driven(binding: ProbeBinding, path: str, exciters: Exciters) -> str | None:
    """The muscle or exciter ``path`` sets the excitation of, or None for another property."""
    component, _, name = path.rpartition(":")
    parts = component.rstrip("/").split("/")
    if name != EXCITATION or len(parts) < 2 or parts[-2] not in DRIVEN_LISTS:
        return None
    target, kind = parts[-1], DRIVEN_LISTS[parts[-2]]
    known = target in exciters.muscles if kind == "muscle" else target in exciters.targets
    if not known:
        raise ConversionError(f"probe {binding.name.strip()!r} drives {parts[-2]}/{target}: JawModel builds no "
                              f"{kind} of that name", binding.art, binding.line)
    return target


def _probe_data(binding: ProbeBinding, properties: int) -> ProbeData:
    try:
        probe = binding.bind(read_probe(binding.attached_file))
    except ConversionError as error:
        if error.line is not None:
            raise
        raise ConversionError(f"probe {binding.name.strip()!r} attaches {str(error.path)!r}: {error.message}",
                              binding.art, binding.line) from None
    if probe.value_count != properties:
        raise ConversionError(f"expected {properties} value(s) per knot, one per excitation the probe "
                              f"{binding.name.strip()!r} drives, found {probe.value_count}",
                              probe.path, probe.knot_lines[0])
    return probe


def _applied_values(chosen, times: np.ndarray, rule: str, rest: Mapping[str, float]) -> dict[str, np.ndarray]:
    """Each driven muscle's or exciter's own excitation at ``times``: the value the probe that set it
    last (at the latest step time not after t; the later probe of the file at equal times) gave it, its
    ``rest`` value where none does (every muscle of ``rest`` included)."""
    values: dict[str, np.ndarray] = {name: np.full(len(times), float(value)) for name, value in rest.items()}
    set_at: dict[str, np.ndarray] = {}
    for binding, probe, targets in chosen:
        within = times >= binding.start_s - TIME_TOLERANCE_S
        if not HOLDS_AFTER_STOP[rule]:
            within &= times <= binding.stop_s + TIME_TOLERANCE_S
        applied = np.where(within, np.minimum(times, binding.stop_s), -np.inf)
        sampled = probe.values_at(np.where(np.isfinite(applied), applied, binding.start_s), rule)
        for column, name in enumerate(targets):
            current = values.setdefault(name, np.zeros(len(times)))
            latest = set_at.setdefault(name, np.full(len(times), -np.inf))
            take = np.isfinite(applied) & (applied >= latest)
            current[take], latest[take] = sampled[take, column], applied[take]
    return values
