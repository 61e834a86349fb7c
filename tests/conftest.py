"""Test data and fixtures used by more than one test module."""

from __future__ import annotations

import os
import pickle
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from filelock import FileLock

from jawport.models.shipped import hannam2008_folder
from jawport.porting.artisynth.model import read_artisynth_model

FIXTURES = Path(__file__).parent / "fixtures"
# Fixture folder -> (replaced file, line the message must point at).
BAD_INPUTS = {
    "landmark_wrong_point_count": ("lat.landmarkAscii", 5),
    "landmark_not_a_number": ("lmt.landmarkAscii", 17),
    "original_body_list": ("bodyList.txt", 2),
    "unknown_body": ("muscleInfo.txt", 3),
    "duplicate_muscle": ("muscleList.txt", 5),
    "duplicate_body": ("bodyList.txt", 7),
    "zero_length_muscle": ("lat.landmarkAscii", 17),
    "landmark_typo": ("lat.landmarkAscii", 16),
    "landmark_huge": ("lat.landmarkAscii", 16),
    "negative_max_force": ("peck_muscles.csv", 8),
    "missing_max_force": ("peck_muscles.csv", 11),
    "csv_missing_column": ("pennation.csv", 2),
    "pennation_90_degrees": ("pennation.csv", 6),
}
# The kinds of TMJ the FMU tests run on: the two-DOF FMU, and the saloon door's (variant saloon-path).
FMU_KINDS = ("two-dof", "saloon-path")
FMI_VERSIONS = (2, 3)


def model_folder_with(tmp_path: Path, case: str) -> Path:
    """A copy of the embedded model (links) with the fixture's one file in place of its own."""
    folder = tmp_path / "model"
    folder.mkdir()
    for entry in hannam2008_folder().iterdir():
        (folder / entry.name).symlink_to(entry)
    for replacement in (FIXTURES / case).iterdir():
        (folder / replacement.name).unlink(missing_ok=True)
        shutil.copyfile(replacement, folder / replacement.name)
    return folder


def pytest_configure(config):
    """OpenSim quiet for the whole run (tests import it directly too): warnings only, no log file."""
    from jawport.porting.engines.opensim import opensim_module, quiet_log_level

    opensim_module().Logger.setLevelString(quiet_log_level())


def once_per_run(tmp_path_factory, name: str, make: Callable[[Path], Any]) -> Any:
    """``make(folder)`` once per test run, whichever pytest-xdist worker asks first (pytest-xdist's
    recipe for a session fixture made once): the others wait for it and read its pickle; the
    folder, where ``make`` writes its files, is shared by the run's workers."""
    if "PYTEST_XDIST_WORKER" not in os.environ:
        return make(tmp_path_factory.mktemp(name))
    root = tmp_path_factory.getbasetemp().parent
    stored = root / f"{name}.pickle"
    with FileLock(str(root / f"{name}.lock")):
        if stored.is_file():
            return pickle.loads(stored.read_bytes())
        folder = root / name
        shutil.rmtree(folder, ignore_errors=True)  # a worker that failed half-way
        folder.mkdir()
        made = make(folder)
        stored.write_bytes(pickle.dumps(made))
        return made


# The expensive objects (the passive opening of the replica, the two porting methods' ports)
# are computed once per test run and shared; they are frozen records.
@pytest.fixture(scope="session")
def model():
    return read_artisynth_model(hannam2008_folder())


@pytest.fixture(scope="session")
def passive_lengths(model):
    """Muscle lengths (mm) after the passive opening of the DART replica."""
    from jawport.porting.methods.passive_opening import passive_opening_lengths

    return passive_opening_lengths(model)


@pytest.fixture(scope="session")
def converted_folder(tmp_path_factory) -> Path:
    """What ``jawport convert -o OUT`` writes (the embedded model, its defaults); read-only for tests."""
    from jawport.cli import main

    def convert(folder: Path) -> Path:
        assert main(["convert", "-o", str(folder / "out")]) == 0
        return folder / "out"
    return once_per_run(tmp_path_factory, "convert", convert)


@pytest.fixture(scope="session")
def thesis_port(model, passive_lengths):
    """What ``jawport convert`` ports by default: the thesis workflow, two-DOF TMJ."""
    from jawport.porting.methods.catalogue import port

    return port(model, "passive-opening", "two-dof", passive_lengths)


@pytest.fixture(scope="session")
def fit_port(model, passive_lengths, tmp_path_factory):
    """``jawport convert --porting fit``: the force-length fit, two-DOF TMJ."""
    from jawport.porting.methods.catalogue import port

    return once_per_run(tmp_path_factory, "fit_port", lambda _: port(model, "fit", "two-dof", passive_lengths))


@pytest.fixture(scope="session")
def saloon_ports(model, passive_lengths):
    """The thesis workflow's ports with each saloon-door TMJ: variant -> ported model."""
    from jawport.joints.saloon import VARIANTS
    from jawport.porting.methods.catalogue import port

    return {variant: port(model, "passive-opening", variant, passive_lengths) for variant in VARIANTS}


@pytest.fixture(scope="session")
def saloon_fmu(saloon_ports, tmp_path_factory):
    """The FMU of a saloon-door port, built once on first use: saloon_fmu(variant, fmi_version)."""
    from jawport.fmu.build import build_fmu

    folder = tmp_path_factory.mktemp("saloon_fmus")
    built = {}

    def build(variant: str, version: int):
        if (variant, version) not in built:
            built[variant, version] = build_fmu(saloon_ports[variant], folder / f"{variant}_fmi{version}.fmu", version)
        return built[variant, version]
    return build


