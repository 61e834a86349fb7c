"""ArtiSynth's own recorded runs as ground truth: each engine on the recording's conditions.

Usage::

    from jawport.validation.artisynth_recordings import stiffness_recording, replica_track, compare_tracks
    recording = stiffness_recording()                      # conditions from its .art file
    track = replica_track(model.configured("jawdemo"), recording, "artisynth", duration_s=20.0)
    compare_tracks(track, recording_track(recording, 20.0))  # RMSE and maximum 3-D distance, mm

Every track is the lower incisor's displacement from ICP (mm, ArtiSynth's frame: x left,
y posterior, z up) at the recording's own sample times (every 0.01 s from 0.01 s) up to the
duration, under the recording's load (the ``.art`` file's probe on
``lowerincisor:externalForce``, ArtiSynth's pre-2014 cubic), from ICP at rest, muscles
unexcited. Engines: the replica of the configuration (ArtiSynth stepping or step-converged),
the OpenSim port (the load as an OpenSim ``PrescribedForce`` sampled every 5 ms), the DART
port (ROS2 at 1 ms, :data:`DART_STEP_S`; the load's generalized force on the two TMJ
coordinates at the middle of each step), the MuJoCo port (its MJCF at its own step, the load at
each step's middle through ``mj_applyFT``) and the jaw FMU through FMPy (communication steps of
1 ms, the load at each step's middle on the inputs ``external_force_*``, acting at the
recording's marker).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from jawport.models import frames
from jawport.models.ported import PortedModel
from jawport.models.types import INCISOR, JawModel, vec3
from jawport.porting.artisynth.recording import MarkerLoadRecording, read_recording

if TYPE_CHECKING:
    from jawport.porting.engines.planar_replica import LoadTiming

STIFFNESS = "stiffness"
OPENSIM_LOAD_STEP_S = 0.005
# The bite contact engages within one step, where a Rosenbrock step acts explicitly on it: at
# 2.5 ms (the port's default) the fit port diverged at the first closing peak before such a step was
# made again in substeps (now 0.129 mm RMS against the step-converged replica over the first 2 s,
# 0.128 mm at 1 ms); over the first second its RMSE is 0.1441 mm at 1 ms and 0.1444 mm at 0.5 ms.
DART_STEP_S = 1e-3
# The relative tolerance of CVode (FMPy) on the model exchange of the FMU.
ME_RELATIVE_TOLERANCE = 1e-6
TIME_DECIMALS = 6
# Incisor path samples reported beside the errors (s): gravity drop, closing peak, opening peak.
PATH_TIMES_S = (0.05, 0.5, 1.0, 1.5, 12.0, 19.75, 20.0)


def stiffness_recording(folder: Path | None = None) -> MarkerLoadRecording:
    """The shipped ``stiffness/`` recording (JawDemo under a +-4 N vertical incisor load, 20 s)."""
    from jawport.models.shipped import artisynth_recordings_folder

    root = artisynth_recordings_folder() if folder is None else Path(folder)
    return read_recording(root / STIFFNESS / "0probes.art")


@dataclass(frozen=True)
class IncisorTrack:
    """One engine's incisor displacement (n x 3, mm, ArtiSynth frame) at ``times_s``."""

    label: str
    times_s: np.ndarray
    displacement_mm: np.ndarray
    wall_s: float = 0.0

    def at(self, time_s: float) -> np.ndarray:
        return self.displacement_mm[int(np.argmin(np.abs(self.times_s - time_s)))]


@dataclass(frozen=True)
class TrackDifference:
    """RMS and largest 3-D distance (mm) between two tracks at their common times, and when."""

    rmse_mm: float
    max_mm: float
    max_at_s: float
    samples: int


def recording_times(recording: MarkerLoadRecording, duration_s: float) -> np.ndarray:
    times = recording.times_s
    return times[times <= duration_s + 1e-9]


