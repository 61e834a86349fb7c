"""MuJoCo benchmark: 10 s of passive opening on MuJoCo, the DART port, OpenSim and the FMU, one run.

    .venv/bin/python benchmarks/mujoco_speed.py [FOLDER] [--repeats N] [--duration S]

FOLDER is a ``jawport convert`` output (default: a fresh conversion of the embedded model in a
temporary folder; its FMU is built there too). For each engine, in the same run:

- simulation: ``jawport.simulate`` (the FMU: ``simulate_fmu_forward``, as ``jawport simulate``
  runs it) in this process (model loading included), the fastest of
  ``--repeats``, and its real-time factor (simulated / wall time); MuJoCo also without loading
  (``mj_step`` at the MJCF's time step and jawport's sampling), and its time per step;
- whole process: ``jawport simulate FOLDER --engine E`` as a user runs it (interpreter start,
  imports, loading, the run, writing the outputs), the fastest of ``--repeats``.

Ratios are against MuJoCo measured in the same run. The issue's goal: MuJoCo at least 1000x real time.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from timing import fastest

GOAL_REAL_TIME = 1000.0
ORIGINAL = "replica"  # every engine of the registry but the original model's


def _engines() -> tuple[str, ...]:
    from jawport.engines import engine_names

    return tuple(name for name in engine_names() if name != ORIGINAL)


def _model_of(engine: str, folder: Path) -> Path:
    return folder / "hannam2008.fmu" if engine == "fmu" else folder


def _simulate(engine: str, model: Path, duration_s: float):
    import jawport

    return jawport.simulate(model, engine=engine, duration_s=duration_s, report_step_s=0.01)


def _process_s(engine: str, folder: Path, duration_s: float, scratch: Path, repeats: int) -> float:
    jawport = Path(sys.executable).with_name("jawport")
    command = [str(jawport), "simulate", str(_model_of(engine, folder)), "--engine", engine, "--duration",
               str(duration_s), "--report-step", "0.01", "-o", str(scratch / f"run_{engine}")]

    def once() -> None:
        subprocess.run(command, check=True, capture_output=True)
        shutil.rmtree(scratch / f"run_{engine}")

    return fastest(once, repeats)


def _stepping_only(folder: Path, duration_s: float, repeats: int) -> tuple[float, float]:
    """MuJoCo's run without loading: wall time and microseconds per step."""
    from jawport.porting.conversion import read_conversion
    from jawport.porting.engines.mujoco import MujocoPort, simulate_mujoco

    port = MujocoPort.from_mjcf(read_conversion(folder).mjcf)
    wall = fastest(lambda: simulate_mujoco(port, {}, duration_s, 0.01), repeats)
    return wall, wall / (duration_s / port.timestep_s) * 1e6


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", nargs="?", type=Path)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=10.0)
    args = parser.parse_args(argv)

    from jawport.cli import main as cli

    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        folder = args.folder or scratch / "out"
        if args.folder is None:
            assert cli(["convert", "-o", str(folder)]) == 0
        if not (folder / "hannam2008.fmu").exists():
            assert cli(["fmu", "build", str(folder), "-o", str(folder / "hannam2008.fmu")]) == 0
        rows = {}
        for engine in _engines():
            model = _model_of(engine, folder)
            simulate_s = fastest(lambda: _simulate(engine, model, args.duration), args.repeats)
            rows[engine] = (simulate_s, _process_s(engine, folder, args.duration, scratch, args.repeats))
        stepping_s, per_step_us = _stepping_only(folder, args.duration, args.repeats)

    print(f"passive opening, {args.duration:g} s simulated, fastest of {args.repeats}")
    print(f"{'engine':8} {'simulate (s)':>12} {'x real time':>12} {'process (s)':>12} {'/ MuJoCo':>9}")
    for engine, (simulate_s, process_s) in rows.items():
        print(f"{engine:8} {simulate_s:12.4f} {args.duration / simulate_s:12.0f} {process_s:12.3f} "
              f"{simulate_s / rows['mujoco'][0]:9.2f}")
    print(f"MuJoCo without loading: {stepping_s:.4f} s, {args.duration / stepping_s:.0f}x real time, "
          f"{per_step_us:.2f} us per step (goal {GOAL_REAL_TIME:g}x real time)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
