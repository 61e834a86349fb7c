"""ArtiSynth's probes as OpenSim files: what ``jawport artisynth-probe`` writes, one function per kind.

- :func:`probe_storage`: one probe data file, sampled on ArtiSynth's timeline, as a ``.mot`` /
  ``.sto``, or as a force on a marker with its OpenSim ExternalLoads file beside it;
- :func:`art_controls`: every excitation input probe of an ``.art`` file as one controls storage;
- :func:`jaws3d_motion`: a JAWS3D recording's jaw pose probes as the two-DOF TMJ's coordinates.

Each writes its file(s) and returns what it read and wrote (the command line prints it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from jawport.ground.errors import ConversionError, ModelError
from jawport.ground.limits import check_count
from jawport.porting.artisynth.probe_interpolation import DEFAULT_RULE

STORAGE_SUFFIXES = (".mot", ".sto")
DEFAULT_STEP_S = 0.001
LOADS_SUFFIX = "_external_loads.xml"
KNOTS: Literal["knots"] = "knots"
Step = float | Literal["knots"]


@dataclass(frozen=True)
class ProbeStorage:
    """A probe written as storage: the bound probe, its samples, the step (or ``"knots"``), the
    interpolation rule and the files written (the storage, and the ExternalLoads file of a force)."""

    probe: Any
    samples: Any
    step: Step
    rule: str
    written: tuple[Path, ...]


@dataclass(frozen=True)
class ArtControls:
    """An ``.art`` file's excitation probes as controls: what was found, the columns written, the
    step and rule, and the file."""

    found: Any
    columns: dict[str, np.ndarray]
    step_s: float
    rule: str
    path: Path
    sides_exchanged: bool = False


@dataclass(frozen=True)
class Jaws3dMotion:
    """A JAWS3D recording as the two-DOF TMJ's coordinates: the pose times, the motion (with how far
    the incisor's path lies off the TMJ's reach, and where the coordinates saturate), and the file."""

    times_s: np.ndarray
    motion: Any
    path: Path


def check_storage_name(output: Path) -> None:
    if Path(output).suffix not in STORAGE_SUFFIXES:
        raise ConversionError(f"the output must be a .mot or .sto file, got {Path(output).suffix or 'no suffix'}",
                              output)


def probe_storage(probe_file: Path, output: Path, art: Path | None = None, step: Step | None = None,
                  interpolation: str | None = None, quantity: str | None = None, force_on: str | None = None,
                  model: Path | None = None) -> ProbeStorage:
    """``probe_file`` sampled every ``step`` s (default: 0.001 for an input probe, the knots of an
    output probe) as ``output``; with ``force_on``, a force on that marker (of ``model``, default the
    embedded model), its ExternalLoads file beside ``output``."""
    from jawport.porting.probe_loads import probe_samples

    check_storage_name(output)
    probe = _bound_probe(probe_file, art, quantity, force_on)
    chosen: Step = step if step is not None else (KNOTS if probe.is_output else DEFAULT_STEP_S)
    if chosen != KNOTS:
        check_count((probe.stop_s - probe.start_s) / float(chosen), "rows of the probe's samples (its span / --step)")
    rule = interpolation or DEFAULT_RULE
    samples = probe_samples(probe, None if chosen == KNOTS else float(chosen), rule)
    if force_on:
        written = _write_loads(Path(output), probe, samples, force_on, model)
    else:
        written = _write_columns(Path(output), probe, samples)
    return ProbeStorage(probe, samples, chosen, rule, written)


def _bound_probe(probe_file: Path, art: Path | None, quantity: str | None, force_on: str | None):
    from jawport.porting.artisynth.probe_bindings import bound_probe
    from jawport.porting.probe_loads import declared_channels

    probe = bound_probe(probe_file, art)
    if quantity is None:
        return probe
    if probe.channels:
        raise ConversionError(f"--quantity: the .art already says what the values are "
                              f"({', '.join(c.quantity for c in probe.channels)})", probe_file)
    return probe.with_channels(declared_channels(probe, quantity, force_on or "probe"))


def _write_columns(output: Path, probe, samples) -> tuple[Path, ...]:
    from jawport.porting.formats.storage import write_storage
    from jawport.porting.probe_loads import probe_columns

    return (write_storage(output, probe.path.stem, samples.times_s, probe_columns(probe, samples)),)


def _write_loads(output: Path, probe, samples, marker: str, model: Path | None) -> tuple[Path, ...]:
    from jawport.porting.formats.external_loads import write_external_loads
    from jawport.porting.probe_loads import marker_force_loads, osim_marker, shipped_marker
    from jawport.porting.simulation import model_file

    body, point = shipped_marker(marker) if model is None else osim_marker(model_file(model, "opensim"), marker)
    loads = marker_force_loads(probe, samples, marker, body, point)
    xml = output.with_name(output.stem + LOADS_SUFFIX)
    write_external_loads(xml, loads, output)
    return output, xml


def art_controls(art: Path, output: Path, step_s: float | None = None, interpolation: str | None = None,
                 model: Path | None = None, exchange_sides: bool = False,
                 rest: Mapping[str, float] | None = None) -> ArtControls:
    """Every excitation input probe of ``art`` as one controls storage ``output``, sampled every
    ``step_s`` (default 0.001 s); with ``model`` (an ``.osim`` or a conversion folder), only the
    muscles it has; ``exchange_sides``: each probe drives the other side's muscle (``l<muscle>`` for
    ``r<muscle>``), as the motion recorded beside a probe file whose sides were swapped
    (:func:`sides_swap_file`) was driven; ``rest`` (muscle -> excitation): a muscle's own excitation
    where no probe sets it (the shipped chewing recordings' closers rest at 0.001)."""
    from jawport.porting.artisynth.excitation_probes import art_excitations
    from jawport.porting.formats.controls import write_controls

    check_storage_name(output)
    rule = interpolation or DEFAULT_RULE
    step = step_s or DEFAULT_STEP_S
    if exchange_sides and rest:  # the rest of the muscles named, after the exchange
        from jawport.porting.artisynth.chewing import other_side

        rest = {other_side(name): value for name, value in rest.items()}
    found = art_excitations(art, step, rule, rest=rest)
    excitations = _sides_exchanged(found.excitations) if exchange_sides else found.excitations
    columns = _model_columns(model, excitations)
    return ArtControls(found, columns, step, rule, write_controls(output, found.times_s, columns), exchange_sides)


def _sides_exchanged(excitations: dict) -> dict:
    """Each column under the other side's muscle, in the order of the muscles named."""
    from jawport.porting.artisynth.chewing import other_side

    swapped = {other_side(name): values for name, values in excitations.items()}
    order = [*excitations, *(name for name in swapped if name not in excitations)]
    return {name: swapped[name] for name in order if name in swapped}


# The file JawLarynxDemo's chewing folders keep beside an .art whose left and right probes were swapped
# (the sed command that swapped them; docs/artisynth.md, "The sides of leftchew/").
SIDES_SWAP_FILE = "switch"


def sides_swap_file(art: Path) -> Path | None:
    """The file beside ``art`` that says its probes' sides were swapped, or None."""
    found = Path(art).parent / SIDES_SWAP_FILE
    return found if found.is_file() else None


def _model_columns(model: Path | None, excitations: dict) -> dict:
    """The excitations of the muscles ``model`` has; all without a model."""
    if model is None:
        return excitations
    from jawport.porting.formats.osim_read import read_osim_outline
    from jawport.porting.simulation import model_file

    muscles = set(read_osim_outline(model_file(model, "opensim")).muscles)
    columns = {name: values for name, values in excitations.items() if name in muscles}
    if not columns:
        raise ModelError(f"--model {model}: none of the .art's muscles ({', '.join(excitations)}) is in the model")
    return columns


def jaws3d_motion(position: Path, orientation: Path, output: Path, model: Path | None = None) -> Jaws3dMotion:
    """The JAWS3D jaw position (mm) and axis-angle orientation probes as the two-DOF TMJ coordinates
    (``tmj_opening`` rad, ``tmj_protrusion`` m) of ``model`` (a conversion folder or ``.skel``; default
    the embedded model's) that put the lower incisor on the recorded path."""
    from jawport.porting.formats.storage import write_storage

    check_storage_name(output)
    _, _, motion = jaws3d_coordinates(position, orientation, model)
    written = write_storage(output, Path(position).stem, motion.times_s, motion.coordinate_columns())
    return Jaws3dMotion(motion.times_s, motion, written)


def jaws3d_coordinates(position: Path, orientation: Path, model: Path | None = None) -> tuple[Any, np.ndarray, Any]:
    """(the two-DOF TMJ of ``model``, its lower incisor at ICP in mm, the JAWS3D probes' motion as
    that joint's coordinates)."""
    from jawport.joints.kinds import two_dof_joint
    from jawport.models.frames import point_from_si
    from jawport.porting.conversion import port_spec_from
    from jawport.porting.jaws3d import incisor_path_mm, two_dof_motion_of

    spec = port_spec_from(model)
    joint = two_dof_joint(spec.tmj)
    if joint is None:
        raise ModelError(f"--jaw-orientation needs a two-DOF TMJ; {model} has {spec.tmj.kind}")
    incisor = point_from_si(np.asarray(spec.marker("lowerincisor").position_m))
    times, path = incisor_path_mm(position, orientation, incisor)
    check_count(len(times), "rows of the jaw's position probe")
    return joint, incisor, two_dof_motion_of(joint, incisor, times, path)
