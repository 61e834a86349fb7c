"""OpenSim Moco's MocoInverse and MocoTrack on an OpenSim model, through OpenSim's own Python API.

:func:`moco_inverse` solves the muscle-driven inverse problem of a coordinates table (``.sto``
or ``.mot``; columns the coordinates' state paths ``/jointset/<joint>/<coordinate>/value``)
with reserve actuators of the given optimal force on every coordinate (``ModOpAddReserves``),
CasADi's direct collocation at the mesh interval, and writes Moco's solution ``.sto``.
:func:`moco_track` solves the tracking problem of such a table instead: the model's own forward
dynamics, its coordinates and their speeds tracked as states, no reserves.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.ground.errors import SolverError
from jawport.porting.engines.opensim import opensim_module

DEFAULT_MESH_INTERVAL_S = 0.02
DEFAULT_RESERVE_N = 1.0


# IPOPT's convergence and constraint tolerances for MocoTrack's solves
TRACK_CONVERGENCE_TOLERANCE = 1e-3
TRACK_CONSTRAINT_TOLERANCE = 1e-4
TRACK_SPEED_WEIGHT = 0.01  # a coordinate speed's tracking weight, relative to its value's


@dataclass(frozen=True)
class MocoResult:
    """Moco's solution: its status, controls (excitations) and activations by actuator path, the
    coordinates' values by coordinate path (``/jointset/<joint>/<coordinate>``), wall time."""

    status: str
    success: bool
    times_s: np.ndarray
    controls: dict[str, np.ndarray]
    activations: dict[str, np.ndarray]
    wall_s: float
    solution_path: Path | None
    coordinates: dict[str, np.ndarray]


def degroote_model(osim_path: Path, output: Path) -> Path:
    """``osim_path`` with its muscles as DeGrooteFregly2016Muscles, rigid tendons and no passive
    fibre force (OpenSim's ModelProcessor operators): the muscle model of Static Optimization and
    of the QP's OpenSim plant, in Moco's muscle; written to ``output``."""
    opensim = opensim_module()
    processor = opensim.ModelProcessor(str(osim_path))
    for operator in (opensim.ModOpReplaceMusclesWithDeGrooteFregly2016(), opensim.ModOpIgnoreTendonCompliance(),
                     opensim.ModOpIgnorePassiveFiberForcesDGF()):
        processor.append(operator)
    processor.process().printToXML(str(output))
    return Path(output)


def moco_inverse(osim_path: Path, kinematics: Path, start_s: float, end_s: float,
                 mesh_interval_s: float = DEFAULT_MESH_INTERVAL_S, reserve_n: float = DEFAULT_RESERVE_N,
                 solution_path: Path | None = None, lowpass_hz: float | None = None) -> MocoResult:
    """``lowpass_hz``: filter the kinematics as OpenSim's tools do (and use its absolute state
    names, for a motion of coordinate names); ``reserve_n`` 0: no reserve actuators."""
    opensim = opensim_module()
    study = opensim.MocoInverse()
    processor = opensim.ModelProcessor(str(osim_path))
    if reserve_n > 0:
        processor.append(opensim.ModOpAddReserves(float(reserve_n)))
    study.setModel(processor)
    table = opensim.TableProcessor(str(kinematics))
    if lowpass_hz is not None:
        table.append(opensim.TabOpLowPassFilter(float(lowpass_hz)))
        table.append(opensim.TabOpUseAbsoluteStateNames())
    study.setKinematics(table)
    study.set_initial_time(float(start_s))
    study.set_final_time(float(end_s))
    study.set_mesh_interval(float(mesh_interval_s))
    study.set_kinematics_allow_extra_columns(True)
    return _solved(opensim, study, solution_path, "MocoInverse")


