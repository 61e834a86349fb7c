"""The whole-model replica against ArtiSynth's chewing recordings (``leftchew/``, ``hingeopenchew/``).

The replica (:mod:`jawport.porting.engines.larynx_replica`) is driven by the recording's own
excitation probes (:func:`~jawport.porting.artisynth.chewing.probe_excitations`); for ``leftchew/``
with left and right exchanged: its ``.art`` is JawLarynxDemo's ``rightchew.art`` with the sides
swapped (its ``switch`` file), and its recorded motion, bolus included, is the right-side chewing of
the unswapped probes (docs/artisynth.md, "The chewing recordings' sides"). The figures:
RMSE and maximum over the run of the incisor, hyoid (``hyoidRef``) and condyle displacements (mm,
the distance between the 3-D points at each recorded millisecond) and the active bolus's force
peak beside the recording's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.models import frames
from jawport.models.shipped import artisynth_recordings_folder
from jawport.models.types import JawModel
from jawport.porting.artisynth.chewing import CHEWING_ART, probe_excitations, read_chewing_recording
from jawport.porting.engines.larynx_replica import LarynxReplicaSettings, LarynxResult, simulate_larynx

# Recorded output probe of each tracked point.
RECORDED_POINTS = {"lowerincisor": "incisorDisp", "hyoidRef": "hyoidDisp", "ltmj": "ltmjDisp", "rtmj": "rtmjDisp"}
BOLUS_PROBES = {"rightbolus": "rightBolusForce", "leftbolus": "leftBolusForce"}
# Whether a recording's excitation labels are the mirror image of what recorded its motion.
SIDES_EXCHANGED = {"leftchew": True, "hingeopenchew": False}


@dataclass(frozen=True)
class PointError:
    rmse_mm: float
    max_mm: float


@dataclass(frozen=True)
class ChewingComparison:
    """A replica run beside one chewing recording: point errors by marker, the active boluses'
    force peaks (replica, recording; N) and the run."""

    recording: str
    duration_s: float
    exchange_sides: bool
    points: dict[str, PointError]
    bolus_peak_n: dict[str, tuple[float, float]]
    run: LarynxResult


def chewing_folder(name: str) -> Path:
    return artisynth_recordings_folder() / name


# The muscles whose recorded force is a constant fraction of what the sources' law gives (docs/artisynth.md).
WEAKER_IN_RECORDINGS = ("ip", "sp")
MIN_GAIN_EXCITATION = 0.02


def recorded_strengths(model: JawModel, name: str = "leftchew") -> dict[str, float]:
    """The recorded force over excitation x maximal force of :data:`WEAKER_IN_RECORDINGS` (median over
    both sides and every millisecond with an excitation over 0.02): the fraction of the sources'
    maximal force the recording's muscles had."""
    folder = chewing_folder(name)
    recording = read_chewing_recording(folder)
    times, forces = recording.series("musclesForceNorm")
    step = LarynxReplicaSettings().time_step_s
    excitations = probe_excitations(folder / CHEWING_ART[name], model).trace(times - step)
    columns = _recorded_columns(folder / CHEWING_ART[name], "musclesForceNorm.raw")
    gains = {}
    for abbrev in WEAKER_IN_RECORDINGS:
        ratios = [forces[chosen, k] / (excitations[muscle][chosen] * model.muscle(muscle).peck.max_force_n)
                  for k, muscle in enumerate(columns) if muscle[1:] == abbrev
                  for chosen in [excitations[muscle] > MIN_GAIN_EXCITATION]]
        gains[abbrev] = float(np.median(np.concatenate(ratios)))
    return gains


def with_strengths(model: JawModel, scales: dict[str, float]) -> JawModel:
    """``model`` with the maximal force of each muscle named (by abbreviation) in ``scales`` scaled."""
    muscles = tuple(dataclasses.replace(m, peck=dataclasses.replace(
        m.peck, max_force_n=m.peck.max_force_n * scales.get(m.abbrev, 1.0))) for m in model.muscles)
    return dataclasses.replace(model, muscles=muscles)


