"""Forward simulation of an OpenSim jaw model under constant muscle excitations.

Usage::

    from jawport.porting.engines.opensim import simulate_constant_excitations
    run = simulate_constant_excitations("out/hannam2008.osim", {"lip": 1.0, "rip": 1.0}, 0.5)
    run.times_s                      # (n,) s, from 0 to the duration
    run.markers_m["lowerincisor"]    # (n, 3) m, ground frame (x anterior, y up, z right)
    run.coordinates["tmj_opening"]   # (n,) rad; translational coordinates in m

    load = MarkerLoad("lowerincisor", (0.0, 4.5, 10.0), ((0, 0, 0), (0, -5.0, 0), (0, 0, 0)))
    run = simulate_constant_excitations(path, {}, 10.0, load=load)

Every muscle of the model is driven by one ``PrescribedController`` with a constant
excitation: the value given for its name, 0 for the muscles not named. The model starts at
its default pose (ICP for jawport's models) with muscle activations at their defaults and
is integrated by OpenSim's default error-controlled integrator (Runge-Kutta-Merson) to the
stated accuracy; states are sampled every ``report_step_s``.

An optional :class:`MarkerLoad` adds an external force at a marker's point: an OpenSim
``PrescribedForce`` on the marker's parent frame with the point fixed in that frame
(``pointIsGlobal`` false) and the force in ground (``forceIsGlobal`` true), each force
component a ``PiecewiseLinearFunction`` of time through the load's samples. OpenSim's
piecewise-linear function continues its end segments linearly, so a flat segment is appended
after the last sample (and before the first): the load is held at its end values.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tempfile
import time as pytime
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from jawport.ground.budget import WallTimeBudget
from jawport.ground.errors import ConversionError, ModelError, SolverError
from jawport.ground.terminal import report_progress
from jawport.models.excitations import excitation_values
from jawport.models.types import TRACKED_MARKERS
from jawport.porting.ported.forces import (
    bolus_column,
    muscle_columns,
    split_between_condyles,
    tmj_columns,
    vector_columns,
)

if TYPE_CHECKING:
    from jawport.porting.formats.external_loads import ExternalLoads

DEFAULT_MARKERS = TRACKED_MARKERS
DEFAULT_ACCURACY = 1e-6
DEFAULT_REPORT_STEP_S = 0.005
LOAD_NAME = "marker_load"
LOAD_HOLD_S = 1.0
OPENSIM_LOG_VARIABLE = "JAWPORT_OPENSIM_LOG"
DEFAULT_OPENSIM_LOG = "warn"
OPENSIM_DEFAULT_LEVEL = "info"


@dataclass(frozen=True)
class MarkerLoad:
    """A force on a marker's point, linear in time between samples, held after the last.

    ``times_s`` strictly increasing; ``forces_n`` one (x, y, z) force per time, in N in the
    OpenSim ground frame (x anterior, y up, z right).
    """

    marker: str
    times_s: tuple[float, ...]
    forces_n: tuple[tuple[float, float, float], ...]

    def __post_init__(self) -> None:
        times = np.asarray(self.times_s, dtype=float)
        forces = np.asarray(self.forces_n, dtype=float)
        if times.ndim != 1 or len(times) < 1 or forces.shape != (len(times), 3):
            raise ModelError(f"a marker load needs one (x, y, z) force per time, got {len(times)} "
                             f"times and forces of shape {forces.shape}")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(forces))):
            raise ModelError("marker load times and forces must be finite")
        if np.any(np.diff(times) <= 0):
            raise ModelError("marker load times must be strictly increasing")

    def force_at_n(self, time_s: float) -> np.ndarray:
        """The load at ``time_s`` (linear between samples, held outside them)."""
        forces = np.asarray(self.forces_n, dtype=float)
        return np.array([np.interp(time_s, self.times_s, forces[:, k]) for k in range(3)])


@dataclass(frozen=True)
class ForwardRun:
    """Sampled results of one forward simulation, SI units, OpenSim ground frame."""

    times_s: np.ndarray
    markers_m: Mapping[str, np.ndarray]
    coordinates: Mapping[str, np.ndarray]
    accuracy: float
    forces: Mapping[str, np.ndarray] = field(default_factory=dict)
    states: object = None  # OpenSim's TimeSeriesTable of the run's states (Manager.getStatesTable)

    def marker_displacement_m(self, name: str) -> np.ndarray:
        """(n, 3) displacement of a marker from its position at t = 0."""
        track = self.markers_m[name]
        return track - track[0]


def opensim_module():
    """The ``opensim`` module, its logger quiet: warnings only, on the terminal only.

    OpenSim logs every model load and integration at info level, to the terminal and to
    ``opensim.log`` in the working folder. Every call removes the file sink (whoever imported
    OpenSim first); the level is set to warnings while it is still OpenSim's default (info) or
    to what ``$JAWPORT_OPENSIM_LOG`` names (``jawport --verbose`` sets ``info``). A caller that
    wants another level sets ``opensim.Logger`` itself.
    """
    import opensim

    opensim.Logger.removeFileSink()
    wanted = os.environ.get(OPENSIM_LOG_VARIABLE, "").strip()
    if wanted or opensim.Logger.getLevelString().lower() == OPENSIM_DEFAULT_LEVEL:
        opensim.Logger.setLevelString(quiet_log_level())
    return opensim


def quiet_log_level() -> str:
    """OpenSim's logger level for jawport: warnings, unless ``$JAWPORT_OPENSIM_LOG`` names another."""
    return os.environ.get(OPENSIM_LOG_VARIABLE, "").strip() or DEFAULT_OPENSIM_LOG


