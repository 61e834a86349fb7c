"""``jawport simulate``: forward simulation of a converted jaw under constant excitations or a controls file.

    jawport simulate MODEL --engine opensim|dart|mujoco|fmu|replica [--stepping artisynth|converged]
                     [--excite MUSCLE=VALUE ... | --controls FILE.sto] --duration S [--external-loads FILE.xml] -o OUT

MODEL is what ``jawport convert`` wrote: its output folder (the engine's model is the one its
manifest names), or with ``--engine opensim`` an ``.osim`` file, with ``--engine dart`` a
``.skel`` file (jawport's, which carries muscles and TMJ beside DART's skeleton), with
``--engine mujoco`` the MJCF ``.xml`` (stock MuJoCo runs it: ``pip install jawport[mujoco]``), with
``--engine fmu`` an ``.fmu`` of ``jawport fmu build`` (or a folder holding one). DART
realises the TMJ the conversion chose (two-DOF or saloon door). The whole jaw-and-hyoid model's
conversion (``convert --artisynth jawlarynxdemo``) runs on OpenSim, DART (its ``.skel``'s bodies with
the ``.osim``'s force elements) and the replica. ``--engine replica`` runs the
original model instead: the replica of the ArtiSynth configuration the conversion recorded
(``--artisynth``; MODEL may also be an ArtiSynth model folder, run as ``jawmodel``), stepped as
ArtiSynth's BackwardEuler steps ``jawdemo`` by default, or step-converged with ``--stepping
converged`` (the only stepping of ``jawmodel``'s replica). Muscles not named in
``--excite`` get excitation 0; VALUE is in [0, 1]. MUSCLE may also be a muscle group of the
model's muscleGroupsInfo.txt, by its abbreviation or full name (``closers``, ``openers``,
``hinge-open``, ``close``, ``lp``, ...), and ``l`` or ``r`` before a group takes one side
(``lclose``); each muscle is named once. The jaw starts at ICP at rest.

``--controls FILE.sto`` drives the muscles from an OpenSim controls storage instead (a ``time``
column and one column per muscle, by name or ``/forceset/NAME``; what ``jawport artisynth-probe
--art`` writes): linear between rows and the end rows held beyond them, the rule of OpenSim's
``PrescribedController``, which the OpenSim engine builds from the file; the DART port, MuJoCo and
the FMU (its excitation inputs) take each step's excitations at the step's middle, the replica at
its end (where ArtiSynth applies input probes); muscles the file leaves out get 0. A column that
names no muscle of the model is refused at the file's line; ``--controls`` with ``--excite`` is
refused (a run takes its excitations from one place).

``--external-loads`` applies an OpenSim ExternalLoads file (XML and its .mot/.sto data, e.g.
what ``jawport artisynth-probe --force-on`` writes): OpenSim adds it as its own
``ExternalLoads``; the two-DOF DART port applies its forces through DART's Jacobian of the
jaw; the FMU takes one force on the jaw at a fixed jaw point (inputs ``external_force_*``,
parameters ``external_force_point_*``); MuJoCo applies them with ``mj_applyFT`` at each step's
middle. Its data must cover 0 s to the duration.

OUT (a folder, written whole or not at all) receives

- ``markers.sto``: time and the positions (m, x anterior, y up, z right) of ``lowerincisor``,
  ``ltmj`` and ``rtmj`` (the FMU: ``lowerincisor`` only; the whole jaw-and-hyoid model, on the
  replica, OpenSim and DART, also ``hyoidRef``) as columns ``<marker>_tx``, ``<marker>_ty``,
  ``<marker>_tz``;
- ``coordinates.sto``: ``tmj_opening`` (rad), ``tmj_protrusion`` (m) and, with a saloon-door
  TMJ, ``tmj_lateral`` (rad); not for the replica, whose jaw moves on ArtiSynth's surfaces
  rather than on TMJ coordinates;
- ``forces.sto`` (every engine but the saloon-door DART one): each muscle's ``_tension`` (N),
  ``_activation`` and ``_fiber_length`` (m; not from the FMU or the replica, whose Peck muscles
  have no fibre); the TMJ's force on the jaw at each condyle, ``tmj_left_force_x|y|z|magnitude``
  and ``tmj_right_...`` (N: the joint's constraint and limit forces split between the condyles;
  the replica's: its surfaces' constraint forces at each condyle, jawmodel only); the bite
  contact's force per bite point, ``bite_lbite_force_...`` (every two-DOF TMJ; the replica's: its
  bite planes' constraint forces); the external load's force, ``external_force_x|y|z``; and each
  active food bolus's push on the jaw, ``bolus_<name>_force`` (N; the whole model).
"""

from __future__ import annotations

from pathlib import Path

