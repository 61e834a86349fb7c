"""Re-solves of a DPP cvxpy problem through its compiled parameter map; OSQP's, warm started.

The solver data of a DPP problem are affine in its parameters: data(p) = data(0) + M p, with p
every parameter's entries stacked. cvxpy's ``Problem.solve`` re-applies that map at each call
through sparse-matrix bookkeeping that costs about 1 ms for the 24-muscle jaw, several times the
OSQP solve itself. :class:`CompiledOsqp` reads data(0) and the columns of M once from cvxpy's
own ``get_problem_data`` (the problem is compiled once; cvxpy caches the compilation and every
later call only applies parameters), checks the map on a random p, and then, per solve,
computes the data with one sparse product, updates the nonzero values of one persistent OSQP
solver (fixed sparsity pattern: the union over the map; parts that no parameter changes are
set once) and re-solves from the previous solution. The data are exactly those cvxpy's OSQP
interface would pass (P upper triangle, the equality and inequality rows stacked,
l = (b, -inf), u = (b, G)).

:class:`CompiledProgram` holds what every solver fed this way shares (the map, p, where each
variable sits in x); :mod:`jawport.inverse.compiled_daqp` feeds DAQP the same data, dense.

Per step the parameter vector p can be written in place (:meth:`CompiledProgram.parameter_view`:
each parameter's entries as a writable view of one preallocated p) and only the rows of M that
feed an OSQP argument some parameter changes are multiplied (dense below
``DENSE_MAP_ENTRIES``, where numpy's product costs less than a sparse one's bookkeeping).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from jawport.ground.errors import SolverError
from jawport.inverse.osqp_calls import OsqpCalls

AFFINE_TOLERANCE = 1e-9
DENSE_MAP_ENTRIES = 250_000
# the parts of cvxpy's OSQP data, in the order they are stacked into one vector
MATRIX_PARTS = ("P", "A", "F")
VECTOR_PARTS = ("q", "b", "G")


@dataclass(frozen=True)
class CompiledSolution:
    """Primal values of the requested variables, the cvxpy-style status and OSQP's run time."""

    values: dict
    status: str
    solve_time_s: float


def parameter_vector(problem) -> np.ndarray:
    """Every parameter's current value, raveled (column-major) and stacked in problem order."""
    return np.concatenate([np.ravel(np.asarray(p.value, dtype=float), order="F") for p in problem.parameters()])


def set_parameter_vector(problem, vector: np.ndarray) -> None:
    start = 0
    for parameter in problem.parameters():
        part = vector[start:start + parameter.size]
        parameter.value = np.reshape(part, parameter.shape, order="F") if parameter.shape else float(part[0])
        start += parameter.size


class _DataLayout:
    """Where P (upper triangle), q, A, b, F and G sit in one flat data vector (dense blocks)."""

    def __init__(self, data: dict):
        n = int(data["n_var"])
        self.shapes = {"P": (n, n), "A": (int(data["n_eq"]), n), "F": (int(data["n_ineq"]), n),
                       "q": (n,), "b": (int(data["n_eq"]),), "G": (int(data["n_ineq"]),)}
        sizes = [int(np.prod(self.shapes[k])) for k in MATRIX_PARTS + VECTOR_PARTS]
        starts = np.concatenate([[0], np.cumsum(sizes)])
        self.slices = {k: slice(int(starts[i]), int(starts[i + 1])) for i, k in enumerate(MATRIX_PARTS + VECTOR_PARTS)}

    def flatten(self, data: dict) -> np.ndarray:
        import scipy.sparse as sparse

        parts = {"P": sparse.triu(data["P"]).toarray(), "A": data["A"].toarray(), "F": data["F"].toarray()}
        parts.update({k: np.asarray(data[k], dtype=float) for k in VECTOR_PARTS})
        return np.concatenate([np.ravel(parts[k], order="F") for k in MATRIX_PARTS + VECTOR_PARTS])

    def indices(self, part: str, rows: np.ndarray, columns: np.ndarray) -> np.ndarray:
        """Flat indices of the (row, column) entries of a matrix part."""
        return self.slices[part].start + columns * self.shapes[part][0] + rows