def simulate_constant_excitations(osim_path: Path, excitations: Mapping[str, float], duration_s: float,
                                  accuracy: float = DEFAULT_ACCURACY,
                                  report_step_s: float = DEFAULT_REPORT_STEP_S,
                                  markers: Sequence[str] = DEFAULT_MARKERS,
                                  load: MarkerLoad | None = None,
                                  external_loads=None, controls=None) -> ForwardRun:
    """Integrate the model at ``osim_path`` for ``duration_s`` seconds; see the module docstring.

    ``external_loads``: an OpenSim ExternalLoads XML (or jawport's record read from one), added
    to the model as OpenSim's own ``ExternalLoads``
    (:mod:`~jawport.porting.engines.opensim_external_loads`). ``controls`` (a
    :class:`~jawport.porting.formats.controls.Controls`, in place of ``excitations``): OpenSim's own
    ``PrescribedController`` reads them as its ``controls_file`` (linear between rows, held beyond
    them); the muscles the file does not name get a constant 0.
    """
    opensim = opensim_module()

    _check_request(duration_s, accuracy, report_step_s)
    model = load_model(opensim, osim_path)
    with tempfile.TemporaryDirectory(prefix="jawport-controls-") as scratch:
        if controls is None:
            _add_constant_controller(opensim, model, excitations)
        else:
            _add_controls_file(opensim, model, controls, Path(scratch))
        if load is not None:
            model.addForce(marker_load_force(opensim, model, load))
        if external_loads is not None:
            from jawport.porting.engines.opensim_external_loads import add_external_loads

            add_external_loads(opensim, model, external_loads)
        try:
            state = model.initSystem()
        except RuntimeError as error:
            raise ModelError(f"OpenSim cannot initialise the model {osim_path}: {_first_line(error)}") from None
    marker_objects = _markers(model, markers)
    coordinates = [model.getCoordinateSet().get(k) for k in range(model.getCoordinateSet().getSize())]
    reporter = OpenSimForces.of(model, external_loads)
    manager = opensim.Manager(model)
    manager.setIntegratorAccuracy(accuracy)
    state.setTime(0.0)
    manager.initialize(state)
    times = _report_times(duration_s, report_step_s)
    samples = [_sample(model, state, marker_objects, coordinates, reporter)]
    budget, pace = WallTimeBudget("OpenSim"), IntegrationPace()
    for start, time in zip(times[:-1], times[1:]):
        state = _integrate_to(manager, float(start), float(time), budget, pace)
        samples.append(_sample(model, state, marker_objects, coordinates, reporter))
        report_progress(float(time), duration_s)
    run = _forward_run(times, samples, markers, [c.getName() for c in coordinates], accuracy, reporter)
    return dataclasses.replace(run, states=manager.getStatesTable())


