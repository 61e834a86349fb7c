"""Forward-simulation benchmark: 1 s of passive opening, OpenSim port vs DART port, one run.

    .venv/bin/python benchmarks/forward.py [FOLDER] [--repeats N]

FOLDER is a ``jawport convert`` output holding one ``.osim`` and one ``.skel``; without it the
shipped Hannam 2008 model is ported as ``jawport convert`` ports it (thesis workflow with the
DART replica's passive-opening lengths) and both files are written to a temporary folder. Each engine runs ``--repeats``
times (the fastest run counts); model loading is inside each timed run. Printed: wall time of
each engine, their ratio (goal: DART at least 2x faster than OpenSim) and the incisor-path
difference (goal: within 0.5 mm). OpenSim is timed as jawport samples it (one
``Manager.integrate`` call per 5 ms report step) and, for reference, in a single
``integrate`` call to the end.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

DURATION_S = 1.0
GOAL_RATIO = 2.0
GOAL_DIFFERENCE_MM = 0.5


def _model_files(folder: Path | None, scratch: Path) -> tuple[Path, Path]:
    if folder is not None:
        return next(folder.glob("*.osim")), next(folder.glob("*.skel"))
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model
    from jawport.porting.formats.opensim import write_opensim_model
    from jawport.porting.formats.skel import write_skel
    from jawport.porting.methods.passive_opening import passive_opening_lengths
    from jawport.porting.methods.thesis import port_thesis_workflow

    model = read_artisynth_model(hannam2008_folder())
    ported = port_thesis_workflow(model, passive_opening_lengths(model))
    return write_opensim_model(ported, scratch).osim, write_skel(ported, scratch / "hannam2008.skel")


def _fastest(function, repeats: int):
    best, result = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return result, best


def _opensim_single_call_s(osim: Path) -> float:
    import opensim

    start = time.perf_counter()
    model = opensim.Model(str(osim))
    state = model.initSystem()
    manager = opensim.Manager(model)
    manager.setIntegratorAccuracy(1e-6)
    manager.initialize(state)
    manager.integrate(DURATION_S)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", nargs="?", type=Path)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)

    import opensim

    from jawport.porting.engines.dart_port import DEFAULT_METHOD, DEFAULT_STEP_S, DartPort, simulate_dart_port
    from jawport.porting.engines.opensim import DEFAULT_ACCURACY, simulate_constant_excitations
    from jawport.validation.engines import compare_runs

    opensim.Logger.setLevelString("warn")
    with tempfile.TemporaryDirectory() as scratch:
        osim, skel = _model_files(args.folder, Path(scratch))
        opensim_run, opensim_s = _fastest(lambda: simulate_constant_excitations(osim, {}, DURATION_S), args.repeats)
        dart_run, dart_s = _fastest(lambda: simulate_dart_port(DartPort.from_skel(skel), {}, DURATION_S), args.repeats)
        single_s = min(_opensim_single_call_s(osim) for _ in range(args.repeats))
    result = compare_runs("passive opening", opensim_run, dart_run, opensim_s, dart_s)
    print(f"model: {osim.name} / {skel.name}; {DURATION_S:g} s passive opening, fastest of {args.repeats}")
    print(f"OpenSim port (RK-Merson, accuracy {DEFAULT_ACCURACY:g}, 5 ms sampling): {opensim_s:.3f} s")
    print(f"OpenSim port (one integrate call, no sampling):                 {single_s:.3f} s")
    print(f"DART port ({DEFAULT_METHOD}, fixed step {DEFAULT_STEP_S:g} s):                      {dart_s:.3f} s")
    print(f"ratio OpenSim / DART: {result.speed_ratio:.2f} (goal >= {GOAL_RATIO:g}; "
          f"{'met' if result.speed_ratio >= GOAL_RATIO else 'NOT met'}); "
          f"against the single-call OpenSim time: {single_s / dart_s:.2f}")
    print(f"incisor path difference: RMSE {result.incisor_rmse_mm:.4f} mm, "
          f"max {result.incisor_max_difference_mm:.4f} mm "
          f"(goal within {GOAL_DIFFERENCE_MM:g} mm; "
          f"{'met' if result.incisor_max_difference_mm <= GOAL_DIFFERENCE_MM else 'NOT met'})")
    print(f"final gape: OpenSim {result.final_gape_opensim_mm:.3f} mm, DART {result.final_gape_dart_mm:.3f} mm")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
