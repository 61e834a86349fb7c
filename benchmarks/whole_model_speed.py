"""The whole jaw-and-hyoid model on DART and on OpenSim: the same runs on both, in the same process.

    .venv/bin/python benchmarks/whole_model_speed.py [FOLDER] [--work leftchew,openers] [--duration S]
                                                     [--repeats N] [--step S]

FOLDER is a ``jawport convert --artisynth jawlarynxdemo`` output (default: a fresh conversion in a
temporary folder). The works: ``leftchew``, the recording's excitation probes (sides exchanged, the
closers at rest at 0.001: what ``jawport artisynth-probe --art leftchew.art --interpolation pre2014
--exchange-sides --rest closers=0.001`` writes) through ``--controls``; ``openers``, every opener at
1 (``--excite openers=1``). Each runs for ``--duration`` seconds through ``jawport.simulate`` on
both engines (model loading included), the fastest of ``--repeats``; DART's port also without
loading (its ROS2 steps alone, at ``--step``), with its time per step. Printed: wall times,
real-time factors (simulated / wall time) and the ratio of OpenSim's wall time to DART's. The
issue's goal: DART at least 10x real time.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from timing import fastest

GOAL_REAL_TIME = 10.0
RECORDING = "leftchew"


def _conversion(folder: Path | None, scratch: Path) -> Path:
    from jawport.cli import main

    if folder is not None:
        return folder
    out = scratch / "whole"
    assert main(["convert", "--artisynth", "jawlarynxdemo", "-o", str(out)]) == 0
    return out


def _controls_file(folder: Path, duration_s: float, scratch: Path) -> Path:
    from jawport.porting.conversion import read_whole_conversion
    from jawport.porting.formats.controls import write_controls
    from jawport.validation.chewing_recordings import recording_controls

    conversion, _ = read_whole_conversion(folder)
    controls = recording_controls(conversion.model, RECORDING, duration_s)
    return write_controls(scratch / "controls.sto", controls.times_s, dict(zip(controls.labels, controls.values.T)))


def _stepping_only(folder: Path, work: dict, duration_s: float, step_s: float, repeats: int) -> float:
    import jawport
    from jawport.models.excitations import excitations_by_muscle
    from jawport.porting.conversion import read_whole_conversion
    from jawport.porting.engines.dart_whole import simulate_whole_dart
    from jawport.porting.formats.controls import read_controls

    port = jawport.load_dart_model(folder)
    model = read_whole_conversion(folder)[0].model
    excitations = excitations_by_muscle(model, list(work.get("excitations", {}).items()))
    controls = read_controls(work["controls"]) if "controls" in work else None
    return fastest(lambda: simulate_whole_dart(port, excitations, duration_s, step_s, controls=controls), repeats)


def _works(names: str, controls: Path) -> dict[str, dict]:
    known = {"leftchew": {"controls": controls}, "openers": {"excitations": {"openers": 1.0}}}
    unknown = set(names.split(",")) - set(known)
    if unknown:
        raise SystemExit(f"whole_model_speed: no work {', '.join(sorted(unknown))} (works: {', '.join(known)})")
    return {name: known[name] for name in names.split(",")}


def main(argv: list[str] | None = None) -> int:
    import jawport
    from jawport.porting.engines.dart_whole import DEFAULT_STEP_S

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", nargs="?", type=Path)
    parser.add_argument("--work", default="leftchew,openers")
    parser.add_argument("--duration", type=float, default=0.5)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--step", type=float, default=DEFAULT_STEP_S)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="jawport-whole-bench-") as scratch:
        folder = _conversion(args.folder, Path(scratch))
        works = _works(args.work, _controls_file(folder, args.duration, Path(scratch)))
        for name, work in works.items():
            walls = {engine: fastest(lambda e=engine: jawport.simulate(
                folder, engine=e, duration_s=args.duration, step_s=args.step if e == "dart" else None, **work),
                args.repeats) for engine in ("dart", "opensim")}
            stepping = _stepping_only(folder, work, args.duration, args.step, args.repeats)
            _print_work(name, args, walls, stepping)
    return 0


def _print_work(name: str, args, walls: dict[str, float], stepping: float) -> None:
    print(f"{name}: {args.duration:g} s simulated, fastest of {args.repeats}")
    for engine, wall in walls.items():
        print(f"  {engine:8s} {wall:8.2f} s wall  {args.duration / wall:8.3f}x real time (loading included)")
    steps = args.duration / args.step
    print(f"  dart, stepping only: {stepping:.2f} s, {args.duration / stepping:.3f}x real time, "
          f"{stepping / steps * 1e3:.2f} ms a {args.step * 1e3:g} ms step")
    print(f"  OpenSim / DART wall time: {walls['opensim'] / walls['dart']:.2f}")
    met = args.duration / stepping >= GOAL_REAL_TIME
    print(f"  goal: DART at least {GOAL_REAL_TIME:g}x real time at its step: {'met' if met else 'not met'}")


if __name__ == "__main__":
    raise SystemExit(main())
