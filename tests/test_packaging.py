"""The package as users get it: a wheel that installs and runs without the repository."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[1]
PACKAGE_FOLDERS = {"jawport": "jawport", "porting": "jawport/porting", "models": "jawport/models",
                   "joints": "jawport/joints", "muscles": "jawport/muscles", "inverse": "jawport/inverse",
                   "fmu": "jawport/fmu"}
BUILD_NOISE = ("warning", "deprecat", "!!")
# Building the wheel (a fresh setuptools for the build) and a fresh virtual environment take
# half a minute: `make test-slow`, which CI runs after `make test`.
pytestmark = pytest.mark.slow


SOURCE_NOISE = shutil.ignore_patterns(".git", ".venv", "out", "build", "dist", "*.egg-info", "__pycache__",
                                      ".pytest_cache", "*.fmu", "*.so")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> tuple[Path, str]:
    """The wheel pip builds from a copy of the sources (a build leaves nothing in the repository)."""
    source = tmp_path_factory.mktemp("source") / "jawport"
    shutil.copytree(REPOSITORY, source, ignore=SOURCE_NOISE)
    folder = tmp_path_factory.mktemp("dist")
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "--wheel-dir", str(folder),
                            str(source)], capture_output=True, text=True, cwd=folder)
    assert built.returncode == 0, built.stderr
    (path,) = folder.glob("jawport-*.whl")
    return path, built.stdout + built.stderr


def test_the_wheel_builds_without_warnings(wheel):
    _, output = wheel
    noisy = [line for line in output.splitlines() if any(word in line.lower() for word in BUILD_NOISE)]
    assert noisy == []


def test_the_wheel_holds_every_module_and_data_file_of_the_folders(wheel):
    names = set(zipfile.ZipFile(wheel[0]).namelist())
    expected = set()
    for folder, installed in PACKAGE_FOLDERS.items():
        for path in (REPOSITORY / folder).rglob("*"):
            if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc":
                expected.add(f"{installed}/{path.relative_to(REPOSITORY / folder).as_posix()}")
    assert expected - names == set()
    assert any(n.endswith(".dist-info/LICENSE") or "licenses" in n for n in names) or \
        "License-Expression: BSD-3-Clause" in zipfile.ZipFile(wheel[0]).read(
            next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> Path:
    """A fresh virtual environment with the wheel; its dependencies come from the test's environment."""
    venv = tmp_path_factory.mktemp("venv")
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    site = Path(subprocess.run([str(venv / "bin" / "python"), "-c",
                                "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    # a plain path entry: the test environment's own .pth files (its editable jawport) are not processed
    (site / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet", "--no-deps", str(wheel[0])],
                   check=True)
    return venv


def _run(venv: Path, *arguments: str, cwd: Path) -> subprocess.CompletedProcess:
    environment = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    return subprocess.run([str(venv / "bin" / "jawport"), *arguments], capture_output=True, text=True, cwd=cwd,
                          env=environment)


def test_the_installed_package_is_the_wheels_not_the_repositorys(installed, tmp_path):
    found = subprocess.run([str(installed / "bin" / "python"), "-c", "import jawport; print(jawport.__file__)"],
                           capture_output=True, text=True, cwd=tmp_path, check=True).stdout.strip()
    assert Path(found).is_relative_to(installed) and not Path(found).is_relative_to(REPOSITORY)


def test_the_installed_command_converts_and_builds_the_fmu(installed, tmp_path):
    converted = _run(installed, "convert", "-o", "out", cwd=tmp_path)
    assert converted.returncode == 0, converted.stderr
    assert (tmp_path / "out" / "hannam2008.osim").is_file() and (tmp_path / "out" / "manifest.json").is_file()
    built = _run(installed, "fmu", "build", "out", "-o", "out/hannam2008.fmu", cwd=tmp_path)
    assert built.returncode == 0, built.stderr
    assert zipfile.is_zipfile(tmp_path / "out" / "hannam2008.fmu")
