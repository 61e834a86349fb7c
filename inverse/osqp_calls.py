"""OSQP's per-solve calls on a set-up solver, made straight to its compiled solver when it has one.

osqp >= 1.0 wraps a compiled solver object (``OSQP._solver``) whose ``update_data_vec``,
``update_data_mat`` and ``solve`` its Python ``OSQP.update`` and ``OSQP.solve`` call after
bookkeeping of their own (a look-up of OSQP_INFTY per update, a namespace of every info field
and a cache for derivatives per solve) that costs as much as the solve of a small QP.
:class:`OsqpCalls` makes the same calls with the bounds clipped to +-OSQP_INFTY as
``OSQP.update`` clips them, so the solver sees the same numbers; with an osqp without that
object it uses the public methods.
"""

from __future__ import annotations

import numpy as np

COMPILED_METHODS = ("update_data_vec", "update_data_mat", "solve", "info", "solution")


class OsqpCalls:
    """``update`` and ``solve`` of one set-up ``osqp.OSQP``."""

    def __init__(self, solver):
        self._solver = solver
        compiled = getattr(solver, "_solver", None)
        self._compiled = compiled if all(hasattr(compiled, name) for name in COMPILED_METHODS) else None
        self._infinity = float(solver.constant("OSQP_INFTY")) if self._compiled is not None else None

    def update(self, q=None, l=None, u=None, Px=None, Ax=None) -> None:  # noqa: E741 - OSQP's names
        """New values of the given vectors and of the given matrices' nonzeros (pattern kept)."""
        compiled = self._compiled
        if compiled is None:
            given = {"q": q, "l": l, "u": u, "Px": Px, "Ax": Ax}
            self._solver.update(**{name: value for name, value in given.items() if value is not None})
            return
        if q is not None or l is not None or u is not None:
            compiled.update_data_vec(q=q, l=None if l is None else np.maximum(l, -self._infinity),
                                     u=None if u is None else np.minimum(u, self._infinity))
        if Px is not None or Ax is not None:
            compiled.update_data_mat(P_x=Px, P_i=None, A_x=Ax, A_i=None)

    def solve(self) -> tuple[int, np.ndarray | None]:
        """Solve (warm started when the settings say so): OSQP's status value and its x."""
        compiled = self._compiled
        if compiled is None:
            result = self._solver.solve(raise_error=False)
            return int(result.info.status_val), result.x
        compiled.solve()
        return int(compiled.info.status_val), compiled.solution.x
