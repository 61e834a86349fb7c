"""The ported jaw simulated with MuJoCo, from the MJCF of ``jawport convert``.

Usage::

    from jawport.porting.engines.mujoco import MujocoPort, simulate_mujoco
    port = MujocoPort.from_mjcf("out/hannam2008.xml")
    run = simulate_mujoco(port, {"lip": 1.0, "rip": 1.0}, duration_s=1.0)
    run.markers_m["lowerincisor"]   # (n, 3) m, x anterior, y up, z right
    run.coordinates["tmj_opening"]  # (n,) rad; "tmj_protrusion" in m

MuJoCo does all of the dynamics: the stock ``mujoco.MjModel`` of the MJCF
(:mod:`jawport.porting.formats.mjcf`: joints, path equality, damping, muscles as tendon actuators
with MuJoCo's activation dynamics) stepped by ``mj_step`` at the model's time step with its
``implicitfast`` integrator. The muscle controls are the excitations (constant); the activations
start at 0, the Millard minimum activation jawport writes. External loads (OpenSim's
ExternalLoads convention, :func:`external_load_function`) are applied before each step with
``mj_applyFT`` at their jaw points, evaluated at the step's middle.
A run whose state turns non-finite, or for which MuJoCo raises a warning (unstable
accelerations, a bad control), stops with a :class:`~jawport.ground.errors.SolverError` naming the time
(exit 3); MuJoCo's warnings are collected rather than printed or logged to ``MUJOCO_LOG.TXT``.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np

from jawport.ground.budget import WallTimeBudget
from jawport.ground.errors import ConversionError, ModelError, SolverError
from jawport.ground.terminal import report_progress
from jawport.joints.two_dof import OPENING, PROTRUSION
from jawport.models.types import JAW_BODY, TRACKED_MARKERS
from jawport.porting.formats.mjcf import BITE_TOOTH_SUFFIX, DAMPING_ACTUATORS, DROP, PASSIVE_SUFFIX
from jawport.porting.ported.forces import (
    millard_fiber_lengths_m,
    muscle_columns,
    split_between_condyles,
    tmj_columns,
    vector_columns,
)

DEFAULT_REPORT_STEP_S = 0.005
COORDINATES = (OPENING, PROTRUSION)


def _mujoco():
    import mujoco

    return mujoco


@contextmanager
def _mujoco_warnings():
    """MuJoCo's warnings collected in a list while the block runs, instead of MuJoCo's default
    (printing them and appending them to ``MUJOCO_LOG.TXT`` in the working folder)."""
    mujoco = _mujoco()
    previous, collected = mujoco.get_mju_user_warning(), []
    mujoco.set_mju_user_warning(lambda message: collected.append(" ".join(str(message).split())))
    try:
        yield collected
    finally:
        mujoco.set_mju_user_warning(previous)


@dataclass(frozen=True, eq=False)
class MujocoPort:
    """A compiled MuJoCo model of the port and the indices the runs read."""

    model: Any  # mujoco.MjModel (MuJoCo's bindings have no type stubs)
    path: Path
    muscle_names: tuple[str, ...]
    muscle_actuators: np.ndarray
    coordinate_addresses: tuple[int, int]
    passive_actuators: np.ndarray
    tendons: np.ndarray
    tmj_dofs: tuple[int, int, int]  # protrusion, drop, opening

    @classmethod
    def from_mjcf(cls, path: Path) -> "MujocoPort":
        """MuJoCo's own compilation of the MJCF (a ConversionError in one line if it refuses it)."""
        mujoco = _mujoco()
        path = Path(path)
        with _mujoco_warnings() as warnings:
            try:
                model = mujoco.MjModel.from_xml_path(str(path))
            except ValueError as error:
                raise ConversionError(f"MuJoCo cannot load the model ({' '.join(str(error).split())})", path) from None
        if warnings:
            raise ConversionError(f"MuJoCo warns about the model ({warnings[0]})", path)
        names = tuple(model.actuator(i).name for i in range(model.nu))
        muscles = tuple(n for n in names if n not in DAMPING_ACTUATORS and not n.endswith(PASSIVE_SUFFIX))
        addresses = cast(tuple[int, int], tuple(int(model.joint(name).qposadr[0]) for name in COORDINATES))
        passive = [names.index(f"{n}{PASSIVE_SUFFIX}") if f"{n}{PASSIVE_SUFFIX}" in names else -1 for n in muscles]
        return cls(model, path, muscles, np.array([names.index(n) for n in muscles], dtype=int), addresses,
                   np.array(passive, dtype=int), np.array([model.tendon(n).id for n in muscles], dtype=int),
                   cast(tuple[int, int, int],
                        tuple(int(model.joint(name).dofadr[0]) for name in (PROTRUSION, DROP, OPENING))))

    @property
    def timestep_s(self) -> float:
        return float(self.model.opt.timestep)

    def site_ids(self, names) -> dict[str, int]:
        ids = {}
        for name in names:
            index = _mujoco().mj_name2id(self.model, _mujoco().mjtObj.mjOBJ_SITE, name)
            if index < 0:
                raise ModelError(f"the MuJoCo model has no marker site {name!r}")
            ids[name] = index
        return ids


