"""Forward simulation of a converted jaw on one engine, from a model file or a conversion folder
(the engines' registry, :mod:`jawport.engines`, calls these).

``model_file`` finds the engine's file: an ``.osim`` for OpenSim, a ``.skel`` for DART, an MJCF
``.xml`` for MuJoCo, given
directly or as the one named by a conversion folder's manifest (or the one such file in a
folder). Each engine's run starts from ICP at rest; the DART
engine realises whichever TMJ the ``.skel`` holds (two-DOF or saloon door). The ``replica``
engine runs the original model, not a port: the replica of the ArtiSynth configuration a
conversion folder's manifest records (or of an ArtiSynth model folder, ``jawmodel``), by
default stepped as ArtiSynth steps it where the replica can (``jawdemo``: BackwardEuler at 1 ms).
External loads (an OpenSim ExternalLoads XML, :func:`external_loads_for`) go to OpenSim as its
own ``ExternalLoads``, to the two-DOF DART port as generalised forces and to the replica as a
force on the lower incisor, and to MuJoCo through ``mj_applyFT``; their data must cover the
simulated time.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from jawport.ground.errors import ConversionError, ModelError, SolverError
from jawport.joints.kinds import visit
from jawport.joints.saloon import LATERAL
from jawport.joints.two_dof import OPENING, PROTRUSION
from jawport.models.types import INCISOR, JAW_BODY, TRACKED_MARKERS
from jawport.porting.conversion import is_conversion, is_whole_model_conversion, read_conversion, whole_model_of
from jawport.porting.formats.external_loads import ExternalLoads, read_external_loads

MODEL_SUFFIX = {"opensim": ".osim", "dart": ".skel", "mujoco": ".xml"}
# The port engines that run the whole jaw-and-hyoid model (its .osim, its .skel).
WHOLE_MODEL_ENGINES = ("opensim", "dart")
TMJ_COORDINATES = (OPENING, PROTRUSION, LATERAL)
DEFAULT_REPORT_STEP_S = 0.005


class EngineRun(Protocol):
    """What every engine's run has (SI, OpenSim's frame): sample times, marker tracks, TMJ coordinates
    and ``forces.sto``'s columns."""

    @property
    def times_s(self) -> np.ndarray: ...
    @property
    def markers_m(self) -> Mapping[str, np.ndarray]: ...
    @property
    def coordinates(self) -> Mapping[str, np.ndarray]: ...
    @property
    def forces(self) -> Mapping[str, np.ndarray]: ...


def model_file(path: Path, engine: str) -> Path:
    """The model file for ``engine``: ``path`` itself, the conversion's, or the one such file in ``path``."""
    suffix = MODEL_SUFFIX[engine]
    path = Path(path)
    if path.is_dir() and is_whole_model_conversion(path):
        return _whole_model_file(path, engine)
    if path.is_dir():
        if is_conversion(path):
            return _conversion_model(read_conversion(path), engine)
        found = sorted(path.glob(f"*{suffix}"))
        if len(found) != 1:
            raise ConversionError(f"expected one {suffix} file in the folder, found {len(found)}", path)
        return found[0]
    if not path.is_file():
        raise ConversionError("no such model file or folder", path)
    if path.suffix != suffix:
        raise ConversionError(f"engine {engine} needs a {suffix} model, got {path.suffix or 'no suffix'}", path)
    return path


def _whole_model_file(folder: Path, engine: str) -> Path:
    """The whole-model conversion's ``.osim`` or ``.skel``; the other engines are refused, naming what
    they lack (:func:`~jawport.porting.conversion.read_conversion`'s refusal)."""
    from jawport.porting.conversion import whole_conversion_files

    if engine not in WHOLE_MODEL_ENGINES:
        read_conversion(folder)
    osim, skel = whole_conversion_files(folder)
    return osim if engine == "opensim" else skel


def _conversion_model(conversion, engine: str) -> Path:
    if engine == "mujoco":
        if conversion.mjcf is None:
            reason = conversion.manifest.get("mjcf", {}).get("reason", "converted before jawport wrote MJCF")
            raise ConversionError(f"the conversion has no MuJoCo model: {reason}", conversion.folder)
        return conversion.mjcf
    return conversion.osim if engine == "opensim" else conversion.skel


