"""The thesis's two-DOF TMJ (ch. 6): one joint between the condyles.

Coordinates: ``tmj_opening`` (rad), a rotation about the intercondylar axis (ArtiSynth +x,
to the left) that opens the mouth when positive; ``tmj_protrusion`` (mm), the forward
travel of the joint centre, which at the same time moves down along the articular path
(ArtiSynth's articular cubic: from (0, 0) to 12 mm forward and 5 mm down, slope parameters
-40 and -10 degrees at the start and the end, continued beyond 12 mm along its end tangent as
ArtiSynth's last planar segment extends to infinity). The default pose (0, 0) is ICP.

With ArtiSynth's JawDemo configuration (``jawdemo``: a flat two-sided plane through each
condyle at the 40 degree condylar angle) the path is straight, :meth:`CubicPath.straight`, and
the jaw rests on the bite planes under a closing load: :class:`BiteContact` is the stiff
one-sided contact law at the bite points that every engine shares.

Limits are soft, as OpenSim's ``CoordinateLimitForce`` makes them, so that every engine
realises the same law. The jaw's damping is ArtiSynth's frame damping (:class:`JawDamping`):
a force on the velocity of a jaw point and a torque on the angular velocity, which in the two
coordinates is a coupled, configuration-dependent damping matrix; the coordinate laws of the
port carry no damping of their own.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np

JOINT_NAME = "tmj"
OPENING = "tmj_opening"
PROTRUSION = "tmj_protrusion"


@dataclass(frozen=True)
class CubicPath:
    """Downward drop (mm, negative down) as a cubic of forward travel s (mm): a s^3 + b s^2 + c s.

    As in ArtiSynth's ``JawModel.getCubicParams``, the end slopes dz/ds are the slope angles
    converted to radians (-40 deg gives dz/ds = -0.698), not their tangents. Beyond
    ``length_mm`` the path continues along the tangent at the end (C1: height and slope
    continuous, curvature 0 there), as ArtiSynth's last articular plane extends past the cubic.
    """

    length_mm: float = 12.0
    drop_mm: float = 5.0
    start_slope_deg: float = -40.0
    end_slope_deg: float = -10.0

    @classmethod
    def straight(cls, angle_deg: float, length_mm: float = 12.0) -> "CubicPath":
        """A straight path descending at ``angle_deg`` (JawDemo's flat TMJ planes at the condylar
        angle): dz/ds = -tan(angle), so both slope parameters are degrees(-tan(angle)) (the slope
        parameters are read as radians, as ArtiSynth reads them) and the cubic terms vanish."""
        slope = math.tan(math.radians(angle_deg))
        return cls(length_mm, slope * length_mm, -math.degrees(slope), -math.degrees(slope))

    @functools.cached_property
    def coefficients(self) -> tuple[float, float, float]:
        length, c = self.length_mm, math.radians(self.start_slope_deg)
        end_slope = math.radians(self.end_slope_deg)
        matrix = np.array([[length**3, length**2], [3 * length**2, 2 * length]])
        rhs = np.array([-self.drop_mm - c * length, end_slope - c])
        a, b = np.linalg.solve(matrix, rhs)
        return float(a), float(b), float(c)

    def _cubic(self, s):
        a, b, c = self.coefficients
        return ((a * s + b) * s + c) * s, (3 * a * s + 2 * b) * s + c, 6 * a * s + 2 * b

    def height_mm(self, s_mm):
        s = np.asarray(s_mm, dtype=float)
        end_height, end_slope, _ = self._cubic(self.length_mm)
        return np.where(s > self.length_mm, end_height + end_slope * (s - self.length_mm), self._cubic(s)[0])

    def slope(self, s_mm):
        s = np.asarray(s_mm, dtype=float)
        return np.where(s > self.length_mm, self._cubic(self.length_mm)[1], self._cubic(s)[1])

    def curvature(self, s_mm):
        s = np.asarray(s_mm, dtype=float)
        return np.where(s > self.length_mm, 0.0, self._cubic(s)[2])


@dataclass(frozen=True)
class CoordinateForceLaw:
    """Generalized force on one coordinate: quadratic soft limits plus linear damping.

    Q(q, qdot) = k * max(lower - q, 0)^2 - k * max(q - upper, 0)^2 - damping * qdot

    Units follow the coordinate (rad or mm): ``stiffness`` in N*m/rad^2 or N/mm^2, ``damping``
    in N*m*s/rad or N*s/mm. Every engine realises exactly this law (OpenSim as an
    ``ExpressionBasedCoordinateForce``), so the ports agree. The port's laws have damping 0:
    the jaw is damped as a body (:class:`JawDamping`), as in ArtiSynth.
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
class JawDamping:
    """ArtiSynth's frame damping of the jaw: F = -d_t v(point) at ``point_mm``, T = -d_r omega.

    ``point_mm`` is a jaw-fixed point given at its ICP position (ArtiSynth world, mm): the jaw
    frame origin, which is the world origin at ICP (ArtiSynth damps the velocity of the body
    frame origin, not of the centre of mass). ``translational_n_s_per_m`` and
    ``rotational_n_m_s_per_rad`` are the JawModel's ``damping_translational`` and
    ``damping_rotational``.
    """

    point_mm: tuple[float, float, float]
    translational_n_s_per_m: float
    rotational_n_m_s_per_rad: float


# Stiffness of the bite contact law (N/mm^2): a closing load of a few newtons (the stiffness
# recording's 4 N) leaves a penetration of a few hundredths of a millimetre.
BITE_CONTACT_STIFFNESS_N_PER_MM2 = 2000.0


