"""The thesis's two-DOF TMJ (ch. 6): one joint between the condyles.

Coordinates: ``tmj_opening`` (rad), a rotation about the intercondylar axis (ArtiSynth +x,
to the left) that opens the mouth when positive; ``tmj_protrusion`` (mm), the forward
travel of the joint centre, which at the same time moves down along the articular path
(ArtiSynth's articular cubic: from (0, 0) to 12 mm forward and 5 mm down, slope parameters
-40 and -10 degrees at the start and the end). The default pose (0, 0) is ICP.

Limits are soft, as OpenSim's ``CoordinateLimitForce`` makes them, so that every engine
realises the same law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CubicPath:
    """Downward drop (mm, negative down) as a cubic of forward travel s (mm): a s^3 + b s^2 + c s.

    As in ArtiSynth's ``JawModel.getCubicParams``, the end slopes dz/ds are the slope angles
    converted to radians (-40 deg gives dz/ds = -0.698), not their tangents.
    """

    length_mm: float = 12.0
    drop_mm: float = 5.0
    start_slope_deg: float = -40.0
    end_slope_deg: float = -10.0

    @property
    def coefficients(self) -> tuple[float, float, float]:
        length, c = self.length_mm, math.radians(self.start_slope_deg)
        end_slope = math.radians(self.end_slope_deg)
        matrix = np.array([[length**3, length**2], [3 * length**2, 2 * length]])
        rhs = np.array([-self.drop_mm - c * length, end_slope - c])
        a, b = np.linalg.solve(matrix, rhs)
        return float(a), float(b), float(c)

    def height_mm(self, s_mm):
        a, b, c = self.coefficients
        s = np.asarray(s_mm, dtype=float)
        return ((a * s + b) * s + c) * s

    def slope(self, s_mm):
        a, b, c = self.coefficients
        s = np.asarray(s_mm, dtype=float)
        return (3 * a * s + 2 * b) * s + c

    def curvature(self, s_mm):
        a, b, _ = self.coefficients
        return 6 * a * np.asarray(s_mm, dtype=float) + 2 * b


@dataclass(frozen=True)
class CoordinateForceLaw:
    """Generalized force on one coordinate: quadratic soft limits plus linear damping.

    Q(q, qdot) = k * max(lower - q, 0)^2 - k * max(q - upper, 0)^2 - damping * qdot

    Units follow the coordinate (rad or mm): ``stiffness`` in N*m/rad^2 or N/mm^2, ``damping``
    in N*m*s/rad or N*s/mm. Every engine realises exactly this law (OpenSim as an
    ``ExpressionBasedCoordinateForce``), so the ports agree.
    """

    lower: float
    upper: float
    stiffness: float
    damping: float

    def generalized_force(self, q, qdot):
        q = np.asarray(q, dtype=float)
        below = np.maximum(self.lower - q, 0.0)
        above = np.maximum(q - self.upper, 0.0)
        return self.stiffness * (below**2 - above**2) - self.damping * np.asarray(qdot, dtype=float)


@dataclass(frozen=True)
class TwoDofTmj:
    """Joint centre at the mid-point of the condyle points; axis along ArtiSynth x."""

    centre_mm: tuple[float, float, float]
    path: CubicPath = CubicPath()
    opening_range_rad: tuple[float, float] = (math.radians(-5.0), math.radians(40.0))
    protrusion_range_mm: tuple[float, float] = (0.0, 12.0)
    opening_law: CoordinateForceLaw = CoordinateForceLaw(math.radians(-5.0), math.radians(40.0), 2000.0, 2.5)
    protrusion_law: CoordinateForceLaw = CoordinateForceLaw(0.0, 12.0, 50.0, 0.403)

    def jaw_transform(self, opening_rad: float, protrusion_mm: float) -> np.ndarray:
        """4x4 pose of the jaw (ArtiSynth world, mm) relative to ICP for the two coordinates."""
        c, s = math.cos(opening_rad), math.sin(opening_rad)
        rotation = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
        centre = np.asarray(self.centre_mm, dtype=float)
        shift = np.array([0.0, -protrusion_mm, float(self.path.height_mm(protrusion_mm))])
        transform = np.eye(4)
        transform[:3, :3] = rotation
        transform[:3, 3] = centre + shift - rotation @ centre
        return transform

    def move_points(self, points_mm, opening_rad: float, protrusion_mm: float) -> np.ndarray:
        """Where jaw-fixed points (ICP world mm, shape (..., 3)) are at the given coordinates."""
        transform = self.jaw_transform(opening_rad, protrusion_mm)
        points = np.asarray(points_mm, dtype=float)
        return points @ transform[:3, :3].T + transform[:3, 3]


def two_dof_tmj_for(model) -> TwoDofTmj:
    """The two-DOF TMJ of a jaw model, centred between its ``ltmj`` and ``rtmj`` markers."""
    left = np.asarray(model.marker("ltmj").position_mm)
    right = np.asarray(model.marker("rtmj").position_mm)
    return TwoDofTmj(centre_mm=tuple(float(v) for v in (left + right) / 2))
