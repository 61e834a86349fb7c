"""The recorded human jaw movement (JAWS3D, ``models/artisynth_recordings/sydney``) tracked by the
QP on an OpenSim port, as ``jawport inverse --model OUT/hannam2008.osim --track sydney.mot`` does.

The pose probes become the two-DOF TMJ's coordinates (:mod:`jawport.porting.jaws3d`); the QP
follows them with OpenSim simulating the port forward, one step per recorded frame (15 ms),
unfiltered (the recording is already smooth at 67 Hz; OpenSim's 6 Hz filter takes 0.15 mm off
the path before any tracking). The incisor's error is measured in the sagittal plane, where the
two-DOF joint moves it, against the path the coordinates reach; the lateral part of the recorded
path (which no two-DOF joint follows) and the intervals where a coordinate would leave its range
are reported apart. Openers and closers are the model's muscle groups ``openers`` and
``closers``.

Beside it, :func:`moco_track_recording`: OpenSim Moco's MocoTrack on the DeGroote version of the
same port (``convert --muscle degroote``), over the recording's largest movement
(:data:`MOCO_WINDOW_S`), its coordinates and their speeds tracked as states, each weighted by
how far it moves the incisor, measured the same way.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from jawport.validation.jaw_moco import COORDINATE_PATHS

if TYPE_CHECKING:
    from jawport.joints.two_dof import TwoDofTmj
    from jawport.porting.jaws3d import JawsMotion

NO_FILTER_HZ = -1.0
# MocoTrack's window: the recording's largest movement (opening 1.8 -> 3.2 degrees, protrusion
# 3.7 -> 7.6 mm and back), its mesh, and its tracking weight per squared metre of incisor motion
MOCO_WINDOW_S = (4.4, 6.0)
MOCO_MESH_INTERVAL_S = 0.04
MOCO_TRACKING_WEIGHT_PER_M2 = 1e5


@dataclass(frozen=True)
class Jaws3dTracking:
    times_s: np.ndarray
    incisor_error_mm: np.ndarray  # sagittal, tracked vs reachable path, at the QP's steps
    lateral_miss_mm: np.ndarray  # the recorded path's distance from the joint's reach, per recorded pose
    saturated_intervals: list
    muscle_names: tuple[str, ...]
    activations: np.ndarray
    wall_s: float
    motion_path: Path

    def figures(self, groups: dict[str, tuple[str, ...]]) -> dict:
        def rms(values):
            return float(np.sqrt(np.mean(np.square(values))))

        means = {group: self.activations[:, [self.muscle_names.index(m) for m in muscles]].mean(axis=1)
                 for group, muscles in groups.items()}
        return {"incisor_rms_mm": rms(self.incisor_error_mm), "incisor_max_mm": float(self.incisor_error_mm.max()),
                "lateral_rms_mm": rms(self.lateral_miss_mm), "saturated_intervals": list(self.saturated_intervals),
                "group_peak_mean_activation": {g: float(v.max()) for g, v in means.items()},
                "wall_s": self.wall_s, "steps": len(self.times_s)}


@dataclass(frozen=True)
class Jaws3dMocoTrack:
    times_s: np.ndarray
    incisor_error_mm: np.ndarray  # sagittal, Moco's vs the reachable path, at Moco's mesh times
    status: str
    wall_s: float
    solution_path: Path | None

    def figures(self) -> dict:
        return {"incisor_rms_mm": float(np.sqrt(np.mean(np.square(self.incisor_error_mm)))),
                "incisor_max_mm": float(self.incisor_error_mm.max()), "status": self.status, "wall_s": self.wall_s,
                "window_s": (float(self.times_s[0]), float(self.times_s[-1]))}


@dataclass(frozen=True)
class RecordedMotion:
    """The recording as the port's coordinates, and what measures a run against it."""

    tmj: TwoDofTmj
    incisor_mm: np.ndarray  # the lower incisor at ICP
    motion: JawsMotion

    def sagittal_error_mm(self, times_s, opening_rad, protrusion_m) -> np.ndarray:
        """The incisor's sagittal distance from the reachable path at ``times_s``."""
        tracked = np.array([self.tmj.move_points(self.incisor_mm, q, 1e3 * p)
                            for q, p in zip(opening_rad, protrusion_m)])
        path = self.motion.reached_mm
        reachable = np.column_stack([np.interp(times_s, self.motion.times_s, path[:, k])
                                     for k in range(3)])
        return np.linalg.norm((tracked - reachable)[:, 1:], axis=1)

    def incisor_lever_m(self) -> float:
        """How far the incisor moves per radian of opening at ICP (m/rad): what weighs the opening's
        tracking against the protrusion's (m) by the incisor motion each gives."""
        step = 1e-6
        moved = self.tmj.move_points(self.incisor_mm, step, 0.0) - self.incisor_mm
        return float(np.linalg.norm(moved)) * 1e-3 / step


