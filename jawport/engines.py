"""The engines a converted jaw runs forward on, in one registry.

Each :class:`Engine` says what it is called, which model it reads, which options it takes and how it
runs; :data:`ENGINES` lists them, and every front door finds an engine here by its name:
``jawport simulate --engine`` offers :func:`engine_names`, :func:`jawport.simulate` runs any of
them, the report and the benchmarks loop over them. Adding an engine is one module that runs it
and one line of :data:`ENGINES`.

Every engine's run becomes one :class:`Run`: the sample times, the marker tracks (SI, OpenSim's
frame), the TMJ coordinates, ``forces.sto``'s columns, its wall time and the versions that ran it.

Usage::

    run = engine("dart").simulate(Path("out"), Request({"lsm": 1.0}, duration_s=0.2))
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

from jawport.ground.errors import ModelError
from jawport.porting.simulation import DEFAULT_REPORT_STEP_S, EngineRun
from jawport.version import __version__

STEP, STEPPING = "step", "stepping"  # the options one engine takes and the others refuse
OPTION_FLAGS = {STEP: "--step", STEPPING: "--stepping"}


@dataclass(frozen=True)
class Request:
    """What to simulate: constant ``excitations`` (muscle -> [0, 1]) or a ``controls`` storage file, for
    ``duration_s``, sampled every ``report_step_s``; an ExternalLoads file; the DART ports' fixed
    ``step_s``; the replica's ``stepping`` (``artisynth`` or ``converged``)."""

    excitations: Mapping[str, float] = field(default_factory=dict)
    duration_s: float = 1.0
    report_step_s: float = DEFAULT_REPORT_STEP_S
    external_loads: Path | None = None
    controls: Path | None = None
    step_s: float | None = None
    stepping: str | None = None

    def options(self) -> set[str]:
        return {name for name, value in ((STEP, self.step_s), (STEPPING, self.stepping)) if value is not None}


@dataclass(frozen=True)
class Run:
    """One forward run on one engine (SI, OpenSim's frame); ``name`` heads its storage files and
    ``description`` says what ran (the engine, and the replica's configuration and stepping)."""

    engine: str
    name: str
    description: str
    times_s: np.ndarray
    markers_m: Mapping[str, np.ndarray]
    coordinates: Mapping[str, np.ndarray]
    forces: Mapping[str, np.ndarray]
    wall_s: float
    versions: Mapping[str, str]


@dataclass(frozen=True)
class Engine:
    """One engine: its ``name``, the ``model`` it reads (in words), the ``library`` that runs it (a
    distribution name, for the versions), the options of :class:`Request` it takes beyond the common
    ones, whether it runs a ported model file (``.osim``, ``.skel``, MJCF; not an FMU or the original),
    and the functions that find its model file, run it, and describe and name its run."""

    name: str
    model: str
    library: str
    options: frozenset[str]
    reads_port_file: bool
    model_file: Callable[[Path], Path]
    run: Callable[[Path, Request], EngineRun]
    describe: Callable[[EngineRun], str] = field(default=lambda run: "")
    run_name: Callable[[Path, EngineRun], str] = field(default=lambda path, run: path.stem)

    def refusal(self, request: Request) -> str | None:
        """Why this engine cannot run ``request`` (an option it does not take), or None."""
        for option in sorted(request.options() - self.options):
            takers = [e.name for e in ENGINES if option in e.options]
            return f"{OPTION_FLAGS[option]} applies to --engine {' or '.join(takers)} only, not {self.name}"
        return None

    def simulate(self, model: Path, request: Request) -> Run:
        """Run the model (a file, or a folder holding or naming one) under ``request``; a run that
        left the model's range is refused (:func:`~jawport.porting.simulation.check_plausible`)."""
        from jawport.porting.simulation import check_plausible

        _check_request(self, request)
        path = self.model_file(Path(model))
        began = time.perf_counter()
        result = self.run(path, request)
        wall_s = time.perf_counter() - began
        check_plausible(result, self.name)
        return Run(self.name, self.run_name(path, result), self.name + self.describe(result),
                   np.asarray(result.times_s), dict(result.markers_m), dict(result.coordinates),
                   dict(getattr(result, "forces", {}) or {}), wall_s, self.versions())

    def versions(self) -> dict[str, str]:
        return {"jawport": __version__, self.library: metadata.version(self.library)}


