"""``jawport fmu crosscheck OUT``: the FMI cross-check package of the jaw FMUs.

Each variant (two-DOF and saloon-door TMJ, FMI 2 and 3, co-simulation and model exchange) sits in
the rules' folder layout with its .fmu, _in.csv, _ref.csv, _ref.opt and README (and, with the FMI
Compliance Checker, _cc.log for FMI 2; its command line is checked here with a stand-in, and the
real checker's figures are in the README); FMPy's own validator of a
vendor repository (``fmpy.cross_check.validate_vendor_repo.validate_test_fmu``) finds no
problem; every file is under 1 MB; and FMPy, given only _in.csv (read with FMPy's reader) and
_ref.opt, reproduces every _ref.csv within 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

from jawport.cli import main
from jawport.fmu.crosscheck import VARIANTS, CrossCheckVariant, write_crosscheck_package
from jawport.ground.errors import EXIT_OUTPUT, ModelError

TOLERANCE = 1e-9  # m for the incisor, N for the condyle forces
MAX_FILE_BYTES = 1_000_000
MAX_REFERENCE_COLUMNS = 10


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    out = tmp_path_factory.mktemp("crosscheck") / "out"
    assert main(["fmu", "crosscheck", str(out)]) == 0
    return out


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize("variant", VARIANTS, ids=lambda v: f"{v.tmj}-fmi{v.fmi_version}-{v.interface}")
def test_each_variant_has_the_files_of_the_rules_and_fmpy_finds_no_problem(package, variant):
    from fmpy.cross_check.validate_vendor_repo import validate_test_fmu

    folder = package / variant.folder()
    name = variant.model_name
    assert _files(folder) == sorted([f"{name}.fmu", f"{name}_in.csv", f"{name}_ref.csv", f"{name}_ref.opt",
                                     "README.md"])
    assert validate_test_fmu(str(folder)) == []
    assert max(p.stat().st_size for p in folder.iterdir()) < MAX_FILE_BYTES


def test_the_package_holds_the_variants_only(package):
    assert sorted(p.parent.relative_to(package) for p in package.rglob("*.fmu")) == sorted(
        v.folder() for v in VARIANTS)
    assert {(v.tmj, v.fmi_version, v.interface) for v in VARIANTS} == {
        (t, f, i) for t in ("two-dof", "saloon") for f in (2, 3) for i in ("cs", "me")}


@pytest.mark.parametrize("variant", VARIANTS, ids=lambda v: f"{v.tmj}-fmi{v.fmi_version}-{v.interface}")
def test_fmpy_reproduces_the_reference_from_the_input_file_and_the_options(package, variant):
    import fmpy
    from fmpy.util import read_csv, read_ref_opt_file

    folder = package / variant.folder()
    name = variant.model_name
    options = read_ref_opt_file(str(folder / f"{name}_ref.opt"))
    reference = read_csv(str(folder / f"{name}_ref.csv"))
    outputs = reference.dtype.names[1:]
    assert len(outputs) <= MAX_REFERENCE_COLUMNS
    interface = {"cs": "CoSimulation", "me": "ModelExchange"}[variant.interface]
    result = fmpy.simulate_fmu(str(folder / f"{name}.fmu"), fmi_type=interface, start_time=options["StartTime"],
                               stop_time=options["StopTime"], step_size=options["StepSize"],
                               relative_tolerance=options["RelTol"], output_interval=options["StepSize"],
                               input=read_csv(str(folder / f"{name}_in.csv")), output=list(outputs))
    np.testing.assert_allclose(result["time"], reference["time"], rtol=0, atol=1e-12)
    assert reference["time"][0] == options["StartTime"] and reference["time"][-1] == options["StopTime"]
    for output in outputs:
        np.testing.assert_allclose(result[output], reference[output], rtol=0, atol=TOLERANCE, err_msg=output)
    travel = np.hypot(np.ptp(reference["lowerincisor_x"]), np.ptp(reference["lowerincisor_y"]))
    assert travel > 0.02  # m: the maximal opening opens the jaw


def test_the_input_file_holds_every_input_of_the_fmu(package):
    from fmpy import read_model_description
    from fmpy.util import read_csv

    variant = VARIANTS[0]
    folder = package / variant.folder()
    description = read_model_description(str(folder / f"{variant.model_name}.fmu"))
    inputs = [v.name for v in description.modelVariables if v.causality == "input"]
    table = read_csv(str(folder / f"{variant.model_name}_in.csv"))
    assert list(table.dtype.names) == ["time", *inputs]
    opened = [name for name in inputs if table[name][0] == 1.0]
    assert opened == ["lsp", "rsp", "lip", "rip", "lad", "rad", "lgh", "rgh"]


def test_crosscheck_into_an_existing_folder_needs_force(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("keep\n")
    assert main(["fmu", "crosscheck", str(out)]) == EXIT_OUTPUT
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "pass --force" in lines[0]
    assert _files(out) == ["keep.txt"]


def test_crosscheck_onto_a_file_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.write_text("a file\n")
    assert main(["fmu", "crosscheck", str(out)]) == EXIT_OUTPUT
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "exists and is not a folder" in lines[0]
    assert out.read_text() == "a file\n"


def test_a_variant_without_its_ported_jaw_is_refused(tmp_path):
    with pytest.raises(ModelError, match="no ported jaw with the TMJ saloon-path"):
        write_crosscheck_package({}, tmp_path, [CrossCheckVariant("saloon-path", 2)])
    assert list(tmp_path.iterdir()) == []


CHECKER = '''#!{python}
"""A stand-in for the FMI Compliance Checker: records its command line in its log, then the summary."""
import sys
arguments = sys.argv[1:]
option = dict(zip(arguments[:-1:2], arguments[1:-1:2]))
with open(option["-e"], "w") as log:
    log.write(" ".join(arguments) + "\\n")
    log.write("{summary}")
open(option["-o"], "w").write('"time"\\n0\\n')
'''
SUMMARY = ("FMU check summary:\\nFMU reported:\\n\\t0 warning(s) and error(s)\\nChecker reported:\\n\\t0 Warning(s)"
           "\\n\\t0 Error(s)\\n")


def _checker(folder, summary: str = SUMMARY):
    import sys

    path = folder / "fmuCheck"
    path.write_text(CHECKER.format(python=sys.executable, summary=summary))
    path.chmod(0o755)
    return path


@pytest.fixture(scope="module")
def checked_package(tmp_path_factory):
    """The package with a stand-in checker given by --checker (the real one, built from its sources,
    gives 0 errors and 0 warnings on each FMI 2 variant: README)."""
    folder = tmp_path_factory.mktemp("checked")
    out = folder / "out"
    assert main(["fmu", "crosscheck", str(out), "--checker", str(_checker(folder))]) == 0
    return out


@pytest.mark.parametrize("variant", VARIANTS, ids=lambda v: f"{v.tmj}-fmi{v.fmi_version}-{v.interface}")
def test_the_checker_runs_on_each_fmi2_variant_as_its_interface_with_its_input_file(checked_package, variant):
    from jawport.fmu.compliance import ME_EULER_STEP_S
    from jawport.fmu.crosscheck import STEP_S, STOP_S

    folder = checked_package / variant.folder()
    name = variant.model_name
    log = folder / f"{name}_cc.log"
    readme = (folder / "README.md").read_text()
    if variant.fmi_version != 2:
        assert not log.exists() and "was not run" in readme
        return
    arguments = log.read_text().splitlines()[0].split()
    option = dict(zip(arguments[:-1:2], arguments[1:-1:2]))
    assert option["-k"] == variant.interface and arguments[-1] == f"{name}.fmu"  # run in the variant's folder
    assert option["-i"] == f"{name}_in.csv" and float(option["-s"]) == STOP_S
    assert float(option["-h"]) == (ME_EULER_STEP_S if variant.interface == "me" else STEP_S)
    assert "0 errors, 0 warnings" in readme
    assert _files(folder) == sorted([f"{name}.fmu", f"{name}_in.csv", f"{name}_ref.csv", f"{name}_ref.opt",
                                     f"{name}_cc.log", "README.md"])


def test_without_a_checker_the_readme_says_it_was_not_run():
    from jawport.fmu.crosscheck import checker_text

    assert "was not run" in checker_text(VARIANTS[0], None) and "--checker" in checker_text(VARIANTS[0], None)


def test_a_checker_log_without_its_summary_is_an_error_in_one_line(tmp_path):
    from jawport.fmu.compliance import CheckerRun, run_checker
    from jawport.ground.errors import SolverError

    checker = _checker(tmp_path, summary="Fatal: cannot unpack\\n")
    with pytest.raises(SolverError, match="ends without its summary"):
        run_checker(checker, tmp_path / "jaw.fmu", CheckerRun("cs", 1.0, 1e-3, tmp_path / "in.csv"),
                    tmp_path / "jaw_cc.log")
    assert not (tmp_path / "jaw_cc.checker.csv").exists()


def test_a_checker_that_is_not_a_program_is_refused_before_any_output(tmp_path, capsys):
    from jawport.ground.errors import EXIT_INPUT

    out = tmp_path / "out"
    assert main(["fmu", "crosscheck", str(out), "--checker", str(tmp_path / "no-such-checker")]) == EXIT_INPUT
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "not an executable FMI Compliance Checker" in lines[0]
    assert not out.exists()


def test_without_checker_the_first_checker_name_on_path_is_used(tmp_path, monkeypatch):
    from jawport.fmu.compliance import find_checker

    monkeypatch.setenv("PATH", str(tmp_path))
    assert find_checker() is None
    named = _checker(tmp_path).rename(tmp_path / "fmuCheck.linux64")
    assert find_checker() == named
