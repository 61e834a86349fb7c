"""``jawport fmu ssp OUT.ssp``: the FMU and a parameter set per configuration, as SSP 1.0.

libcosim (``CosimExecution.from_ssp_file``) runs each configuration's system structure (its
``.ssd``, which binds its ``.ssv``) and the package's default (``SystemStructure.ssd``, read from
the ``.ssp`` itself), and gets the outputs of the FMU built directly for that configuration
(``jawport convert --artisynth A`` then ``jawport fmu build``), run in libcosim the same way. A
configuration that changes what the FMU fixes (the fit's passive force-length curves) is refused
in one line, naming it.
"""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from cosim_run import cosim_fmu_run, cosim_ssp_run

from jawport.cli import main
from jawport.fmu.build import build_fmu
from jawport.fmu.constants import jaw_constants
from jawport.fmu.ssp import DEFAULT_SSD, check_carried
from jawport.ground.errors import EXIT_INPUT, EXIT_OUTPUT, ModelError
from jawport.models.excitations import THESIS_OPENERS
from jawport.porting.ported.port_spec import port_spec

OPENERS = dict.fromkeys(THESIS_OPENERS, 1.0)
OUTPUTS = ("lowerincisor_x", "lowerincisor_y", "lowerincisor_z", "tmj_left_force_y", "tmj_right_force_y")
STEP_S = 1e-3
STEPS = 300
TOLERANCE = 1e-12  # m, N
CONFIGURATIONS = ("jawmodel-passive-opening", "jawdemo-passive-opening")


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    """The SSP of the command's defaults, and the folder it is unzipped into."""
    folder = tmp_path_factory.mktemp("ssp")
    path = folder / "jaw.ssp"
    assert main(["fmu", "ssp", str(path)]) == 0
    with zipfile.ZipFile(path) as archive:
        archive.extractall(folder / "unzipped")
    return path, folder / "unzipped"


@pytest.fixture(scope="module")
def jawdemo_thesis_port(jawdemo_model):
    """``jawport convert --artisynth jawdemo``: the thesis workflow on jawdemo's passive opening."""
    from jawport.porting.methods.catalogue import port
    from jawport.porting.methods.passive_opening import passive_opening_lengths

    return port(jawdemo_model, "passive-opening", "two-dof", passive_opening_lengths(jawdemo_model))


@pytest.fixture(scope="module")
def direct_fmus(thesis_port, jawdemo_thesis_port, tmp_path_factory):
    """Configuration -> the FMU built directly for it (``jawport fmu build`` of its conversion)."""
    folder = tmp_path_factory.mktemp("direct_fmus")
    ports = {"jawmodel-passive-opening": thesis_port, "jawdemo-passive-opening": jawdemo_thesis_port}
    return {name: build_fmu(ported, folder / f"{name}.fmu").path for name, ported in ports.items()}


@pytest.fixture(scope="module")
def direct_runs(direct_fmus):
    """Configuration -> the outputs of its directly built FMU in libcosim."""
    return {name: cosim_fmu_run(path, OPENERS, OUTPUTS, STEP_S, STEPS) for name, path in direct_fmus.items()}


def test_the_package_holds_the_fmu_a_set_and_a_structure_per_configuration(package):
    path, _ = package
    with zipfile.ZipFile(path) as archive:
        names = sorted(archive.namelist())
    assert names == sorted([DEFAULT_SSD, "resources/hannam2008.fmu",
                            *(f"{c}.ssd" for c in CONFIGURATIONS), *(f"resources/{c}.ssv" for c in CONFIGURATIONS)])


@pytest.mark.parametrize("configuration", CONFIGURATIONS)
def test_libcosim_runs_each_configuration_as_its_directly_built_fmu(package, direct_runs, configuration):
    _, unzipped = package
    observed = cosim_ssp_run(unzipped / f"{configuration}.ssd", "jaw", OPENERS, OUTPUTS, STEP_S, STEPS)
    np.testing.assert_allclose(observed, direct_runs[configuration], rtol=0, atol=TOLERANCE)


