"""The QP on OpenSim's Arm26 beside OpenSim's own Static Optimization and CMC, same motion.

* :func:`compare_with_static_optimization`: the QP with prescribed motion (SO's problem: the
  same prepared states and accelerations, the muscles' own bounds, L2, no force targets) and
  OpenSim's SO, frame by frame; their largest activation difference.
* :func:`compare_tracking_with_cmc`: the QP with OpenSim simulating Arm26 forward and OpenSim's
  CMC on the same window of the motion; tracking error per coordinate (deg RMS and largest)
  against the low-pass filtered motion both track (CMC's own ``pErr``), and against the
  motion file as written.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from jawport.inverse.opensim.motion import read_motion
from jawport.inverse.studies.arm26_tutorial import tutorial_scenario
from jawport.inverse.studies.handle import arm26_model_path, arm26_motion_path
from jawport.models.shipped import arm26_folder


@dataclass(frozen=True)
class StaticOptimizationComparison:
    """QP and SO activations on the same frames (rows) and muscles (columns)."""

    times_s: np.ndarray
    muscle_names: tuple[str, ...]
    qp_activations: np.ndarray
    so_activations: np.ndarray
    qp_wall_s: float
    so_wall_s: float

    @property
    def differences(self) -> np.ndarray:
        return np.abs(self.qp_activations - self.so_activations)

    def worst(self) -> tuple[float, float, str]:
        """(largest |a_QP - a_SO|, its time, its muscle)."""
        frame, muscle = np.unravel_index(int(np.argmax(self.differences)), self.differences.shape)
        return float(self.differences[frame, muscle]), float(self.times_s[frame]), self.muscle_names[muscle]

    def frames_over(self, limit: float) -> int:
        return int((self.differences.max(axis=1) > limit).sum())


def compare_with_static_optimization() -> StaticOptimizationComparison:
    import time

    from jawport.inverse.opensim.run import run_opensim_inverse
    from jawport.validation.opensim_tools import run_static_optimization

    motion = read_motion(arm26_motion_path())
    so = run_static_optimization(arm26_model_path(), arm26_motion_path(), motion.times_s[0], motion.times_s[-1])
    began = time.perf_counter()
    qp = _quietly(run_opensim_inverse, tutorial_scenario(prescribed=True))
    qp_wall = time.perf_counter() - began
    if qp.activations.shape != so.activations.shape or np.max(np.abs(qp.times_s - so.times_s)) > 1e-6:
        raise ValueError(f"QP and SO frames differ: {qp.activations.shape} vs {so.activations.shape}")
    order = [qp.muscle_names.index(m) for m in so.muscle_names]
    return StaticOptimizationComparison(so.times_s, so.muscle_names, qp.activations[:, order], so.activations,
                                        qp_wall, so.wall_s)


@dataclass(frozen=True)
class CoordinateTracking:
    """Tracking error of one coordinate (deg) against the filtered motion and the motion file."""

    rms_deg: float
    max_deg: float
    rms_deg_vs_file: float


@dataclass(frozen=True)
class TrackingComparison:
    """The QP's forward run and CMC's over the same window [start_s, end_s] of the motion."""

    start_s: float
    end_s: float
    qp: dict[str, CoordinateTracking]
    cmc: dict[str, CoordinateTracking]
    qp_peak_activations: dict[str, float]
    cmc_peak_activations: dict[str, float]
    qp_wall_s: float
    qp_steps: int
    cmc_wall_s: float
    cmc_windows: int
    qp_series: dict
    cmc_series: dict


def compare_tracking_with_cmc(end_s: float | None = None) -> TrackingComparison:
    """QP tracking over the whole motion (or to ``end_s``) and CMC over the same window."""
    from jawport.validation.opensim_tools import run_cmc

    qp, qp_wall = qp_tracking(end_s)
    start, end = float(qp.times_s[0] - (qp.times_s[1] - qp.times_s[0])), float(qp.times_s[-1])
    cmc = run_cmc(arm26_folder(), start, end)
    file = read_motion(arm26_motion_path())
    scale = np.pi / 180.0 if file.in_degrees else 1.0
    qp_errors = {n: _tracking(qp.times_s, qp.coordinate(n), qp.coordinate_targets[:, k], file, n, scale)
                 for k, n in enumerate(qp.coordinate_names)}
    cmc_errors = {n: _cmc_tracking(cmc, n, file, scale) for n in cmc.coordinate_names}
    return TrackingComparison(
        start, end, qp_errors, cmc_errors,
        {m: float(qp.activation(m).max()) for m in qp.muscle_names},
        {m: float(cmc.activation(m).max()) for m in cmc.muscle_names}, qp_wall, len(qp.times_s), cmc.wall_s,
        cmc.windows,
        {"times_s": qp.times_s, "activations": {m: qp.activation(m) for m in qp.muscle_names},
         "errors_deg": {n: np.degrees(qp.coordinate(n) - qp.coordinate_targets[:, k])
                        for k, n in enumerate(qp.coordinate_names)}},
        {"times_s": cmc.state_times_s, "activations": {m: cmc.activation(m) for m in cmc.muscle_names},
         "error_times_s": cmc.error_times_s,
         "errors_deg": {n: -np.degrees(cmc.position_errors_rad[:, k]) for k, n in enumerate(cmc.coordinate_names)}})


def qp_tracking(end_s: float | None = None):
    """The QP's forward tracking run on the tutorial motion and its wall time."""
    import time

    from jawport.inverse.opensim.run import run_opensim_inverse

    duration = None if end_s is None else end_s - float(read_motion(arm26_motion_path()).times_s[0])
    began = time.perf_counter()
    result = _quietly(run_opensim_inverse, tutorial_scenario(prescribed=False, duration_s=duration))
    return result, time.perf_counter() - began


def _tracking(times, actual, filtered, file, name: str, scale: float) -> CoordinateTracking:
    error = np.degrees(actual - filtered)
    raw = np.interp(times, file.times_s, file.values[:, file.labels.index(name)] * scale)
    return CoordinateTracking(_rms(error), float(np.abs(error).max()), _rms(np.degrees(actual - raw)))


def _cmc_tracking(cmc, name: str, file, scale: float) -> CoordinateTracking:
    """CMC's pErr (desired - actual, rad) past its first window, and its states against the file."""
    k = cmc.coordinate_names.index(name)
    working = cmc.error_times_s > cmc.error_times_s[0]
    error = np.degrees(cmc.position_errors_rad[working, k])
    raw = np.interp(cmc.state_times_s, file.times_s, file.values[:, file.labels.index(name)] * scale)
    return CoordinateTracking(_rms(error), float(np.abs(error).max()),
                              _rms(np.degrees(cmc.coordinates_rad[:, k] - raw)))


def _rms(values) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def _quietly(run, scenario):
    from jawport.inverse.controller import InverseWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)
        return run(scenario)
