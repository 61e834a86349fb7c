"""The saloon-door TMJ's figures (issue 4), measured on the model ``jawport convert`` writes.

    .venv/bin/python benchmarks/saloon_figures.py [--no-dart]

For each variant (saloon, saloon-path), 0.5 s OpenSim runs from ICP: right lateral pterygoid
(rip, rsp) at excitation 1, its mirror (lip, lsp), bilateral anterior digastric (opening) and
bilateral lateral pterygoids (protrusion), the last two also with the two-DOF model. Printed:
the SimmSpline error, the lateral incisor movement, the left condyle's largest horizontal
movement, the mirror difference, the coupler errors, the samples with both pins past the blend
leak, the incisor-path difference to the two-DOF model, and the DART-vs-OpenSim incisor RMSE
for the right lateral pterygoid run.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import tempfile
from pathlib import Path

import numpy as np

from jawport.joints.saloon import VARIANTS
from jawport.models.shipped import hannam2008_folder
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.engines.opensim import simulate_constant_excitations
from jawport.porting.engines.opensim_functions import check_spline_errors
from jawport.porting.formats.opensim import opensim_document
from jawport.porting.methods.catalogue import port
from jawport.porting.ported.tmj import saloon_tmj_of

DRIVES = {"right": {"rip": 1.0, "rsp": 1.0}, "left": {"lip": 1.0, "lsp": 1.0},
          "opening": {"lad": 1.0, "rad": 1.0}, "protrusion": {"lip": 1.0, "rip": 1.0, "lsp": 1.0, "rsp": 1.0}}
DURATION_S = 0.5


def _mm(run, marker: str) -> np.ndarray:
    return run.marker_displacement_m(marker) * 1e3


def lateral_figures(saloon, runs) -> None:
    right, left = _mm(runs["right"], "lowerincisor"), _mm(runs["left"], "lowerincisor")
    condyle = _mm(runs["right"], "ltmj")
    print(f"  right LP: incisor moves {-right[-1, 2]:.3f} mm left; left condyle moves at most "
          f"{np.max(np.hypot(condyle[:, 0], condyle[:, 2])):.3f} mm horizontally")
    print(f"  left LP: incisor moves {left[-1, 2]:.3f} mm right; "
          f"mirror difference {abs(left[-1, 2] + right[-1, 2]):.2e} mm")
    for drive in ("right", "left"):
        c = runs[drive].coordinates
        phi, pin_left, pin_right = c["tmj_lateral"], c["tmj_pin_left"], c["tmj_pin_right"]
        error = max(np.max(np.abs(pin_left - saloon.left.coupling.value(phi))),
                    np.max(np.abs(pin_right - saloon.right.coupling.value(phi))))
        both = np.sum((np.abs(pin_left) > saloon.ramp.leak_rad) & (np.abs(pin_right) > saloon.ramp.leak_rad))
        print(f"  {drive}: coupler error at most {error:.2e} rad; samples with both pins past the leak {both}")


def two_dof_figures(runs, two_dof_runs) -> None:
    for drive in ("opening", "protrusion"):
        difference = runs[drive].markers_m["lowerincisor"] - two_dof_runs[drive].markers_m["lowerincisor"]
        lateral = np.max(np.abs(runs[drive].coordinates["tmj_lateral"]))
        print(f"  {drive}: incisor path differs from the two-DOF model by at most "
              f"{np.max(np.linalg.norm(difference, axis=1)) * 1e3:.3g} mm (largest |lateral| {lateral:.2e} rad)")


def dart_figure(ported, saloon, opensim_run) -> None:
    from jawport.porting.engines.dart_saloon import DartSaloon, simulate_dart_saloon

    run = simulate_dart_saloon(DartSaloon.from_ported(dataclasses.replace(ported, tmj=saloon)), DRIVES["right"],
                               DURATION_S, step_s=2.5e-4)
    difference = (run.markers_m["lowerincisor"] - opensim_run.markers_m["lowerincisor"]) * 1e3
    print(f"  DART vs OpenSim (right LP): incisor RMSE {math.sqrt(np.mean(np.sum(difference**2, axis=1))):.3g} mm")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-dart", action="store_true", help="skip the DART runs")
    args = parser.parse_args()
    model = read_artisynth_model(hannam2008_folder())
    ported = port(model)
    with tempfile.TemporaryDirectory() as folder:
        two_dof = Path(folder) / "two_dof.osim"
        two_dof.write_bytes(opensim_document(ported))
        two_dof_runs = {d: simulate_constant_excitations(two_dof, DRIVES[d], DURATION_S)
                        for d in ("opening", "protrusion")}
        for variant in VARIANTS:
            saloon = saloon_tmj_of(model, variant)
            path = Path(folder) / f"{variant}.osim"
            path.write_bytes(opensim_document(dataclasses.replace(ported, tmj=saloon)))
            print(f"{variant}: SimmSpline error at most "
                  f"{max(e.value_rad for e in check_spline_errors(saloon)):.2e} rad, "
                  f"blend leak {saloon.ramp.leak_rad:.3g} rad")
            runs = {d: simulate_constant_excitations(path, e, DURATION_S) for d, e in DRIVES.items()}
            lateral_figures(saloon, runs)
            two_dof_figures(runs, two_dof_runs)
            if not args.no_dart:
                dart_figure(ported, saloon, runs["right"])


if __name__ == "__main__":
    main()