def test_the_configurations_differ_and_the_default_is_the_first(package, direct_runs):
    path, _ = package
    first, second = (direct_runs[name] for name in CONFIGURATIONS)
    assert np.abs(first[-1, :3] - second[-1, :3]).max() > 1e-3  # m: the sets change the jaw's path
    np.testing.assert_allclose(cosim_ssp_run(path, "jaw", OPENERS, OUTPUTS, STEP_S, STEPS), first, rtol=0,
                               atol=TOLERANCE)


@pytest.mark.parametrize("configuration", CONFIGURATIONS)
def test_each_set_holds_every_parameter_of_its_directly_built_fmu(package, direct_fmus, configuration):
    from fmpy import read_model_description
    from lxml import etree

    _, unzipped = package
    starts = {v.name: float(v.start) for v in read_model_description(str(direct_fmus[configuration])).modelVariables
              if v.causality == "parameter"}
    document = etree.parse(str(unzipped / "resources" / f"{configuration}.ssv"))
    namespace = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    values = {p.get("name"): float(p.find("ssv:Real", namespace).get("value"))
              for p in document.iterfind(".//ssv:Parameter", namespace)}
    assert values == starts


def test_a_configuration_the_parameters_cannot_carry_is_refused(thesis_port, fit_port):
    with pytest.raises(ModelError) as refused:
        check_carried({"jawmodel-passive-opening": jaw_constants(port_spec(thesis_port)),
                       "jawmodel-fit": jaw_constants(port_spec(fit_port))})
    message = str(refused.value)
    assert "\n" not in message
    assert message.startswith("configuration jawmodel-fit cannot be a parameter set of the jawmodel-passive-opening "
                              "FMU: it changes the passive force-length curves of 24 muscles (lat, rat, lmt, ...)")


def _run_main(arguments) -> int:
    try:
        return main(arguments)
    except SystemExit as stop:  # usage errors leave argparse through SystemExit, as from the console script
        return stop.code


def test_fmu_ssp_refuses_the_fit_beside_the_thesis_workflow_in_one_line(thesis_port, fit_port, tmp_path, capsys,
                                                                        monkeypatch):
    import jawport.fmu.ssp as ssp

    ports = {("jawmodel", "passive-opening"): thesis_port, ("jawmodel", "fit"): fit_port}
    monkeypatch.setattr(ssp, "configuration_constants",
                        lambda model, artisynth, porting: jaw_constants(port_spec(ports[artisynth, porting])))
    output = tmp_path / "jaw.ssp"
    arguments = ["fmu", "ssp", str(output), "--artisynth", "jawmodel", "--porting", "passive-opening,fit"]
    assert main(arguments) == EXIT_INPUT
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "jawmodel-fit cannot be a parameter set" in lines[0] and "Traceback" not in lines[0]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("arguments", "code", "fragment"), [
    (["--artisynth", "jawlarynx"], EXIT_INPUT, "expected one or more of jawmodel, jawdemo"),
    (["--porting", "fit,fit"], EXIT_INPUT, "each once"),
    (["--porting", ""], EXIT_INPUT, "expected one or more of passive-opening, fit"),
])
def test_fmu_ssp_refuses_bad_options(arguments, code, fragment, tmp_path, capsys):
    output = tmp_path / "jaw.ssp"
    assert _run_main(["fmu", "ssp", str(output), *arguments]) == code
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], lines
    assert list(tmp_path.iterdir()) == []


def test_fmu_ssp_refuses_a_name_without_ssp(tmp_path, capsys):
    assert main(["fmu", "ssp", str(tmp_path / "jaw.zip")]) == EXIT_INPUT
    assert "an SSP package's file name ends in .ssp" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_fmu_ssp_keeps_an_existing_file_without_force(tmp_path, capsys):
    output = tmp_path / "jaw.ssp"
    output.write_text("old\n")
    assert main(["fmu", "ssp", str(output)]) == EXIT_OUTPUT
    assert "pass --force" in capsys.readouterr().err
    assert output.read_text() == "old\n"
