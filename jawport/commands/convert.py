"""``jawport convert``: an ArtiSynth dynjaw folder to OpenSim and DART models and their tables.

Writes ``<OUT>/<model>.osim``, ``<OUT>/<model>.skel``, ``<OUT>/<model>.xml`` (MuJoCo's MJCF; not for a
saloon-door TMJ, which MuJoCo cannot carry: the summary and the manifest say why), ``<OUT>/Geometry/``,
``<OUT>/muscle_properties.csv`` and ``<OUT>/manifest.json`` (:func:`jawport.porting.conversion.convert`),
whole or not at all.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from jawport.ground.terminal import progress_bar
from jawport.models.configuration import CONFIGURATIONS, DEFAULT_CONFIGURATION, configuration_named
from jawport.porting.conversion import MANIFEST, MUSCLE_TABLE
from jawport.porting.methods.catalogue import DEFAULT_METHOD, DEFAULT_MUSCLE, MUSCLE_MODELS, PORTING_METHODS
from jawport.porting.ported.tmj import DEFAULT_TMJ, TMJ_KINDS

DEFAULT_OUTPUT = Path("out")


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "convert",
        help="convert an ArtiSynth jaw model folder to OpenSim, DART and MuJoCo models",
        description="Read an ArtiSynth dynjaw model folder (default: the embedded Hannam et al. "
                    "2008 model) and write OUT/<model>.osim, OUT/<model>.skel, OUT/<model>.xml (MuJoCo; "
                    "two-DOF TMJ only), OUT/Geometry/, "
                    f"OUT/{MUSCLE_TABLE} and OUT/{MANIFEST}.",
    )
    parser.add_argument("model_dir", nargs="?", type=Path, metavar="MODEL_DIR",
                        help="ArtiSynth model folder (default: the embedded hannam2008 model)")
    parser.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT, metavar="OUT",
                        help=f"output folder (default: {DEFAULT_OUTPUT})")
    parser.add_argument("--body-list", type=Path, metavar="PATH",
                        help="body list to use instead of MODEL_DIR/bodyList.txt")
    parser.add_argument("--porting", choices=PORTING_METHODS, default=DEFAULT_METHOD,
                        help="how Millard muscle parameters are found: passive-opening (default, the "
                             "thesis workflow), fit (the force-length curves fitted to ArtiSynth's Peck "
                             "curves) or peck-law (fitted without pennation and with their own active "
                             "curve, with Peck's instant force-velocity and activation; also for "
                             "jawlarynxdemo)")
    parser.add_argument("--muscle", choices=MUSCLE_MODELS, default=DEFAULT_MUSCLE,
                        help="the OpenSim port's muscles: millard (Millard2012EquilibriumMuscle, default) or "
                             "degroote (DeGrooteFregly2016Muscle, for OpenSim Moco), parameters by the same "
                             "porting method; the DART, MuJoCo and FMU ports keep Millard muscles")
    parser.add_argument("--tmj", choices=TMJ_KINDS, default=DEFAULT_TMJ,
                        help="TMJ of both engines' models: two-dof (default), saloon (saloon door, pins "
                             "translating forward) or saloon-path (saloon door along the articular path)")
    parser.add_argument("--artisynth", choices=tuple(CONFIGURATIONS), default=DEFAULT_CONFIGURATION,
                        help="how ArtiSynth runs the model: jawmodel (JawModel's defaults, the thesis's model; "
                             "default), jawdemo (JawDemo's settings: flat two-sided TMJ planes, light damping, "
                             "the settings of ArtiSynth's stiffness recording) or jawlarynxdemo (JawLarynxDemo's "
                             "whole jaw-and-hyoid model of its chewing recordings: bodyListAll.txt, "
                             "muscleListAll.txt, membranes, springs, food boluses; writes OUT/manifest.json, "
                             "which the replica runs)")
    parser.set_defaults(handler=run, output_kind="folder")
    return parser


def run(args: argparse.Namespace) -> int:
    from jawport import api

    if not configuration_named(args.artisynth).fixed_laryngeal:
        whole = api.convert_whole_model(args.output, args.model_dir, args.body_list, args.artisynth, args.porting,
                                        args.tmj)
        for line in whole_model_lines(whole):
            print(line)
        return 0
    with progress_bar("passive opening of the ArtiSynth replica (DART)"):
        written = api.convert_artisynth(args.output, args.model_dir, args.body_list, args.porting, args.muscle,
                                        args.tmj, args.artisynth)
    for line in summary_lines(written, f"{written.manifest['tmj']['kind']} TMJ, ArtiSynth configuration "
                              f"{args.artisynth}"):
        print(line)
    return 0


def whole_model_lines(written) -> list[str]:
    """One line per output of a whole-model conversion."""
    model = written.model
    dynamic = ", ".join(b.name for b in model.dynamic_bodies)
    return [f"{written.osim}: OpenSim model of the whole model ({len(model.muscles)} muscles, {len(model.springs)} "
            f"springs, dynamic {dynamic}; OpenSim GUI, opensim.Model, jawport simulate OUT --engine opensim)",
            f"{written.skel}: DART skeleton of its bodies, joints and markers (dartpy's SkelParser; "
            "jawport simulate OUT --engine dart adds the model's force elements)",
            f"{written.manifest}: the whole model of ArtiSynth configuration {model.artisynth.name} "
            f"({len(model.muscles)} muscles, {len(model.springs)} membrane strands and springs, {len(model.boluses)} "
            "food boluses) with its inputs' SHA-256 (a text editor; jawport simulate OUT --engine replica)"]


def summary_lines(written, configuration: str) -> list[str]:
    """One line per output: the path, what it is and what opens it (the muscles counted in its table)."""
    meshes = sorted((written.folder / "Geometry").glob("*.obj"))
    with open(written.muscle_table, newline="", encoding="utf-8") as table:
        muscle_count = sum(1 for _ in csv.DictReader(table))
    return [
        f"{written.osim}: OpenSim model, {muscle_count} muscles, {configuration} (OpenSim GUI, opensim.Model, "
        "jawport simulate --engine opensim)",
        f"{written.skel}: DART skeleton with the muscles and TMJ (jawport simulate --engine dart, jawport fmu build)",
        _mjcf_line(written),
        f"{written.folder / 'Geometry'}: {len(meshes)} OBJ meshes the .osim shows",
        f"{written.muscle_table}: muscle properties beside the thesis's Appendix A (a spreadsheet)",
        f"{written.folder / MANIFEST}: inputs with SHA-256, tools, approximations (a text editor)",
    ]


def _mjcf_line(written) -> str:
    if written.mjcf is not None:
        return (f"{written.mjcf}: MuJoCo model (MJCF) with the muscles as tendon actuators (mujoco.MjModel, "
                "jawport simulate --engine mujoco)")
    return f"{written.folder}: no MuJoCo model: {written.manifest['mjcf']['reason']}"
