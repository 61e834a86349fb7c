"""A recorded human jaw movement (JAWS3D, as ArtiSynth's probes hold it) as two-DOF TMJ coordinates.

``sydney/`` of ArtiSynth's recordings (``sydney.m`` of ArtiSynth Models, dynjaw/data/sydney, commit
bcda205): JAWS3D columns point number, time, x (posterior), y (right), z (up), opening angle
(rad), turned into ArtiSynth's frame as the jaw body's position ``(-y, -x, z)`` mm
(``jawPosition.txt``) and its orientation, the angle about ArtiSynth's x axis (left;
``jawAxisangle.txt``, axis (1, 0, 0), angle in rad). The jaw frame is the world frame at ICP
(docs/artisynth.md), so a jaw point at ``p`` (ICP, mm) is at ``R_x(angle) p + position``.

:func:`incisor_path_mm` gives the lower incisor's path; :func:`two_dof_motion_of` the two-DOF
TMJ coordinates that put the incisor on it (the joint's own kinematics), clipped to the joint's
range (opening, protrusion; the port characterised over it): where a coordinate is clipped the
model cannot follow, and the incisor's distance from the path says by how much.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.ground.errors import ConversionError
from jawport.joints.two_dof import TwoDofTmj

X_AXIS = (1.0, 0.0, 0.0)
RANGE_TOLERANCE = 1e-9  # rad or mm


@dataclass(frozen=True)
class JawsMotion:
    """The coordinates over time (opening rad, protrusion mm), what could not be followed."""

    times_s: np.ndarray
    opening_rad: np.ndarray
    protrusion_mm: np.ndarray
    target_mm: np.ndarray  # the incisor path (ArtiSynth frame)
    reached_mm: np.ndarray  # where the coordinates put the incisor
    saturated: np.ndarray  # (n,) bool: the path needs a coordinate beyond its range (held at its end)

    def miss_mm(self) -> np.ndarray:
        return np.linalg.norm(self.reached_mm - self.target_mm, axis=1)

    def coordinate_columns(self) -> dict[str, np.ndarray]:
        """The motion's columns by coordinate name, in OpenSim's units (``tmj_opening`` rad,
        ``tmj_protrusion`` m)."""
        return {"tmj_opening": self.opening_rad, "tmj_protrusion": 1e-3 * self.protrusion_mm}

    def saturated_intervals(self) -> list[tuple[float, float]]:
        """(first, last) time of each run of saturated samples."""
        found, start = [], None
        for time_s, flag in zip(self.times_s, self.saturated):
            if flag and start is None:
                start = time_s
            if flag:
                last = time_s
            elif start is not None:
                found.append((float(start), float(last)))
                start = None
        if start is not None:
            found.append((float(start), float(last)))
        return found


def incisor_path_mm(position_probe: Path, orientation_probe: Path, incisor_icp_mm) -> tuple[np.ndarray, np.ndarray]:
    """(times s, incisor (n, 3) mm, ArtiSynth frame) at the position probe's knots."""
    from jawport.porting.artisynth.probes import read_probe

    position, orientation = read_probe(position_probe), read_probe(orientation_probe)
    if position.value_count != 3:
        raise ConversionError(f"expected 3 position columns (x y z mm) per row, found {position.value_count}",
                              position_probe)
    if orientation.value_count != 4:
        raise ConversionError(f"expected 4 axis-angle columns per row, found {orientation.value_count}",
                              orientation_probe)
    axes = orientation.values[:, :3]
    off_axis = np.nonzero(np.linalg.norm(axes - np.array(X_AXIS), axis=1) > 1e-9)[0]
    if off_axis.size:
        row = orientation.knot_lines[int(off_axis[0])]
        raise ConversionError("expected the axis 1 0 0 (JAWS3D's opening angle about ArtiSynth's x)",
                              orientation_probe, row)
    times = position.knot_times_s
    angles = np.interp(times, orientation.knot_times_s, orientation.values[:, 3])
    incisor = np.asarray(incisor_icp_mm, dtype=float)
    cos, sin = np.cos(angles), np.sin(angles)
    rotated = np.column_stack([np.full_like(angles, incisor[0]), cos * incisor[1] - sin * incisor[2],
                               sin * incisor[1] + cos * incisor[2]])
    return times, rotated + position.values


def two_dof_motion_of(tmj: TwoDofTmj, incisor_icp_mm, times_s, path_mm) -> JawsMotion:
    """The coordinates per sample (warm-started from the previous one), clipped to the joint's range."""
    lows = np.array([tmj.opening_range_rad[0], tmj.protrusion_range_mm[0]])
    highs = np.array([tmj.opening_range_rad[1], tmj.protrusion_range_mm[1]])
    rows, flags, reached, coordinates = [], [], [], np.zeros(2)
    for target in path_mm:
        free = tmj.coordinates_reaching(incisor_icp_mm, target, np.clip(coordinates, lows, highs))
        flags.append(bool(np.any(free < lows - RANGE_TOLERANCE) or np.any(free > highs + RANGE_TOLERANCE)))
        coordinates = _within_range(tmj, incisor_icp_mm, target, free, lows, highs)
        rows.append(coordinates.copy())
        reached.append(tmj.move_points(incisor_icp_mm, *coordinates))
    table = np.array(rows)
    return JawsMotion(np.asarray(times_s, dtype=float), table[:, 0], table[:, 1], np.asarray(path_mm, dtype=float),
                      np.array(reached), np.array(flags))


def _within_range(tmj: TwoDofTmj, point_mm, target_mm, coordinates, lows, highs) -> np.ndarray:
    """The coordinates themselves if within range; else the clipped one held at its end and
    the other fitted alone (least squares, Gauss-Newton on its Jacobian column)."""
    outside = (coordinates < lows) | (coordinates > highs)
    if not outside.any():
        return coordinates
    clipped = np.clip(coordinates, lows, highs)
    if outside.all():
        return clipped
    free = int(np.nonzero(~outside)[0][0])
    for _ in range(30):
        miss = tmj.move_points(point_mm, *clipped) - np.asarray(target_mm, dtype=float)
        column = tmj.point_jacobian_mm(point_mm, *clipped)[:, free]
        step = -float(column @ miss) / float(column @ column)
        clipped[free] = min(max(clipped[free] + step, lows[free]), highs[free])
        if abs(step) < 1e-13:
            break
    return clipped
