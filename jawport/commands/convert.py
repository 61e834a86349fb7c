"""``jawport convert``: an ArtiSynth dynjaw folder to OpenSim and DART models and their tables.

Writes ``<OUT>/<model>.osim``, ``<OUT>/<model>.skel``, ``<OUT>/Geometry/``,
``<OUT>/muscle_properties.csv`` and ``<OUT>/manifest.json`` (:func:`jawport.porting.conversion.convert`),
whole or not at all.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from jawport.errors import ConversionError
from jawport.models.configuration import CONFIGURATIONS, DEFAULT_CONFIGURATION
from jawport.models.shipped import hannam2008_folder
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.conversion import MANIFEST, MUSCLE_TABLE, convert
from jawport.porting.methods.catalogue import DEFAULT_METHOD, PORTING_METHODS, port
from jawport.porting.tmj import TMJ_KINDS

DEFAULT_OUTPUT = Path("out")


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "convert",
        help="convert an ArtiSynth jaw model folder to OpenSim and DART models",
        description="Read an ArtiSynth dynjaw model folder (default: the embedded Hannam et al. "
                    "2008 model) and write OUT/<model>.osim, OUT/<model>.skel, OUT/Geometry/, "
                    f"OUT/{MUSCLE_TABLE} and OUT/{MANIFEST}.",
    )
    parser.add_argument("model_dir", nargs="?", type=Path, metavar="MODEL_DIR",
                        help="ArtiSynth model folder (default: the embedded hannam2008 model)")
    parser.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT, metavar="OUT",
                        help=f"output folder (default: {DEFAULT_OUTPUT})")
    parser.add_argument("--body-list", type=Path, metavar="PATH",
                        help="body list to use instead of MODEL_DIR/bodyList.txt")
    parser.add_argument("--porting", choices=PORTING_METHODS, default=DEFAULT_METHOD,
                        help="how Millard muscle parameters are found (default: passive-opening, "
                             "the thesis workflow)")
    parser.add_argument("--tmj", choices=TMJ_KINDS, default="two-dof",
                        help="TMJ of both engines' models: two-dof (default), saloon (saloon door, pins "
                             "translating forward) or saloon-path (saloon door along the articular path)")
    parser.add_argument("--artisynth", choices=tuple(CONFIGURATIONS), default=DEFAULT_CONFIGURATION,
                        help="how ArtiSynth runs the model: jawmodel (JawModel's defaults, the thesis's model; "
                             "default) or jawdemo (JawDemo's settings: flat two-sided TMJ planes, light damping, "
                             "the settings of ArtiSynth's recordings)")
    parser.set_defaults(handler=run)
    return parser


def run(args: argparse.Namespace) -> int:
    folder = args.model_dir or hannam2008_folder()
    if not Path(folder).is_dir():
        raise ConversionError("expected an ArtiSynth model folder, found no folder", folder)
    if args.output.exists() and not args.output.is_dir():
        raise ConversionError("the output path exists and is not a folder", args.output)
    model = read_artisynth_model(folder, args.body_list).configured(args.artisynth)
    ported = port(model, args.porting, args.tmj)
    options = {"model_dir": str(folder), "body_list": str(args.body_list or ""), "porting": args.porting,
               "tmj": args.tmj, "artisynth": args.artisynth}
    written = convert(ported, folder, args.output, options)
    print(f"wrote {written.osim} and {written.skel.name} ({len(ported.muscles)} muscles, {ported.tmj.kind} TMJ, "
          f"ArtiSynth configuration {model.artisynth.name})")
    return 0