from jawport.arguments import PlainDescriptionFormatter, excitation, positive_number
from jawport.engines import engine_names
from jawport.ground.limits import check_count
from jawport.ground.staging import staged_directory
from jawport.ground.terminal import progress_bar
from jawport.models.types import WRITTEN_MARKERS
from jawport.porting.engines.planar_replica import STEPPINGS
from jawport.porting.formats.storage import write_storage
from jawport.porting.ported.forces import FORCES_FILE
from jawport.porting.simulation import DEFAULT_REPORT_STEP_S, tmj_coordinates


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="forward-simulate a converted jaw under constant muscle excitations or a controls file",
        description=__doc__.split("\n\n", 1)[1], formatter_class=PlainDescriptionFormatter)
    parser.add_argument("model", type=Path, metavar="MODEL",
                        help="a convert output folder, an .osim (opensim), a .skel (dart), an .xml (mujoco), "
                             "an .fmu (fmu) or an ArtiSynth model folder (replica)")
    parser.add_argument("--engine", choices=engine_names(), required=True)
    parser.add_argument("--stepping", choices=STEPPINGS, default=None,
                        help="replica only: artisynth (ArtiSynth's BackwardEuler at its step; default for "
                             "jawdemo) or converged (step-converged)")
    parser.add_argument("--excite", action="append", default=[], type=excitation, metavar="MUSCLE=VALUE",
                        help="constant excitation of one muscle or muscle group (closers, openers, ... ; "
                             "lclose for one side), repeatable")
    parser.add_argument("--duration", type=positive_number, required=True, metavar="S", help="simulated time (s)")
    parser.add_argument("--report-step", type=positive_number, default=DEFAULT_REPORT_STEP_S, metavar="S",
                        help=f"sampling interval of the outputs (s, default {DEFAULT_REPORT_STEP_S})")
    parser.add_argument("--external-loads", type=Path, metavar="FILE.xml",
                        help="an OpenSim ExternalLoads file applied to the jaw")
    parser.add_argument("--step", type=positive_number, default=None, metavar="S",
                        help="dart only: the DART port's fixed integration step (s; default 0.0025, the saloon "
                             "door's 0.0001)")
    parser.add_argument("--controls", type=Path, metavar="FILE.sto",
                        help="excitations over time: an OpenSim controls storage (a time column, a column per "
                             "muscle; what artisynth-probe --art writes); not with --excite")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT", help="output folder")
    parser.set_defaults(handler=run, output_kind="folder")


def write_run(folder: Path, run) -> None:
    columns = {f"{name}_{axis}": run.markers_m[name][:, k]
               for name in WRITTEN_MARKERS if name in run.markers_m for k, axis in enumerate(("tx", "ty", "tz"))}
    write_storage(folder / "markers.sto", f"{run.name}_markers", run.times_s, columns)
    coordinates = tmj_coordinates(run)
    if coordinates:
        write_storage(folder / "coordinates.sto", f"{run.name}_coordinates", run.times_s, coordinates)
    if run.forces:
        write_storage(folder / FORCES_FILE, f"{run.name}_forces", run.times_s, dict(run.forces))


def run(args) -> int:
    from jawport.api import simulate

    check_count(args.duration / args.report_step, "samples of the outputs (--duration / --report-step)")
    with progress_bar(f"{args.engine}: {args.duration:g} s of {Path(args.model).name}"):
        result = simulate(args.model, args.engine, args.excite, args.duration, args.report_step,
                          args.external_loads, args.controls, args.step, args.stepping)
    with staged_directory(args.output) as staging:
        write_run(staging, result)
    print_summary(args.output, result, f"{result.description}, {args.duration:g} s{_driven_by(args)}")
    return 0


def _driven_by(args) -> str:
    return "" if args.controls is None else f", excitations from {args.controls.name}"


def print_summary(output: Path, result, what: str) -> None:
    """One line per output written: the path and what it holds (the markers and coordinates the run has)."""
    rows = len(result.times_s)
    markers = [name for name in WRITTEN_MARKERS if name in result.markers_m]
    print(f"{output / 'markers.sto'}: {rows} samples of {', '.join(markers)} positions (m), {what}")
    coordinates = tmj_coordinates(result)
    if coordinates:
        print(f"{output / 'coordinates.sto'}: {rows} samples of the TMJ coordinates ({', '.join(coordinates)})")
    if result.forces:
        print(f"{output / FORCES_FILE}: {rows} samples of {force_summary(result.forces)} (N, m)")


def force_summary(forces) -> str:
    """What a run's forces.sto holds, in a phrase."""
    muscles = sum(1 for name in forces if name.endswith("_tension"))
    parts = [f"{muscles} muscles' tension, activation" + (" and fibre length" if any(
        name.endswith("_fiber_length") for name in forces) else "")]
    for prefix, what in (("tmj_left_force", "the TMJ force per condyle"), ("bite_", "the bite contact per point"),
                         ("external_force", "the external load"), ("bolus_", "the food bolus force")):
        if any(name.startswith(prefix) for name in forces):
            parts.append(what)
    return ", ".join(parts)
