"""The jaw FMUs in fmusim, the Reference-FMUs' command-line importer, beside FMPy.

    .venv/bin/python benchmarks/fmusim_runs.py [--fmusim PATH]

fmusim (modelica/Reference-FMUs, v0.0.39) is not on PyPI or in Debian; build it from its
sources and give its path, or put it on PATH. For FMI 2 and FMI 3, for the two-DOF and the
saloon-path FMUs, the maximal opening (the thesis's openers at 1, 1 s) runs in fmusim as model
exchange (its CVode, relative tolerance 1e-6) and as co-simulation (1 ms), and in FMPy as
co-simulation; and the jawdemo fit FMU runs ArtiSynth's stiffness load (the first 2 s, the load
as fmusim's input file) the same ways, against the co-simulation at internal_step 0.1 ms as
``tests/test_fmu_model_exchange.py`` compares FMPy's. Printed per run: the incisor's largest
distance from FMPy's co-simulation (goal 0.05 mm for model exchange) and the wall time per
simulated second. ``benchmarks/fmu.py`` prints the same speed figures beside its own.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.models.excitations import THESIS_OPENERS

OPENERS = dict.fromkeys(THESIS_OPENERS, 1.0)
INCISOR = tuple(f"lowerincisor_{axis}" for axis in "xyz")
STEP_S = 1e-3
RELATIVE_TOLERANCE = 1e-6
GOAL_MM = 0.05
STIFFNESS_WINDOW_S = 2.0
FINE_STEP_S = 1e-4


@dataclass(frozen=True)
class Experiment:
    """A run's settings: stop time, start values, and fmusim's input file (None: none)."""

    stop_s: float
    start_values: dict
    inputs: Path | None = None


def find_fmusim(given: str | None) -> Path | None:
    found = shutil.which(given or "fmusim")
    return None if found is None else Path(found)


def fmusim_incisor(fmusim: Path, fmu: Path, interface: str, experiment: Experiment, scratch: Path
                   ) -> tuple[np.ndarray, float]:
    """(time and incisor rows, wall seconds) of one fmusim run; model exchange with its CVode."""
    from fmpy.util import read_csv

    output = scratch / f"{fmu.stem}_{interface}.csv"
    command = [str(fmusim), "--interface-type", interface, "--stop-time", repr(experiment.stop_s),
               "--output-interval", repr(STEP_S), "--output-file", str(output)]
    if interface == "me":
        command += ["--solver", "cvode", "--tolerance", repr(RELATIVE_TOLERANCE)]
    for name, value in experiment.start_values.items():
        command += ["--start-value", name, repr(float(value))]
    for name in INCISOR:
        command += ["--output-variable", name]
    if experiment.inputs is not None:
        command += ["--input-file", str(experiment.inputs)]
    began = time.perf_counter()
    subprocess.run([*command, str(fmu)], check=True, capture_output=True, text=True)
    wall = time.perf_counter() - began
    table = read_csv(str(output))
    return np.column_stack([table["time"], *(table[name] for name in INCISOR)]), wall


def fmpy_incisor(fmu: Path, experiment: Experiment) -> np.ndarray:
    """Time and incisor rows of FMPy's co-simulation at 1 ms."""
    import fmpy
    from fmpy.util import read_csv

    inputs = None if experiment.inputs is None else read_csv(str(experiment.inputs))
    result = fmpy.simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=experiment.stop_s, step_size=STEP_S,
                               output_interval=STEP_S, start_values=experiment.start_values,
                               input=inputs, output=list(INCISOR))
    return np.column_stack([result["time"], *(result[name] for name in INCISOR)])


def largest_distance_mm(rows: np.ndarray, reference: np.ndarray) -> float:
    """The incisor's largest distance from ``reference`` at the reference's times (mm)."""
    at = np.column_stack([np.interp(reference[:, 0], rows[:, 0], rows[:, k]) for k in (1, 2, 3)])
    return 1e3 * float(np.max(np.linalg.norm(at - reference[:, 1:], axis=1)))


def stiffness_experiment(fmu: Path, ported, scratch: Path) -> Experiment:
    """ArtiSynth's stiffness load (its first STIFFNESS_WINDOW_S) as fmusim's input file."""
    from fmpy.util import write_csv

    from jawport.fmu.forward import muscle_inputs
    from jawport.models import frames
    from jawport.validation.artisynth_recordings import fmu_load_signal, stiffness_recording

    recording = stiffness_recording()
    signal = fmu_load_signal(recording, STIFFNESS_WINDOW_S, STEP_S, tuple(muscle_inputs(fmu)))
    inputs = scratch / f"{fmu.stem}_stiffness_in.csv"
    write_csv(str(inputs), signal)
    point = frames.point_to_si(ported.source.marker(recording.marker).position_mm)
    start = {f"external_force_point_{axis}": float(v) for axis, v in zip("xyz", point)}
    return Experiment(STIFFNESS_WINDOW_S, start, inputs)


def builds(scratch: Path) -> dict[str, tuple[Path, Experiment, dict]]:
    """name -> (FMU, experiment, the parameters of the co-simulation it is held against)."""
    from jawport.fmu.build import build_fmu
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model
    from jawport.porting.methods.catalogue import port
    from jawport.porting.methods.passive_opening import passive_opening_lengths

    model = read_artisynth_model(hannam2008_folder())
    lengths = passive_opening_lengths(model)
    jawdemo = model.configured("jawdemo")
    jawdemo_fit = port(jawdemo, "fit", "two-dof", passive_opening_lengths(jawdemo))
    found = {}
    for version in (2, 3):
        for tmj in ("two-dof", "saloon-path"):
            fmu = build_fmu(port(model, "passive-opening", tmj, lengths), scratch / f"{tmj}_fmi{version}.fmu",
                            version).path
            found[f"{tmj} FMI {version}, maximal opening"] = (fmu, Experiment(1.0, OPENERS), {})
        fmu = build_fmu(jawdemo_fit, scratch / f"jawdemo_fit_fmi{version}.fmu", version).path
        found[f"jawdemo fit FMI {version}, stiffness load"] = (fmu, stiffness_experiment(fmu, jawdemo_fit, scratch),
                                                               {"internal_step": FINE_STEP_S})
    return found


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmusim", default=None, help="the fmusim program (default: fmusim on PATH)")
    args = parser.parse_args(argv)
    fmusim = find_fmusim(args.fmusim)
    if fmusim is None:
        print("fmusim not found: build it from the Reference-FMUs' sources (v0.0.39) and give --fmusim PATH")
        return 1
    with tempfile.TemporaryDirectory() as temporary:
        scratch = Path(temporary)
        for name, (fmu, experiment, reference_values) in builds(scratch).items():
            experiment = dataclasses.replace(experiment, start_values={**experiment.start_values, **reference_values})
            reference = fmpy_incisor(fmu, experiment)
            for interface in ("me", "cs"):
                rows, wall = fmusim_incisor(fmusim, fmu, interface, experiment, scratch)
                apart = largest_distance_mm(rows, reference)
                verdict = f"  goal < {GOAL_MM:g} mm: {'met' if apart < GOAL_MM else 'NOT met'}" if interface == "me" \
                    else ""
                print(f"{name}: fmusim {interface} {apart:.6f} mm from FMPy's co-simulation, "
                      f"{wall / experiment.stop_s:.3f} s per simulated second{verdict}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
