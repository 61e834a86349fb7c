"""The jaw on ArtiSynth's inverse target: OpenSim Moco beside the closed-loop QP.

The target (the lower incisor's path of ``models/artisynth_recordings/inverse``) becomes the
two-DOF port's coordinates by the joint's own kinematics
(:meth:`~jawport.joints.two_dof.TwoDofTmj.coordinates_reaching`), every 10 ms, written as a
kinematics ``.sto`` (state paths). On the DeGroote port (``convert --muscle degroote``, no
reserve actuators) MocoInverse prescribes those coordinates. Beside it the QP in closed loop on
the Millard OpenSim port
(:mod:`jawport.inverse.closed_loop`). Compared per muscle: Moco's activations and the QP's net
excitations; the incisor's distance from the target; wall times. Moco's solutions are written
into the folder given.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.models.frames import point_from_si
from jawport.porting.formats.storage import write_storage

KINEMATICS_STEP_S = 0.01
MESH_INTERVAL_S = 0.02
COORDINATE_PATHS = ("/jointset/tmj/tmj_opening/value", "/jointset/tmj/tmj_protrusion/value")


@dataclass(frozen=True)
class JawMocoComparison:
    muscle_names: tuple[str, ...]
    times_s: np.ndarray
    qp_excitations: np.ndarray  # the QP's net muscle excitations (closed loop), at times_s
    moco_inverse_activations: np.ndarray
    qp_error_mm: np.ndarray
    wall_s: dict
    solutions: dict

    def figures(self) -> dict:
        def rms(values):
            return float(np.sqrt(np.mean(np.square(values))))

        peaks = {name: (float(self.qp_excitations[:, k].max()), float(self.moco_inverse_activations[:, k].max()))
                 for k, name in enumerate(self.muscle_names)}
        return {"qp_error_rms_mm": rms(self.qp_error_mm),
                "qp_vs_moco_inverse_rms": rms(self.qp_excitations - self.moco_inverse_activations),
                "peaks_qp_moco": peaks, "wall_s": dict(self.wall_s)}


def target_kinematics(spec, path: Path, duration_s: float = 1.0) -> Path:
    """The incisor target as the port's coordinates, a kinematics .sto for Moco."""
    from jawport.inverse.studies.artisynth_inverse import incisor_target

    tmj, target = spec.tmj.two_dof, incisor_target()
    incisor = point_from_si(np.asarray(spec.marker("lowerincisor").position_m))
    times = np.round(np.arange(0.0, duration_s + 1e-9, KINEMATICS_STEP_S), 9)
    rows, coordinates = [], np.zeros(2)
    for time_s in times:
        coordinates = tmj.coordinates_reaching(incisor, point_from_si(target(time_s)), coordinates)
        rows.append(coordinates.copy())
    table = np.array(rows)
    return write_storage(path, "artisynth inverse target", times,
                         {COORDINATE_PATHS[0]: table[:, 0], COORDINATE_PATHS[1]: table[:, 1] * 1e-3})


def compare_jaw_with_moco(model, degroote_osim: Path, millard_conversion: Path, folder: Path) -> JawMocoComparison:
    """MocoInverse on ``degroote_osim`` (a jawdemo DeGroote port) beside the QP in closed loop
    on the OpenSim port of ``millard_conversion``; Moco's solution and the kinematics go to ``folder``."""
    from jawport.inverse.opensim.moco import moco_inverse
    from jawport.inverse.plants.catalogue import opened_plant
    from jawport.porting.conversion import port_spec_from
    from jawport.validation.artisynth_inverse import compare_with_artisynth_inverse

    folder = Path(folder)
    kinematics = target_kinematics(port_spec_from(millard_conversion), folder / "target_kinematics.sto")
    inverse = moco_inverse(degroote_osim, kinematics, 0.0, 1.0, MESH_INTERVAL_S, 0.0,
                           folder / "moco_inverse_solution.sto")
    began = time.perf_counter()
    with opened_plant("opensim", millard_conversion) as plant:
        closed = compare_with_artisynth_inverse(model, plant=plant)
    qp_wall = time.perf_counter() - began
    names = closed.muscle_names
    activations = {path.rsplit("/", 1)[-1]: values for path, values in inverse.activations.items()}
    moco = np.column_stack([np.interp(closed.times_s, inverse.times_s, activations[name]) for name in names])
    return JawMocoComparison(names, closed.times_s, closed.qp_net_excitations, moco, closed.qp_error_mm(),
                             {"moco_inverse": inverse.wall_s, "qp_closed_loop": qp_wall},
                             {"moco_inverse": inverse.solution_path, "kinematics": kinematics})
