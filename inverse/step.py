"""The constrained backward-Euler step, affine in the activations.

With A = M + h*D (damping taken implicitly), constraint rows G (one per plane, G = n^T J_p)
and the right-hand side r = M u0 + h*(f_passive + f_external - c), one step is

    [ A  -G^T ] [u+]   [ r + h*B a ]
    [ G    0  ] [l+] = [ b         ]

where B holds the generalized force of each muscle at full activation, l+ are the constraint
impulses (positive = pushing along the plane normal) and b = -beta*g/h stabilises the plane
errors g. The matrix is factorised once; the solution for zero activation gives (u0, l0) and
the solutions for the columns h*B e_i give Hu and Hl: u+ = u0 + Hu a, l+ = l0 + Hl a.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jawport.inverse.plant import RigidBodyPlant
from jawport.inverse.scenario import PlaneConstraintSpec


@dataclass(frozen=True)
class AffineStep:
    """u+ = velocities0 + velocity_matrix a; l+ = impulses0 + impulse_matrix a."""

    velocities0: np.ndarray
    velocity_matrix: np.ndarray
    impulses0: np.ndarray
    impulse_matrix: np.ndarray
    extra_velocities: np.ndarray
    extra_impulses: np.ndarray


class PlaneConstraints:
    """The point-on-plane constraints of a scenario bound to a plant."""

    def __init__(self, specs: tuple[PlaneConstraintSpec, ...], plant: RigidBodyPlant):
        self.plant = plant
        self.specs = specs
        self.offsets = np.array([plant.offset(c.point_m) for c in specs]).reshape(-1, 3)
        self.anchors = np.array([c.point_m for c in specs], dtype=float).reshape(-1, 3)
        normals = np.array([c.normal for c in specs], dtype=float).reshape(-1, 3)
        self.normals = normals / np.linalg.norm(normals, axis=1, keepdims=True) if len(specs) else normals
        self.unilateral = np.array([c.unilateral for c in specs], dtype=bool)

    def rows(self) -> np.ndarray:
        jacobians = self.plant.point_jacobians(self.offsets)
        return np.einsum("ki,kij->kj", self.normals, jacobians).reshape(-1, 6)

    def errors(self) -> np.ndarray:
        points = self.plant.point_positions(self.offsets)
        return np.einsum("ki,ki->k", self.normals, points - self.anchors)


def kkt_matrix(system: np.ndarray, rows: np.ndarray) -> np.ndarray:
    n, m = system.shape[0], rows.shape[0]
    kkt = np.zeros((n + m, n + m))
    kkt[:n, :n] = system
    kkt[:n, n:] = -rows.T
    kkt[n:, :n] = rows
    return kkt


def affine_step(system: np.ndarray, rhs: np.ndarray, active_columns: np.ndarray,
                rows: np.ndarray, row_rhs: np.ndarray, step_s: float,
                extra_impulse: np.ndarray | None = None) -> AffineStep:
    """One LU factorisation (LAPACK gesv) solves for zero activation, each unit activation
    and an optional extra generalized impulse (friction the QP does not see); without
    constraint rows the KKT matrix is the system matrix itself."""
    from scipy.linalg.lapack import dgesv

    n, muscles = system.shape[0], active_columns.shape[1]
    right = np.zeros((n + rows.shape[0], 2 + muscles), order="F")  # LAPACK's layout: gesv overwrites it
    right[:n, 0] = rhs
    if rows.shape[0]:
        right[n:, 0] = row_rhs
    np.multiply(active_columns, step_s, out=right[:n, 1:1 + muscles])
    if extra_impulse is not None:
        right[:n, -1] = extra_impulse
    # LAPACK's gesv as numpy.linalg.solve calls it, without that function's wrapping (several
    # times gesv's own time on these small systems); the two builds agree to rounding
    _, _, solution, info = dgesv(kkt_matrix(system, rows) if rows.shape[0] else system, right, overwrite_b=True)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular step matrix (LAPACK gesv info {info})")
    return AffineStep(solution[:n, 0], solution[:n, 1:1 + muscles], solution[n:, 0],
                      solution[n:, 1:1 + muscles], solution[:n, -1], solution[n:, -1])


def solve_step(system: np.ndarray, rhs: np.ndarray, rows: np.ndarray, row_rhs: np.ndarray):
    """(u+, l+) of one step for a fixed right-hand side."""
    n = system.shape[0]
    solution = np.linalg.solve(kkt_matrix(system, rows), np.concatenate([rhs, row_rhs]))
    return solution[:n], solution[n:]


def unilateral_step(system, rhs, rows, row_rhs, unilateral: np.ndarray):
    """Solve a step where unilateral planes may only push: drop pulling ones and re-solve."""
    active = np.ones(rows.shape[0], dtype=bool)
    for _ in range(rows.shape[0] + 1):
        velocities, impulses = solve_step(system, rhs, rows[active], row_rhs[active])
        full = np.zeros(rows.shape[0])
        full[active] = impulses
        separating = active & unilateral & (full < 0.0)
        if not separating.any():
            return velocities, full
        active &= ~separating
    return velocities, full