@dataclass(frozen=True)
class BiteContact:
    """One-sided contact of jaw points with ground-fixed planes through their ICP positions.

    ArtiSynth's bite planes (10 degrees, unilateral, JawModel ``LBITE``/``RBITE``) as a stiff
    penalty law every engine can realise: with d = normal . (p - p_icp) (mm, >= 0 allowed), the
    point is pushed along ``normal`` by F = k max(-d, 0)^2 (N, k in N/mm^2), frictionless.
    ``points_mm`` are the jaw points at ICP (ArtiSynth world, mm), ``names`` their markers.
    """

    names: tuple[str, ...]
    points_mm: tuple[tuple[float, float, float], ...]
    normal: tuple[float, float, float]
    stiffness_n_per_mm2: float = BITE_CONTACT_STIFFNESS_N_PER_MM2

    def forces_n(self, points_mm) -> np.ndarray:
        """Contact forces (..., n, 3; N) at the points' current positions (..., n, 3; mm)."""
        normal = np.asarray(self.normal, dtype=float)
        depth = np.maximum(-(np.asarray(points_mm, dtype=float) - np.asarray(self.points_mm)) @ normal, 0.0)
        return (self.stiffness_n_per_mm2 * depth**2)[..., None] * normal


# Protrusion upper soft limit (mm): ArtiSynth has no anterior stop (its last articular plane
# extends to infinity). The DART replica's condyles travel at most 16.2 mm forward (passive-
# stiffness load; 14.6 mm maximal opening), so the limit sits beyond every replica run.
PROTRUSION_UPPER_MM = 20.0


@dataclass(frozen=True)
class TwoDofTmj:
    """Joint centre at the mid-point of the condyle points; axis along ArtiSynth x.

    ``opening_range_rad`` and ``protrusion_range_mm`` are the range of motion the port is
    characterised over (the muscle fit's grid, the coordinates' ranges; protrusion: the
    cubic's length). Where motion is stopped is the laws' business: the protrusion law's
    upper soft limit (:data:`PROTRUSION_UPPER_MM`) lies beyond that range, on the path's
    tangent extension.
    """

    centre_mm: tuple[float, float, float]
    jaw_damping: JawDamping
    path: CubicPath = CubicPath()
    opening_range_rad: tuple[float, float] = (math.radians(-5.0), math.radians(40.0))
    protrusion_range_mm: tuple[float, float] = (0.0, 12.0)
    opening_law: CoordinateForceLaw = CoordinateForceLaw(math.radians(-5.0), math.radians(40.0), 2000.0, 0.0)
    protrusion_law: CoordinateForceLaw = CoordinateForceLaw(0.0, PROTRUSION_UPPER_MM, 50.0, 0.0)
    bite_contact: BiteContact | None = None

    kind: ClassVar[Literal["two-dof"]] = "two-dof"
    coordinates = (OPENING, PROTRUSION)

    @property
    def two_dof(self) -> "TwoDofTmj":
        """The two-DOF joint itself (a saloon-door TMJ holds one behind its pins)."""
        return self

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

    def point_jacobian_mm(self, point_mm, opening_rad: float, protrusion_mm: float) -> np.ndarray:
        """d(position)/d(opening rad, protrusion mm) of a jaw-fixed point: 3x2, mm/rad and mm/mm."""
        c, s = math.cos(opening_rad), math.sin(opening_rad)
        d_rotation = np.array([[0.0, 0.0, 0.0], [0.0, -s, -c], [0.0, c, -s]])
        arm = np.asarray(point_mm, dtype=float) - np.asarray(self.centre_mm, dtype=float)
        along_path = np.array([0.0, -1.0, float(self.path.slope(protrusion_mm))])
        return np.column_stack([d_rotation @ arm, along_path])

    def coordinates_reaching(self, point_mm, target_mm, start=(0.0, 0.0), iterations: int = 30) -> np.ndarray:
        """(opening rad, protrusion mm) that bring the jaw point ``point_mm`` (ICP) to ``target_mm``
        in the sagittal plane (the joint moves points there only): Gauss-Newton from ``start``."""
        coordinates = np.asarray(start, dtype=float).copy()
        target = np.asarray(target_mm, dtype=float)
        for _ in range(iterations):
            miss = self.move_points(point_mm, *coordinates) - target
            jacobian = self.point_jacobian_mm(point_mm, *coordinates)
            step = np.linalg.lstsq(jacobian, -miss, rcond=None)[0]
            coordinates += step
            if np.abs(step).max() < 1e-13:
                break
        return coordinates

    def contact_generalized_force_si(self, opening_rad: float, protrusion_mm: float) -> np.ndarray:
        """The bite contact's generalized force (N*m on the opening, N on the protrusion)."""
        contact = self.bite_contact
        if contact is None:
            return np.zeros(2)
        points = np.asarray(contact.points_mm, dtype=float)
        forces = contact.forces_n(self.move_points(points, opening_rad, protrusion_mm))
        total = np.zeros(2)
        for point, force in zip(points, forces):
            if force.any():
                total += self.point_jacobian_mm(point, opening_rad, protrusion_mm).T @ force
        return total * np.array([1e-3, 1.0])

    def damping_matrix_si(self, opening_rad: float, protrusion_mm: float) -> np.ndarray:
        """The jaw damping in the coordinates (opening rad, protrusion m): 2x2, SI.

        Q = -D qdot gives (N*m, N) for qdot = (rad/s, m/s); D = d_t J^T J + d_r e0 e0^T with J
        the point's Jacobian in m/rad and m/m (the angular velocity is the opening rate about x).
        """
        damping = self.jaw_damping
        jacobian = self.point_jacobian_mm(damping.point_mm, opening_rad, protrusion_mm)
        jacobian[:, 0] *= 1e-3
        matrix = damping.translational_n_s_per_m * jacobian.T @ jacobian
        matrix[0, 0] += damping.rotational_n_m_s_per_rad
        return matrix
