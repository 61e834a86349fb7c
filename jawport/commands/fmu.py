"""``jawport fmu build``: the ported jaw as an FMI 2.0 or 3.0 FMU (co-simulation and model exchange).

MODEL is a ``jawport convert`` output folder or its ``.skel`` (the FMU follows what was
converted), or an ArtiSynth dynjaw folder (default: the embedded Hannam et al. 2008 model),
ported with ``jawport convert``'s defaults; written with :func:`jawport.fmu.build.build_fmu`.
``--platform`` names the platforms to build a library for (:mod:`jawport.fmu.platforms`); by
default every platform whose compiler is installed, and a line on stderr names the others.

``jawport fmu crosscheck OUT`` writes the FMI cross-check package of the embedded model's FMUs
(:mod:`jawport.fmu.crosscheck`): each variant (TMJ, FMI version, interface type) in the rules'
folder layout, ported with ``jawport convert``'s defaults but the TMJ.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from jawport.models.configuration import CONFIGURATIONS
from jawport.porting.methods.catalogue import PORTING_METHODS

DEFAULT_OUTPUT = Path("out/hannam2008.fmu")
# The configurations an SSP's parameter sets are named after (models/configuration.py, the porting catalogue):
# the jaw-only ones, which the FMU carries.
CONFIGURATION_NAMES = tuple(name for name, configuration in CONFIGURATIONS.items() if configuration.fixed_laryngeal)
PORTING_NAMES = PORTING_METHODS


def choice_list(choices: tuple[str, ...]):
    """An argparse type: comma-separated names, each one of ``choices``, each once."""
    def parse(text: str) -> tuple[str, ...]:
        names = [name.strip() for name in text.split(",") if name.strip()]
        unknown = [name for name in names if name not in choices]
        if unknown or not names or len(set(names)) != len(names):
            raise argparse.ArgumentTypeError(f"expected one or more of {', '.join(choices)}, each once, "
                                             f"comma-separated; got {text!r}")
        return tuple(names)
    return parse


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "fmu", help="export the ported jaw as an FMI FMU (co-simulation and model exchange)",
        description="Export the ported jaw (Millard muscles, its TMJ: two-DOF or saloon door) as an FMU (co-simulation "
                    "and model exchange) with C sources and a library per platform.")
    actions = parser.add_subparsers(dest="fmu_command", metavar="ACTION", required=True)
    build = actions.add_parser("build", help="generate, compile and package the FMU",
                               description="Generate C99 sources for MODEL, compile them with gcc and "
                                           "write the FMU.")
    build.add_argument("model", nargs="?", type=Path, metavar="MODEL",
                       help="a convert output folder or .skel (the model as converted), or an ArtiSynth "
                            "model folder (ported as convert's defaults; default: the embedded hannam2008 model)")
    build.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="FMI version (default: 2)")
    build.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT, metavar="FMU",
                       help=f"FMU file to write (default: {DEFAULT_OUTPUT})")
    build.add_argument("--internal-step", type=float, default=None, metavar="S",
                       help="internal integration substep in seconds (default: 0.001)")
    build.add_argument("--max-substeps", type=int, default=None, metavar="N",
                       help="most internal substeps of one communication step; a longer step is discarded "
                            "(default: 100000)")
    build.add_argument("--platform", type=platform_list, default=None, metavar="NAME,...",
                       help="platforms to build a library for, comma-separated: linux64, win64 (default: every "
                            "platform whose C compiler is installed)")
    build.set_defaults(handler=run, output_kind="file")
    crosscheck = actions.add_parser(
        "crosscheck", help="write the FMI cross-check package of the jaw FMUs",
        description="Write, for each FMU variant (two-DOF and saloon-door TMJ, FMI 2 and 3, co-simulation and model "
                    "exchange), the files the FMI cross-check rules ask of an exporting tool: the .fmu, _in.csv (the "
                    "maximal opening), _ref.csv (incisor and condyle forces), _ref.opt, a README and, for FMI 2 with "
                    "the FMI Compliance Checker, _cc.log, under fmus/<version>/<type>/linux64/jawport/<jawport "
                    "version>/<model>/.")
    crosscheck.add_argument("output", type=Path, metavar="OUT", help="folder to write the package into")
    crosscheck.add_argument("--checker", type=Path, default=None, metavar="PATH",
                            help="the FMI Compliance Checker (fmuCheck) to run on the FMI 2 variants (default: "
                                 "fmuCheck or fmuCheck.linux64 on PATH; without one, no _cc.log)")
    crosscheck.set_defaults(handler=run_crosscheck, output_kind="folder")
    ssp = actions.add_parser(
        "ssp", help="write the FMU and a parameter set per configuration as an SSP package",
        description="Write an SSP 1.0 package: the FMI 2 FMU of the first configuration (the embedded model, two-DOF "
                    "TMJ) and, for each configuration (every --artisynth with every --porting), a parameter set "
                    "(resources/<configuration>.ssv) and a system structure binding it (<configuration>.ssd; "
                    "SystemStructure.ssd is the first). A configuration that changes what no FMU parameter carries "
                    "is refused.")
    ssp.add_argument("output", type=Path, metavar="OUT.ssp", help="SSP file to write")
    ssp.add_argument("--artisynth", type=choice_list(CONFIGURATION_NAMES), default=CONFIGURATION_NAMES,
                     metavar="NAME,...", help=f"ArtiSynth configurations, comma-separated (default: "
                                              f"{','.join(CONFIGURATION_NAMES)})")
    ssp.add_argument("--porting", type=choice_list(PORTING_NAMES), default=PORTING_NAMES[:1], metavar="METHOD,...",
                     help=f"porting methods, comma-separated, of {', '.join(PORTING_NAMES)} (default: "
                          f"{PORTING_NAMES[0]})")
    ssp.set_defaults(handler=run_ssp, output_kind="file")
    return parser


def platform_list(text: str) -> tuple[str, ...]:
    """``--platform``'s value: comma-separated platform names, each known."""
    from jawport.fmu.platforms import platforms_named
    from jawport.ground.errors import ModelError

    try:
        return tuple(p.name for p in platforms_named([name.strip() for name in text.split(",") if name.strip()]))
    except ModelError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def chosen_platforms(requested: tuple[str, ...] | None) -> tuple[str, ...]:
    """The platforms asked for, or every installed one (a line on stderr names those skipped)."""
    from jawport.fmu.platforms import buildable_platforms, installed_platforms
    from jawport.ground.errors import SolverError

    if requested is not None:
        return tuple(p.name for p in buildable_platforms(requested))
    installed, skipped = installed_platforms()
    for platform in skipped:
        print(f"jawport: {platform.name} skipped: {platform.missing_compiler()}", file=sys.stderr)
    if not installed:
        raise SolverError("no C compiler for any FMU platform is installed")
    return tuple(p.name for p in installed)