@dataclass(frozen=True)
class ReplicaRun:
    """A replica run as the engines' runs are: SI, OpenSim frame; no TMJ coordinates."""

    times_s: np.ndarray
    markers_m: dict
    coordinates: dict
    stepping: str
    configuration: str
    forces: dict = field(default_factory=dict)


def replica_model(path: Path | None):
    """The neutral model a conversion folder was made from, in the configuration its manifest
    records, or an ArtiSynth model folder's (default: the embedded model) as ``jawmodel``."""
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model

    if path is not None and Path(path).is_dir() and is_conversion(path):
        whole = whole_model_of(path)
        if whole is not None:
            return whole
        manifest = read_conversion(path).manifest
        folder = Path(manifest.get("options", {}).get("model_dir") or hannam2008_folder())
        return read_artisynth_model(folder).configured(manifest.get("artisynth", "jawmodel"))
    folder = hannam2008_folder() if path is None else Path(path)
    if not folder.is_dir():
        raise ConversionError("the replica needs a conversion folder or an ArtiSynth model folder", folder)
    return read_artisynth_model(folder)


def neutral_model_of(path: Path | None):
    """The neutral model behind ``path``: a conversion folder's (its configuration), an ArtiSynth
    model folder's, else (a model file, a folder holding one) the embedded model."""
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import ModelFiles, read_artisynth_model

    artisynth = path is not None and ModelFiles.in_folder(Path(path)).muscle_info.is_file()
    if path is not None and Path(path).is_dir() and (is_conversion(path) or artisynth):
        return replica_model(path)
    return read_artisynth_model(hannam2008_folder())


def simulate_replica_of(path: Path | None, excitations: Mapping[str, float], duration_s: float,
                        report_step_s: float = DEFAULT_REPORT_STEP_S, stepping: str | None = None,
                        incisor_load_n=None, controls=None) -> ReplicaRun:
    """The replica of :func:`replica_model` (``stepping`` ``artisynth`` or ``converged``; default:
    ArtiSynth's own where the replica has it); ``incisor_load_n(t)`` in N, ArtiSynth axes; ``controls``
    (a :class:`~jawport.porting.formats.controls.Controls`) in place of constant excitations."""
    from jawport.models import frames
    from jawport.porting.engines.artisynth_replica import replica_stepping, simulate_replica

    model = replica_model(path)
    if model.artisynth.larynx is not None:
        return _simulate_whole_replica(model, excitations, duration_s, report_step_s, stepping, incisor_load_n,
                                       controls)
    stepping = replica_stepping(model, stepping)
    run = simulate_replica(model, excitations, duration_s, incisor_load_n, stepping, record_every_s=report_step_s,
                           controls=controls)
    markers = {name: frames.point_to_si(track) for name, track in run.trajectories_mm.items()}
    names = [m.name for m in model.muscles]
    if controls is None:
        excitation = np.tile([float(excitations.get(name, 0.0)) for name in names], (len(run.times_s), 1))
    else:
        at = controls.schedule(names)
        excitation = np.array([at(float(t)) for t in run.times_s]).reshape(len(run.times_s), len(names))
    forces = {**replica_muscle_forces(model, excitation, run.times_s, run.length_history_mm),
              **replica_surface_forces(run)}
    return ReplicaRun(run.times_s, markers, {}, stepping, model.artisynth.name, forces)


# The point a replica surface holds -> the forces.sto column prefix of its force on the jaw.
REPLICA_FORCE_PREFIXES = {"ltmj": "tmj_left_force", "rtmj": "tmj_right_force",
                          "lbite": "bite_lbite_force", "rbite": "bite_rbite_force"}


