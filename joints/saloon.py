"""The saloon-door TMJ (thesis ch. 6, Fig. 30-34) combined with the two-DOF joint.

A double-acting hinge: a pin at each condyle point (``ltmj``, ``rtmj``) with a near-vertical
axis, chained ground -> pin left -> phantom body 1 -> pin right -> phantom body 2 -> two-DOF
joint (:class:`~jawport.joints.two_dof.TwoDofTmj`) -> jaw. A lateral phantom coordinate
``tmj_lateral`` (rad, positive moves the lower incisor to the subject's left) drives both pins
through coupling functions: the left pin angle is ``ramp(phi)``, the right one
``-ramp(-phi)``, where ``ramp`` is exactly zero below ``-delta/2``, exactly ``phi`` above
``delta/2`` and a C2 quartic in between (:class:`BlendRamp`). Outside the blend band one pin
is closed and the jaw turns about the other condyle; inside it both pins are open by at most
the blend leak ``ramp(0) = 3 delta / 32``.

The fixed frame between the pins compensates the leak: at ``phi = 0`` the jaw is exactly at
ICP, so with no lateral force the model moves as the two-DOF joint does.

Damping. The jaw is damped as a body, by the two-DOF joint's
:class:`~jawport.joints.two_dof.JawDamping` (ArtiSynth's frame damping, F = -d_t v at the jaw
origin, T = -d_r omega), whatever its joints; the lateral coordinate's law carries soft limits
only. ArtiSynth's coefficients make the contralateral condyle the instantaneous centre of a
forward pull on one condyle: d_r / d_t = 1.089 / 403 m^2 = (52 mm)^2, nearly the square of the
condyles' half distance (51.8 mm).

Stability. Turning about either pin moves the condyle mid-point forward by about
``d |phi| / 2`` (d the condyle distance), so a forward pull on both condyles that is balanced
by anything but the jaw damping (the articular path's reaction to upward muscle pull,
passive muscles, the protrusion limit) has an unstable equilibrium at ``phi = 0`` with a
negative stiffness of order ``F d / delta``. With pins that translate strictly forward
(``"saloon"``) a symmetric protrusion therefore breaks symmetry; with ``"saloon-path"`` the
turning condyle descends the same path as in protrusion, the path reaction resists the turn
as it resists protrusion, and the symmetric movement stays symmetric.

Variant ``"saloon-path"``: each pin also tilts about the horizontal axis ``axis x (other
condyle - pivot)`` so that the other condyle drops along the articular path
(:class:`~jawport.joints.two_dof.CubicPath`) as it travels forward, instead of moving on a
horizontal circle about the pivot.

Positions are ArtiSynth world mm (x left, y posterior, z up); angles in rad.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Literal, cast

import numpy as np

from jawport.ground.errors import ConversionError
from jawport.joints.two_dof import OPENING, PROTRUSION, CoordinateForceLaw, CubicPath, TwoDofTmj

SaloonVariant = Literal["saloon", "saloon-path"]
VARIANTS: tuple[str, ...] = ("saloon", "saloon-path")
LATERAL = "tmj_lateral"
# The bodies between ground and the two-DOF joint, as every engine names them.
PHANTOM_1 = "tmj_phantom_1"
PHANTOM_2 = "tmj_phantom_2"
LATERAL_PHANTOM = "tmj_lateral_phantom"
UP = np.array([0.0, 0.0, 1.0])
FORWARD = np.array([0.0, -1.0, 0.0])
DEFAULT_BLEND_WIDTH_RAD = 0.01
DEFAULT_LATERAL_RANGE_RAD = (-0.2, 0.2)
MAX_AXIS_TILT_DEG = 30.0
LATERAL_LIMIT_STIFFNESS = 2000.0


@dataclass(frozen=True)
class BlendRamp:
    """0 for x <= -w/2, x for x >= w/2, and the C2 quartic ``t^3 (2w - t) / (2 w^3)`` (t = x + w/2) between."""

    width_rad: float

    @property
    def leak_rad(self) -> float:
        """The value at zero: how far each pin is open when the phantom coordinate is 0."""
        return 3.0 * self.width_rad / 32.0

    def _band(self, x):
        x = np.asarray(x, dtype=float)
        half = self.width_rad / 2.0
        return x, x + half, (x > -half) & (x < half), x >= half

    def value(self, x):
        x, t, inside, above = self._band(x)
        w = self.width_rad
        return np.where(above, x, np.where(inside, t**3 * (2 * w - t) / (2 * w**3), 0.0))

    def first(self, x):
        x, t, inside, above = self._band(x)
        w = self.width_rad
        return np.where(above, 1.0, np.where(inside, t**2 * (3 * w - 2 * t) / w**3, 0.0))

    def second(self, x):
        x, t, inside, above = self._band(x)
        w = self.width_rad
        return np.where(above, 0.0, np.where(inside, 6 * t * (w - t) / w**3, 0.0))


@dataclass(frozen=True)
class PinCoupling:
    """Pin angle as a function of the phantom coordinate: ``sign * ramp(sign * phi)``."""

    ramp: BlendRamp
    sign: int

    def value(self, phi):
        return self.sign * self.ramp.value(self.sign * np.asarray(phi, dtype=float))

    def first(self, phi):
        return self.ramp.first(self.sign * np.asarray(phi, dtype=float))

    def second(self, phi):
        return self.sign * self.ramp.second(self.sign * np.asarray(phi, dtype=float))


def rotation_matrix(axis, angle: float) -> np.ndarray:
    """Rotation by ``angle`` (rad) about the unit vector ``axis`` (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    cross = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * cross + (1.0 - math.cos(angle)) * cross @ cross


@dataclass(frozen=True)
class PathTilt:
    """Tilt gamma(theta) of a pin that puts the other condyle on the articular path.

    With R = R_axis(theta) R_tilt(gamma) about the pivot and e = other - pivot, the other
    condyle's rise (R e - e).z equals ``path.height_mm`` of its forward travel -(R e - e).y.
    """

    pivot_mm: tuple[float, float, float]
    other_mm: tuple[float, float, float]
    axis: tuple[float, float, float]
    path: CubicPath

    def _path(self, s: float) -> tuple[float, float, float]:
        """Height, slope and curvature of the articular path at forward travel s (mm)."""
        path = self.path
        return float(path.height_mm(s)), float(path.slope(s)), float(path.curvature(s))

    @functools.cached_property
    def tilt_axis(self) -> np.ndarray:
        normal = np.cross(self.axis, np.subtract(self.other_mm, self.pivot_mm))
        return normal / np.linalg.norm(normal)

    def _residual(self, theta: float, gamma: float):
        """F and its partials (F_t, F_g, F_tt, F_tg, F_gg) of the path condition."""
        a, t = np.asarray(self.axis, dtype=float), self.tilt_axis
        e = np.subtract(self.other_mm, self.pivot_mm)
        ra, w = rotation_matrix(a, theta), rotation_matrix(t, gamma) @ e
        v = ra @ w
        v_g = ra @ np.cross(t, w)
        parts = {"t": np.cross(a, v), "g": v_g, "tt": np.cross(a, np.cross(a, v)),
                 "tg": np.cross(a, v_g), "gg": ra @ np.cross(t, np.cross(t, w))}
        s = float(FORWARD @ (v - e))
        height, h1, h2 = self._path(s)
        first = {k: float(UP @ parts[k] - h1 * FORWARD @ parts[k]) for k in ("t", "g")}
        second = {k: float(UP @ parts[k] - h1 * FORWARD @ parts[k]
                           - h2 * (FORWARD @ parts[k[0]]) * (FORWARD @ parts[k[1]])) for k in ("tt", "tg", "gg")}
        residual = float(UP @ (v - e)) - height
        return residual, first, second

    def _solve(self, theta: float) -> float:
        """Newton on gamma with v = R_axis(theta) (e cos gamma + (t x e) sin gamma), t perpendicular to e."""
        e = np.subtract(self.other_mm, self.pivot_mm)
        rotation = rotation_matrix(self.axis, theta)
        turned, turned_normal = rotation @ e, rotation @ np.cross(self.tilt_axis, e)
        up = (float(UP @ turned), float(UP @ turned_normal), float(UP @ e))
        forward = (float(FORWARD @ turned), float(FORWARD @ turned_normal), float(FORWARD @ e))
        gamma = 0.0
        for _ in range(50):
            c, s = math.cos(gamma), math.sin(gamma)
            travel = forward[0] * c + forward[1] * s - forward[2]
            height, path_slope, _ = self._path(travel)
            residual = up[0] * c + up[1] * s - up[2] - height
            slope = (-up[0] * s + up[1] * c) - path_slope * (-forward[0] * s + forward[1] * c)
            step = residual / slope
            gamma -= step
            if abs(step) < 1e-15:
                return gamma
        if not abs(step) < 1e-9:
            raise ConversionError(f"the pin at {self.pivot_mm} cannot put the other condyle on the articular "
                                  f"path at pin angle {theta:g} rad (no tilt found)")
        return gamma

    def angle(self, theta: float) -> tuple[float, float, float]:
        """gamma, d gamma / d theta and d2 gamma / d theta2 at pin angle ``theta``."""
        gamma = self._solve(theta)
        _, first, second = self._residual(theta, gamma)
        slope = -first["t"] / first["g"]
        curvature = -(second["tt"] + 2 * second["tg"] * slope + second["gg"] * slope**2) / first["g"]
        return gamma, slope, curvature


@dataclass(frozen=True)
class SaloonPin:
    """A pin at a condyle point: rotation about ``axis`` (unit) through ``pivot_mm``, plus the path tilt."""

    name: str
    pivot_mm: tuple[float, float, float]
    axis: tuple[float, float, float]
    coupling: PinCoupling
    angle_range_rad: tuple[float, float]
    tilt: PathTilt | None = None

    def rotation(self, theta: float) -> np.ndarray:
        rotation = rotation_matrix(self.axis, theta)
        if self.tilt is not None:
            rotation = rotation @ rotation_matrix(self.tilt.tilt_axis, self.tilt.angle(theta)[0])
        return rotation

    def transform(self, theta: float) -> np.ndarray:
        """4x4 pose (ArtiSynth mm) of the pin's child relative to its parent, about the pivot."""
        return _about_point(self.rotation(theta), self.pivot_mm)


def _about_point(rotation: np.ndarray, point_mm) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = np.asarray(point_mm, dtype=float) - rotation @ np.asarray(point_mm, dtype=float)
    return transform


@dataclass(frozen=True)
class PhantomInertia:
    """Mass properties of each phantom body (centre of mass at its pin's pivot).

    Simbody and DART need a non-zero mass on every moving body; these are five orders of
    magnitude below the jaw's, and both engines carry exactly the same values.
    """

    mass_kg: float = 1e-6
    inertia_kg_mm2: float = 1e-3


@dataclass(frozen=True)
class SaloonTmj:
    """The two-DOF joint behind two coupled condyle pins; coordinates (opening, protrusion, lateral)."""

    two_dof: TwoDofTmj
    variant: SaloonVariant
    left: SaloonPin
    right: SaloonPin
    ramp: BlendRamp
    lateral_range_rad: tuple[float, float]
    lateral_law: CoordinateForceLaw
    phantom: PhantomInertia = field(default=PhantomInertia())

    coordinates = (OPENING, PROTRUSION, LATERAL)

    @property
    def kind(self) -> SaloonVariant:
        """``saloon`` or ``saloon-path``, as ``jawport convert --tmj`` names it."""
        return self.variant

    @property
    def tilts_along_path(self) -> bool:
        """Whether the pins also tilt to follow the articular path (variant ``saloon-path``)."""
        return self.variant == "saloon-path"

    def pin_angles(self, phi: float) -> tuple[float, float]:
        return float(self.left.coupling.value(phi)), float(self.right.coupling.value(phi))

    @property
    def compensation(self) -> np.ndarray:
        """The fixed frame between the pins that puts the jaw at ICP for phi = 0."""
        left, right = self.pin_angles(0.0)
        return np.linalg.inv(self.left.transform(left) @ self.right.transform(right))

    def phantom_transform(self, phi: float) -> np.ndarray:
        """Pose of phantom body 2 (the two-DOF joint's parent) relative to ground."""
        left, right = self.pin_angles(phi)
        return self.left.transform(left) @ self.right.transform(right) @ self.compensation

    def jaw_transform(self, opening_rad: float, protrusion_mm: float, lateral_rad: float) -> np.ndarray:
        return self.phantom_transform(lateral_rad) @ self.two_dof.jaw_transform(opening_rad, protrusion_mm)

    def move_points(self, points_mm, opening_rad: float, protrusion_mm: float, lateral_rad: float) -> np.ndarray:
        """Where jaw-fixed points (ICP world mm, shape (..., 3)) are at the given coordinates."""
        transform = self.jaw_transform(opening_rad, protrusion_mm, lateral_rad)
        return np.asarray(points_mm, dtype=float) @ transform[:3, :3].T + transform[:3, 3]


def validate_saloon_parameters(variant: str, blend_width_rad: float, lateral_range_rad,
                               pin_axis, path: CubicPath | None = None) -> list[str]:
    """Every problem with the saloon-door parameters, in words; empty when they are usable."""
    problems = [] if path is None else _path_problems(path)
    if variant not in VARIANTS:
        problems.append(f"TMJ variant {variant!r} is not one of {', '.join(VARIANTS)}")
    lower, upper = (float(v) for v in lateral_range_rad)
    if not (math.isfinite(lower) and math.isfinite(upper) and lower < 0.0 < upper):
        problems.append(f"lateral coordinate range {lower:g}..{upper:g} rad must contain 0")
    width = float(blend_width_rad)
    if not (math.isfinite(width) and width > 0.0):
        problems.append(f"blend width must be > 0 rad, got {width:g}")
    elif width > upper - lower or width / 2.0 >= min(-lower, upper):
        problems.append(f"blend width {width:g} rad is wider than the lateral coordinate range "
                        f"{lower:g}..{upper:g} rad (its half must fit on each side of 0)")
    problems.extend(_axis_problems(pin_axis))
    return problems


def _path_problems(path: CubicPath) -> list[str]:
    values = (path.length_mm, path.drop_mm, path.start_slope_deg, path.end_slope_deg)
    if not all(math.isfinite(float(v)) for v in values):
        return [f"articular path parameters must be finite, got {values}"]
    if not path.length_mm > 0:
        return [f"articular path length must be > 0 mm, got {path.length_mm:g}"]
    if not all(abs(float(v)) < 80.0 for v in values[2:]):
        return [f"articular path slopes must be within +/-80 degrees, got {values[2]:g} and {values[3]:g}"]
    return []


def _axis_problems(pin_axis) -> list[str]:
    axis = np.asarray(pin_axis, dtype=float)
    if axis.shape != (3,) or not np.all(np.isfinite(axis)):
        return [f"pin axis must be three finite numbers, got {pin_axis!r}"]
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        return [f"pin axis {tuple(axis.tolist())} has zero length"]
    tilt_deg = math.degrees(math.acos(min(1.0, abs(axis[2]) / length)))
    if tilt_deg > MAX_AXIS_TILT_DEG:
        return [f"pin axis {tuple(axis.tolist())} is {tilt_deg:.1f} degrees from vertical "
                f"(at most {MAX_AXIS_TILT_DEG:g} allowed)"]
    return []


def saloon_tmj(two_dof: TwoDofTmj, left_mm, right_mm, variant: str = "saloon",
               blend_width_rad: float = DEFAULT_BLEND_WIDTH_RAD, pin_axis=(0.0, 0.0, 1.0),
               lateral_range_rad=DEFAULT_LATERAL_RANGE_RAD) -> SaloonTmj:
    """The saloon door in front of ``two_dof`` with pins at the condyle points ``left_mm``, ``right_mm``."""
    problems = validate_saloon_parameters(variant, blend_width_rad, lateral_range_rad, pin_axis, two_dof.path)
    if problems:
        raise ConversionError("bad saloon-door TMJ parameters: " + "; ".join(problems))
    left_mm, right_mm = (tuple(float(v) for v in p) for p in (left_mm, right_mm))
    axis = np.asarray(pin_axis, dtype=float) / np.linalg.norm(pin_axis)
    ramp = BlendRamp(float(blend_width_rad))
    lower, upper = (float(v) for v in lateral_range_rad)
    pins = (_pin("tmj_pin_left", left_mm, right_mm, axis, PinCoupling(ramp, 1), variant, two_dof.path, (lower, upper)),
            _pin("tmj_pin_right", right_mm, left_mm, axis * [-1.0, 1.0, 1.0], PinCoupling(ramp, -1), variant,
                 two_dof.path, (lower, upper)))
    law = CoordinateForceLaw(lower, upper, LATERAL_LIMIT_STIFFNESS, 0.0)
    return SaloonTmj(two_dof, cast(SaloonVariant, variant), pins[0], pins[1], ramp, (lower, upper), law)


def _pin(name, pivot_mm, other_mm, axis, coupling: PinCoupling, variant, path, lateral_range) -> SaloonPin:
    ends = [float(coupling.value(v)) for v in lateral_range]
    margin = coupling.ramp.width_rad
    angle_range = (min(ends) - margin, max(ends) + margin)
    axis_tuple = cast(tuple[float, float, float], tuple(float(v) for v in axis))
    tilt = PathTilt(pivot_mm, other_mm, axis_tuple, path) if variant == "saloon-path" else None
    return SaloonPin(name, pivot_mm, axis_tuple, coupling, angle_range, tilt)