def moco_track(osim_path: Path, kinematics: Path, start_s: float, end_s: float, weights: dict[str, float],
               mesh_interval_s: float = DEFAULT_MESH_INTERVAL_S, control_effort_weight: float = 1e-3,
               solution_path: Path | None = None) -> MocoResult:
    """MocoTrack of the coordinates table ``kinematics`` on ``osim_path``: each coordinate's value
    tracked with its weight in ``weights`` (by state path, ``.../value``), its speed with
    :data:`TRACK_SPEED_WEIGHT` of it, the squared controls at ``control_effort_weight``. MocoTrack
    writes the reference it tracks as ``<its name>_tracked_states.sto``: beside the solution
    (``moco_track_tracked_states.sto``), or in a temporary folder when there is none, never in the
    working folder."""
    opensim = opensim_module()
    with tempfile.TemporaryDirectory(prefix="jawport-moco-track-") as scratch:
        folder = Path(scratch) if solution_path is None else Path(solution_path).parent
        return _solved(opensim, _track(opensim, osim_path, kinematics, start_s, end_s, weights, mesh_interval_s,
                                       control_effort_weight, folder / "moco_track"),
                       solution_path, "MocoTrack", TRACK_CONVERGENCE_TOLERANCE, TRACK_CONSTRAINT_TOLERANCE)


def _track(opensim, osim_path: Path, kinematics: Path, start_s: float, end_s: float, weights: dict[str, float],
           mesh_interval_s: float, control_effort_weight: float, name: Path):
    """The MocoTrack tool, named by the path its tracked-states file is written under."""
    track = opensim.MocoTrack()
    track.setName(str(name))
    track.setModel(opensim.ModelProcessor(str(osim_path)))
    track.setStatesReference(opensim.TableProcessor(str(kinematics)))
    track.set_allow_unused_references(True)
    track.set_track_reference_position_derivatives(True)
    track.set_states_global_tracking_weight(1.0)
    track.set_states_weight_set(_state_weights(opensim, weights))
    track.set_control_effort_weight(float(control_effort_weight))
    track.set_initial_time(float(start_s))
    track.set_final_time(float(end_s))
    track.set_mesh_interval(float(mesh_interval_s))
    return track


def _state_weights(opensim, weights: dict[str, float]):
    weight_set = opensim.MocoWeightSet()
    for path, weight in weights.items():
        weight_set.cloneAndAppend(opensim.MocoWeight(path, float(weight)))
        speed = path.rsplit("/", 1)[0] + "/speed"
        weight_set.cloneAndAppend(opensim.MocoWeight(speed, float(weight) * TRACK_SPEED_WEIGHT))
    return weight_set


def _solved(opensim, tool, solution_path: Path | None, name: str, convergence: float | None = None,
            constraint: float | None = None) -> MocoResult:
    """Solve the study ``tool`` builds (quietly; with IPOPT's tolerances where given)."""
    began = time.perf_counter()
    try:
        problem = tool.initialize()
        solver = opensim.MocoCasADiSolver.safeDownCast(problem.updSolver())
        solver.set_verbosity(0)
        solver.set_optim_ipopt_print_level(0)
        if convergence is not None:
            solver.set_optim_convergence_tolerance(float(convergence))
        if constraint is not None:
            solver.set_optim_constraint_tolerance(float(constraint))
        solution = problem.solve()
    except RuntimeError as error:
        raise SolverError(f"{name} failed: {str(error).splitlines()[-1].strip()}") from None
    wall = time.perf_counter() - began
    if solution_path is not None and solution.success():
        solution.write(str(solution_path))
    if not solution.success():
        solution.unseal()  # a failed solution's trajectories are read for its report
    return MocoResult(solution.getStatus(), bool(solution.success()), np.asarray(solution.getTimeMat()).copy(),
                      _columns(solution.getControlNames(), solution.getControlsTrajectoryMat()),
                      _ending_with(solution, "/activation"), wall, solution_path, _ending_with(solution, "/value"))


def _columns(names, matrix) -> dict[str, np.ndarray]:
    values = np.asarray(matrix, dtype=float)
    return {name: values[:, k].copy() for k, name in enumerate(names)}


def _ending_with(solution, ending: str) -> dict[str, np.ndarray]:
    """The solution's states whose path ends with ``ending``, by the path before it."""
    names = [n for n in solution.getStateNames() if n.endswith(ending)]
    return {name[:-len(ending)]: np.asarray(solution.getStateMat(name), dtype=float).copy() for name in names}