class ParameterMap:
    """data(p) = base + matrix @ p for the OSQP data of ``problem``, read from cvxpy."""

    def __init__(self, problem, solver_options: dict):
        import scipy.sparse as sparse

        self._problem, self._options = problem, dict(solver_options)
        saved = parameter_vector(problem)
        size = saved.size
        first = self._data(np.zeros(size))
        self.layout = _DataLayout(first)
        self.base = self.layout.flatten(first)
        columns = [self.layout.flatten(self._data(np.eye(1, size, k)[0])) - self.base for k in range(size)]
        self.matrix = sparse.csr_array(np.array(columns).T if columns else np.zeros((self.base.size, 0)))
        self._check_affine(np.random.default_rng(0).uniform(0.1, 1.0, size))
        self.columns_of = _variable_columns(first)
        set_parameter_vector(problem, saved)

    def _data(self, vector: np.ndarray) -> dict:
        set_parameter_vector(self._problem, vector)
        data, _, _ = self._problem.get_problem_data("OSQP", enforce_dpp=True, solver_opts=dict(self._options))
        return data

    def _check_affine(self, vector: np.ndarray) -> None:
        direct = self.layout.flatten(self._data(vector))
        mapped = self.base + self.matrix @ vector
        if np.max(np.abs(direct - mapped)) > AFFINE_TOLERANCE * max(1.0, np.max(np.abs(direct))):
            raise SolverError("the QP's solver data are not affine in its parameters (is it DPP?)")

    def varies(self) -> np.ndarray:
        """Entries that some parameter changes."""
        return np.asarray(abs(self.matrix).sum(axis=1)).ravel() > 0

    def pattern(self) -> np.ndarray:
        """Entries that are nonzero for some parameter value."""
        return (self.base != 0.0) | self.varies()


def _variable_columns(data: dict) -> dict:
    """Variable id -> first column in the solver's x, from the compiled program cvxpy returns."""
    from cvxpy.settings import PARAM_PROB

    columns = getattr(data.get(PARAM_PROB), "var_id_to_col", None)
    if not isinstance(columns, dict):
        raise SolverError("this cvxpy does not expose the compiled program's variable columns; "
                          "use the CLARABEL solver")
    return columns


class CompiledProgram:
    """The :class:`ParameterMap` of ``problem``, one parameter vector that each parameter's entries
    are views of, and where each requested variable sits in the solver's x; a solver's subclass
    gives :meth:`solve_vector`."""

    def __init__(self, problem, variables, map_options: dict):
        self.problem = problem
        self.map = ParameterMap(problem, map_options)
        self._offsets = {v.id: (self.map.columns_of[v.id], v.size) for v in variables}
        self.vector = parameter_vector(problem)
        self._slots = _parameter_slots(problem)

    def parameter_view(self, parameter) -> np.ndarray:
        """A writable view of ``parameter``'s entries in the parameter vector, in its shape."""
        where, shape = self._slots[parameter.id]
        view = np.reshape(self.vector[where], shape, order="F")
        if not np.shares_memory(view, self.vector):
            raise SolverError(f"QP parameter {parameter.name()}: no in-place view of its entries")
        return view

    def solve(self) -> CompiledSolution:
        """Re-solve with the problem's current parameter values."""
        self.vector[:] = parameter_vector(self.problem)
        return self.solve_vector()

    def solve_vector(self) -> CompiledSolution:
        raise NotImplementedError

    def solution(self, x: np.ndarray | None, status: str, solve_time_s: float) -> CompiledSolution:
        """The requested variables' values out of the solver's x (none when x is missing or not finite)."""
        values = {} if x is None or not np.isfinite(x).all() else {
            key: np.array(x[offset:offset + size]) for key, (offset, size) in self._offsets.items()}
        return CompiledSolution(values, status, solve_time_s)