@dataclass(frozen=True)
class MujocoRun:
    """Sampled results of one MuJoCo run (SI, OpenSim's frame), like the other engines' runs."""

    times_s: np.ndarray
    markers_m: Mapping[str, np.ndarray]
    coordinates: Mapping[str, np.ndarray]
    activations: np.ndarray
    step_s: float
    forces: Mapping[str, np.ndarray] = dataclasses.field(default_factory=dict)


def excitation_controls(port: MujocoPort, excitations: Mapping[str, float]) -> np.ndarray:
    """The muscle controls in the model's muscle order (excitations in [0, 1], others 0)."""
    from jawport.models.excitations import excitation_values

    return excitation_values(port.muscle_names, excitations)


def _report_steps(duration_s: float, report_step_s: float, timestep_s: float) -> tuple[int, int, float]:
    """Steps per report interval, the number of intervals (the duration rounded to whole report
    steps) and the step: the model's time step, shortened where needed to divide the report step."""
    per_report = max(1, math.ceil(report_step_s / timestep_s - 1e-9))
    intervals = max(1, round(duration_s / report_step_s))
    return per_report, intervals, report_step_s / per_report


def _check_state(mujoco, data, time_s: float, messages: list[str], every_warning: bool = False) -> None:
    """A non-finite state, or MuJoCo's warning of unstable accelerations (after which MuJoCo resets
    the state), ends the run; ``every_warning`` also checks MuJoCo's other warnings (at the end)."""
    kinds = range(len(data.warning)) if every_warning else (int(mujoco.mjtWarning.mjWARN_BADQACC),)
    warned = [mujoco.mjtWarning(k).name for k in kinds if data.warning[k].number > 0]
    if warned or not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
        detail = (messages[0] if messages else ", ".join(warned)) if warned else "a non-finite state"
        raise SolverError(f"MuJoCo run diverged by t = {time_s:.4g} s ({detail}); try a smaller timestep "
                          "in the MJCF's <option>")


def external_load_function(loads):
    """The point forces of OpenSim ExternalLoads on the jaw as ``f(time, rotation, origin)`` ->
    [(force N in ground, point m in the jaw frame)], and its torque as a further entry with no point."""
    from jawport.porting.engines.dart_external_loads import DartExternalLoads

    DartExternalLoads.of(loads)

    def evaluate(time_s: float, rotation: np.ndarray, origin: np.ndarray):
        forces = [(np.asarray(f, float), np.asarray(p, float))
                  for f, p in loads.point_forces_on(JAW_BODY, time_s, rotation, origin)]
        torque = np.asarray(loads.torque_on(JAW_BODY, time_s, rotation), float)
        return forces + ([(torque, None)] if np.any(torque) else [])

    return evaluate


