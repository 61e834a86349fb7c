"""FMU speed benchmark: real-time factor at a 1 ms communication step, one run of each.

    .venv/bin/python benchmarks/fmu.py [--repeats N] [--duration S]

The shipped Hannam 2008 model is ported (thesis workflow) and exported as an FMI 2 FMU; the
opener muscles (bilateral ip, sp, ad, gh) are driven at excitation 1 for ``--duration``
seconds from ICP at rest. Timed, each ``--repeats`` times (the fastest run counts):

- native: the C host ``benchmarks/c/jaw_host.c`` (dlopen, no Python; at least 10 runs; the
  fastest run's wall-clock time counts, as for the other engines; the mean wall-clock and CPU
  times of all runs are printed too), fmi2DoStep + fmi2GetReal of the incisor every 1 ms;
- fmpy: FMPy's ``FMU2Slave``, doStep + getReal of the incisor every 1 ms (instantiation
  excluded), and ``fmpy.simulate_fmu`` recording the incisor every 1 ms (everything included);
- OpenSim: the OpenSim port of the same ported model, the same excitations and duration, with
  :func:`jawport.porting.engines.opensim.simulate_constant_excitations` (model loading
  included).

Printed: the wall time of each, the real-time factor (simulated / wall time; goals >= 1000
native, >= 100 through fmpy) and each FMU figure as a ratio to OpenSim's.

Then, in the same run:

- one doStep(0, 10) of the two-DOF FMU and of the saloon-door FMU (variant saloon-path), 1 ms
  internal substeps, in the C host: CPU time and real-time factor of each (goal >= 1000x for the
  saloon door), and the saloon door's cost as a ratio to the two-DOF FMU's; and where the saloon
  door's substep goes (``benchmarks/c/saloon_costs.c``: the evaluation at the state, its Jacobian by
  forward differences, the integrator);
- model exchange: ``fmpy.simulate_fmu`` with CVode (relative tolerance 1e-6) against the
  co-simulation's 1 ms steps, seconds per simulated second and their ratio; and the same in
  fmusim (``--fmusim PATH``, default fmusim on PATH; ``benchmarks/fmusim_runs.py`` for its
  accuracy), its CVode against its co-simulation.
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

from fmusim_runs import Experiment, find_fmusim, fmusim_incisor
from timing import fastest

from jawport.models.excitations import THESIS_OPENERS

OPENERS = dict.fromkeys(THESIS_OPENERS, 1.0)
STEP_S = 1e-3
GOALS = {"native C host": 1000.0, "fmpy FMU2Slave loop": 100.0, "fmpy.simulate_fmu": 100.0}
LONG_STEP_S = 10.0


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


def _native_seconds(build, scratch: Path, duration: float, repeats: int, step: float = STEP_S) -> NativeTimes:
    folder = scratch / f"unzipped_{build.path.stem}"
    with zipfile.ZipFile(build.path) as archive:
        archive.extractall(folder)
    host = scratch / "jaw_host"
    source = Path(__file__).resolve().parent / "c" / "jaw_host.c"
    subprocess.run(["gcc", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-O2", "-I", str(folder / "sources"),
                    "-o", str(host), str(source), "-ldl"], check=True)
    library = folder / "binaries" / "linux64" / f"{build.model_identifier}.so"
    inputs, outputs = _references(build, OPENERS), _references(build, [f"lowerincisor_{a}" for a in "xyz"])
    run = subprocess.run([str(host), str(library), build.guid, str(duration), str(step), str(repeats),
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
    return fastest(lambda: fmpy.simulate_fmu(str(build.path), stop_time=duration, step_size=STEP_S,
                                             output_interval=STEP_S, start_values=OPENERS, output=outputs),
                   repeats)


def _exchange_seconds(build, duration: float, repeats: int) -> tuple[float, float]:
    """Seconds of fmpy.simulate_fmu: model exchange under CVode, co-simulation at 1 ms."""
    import fmpy

    outputs = [f"lowerincisor_{axis}" for axis in "xyz"]

    def run(interface: str, **options):
        return fmpy.simulate_fmu(str(build.path), fmi_type=interface, stop_time=duration, output_interval=STEP_S,
                                 start_values=OPENERS, output=outputs, **options)
    exchange = fastest(lambda: run("ModelExchange", solver="CVode", relative_tolerance=1e-6), repeats)
    return exchange, fastest(lambda: run("CoSimulation", step_size=STEP_S), repeats)


def _fmusim_seconds(fmusim: Path, build, scratch: Path, duration: float, repeats: int) -> tuple[float, float]:
    """Seconds of fmusim: model exchange under its CVode, co-simulation at 1 ms (process start included)."""
    experiment = Experiment(duration, OPENERS)
    return tuple(fastest(lambda: fmusim_incisor(fmusim, build.path, interface, experiment, scratch), repeats)
                 for interface in ("me", "cs"))


def _one_long_step(builds: dict, scratch: Path, repeats: int) -> None:
    """One doStep(0, LONG_STEP_S) of each FMU in the C host (1 ms substeps): CPU time."""
    cpu = {name: _native_seconds(build, scratch, LONG_STEP_S, repeats, LONG_STEP_S).mean_cpu_s
           for name, build in builds.items()}
    print(f"one doStep(0, {LONG_STEP_S:g}) at internal_step 1 ms, C host, mean CPU time:")
    for name, seconds in cpu.items():
        factor = LONG_STEP_S / seconds
        print(f"  {name:22s} {seconds * 1e3:10.2f} ms  real-time factor {factor:9.1f}x  "
              f"goal >= 1000x: {'met' if factor >= 1000 else 'NOT met'}")
    two_dof, saloon = cpu.values()
    print(f"  the saloon door costs {saloon / two_dof:.1f}x the two-DOF FMU")


def _saloon_costs(build, scratch: Path) -> None:
    """Where the saloon-door FMU's substep spends its time (``benchmarks/c/saloon_costs.c``, CPU time)."""
    folder = scratch / f"unzipped_{build.path.stem}"
    if not folder.exists():
        with zipfile.ZipFile(build.path) as archive:
            archive.extractall(folder)
    sources, program = folder / "sources", scratch / "saloon_costs"
    source = Path(__file__).resolve().parent / "c" / "saloon_costs.c"
    subprocess.run(["gcc", "-std=c99", "-O3", "-I", str(sources), "-o", str(program), str(source),
                    str(sources / "jaw_constants.c"), "-lm"], check=True)
    lines = subprocess.run([str(program), "100000"], capture_output=True, text=True, check=True).stdout.split("\n")
    us = {name: float(value) for name, value in (line.split() for line in lines if line.strip())}
    state = us["configure"] + us["motion"]
    jacobian = us["evaluate"] - state
    print(f"where the saloon door's substep goes ({us['substep']:.2f} us, C, CPU time):")
    for label, value in (("the evaluation at the state (one configure, one motion)", state),
                         ("its Jacobian by forward differences (3 configures, 6 motions)", jacobian),
                         ("the integrator and the rest", us["substep"] - us["evaluate"])):
        print(f"  {label:64s} {value:7.2f} us  {100 * value / us['substep']:5.1f} %")
    print(f"  configure {us['configure']:.2f} us, motion {us['motion']:.2f} us; with no Jacobian at all a substep "
          f"would still cost {state:.2f} us: {1e3 / state:.0f}x real time at 1 ms")


