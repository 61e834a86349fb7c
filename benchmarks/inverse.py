"""Time per inverse-dynamics step on the 24-muscle bruxism jaw, on one core.

Prints the median and 95th percentile of (a) dynamics assembly (DART state, muscle columns,
one KKT factorisation, QP parameter values) and (b) the QP solve (parameter values into the
compiled problem's data, then the solver), and the solver's own time. The one compilation
happens when the run is set up, before the first step. For comparison the same frame is solved through the
equations of OpenSim's Static Optimization (minimise the sum of squared activations subject
to the movement being met exactly, 0 <= a <= 1; no reaction-force goals, which that method
cannot express) with SciPy's SLSQP, and the ratio of the two solve times is printed.

    .venv/bin/python benchmarks/inverse.py [scenario] [--repeats N]
"""

from __future__ import annotations

import os

for variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS"):
    os.environ.setdefault(variable, "1")

import argparse  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

from jawport.inverse.qp import DEFAULT_SOLVER, SOLVERS  # noqa: E402


def pin_to_one_core() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})


def time_run(scenario_name: str, solver_name: str):
    from jawport.inverse.controller import InverseRun, InverseWarning, timed_step
    from jawport.inverse.studies.catalogue import build_scenario

    started = time.perf_counter()
    run = InverseRun(build_scenario(scenario_name), solver=solver_name)
    print(f"set-up (scenario, DART plant, one compilation, parameter map): {time.perf_counter() - started:.3f} s")
    steps = int(round(run.scenario.duration_s / run.scenario.step_s))
    assembly, solve, solver = [], [], []
    frames = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)
        for _ in range(steps):
            timed = timed_step(run)
            assembly.append(timed.assembly_s)
            solve.append(timed.solve_s)
            solver.append(timed.solution.solve_time_s)
            frames.append((timed.step, timed.values))
    return run, np.array(assembly), np.array(solve), np.array(solver), frames


def static_optimization_time(run, step, repeats: int) -> float:
    """Median time of SLSQP on min sum(a^2) s.t. J_m u+(a) = v*, 0 <= a <= 1 for one frame."""
    import scipy.optimize

    values = run.qp_values(step)
    scale = run.scenario.movement.velocity_scale * np.sqrt(run.scenario.movement.weight)
    matrix, offset = values.movement_matrix / scale, values.movement_offset / scale
    n = matrix.shape[1]
    constraint = {"type": "eq", "fun": lambda a: matrix @ a + offset, "jac": lambda a: matrix}
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        scipy.optimize.minimize(lambda a: a @ a, np.full(n, 0.1), jac=lambda a: 2.0 * a, method="SLSQP",
                                bounds=[(0.0, 1.0)] * n, constraints=[constraint],
                                options={"ftol": 1e-12, "maxiter": 200})
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def qp_time_for_frame(run, values, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run.qp.solve(values)
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def milliseconds(label: str, seconds: np.ndarray) -> str:
    return f"{label:<28} median {1e3 * np.median(seconds):7.3f} ms   p95 {1e3 * np.percentile(seconds, 95):7.3f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default="bruxism-molar-out")
    parser.add_argument("--repeats", type=int, default=50)
    parser.add_argument("--solver", choices=SOLVERS, default=DEFAULT_SOLVER)
    args = parser.parse_args()
    pin_to_one_core()
    run, assembly, solve, solver, frames = time_run(args.scenario, args.solver)
    print(f"{args.scenario}: {len(run.scenario.muscles)} muscles, {len(assembly)} steps of "
          f"{run.scenario.step_s * 1e3:g} ms, solver {run.qp.solver}, one core")
    print(milliseconds("dynamics assembly", assembly))
    print(milliseconds("QP solve (data + solver)", solve))
    print(milliseconds("  of which solver", solver))
    print(milliseconds("total per step", assembly + solve))
    step, values = frames[len(frames) // 2]
    so = static_optimization_time(run, step, args.repeats)
    qp = qp_time_for_frame(run, values, args.repeats)
    print(f"frame t={run.scenario.step_s * (len(frames) // 2 + 1):.2f} s: QP {1e3 * qp:.3f} ms, "
          f"Static Optimization equations (SLSQP) {1e3 * so:.3f} ms, ratio SO/QP {so / qp:.2f}")


if __name__ == "__main__":
    main()