def with_springs_at_rest(model: JawModel) -> JawModel:
    """``model`` with every spring at rest at its ICP length (the pharyngeal springs' 26 mm rest length
    pulls the hyoid back and up at ICP, which the recordings do not show)."""
    springs = tuple(dataclasses.replace(s, rest_length_mm=s.length_mm) for s in model.springs)
    return dataclasses.replace(model, springs=springs)


# The boluses of the recordings are crushed once their force exceeds this fraction of the maximal
# resistance (both recorded peaks are the first sample over 0.9 x 35 N; FoodBolus.applyForces keeps the
# test as a comment, docs/artisynth.md).
RECORDED_CRUSH_FORCE_FRACTION = 0.9


def with_crush_force(model: JawModel, fraction: float = RECORDED_CRUSH_FORCE_FRACTION) -> JawModel:
    """``model`` with its boluses crushed also once their force exceeds ``fraction`` of the maximal resistance."""
    boluses = tuple(dataclasses.replace(b, crush_force_fraction=fraction) for b in model.boluses)
    return dataclasses.replace(model, boluses=boluses)


def as_recorded(model: JawModel) -> JawModel:
    """The whole model as the chewing recordings show it differed from the sources (docs/artisynth.md):
    the lateral pterygoids at the strengths ``leftchew/``'s force probe shows, the pharyngeal springs
    at rest at ICP, the boluses crushed at 0.9 of their maximal resistance."""
    return with_crush_force(with_springs_at_rest(with_strengths(model, recorded_strengths(model))))


def _recorded_columns(art: Path, raw: str) -> list[str]:
    from jawport.porting.artisynth.probe_bindings import read_probe_bindings

    (probe,) = [b for b in read_probe_bindings(art) if b.attached_file.name == raw]
    return [path.split("/")[-1].split(":")[0] for path in probe.properties]


def chewing_comparison(model: JawModel, name: str, duration_s: float | None = None,
                       exchange_sides: bool | None = None,
                       settings: LarynxReplicaSettings = LarynxReplicaSettings()) -> ChewingComparison:
    """Run the replica of ``model`` on recording ``name`` (the whole recorded run by default; sides
    exchanged as :data:`SIDES_EXCHANGED` says unless ``exchange_sides`` is given)."""
    folder = chewing_folder(name)
    exchange_sides = SIDES_EXCHANGED[name] if exchange_sides is None else exchange_sides
    recording = read_chewing_recording(folder)
    excitations = probe_excitations(folder / CHEWING_ART[name], model)
    if exchange_sides:
        excitations = excitations.with_sides_exchanged()
    times, _ = recording.series("incisorDisp")
    duration = float(times[-1]) if duration_s is None else duration_s
    run = simulate_larynx(model, excitations, duration, settings)
    points = {marker: _point_error(run, recording, marker, stem) for marker, stem in RECORDED_POINTS.items()}
    peaks = {bolus: (float(run.bolus_force_n[bolus].max()), _recorded_peak(recording, BOLUS_PROBES[bolus], duration))
             for bolus in run.bolus_force_n}
    return ChewingComparison(name, duration, exchange_sides, points, peaks, run)


def _point_error(run: LarynxResult, recording, marker: str, stem: str) -> PointError:
    times, values = recording.series(stem)
    count = int(np.searchsorted(times, run.times_s[-1] + 1e-9))
    replica = np.array([np.interp(times[:count], run.times_s, run.displacements_mm[marker][:, k]) for k in range(3)]).T
    distance = np.linalg.norm(replica - values[:count], axis=1)
    return PointError(float(np.sqrt(np.mean(distance**2))), float(distance.max()))


def _recorded_peak(recording, stem: str, duration_s: float) -> float:
    times, values = recording.series(stem)
    return float(values[times <= duration_s + 1e-9, 0].max())


@dataclass(frozen=True)
class PortChewing:
    """A port of the whole model driven by a chewing recording's excitations: times (s) and
    displacements from ICP (mm, ArtiSynth's frame) of the tracked markers, and the run's forces."""

    times_s: np.ndarray
    displacements_mm: dict[str, np.ndarray]
    forces: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)


