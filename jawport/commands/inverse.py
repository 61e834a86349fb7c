"""``jawport inverse``: run one study of thesis ch. 3-5, or the QP on an OpenSim model
(``--model``, :mod:`jawport.commands.inverse_model`), and write its storage files and plots."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from jawport.arguments import positive_number
from jawport.commands.inverse_model import add_model_arguments, runs_on_opensim
from jawport.ground.errors import ModelError
from jawport.ground.limits import check_count
from jawport.inverse.closed_loop import AFFINE, AFFINE_LABEL
from jawport.inverse.plants.catalogue import PLANTS
from jawport.inverse.qp import DEFAULT_SOLVER, SOLVERS
from jawport.inverse.studies.artisynth_inverse import NAME as CLOSED_LOOP_STUDY
from jawport.inverse.studies.catalogue import SCENARIOS

PLANT_CHOICES = (AFFINE, *PLANTS)
CONTROLS = "muscle excitations the plant received (an OpenSim controls file)"
OUTPUTS = {"activations": "muscle activations (0-1)", "reaction_forces": "constraint (reaction) forces in N",
           "tracking": "tracked and target positions in m, force goals in N"}


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "inverse", help="inverse dynamics with movement and reaction-force targets",
        description="Solve a per-step QP (cvxpy) on the DART jaw or toy model, OpenSim's Arm26 handle "
                    "or any OpenSim model (--model) and write activations.sto, reaction_forces.sto, "
                    "tracking.sto and a PNG of each.")
    parser.add_argument("scenario", nargs="?", choices=SCENARIOS, help="a study of the catalogue (or --model)")
    parser.add_argument("--reg", choices=("l1", "l2"), default="l2", help="regularisation (default l2)")
    parser.add_argument("--weight", type=float, default=None, help="weight of the chosen regularisation term")
    parser.add_argument("--step", type=positive_number, default=None,
                        help="time step in s (default 0.01; with --model the motion's frame interval)")
    parser.add_argument("--solver", choices=SOLVERS, default=DEFAULT_SOLVER,
                        help=f"the QP solver (default {DEFAULT_SOLVER})")
    parser.add_argument("--plant", choices=PLANT_CHOICES, default=AFFINE,
                        help=f"what moves the jaw of {CLOSED_LOOP_STUDY}: {AFFINE} (default) = {AFFINE_LABEL}; "
                             "opensim, dart, fmu, replica = that engine integrates each step (closed loop)")
    parser.add_argument("--plant-model", type=Path, metavar="FOLDER",
                        help="the conversion folder of the plant (default: the embedded model converted "
                             "as convert --artisynth jawdemo --porting fit)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    add_model_arguments(parser)
    parser.set_defaults(handler=run, output_kind="folder")
    return parser


def run(args: argparse.Namespace) -> int:
    from jawport import api
    from jawport.ground.staging import staged_directory
    from jawport.inverse.controller import InverseWarning
    from jawport.inverse.outputs import write_outputs
    from jawport.inverse.scenario import InverseScenario
    from jawport.inverse.studies.catalogue import build_scenario

    if args.weight is not None and not 0.0 <= args.weight < float("inf"):
        raise ModelError(f"--weight must be a non-negative number, got {args.weight}")
    if runs_on_opensim(args):
        from jawport.commands.inverse_model import run_on_opensim

        return run_on_opensim(args)
    if args.scenario is None:
        raise ModelError(f"expected a study ({', '.join(SCENARIOS)}) or --model MODEL.osim --track MOTION.mot")
    scenario = build_scenario(args.scenario, args.reg, args.weight, 0.01 if args.step is None else args.step)
    assert isinstance(scenario, InverseScenario)  # the OpenSim studies went to run_on_opensim above
    if getattr(scenario, "duration_s", None) and getattr(scenario, "step_s", None):
        check_count(scenario.duration_s / scenario.step_s, "steps of the inverse run (its duration / --step)")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", InverseWarning)
        result = api.run_inverse(scenario, solver=args.solver, plant=args.plant, plant_model=args.plant_model)
    for warning in caught:
        if issubclass(warning.category, InverseWarning):
            print(f"jawport: warning: {warning.message}", file=sys.stderr)
    with staged_directory(args.output) as stage:
        write_outputs(result, stage)
    moved = AFFINE_LABEL if result.plant == AFFINE else f"closed loop on the {result.plant} plant"
    outputs = OUTPUTS if result.excitations is None else {**OUTPUTS, "controls": CONTROLS}
    for stem, what in outputs.items():
        print(f"{args.output / stem}.sto and .png: {what} of {args.scenario} ({moved}), "
              f"{len(result.times_s)} steps written")
    return 0