def replica_surface_forces(run) -> dict:
    """``forces.sto``'s TMJ and bite columns of a replica run that records its surfaces' forces: at
    each condyle the sum of its surfaces' (articular surface or plane, posterior and lateral walls),
    at each bite point its bite plane's."""
    from jawport.porting.ported.forces import vector_columns

    totals: dict[str, np.ndarray] = {}
    for name, force in run.surface_forces_n.items():
        prefix = REPLICA_FORCE_PREFIXES[run.surface_points[name]]
        totals[prefix] = totals.get(prefix, 0.0) + force
    return {column: values for prefix in REPLICA_FORCE_PREFIXES.values() if prefix in totals
            for column, values in vector_columns(prefix, totals[prefix]).items()}


def _simulate_whole_replica(model, excitations: Mapping[str, float], duration_s: float, report_step_s: float,
                            stepping: str | None, incisor_load_n, controls=None) -> ReplicaRun:
    """The jaw-and-hyoid replica (ArtiSynth's SymplecticEuler at its 0.1 ms step) under constant
    excitations or ``controls``: the tracked markers (``hyoidRef`` included), the muscle tensions and
    each active bolus's force (``bolus_<name>_force``, N)."""
    from jawport.models import frames
    from jawport.porting.engines.larynx_replica import LarynxReplicaSettings, simulate_larynx
    from jawport.porting.ported.forces import bolus_column, muscle_columns

    if stepping not in (None, "artisynth"):
        raise ModelError(f"the {model.artisynth.name} replica steps as ArtiSynth does (--stepping artisynth)")
    if incisor_load_n is not None:
        raise ModelError(f"the {model.artisynth.name} replica takes no external loads")
    settings = LarynxReplicaSettings()
    settings = LarynxReplicaSettings(record_every=max(1, int(round(report_step_s / settings.time_step_s))))
    vector = np.array([float(excitations.get(m.name, 0.0)) for m in model.muscles])
    excitation_at = (lambda _t: vector) if controls is None else controls.schedule([m.name for m in model.muscles])
    run = simulate_larynx(model, excitation_at, duration_s, settings)
    markers = {name: frames.point_to_si(np.asarray(model.marker(name).position_mm) + track)
               for name, track in run.displacements_mm.items()}
    names = list(run.muscle_tension_n)
    forces = muscle_columns(names, np.column_stack([run.muscle_tension_n[n] for n in names]),
                            np.array([excitation_at(float(t)) for t in run.times_s]))
    forces.update({bolus_column(name): values for name, values in run.bolus_force_n.items()})
    return ReplicaRun(run.times_s, markers, {}, "artisynth", model.artisynth.name, forces)


def replica_muscle_forces(model, excitation: np.ndarray, times_s, lengths_mm) -> dict:
    """``forces.sto``'s muscle columns of a replica run: the Peck tension at each sampled length and
    lengthening speed (central differences of the samples) under the sampled excitations (samples,
    muscles); ArtiSynth's muscles take the excitation as their activation (no activation dynamics)
    and have no fibre length."""
    from jawport.muscles.peck import peck_force_n
    from jawport.porting.ported.forces import muscle_columns

    names = [m.name for m in model.muscles]
    lengths = np.asarray(lengths_mm, dtype=float)
    speeds = np.gradient(lengths, np.asarray(times_s, dtype=float), axis=0) if len(lengths) > 1 else 0 * lengths
    excitation = np.asarray(excitation, dtype=float)
    tensions = peck_force_n(lengths, speeds, excitation, [m.peck for m in model.muscles])
    return muscle_columns(names, tensions, excitation)


def controls_for(path: Path | None, excitations: Mapping[str, float]):
    """The :class:`~jawport.porting.formats.controls.Controls` of ``path`` (None without one); given with
    constant excitations too, refused: a run takes its excitations from one place."""
    if path is None:
        return None
    if excitations:
        raise ModelError("give the excitations either as --excite (constant) or in --controls (a file), not both")
    from jawport.porting.formats.controls import read_controls

    return read_controls(Path(path))