def recording_track(recording: MarkerLoadRecording, duration_s: float) -> IncisorTrack:
    keep = recording.times_s <= duration_s + 1e-9
    return IncisorTrack("ArtiSynth recording", recording.times_s[keep], recording.displacement_mm[keep])


def _keys(times_s: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(times_s) * 10**TIME_DECIMALS).astype(np.int64)


def compare_tracks(track: IncisorTrack, reference: IncisorTrack) -> TrackDifference:
    common, mine, theirs = np.intersect1d(_keys(track.times_s), _keys(reference.times_s), return_indices=True)
    if not len(common):
        raise ValueError(f"{track.label} and {reference.label} share no sample time")
    distance = np.linalg.norm(track.displacement_mm[mine] - reference.displacement_mm[theirs], axis=1)
    worst = int(np.argmax(distance))
    return TrackDifference(float(np.sqrt(np.mean(distance**2))), float(distance[worst]),
                           float(common[worst]) / 10**TIME_DECIMALS, len(common))


def _on_times(label: str, times_s, points_mm, wanted_s: np.ndarray, wall_s: float) -> IncisorTrack:
    """The displacement from the first sample, at the wanted times (which the run must hold)."""
    keys, wanted = _keys(times_s), _keys(wanted_s)
    index = np.searchsorted(keys, wanted)
    if np.any(index >= len(keys)) or np.any(keys[np.minimum(index, len(keys) - 1)] != wanted):
        raise ValueError(f"{label}: the run is not sampled at the recording's times")
    points = np.asarray(points_mm, dtype=float)
    return IncisorTrack(label, np.asarray(wanted_s, dtype=float), points[index] - points[0], wall_s)


# ---------------------------------------------------------------- the engines


def replica_track(model: JawModel, recording: MarkerLoadRecording, stepping: str | None = None,
                  duration_s: float | None = None, time_step_s: float | None = None,
                  load_at: LoadTiming = "step_end") -> IncisorTrack:
    """The replica of ``model``'s configuration on the recording (``stepping`` ``"artisynth"`` or
    ``"converged"``; ``load_at`` ``"step_end"``, ArtiSynth's current rule, or ``"step_start"``)."""
    from jawport.porting.engines.artisynth_replica import replica_stepping, simulate_replica
    from jawport.porting.engines.planar_replica import PlanarReplicaSettings, simulate_planar

    duration = recording.duration_s if duration_s is None else duration_s
    stepping = replica_stepping(model, stepping)
    began = time.perf_counter()
    if model.artisynth.two_sided_tmj:
        step = time_step_s or model.artisynth.max_step_s
        settings = PlanarReplicaSettings(stepping=stepping, time_step_s=step, load_at=load_at,
                                         record_every=max(1, int(round(recording.output_interval_s / step))))
        run = simulate_planar(model, {}, duration, recording.load, settings)
    else:
        run = simulate_replica(model, {}, duration, recording.load, stepping, time_step_s,
                               recording.output_interval_s)
    load = "" if load_at == "step_end" else f", load at the {load_at.replace('_', ' ')}"
    label = f"replica ({model.artisynth.name}, {stepping} stepping at {step_of(model, time_step_s):g} s{load})"
    return _on_times(label, run.times_s, run.trajectories_mm[INCISOR], recording_times(recording, duration),
                     time.perf_counter() - began)


def step_of(model: JawModel, time_step_s: float | None) -> float:
    """The replica's step: the one asked for, else ArtiSynth's (``jawdemo``) or the DART replica's."""
    from jawport.porting.engines.replica import ReplicaSettings

    if time_step_s:
        return time_step_s
    return model.artisynth.max_step_s if model.artisynth.two_sided_tmj else ReplicaSettings().time_step_s


def opensim_load(recording: MarkerLoadRecording, duration_s: float):
    """The recording's load as an OpenSim marker load (SI, ground frame), sampled every 5 ms."""
    from jawport.porting.engines.opensim import MarkerLoad

    times = np.arange(0.0, duration_s + OPENSIM_LOAD_STEP_S / 2, OPENSIM_LOAD_STEP_S)
    forces = frames.vector_to_si(recording.load.at_times(times))
    return MarkerLoad(recording.marker, tuple(map(float, times)), tuple(vec3(f) for f in forces))


