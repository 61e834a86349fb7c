"""The per-step quadratic program, built once as a DPP cvxpy problem.

    minimise  ||P_m a + c_m||^2 + ||P_f a + c_f||^2 + ||w2 o a||^2 + w1^T a + k * sum(s)
    s.t.      lo <= a <= hi (0 and 1 unless given),  C a = 0 (preconditions),
              P_lo a + c_lo >= -s,  P_hi a + c_hi <= s,  s >= 0 (force bounds),
              r_lo <= E a <= r_hi (each muscle's reachable activation, when a muscle map E is given)

The movement and force rows are stacked into one parameter and one sum of squares.
The term weights are folded into the parameter values (sqrt(weight) times the rows), so
changing a weight never recompiles. Force bounds carry slack with a large exact penalty: an
unreachable bound gives the best activation with a nonzero slack instead of an infeasible
problem. Each step only writes the parameters' values and re-solves: with DAQP (the default, a
dual active-set method: exact once its active set is found; :mod:`jawport.inverse.compiled_daqp`)
or OSQP (warm started, one persistent solver whose data are updated in place) straight into the
parameter vector of the compiled parameter map of :mod:`jawport.inverse.compiled_qp` (each
``Parameter.value`` is a view of it); with Clarabel (an interior-point method, no warm start) into
each parameter's own array, through cvxpy's ``Problem.solve``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from jawport.ground.errors import SolverError

BOUND_SLACK_PENALTY = 1e4
EMPTY = np.zeros(0)
EMPTY.flags.writeable = False
OSQP_TOLERANCE = 1e-9
# the solvers fed through the compiled parameter map; the others re-solve through cvxpy's Problem.solve
COMPILED_SOLVERS = ("OSQP", "DAQP")
SOLVERS = (*COMPILED_SOLVERS, "CLARABEL")
DEFAULT_SOLVER = "DAQP"
# each parameter's value: the QpValues fields stacked along their first axis (movement and force
# rows form one least-squares term)
PARAMETER_FIELDS = MappingProxyType({
    "tracking_matrix": ("movement_matrix", "force_matrix"), "tracking_offset": ("movement_offset", "force_offset"),
    **{name: (name,) for name in ("l2_sqrt_weights", "l1_weights", "lower_matrix", "lower_offset", "upper_matrix",
                                  "upper_offset", "reachable_lower", "reachable_upper")},
})


@dataclass(frozen=True)
class QpSizes:
    muscles: int
    movement_rows: int
    force_rows: int
    lower_rows: int
    upper_rows: int


@dataclass(frozen=True)
class QpValues:
    """Numbers for one step (weights already folded in); ``reachable_lower`` and ``reachable_upper``
    are each muscle's activation range over the step (empty unless the QP has a muscle map)."""

    movement_matrix: np.ndarray
    movement_offset: np.ndarray
    force_matrix: np.ndarray
    force_offset: np.ndarray
    l2_sqrt_weights: np.ndarray
    l1_weights: np.ndarray
    lower_matrix: np.ndarray
    lower_offset: np.ndarray
    upper_matrix: np.ndarray
    upper_offset: np.ndarray
    reachable_lower: np.ndarray = field(default_factory=lambda: EMPTY)
    reachable_upper: np.ndarray = field(default_factory=lambda: EMPTY)


@dataclass(frozen=True)
class QpSolution:
    activations: np.ndarray
    status: str
    bound_slack: float
    solve_time_s: float