def recorded_motion(conversion: Path) -> RecordedMotion:
    """The shipped recording as the two-DOF coordinates of the conversion's port."""
    from jawport.models.shipped import artisynth_recordings_folder
    from jawport.porting.probe_conversions import jaws3d_coordinates

    recording = artisynth_recordings_folder() / "sydney"
    return RecordedMotion(*jaws3d_coordinates(recording / "jawPosition.txt", recording / "jawAxisangle.txt",
                                              conversion))


def moco_track_recording(conversion: Path, degroote_osim: Path, folder: Path,
                         window_s: tuple[float, float] = MOCO_WINDOW_S) -> Jaws3dMocoTrack:
    """MocoTrack of the recording on ``degroote_osim`` (the DeGroote version of the conversion's
    port) over ``window_s``; the coordinates' table and Moco's solution go to ``folder``."""
    from jawport.inverse.opensim.moco import moco_track
    from jawport.porting.formats.storage import write_storage

    recorded = recorded_motion(conversion)
    motion = recorded.motion
    states = write_storage(Path(folder) / "sydney_states.sto", "sydney", motion.times_s,
                           {COORDINATE_PATHS[0]: motion.opening_rad,
                            COORDINATE_PATHS[1]: 1e-3 * motion.protrusion_mm})
    weights = {COORDINATE_PATHS[0]: MOCO_TRACKING_WEIGHT_PER_M2 * recorded.incisor_lever_m() ** 2,
               COORDINATE_PATHS[1]: MOCO_TRACKING_WEIGHT_PER_M2}
    solution = moco_track(degroote_osim, states, *window_s, weights, MOCO_MESH_INTERVAL_S,
                          solution_path=Path(folder) / "moco_track_solution.sto")
    opening, protrusion = (solution.coordinates[path.rsplit("/", 1)[0]] for path in COORDINATE_PATHS)
    error = recorded.sagittal_error_mm(solution.times_s, opening, protrusion)
    return Jaws3dMocoTrack(solution.times_s, error, solution.status, solution.wall_s, solution.solution_path)


def track_recording(conversion: Path, folder: Path, lowpass_hz: float = NO_FILTER_HZ) -> Jaws3dTracking:
    """Convert the shipped recording for the conversion's two-DOF port and track it there (unfiltered,
    or through OpenSim's low-pass filter at ``lowpass_hz``); the error is from the recorded path."""
    from jawport.inverse.controller import InverseWarning
    from jawport.inverse.opensim.run import run_opensim_inverse
    from jawport.inverse.opensim.scenario import CoordinateGoal, OpenSimModelSpec, OpenSimScenario
    from jawport.porting.conversion import read_conversion
    from jawport.porting.formats.storage import write_storage

    recorded = recorded_motion(conversion)
    motion = recorded.motion
    mot = write_storage(Path(folder) / "sydney.mot", "sydney", motion.times_s, motion.coordinate_columns())
    scenario = OpenSimScenario("sydney", OpenSimModelSpec(read_conversion(conversion).osim),
                               coordinates=CoordinateGoal(mot, lowpass_hz=lowpass_hz))
    began = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)
        result = run_opensim_inverse(scenario)
    wall = time.perf_counter() - began
    coordinates = np.asarray(result.coordinates)
    error = recorded.sagittal_error_mm(result.times_s, coordinates[:, 0], coordinates[:, 1])
    return Jaws3dTracking(result.times_s, error, motion.miss_mm(),
                          motion.saturated_intervals(), result.muscle_names, result.activations, wall, mot)
