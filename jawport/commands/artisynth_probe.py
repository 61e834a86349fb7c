"""``jawport artisynth-probe``: an ArtiSynth numeric probe file as an OpenSim storage / motion file.

    jawport artisynth-probe FILE -o OUT.mot|OUT.sto [--interpolation current|pre2014] [--step S|knots]
                            [--art ART] [--quantity force|position] [--force-on MARKER [--model MODEL]]
    jawport artisynth-probe --art ART -o CONTROLS.sto [--interpolation current|pre2014] [--step S] [--model MODEL]
                            [--exchange-sides] [--rest MUSCLE=VALUE ...]

FILE is an ArtiSynth probe data file (an input probe's ``.txt``, an output probe's ``.raw``).
Its timing and meaning come from the ``.art`` probe file that attaches it: ``--art``, or else
the one (or the agreeing) ``.art`` beside FILE; without one, from the file's header, and the
values' meaning from ``--quantity`` (3-vectors of force in mN or of position in mm) or unknown.

OUT gets the probe sampled on ArtiSynth's timeline from its start to its stop every ``--step``
seconds (the stop included), interpolated as ArtiSynth does (``--interpolation pre2014``: the
cubic end rule of the ArtiSynth that recorded ``stiffness/``), or with ``--step knots`` its
knots as they are. Default: 0.001 s (JawDemo's step) for an input probe, whose values
ArtiSynth interpolates; the knots for an output probe (a recording). Forces are converted
from mN to N and positions from mm to m, vectors from ArtiSynth's frame (x left, y posterior,
z up) to OpenSim's (x anterior, y up, z right).

``--force-on MARKER`` takes the probe as a force on MARKER (what ArtiSynth's
``frameMarkers/MARKER:externalForce`` is: a ground-frame force at a point fixed on the jaw) and
writes it as OpenSim applies external loads: OUT holds the force and the marker's point (in
its body's frame, from ``--model``, an ``.osim`` or a convert output folder; by default the
embedded Hannam 2008 model), and OUT's stem + ``_external_loads.xml`` beside it is the
ExternalLoads file naming OUT as its datafile, for OpenSim's tools or
``jawport simulate --external-loads``.

Without FILE, ``--art ART`` writes every excitation input probe of the ``.art`` file as one
OpenSim controls storage (a ``time`` column and one column per muscle, what ``jawport simulate
--controls`` and OpenSim's PrescribedController read): each active probe applied as ArtiSynth
applies it (at each step time from its start to its stop; after its stop, current ArtiSynth holds
its last value, while the ArtiSynth of ``--interpolation pre2014``, that of the shipped chewing
recordings, reads 0), inactive probes left out, and probes of ArtiSynth's muscle exciters
(``exciters/rmy``, ``exciters/bi_close``, ...) expanded to their muscles as ArtiSynth's JawModel
builds them from the embedded model's muscle and group tables (each muscle's net excitation: its
own plus each exciter's, clipped to [0, 1]). Columns are the muscles an active probe reaches,
sampled every ``--step`` seconds (default 0.001) from 0 to the latest stop; muscles the jaw-only
model lacks (the hyoid muscles) are kept and named; with ``--model MODEL`` (an ``.osim`` or a convert
output folder) only the muscles MODEL has are written, and the others named. ``--exchange-sides``
makes each probe drive the other side's muscle: the shipped ``leftchew/`` recording was driven so (its
``.art``'s left and right probes were swapped after it was recorded, as the ``switch`` file beside it
says; a line tells the user when such a file is there). ``--rest MUSCLE=VALUE`` (a muscle or a
group, as ``simulate --excite`` names them) gives a muscle's own excitation where no probe sets it:
the recordings' closers rest at ``closers=0.001`` (their recorded force at rest, docs/artisynth.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Literal

from jawport.arguments import PlainDescriptionFormatter, excitation
from jawport.ground.errors import ConversionError, ModelError
from jawport.porting.artisynth.probe_interpolation import DEFAULT_RULE, RULES
from jawport.porting.probe_conversions import DEFAULT_STEP_S, KNOTS, check_storage_name, sides_swap_file


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "artisynth-probe", help="convert an ArtiSynth probe file to an OpenSim .mot/.sto (and ExternalLoads)",
        description=__doc__.split("\n\n", 1)[1], formatter_class=PlainDescriptionFormatter)
    parser.add_argument("probe", type=Path, metavar="FILE", nargs="?",
                        help="an ArtiSynth probe data file (.txt, .raw); without it, --art's excitation probes")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT", help="the .mot or .sto to write")
    parser.add_argument("--interpolation", choices=RULES, default=None,
                        help=f"ArtiSynth's cubic rule: current or the pre-2014 one of ArtiSynth's shipped recordings "
                             f"(default {DEFAULT_RULE}; a cubic probe read without it says which to pick)")
    parser.add_argument("--step", type=step_value, default=None, metavar="S|knots",
                        help=f"sampling step in seconds, or 'knots' (default: {DEFAULT_STEP_S} for an input probe, "
                             "the knots for an output probe)")
    parser.add_argument("--art", type=Path, metavar="ART", help="the .art probe file that attaches FILE")
    parser.add_argument("--quantity", choices=("force", "position"),
                        help="what the values are when no .art says it (3-vectors, mN or mm)")
    parser.add_argument("--force-on", metavar="MARKER",
                        help="the probe is a force on MARKER: also write an OpenSim ExternalLoads file")
    parser.add_argument("--model", type=Path, metavar="MODEL",
                        help="with --force-on: the .osim or convert folder holding MARKER (default: embedded model); "
                             "with --art alone: write only the muscles this model has; with --jaw-orientation: the "
                             "convert folder (or .skel) whose two-DOF TMJ takes the motion")
    parser.add_argument("--exchange-sides", action="store_true",
                        help="with --art alone: each probe drives the other side's muscle (lsm's probe drives rsm), "
                             "as ArtiSynth's leftchew/ recording was driven (its .art's sides were swapped after it "
                             "was recorded: the switch file beside it)")
    parser.add_argument("--rest", action="append", default=[], type=excitation, metavar="MUSCLE=VALUE",
                        help="with --art alone: a muscle's or muscle group's own excitation where no probe sets it "
                             "(default 0; the closers of ArtiSynth's chewing recordings rest at closers=0.001)")
    parser.add_argument("--jaw-orientation", type=Path, metavar="ORIENTATION",
                        help="FILE is the jaw's position probe (mm) and ORIENTATION its axis-angle probe (a JAWS3D "
                             "recording, models/artisynth_recordings/sydney): write the two-DOF TMJ coordinates "
                             "that put the lower incisor on the recorded path (a motion for jawport inverse --track)")
    parser.set_defaults(handler=run, output_kind="file")


def step_value(text: str) -> float | Literal["knots"]:
    if text == KNOTS:
        return KNOTS
    try:
        step = float(text)
    except ValueError:
        step = float("nan")
    if not step > 0 or step == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds or 'knots', got {text!r}")
    return step


def run(args) -> int:
    from jawport import api

    _check_options(args)
    if args.probe is None:
        _print_controls(args, api.art_controls(args.art, args.output, _controls_step(args), args.interpolation,
                                               args.model, args.exchange_sides, args.rest))
    elif args.jaw_orientation is not None:
        _print_motion(args, api.jaws3d_motion(args.probe, args.jaw_orientation, args.output, args.model))
    else:
        _print_storage(args, api.probe_storage(args.probe, args.output, args.art, args.step, args.interpolation,
                                               args.quantity, args.force_on, args.model))
    return 0


def _check_options(args) -> None:
    check_storage_name(args.output)
    if args.model is not None and not (args.force_on or args.jaw_orientation) and args.probe is not None:
        raise ConversionError("--model gives the marker of --force-on; add --force-on MARKER", args.model)
    if args.jaw_orientation is not None and args.force_on:
        raise ConversionError("--jaw-orientation and --force-on read different probes; give one", args.probe)
    if args.probe is None:
        if args.art is None:
            raise ModelError("give a probe FILE, or --art ART to write the .art's excitation probes as controls")
        for option in ("quantity", "force_on"):
            if getattr(args, option) is not None:
                raise ModelError(f"--{option.replace('_', '-')} applies to a probe FILE, not to --art's excitations")
    else:
        for option in ("exchange_sides", "rest"):
            if getattr(args, option):
                raise ModelError(f"--{option.replace('_', '-')} applies to --art's excitations (no probe FILE)")


def _controls_step(args) -> float | None:
    if args.step == KNOTS:
        raise ModelError("--step knots: the excitations are sampled on one time grid; give --step S")
    return args.step


def _print_controls(args, written) -> None:
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model

    found, columns = written.found, written.columns
    inactive = [binding.name.strip() for binding, why in found.skipped if why == "inactive"]
    print(f"{args.art.name}: {len(found.probes)} active excitation probes"
          + (f" ({len(inactive)} inactive left out: {', '.join(inactive)})" if inactive else "")
          + f", 0 s to {found.times_s[-1]:g} s every {written.step_s:g} s ({written.rule} rules)")
    print(f"  {len(columns)} muscles: {', '.join(columns)}")
    left_out = [name for name in found.excitations if name not in columns]
    if left_out:
        print(f"  left out, the model lacks them: {', '.join(left_out)}")
    else:
        jaw_only = {m.name for m in read_artisynth_model(hannam2008_folder()).muscles}
        lacking = [name for name in columns if name not in jaw_only]
        if lacking:
            print(f"  kept, though the jaw-only model lacks them: {', '.join(lacking)}")
    if args.interpolation is None:
        print("  note: current ArtiSynth's rules; ArtiSynth's chewing recordings shipped with jawport were made "
              "with the pre-2014 ones: pass --interpolation pre2014 to reproduce them")
    swap = sides_swap_file(args.art)
    if written.sides_exchanged:
        print("  sides exchanged: each probe drives the other side's muscle")
    elif swap is not None:
        print(f"  note: {swap} says {args.art.name}'s left and right probes were swapped; the motion ArtiSynth "
              "recorded beside it was driven by them unswapped: pass --exchange-sides to reproduce it")
    print(f"wrote {written.path}")


def _print_motion(args, written) -> None:
    import numpy as np

    times, motion = written.times_s, written.motion
    miss = motion.miss_mm()
    intervals = motion.saturated_intervals()
    print(f"{args.probe.name} + {args.jaw_orientation.name}: {len(times)} poses, {times[0]:g} s to {times[-1]:g} s; "
          f"the incisor's path off the two-DOF TMJ's reach (lateral): RMS {np.sqrt(np.mean(miss ** 2)):.3f} mm, "
          f"largest {miss.max():.3f} mm")
    print(f"  coordinates at their range's end in {len(intervals)} interval(s)"
          + (": " + ", ".join(f"{a:g}-{b:g} s" for a, b in intervals[:10]) if intervals else ""))
    print(f"wrote {written.path}")


def _print_storage(args, written) -> None:
    from jawport.porting.probe_loads import column_meanings

    probe, samples, step = written.probe, written.samples, written.step
    sampling = "its knots" if step == KNOTS else f"every {step:g} s, {probe.interpolation} ({written.rule} rule)"
    print(f"{probe.path.name}: {probe.role} probe, {probe.start_s:g} s to {probe.stop_s:g} s (scale "
          f"{probe.time_scale:g}), {len(samples.times_s)} rows: {sampling}")
    for phrase in column_meanings(probe):
        print(f"  {phrase}")
    forces = [c for c in probe.channels if c.quantity == "force"]
    if not args.force_on and len(forces) == 1 and len(probe.channels) == 1:
        print(f"  (--force-on {forces[0].component} also writes an OpenSim ExternalLoads file)")
    print("wrote " + ", ".join(str(path) for path in written.written))
    if args.interpolation is None and step != KNOTS and probe.interpolation.lower().startswith("cubic"):
        print("  note: interpolated with current ArtiSynth's cubic end rule; ArtiSynth's recording stiffness/ "
              "shipped with jawport was made with the pre-2014 rule: pass --interpolation pre2014 to reproduce it")