class CompiledOsqp(CompiledProgram):
    """One persistent OSQP solver fed by a :class:`ParameterMap` of ``problem``, warm started."""

    def __init__(self, problem, variables, solver_options: dict):
        import osqp
        import scipy.sparse as sparse

        super().__init__(problem, variables, solver_options)
        layout, pattern = self.map.layout, self.map.pattern()
        p_rows, p_columns = self._nonzeros(pattern, "P")
        a_rows, a_columns, self._a_index = self._constraint_nonzeros(pattern)
        self._p_index = layout.indices("P", p_rows, p_columns)
        data = self.map.base + self.map.matrix @ self.vector
        matrix_p = sparse.csc_matrix((data[self._p_index], (p_rows, p_columns)), shape=layout.shapes["P"])
        stacked = (layout.shapes["A"][0] + layout.shapes["F"][0], layout.shapes["P"][0])
        matrix_a = sparse.csc_matrix((data[self._a_index], (a_rows, a_columns)), shape=stacked)
        q, lower, upper = self._vectors(data)
        self._varying = self._varying_parts()
        self._rows = _VaryingRows(self, lower)
        from cvxpy.reductions.solvers.qp_solvers.osqp_qpif import OSQP

        self._status_map = OSQP.STATUS_MAP
        self.solver = osqp.OSQP()
        self.solver.setup(matrix_p, q, matrix_a, lower, upper, verbose=False, warm_starting=True,
                          **solver_options)
        self._calls = OsqpCalls(self.solver)

    def _nonzeros(self, pattern: np.ndarray, part: str) -> tuple[np.ndarray, np.ndarray]:
        """(rows, columns) of a part's pattern in compressed-column order."""
        block = pattern[self.map.layout.slices[part]].reshape(self.map.layout.shapes[part], order="F")
        columns, rows = np.nonzero(block.T)
        return rows, columns

    def _constraint_nonzeros(self, pattern: np.ndarray):
        """A stacked over F, in compressed-column order, and the flat data index of each entry."""
        layout = self.map.layout
        a_rows, a_columns = self._nonzeros(pattern, "A")
        f_rows, f_columns = self._nonzeros(pattern, "F")
        rows = np.concatenate([a_rows, f_rows + layout.shapes["A"][0]])
        columns = np.concatenate([a_columns, f_columns])
        index = np.concatenate([layout.indices("A", a_rows, a_columns), layout.indices("F", f_rows, f_columns)])
        order = np.lexsort((rows, columns))
        return rows[order], columns[order], index[order]

    def _varying_parts(self) -> frozenset[str]:
        """Which OSQP arguments depend on the parameters (the others are never updated)."""
        depends = self.map.varies()
        slices = self.map.layout.slices
        bounds = depends[slices["b"]].any() or depends[slices["G"]].any()
        found = {"Px": depends[self._p_index].any(), "Ax": depends[self._a_index].any(),
                 "q": depends[slices["q"]].any(), "l": bounds, "u": bounds}
        return frozenset(name for name, varies in found.items() if varies)

    def _vectors(self, data: np.ndarray):
        slices = self.map.layout.slices
        b, g = data[slices["b"]], data[slices["G"]]
        return data[slices["q"]], np.concatenate([b, np.full(g.size, -np.inf)]), np.concatenate([b, g])

    def solve_vector(self) -> CompiledSolution:
        """Re-solve with the parameter vector as written (:meth:`parameter_view`), warm started."""
        arguments = self._rows.arguments(self.vector)
        start = time.perf_counter()
        self._calls.update(**arguments)
        status_value, x = self._calls.solve()
        elapsed = time.perf_counter() - start
        return self.solution(x, str(self._status_map.get(status_value, "solver_error")), elapsed)


def _parameter_slots(problem) -> dict:
    """Parameter id -> (its slice of the parameter vector, its shape), in problem order."""
    slots, start = {}, 0
    for parameter in problem.parameters():
        slots[parameter.id] = (slice(start, start + parameter.size), parameter.shape)
        start += parameter.size
    return slots


class _VaryingRows:
    """The rows of the parameter map that feed the OSQP arguments some parameter changes.

    One product of those rows with p gives every changing argument at once: Px, Ax and q as
    slices of it, u = (b, G) as one slice, l = (b, -inf) copied into a preallocated vector."""

    def __init__(self, compiled: CompiledOsqp, lower: np.ndarray):
        import scipy.sparse as sparse

        slices, varying = compiled.map.layout.slices, compiled._varying
        parts = {"Px": compiled._p_index, "Ax": compiled._a_index,
                 "q": np.arange(slices["q"].start, slices["q"].stop),
                 "u": np.arange(slices["b"].start, slices["G"].stop)}  # b then G: adjacent in the layout
        names = [name for name in ("Px", "Ax", "q", "u") if name in varying]
        index = np.concatenate([parts[name] for name in names]) if names else np.zeros(0, dtype=int)
        starts = np.concatenate([[0], np.cumsum([parts[name].size for name in names])]).astype(int)
        self.where = {name: slice(int(starts[k]), int(starts[k + 1])) for k, name in enumerate(names)}
        self.base = compiled.map.base[index]
        rows = compiled.map.matrix[index]
        dense = rows.shape[0] * rows.shape[1] <= DENSE_MAP_ENTRIES
        self.matrix = rows.toarray() if dense else sparse.csr_array(rows)
        self.data = np.empty(index.size)
        self.found: dict[str, np.ndarray] = {name: self.data[where] for name, where in self.where.items()}  # views
        self.lower = None
        if "l" in varying:
            bound_rows = slices["b"].stop - slices["b"].start
            self.lower = np.array(lower, dtype=float)
            self.found["l"] = self.lower
            self._lower_b, self._upper_b = self.lower[:bound_rows], self.found["u"][:bound_rows]

    def arguments(self, vector: np.ndarray) -> dict:
        """The changing OSQP arguments for parameter vector ``vector`` (views of buffers
        overwritten by the next call)."""
        data = self.data
        if isinstance(self.matrix, np.ndarray):
            np.matmul(self.matrix, vector, out=data)
            data += self.base
        else:
            data[:] = self.base + self.matrix @ vector
        if self.lower is not None:
            self._lower_b[:] = self._upper_b
        return self.found