def opensim_track(ported: PortedModel, recording: MarkerLoadRecording, folder: Path,
                  duration_s: float | None = None) -> IncisorTrack:
    """The OpenSim port of ``ported`` (written into ``folder``) on the recording."""
    from jawport.porting.engines.opensim import simulate_constant_excitations
    from jawport.porting.formats.opensim import write_opensim_model

    duration = recording.duration_s if duration_s is None else duration_s
    written = write_opensim_model(ported, Path(folder))
    began = time.perf_counter()
    run = simulate_constant_excitations(written.osim, {}, duration, report_step_s=recording.output_interval_s,
                                        markers=(INCISOR,), load=opensim_load(recording, duration))
    return _on_times(f"OpenSim port ({ported.porting_method})", run.times_s,
                     frames.point_from_si(run.markers_m[INCISOR]), recording_times(recording, duration),
                     time.perf_counter() - began)


class _LoadedDartPort:
    """A DART port with an incisor load (N, ArtiSynth axes) held over each step: its
    generalized force J^T F on the two TMJ coordinates (J the incisor's Jacobian of the two-DOF
    map, exact for this joint) added to the port's reduced dynamics."""

    def __init__(self, port, incisor_mm: np.ndarray):
        self.port, self.incisor_mm, self.load_n = port, incisor_mm, np.zeros(3)
        self.spec = port.spec

    def accelerations(self, q: np.ndarray, qdot: np.ndarray, activations: np.ndarray,
                      time_s: float = 0.0) -> np.ndarray:
        base = self.port.accelerations(q, qdot, activations, time_s)
        if not self.load_n.any():
            return base
        tmj = self.spec.tmj.two_dof
        jacobian = self.port.planar.jacobian(q[1])
        reduced = jacobian.T @ self.port.skeleton.getMassMatrix() @ jacobian
        point = tmj.point_jacobian_mm(self.incisor_mm, float(q[0]), float(q[1]) / frames.MM_TO_M)
        force = point.T @ self.load_n * np.array([frames.MM_TO_M, 1.0])
        return base + np.linalg.solve(reduced, force)


def dart_track(ported: PortedModel, recording: MarkerLoadRecording, duration_s: float | None = None,
               step_s: float = DART_STEP_S) -> IncisorTrack:
    """The DART port of ``ported`` on the recording (ROS2 at ``step_s``, the load at each step's middle)."""
    from jawport.porting.engines.dart_port import DartPort, _stepper, activation_constants, excitation_vector

    duration = recording.duration_s if duration_s is None else duration_s
    port = DartPort.from_ported(ported)
    loaded = _LoadedDartPort(port, np.asarray(ported.source.marker(recording.marker).position_mm, dtype=float))
    constants = activation_constants(port.spec)
    stepper = _stepper("ros2", loaded, step_s, excitation_vector(port, {}), constants)
    steps = int(round(duration / step_s))
    every = int(round(recording.output_interval_s / step_s))
    if abs(every * step_s - recording.output_interval_s) > 1e-12:
        raise ValueError(f"the DART step {step_s} s must divide the recording's interval")
    loads = recording.load.at_times((np.arange(steps) + 0.5) * step_s)
    state = np.concatenate([np.zeros(4), constants[2]])
    began = time.perf_counter()
    times, points = [0.0], [_incisor_mm(ported, state)]
    for step in range(1, steps + 1):
        loaded.load_n = loads[step - 1]
        state = stepper(state)
        if step % every == 0:
            times.append(step * step_s)
            points.append(_incisor_mm(ported, state))
    return _on_times(f"DART port ({ported.porting_method})", np.array(times), np.array(points),
                     recording_times(recording, duration), time.perf_counter() - began)


