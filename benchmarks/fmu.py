"""FMU speed benchmark: real-time factor at a 1 ms communication step, one run of each.

    .venv/bin/python benchmarks/fmu.py [--repeats N] [--duration S]

The shipped Hannam 2008 model is ported (thesis workflow) and exported as an FMI 2 FMU; the
opener muscles (bilateral ip, sp, ad, gh) are driven at excitation 1 for ``--duration``
seconds from ICP at rest. Timed, each ``--repeats`` times (the fastest run counts):

- native: the C host ``jawport/fmu/c/jaw_host.c`` (dlopen, no Python; at least 10 runs; the
  fastest run's wall-clock time counts, as for the other engines; the mean wall-clock and CPU
  times of all runs are printed too), fmi2DoStep + fmi2GetReal of the incisor every 1 ms;
- fmpy: FMPy's ``FMU2Slave``, doStep + getReal of the incisor every 1 ms (instantiation
  excluded), and ``fmpy.simulate_fmu`` recording the incisor every 1 ms (everything included);
- OpenSim: the OpenSim port of the same ported model, the same excitations and duration, with
  :func:`jawport.porting.engines.opensim.simulate_constant_excitations` (model loading
  included).

Printed: the wall time of each, the real-time factor (simulated / wall time; goals >= 1000
native, >= 100 through fmpy) and each FMU figure as a ratio to OpenSim's.
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time
import zipfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

OPENERS = {name: 1.0 for name in ("lip", "rip", "lsp", "rsp", "lad", "rad", "lgh", "rgh")}
STEP_S = 1e-3
GOALS = {"native C host": 1000.0, "fmpy FMU2Slave loop": 100.0, "fmpy.simulate_fmu": 100.0}


def _fastest(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def _references(build, names) -> str:
    from fmpy import read_model_description

    table = {v.name: v.valueReference for v in read_model_description(str(build.path)).modelVariables}
    return ",".join(str(table[name]) for name in names)


@dataclass(frozen=True)
class NativeTimes:
    """Seconds of one stepping loop of the C host: fastest wall-clock, mean wall-clock, mean CPU."""

    fastest_s: float
    mean_s: float
    mean_cpu_s: float


def _native_seconds(build, scratch: Path, duration: float, repeats: int) -> NativeTimes:
    folder = scratch / "unzipped"
    with zipfile.ZipFile(build.path) as archive:
        archive.extractall(folder)
    host = scratch / "jaw_host"
    source = resources.files("jawport.fmu").joinpath("c", "jaw_host.c")
    subprocess.run(["gcc", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-O2", "-I", str(folder / "sources"),
                    "-o", str(host), str(source), "-ldl"], check=True)
    library = folder / "binaries" / "linux64" / f"{build.model_identifier}.so"
    inputs, outputs = _references(build, OPENERS), _references(build, [f"lowerincisor_{a}" for a in "xyz"])
    run = subprocess.run([str(host), str(library), build.guid, str(duration), str(STEP_S), str(repeats),
                          inputs, outputs, "quiet"], capture_output=True, text=True, check=True)
    words = run.stderr.split()
    return NativeTimes(float(words[-1]), float(words[-5]), float(words[-3]))


def _fmpy_loop_seconds(build, duration: float, repeats: int) -> float:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    description = read_model_description(str(build.path))
    references = {v.name: v.valueReference for v in description.modelVariables}
    incisor = [references[f"lowerincisor_{axis}"] for axis in "xyz"]
    folder = extract(str(build.path))
    best = float("inf")
    for _ in range(repeats):
        fmu = FMU2Slave(guid=description.guid, unzipDirectory=folder, modelIdentifier=build.model_identifier)
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([references[n] for n in OPENERS], list(OPENERS.values()))
        fmu.exitInitializationMode()
        steps = round(duration / STEP_S)
        start = time.perf_counter()
        for k in range(steps):
            fmu.doStep(k * STEP_S, STEP_S)
            fmu.getReal(incisor)
        best = min(best, time.perf_counter() - start)
        fmu.terminate()
        fmu.freeInstance()
    return best


def _simulate_fmu_seconds(build, duration: float, repeats: int) -> float:
    import fmpy

    outputs = [f"lowerincisor_{axis}" for axis in "xyz"]
    return _fastest(lambda: fmpy.simulate_fmu(str(build.path), stop_time=duration, step_size=STEP_S,
                                              output_interval=STEP_S, start_values=OPENERS, output=outputs),
                    repeats)


def _opensim_seconds(ported, scratch: Path, duration: float, repeats: int) -> float:
    import opensim

    from jawport.porting.engines.opensim import simulate_constant_excitations
    from jawport.porting.formats.opensim import write_opensim_model

    osim = write_opensim_model(ported, scratch / "opensim").osim
    opensim.Logger.setLevelString("warn")
    return _fastest(lambda: simulate_constant_excitations(osim, OPENERS, duration), repeats)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs per engine; the fastest counts")
    parser.add_argument("--duration", type=float, default=1.0, help="simulated seconds")
    args = parser.parse_args(argv)
    from jawport.fmu.build import build_fmu
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model
    from jawport.porting.methods.thesis import port_thesis_workflow

    ported = port_thesis_workflow(read_artisynth_model(hannam2008_folder()), None)
    with tempfile.TemporaryDirectory() as temporary:
        scratch = Path(temporary)
        build = build_fmu(ported, scratch / "hannam2008.fmu", 2)
        native = _native_seconds(build, scratch, args.duration, max(args.repeats, 10))
        seconds = {
            "native C host": native.fastest_s,
            "fmpy FMU2Slave loop": _fmpy_loop_seconds(build, args.duration, args.repeats),
            "fmpy.simulate_fmu": _simulate_fmu_seconds(build, args.duration, args.repeats),
            "OpenSim port": _opensim_seconds(ported, scratch, args.duration, args.repeats),
        }
    opensim = seconds["OpenSim port"]
    print(f"{args.duration:g} s of opener excitation, communication step {STEP_S * 1e3:g} ms")
    for name, wall in seconds.items():
        factor = args.duration / wall
        goal = GOALS.get(name)
        verdict = "" if goal is None else f"  goal >= {goal:g}x: {'met' if factor >= goal else 'NOT met'}"
        print(f"{name:22s} {wall * 1e3:10.2f} ms  real-time factor {factor:9.1f}x  "
              f"{opensim / wall:8.1f}x OpenSim{verdict}")
    print(f"native C host over all runs: mean wall-clock {native.mean_s * 1e3:.2f} ms (real-time factor "
          f"{args.duration / native.mean_s:.1f}x), mean CPU time {native.mean_cpu_s * 1e3:.2f} ms (real-time factor "
          f"{args.duration / native.mean_cpu_s:.1f}x); machine load affects the wall-clock figures")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