def external_loads_for(path: Path, duration_s: float) -> ExternalLoads:
    """The ExternalLoads of ``path``, refused when its data do not cover [0, duration] (OpenSim
    would continue the data linearly beyond their rows)."""
    loads = read_external_loads(path)
    times = loads.times_s
    if len(times) == 0 or times[0] > 0.0 or times[-1] < duration_s - 1e-12:
        span = "no rows" if len(times) == 0 else f"{times[0]:g} s to {times[-1]:g} s"
        raise ConversionError(f"the external loads' data cover {span}; the simulation needs 0 s to "
                              f"{duration_s:g} s", path)
    return loads


def incisor_load_of(loads: ExternalLoads, tolerance_m: float = 1e-6):
    """The replica's incisor load ``f(t)`` (N, ArtiSynth axes) of external loads that push on the
    jaw at its lower-incisor point only (what ``jawport artisynth-probe --force-on lowerincisor``
    writes); other loads are refused with one line."""
    from jawport.models import frames
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model

    incisor_m = frames.point_to_si(read_artisynth_model(hannam2008_folder()).marker(INCISOR).position_mm)
    _, point = loads.force_on(JAW_BODY, float(loads.times_s[0]))
    if np.linalg.norm(np.asarray(point) - incisor_m) > tolerance_m:
        raise ModelError(f"the replica takes external loads at the lower incisor ({INCISOR}) only; this one "
                         f"acts at {np.round(1e3 * np.asarray(point), 3).tolist()} mm")
    return lambda time_s: frames.force_from_si(loads.force_on(JAW_BODY, time_s)[0]) * frames.MN_TO_N


class DartModel(Protocol):
    """What both DART ports (two-DOF, saloon door) are to a user: a dartpy skeleton with jawport's
    muscles, TMJ map and laws beside it."""

    @property
    def skeleton(self) -> Any: ...


def load_dart_model(path: Path) -> DartModel:
    """A ``.skel`` (or a conversion folder's) in DART with its muscles, TMJ map and force laws.

    DART's own ``SkelParser`` reads the skeleton; the muscles, the TMJ's coordinate mapping, its
    laws and the jaw damping come from the file's ``<jawport>`` element. Returns a
    :class:`~jawport.porting.engines.dart_port.DartPort` (two-DOF TMJ) or a
    :class:`~jawport.porting.engines.dart_saloon.DartSaloon` (saloon door), or for the whole model's
    conversion a :class:`~jawport.porting.engines.dart_whole.WholeDartPort` (its force elements from the
    model the conversion was made from); its ``skeleton`` is the dartpy skeleton.
    """
    from jawport.porting.formats.skel import read_port_spec

    path = model_file(path, "dart")
    whole = _whole_skel_conversion(path)
    if whole is not None:
        return whole_dart_port(whole)
    return visit(read_port_spec(path).tmj, _DartFile(path))


@dataclass(frozen=True)
class _DartFile:
    """The DART port of a ``.skel`` for its TMJ (the TMJ visitor of :mod:`jawport.joints.kinds`)."""

    path: Path

    def two_dof(self, tmj):
        from jawport.porting.engines.dart_port import DartPort

        return DartPort.from_skel(self.path)

    def saloon(self, tmj):
        from jawport.porting.engines.dart_saloon import DartSaloon

        return DartSaloon.from_skel(self.path)


@dataclass(frozen=True)
class _DartFileRun:
    """A run of a ``.skel``'s DART port for its TMJ: the two-DOF port takes external loads, the
    saloon door refuses them."""

    path: Path
    excitations: Any
    duration_s: float
    options: dict[str, Any]
    loads: Any

    def two_dof(self, tmj):
        from jawport.porting.engines.dart_port import simulate_dart_port

        return simulate_dart_port(_DartFile(self.path).two_dof(tmj), self.excitations, self.duration_s,
                                  external_loads=self.loads, **self.options)

    def saloon(self, tmj):
        from jawport.porting.engines.dart_saloon import simulate_dart_saloon

        model = _DartFile(self.path).saloon(tmj)
        if self.loads is not None:
            raise ModelError("external loads are applied by the two-DOF DART port only, not by the saloon-door one")
        return simulate_dart_saloon(model, self.excitations, self.duration_s, **self.options)


