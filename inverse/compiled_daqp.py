"""DAQP re-solves of a DPP cvxpy problem through its compiled parameter map.

DAQP is a dual active-set method for dense QPs: for the jaw's 25 exciters it finds the exact
solution of the active set in a few tens of iterations, where an ADMM (OSQP) or interior-point
(Clarabel) solver stops at its tolerance. The QP is the one OSQP is fed
(:class:`~jawport.inverse.compiled_qp.ParameterMap`: P, q, the equality rows A x = b and the
inequality rows F x <= G), written per solve into preallocated dense arrays: only the entries
some parameter changes are recomputed, with one sparse product. Each solve starts from an empty
active set (DAQP's set-up of a problem this small costs less than a warm start's bookkeeping).
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sparse

from jawport.inverse.compiled_qp import CompiledProgram, CompiledSolution

# DAQP's sense flag of an equality row
EQUALITY = 5
# DAQP's exit flags, as cvxpy names the statuses
STATUS = {1: "optimal", 2: "optimal", -1: "infeasible", -3: "unbounded", -4: "user_limit"}


class CompiledDaqp(CompiledProgram):
    """DAQP fed by a :class:`~jawport.inverse.compiled_qp.ParameterMap` of ``problem``;
    ``settings`` are DAQP's (``primal_tol``, ``iter_limit``, ...)."""

    def __init__(self, problem, variables, settings: dict):
        super().__init__(problem, variables, {})
        layout, varying = self.map.layout, self.map.varies()
        self._settings = dict(settings)
        self._changed = np.flatnonzero(varying)
        self._changed_base = self.map.base[self._changed]
        self._changed_matrix = sparse.csr_array(self.map.matrix[self._changed])
        self.data = self.map.base + self.map.matrix @ self.vector
        self._equalities = layout.shapes["b"][0]
        rows = self._equalities + layout.shapes["G"][0]
        self._constraints = np.empty((rows, layout.shapes["P"][0]))
        self._upper = np.empty(rows)
        self._lower = np.full(rows, -np.inf)
        self._sense = np.zeros(rows, dtype=np.int32)
        self._sense[:self._equalities] = EQUALITY
        self.last_x = np.zeros(layout.shapes["P"][0])

    def dense_problem(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The dense QP of the current data, as DAQP takes it: (H, full, from P's upper triangle; f;
        the constraint rows C; their upper and lower sides; their senses), minimising
        x'Hx / 2 + f'x subject to lower <= C x <= upper, the rows of sense ``EQUALITY`` held equal.
        The constraint arrays are written in place."""
        layout, data, e = self.map.layout, self.data, self._equalities
        upper_p = data[layout.slices["P"]].reshape(layout.shapes["P"], order="F")
        hessian = upper_p + upper_p.T
        hessian[np.diag_indices_from(hessian)] *= 0.5
        self._constraints[:e] = data[layout.slices["A"]].reshape(layout.shapes["A"], order="F")
        self._constraints[e:] = data[layout.slices["F"]].reshape(layout.shapes["F"], order="F")
        self._upper[:e] = self._lower[:e] = data[layout.slices["b"]]
        self._upper[e:] = data[layout.slices["G"]]
        return hessian, data[layout.slices["q"]], self._constraints, self._upper, self._lower, self._sense

    def solve_vector(self) -> CompiledSolution:
        """Solve with the parameter vector as written (:meth:`parameter_view`)."""
        import daqp

        self.data[self._changed] = self._changed_base + self._changed_matrix @ self.vector
        problem = self.dense_problem()
        start = time.perf_counter()
        x, _, flag, _ = daqp.solve(*problem, **self._settings)
        elapsed = time.perf_counter() - start
        self.last_x = np.asarray(x)  # every variable of the compiled problem (a check of the solution reads it)
        status = STATUS.get(int(flag), "solver_error")
        return self.solution(np.asarray(x) if status == "optimal" else None, status, elapsed)
