"""Forward simulation of a converted jaw on one engine, from a model file or a conversion folder.

``model_file`` finds the engine's file: an ``.osim`` for OpenSim, a ``.skel`` for DART, given
directly or as the one named by a conversion folder's manifest (or the one such file in a
folder). :func:`simulate` runs it from ICP at rest under constant excitations; the DART
engine realises whichever TMJ the ``.skel`` holds (two-DOF or saloon door).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

from jawport.errors import ConversionError, ModelError
from jawport.joints.saloon import LATERAL
from jawport.joints.two_dof import OPENING, PROTRUSION
from jawport.models.types import TRACKED_MARKERS
from jawport.porting.conversion import is_conversion, read_conversion

ENGINES = ("opensim", "dart")
MODEL_SUFFIX = {"opensim": ".osim", "dart": ".skel"}
TMJ_COORDINATES = (OPENING, PROTRUSION, LATERAL)
DEFAULT_REPORT_STEP_S = 0.005


def model_file(path: Path, engine: str) -> Path:
    """The model file for ``engine``: ``path`` itself, the conversion's, or the one such file in ``path``."""
    suffix = MODEL_SUFFIX[engine]
    path = Path(path)
    if path.is_dir():
        if is_conversion(path):
            conversion = read_conversion(path)
            return conversion.osim if engine == "opensim" else conversion.skel
        found = sorted(path.glob(f"*{suffix}"))
        if len(found) != 1:
            raise ConversionError(f"expected one {suffix} file in the folder, found {len(found)}", path)
        return found[0]
    if not path.is_file():
        raise ConversionError("no such model file or folder", path)
    if path.suffix != suffix:
        raise ConversionError(f"engine {engine} needs a {suffix} model, got {path.suffix or 'no suffix'}", path)
    return path


def simulate(path: Path, engine: str, excitations: Mapping[str, float], duration_s: float,
             report_step_s: float = DEFAULT_REPORT_STEP_S):
    """Run one engine on one model file; returns a run with ``times_s``, ``markers_m``, ``coordinates``."""
    if not 0 < duration_s < math.inf:
        raise ModelError(f"simulation duration must be a positive finite number of seconds, got {duration_s}")
    if not 0 < report_step_s <= duration_s:
        raise ModelError(f"report step must be in (0, duration], got {report_step_s}")
    if engine == "opensim":
        from jawport.porting.engines.opensim import simulate_constant_excitations

        return simulate_constant_excitations(path, excitations, duration_s, report_step_s=report_step_s,
                                             markers=TRACKED_MARKERS)
    return _simulate_dart(Path(path), excitations, duration_s, report_step_s)


def load_dart_model(path: Path):
    """A ``.skel`` (or a conversion folder's) in DART with its muscles, TMJ map and force laws.

    DART's own ``SkelParser`` reads the skeleton; the muscles, the TMJ's coordinate mapping, its
    laws and the jaw damping come from the file's ``<jawport>`` element. Returns a
    :class:`~jawport.porting.engines.dart_port.DartPort` (two-DOF TMJ) or a
    :class:`~jawport.porting.engines.dart_saloon.DartSaloon` (saloon door); its ``skeleton`` is
    the dartpy skeleton.
    """
    from jawport.porting.engines.dart_port import DartPort
    from jawport.porting.engines.dart_saloon import DartSaloon
    from jawport.porting.formats.skel import read_port_spec

    path = model_file(path, "dart")
    if read_port_spec(path).tmj.kind == "two-dof":
        return DartPort.from_skel(path)
    return DartSaloon.from_skel(path)


def _simulate_dart(path: Path, excitations, duration_s: float, report_step_s: float):
    from jawport.porting.engines.dart_port import DartPort, simulate_dart_port
    from jawport.porting.engines.dart_saloon import simulate_dart_saloon

    model = load_dart_model(path)
    if isinstance(model, DartPort):
        return simulate_dart_port(model, excitations, duration_s, report_step_s=report_step_s,
                                  markers=TRACKED_MARKERS)
    return simulate_dart_saloon(model, excitations, duration_s, report_step_s=report_step_s,
                                markers=TRACKED_MARKERS)


def tmj_coordinates(run) -> dict:
    """The TMJ coordinates a run holds (opening, protrusion and, with a saloon door, lateral)."""
    return {name: run.coordinates[name] for name in TMJ_COORDINATES if name in run.coordinates}