def recording_controls(model: JawModel, name: str, duration_s: float, step_s: float = 1e-3):
    """Recording ``name``'s excitations (sides as :data:`SIDES_EXCHANGED`) sampled every ``step_s`` up to
    ``duration_s``, as the :class:`~jawport.porting.formats.controls.Controls` ``--controls`` reads."""
    from jawport.porting.formats.controls import Controls

    excitations = probe_excitations(chewing_folder(name) / CHEWING_ART[name], model)
    if SIDES_EXCHANGED[name]:
        excitations = excitations.with_sides_exchanged()
    times = np.arange(0.0, duration_s + step_s / 2, step_s)
    return Controls(chewing_folder(name) / CHEWING_ART[name], times, tuple(excitations.names), excitations.at(times), 1)


def dart_chewing(port, model: JawModel, name: str, duration_s: float, step_s: float | None = None) -> PortChewing:
    """Run a whole-model conversion's DART port (a
    :class:`~jawport.porting.engines.dart_whole.WholeDartPort`, ``jawport.load_dart_model`` of the
    conversion) under recording ``name``'s excitations, sampled every 1 ms."""
    from jawport.porting.engines.dart_whole import DEFAULT_STEP_S, simulate_whole_dart

    run = simulate_whole_dart(port, {}, duration_s, step_s or DEFAULT_STEP_S, report_step_s=1e-3,
                              markers=tuple(RECORDED_POINTS), controls=recording_controls(model, name, duration_s))
    return PortChewing(run.times_s[1:], {m: frames.point_from_si(track[1:]) - frames.point_from_si(track[0])
                                         for m, track in run.markers_m.items()}, dict(run.forces))


def opensim_chewing(osim_path: Path, model: JawModel, name: str, duration_s: float, step_s: float = 1e-3,
                    accuracy: float = 1e-4) -> PortChewing:
    """Run ``osim_path`` (a whole-model conversion's ``.osim``) under recording ``name``'s excitations
    (sides as :data:`SIDES_EXCHANGED`), each muscle's control a piecewise-linear function of them at
    ``step_s``; samples every ``step_s``."""
    from jawport.porting.engines.opensim import opensim_module

    osim = opensim_module()
    excitations = probe_excitations(chewing_folder(name) / CHEWING_ART[name], model)
    if SIDES_EXCHANGED[name]:
        excitations = excitations.with_sides_exchanged()
    times = np.arange(0.0, duration_s + step_s / 2, step_s)
    values = excitations.at(times)
    loaded = osim.Model(str(osim_path))
    controller = osim.PrescribedController()
    for k, muscle in enumerate(excitations.names):
        controller.addActuator(loaded.getMuscles().get(muscle))
        function = osim.PiecewiseLinearFunction()
        for t, v in zip(times, values[:, k]):
            function.addPoint(float(t), float(v))
        controller.prescribeControlForActuator(muscle, function)
    loaded.addController(controller)
    state = loaded.initSystem()
    markers = {m: loaded.getMarkerSet().get(m) for m in RECORDED_POINTS}
    start = {m: frames.point_from_si(marker.getLocationInGround(state).to_numpy()) for m, marker in markers.items()}
    manager = osim.Manager(loaded)
    manager.setIntegratorAccuracy(accuracy)
    manager.initialize(state)
    tracks: dict[str, list[np.ndarray]] = {m: [] for m in markers}
    for t in times[1:]:
        state = manager.integrate(float(t))
        loaded.realizePosition(state)
        for m, marker in markers.items():
            tracks[m].append(frames.point_from_si(marker.getLocationInGround(state).to_numpy()) - start[m])
    return PortChewing(times[1:], {m: np.array(v) for m, v in tracks.items()})


def track_difference(times_a, track_a, times_b, track_b) -> PointError:
    """RMSE and maximum (mm) of the distance between two tracks on the first one's times within both."""
    keep = times_a <= times_b[-1] + 1e-9
    other = np.array([np.interp(times_a[keep], times_b, track_b[:, k]) for k in range(3)]).T
    distance = np.linalg.norm(track_a[keep] - other, axis=1)
    return PointError(float(np.sqrt(np.mean(distance**2))), float(distance.max()))