def _opensim_seconds(ported, scratch: Path, duration: float, repeats: int) -> float:
    import opensim

    from jawport.porting.engines.opensim import simulate_constant_excitations
    from jawport.porting.formats.opensim import write_opensim_model

    osim = write_opensim_model(ported, scratch / "opensim").osim
    opensim.Logger.setLevelString("warn")
    return fastest(lambda: simulate_constant_excitations(osim, OPENERS, duration), repeats)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs per engine; the fastest counts")
    parser.add_argument("--duration", type=float, default=1.0, help="simulated seconds")
    parser.add_argument("--fmusim", default=None, help="the fmusim program (default: fmusim on PATH)")
    args = parser.parse_args(argv)
    fmusim = find_fmusim(args.fmusim)
    from jawport.fmu.build import build_fmu
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model
    from jawport.porting.methods.catalogue import port
    from jawport.porting.methods.passive_opening import passive_opening_lengths
    from jawport.porting.methods.thesis import port_thesis_workflow

    model = read_artisynth_model(hannam2008_folder())
    ported = port_thesis_workflow(model, None)
    saloon = port(model, "passive-opening", "saloon-path", passive_opening_lengths(model))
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
        builds = {"two-DOF FMU": build, "saloon-path FMU": build_fmu(saloon, scratch / "saloon_path.fmu", 2)}
        exchange, co_simulation = _exchange_seconds(build, args.duration, args.repeats)
        in_fmusim = None if fmusim is None else _fmusim_seconds(fmusim, build, scratch, args.duration, args.repeats)
        _one_long_step(builds, scratch, max(args.repeats, 5))
        _saloon_costs(builds["saloon-path FMU"], scratch)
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
    print(f"model exchange, fmpy.simulate_fmu with CVode: {exchange / args.duration:.3f} s per simulated second, "
          f"co-simulation at 1 ms {co_simulation / args.duration:.3f} s (ME/CS {exchange / co_simulation:.2f})")
    if in_fmusim is None:
        print("model exchange in fmusim: not run (fmusim not found; --fmusim PATH)")
    else:
        me, cs = in_fmusim
        print(f"model exchange, fmusim with its CVode: {me / args.duration:.3f} s per simulated second, its "
              f"co-simulation at 1 ms {cs / args.duration:.3f} s (ME/CS {me / cs:.2f}; process start included)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
