"""OpenSim's own Static Optimization and Computed Muscle Control, run live on a motion.

Both write into a temporary folder that is removed afterwards; OpenSim's log goes to a file
there (and nowhere else), the terminal stays at errors while the tools load their models (the
shipped Arm26 has no meshes: one warning per mesh and load) and print their set-up.

* :func:`run_static_optimization`: ``AnalyzeTool`` with a ``StaticOptimization`` analysis, set
  up as opensim-core's own Arm26 test set-up (use_model_force_set, activation exponent 2,
  muscle physiology, low-pass 6 Hz); activations per frame and the wall time of ``run()``.
* :func:`run_cmc`: ``CMCTool`` from a set-up file (the CMC tutorial's), its inputs copied next
  to a writable copy of it (the tool resolves them against the set-up's folder, and writes
  ``Results/`` there); the control constraints file given to it, the time window as asked.
  CMC's states file is read in the same process: OpenSim rewrites its header when the
  process ends.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.inverse.opensim.session import load_model, log_level, opensim_module, stdout_into
from jawport.porting.formats.storage import read_storage

SO_NAME = "so"
CMC_SETUP = "arm26_Setup_ComputedMuscleControl.xml"
CMC_CONSTRAINTS = "arm26_ControlConstraints.xml"
TOOL_LOG_LEVEL = "Error"


@dataclass(frozen=True)
class StaticOptimizationRun:
    """SO's activations per frame (rows) and muscle (columns), the wall and CPU time of its run."""

    times_s: np.ndarray
    muscle_names: tuple[str, ...]
    activations: np.ndarray
    wall_s: float
    cpu_s: float

    def activation(self, muscle: str) -> np.ndarray:
        return self.activations[:, self.muscle_names.index(muscle)]


@dataclass(frozen=True)
class CmcRun:
    """CMC's position errors (desired - actual, rad), kinematics (rad), activations, wall time."""

    error_times_s: np.ndarray
    coordinate_names: tuple[str, ...]
    position_errors_rad: np.ndarray
    state_times_s: np.ndarray
    coordinates_rad: np.ndarray
    muscle_names: tuple[str, ...]
    activations: np.ndarray
    wall_s: float
    windows: int

    def activation(self, muscle: str) -> np.ndarray:
        return self.activations[:, self.muscle_names.index(muscle)]


def run_static_optimization(model_path: Path, motion_path: Path, start_s: float, end_s: float,
                            lowpass_hz: float = 6.0) -> StaticOptimizationRun:
    """OpenSim's SO on ``motion_path`` from ``start_s`` to ``end_s``."""
    opensim = opensim_module()
    with tempfile.TemporaryDirectory(prefix="jawport-so.") as folder, _tool_log(Path(folder)):
        model = load_model(model_path)
        with log_level(TOOL_LOG_LEVEL):
            model.initSystem()
        analysis = _static_optimization(opensim, start_s, end_s)
        tool = opensim.AnalyzeTool()
        tool.setName(SO_NAME)
        tool.setModel(model)
        tool.setCoordinatesFileName(str(motion_path))
        tool.setLowpassCutoffFrequency(float(lowpass_hz))
        tool.setInitialTime(float(start_s))
        tool.setFinalTime(float(end_s))
        tool.setSolveForEquilibrium(False)
        tool.setLoadModelAndInput(True)
        tool.setResultsDir(folder)
        model.addAnalysis(analysis)
        began, began_cpu = time.perf_counter(), time.process_time()
        tool.run()
        wall, cpu = time.perf_counter() - began, time.process_time() - began_cpu
        times, columns = read_storage(Path(folder) / f"{SO_NAME}_StaticOptimization_activation.sto")
    return StaticOptimizationRun(times, tuple(columns), np.column_stack(list(columns.values())), wall, cpu)


def _static_optimization(opensim, start_s: float, end_s: float):
    analysis = opensim.StaticOptimization()
    analysis.setName("StaticOptimization")
    analysis.setStartTime(float(start_s))
    analysis.setEndTime(float(end_s))
    analysis.setUseModelForceSet(True)
    analysis.setActivationExponent(2.0)
    analysis.setUseMusclePhysiology(True)
    analysis.setStepInterval(1)
    return analysis


def run_cmc(setup_folder: Path, start_s: float, end_s: float) -> CmcRun:
    """OpenSim's CMC with the set-up in ``setup_folder`` (the tutorial's), from start to end."""
    opensim = opensim_module()
    with tempfile.TemporaryDirectory(prefix="jawport-cmc.") as folder, _tool_log(Path(folder)):
        for source in Path(setup_folder).iterdir():
            if source.suffix in (".osim", ".mot", ".xml", ".sto"):
                shutil.copyfile(source, Path(folder) / source.name)
        with log_level(TOOL_LOG_LEVEL), stdout_into(Path(folder) / "stdout.txt"):
            tool = opensim.CMCTool(str(Path(folder) / CMC_SETUP))
            tool.setConstraintsFileName(CMC_CONSTRAINTS)
            tool.setInitialTime(float(start_s))
            tool.setFinalTime(float(end_s))
            began = time.perf_counter()
            tool.run()
            wall = time.perf_counter() - began
            window = tool.getTimeWindow()
        return _cmc_results(Path(folder) / "Results", tool.getName(), wall, start_s, end_s, window)


def _cmc_results(results: Path, name: str, wall_s: float, start_s: float, end_s: float, window_s: float) -> CmcRun:
    error_times, errors = read_storage(results / f"{name}_pErr.sto")
    state_times, states = read_split_header_storage(results / f"{name}_states.sto")
    coordinates = tuple(errors)
    values = [next(v for k, v in states.items() if k.endswith(f"/{c}/value")) for c in coordinates]
    muscles = {k.split("/")[-2]: v for k, v in states.items() if k.endswith("/activation")}
    return CmcRun(error_times, coordinates, np.column_stack([errors[c] for c in coordinates]), state_times,
                  np.column_stack(values), tuple(muscles), np.column_stack(list(muscles.values())), wall_s,
                  int(round((end_s - start_s) / window_s)))


def read_split_header_storage(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A storage file whose column labels may run over several lines (CMC's states file once
    OpenSim has rewritten its header): every token between ``endheader`` and the first row."""
    lines = Path(path).read_text().splitlines()
    end = next(k for k, line in enumerate(lines) if line.strip() == "endheader")
    first = next(k for k in range(end + 1, len(lines)) if _is_number(lines[k].split()[0] if lines[k].split() else ""))
    labels = [token for line in lines[end + 1:first] for token in line.split()]
    table = np.loadtxt(lines[first:], ndmin=2)
    return table[:, 0], {label: table[:, k] for k, label in enumerate(labels) if k > 0}


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


class _tool_log:
    """OpenSim's log of a tool run into ``folder/opensim.log`` (removed with the folder)."""

    def __init__(self, folder: Path):
        self.path = folder / "opensim.log"

    def __enter__(self):
        opensim_module().Logger.addFileSink(str(self.path))
        return self

    def __exit__(self, *exc) -> None:
        opensim_module().Logger.removeFileSink()