class IntegrationPace:
    """How many ``integrate`` calls a report interval takes: OpenSim holds Python's interpreter while
    it integrates, so a signal (Ctrl-C, SIGTERM) is handled, and the budget checked, only between
    calls. The first interval starts in :data:`FIRST_PARTS`; a call longer than :data:`CALL_S` (wall
    time) makes the next ones that much shorter, a call ten times quicker makes them longer again,
    down to one call an interval. The extra stops move a run by under 1e-9 m."""

    FIRST_PARTS = 1000
    CALL_S = 0.1
    MOST_PARTS = 100_000

    def __init__(self):
        self.parts = self.FIRST_PARTS

    def took(self, seconds: float) -> None:
        if seconds > self.CALL_S:
            self.parts = min(self.MOST_PARTS, self.parts * math.ceil(seconds / self.CALL_S))
        elif seconds < self.CALL_S / 10:
            self.parts = max(1, self.parts // 10)


def _integrate_to(manager, start_s: float, end_s: float, budget: WallTimeBudget, pace: IntegrationPace):
    """Integrate from ``start_s`` to ``end_s`` in the calls ``pace`` sets; the state reached."""
    reached = start_s
    while reached < end_s:
        target = end_s if pace.parts == 1 else min(end_s, reached + (end_s - start_s) / pace.parts)
        began = pytime.perf_counter()
        try:
            state = manager.integrate(float(target))
        except RuntimeError as error:
            raise SolverError(f"OpenSim integration failed at t = {target:g} s: {_first_line(error)}") from None
        pace.took(pytime.perf_counter() - began)
        budget.check(float(target))
        reached = target if target < end_s - 1e-12 * max(1.0, abs(end_s)) else end_s
    return state


def load_model(opensim, osim_path: Path):
    """``opensim.Model(osim_path)`` after :func:`~jawport.porting.formats.osim_read.read_osim_outline` has
    checked it line by line; a file OpenSim cannot read is a :class:`ConversionError`."""
    from jawport.porting.formats.osim_read import read_osim_outline

    read_osim_outline(osim_path)
    working = os.getcwd()
    try:
        return opensim.Model(str(osim_path))
    except RuntimeError as error:
        raise ConversionError(f"OpenSim cannot read the model: {_first_line(error)}", osim_path) from None
    finally:
        os.chdir(working)  # OpenSim reads a model from its folder and stays there when the reading throws


def _first_line(error: BaseException) -> str:
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return lines[0] if lines else type(error).__name__


def _check_request(duration_s: float, accuracy: float, report_step_s: float) -> None:
    if not 0 < duration_s < math.inf:
        raise ModelError(f"simulation duration must be a positive finite number of seconds, got {duration_s}")
    if not 0 < accuracy < 1:
        raise ModelError(f"integrator accuracy must be in (0, 1), got {accuracy}")
    if not 0 < report_step_s <= duration_s:
        raise ModelError(f"report step must be in (0, duration], got {report_step_s}")


def _muscle_names(model) -> list[str]:
    muscles = model.getMuscles()
    return [muscles.get(k).getName() for k in range(muscles.getSize())]


def _add_controls_file(opensim, model, controls, scratch: Path) -> None:
    """OpenSim's ``PrescribedController`` of the controls (written again, as read, into ``scratch``:
    OpenSim's ``Storage`` wants the header counts and a path it can open), and 0 for the other muscles."""
    from jawport.porting.formats.controls import write_controls

    names = _muscle_names(model)
    controls.schedule(names)  # refuses a column naming no muscle of the model, at the file's line
    copy = write_controls(scratch / "controls.sto", controls.times_s, dict(zip(controls.labels, controls.values.T)))
    controller = opensim.PrescribedController(str(copy), 1)
    controller.setName("controls_file")
    model.addController(controller)
    others = [name for name in names if name not in controls.muscles]
    if others:
        _add_constant_controller(opensim, model, {}, others)


def _add_constant_controller(opensim, model, excitations: Mapping[str, float],
                             names: Sequence[str] | None = None) -> None:
    muscles = model.getMuscles()
    known = _muscle_names(model)
    values = dict(zip(known, excitation_values(known, excitations)))
    controller = opensim.PrescribedController()
    controller.setName("constant_excitations")
    for name in known if names is None else names:
        controller.addActuator(muscles.get(name))
        controller.prescribeControlForActuator(name, opensim.Constant(float(values[name])))
    model.addController(controller)


def marker_load_force(opensim, model, load: MarkerLoad):
    """The ``PrescribedForce`` (not yet added to ``model``) that applies ``load``."""
    marker_set = model.getMarkerSet()
    if not marker_set.contains(load.marker):
        raise ModelError(f"no marker named {load.marker} in the model to load")
    marker = marker_set.get(load.marker)
    force = opensim.PrescribedForce(LOAD_NAME, marker.getParentFrame())
    force.set_pointIsGlobal(False)
    force.set_forceIsGlobal(True)
    location = marker.get_location()
    force.setPointFunctions(*(opensim.Constant(location.get(k)) for k in range(3)))
    force.setForceFunctions(*(_piecewise_linear(opensim, load, k) for k in range(3)))
    return force


def _piecewise_linear(opensim, load: MarkerLoad, component: int):
    function = opensim.PiecewiseLinearFunction()
    values = [float(f[component]) for f in load.forces_n]
    times = [load.times_s[0] - LOAD_HOLD_S, *load.times_s, load.times_s[-1] + LOAD_HOLD_S]
    for time, value in zip(times, values[:1] + values + values[-1:]):
        function.addPoint(float(time), value)
    return function


def _markers(model, names: Sequence[str]) -> list:
    marker_set = model.getMarkerSet()
    missing = [name for name in names if not marker_set.contains(name)]
    if missing:
        raise ModelError(f"no marker named {', '.join(missing)} in the model")
    return [marker_set.get(name) for name in names]


def _report_times(duration_s: float, report_step_s: float) -> np.ndarray:
    count = int(np.ceil(duration_s / report_step_s - 1e-9))
    return np.linspace(0.0, count * report_step_s, count + 1).clip(max=duration_s)


def _sample(model, state, marker_objects, coordinates, reporter: "OpenSimForces") -> tuple[list, list, dict]:
    model.realizePosition(state)
    points = [np.array(m.getLocationInGround(state).to_numpy()) for m in marker_objects]
    values = [c.getValue(state) for c in coordinates]
    return points, values, reporter.sample(state)


def _forward_run(times, samples, marker_names, coordinate_names, accuracy, reporter: "OpenSimForces") -> ForwardRun:
    markers = {name: np.array([s[0][k] for s in samples]) for k, name in enumerate(marker_names)}
    coordinates = {name: np.array([s[1][k] for s in samples]) for k, name in enumerate(coordinate_names)}
    return ForwardRun(np.asarray(times, dtype=float), markers, coordinates, accuracy,
                      reporter.columns([s[2] for s in samples]))


@dataclass(frozen=True, eq=False)
class OpenSimForces:
    """What ``forces.sto`` takes from OpenSim at a sample (:mod:`jawport.porting.ported.forces`): each
    muscle's tendon force, activation and fibre length; the reaction on the jaw of the joint
    ``tmj`` whose child is the jaw (``Joint.calcReactionOnChildExpressedInGround``, what OpenSim's
    JointReaction analysis reports; with a saloon door, the last joint of its chain, which carries
    all of it) split between the condyle markers; the bite contact's force at
    each bite marker; the external loads' force on the jaw."""

    model: Any  # opensim.Model (OpenSim's bindings have no type stubs)
    muscles: tuple
    joint: Any  # opensim.Joint, or None
    condyles: tuple
    bite: tuple
    external_loads: ExternalLoads | None
    boluses: tuple = ()

    @classmethod
    def of(cls, model, external_loads=None) -> "OpenSimForces":
        from jawport.joints.two_dof import JOINT_NAME
        from jawport.models.types import JAW_BODY
        from jawport.porting.formats.opensim_whole import BOLUS_FORCE_PREFIX

        muscles = model.getMuscles()
        joints = model.getJointSet()
        markers = model.getMarkerSet()
        joint = joints.get(JOINT_NAME) if joints.contains(JOINT_NAME) else None
        if joint is not None and joint.getChildFrame().findBaseFrame().getName() != JAW_BODY:
            joint = None
        condyles = tuple(markers.get(n) for n in ("ltmj", "rtmj")) if joint is not None and all(
            markers.contains(n) for n in ("ltmj", "rtmj")) else ()
        forces = model.getForceSet()
        bite = tuple((name, forces.get(f"bite_contact_{name}")) for name in ("lbite", "rbite")
                     if forces.contains(f"bite_contact_{name}"))
        boluses = tuple((forces.get(k).getName().removeprefix(BOLUS_FORCE_PREFIX),
                         opensim_module().ExpressionBasedPointToPointForce.safeDownCast(forces.get(k)))
                        for k in range(forces.getSize()) if forces.get(k).getName().startswith(BOLUS_FORCE_PREFIX))
        return cls(model, tuple(muscles.get(k) for k in range(muscles.getSize())), joint, condyles, bite,
                   external_loads, boluses)

    def sample(self, state) -> dict:
        self.model.realizeAcceleration(state)
        found: dict[str, object]
        found = {"muscles": np.array([[m.getTendonForce(state), m.getActivation(state), m.getFiberLength(state)]
                                      for m in self.muscles]).reshape(-1, 3)}
        if self.condyles:
            reaction = self.joint.calcReactionOnChildExpressedInGround(state)
            points = [c.getLocationInGround(state).to_numpy() for c in self.condyles]
            found["tmj"] = split_between_condyles(reaction.get(1).to_numpy(), reaction.get(0).to_numpy(), *points)
        for name, force in self.bite:
            values = force.getRecordValues(state)
            found[name] = np.array([values.get(k) for k in range(6, 9)])  # the force on the jaw frame (ground)
        if self.external_loads is not None:
            found["external"] = self._external(state)
        for name, force in self.boluses:
            found[bolus_column(name)] = force.getForceMagnitude(state)
        return found

    def _external(self, state) -> np.ndarray:
        from jawport.models.types import JAW_BODY

        body = self.model.getBodySet().get(JAW_BODY)
        rotation = body.getTransformInGround(state).R().asMat33()
        matrix = np.array([[rotation.get(i, j) for j in range(3)] for i in range(3)])
        origin = body.getPositionInGround(state).to_numpy()
        assert self.external_loads is not None
        forces = self.external_loads.point_forces_on(JAW_BODY, state.getTime(), matrix, origin)
        return np.sum([f for f, _ in forces], axis=0) if forces else np.zeros(3)

    def columns(self, samples: list[dict]) -> dict[str, np.ndarray]:
        muscles = np.array([s["muscles"] for s in samples])
        found = muscle_columns([m.getName() for m in self.muscles], muscles[:, :, 0], muscles[:, :, 1],
                               muscles[:, :, 2])
        if self.condyles:
            found.update(tmj_columns([s["tmj"] for s in samples]))
        for name, _ in self.bite:
            found.update(vector_columns(f"bite_{name}_force", [s[name] for s in samples]))
        if self.external_loads is not None:
            found.update(vector_columns("external_force", [s["external"] for s in samples], magnitude=False))
        for name, _ in self.boluses:
            found[bolus_column(name)] = np.array([s[bolus_column(name)] for s in samples])
        return found
