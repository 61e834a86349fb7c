"""``jawport convert``: an ArtiSynth dynjaw folder to an OpenSim model and its tables.

Writes ``<OUT>/<model>.osim``, ``<OUT>/Geometry/``, ``<OUT>/muscle_properties.csv`` and
``<OUT>/manifest.json`` through a staging folder, so a failed conversion leaves nothing behind.
The porting methods are the table :data:`PORTING_METHODS`; the passive-opening lengths come
from :func:`passive_opening_lengths`.
"""

from __future__ import annotations

import argparse
from types import MappingProxyType
from collections.abc import Callable, Mapping
from pathlib import Path

from jawport.errors import ConversionError
from jawport.models.ported import PortedModel
from jawport.models.shipped import hannam2008_folder
from jawport.models.types import JawModel
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.formats.skel import write_skel
from jawport.porting.formats.manifest import manifest, manifest_bytes
from jawport.porting.methods.fit import port_fit
from jawport.porting.methods.thesis import port_thesis_workflow
from jawport.porting.formats.muscle_table import muscle_properties_csv
from jawport.porting.formats.opensim import write_opensim_model
from jawport.porting.conversion import TMJ_CHOICES, write_saloon_models
from jawport.staging import staged_directory, write_bytes_atomically

DEFAULT_OUTPUT = Path("out")
MUSCLE_TABLE = "muscle_properties.csv"
MANIFEST = "manifest.json"


def passive_opening_lengths(model: JawModel) -> Mapping[str, float]:
    """Muscle lengths (mm) after a passive opening of the original model (the DART replica)."""
    from jawport.porting.methods.passive_opening import passive_opening_lengths as simulate_passive_opening

    return simulate_passive_opening(model)


def port_thesis(model: JawModel) -> PortedModel:
    """The thesis workflow (ch. 6): slack 10 % of rest length, OFL from passive-opening lengths."""
    return port_thesis_workflow(model, passive_opening_lengths(model))


def port_by_fit(model: JawModel) -> PortedModel:
    """Millard parameters fitted to the Peck force-length curves over the TMJ range."""
    return port_fit(model, passive_opening_lengths(model))


PORTING_METHODS: Mapping[str, Callable[[JawModel], PortedModel]] = MappingProxyType({
    "passive-opening": port_thesis,
    "fit": port_by_fit,
})


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "convert",
        help="convert an ArtiSynth jaw model folder to an OpenSim model",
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
    parser.add_argument("--porting", choices=sorted(PORTING_METHODS), default="passive-opening",
                        help="how Millard muscle parameters are found (default: passive-opening, "
                             "the thesis workflow)")
    parser.add_argument("--tmj", choices=TMJ_CHOICES, default="two-dof",
                        help="TMJ of both engines' models: two-dof (default), saloon (saloon door, pins "
                             "translating forward) or saloon-path (saloon door along the articular path)")
    parser.set_defaults(handler=run)
    return parser


def run(args: argparse.Namespace) -> int:
    folder = args.model_dir or hannam2008_folder()
    if not Path(folder).is_dir():
        raise ConversionError("expected an ArtiSynth model folder, found no folder", folder)
    if args.output.exists() and not args.output.is_dir():
        raise ConversionError("the output path exists and is not a folder", args.output)
    model = read_artisynth_model(folder, args.body_list)
    ported = PORTING_METHODS[args.porting](model)
    options = {"model_dir": str(folder), "body_list": str(args.body_list or ""), "porting": args.porting,
               "tmj": args.tmj}
    written = convert(ported, folder, args.output, options, args.tmj)
    print(f"wrote {args.output / written.name} ({len(ported.muscles)} muscles)")
    return 0


def convert(ported: PortedModel, model_folder: Path, output: Path, options: dict[str, str] | None = None,
            tmj: str = "two-dof") -> Path:
    """Write every output of one conversion into ``output``, whole or not at all."""
    with staged_directory(output) as stage:
        model_files = write_opensim_model(ported, stage)
        skel = write_skel(ported, stage / f"{model_files.osim.stem}.skel")
        saloon = None if tmj == "two-dof" else write_saloon_models(ported, tmj, stage, model_files.osim.stem)
        table = stage / MUSCLE_TABLE
        write_bytes_atomically(table, muscle_properties_csv(ported).encode())
        outputs = [model_files.osim, skel, *model_files.meshes, table]
        document = manifest(ported, model_folder, stage, outputs, options)
        document["tmj"] = tmj
        if saloon is not None:
            document["saloon_door"] = saloon.manifest_entry
        write_bytes_atomically(stage / MANIFEST, manifest_bytes(document))
    return Path(model_files.osim.name)