def fmu_load_signal(recording: MarkerLoadRecording, duration_s: float, step_s: float,
                    muscles: tuple[str, ...] = ()) -> np.ndarray:
    """FMPy input rows: at each communication point t_k the load (SI, ground frame) at t_k + h/2;
    the excitations of ``muscles`` held at 0."""
    from jawport.fmu.forward import force_rows

    times = np.arange(int(round(duration_s / step_s)) + 1) * step_s
    forces = frames.vector_to_si(recording.load.at_times(times + 0.5 * step_s))
    return force_rows(times, forces, dict.fromkeys(muscles, 0.0))


def fmu_track(fmu_path: Path, ported: PortedModel, recording: MarkerLoadRecording, duration_s: float | None = None,
              start_values: dict | None = None, step_s: float = DART_STEP_S,
              model_exchange: bool = False) -> IncisorTrack:
    """The jaw FMU built from ``ported`` on the recording (``start_values``: parameters by name;
    ``model_exchange``: its model exchange integrated by FMPy's CVode, else its co-simulation)."""
    import fmpy

    from jawport.fmu.forward import muscle_inputs

    duration = recording.duration_s if duration_s is None else duration_s
    point = frames.point_to_si(ported.source.marker(recording.marker).position_mm)
    start = {f"external_force_point_{axis}": float(v) for axis, v in zip("xyz", point)}
    start.update(start_values or {})
    outputs = [f"{INCISOR}_{axis}" for axis in "xyz"]
    began = time.perf_counter()
    interface = {"fmi_type": "ModelExchange", "solver": "CVode", "relative_tolerance": ME_RELATIVE_TOLERANCE} \
        if model_exchange else {"fmi_type": "CoSimulation"}
    result = fmpy.simulate_fmu(str(fmu_path), stop_time=duration, output_interval=step_s,
                               input=fmu_load_signal(recording, duration, step_s, tuple(muscle_inputs(fmu_path))),
                               start_values=start,
                               output=outputs, **interface)
    incisor = frames.point_from_si(np.column_stack([result[name] for name in outputs]))
    label = f"FMU ({ported.porting_method}{', model exchange' if model_exchange else ''})"
    return _on_times(label, np.asarray(result["time"], dtype=float), incisor,
                     recording_times(recording, duration), time.perf_counter() - began)


def _incisor_mm(ported: PortedModel, state: np.ndarray) -> np.ndarray:
    point = np.asarray(ported.source.marker(INCISOR).position_mm, dtype=float)
    return ported.tmj.two_dof.move_points(point, float(state[0]), float(state[1]) / frames.MM_TO_M)


def mujoco_track(ported: PortedModel, recording: MarkerLoadRecording, folder: Path,
                 duration_s: float | None = None) -> IncisorTrack:
    """The MuJoCo port of ``ported`` (its MJCF written into ``folder``, no meshes) on the recording:
    the load at the recording's marker, at each step's middle."""
    from jawport.porting.engines.mujoco import MujocoPort, simulate_mujoco
    from jawport.porting.formats.mjcf import write_mjcf
    from jawport.porting.ported.port_spec import port_spec

    duration = recording.duration_s if duration_s is None else duration_s
    port = MujocoPort.from_mjcf(write_mjcf(port_spec(ported), Path(folder) / f"{ported.source.name}.xml", {}).path)
    point = frames.point_to_si(ported.source.marker(recording.marker).position_mm)

    def load(time_s: float, rotation: np.ndarray, origin: np.ndarray):
        force = frames.vector_to_si(recording.load.at_times(np.array([time_s]))[0])
        return [(force, point)]

    began = time.perf_counter()
    run = simulate_mujoco(port, {}, duration, recording.output_interval_s, (INCISOR,), loads=load)
    return _on_times(f"MuJoCo port ({ported.porting_method})", run.times_s,
                     frames.point_from_si(run.markers_m[INCISOR]), recording_times(recording, duration),
                     time.perf_counter() - began)