def _apply_loads(mujoco, port: MujocoPort, data, loads, body: int, time_s: float) -> None:
    """``data.qfrc_applied`` of the loads at ``time_s`` on the jaw's current pose."""
    data.qfrc_applied[:] = 0.0
    rotation, origin = data.xmat[body].reshape(3, 3), data.xpos[body].copy()
    for vector, point in loads(time_s, rotation, origin):
        if point is None:
            mujoco.mj_applyFT(port.model, data, np.zeros(3), vector, origin, body, data.qfrc_applied)
        else:
            mujoco.mj_applyFT(port.model, data, vector, np.zeros(3), origin + rotation @ point, body,
                              data.qfrc_applied)


def _advance(mujoco, port: MujocoPort, data, steps: int, loads, body: int, excitation_at=None) -> None:
    """``steps`` steps; with loads, each step under the loads at its middle; with ``excitation_at`` (a
    controls file's schedule), each step's muscle controls are its middle's excitations."""
    if loads is None and excitation_at is None:
        mujoco.mj_step(port.model, data, steps)
        return
    half = 0.5 * float(port.model.opt.timestep)
    for _ in range(steps):
        if loads is not None:
            _apply_loads(mujoco, port, data, loads, body, float(data.time) + half)
        if excitation_at is not None:
            data.ctrl[port.muscle_actuators] = excitation_at(float(data.time) + half)
        mujoco.mj_step(port.model, data)


def simulate_mujoco(port: MujocoPort, excitations: Mapping[str, float], duration_s: float,
                    report_step_s: float = DEFAULT_REPORT_STEP_S, markers=TRACKED_MARKERS,
                    loads=None, controls=None) -> MujocoRun:
    """Constant excitations from ICP at rest, activations 0, sampled every ``report_step_s``;
    ``loads`` is a function of :func:`external_load_function`'s form (applied at each step's middle);
    ``controls`` (a :class:`~jawport.porting.formats.controls.Controls`, in place of ``excitations``) sets
    each step's muscle controls to the excitations at its middle."""
    if not 0 < duration_s < math.inf:
        raise ModelError(f"simulation duration must be a positive finite number of seconds, got {duration_s}")
    mujoco = _mujoco()
    data = mujoco.MjData(port.model)
    excitation_at = None if controls is None else controls.schedule(port.muscle_names)
    data.ctrl[port.muscle_actuators] = excitation_controls(port, excitations) if excitation_at is None \
        else excitation_at(0.0)
    sites = port.site_ids(markers)
    body = port.model.body(JAW_BODY).id
    per_report, intervals, step_s = _report_steps(duration_s, report_step_s, port.timestep_s)
    model = _with_timestep(port.model, step_s)
    port = dataclasses.replace(port, model=model)
    with _mujoco_warnings() as messages:
        mujoco.mj_forward(model, data)
        samples = [_sample(port, data, sites, loads, body, 0.0)]
        budget = WallTimeBudget("MuJoCo")
        for interval in range(1, intervals + 1):
            _advance(mujoco, port, data, per_report, loads, body, excitation_at)
            _check_state(mujoco, data, interval * report_step_s, messages)
            samples.append(_sample(port, data, sites, loads, body, interval * report_step_s))
            report_progress(interval * report_step_s, duration_s)
            budget.check(interval * report_step_s)
        _check_state(mujoco, data, intervals * report_step_s, messages, every_warning=True)
    return _run(port, samples, sites, report_step_s, intervals, step_s)


def _with_timestep(model, step_s: float):
    """The model itself, or a copy whose time step is ``step_s`` (the loaded model is not changed)."""
    if step_s == float(model.opt.timestep):
        return model
    shortened = copy.deepcopy(model)
    shortened.opt.timestep = step_s
    return shortened


