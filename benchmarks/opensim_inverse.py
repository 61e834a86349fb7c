"""Per-frame wall time on the CMC tutorial's elbow flexion (Arm26), all measured in one run.

    .venv/bin/python benchmarks/opensim_inverse.py [--repeats N] [--cmc-end S]

* OpenSim's StaticOptimization (AnalyzeTool) on the motion's 121 frames and on its first
  0.2 s: the cost per frame is the difference of the two wall times over the difference of
  their frames (the tool's fixed cost cancels);
* the QP with prescribed motion on the same 121 frames (Static Optimization's problem):
  assembly from OpenSim's API, the QP solve and setting the next frame, per frame (the
  one-off set-up, model load and QP compilation, printed apart);
* the QP tracking the motion with OpenSim simulating Arm26 forward, per step (one per frame);
* OpenSim's CMCTool from 0 to ``--cmc-end`` (default: the whole motion), per motion frame.

Runs alternate (SO, QP, SO, QP, ...) and the fastest of ``--repeats`` counts, so a machine
shared with other work slows both alike; wall time and CPU time (``time.process_time``, which
other work on the machine does not inflate) are both printed. Printed: each figure, the SO / QP
ratio per frame (goal: at least 10) and the CMC / QP-tracking ratio. One core (BLAS threads 1).
"""

from __future__ import annotations

import os

for variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(variable, "1")

import argparse  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

GOAL_RATIO = 10.0
SHORT_WINDOW_S = 0.2


def pin_to_one_core() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})


def static_optimization_pair(motion) -> dict:
    """Wall and CPU seconds of SO over the whole motion and over its first SHORT_WINDOW_S, and frames."""
    from jawport.inverse.studies.handle import arm26_model_path, arm26_motion_path
    from jawport.validation.opensim_tools import run_static_optimization

    start, end = float(motion.times_s[0]), float(motion.times_s[-1])
    full = run_static_optimization(arm26_model_path(), arm26_motion_path(), start, end)
    short = run_static_optimization(arm26_model_path(), arm26_motion_path(), start, start + SHORT_WINDOW_S)
    frames = len(full.times_s) - len(short.times_s)
    return {"wall": (full.wall_s - short.wall_s) / frames, "cpu": (full.cpu_s - short.cpu_s) / frames,
            "frames": len(full.times_s), "full_wall_s": full.wall_s}


def qp_loop(prescribed: bool) -> dict:
    """Wall and CPU seconds per frame (or step) of the QP's loop, set-up apart, and the run."""
    from jawport.inverse.controller import InverseWarning
    from jawport.inverse.opensim.run import OpenSimRun, run_steps
    from jawport.inverse.studies.arm26_tutorial import tutorial_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)
        began = time.perf_counter()
        run = OpenSimRun(tutorial_scenario(prescribed=prescribed))
        setup = time.perf_counter() - began
        began, began_cpu = time.perf_counter(), time.process_time()
        records, _ = run_steps(run)
        wall, cpu = time.perf_counter() - began, time.process_time() - began_cpu
    parts = {part: float(np.median([r[part] for r in records])) for part in ("assembly", "solve", "plant")}
    return {"wall": wall / len(records), "cpu": cpu / len(records), "setup_s": setup, "frames": len(records), **parts}


def cmc_run(end_s: float | None, motion):
    from jawport.models.shipped import arm26_folder
    from jawport.validation.opensim_tools import run_cmc

    start = float(motion.times_s[0])
    end = float(motion.times_s[-1]) if end_s is None else end_s
    began_cpu = time.process_time()
    run = run_cmc(arm26_folder(), start, end)
    frames = int(np.sum((motion.times_s > start) & (motion.times_s <= end + 1e-9)))
    return run, frames, time.process_time() - began_cpu


def ms(seconds: float) -> str:
    return f"{1e3 * seconds:8.3f} ms"


def best(runs: list[dict], key: str) -> float:
    return min(r[key] for r in runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--cmc-end", type=float, default=None, help="end of the CMC run in s (default: the motion's)")
    args = parser.parse_args()
    pin_to_one_core()
    from jawport.inverse.opensim.motion import read_motion
    from jawport.inverse.studies.handle import arm26_motion_path

    motion = read_motion(arm26_motion_path())
    so, qp = [], []
    for _ in range(args.repeats):
        so.append(static_optimization_pair(motion))
        qp.append(qp_loop(prescribed=True))
    fastest = min(qp, key=lambda r: r["wall"])
    print(f"Static Optimization, {so[0]['frames']} frames (fastest whole run {best(so, 'full_wall_s'):.3f} s): "
          f"per frame {ms(best(so, 'wall'))} wall, {ms(best(so, 'cpu'))} CPU")
    print(f"QP, prescribed motion, the same frames: per frame {ms(best(qp, 'wall'))} wall, {ms(best(qp, 'cpu'))} CPU "
          f"(medians: assembly {ms(fastest['assembly'])}, solve {ms(fastest['solve'])}, next frame "
          f"{ms(fastest['plant'])}); set-up {fastest['setup_s']:.3f} s")
    print(f"ratio SO / QP per frame: {best(so, 'wall') / best(qp, 'wall'):.1f} wall, "
          f"{best(so, 'cpu') / best(qp, 'cpu'):.1f} CPU (goal: at least {GOAL_RATIO:g})")
    tracking = qp_loop(prescribed=False)
    print(f"QP tracking, OpenSim simulating forward: per step {ms(tracking['wall'])} wall, {ms(tracking['cpu'])} CPU "
          f"(medians: assembly {ms(tracking['assembly'])}, solve {ms(tracking['solve'])}, OpenSim integration "
          f"{ms(tracking['plant'])})")
    cmc, frames, cmc_cpu = cmc_run(args.cmc_end, motion)
    print(f"CMC: {cmc.wall_s:.2f} s wall, {cmc_cpu:.2f} s CPU for {frames} motion frames ({cmc.windows} windows): "
          f"per frame {ms(cmc.wall_s / frames)} wall, {ms(cmc_cpu / frames)} CPU")
    print(f"ratio CMC / QP tracking per frame: {cmc.wall_s / frames / tracking['wall']:.0f} wall, "
          f"{cmc_cpu / frames / tracking['cpu']:.0f} CPU")


if __name__ == "__main__":
    main()
