"""1000 instantiate/step/state/free cycles of the jaw FMUs (FMI 2 and 3) leak nothing (slow).

Two kinds of driver, both C programs without Python: the benchmark host ``jaw_host.c`` (FMI 2:
excite lat, step, read the incisor, take and free an FMU state, terminate, free), and the cycle
drivers ``jaw_cycles2.c`` / ``jaw_cycles3.c``, which also set a fixed parameter (the derived
constants are recomputed), make a call the state machine refuses, restore a serialized FMU
state, reset the instance and run again. valgrind must report no error and no block left.
The drivers run the two-DOF FMU and the saloon-door FMUs (conftest.py's saloon_fmu).

Run with ``.venv/bin/python -m pytest -q -m slow tests/test_fmu_valgrind.py``.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from importlib import resources

import pytest

from jawport.fmu.build import PLATFORM_FOLDER, build_fmu
from jawport.models.shipped import hannam2008_folder
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.methods.thesis import port_thesis_workflow

CYCLES = 1000
PARAMETER, PARAMETER_VALUE, INPUT = "lat_max_isometric_force", "150.0", "lat"
DRIVERS = [("two-dof", 2, "jaw_host.c"), ("two-dof", 2, "jaw_cycles2.c"), ("two-dof", 3, "jaw_cycles3.c"),
           ("saloon", 2, "jaw_host.c"), ("saloon-path", 2, "jaw_cycles2.c"), ("saloon-path", 3, "jaw_cycles3.c")]


def _arguments(source_name: str, fmu_path) -> tuple[str, ...]:
    """The driver's arguments after LIBRARY TOKEN."""
    from fmpy import read_model_description

    table = {v.name: v.valueReference for v in read_model_description(str(fmu_path)).modelVariables}
    if source_name == "jaw_host.c":
        return "0.002", "0.001", str(CYCLES), str(table[INPUT]), str(table["lowerincisor_x"]), "quiet"
    return str(CYCLES), str(table[PARAMETER]), PARAMETER_VALUE, str(table[INPUT])


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
@pytest.mark.parametrize("kind, version, source_name", DRIVERS)
def test_thousand_instantiate_free_cycles_leak_nothing_under_valgrind(request, tmp_path, kind, version, source_name):
    if kind == "two-dof":
        ported = port_thesis_workflow(read_artisynth_model(hannam2008_folder()), None)
        build = build_fmu(ported, tmp_path / "jaw.fmu", version)
    else:
        build = request.getfixturevalue("saloon_fmu")(kind, version)
    with zipfile.ZipFile(build.path) as archive:
        archive.extractall(tmp_path / "fmu")
    driver = tmp_path / "driver"
    source = resources.files("jawport.fmu").joinpath("c", source_name)
    subprocess.run(["gcc", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-O2", "-g", "-Wall", "-Wextra", "-Werror", "-I",
                    str(tmp_path / "fmu" / "sources"), "-o", str(driver), str(source), "-ldl"], check=True)
    library = tmp_path / "fmu" / "binaries" / PLATFORM_FOLDER[version] / f"{build.model_identifier}.so"
    run = subprocess.run(["valgrind", "--leak-check=full", "--show-leak-kinds=all", "--error-exitcode=9",
                          str(driver), str(library), build.guid, *_arguments(source_name, build.path)],
                         capture_output=True, text=True, timeout=1200)
    report = run.stderr
    print(report[-900:])
    assert run.returncode == 0, report[-3000:]
    assert "ERROR SUMMARY: 0 errors" in report
    allocations = int(re.search(r"total heap usage: ([\d,]+) allocs", report).group(1).replace(",", ""))
    assert allocations >= 2 * CYCLES, "every cycle allocates an instance and an FMU state"
    assert "All heap blocks were freed -- no leaks are possible" in report
