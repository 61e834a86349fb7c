"""The Python API: what the command line does, as functions with typed arguments and results.

::

    import jawport

    model = jawport.read_model()                                 # the embedded Hannam et al. 2008 model
    ported = jawport.port(model, method="fit", tmj="saloon-path")
    conversion = jawport.convert(ported, "out-fit")                 # .osim, .skel, tables, manifest
    run = jawport.simulate("out-fit", engine="dart", excitations={"rip": 1.0, "rsp": 1.0}, duration_s=0.5)
    jawport.build_fmu("out-fit", "out-fit/jaw.fmu")
    result = jawport.run_inverse("toy")
    jawport.build_report("out/report", converted="out-fit", quick=True)

Units follow the model they describe: the neutral and ported models in mm (ArtiSynth's frame),
engine runs in SI (OpenSim's frame: x anterior, y up, z right).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Literal

from jawport.engines import Request, Run
from jawport.engines import engine as engine_of
from jawport.fmu.build import FmuBuild, check_fmu_name
from jawport.fmu.build import build_fmu as _build_fmu
from jawport.fmu.compliance import find_checker
from jawport.fmu.constants import DEFAULT_INTERNAL_STEP_S, DEFAULT_MAX_SUBSTEPS
from jawport.fmu.crosscheck import write_crosscheck
from jawport.fmu.platforms import HOST_PLATFORM
from jawport.fmu.ssp import SspBuild, write_configurations_ssp
from jawport.ground.errors import ConversionError, ModelError
from jawport.inverse.closed_loop import AFFINE, run_closed_loop
from jawport.inverse.controller import InverseResult
from jawport.inverse.controller import run_inverse as _run_inverse
from jawport.inverse.opensim.run import OpenSimResult
from jawport.inverse.opensim.run import run_opensim_inverse as _run_opensim_inverse
from jawport.inverse.opensim.scenario import OpenSimScenario
from jawport.inverse.plants.catalogue import opened_plant
from jawport.inverse.qp import DEFAULT_SOLVER
from jawport.inverse.scenario import InverseScenario
from jawport.inverse.studies.artisynth_inverse import NAME as CLOSED_LOOP_STUDY
from jawport.inverse.studies.catalogue import build_scenario
from jawport.inverse.studies.handle import HANDLE_SCENARIOS
from jawport.models.configuration import DEFAULT_CONFIGURATION, configuration_named
from jawport.models.excitations import excitations_by_muscle
from jawport.models.ported import PortedModel
from jawport.models.shipped import hannam2008_folder
from jawport.models.types import JawModel
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.conversion import WHOLE_MODEL_METHODS, Conversion, WholeConversion, port_spec_from
from jawport.porting.conversion import convert as _convert
from jawport.porting.conversion import convert_whole_model as _convert_whole_model
from jawport.porting.methods.catalogue import DEFAULT_METHOD, DEFAULT_MUSCLE, port, with_muscle_model
from jawport.porting.ported.tmj import DEFAULT_TMJ, is_default_tmj
from jawport.porting.probe_conversions import ArtControls, Jaws3dMotion, ProbeStorage
from jawport.porting.probe_conversions import art_controls as _art_controls
from jawport.porting.probe_conversions import jaws3d_motion as _jaws3d_motion
from jawport.porting.probe_conversions import probe_storage as _probe_storage
from jawport.porting.simulation import DEFAULT_REPORT_STEP_S, load_dart_model, neutral_model_of
from jawport.report.builder import build_report as _build_report
from jawport.report.context import ReportSettings
from jawport.sweep.pipeline import SweepReport, run_sweep
from jawport.sweep.runner import ClusterOptions
from jawport.sweep.store import SWEEP_JSON
from jawport.validation.runs import RunComparison, compare_run

__all__ = ["read_model", "port", "convert", "convert_artisynth", "convert_whole_model", "simulate", "compare",
           "load_dart_model", "build_fmu", "write_fmu_crosscheck", "write_fmu_ssp", "run_inverse",
           "run_opensim_inverse", "sweep", "probe_storage", "art_controls", "jaws3d_motion", "build_report"]


def read_model(folder: str | Path | None = None, body_list: str | Path | None = None,
               artisynth: str = "jawmodel") -> JawModel:
    """An ArtiSynth dynjaw folder (default: the embedded Hannam et al. 2008 model) as the neutral model,
    in the ArtiSynth configuration ``artisynth`` (``jawmodel``, ``jawdemo`` or the whole model's ``jawlarynxdemo``)."""
    return read_artisynth_model(Path(folder) if folder else hannam2008_folder(), body_list, artisynth=artisynth)


def convert(ported: PortedModel, output: str | Path, model_folder: str | Path | None = None) -> Conversion:
    """Write every output of ``jawport convert`` for ``ported`` into ``output`` (whole or not at all)."""
    folder = Path(model_folder) if model_folder else _source_folder(ported)
    return _convert(ported, folder, Path(output), {"model_dir": str(folder), "porting": ported.porting_method,
                                                   "tmj": ported.tmj.kind, "artisynth": ported.source.artisynth.name})


def convert_artisynth(output: str | Path, model_folder: str | Path | None = None, body_list: str | Path | None = None,
                      porting: str = DEFAULT_METHOD, muscle: str = DEFAULT_MUSCLE, tmj: str = "two-dof",
                      artisynth: str = DEFAULT_CONFIGURATION) -> Conversion:
    """``jawport convert``: read an ArtiSynth dynjaw folder (default: the embedded model) in the
    configuration ``artisynth``, port it (``porting``, ``muscle``, ``tmj``) and write every output into
    ``output``. The whole model (``jawlarynxdemo``) goes through :func:`convert_whole_model`."""
    folder = Path(model_folder) if model_folder else hannam2008_folder()
    _check_model_folder(folder)
    if not configuration_named(artisynth).fixed_laryngeal:
        raise ModelError(f"{artisynth} is the whole jaw-and-hyoid model: jawport.convert_whole_model converts it")
    model = read_artisynth_model(folder, body_list, artisynth=artisynth)
    ported = with_muscle_model(port(model, porting, tmj), muscle)
    return _convert(ported, folder, Path(output), _conversion_options(folder, body_list, porting, muscle, tmj,
                                                                      artisynth))


def convert_whole_model(output: str | Path, model_folder: str | Path | None = None,
                        body_list: str | Path | None = None, artisynth: str = "jawlarynxdemo",
                        porting: str = DEFAULT_METHOD, tmj: str = DEFAULT_TMJ) -> WholeConversion:
    """``jawport convert --artisynth jawlarynxdemo``: the whole jaw-and-hyoid model (bodyListAll.txt,
    muscleListAll.txt, membranes, springs, food boluses) as an ``.osim``, a ``.skel`` and the manifest
    the replica runs; two-DOF TMJ, ported by the thesis workflow (the jaw muscles from the jaw-only
    configuration's passive opening, the others from their rest lengths) or ``porting="peck-law"``;
    any other ``porting`` or ``tmj`` is refused."""
    folder = Path(model_folder) if model_folder else hannam2008_folder()
    _check_model_folder(folder)
    if configuration_named(artisynth).fixed_laryngeal:
        raise ModelError(f"{artisynth} is a jaw-only configuration: jawport.convert_artisynth converts it")
    if not is_default_tmj(tmj) or porting not in WHOLE_MODEL_METHODS:
        raise ModelError(f"the whole model ({artisynth}) is ported with the two-DOF TMJ and the thesis workflow "
                         f"(its jaw muscles from jawmodel's passive opening) or peck-law; TMJ {tmj} with porting "
                         f"{porting} is not available for it")
    model = read_artisynth_model(folder, body_list, artisynth=artisynth)
    options = _conversion_options(folder, body_list, porting, DEFAULT_MUSCLE, "two-dof", artisynth)
    return _convert_whole_model(model, folder, Path(output), options)


def _check_model_folder(folder: Path) -> None:
    if not folder.is_dir():
        raise ConversionError("expected an ArtiSynth model folder, found no folder", folder)


def _conversion_options(folder: Path, body_list: str | Path | None, porting: str, muscle: str, tmj: str,
                        artisynth: str) -> dict[str, str]:
    """The options a conversion's manifest records."""
    return {"model_dir": str(folder), "body_list": str(body_list or ""), "porting": porting, "muscle": muscle,
            "tmj": tmj, "artisynth": artisynth}


def simulate(model: str | Path, engine: str = "opensim",
             excitations: Mapping[str, float] | Iterable[tuple[str, float]] | None = None,
             duration_s: float = 1.0, report_step_s: float = DEFAULT_REPORT_STEP_S,
             external_loads: str | Path | None = None, controls: str | Path | None = None,
             step_s: float | None = None, stepping: str | None = None) -> Run:
    """Forward-simulate a model on ``engine`` (any of :func:`jawport.engines.engine_names`): a
    conversion folder or a model file of the engine (``.osim``, ``.skel``, MJCF, ``.fmu``; for the
    ``replica``, a conversion or ArtiSynth model folder), from ICP at rest.

    ``excitations`` are constant, by muscle or muscle group (``closers``, ``lclose``, ...; a mapping or
    (name, value) pairs, each muscle named once); or
    ``controls``, an OpenSim controls storage (what ``jawport artisynth-probe --art`` writes), gives
    them over time. ``external_loads``: an OpenSim ExternalLoads XML. ``step_s``: the DART ports'
    fixed step; ``stepping``: the replica's (``artisynth`` or ``converged``).

    The :class:`~jawport.engines.Run` has ``times_s``, ``markers_m`` (SI, OpenSim's frame),
    ``coordinates``, ``forces`` (``forces.sto``'s columns), ``wall_s`` and ``versions``.
    """
    found = engine_of(engine)
    pairs = list(excitations.items() if isinstance(excitations, Mapping) else excitations or ())
    by_muscle = excitations_by_muscle(neutral_model_of(Path(model)), pairs) if pairs else {}
    request = Request(by_muscle, duration_s, report_step_s, None if external_loads is None else Path(external_loads),
                      None if controls is None else Path(controls), step_s, stepping)
    return found.simulate(Path(model), request)


def compare(run: str | Path, reference: str | Path) -> RunComparison:
    """A ``jawport simulate`` output folder against an ArtiSynth recording folder or another run:
    per shared marker, the RMS and largest distance (mm) of the displacement tracks."""
    return compare_run(Path(run), Path(reference))


def build_fmu(model: PortedModel | str | Path | None, output: str | Path, fmi_version: int = 2,
              internal_step_s: float = DEFAULT_INTERNAL_STEP_S,
              platforms: tuple[str, ...] = (HOST_PLATFORM,), max_substeps: int = DEFAULT_MAX_SUBSTEPS) -> FmuBuild:
    """The FMU (co-simulation and model exchange) of a ported model, a conversion folder or ``.skel``,
    or an ArtiSynth folder, with a library for each of ``platforms`` (``linux64``, ``win64``)."""
    check_fmu_name(Path(output))
    if not 0 < internal_step_s < math.inf:
        raise ConversionError(f"--internal-step must be positive, got {internal_step_s}")
    if max_substeps < 1:
        raise ConversionError(f"--max-substeps must be at least 1, got {max_substeps}")
    source = model if isinstance(model, PortedModel) else port_spec_from(None if model is None else Path(model))
    return _build_fmu(source, Path(output), fmi_version, internal_step_s, max_substeps, platforms)


def write_fmu_crosscheck(output: str | Path, checker: str | Path | None = None) -> list[Path]:
    """The FMI cross-check package of the embedded model's FMUs (two-DOF and saloon-door TMJ, FMI 2
    and 3, co-simulation and model exchange) in the folder ``output``, each FMI 2 variant checked by
    the FMI Compliance Checker ``checker`` (default: ``fmuCheck`` on PATH, if there); returns each
    variant's folder."""
    return write_crosscheck(Path(output), checker=find_checker(None if checker is None else Path(checker)))


def write_fmu_ssp(output: str | Path, artisynth: tuple[str, ...] = ("jawmodel", "jawdemo"),
                  porting: tuple[str, ...] = ("passive-opening",)) -> SspBuild:
    """The SSP package of the embedded model's FMU with a parameter set per configuration (every
    ArtiSynth configuration of ``artisynth`` with every porting method of ``porting``)."""
    if Path(output).suffix != ".ssp":
        raise ConversionError(f"{output}: an SSP package's file name ends in .ssp, e.g. "
                              f"{Path(output).with_suffix('.ssp')}")
    return write_configurations_ssp(Path(output), artisynth, porting)


def run_inverse(scenario: str | InverseScenario, reg: str = "l2", weight: float | None = None,
                step_s: float = 0.01, solver: str = DEFAULT_SOLVER, plant: str = AFFINE,
                plant_model: str | Path | None = None) -> InverseResult:
    """Run one jaw inverse study by catalogue name (``toy``, ``bruxism-molar-out``, ...) or a scenario:
    on the QP's own affine prediction (``plant="affine"``), or, for ``artisynth-inverse``, in closed
    loop on a plant (``opensim``, ``dart``, ``fmu``, ``replica``) of the conversion ``plant_model``
    (default: the jawdemo fit conversion). The studies on an OpenSim model go through
    :func:`run_opensim_inverse`."""
    if isinstance(scenario, str):
        if scenario in HANDLE_SCENARIOS:
            raise ModelError(f"{scenario} runs on an OpenSim model: jawport.run_opensim_inverse runs it")
        built = build_scenario(scenario, reg, weight, step_s)
        assert isinstance(built, InverseScenario)
        scenario = built
    if plant == AFFINE:
        if plant_model is not None:
            raise ModelError("--plant-model needs --plant opensim|dart|fmu|replica")
        return _run_inverse(scenario, solver=solver)
    if scenario.name != CLOSED_LOOP_STUDY:
        raise ModelError(f"--plant {plant} runs {CLOSED_LOOP_STUDY} only (the other studies have no port)")
    with opened_plant(plant, None if plant_model is None else Path(plant_model)) as opened:
        return run_closed_loop(scenario, opened, solver=solver)


def run_opensim_inverse(scenario: str | OpenSimScenario, reg: str = "l2", weight: float | None = None,
                        step_s: float = 0.01, solver: str = DEFAULT_SOLVER) -> OpenSimResult:
    """Run an inverse study on an OpenSim model: a catalogue study on Arm26 (``handle-force-target``,
    ``handle-external-force``) or an :class:`~jawport.inverse.opensim.scenario.OpenSimScenario` (what
    ``jawport inverse --model MODEL.osim --track MOTION.mot`` builds)."""
    if isinstance(scenario, str):
        if scenario not in HANDLE_SCENARIOS:
            raise ModelError(f"{scenario} is a jaw study: jawport.run_inverse runs it")
        built = build_scenario(scenario, reg, weight, step_s)
        assert isinstance(built, OpenSimScenario)
        scenario = built
    return _run_opensim_inverse(scenario, solver=solver)


def sweep(spec: str | Path, output: str | Path, options: ClusterOptions | None = None,
          progress: bool = False, plots: bool = True) -> SweepReport:
    """Run (or resume) the sweep of a spec file (:mod:`jawport.sweep.spec`) into the folder ``output``:
    serially, on a LocalCluster or on a dask scheduler (``options``); returns what ran and the
    sensitivity indices' file names."""
    return run_sweep(Path(spec), Path(output), options or ClusterOptions(), progress=progress, plots=plots)


def probe_storage(probe: str | Path, output: str | Path, art: str | Path | None = None,
                  step: float | Literal["knots"] | None = None, interpolation: str | None = None,
                  quantity: str | None = None, force_on: str | None = None,
                  model: str | Path | None = None) -> ProbeStorage:
    """``jawport artisynth-probe FILE``: an ArtiSynth probe data file (bound by ``art``, else the
    ``.art`` beside it) sampled as ArtiSynth does into a ``.mot`` / ``.sto`` (SI, OpenSim's frame);
    with ``force_on``, a force on that marker of ``model`` and its ExternalLoads file beside it."""
    return _probe_storage(Path(probe), Path(output), _path(art), step, interpolation, quantity, force_on, _path(model))


def art_controls(art: str | Path, output: str | Path, step_s: float | None = None, interpolation: str | None = None,
                 model: str | Path | None = None, exchange_sides: bool = False,
                 rest: Mapping[str, float] | Iterable[tuple[str, float]] | None = None) -> ArtControls:
    """``jawport artisynth-probe --art ART``: every excitation input probe of an ``.art`` file as one
    OpenSim controls storage (what ``simulate --controls`` reads); with ``model``, its muscles only;
    ``exchange_sides``: each probe drives the other side's muscle (``--exchange-sides``); ``rest``: the
    own excitation of muscles or groups (``closers``, ...) where no probe sets it (``--rest``)."""
    pairs = list(rest.items() if isinstance(rest, Mapping) else rest or ())
    by_muscle = excitations_by_muscle(read_model(), pairs, "--rest") if pairs else None
    return _art_controls(Path(art), Path(output), step_s, interpolation, _path(model), exchange_sides, by_muscle)


def jaws3d_motion(position: str | Path, orientation: str | Path, output: str | Path,
                  model: str | Path | None = None) -> Jaws3dMotion:
    """``jawport artisynth-probe POSITION --jaw-orientation ORIENTATION``: a JAWS3D recording as the
    two-DOF TMJ's coordinates that put the lower incisor on its path (a motion for ``inverse --track``)."""
    return _jaws3d_motion(Path(position), Path(orientation), Path(output), _path(model))


def _path(value: str | Path | None) -> Path | None:
    return None if value is None else Path(value)


def build_report(output: str | Path, model_folder: str | Path | None = None, converted: str | Path | None = None,
                 quick: bool = False, only: tuple[str, ...] | None = None, sweep: str | Path | None = None,
                 progress: bool = False) -> Path:
    """Write the validation report (index.html, report.json) into ``output``; returns index.html.
    ``sweep`` is a ``jawport sweep`` output folder for the report's sweep section; ``progress`` shows
    a progress line on stderr."""
    from jawport.report.progress import Progress

    settings = ReportSettings.quick() if quick else ReportSettings()
    folder = Path(model_folder) if model_folder else hannam2008_folder()
    _check_model_folder(folder)
    if sweep is not None and not (Path(sweep) / SWEEP_JSON).is_file():
        raise ConversionError(f"--sweep: not a jawport sweep output folder (no {SWEEP_JSON}; run `jawport sweep "
                              "SPEC -o OUT`)", sweep)
    return _build_report(Path(output), folder, Path(converted) if converted else None, settings, only,
                         Progress(0, sys.stderr, enabled=progress), Path(sweep) if sweep else None)


def _source_folder(ported: PortedModel) -> Path:
    sources = ported.source.sources
    return sources[0].path.parent if sources else hannam2008_folder()
