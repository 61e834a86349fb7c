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
shared with other work slows both alike. Printed: each figure, the SO / QP ratio per frame
(goal: at least 10) and the CMC / QP-tracking ratio. One core (BLAS threads 1).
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


def static_optimization_pair(motion) -> tuple[float, float, int, int]:
    """Wall times of SO over the whole motion and over its first SHORT_WINDOW_S, and their frames."""
    from jawport.inverse.studies.handle import arm26_model_path, arm26_motion_path
    from jawport.validation.opensim_tools import run_static_optimization

    start, end = float(motion.times_s[0]), float(motion.times_s[-1])
    full = run_static_optimization(arm26_model_path(), arm26_motion_path(), start, end)
    short = run_static_optimization(arm26_model_path(), arm26_motion_path(), start, start + SHORT_WINDOW_S)
    return full.wall_s, short.wall_s, len(full.times_s), len(short.times_s)


def qp_run(prescribed: bool):
    """(per-frame in-loop seconds, set-up seconds, result) of one QP run on the tutorial motion."""
    from jawport.inverse.controller import InverseWarning
    from jawport.inverse.opensim.run import run_opensim_inverse
    from jawport.inverse.studies.arm26_tutorial import tutorial_scenario

    began = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)
        result = run_opensim_inverse(tutorial_scenario(prescribed=prescribed))
    wall = time.perf_counter() - began
    per_frame = result.assembly_times_s + result.solve_times_s + result.plant_times_s
    return per_frame, wall - per_frame.sum(), result


def cmc_run(end_s: float | None, motion):
    from jawport.models.shipped import arm26_folder
    from jawport.validation.opensim_tools import run_cmc

    start = float(motion.times_s[0])
    end = float(motion.times_s[-1]) if end_s is None else end_s
    run = run_cmc(arm26_folder(), start, end)
    frames = int(np.sum((motion.times_s > start) & (motion.times_s <= end + 1e-9)))
    return run, frames


def ms(seconds: float) -> str:
    return f"{1e3 * seconds:8.3f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--cmc-end", type=float, default=None, help="end of the CMC run in s (default: the motion's)")
    args = parser.parse_args()
    pin_to_one_core()
    from jawport.inverse.opensim.motion import read_motion
    from jawport.inverse.studies.handle import arm26_motion_path

    motion = read_motion(arm26_motion_path())
    so_full, so_short, qp_frames, setups = [], [], [], []
    for _ in range(args.repeats):
        full, short, frames_full, frames_short = static_optimization_pair(motion)
        so_full.append(full)
        so_short.append(short)
        per_frame, setup, prescribed = qp_run(prescribed=True)
        qp_frames.append(per_frame)
        setups.append(setup)
    so_per_frame = (min(so_full) - min(so_short)) / (frames_full - frames_short)
    qp_per_frame = min(float(np.mean(f)) for f in qp_frames)
    qp_median = min(float(np.median(f)) for f in qp_frames)
    print(f"Static Optimization: {frames_full} frames in {min(so_full):.3f} s, {frames_short} in {min(so_short):.3f} s; "
          f"per frame {ms(so_per_frame)}")
    print(f"QP, prescribed motion (same frames): per frame {ms(qp_per_frame)} mean, {ms(qp_median)} median "
          f"(assembly {ms(float(np.median(prescribed.assembly_times_s)))}, solve "
          f"{ms(float(np.median(prescribed.solve_times_s)))}, next frame {ms(float(np.median(prescribed.plant_times_s)))}); "
          f"set-up {min(setups):.3f} s")
    print(f"ratio SO / QP per frame: {so_per_frame / qp_per_frame:.1f} (goal: at least {GOAL_RATIO:g})")
    tracking_frames, _, tracking = qp_run(prescribed=False)
    print(f"QP tracking, OpenSim simulating forward: per step {ms(float(np.mean(tracking_frames)))} "
          f"(assembly {ms(float(np.median(tracking.assembly_times_s)))}, solve "
          f"{ms(float(np.median(tracking.solve_times_s)))}, OpenSim integration "
          f"{ms(float(np.median(tracking.plant_times_s)))})")
    cmc, frames = cmc_run(args.cmc_end, motion)
    cmc_per_frame = cmc.wall_s / frames
    print(f"CMC: {cmc.wall_s:.2f} s for {frames} motion frames ({cmc.windows} windows): per frame {ms(cmc_per_frame)}, "
          f"per window {ms(cmc.wall_s / cmc.windows)}")
    print(f"ratio CMC / QP tracking per frame: {cmc_per_frame / float(np.mean(tracking_frames)):.0f}")


if __name__ == "__main__":
    main()