@pytest.fixture(scope="session")
def rest_length_port(model):
    """The thesis workflow with the rest (ICP) lengths in place of the passive opening's, two-DOF
    TMJ: the port the FMU tests build (no replica run)."""
    from jawport.porting.methods.thesis import port_thesis_workflow

    return port_thesis_workflow(model, None)


@pytest.fixture(scope="session")
def rest_length_fmus(rest_length_port, tmp_path_factory):
    """The FMUs of ``rest_length_port``: FMI version -> FmuBuild (read-only for tests)."""
    from jawport.fmu.build import build_fmu

    def build(folder: Path) -> dict:
        return {version: build_fmu(rest_length_port, folder / f"hannam2008_fmi{version}.fmu", version)
                for version in FMI_VERSIONS}
    return once_per_run(tmp_path_factory, "rest_length_fmus", build)


@pytest.fixture(scope="session")
def jawdemo_model(model):
    """The model in ArtiSynth's JawDemo configuration (``--artisynth jawdemo``)."""
    return model.configured("jawdemo")


@pytest.fixture(scope="session")
def jawdemo_fit_port(jawdemo_model, tmp_path_factory):
    """``jawport convert --artisynth jawdemo --porting fit``: the force-length fit, two-DOF TMJ on
    the straight path, with the bite contact."""
    from jawport.porting.methods.catalogue import port
    from jawport.porting.methods.passive_opening import passive_opening_lengths

    return once_per_run(tmp_path_factory, "jawdemo_fit_port", lambda _: port(
        jawdemo_model, "fit", "two-dof", passive_opening_lengths(jawdemo_model)))


@pytest.fixture(scope="session")
def jawdemo_conversion(jawdemo_fit_port, tmp_path_factory) -> Path:
    """What ``jawport convert --artisynth jawdemo --porting fit -o OUT`` writes (the port the plants
    load, the configuration of ArtiSynth's recordings); read-only for tests."""
    from jawport.porting.conversion import convert

    def write(folder: Path) -> Path:
        convert(jawdemo_fit_port, hannam2008_folder(), folder / "jawdemo",
                {"artisynth": "jawdemo", "porting": "fit", "tmj": "two-dof"})
        return folder / "jawdemo"
    return once_per_run(tmp_path_factory, "jawdemo_conversion", write)


@pytest.fixture(scope="session")
def jawdemo_fmus(jawdemo_fit_port, tmp_path_factory):
    """The FMUs of ``jawdemo_fit_port``: FMI version -> FmuBuild (read-only for tests)."""
    from jawport.fmu.build import build_fmu

    def build(folder: Path) -> dict:
        return {version: build_fmu(jawdemo_fit_port, folder / f"jawdemo_fmi{version}.fmu", version)
                for version in FMI_VERSIONS}
    return once_per_run(tmp_path_factory, "jawdemo_fmus", build)


@pytest.fixture(scope="module", params=FMU_KINDS)
def fmu_kind(request):
    """Each kind of TMJ the FMU tests of a module run on, in turn."""
    return request.param


@pytest.fixture(scope="module")
def kind_fmus(fmu_kind, request):
    """The FMUs (FMI 2 and 3) of ``fmu_kind``: the two-DOF ones of ``rest_length_fmus``, or
    ``saloon_fmu``'s (the saloon-door ports are only made when a test asks for them)."""
    if fmu_kind == "two-dof":
        return request.getfixturevalue("rest_length_fmus")
    saloon_fmu = request.getfixturevalue("saloon_fmu")
    return {version: saloon_fmu(fmu_kind, version) for version in FMI_VERSIONS}


@pytest.fixture(scope="session")
def converted_fmu(converted_folder, tmp_path_factory) -> Path:
    """What ``jawport fmu build OUT`` writes for ``converted_folder`` (FMI 2); read-only for tests."""
    from jawport.cli import main

    def build(folder: Path) -> Path:
        assert main(["fmu", "build", str(converted_folder), "-o", str(folder / "hannam2008.fmu")]) == 0
        return folder / "hannam2008.fmu"
    return once_per_run(tmp_path_factory, "converted_fmu", build)


# The masseters' clench of issue 21 (0.5 s) on every engine of the default (jawmodel) conversion.
CLENCH = ((("ldm", 1.0), ("rdm", 1.0), ("lsm", 1.0), ("rsm", 1.0)), 0.5)


@pytest.fixture(scope="session")
def clench_runs(converted_folder, converted_fmu, tmp_path_factory) -> dict:
    """engine -> run of :data:`CLENCH` on the default conversion (the teeth stop it)."""
    from jawport.validation.bite import conversion_runs

    return once_per_run(tmp_path_factory, "clench_runs", lambda _: conversion_runs(converted_folder, converted_fmu,
                                                                                   *CLENCH))


@pytest.fixture(scope="session")
def maximal_bite_runs(converted_folder, converted_fmu, tmp_path_factory) -> dict:
    """engine -> run of all closers at 1 on the default conversion (jawport.validation.bite)."""
    from jawport.validation.bite import maximal_bite_runs

    return once_per_run(tmp_path_factory, "maximal_bite_runs", lambda _: maximal_bite_runs(converted_folder,
                                                                                           converted_fmu))
