"""``jawport simulate``: forward simulation of a converted jaw under constant excitations.

    jawport simulate MODEL --engine opensim|dart [--excite MUSCLE=VALUE ...] --duration S -o OUT

MODEL is what ``jawport convert`` wrote: its output folder (the engine's model is the one its
manifest names), or with ``--engine opensim`` an ``.osim`` file, with ``--engine dart`` a
``.skel`` file (jawport's, which carries muscles and TMJ beside DART's skeleton). DART
realises the TMJ the conversion chose (two-DOF or saloon door). Muscles not named in
``--excite`` get excitation 0; VALUE is in [0, 1]. The jaw starts at ICP at rest.

OUT (a folder, written whole or not at all) receives

- ``markers.sto``: time and the positions (m, x anterior, y up, z right) of ``lowerincisor``,
  ``ltmj`` and ``rtmj`` as columns ``<marker>_tx``, ``<marker>_ty``, ``<marker>_tz``;
- ``coordinates.sto``: ``tmj_opening`` (rad), ``tmj_protrusion`` (m) and, with a saloon-door
  TMJ, ``tmj_lateral`` (rad).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from jawport.arguments import positive_number
from jawport.models.types import TRACKED_MARKERS
from jawport.porting.formats.storage import write_storage
from jawport.porting.simulation import DEFAULT_REPORT_STEP_S, ENGINES, model_file, simulate, tmj_coordinates
from jawport.staging import staged_directory
from jawport.terminal import progress_bar


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="forward-simulate a converted jaw under constant muscle excitations",
        description=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", type=Path, metavar="MODEL",
                        help="a convert output folder, an .osim (opensim) or a .skel (dart)")
    parser.add_argument("--engine", choices=ENGINES, required=True)
    parser.add_argument("--excite", action="append", default=[], type=excitation, metavar="MUSCLE=VALUE",
                        help="constant excitation of one muscle (repeatable)")
    parser.add_argument("--duration", type=positive_number, required=True, metavar="S", help="simulated time (s)")
    parser.add_argument("--report-step", type=positive_number, default=DEFAULT_REPORT_STEP_S, metavar="S",
                        help=f"sampling interval of the outputs (s, default {DEFAULT_REPORT_STEP_S})")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT", help="output folder")
    parser.set_defaults(handler=run, output_kind="folder")


def excitation(text: str) -> tuple[str, float]:
    name, equals, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = None
    if not equals or not name or number is None or not 0 <= number <= 1:
        raise argparse.ArgumentTypeError(f"expected MUSCLE=VALUE with VALUE in [0, 1], got {text!r}")
    return name, number


def write_run(folder: Path, run, model_name: str) -> None:
    columns = {f"{name}_{axis}": run.markers_m[name][:, k]
               for name in TRACKED_MARKERS for k, axis in enumerate(("tx", "ty", "tz"))}
    write_storage(folder / "markers.sto", f"{model_name}_markers", run.times_s, columns)
    write_storage(folder / "coordinates.sto", f"{model_name}_coordinates", run.times_s, tmj_coordinates(run))


def run(args) -> int:
    path = model_file(args.model, args.engine)
    with progress_bar(f"{args.engine}: {args.duration:g} s of {path.name}"):
        result = simulate(path, args.engine, dict(args.excite), args.duration, args.report_step)
    with staged_directory(args.output) as staging:
        write_run(staging, result, path.stem)
    rows = len(result.times_s)
    print(f"{args.output / 'markers.sto'}: {rows} samples of {', '.join(TRACKED_MARKERS)} positions (m), "
          f"{args.engine}, {args.duration:g} s")
    print(f"{args.output / 'coordinates.sto'}: {rows} samples of the TMJ coordinates "
          f"({', '.join(tmj_coordinates(result))})")
    return 0
