"""The jaw QP step per candidate solver, closed loop on the FMU, on one core.

    .venv/bin/python benchmarks/inverse_solvers.py [--steps N]

The QP of every step of ArtiSynth's inverse target in closed loop on the jawdemo fit FMU (25
exciters, 24 muscles; :mod:`jawport.inverse.closed_loop`) is recorded once, then solved again,
in order and warm-started where the solver can, by each candidate: DAQP (jawport's default) and
OSQP through the compiled parameter map, PIQP and Clarabel through cvxpy's ``Problem.solve``.
Printed: how far the default solver's activations are from the exact minimiser on their active set
(one KKT solve a step); per candidate the median and 95th percentile of the solve time (parameter
values written, solver run, solution read), the largest activation difference from the default
solver's over all steps and the range of the QP's cost minus the default solver's at the same step
(how flat the QP is where they differ); the fastest candidate, and the fastest within 1e-6 of the
default's activations (goal: at or under 0.5 ms); then the controller's whole step (assembly and
solve) with the default solver. CVXPYgen (``pip install
cvxpygen``, in the ``benchmark`` extra) generates C code for the same problem with OSQP inside,
compiled into a Python module in a temporary folder when the benchmark starts (about 20 s); it is
timed at OSQP's default tolerances and at the compiled OSQP's, without polishing, which its code
does not offer.
"""

from __future__ import annotations

import os

for variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS"):
    os.environ.setdefault(variable, "1")

import argparse  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

from jawport.inverse.qp import DEFAULT_SOLVER  # noqa: E402

CANDIDATES = ("DAQP", "OSQP", "PIQP", "CLARABEL")
GENERATED_MODULE = "jaw_qp_cvxpygen"
ACTIVE_WITHIN = 1e-9  # an inequality row within this (relative) of its bound is active
GOAL_MS = 0.5
SAME_WITHIN = 1e-6


def recorded_steps(steps: int):
    """(the controller, each step's QP values, each step's assembly time, each step's solve time) of a
    closed loop on the FMU."""
    from jawport.inverse.closed_loop import closed_loop_run, closed_loop_step
    from jawport.inverse.plants.catalogue import opened_plant
    from jawport.inverse.studies.artisynth_inverse import artisynth_inverse_scenario
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model

    scenario = artisynth_inverse_scenario(read_artisynth_model(hannam2008_folder()))
    with opened_plant("fmu") as plant:
        run, order = closed_loop_run(scenario, plant)
        rows = [closed_loop_step(run, plant, order)
                for _ in range(min(steps, int(round(scenario.duration_s / scenario.step_s))))]
    return (run, [row["values"] for row in rows], np.array([row["assembly"] for row in rows]),
            np.array([row["solve"] for row in rows]))


def exact_on_active_set(qp) -> np.ndarray:
    """The activations of the minimiser of the dense QP DAQP last solved with its active rows held
    as equalities, by one KKT solve: how far DAQP's own solution is from exact."""
    from jawport.inverse.compiled_daqp import EQUALITY

    compiled = qp.compiled
    hessian, linear, rows, upper, lower, sense = compiled.dense_problem()
    found = rows @ compiled.last_x
    at_upper = np.abs(found - upper) <= ACTIVE_WITHIN * (1.0 + np.abs(upper))
    at_lower = np.isfinite(lower) & (np.abs(found - lower) <= ACTIVE_WITHIN * (1.0 + np.abs(lower)))
    active = (sense == EQUALITY) | at_upper | at_lower
    sides = np.where(at_upper, upper, lower)[active]
    count = int(active.sum())
    kkt = np.block([[hessian, rows[active].T], [rows[active], np.zeros((count, count))]])
    solution = np.linalg.lstsq(kkt, np.concatenate([-linear, sides]), rcond=None)[0]
    start = compiled.map.columns_of[qp.activations.id]
    return np.clip(solution[start:start + qp.activations.size], qp.lower, qp.upper)


def timed_solves(qp, values, solve, after=None):
    """(times, activations, costs) of ``solve(step)`` for every step's values; ``after(qp)`` runs
    after each solve, outside its time."""
    times, activations, costs = [], [], []
    for step in values:
        began = time.perf_counter()
        solution = solve(step)
        times.append(time.perf_counter() - began)
        if after is not None:
            after(qp)
        activations.append(solution.activations)
        costs.append(cost(qp, solution.activations))
    return np.array(times), np.array(activations), np.array(costs)