def run(args: argparse.Namespace) -> int:
    from jawport import api
    from jawport.fmu.build import check_fmu_name
    from jawport.fmu.constants import DEFAULT_INTERNAL_STEP_S, DEFAULT_MAX_SUBSTEPS

    check_fmu_name(args.output)  # before the platforms are looked for
    platforms = chosen_platforms(args.platform)
    step = DEFAULT_INTERNAL_STEP_S if args.internal_step is None else args.internal_step
    substeps = DEFAULT_MAX_SUBSTEPS if args.max_substeps is None else args.max_substeps
    result = api.build_fmu(args.model, args.output, args.fmi, step, platforms, substeps)
    print(f"{result.path}: FMI {result.fmi_version}.0 FMU (co-simulation, model exchange), "
          f"{result.variable_count} variables, C sources and libraries for {', '.join(result.platforms)} "
          "(FMPy, or any FMI importer)")
    return 0


def run_crosscheck(args: argparse.Namespace) -> int:
    from jawport import api
    from jawport.fmu.compliance import read_summary
    from jawport.fmu.crosscheck import INTERFACE_TYPES, VARIANTS
    from jawport.ground.terminal import progress_bar

    with progress_bar("passive opening of the ArtiSynth replica (DART), the FMUs and their reference runs"):
        folders = api.write_fmu_crosscheck(args.output, args.checker)
    logs = [folder / f"{variant.model_name}_cc.log" for variant, folder in zip(VARIANTS, folders)]
    for variant, folder, log in zip(VARIANTS, folders, logs):
        files = ", ".join(sorted(p.name for p in folder.iterdir()))
        checked = f"; the FMI Compliance Checker: {read_summary(log)}" if log.is_file() else ""
        print(f"{folder}: FMI {variant.fmi_version}.0 {INTERFACE_TYPES[variant.interface]} cross-check entry: "
              f"{files} (python -m fmpy.cross_check.validate_vendor_repo){checked}")
    if not any(log.is_file() for log in logs):
        print("no _cc.log: the FMI Compliance Checker (fmuCheck) was not found; give it with --checker PATH")
    return 0


def run_ssp(args: argparse.Namespace) -> int:
    from jawport import api
    from jawport.ground.terminal import progress_bar

    with progress_bar("passive openings of the ArtiSynth replica (DART) and the FMU"):
        result = api.write_fmu_ssp(args.output, args.artisynth, args.porting)
    print(f"{result.path}: SSP 1.0 package, the FMI 2.0 FMU {result.fmu_resource} with the parameter sets "
          f"{', '.join(result.parameter_sets)} (one .ssd each; SystemStructure.ssd: {result.parameter_sets[0]}) "
          "(libcosim, OMSimulator, any SSP importer)")
    return 0