class ActivationQp:
    """The DPP problem and its parameters; ``solve`` re-uses the compiled problem."""

    def __init__(self, sizes: QpSizes, precondition_matrix: np.ndarray, solver: str = DEFAULT_SOLVER,
                 bounds: tuple[np.ndarray, np.ndarray] | None = None, tolerance: float = OSQP_TOLERANCE,
                 muscle_map: np.ndarray | None = None):
        """``bounds``: each activation's (lower, upper) limits, 0 and 1 when None; ``tolerance``:
        OSQP's absolute and relative tolerance (its polished solutions are exact once the active
        bounds are found); ``muscle_map``: each muscle's activation from the variables (muscles x
        variables), whose reachable range each step's values give."""
        import cvxpy as cp

        self.sizes = sizes
        self.solver = solver
        self.tolerance = tolerance
        n = sizes.muscles
        self.lower: np.ndarray
        self.upper: np.ndarray
        self.lower, self.upper = (np.zeros(n), np.ones(n)) if bounds is None else (
            np.asarray(bounds[0], dtype=float), np.asarray(bounds[1], dtype=float))
        self.muscle_map = None if muscle_map is None else np.asarray(muscle_map, dtype=float)
        self.activations = cp.Variable(n, name="activations")
        self.slack = cp.Variable(sizes.lower_rows + sizes.upper_rows, name="slack")
        self.parameters = self._make_parameters(cp, sizes, 0 if self.muscle_map is None else len(self.muscle_map))
        self.problem = cp.Problem(cp.Minimize(self._objective(cp)), self._constraints(cp, precondition_matrix))
        self.previous = self.lower.copy()
        self.compiled = self._compile() if solver in COMPILED_SOLVERS else None
        self._views = {name: self.compiled.parameter_view(parameter) if self.compiled is not None
                       else np.zeros(parameter.shape) for name, parameter in self.parameters.items()}
        self._writes = tuple((name, PARAMETER_FIELDS[name], self._views[name], _binder(parameter))
                             for name, parameter in self.parameters.items())

    @staticmethod
    def _make_parameters(cp, sizes: QpSizes, reachable_rows: int) -> dict:
        n = sizes.muscles
        rows = sizes.movement_rows + sizes.force_rows
        shapes = {
            "tracking_matrix": (rows, n), "tracking_offset": (rows,),
            "lower_matrix": (sizes.lower_rows, n), "lower_offset": (sizes.lower_rows,),
            "upper_matrix": (sizes.upper_rows, n), "upper_offset": (sizes.upper_rows,),
            "reachable_lower": (reachable_rows,), "reachable_upper": (reachable_rows,),
        }
        parameters = {k: cp.Parameter(s, name=k) for k, s in shapes.items() if 0 not in s}
        parameters["l2_sqrt_weights"] = cp.Parameter(n, nonneg=True, name="l2_sqrt_weights")
        parameters["l1_weights"] = cp.Parameter(n, nonneg=True, name="l1_weights")
        return parameters

    def _objective(self, cp):
        p, a = self.parameters, self.activations
        terms = [cp.sum_squares(cp.multiply(p["l2_sqrt_weights"], a)), p["l1_weights"] @ a]
        if "tracking_matrix" in p:
            terms.append(cp.sum_squares(p["tracking_matrix"] @ a + p["tracking_offset"]))
        if self.slack.size:
            terms.append(BOUND_SLACK_PENALTY * cp.sum(self.slack))
        return cp.sum(cp.hstack(terms))

    def _constraints(self, cp, precondition_matrix: np.ndarray) -> list:
        p, a = self.parameters, self.activations
        constraints = [a >= self.lower, a <= self.upper]
        if precondition_matrix.size:
            constraints.append(precondition_matrix @ a == 0.0)
        lower, upper = self.sizes.lower_rows, self.sizes.upper_rows
        if self.slack.size:
            constraints.append(self.slack >= 0.0)
        if lower:
            constraints.append(p["lower_matrix"] @ a + p["lower_offset"] >= -self.slack[:lower])
        if upper:
            constraints.append(p["upper_matrix"] @ a + p["upper_offset"] <= self.slack[lower:])
        if self.muscle_map is not None:
            muscles = self.muscle_map @ a
            constraints.extend([muscles >= p["reachable_lower"], muscles <= p["reachable_upper"]])
        return constraints

    def is_dpp(self) -> bool:
        return self.problem.is_dpp()

    def solve(self, values: QpValues) -> QpSolution:
        self._write(values)
        if self.compiled is not None:
            return self._solve_compiled()
        self.problem.solve(solver=self.solver, warm_start=True, enforce_dpp=True, **self._options())
        return self._problem_solution()

    def solve_with(self, method: str, values: QpValues, **settings) -> QpSolution:
        """:meth:`solve` through a solve method registered on the problem by cvxpy's
        ``Problem.register_solve`` (CVXPYgen's generated code registers one), with its settings."""
        self._write(values)
        self.problem.solve(method=method, **settings)
        return self._problem_solution()

    def _problem_solution(self) -> QpSolution:
        """The solution cvxpy's ``Problem.solve`` left in the variables."""
        slack = self.slack.value if self.slack.size else np.zeros(0)
        return self._solution(self.activations.value, slack, str(self.problem.status), self._solve_time())

    def _write(self, values: QpValues) -> None:
        """Each parameter's value written into its array, which becomes its ``Parameter.value``
        (without cvxpy's per-assignment validation, most of a re-solve's time for small problems:
        the shapes and finiteness are checked here, the signs by the callers, square roots of
        non-negative weights)."""
        for name, fields, view, _ in self._writes:
            _write_rows(view, values, fields, name)
        storage = self.compiled.vector if self.compiled is not None else None
        if storage is None or not np.isfinite(storage).all():
            for name, view in self._views.items():
                if not np.isfinite(view).all():
                    raise SolverError(f"QP parameter {name} is not finite (a NaN or infinite target or model value)")
        for _, _, view, bind in self._writes:
            bind(view)

    def _compile(self):
        """Compile once (parameters at zero) and read the parameter map the solver is fed through."""
        from jawport.inverse.compiled_daqp import CompiledDaqp
        from jawport.inverse.compiled_qp import CompiledOsqp

        for parameter in self.problem.parameters():
            parameter.value = np.zeros(parameter.shape)
        variables = [self.activations] + ([self.slack] if self.slack.size else [])
        compiled = {"OSQP": CompiledOsqp, "DAQP": CompiledDaqp}[self.solver]
        return compiled(self.problem, variables, self._options())

    def _solve_compiled(self) -> QpSolution:
        assert self.compiled is not None
        found = self.compiled.solve_vector()
        slack = found.values.get(self.slack.id, EMPTY)
        return self._solution(found.values.get(self.activations.id), slack, found.status, found.solve_time_s)

    def _solution(self, activations, slack, status: str, solve_time_s: float) -> QpSolution:
        """The solution, or the previous activations when the solver returned none."""
        if activations is None:
            return QpSolution(self.previous.copy(), status, float("nan"), solve_time_s)
        # np.clip's value, without its dispatch overhead on a short vector
        clipped = np.maximum(activations, self.lower)
        self.previous = np.minimum(clipped, self.upper, out=clipped)
        slack = np.asarray(slack)
        return QpSolution(self.previous.copy(), status, float(slack.sum()) if slack.size else 0.0, solve_time_s)

    def _options(self) -> dict:
        if self.solver == "OSQP":
            return {"eps_abs": self.tolerance, "eps_rel": self.tolerance, "max_iter": 200000, "polishing": True}
        return {}  # DAQP's own tolerances: a tighter primal tolerance makes it cycle on unreachable force bounds

    def _solve_time(self) -> float:
        stats = self.problem.solver_stats
        return float(stats.solve_time) if stats is not None and stats.solve_time is not None else float("nan")


def _binder(parameter):
    """A function doing ``parameter.value = value`` without cvxpy's validation (the caller checks)."""
    if hasattr(parameter, "save_value"):
        return parameter.save_value

    def assign(value):
        parameter.value = value
    return assign


def _write_rows(view: np.ndarray, values: QpValues, fields: tuple, name: str) -> None:
    """``view`` (rows first) filled with the ``fields`` of ``values`` stacked along their first axis."""
    if len(fields) == 1:
        part = np.asarray(getattr(values, fields[0]), dtype=float)
        if part.shape != view.shape:
            raise ValueError(f"QP parameter {name}: shape {part.shape}, expected {view.shape}")
        view[...] = part
        return
    row = 0
    for stacked in fields:
        part = np.asarray(getattr(values, stacked), dtype=float)
        if part.ndim != view.ndim or part.shape[1:] != view.shape[1:] or row + part.shape[0] > view.shape[0]:
            raise ValueError(f"QP parameter {name}: shape {part.shape} does not fit {view.shape}")
        if part.shape[0]:
            view[row:row + part.shape[0]] = part
            row += part.shape[0]
    if row != view.shape[0]:
        raise ValueError(f"QP parameter {name}: {row} rows, expected {view.shape[0]}")