def simulate_dart_file(path: Path, excitations, duration_s: float, report_step_s: float, loads=None, controls=None,
                   step_s: float | None = None):
    from jawport.porting.formats.skel import read_port_spec

    path = model_file(path, "dart")
    whole = _whole_skel_conversion(path)
    if whole is not None:
        return _simulate_whole_dart(whole, excitations, duration_s, report_step_s, loads, controls, step_s)
    options: dict[str, Any] = {"report_step_s": report_step_s, "markers": TRACKED_MARKERS, "controls": controls}
    if step_s is not None:
        options["step_s"] = step_s
    return visit(read_port_spec(path).tmj, _DartFileRun(path, excitations, duration_s, options, loads))


def _whole_skel_conversion(skel: Path) -> Path | None:
    """The whole-model conversion folder whose ``.skel`` this is (the one its manifest names), or None."""
    from jawport.porting.conversion import whole_conversion_files

    folder = Path(skel).resolve().parent
    if not is_whole_model_conversion(folder):
        return None
    return folder if whole_conversion_files(folder)[1].resolve() == Path(skel).resolve() else None


def whole_dart_port(folder: Path):
    """The whole model's DART port (:class:`~jawport.porting.engines.dart_whole.WholeDartPort`) of a
    whole-model conversion folder: its ``.skel`` and its model's muscles as the conversion ported them
    (:func:`~jawport.porting.conversion.recorded_whole_port`)."""
    from jawport.porting.conversion import recorded_whole_port, whole_conversion_files
    from jawport.porting.engines.dart_whole import WholeDartPort

    return WholeDartPort.of(recorded_whole_port(folder), whole_conversion_files(folder)[1])


def _simulate_whole_dart(folder: Path, excitations, duration_s: float, report_step_s: float, loads, controls,
                         step_s: float | None):
    from jawport.models.types import WRITTEN_MARKERS
    from jawport.porting.engines.dart_whole import DEFAULT_STEP_S, simulate_whole_dart

    if loads is not None:
        raise ModelError("external loads are applied by the jaw-only DART ports, not by the whole model's")
    return simulate_whole_dart(whole_dart_port(folder), excitations, duration_s, step_s or DEFAULT_STEP_S,
                               report_step_s, WRITTEN_MARKERS, controls)


def simulate_mujoco_file(path: Path, excitations, duration_s: float, report_step_s: float, loads=None, controls=None):
    from jawport.porting.engines.mujoco import MujocoPort, external_load_function, simulate_mujoco

    port = MujocoPort.from_mjcf(path)
    return simulate_mujoco(port, excitations, duration_s, report_step_s, TRACKED_MARKERS,
                           None if loads is None else external_load_function(loads), controls=controls)


# How far past the TMJ's limits (opening rad, protrusion m) or from its start (incisor, m) a run may go
# before it is taken for one that left the model's range (an overwhelming load, a diverging step).
OPENING_MARGIN_RAD = math.radians(10.0)
PROTRUSION_MARGIN_M = 5e-3
INCISOR_REACH_M = 0.1
# A run whose lower incisor reverses its way by more than RATTLE_M in each of two successive report
# intervals, RATTLE_REVERSALS times or more, rattles: its step is too large for the stiffness it meets
# (a fixed-step engine against the bite contact). Runs that settle reverse twice at most.
RATTLE_M = 1e-3
RATTLE_REVERSALS = 4


