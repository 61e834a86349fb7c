"""``jawport simulate``: forward simulation of a ported jaw under constant excitations.

    jawport simulate MODEL --engine opensim|dart [--excite MUSCLE=VALUE ...] --duration S -o OUT

MODEL is what ``jawport convert`` wrote: with ``--engine opensim`` an ``.osim`` file, with
``--engine dart`` a ``.skel`` file (jawport's, which carries muscles and TMJ beside DART's
skeleton); a folder holding exactly one file of that kind may stand for it. Muscles not named
in ``--excite`` get excitation 0; VALUE is in [0, 1]. The jaw starts at ICP at rest.

OUT (a folder, written whole or not at all) receives

- ``markers.sto``: time and the positions (m, x anterior, y up, z right) of ``lowerincisor``,
  ``ltmj`` and ``rtmj`` as columns ``<marker>_tx``, ``<marker>_ty``, ``<marker>_tz``;
- ``coordinates.sto``: ``tmj_opening`` (rad) and ``tmj_protrusion`` (m).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from jawport.errors import ConversionError
from jawport.staging import staged_directory
from jawport.porting.formats.storage import write_storage

MODEL_SUFFIX = {"opensim": ".osim", "dart": ".skel"}
MARKERS = ("lowerincisor", "ltmj", "rtmj")
COORDINATES = ("tmj_opening", "tmj_protrusion")
DEFAULT_REPORT_STEP_S = 0.005


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="forward-simulate a converted jaw under constant muscle excitations",
        description=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", type=Path, metavar="MODEL", help=".osim (opensim) or .skel (dart), or their folder")
    parser.add_argument("--engine", choices=sorted(MODEL_SUFFIX), required=True)
    parser.add_argument("--excite", action="append", default=[], type=excitation, metavar="MUSCLE=VALUE",
                        help="constant excitation of one muscle (repeatable)")
    parser.add_argument("--duration", type=float, required=True, metavar="S", help="simulated time (s)")
    parser.add_argument("--report-step", type=float, default=DEFAULT_REPORT_STEP_S, metavar="S",
                        help=f"sampling interval of the outputs (s, default {DEFAULT_REPORT_STEP_S})")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT", help="output folder")
    parser.set_defaults(handler=run)


def excitation(text: str) -> tuple[str, float]:
    name, equals, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = None
    if not equals or not name or number is None or not 0 <= number <= 1:
        raise argparse.ArgumentTypeError(f"expected MUSCLE=VALUE with VALUE in [0, 1], got {text!r}")
    return name, number


def model_file(path: Path, engine: str) -> Path:
    """The model file for ``engine``: ``path`` itself or the one such file in folder ``path``."""
    suffix = MODEL_SUFFIX[engine]
    if path.is_dir():
        found = sorted(path.glob(f"*{suffix}"))
        if len(found) != 1:
            raise ConversionError(f"expected one {suffix} file in the folder, found {len(found)}", path)
        return found[0]
    if not path.is_file():
        raise ConversionError("no such model file or folder", path)
    if path.suffix != suffix:
        raise ConversionError(f"engine {engine} needs a {suffix} model, got {path.suffix or 'no suffix'}", path)
    return path


def simulate(path: Path, engine: str, excitations: dict[str, float], duration_s: float,
             report_step_s: float = DEFAULT_REPORT_STEP_S):
    """Run one engine on one model file; returns a run with times_s, markers_m, coordinates."""
    if engine == "opensim":
        from jawport.porting.engines.opensim import simulate_constant_excitations

        return simulate_constant_excitations(path, excitations, duration_s, report_step_s=report_step_s,
                                             markers=MARKERS)
    from jawport.porting.engines.dart_port import DartPort, simulate_dart_port

    return simulate_dart_port(DartPort.from_skel(path), excitations, duration_s,
                              report_step_s=report_step_s, markers=MARKERS)


def write_run(folder: Path, run, model_name: str) -> None:
    columns = {f"{name}_{axis}": run.markers_m[name][:, k]
               for name in MARKERS for k, axis in enumerate(("tx", "ty", "tz"))}
    write_storage(folder / "markers.sto", f"{model_name}_markers", run.times_s, columns)
    write_storage(folder / "coordinates.sto", f"{model_name}_coordinates", run.times_s,
                  {name: run.coordinates[name] for name in COORDINATES})


def run(args) -> int:
    path = model_file(args.model, args.engine)
    excitations = dict(args.excite)
    result = simulate(path, args.engine, excitations, args.duration, args.report_step)
    with staged_directory(args.output) as staging:
        write_run(staging, result, path.stem)
    print(f"{args.engine}: {path.name}, {args.duration:g} s -> {args.output}/markers.sto, coordinates.sto")
    return 0