def solve_all(run, values, solver: str):
    from jawport.inverse.closed_loop import solve_within_reach
    from jawport.inverse.qp import ActivationQp

    qp = ActivationQp(run.qp.sizes, np.zeros((0, run.qp.sizes.muscles)), solver, muscle_map=run.qp.muscle_map)
    exact: list[np.ndarray] = []
    found = timed_solves(qp, values, lambda step: solve_within_reach(qp, step),
                         (lambda solved: exact.append(exact_on_active_set(solved))) if solver == "DAQP" else None)
    if exact:
        print(f"DAQP's activations against the exact minimiser on their active set (one KKT solve a step): "
              f"largest difference {float(np.abs(found[1] - np.array(exact)).max()):.1e}")
    return found


def generated_solves(run, values, folder: str) -> dict:
    """CVXPYgen's generated OSQP code for the step's problem, per tolerance: (times, activations, costs)."""
    import sys

    import cvxpygen.cpg as cpg

    from jawport.inverse.qp import OSQP_TOLERANCE, ActivationQp

    qp = ActivationQp(run.qp.sizes, np.zeros((0, run.qp.sizes.muscles)), "CLARABEL", muscle_map=run.qp.muscle_map)
    here = os.getcwd()
    os.chdir(folder)  # CVXPYgen imports its module by the folder's name
    sys.path.insert(0, folder)
    try:
        cpg.generate_code(qp.problem, code_dir=GENERATED_MODULE, solver="OSQP", wrapper=True)
        module = __import__(f"{GENERATED_MODULE}.cpg_solver", fromlist=["cpg_solve"])
    finally:
        os.chdir(here)
    qp.problem.register_solve("CPG", module.cpg_solve)
    tolerances = {"OSQP defaults": {},
                  f"tolerance {OSQP_TOLERANCE:g}": {"eps_abs": OSQP_TOLERANCE, "eps_rel": OSQP_TOLERANCE,
                                                    "max_iter": 200000}}
    return {f"CVXPYgen ({label})": timed_solves(qp, values, lambda step, s=settings: qp.solve_with("CPG", step, **s))
            for label, settings in tolerances.items()}


def cost(qp, activations: np.ndarray) -> float:
    """The QP's objective at ``activations`` with the step's parameter values (cvxpy evaluates it)."""
    qp.activations.value = activations
    if qp.slack.size:
        qp.slack.value = np.zeros(qp.slack.size)
    return float(qp.problem.objective.value)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run, values, assembly, solve = recorded_steps(args.steps)
        found = {solver: solve_all(run, values, solver) for solver in CANDIDATES}
        with tempfile.TemporaryDirectory() as folder:
            found.update(generated_solves(run, values, folder))
    _, reference, reference_cost = found[DEFAULT_SOLVER]
    print(f"{len(values)} steps of the closed loop on the FMU, QP of {run.qp.sizes.muscles} exciters")
    for solver, (times, activations, costs) in found.items():
        difference = float(np.abs(activations - reference).max())
        print(f"{solver} solve median {1e3 * np.median(times):.3f} ms, 95th percentile "
              f"{1e3 * np.percentile(times, 95):.3f} ms; largest activation difference from {DEFAULT_SOLVER} "
              f"{difference:.2e} ({'within' if difference <= SAME_WITHIN else 'beyond'} {SAME_WITHIN:g}), "
              f"cost minus {DEFAULT_SOLVER}'s {float(np.min(costs - reference_cost)):.1e} to "
              f"{float(np.max(costs - reference_cost)):.1e}")
    def median_ms(solver: str) -> float:
        return 1e3 * float(np.median(found[solver][0]))

    same = [solver for solver, (_, activations, _) in found.items()
            if np.abs(activations - reference).max() <= SAME_WITHIN]
    fastest, fastest_same = min(found, key=median_ms), min(same, key=median_ms)
    print(f"fastest: {fastest}, {median_ms(fastest):.3f} ms; fastest with {DEFAULT_SOLVER}'s activations within "
          f"{SAME_WITHIN:g}: {fastest_same}, {median_ms(fastest_same):.3f} ms (goal <= {GOAL_MS} ms)")
    step = assembly + solve
    print(f"controller step with {DEFAULT_SOLVER} (assembly {1e3 * np.median(assembly):.3f} ms + solve "
          f"{1e3 * np.median(solve):.3f} ms, medians): {1e3 * np.median(step):.3f} ms")


if __name__ == "__main__":
    main()