def _sample(port: MujocoPort, data, sites: dict[str, int], loads, body: int, time_s: float):
    found = _force_sample(_mujoco(), port, data)
    if loads is not None:
        rotation, origin = data.xmat[body].reshape(3, 3), data.xpos[body]
        found["external"] = np.sum([v for v, p in loads(time_s, rotation, origin) if p is not None] or [np.zeros(3)],
                                   axis=0)
    return (data.site_xpos[list(sites.values())].copy(), data.qpos[list(port.coordinate_addresses)].copy(),
            data.act.copy(), found)


def _force_sample(mujoco, port: MujocoPort, data) -> dict[str, np.ndarray]:
    """Muscle tensions (the muscle and passive actuators' pull), tendon lengths, the TMJ's wrench and the
    bite contacts' forces at the current step (``mj_step`` leaves its forces of the step's start)."""
    passive = np.where(port.passive_actuators >= 0, data.actuator_force[np.maximum(port.passive_actuators, 0)], 0.0)
    found = {"tension": 0.0 - (data.actuator_force[port.muscle_actuators] + passive),
             "length": data.ten_length[port.tendons].copy(), "tmj": _tmj_wrench(mujoco, port, data)}
    for k in range(data.ncon):
        contact = data.contact[k]
        name = port.model.geom(contact.geom2).name
        if name.endswith(BITE_TOOTH_SUFFIX):
            local = np.zeros(6)
            mujoco.mj_contactForce(port.model, data, k, local)
            found[name[: -len(BITE_TOOTH_SUFFIX)]] = contact.frame.reshape(3, 3).T @ local[:3]
    return found


def _tmj_wrench(mujoco, port: MujocoPort, data) -> tuple[np.ndarray, np.ndarray]:
    """The path equality's and the joint limits' generalised forces as a wrench at the moving TMJ centre:
    force along the slides, moment about the hinge (its axis is -z)."""
    rows = np.isin(data.efc_type[: data.nefc], (int(mujoco.mjtConstraint.mjCNSTR_EQUALITY),
                                                int(mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT)))
    jacobian = np.asarray(data.efc_J[: data.nefc * port.model.nv]).reshape(data.nefc, port.model.nv)
    generalised = jacobian[rows].T @ data.efc_force[: data.nefc][rows]
    dofs = port.tmj_dofs
    return (np.array([generalised[dofs[0]], generalised[dofs[1]], 0.0]),
            np.array([0.0, 0.0, -generalised[dofs[2]]]))


def _run(port: MujocoPort, samples, sites, report_step_s: float, intervals: int, timestep_s: float) -> MujocoRun:
    times = np.arange(intervals + 1) * report_step_s
    positions = np.array([s[0] for s in samples])
    coordinates = np.array([s[1] for s in samples])
    activations = np.array([s[2] for s in samples])
    markers = {name: positions[:, k] for k, name in enumerate(sites)}
    return MujocoRun(times, markers, {name: coordinates[:, k] for k, name in enumerate(COORDINATES)},
                     activations, timestep_s, _force_columns(port, [s[3] for s in samples], activations, markers))


def _force_columns(port: MujocoPort, samples: list[dict], activations: np.ndarray, markers) -> dict[str, np.ndarray]:
    from jawport.porting.formats.mjcf import millard_parameters_of

    parameters = [millard_parameters_of(port.model, name) for name in port.muscle_names]
    lengths = np.array([s["length"] for s in samples])
    columns = muscle_columns(port.muscle_names, np.array([s["tension"] for s in samples]), activations,
                             millard_fiber_lengths_m(parameters, lengths))
    if "ltmj" in markers and "rtmj" in markers:
        sides = [split_between_condyles(*s["tmj"], left, right)  # type: ignore[call-arg]  # python/mypy#14648
                 for s, left, right in zip(samples, markers["ltmj"], markers["rtmj"])]
        columns.update(tmj_columns(sides))
    for name in sorted({key for s in samples for key in s if key not in ("tension", "length", "tmj", "external")}):
        columns.update(vector_columns(f"bite_{name}_force", [s.get(name, np.zeros(3)) for s in samples]))
    if "external" in samples[0]:
        columns.update(vector_columns("external_force", [s["external"] for s in samples], magnitude=False))
    return columns
