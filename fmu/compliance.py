"""The FMI Compliance Checker (``fmuCheck``, modelica-tools/FMUComplianceChecker) run on an FMU.

The checker (version 2.0.4 reads FMI 1.0 and 2.0 FMUs) checks the model description and
simulates the FMU as one interface type, writing its log with ``-e``. Its summary ends the log:

    FMU check summary:
    FMU reported:
        <n> warning(s) and error(s)
    Checker reported:
        <w> Warning(s)
        <e> Error(s)

Its Model Exchange run integrates with forward Euler at the step ``-h``; the jaw's stiff laws
(the bite contact, the TMJ stops) make that explicit integration diverge at the 1 ms of the
cross-check experiment (the incisor leaves the model's range 9 ms into the maximal opening, and
the FMU says so), so Model Exchange is checked at :data:`ME_EULER_STEP_S`, where the run stays
on the co-simulation's path.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from jawport.ground.errors import ModelError, SolverError

CHECKER_NAMES = ("fmuCheck", "fmuCheck.linux64")
CHECKED_FMI_VERSIONS = (1, 2)
ME_EULER_STEP_S = 1e-4
_COUNTS = re.compile(r"FMU reported:\s+(\d+) warning\(s\) and error\(s\)\s+Checker reported:\s+(\d+) Warning\(s\)\s+"
                     r"(\d+) Error\(s\)")


@dataclass(frozen=True)
class CheckerSummary:
    """The counts that end the checker's log."""

    fmu_messages: int
    warnings: int
    errors: int

    def __str__(self) -> str:
        return (f"{self.errors} errors, {self.warnings} warnings (the FMU logged {self.fmu_messages} warnings "
                "and errors)")


@dataclass(frozen=True)
class CheckerRun:
    """One run's settings: interface type (``me`` or ``cs``), stop time, the step ``-h`` and the input CSV."""

    interface: str
    stop_s: float
    step_s: float
    inputs: Path


def find_checker(given: Path | None = None) -> Path | None:
    """The checker executable: ``given``, else the first of :data:`CHECKER_NAMES` on PATH, else None."""
    if given is not None:
        if not (given.is_file() and shutil.which(str(given))):
            raise ModelError(f"{given}: not an executable FMI Compliance Checker")
        return given
    found = next(filter(None, map(shutil.which, CHECKER_NAMES)), None)
    return None if found is None else Path(found)


def checker_arguments(checker: Path, fmu: Path, run: CheckerRun, log: Path, results: Path) -> list[str]:
    """The command line of one checker run, run in the log's folder (the files named from there, so
    that the log, which repeats its command line, names no folder of this machine); every output
    point (``-n 0``) at the step."""
    def named(path: Path) -> str:
        return os.path.relpath(path, log.parent)
    return [str(checker), "-e", named(log), "-o", named(results), "-i", named(run.inputs), "-s", repr(run.stop_s),
            "-h", repr(run.step_s), "-n", "0", "-k", run.interface, named(fmu)]


def read_summary(log: Path) -> CheckerSummary:
    found = _COUNTS.search(log.read_text(errors="replace"))
    if found is None:
        raise SolverError(f"{log}: the FMI Compliance Checker's log ends without its summary")
    return CheckerSummary(*(int(group) for group in found.groups()))


def run_checker(checker: Path, fmu: Path, run: CheckerRun, log: Path) -> CheckerSummary:
    """Check ``fmu`` as ``run`` says, writing the checker's log to ``log``; its summary. The result
    CSV goes beside the log and is removed."""
    results = log.with_name(log.stem + ".checker.csv")
    try:
        ended = subprocess.run(checker_arguments(checker.resolve(), fmu, run, log, results), capture_output=True,
                               text=True, timeout=600, cwd=log.parent)
    except subprocess.TimeoutExpired as error:
        raise SolverError(f"{checker} did not finish checking {fmu.name} in {error.timeout:g} s") from None
    finally:
        results.unlink(missing_ok=True)
    if not log.is_file():
        raise SolverError(f"{checker} wrote no log for {fmu.name} (exit {ended.returncode}): "
                         f"{ended.stderr.strip()[-200:]}")
    return read_summary(log)