def _check_request(engine: Engine, request: Request) -> None:
    refusal = engine.refusal(request)
    if refusal is not None:
        raise ModelError(refusal)
    if not 0 < request.duration_s < math.inf:
        raise ModelError(f"simulation duration must be a positive finite number of seconds, got {request.duration_s}")
    if not 0 < request.report_step_s <= request.duration_s:
        raise ModelError(f"report step must be in (0, duration], got {request.report_step_s}")


# ---------------------------------------------------------------- the engines


def _loads(request: Request):
    from jawport.porting.simulation import external_loads_for

    return None if request.external_loads is None else external_loads_for(request.external_loads, request.duration_s)


def _controls(request: Request):
    from jawport.porting.simulation import controls_for

    return controls_for(request.controls, request.excitations)


def _port_file(kind: str) -> Callable[[Path], Path]:
    def find(path: Path) -> Path:
        from jawport.porting.simulation import model_file

        return model_file(path, kind)
    return find


def _run_opensim(path: Path, request: Request) -> EngineRun:
    from jawport.models.types import WRITTEN_MARKERS
    from jawport.porting.engines.opensim import simulate_constant_excitations
    from jawport.porting.formats.osim_read import read_osim_outline

    markers = [name for name in WRITTEN_MARKERS if name in read_osim_outline(path).markers]
    return simulate_constant_excitations(path, request.excitations, request.duration_s,
                                         report_step_s=request.report_step_s, markers=markers,
                                         external_loads=_loads(request), controls=_controls(request))


def _run_dart(path: Path, request: Request) -> EngineRun:
    from jawport.porting.simulation import simulate_dart_file

    return simulate_dart_file(path, request.excitations, request.duration_s, request.report_step_s, _loads(request),
                              _controls(request), request.step_s)


def _run_mujoco(path: Path, request: Request) -> EngineRun:
    from jawport.porting.simulation import simulate_mujoco_file

    return simulate_mujoco_file(path, request.excitations, request.duration_s, request.report_step_s,
                                _loads(request), _controls(request))


def _fmu_file(path: Path) -> Path:
    from jawport.fmu.forward import fmu_file

    return fmu_file(path)


def _run_fmu(path: Path, request: Request) -> EngineRun:
    from jawport.fmu.forward import simulate_fmu_forward

    return simulate_fmu_forward(path, request.excitations, request.duration_s, request.report_step_s,
                                _loads(request), _controls(request))


def _replica_folder(path: Path) -> Path:
    return path


def _run_replica(path: Path, request: Request) -> EngineRun:
    from jawport.porting.simulation import incisor_load_of, simulate_replica_of

    loads = _loads(request)
    return simulate_replica_of(path, request.excitations, request.duration_s, request.report_step_s,
                               request.stepping, incisor_load_n=None if loads is None else incisor_load_of(loads),
                               controls=_controls(request))


def _replica_description(run) -> str:
    return f" ({run.configuration}, {run.stepping} stepping)"


def _replica_run_name(_path: Path, run) -> str:
    return f"replica_{run.configuration}"


ENGINES: tuple[Engine, ...] = (
    Engine("opensim", "an .osim", "opensim", frozenset(), True, _port_file("opensim"), _run_opensim),
    Engine("dart", "a .skel", "dartpy", frozenset({STEP}), True, _port_file("dart"), _run_dart),
    Engine("fmu", "an .fmu", "fmpy", frozenset(), False, _fmu_file, _run_fmu),
    Engine("mujoco", "an MJCF .xml", "mujoco", frozenset(), True, _port_file("mujoco"), _run_mujoco),
    Engine("replica", "an ArtiSynth model folder", "numpy", frozenset({STEPPING}), False, _replica_folder,
           _run_replica, _replica_description, _replica_run_name),
)


def engine_names() -> tuple[str, ...]:
    return tuple(e.name for e in ENGINES)


def port_engine_names() -> tuple[str, ...]:
    """The engines that run a ported model file (``.osim``, ``.skel``, MJCF)."""
    return tuple(e.name for e in ENGINES if e.reads_port_file)


def engine(name: str) -> Engine:
    """The engine called ``name``; a ModelError naming the engines otherwise."""
    for found in ENGINES:
        if found.name == name:
            return found
    raise ModelError(f"no engine {name!r}; the engines are {', '.join(engine_names())}")