def check_plausible(run, engine: str) -> None:
    """Refuse a run that went non-finite or left the model's range: a coordinate past the TMJ's soft
    limits by more than the margins, or the lower incisor farther than :data:`INCISOR_REACH_M` from
    where it began. A SolverError (exit 3) naming the first time it happened and the engine."""
    import dataclasses

    from jawport.joints.two_dof import CoordinateForceLaw, TwoDofTmj
    from jawport.models.frames import MM_TO_M

    laws = {f.name: f.default for f in dataclasses.fields(TwoDofTmj)}  # the port's laws, as every engine has them
    opening, protrusion = laws["opening_law"], laws["protrusion_law"]
    assert isinstance(opening, CoordinateForceLaw) and isinstance(protrusion, CoordinateForceLaw)
    ranges = {OPENING: (opening.lower - OPENING_MARGIN_RAD, opening.upper + OPENING_MARGIN_RAD),
              PROTRUSION: (protrusion.lower * MM_TO_M - PROTRUSION_MARGIN_M,
                           protrusion.upper * MM_TO_M + PROTRUSION_MARGIN_M)}
    times = np.asarray(run.times_s, dtype=float)
    found = []
    for name, (low, high) in ranges.items():
        values = np.asarray(run.coordinates.get(name, ()), dtype=float)
        bad = np.flatnonzero(~np.isfinite(values) | (values < low) | (values > high))
        if len(bad):
            found.append((times[bad[0]], f"{name} {values[bad[0]]:.4g} outside [{low:.4g}, {high:.4g}] "
                                          "(the TMJ's limits with a margin)"))
    incisor = np.asarray(run.markers_m.get(INCISOR, np.zeros((0, 3))), dtype=float)
    found += _incisor_out_of_reach(times, incisor)
    _refuse_first(found, engine)
    _check_no_rattle(times, incisor, engine)


def check_incisor_path(times_s, incisor_m, engine: str) -> None:
    """:func:`check_plausible` of a lower-incisor path alone ((n, 3) m at ``times_s``): finite, within
    :data:`INCISOR_REACH_M` of where it began, not rattling."""
    times, incisor = np.asarray(times_s, dtype=float), np.asarray(incisor_m, dtype=float)
    _refuse_first(_incisor_out_of_reach(times, incisor), engine)
    _check_no_rattle(times, incisor, engine)


def _incisor_out_of_reach(times: np.ndarray, incisor: np.ndarray) -> list:
    if not incisor.size:
        return []
    reach = np.linalg.norm(incisor - incisor[0], axis=1)
    bad = np.flatnonzero(~np.isfinite(reach) | (reach > INCISOR_REACH_M))
    return [(times[bad[0]], f"the lower incisor {reach[bad[0]]:.3g} m from where it began")] if len(bad) else []


def _refuse_first(found: list, engine: str) -> None:
    if found:
        when, what = min(found, key=lambda item: item[0])
        raise SolverError(f"{engine}: the run left the model's range at t = {when:.4g} s ({what}): the loads or "
                          "excitations overwhelm the model, or the step is too large for them")


def rattle_reversals(incisor_m: np.ndarray) -> np.ndarray:
    """Indices of the report samples where the incisor turns back by over RATTLE_M both ways."""
    moves = np.diff(np.asarray(incisor_m, dtype=float), axis=0)
    lengths = np.linalg.norm(moves, axis=1)
    turned = np.einsum("ij,ij->i", moves[1:], moves[:-1]) < 0
    return np.flatnonzero(turned & (lengths[1:] > RATTLE_M) & (lengths[:-1] > RATTLE_M)) + 1


def _check_no_rattle(times: np.ndarray, incisor: np.ndarray, engine: str) -> None:
    reversals: np.ndarray | tuple[int, ...] = rattle_reversals(incisor) if len(incisor) > 2 else ()
    if len(reversals) >= RATTLE_REVERSALS:
        step = STEP_ADVICE.get(engine, "a smaller step")
        raise SolverError(f"{engine}: the run rattles from t = {times[reversals[0]]:.4g} s (the lower incisor turns "
                          f"back by over {RATTLE_M * 1e3:g} mm {len(reversals)} times): the step is too large for "
                          f"the stiffness it meets; {step}")


# What a user changes when a run's step is too large, by engine.
STEP_ADVICE = {"dart": "pass simulate --step S with a smaller S (e.g. 0.001)",
               "fmu": "build the FMU with a smaller fmu build --internal-step",
               "mujoco": "lower the MJCF's <option timestep>", "opensim": "lower the loads",
               "replica": "pass --stepping converged"}


def tmj_coordinates(run) -> dict:
    """The TMJ coordinates a run holds (opening, protrusion and, with a saloon door, lateral)."""
    return {name: run.coordinates[name] for name in TMJ_COORDINATES if name in run.coordinates}
