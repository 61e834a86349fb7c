"""The API is the command line's only front door: each subcommand parses its arguments, calls one
``jawport.api`` function and prints what it returns."""

from __future__ import annotations

import types
import typing
from pathlib import Path

import pytest

import jawport
import jawport.api as api
from jawport.cli import build_parser, command_parsers, main
from jawport.ground.errors import EXIT_INPUT, ModelError
from jawport.models.shipped import artisynth_recordings_folder

# subcommand -> (its arguments, the API function it calls)
CALLS = {
    "convert": (["convert", "-o", "{out}"], "convert_artisynth"),
    "convert --artisynth jawlarynxdemo": (["convert", "--artisynth", "jawlarynxdemo", "-o", "{out}"],
                                          "convert_whole_model"),
    "simulate": (["simulate", "{model}", "--engine", "dart", "--duration", "0.01", "-o", "{out}"], "simulate"),
    "compare": (["compare", "{model}", "{model}"], "compare"),
    "fmu build": (["fmu", "build", "{model}", "-o", "{out}.fmu"], "build_fmu"),
    "fmu crosscheck": (["fmu", "crosscheck", "{out}"], "write_fmu_crosscheck"),
    "fmu ssp": (["fmu", "ssp", "{out}.ssp"], "write_fmu_ssp"),
    "inverse": (["inverse", "toy", "-o", "{out}"], "run_inverse"),
    "inverse on an OpenSim model": (["inverse", "handle-force-target", "-o", "{out}"], "run_opensim_inverse"),
    "sweep": (["sweep", "--example", "gape", "-o", "{out}"], "sweep"),
    "report": (["report", "--quick", "-o", "{out}"], "build_report"),
    "artisynth-probe": (["artisynth-probe", "{recordings}/stiffness/incforce.txt", "-o", "{out}.sto"],
                        "probe_storage"),
    "artisynth-probe --art": (["artisynth-probe", "--art", "{recordings}/leftchew/leftchew.art", "-o", "{out}.sto"],
                              "art_controls"),
    "artisynth-probe --jaw-orientation": (["artisynth-probe", "{recordings}/sydney/jawPosition.txt",
                                           "--jaw-orientation", "{recordings}/sydney/jawAxisangle.txt",
                                           "-o", "{out}.mot"], "jaws3d_motion"),
}


class Reached(ModelError):
    """What a stand-in for an API function raises: the command reached it."""


def _subcommands() -> set[str]:
    return {command.prog.removeprefix(f"{build_parser().prog} ") for command in command_parsers(build_parser())}


def test_every_subcommand_is_mapped_to_its_api_function():
    mapped = {name.split(" --", 1)[0].removesuffix(" on an OpenSim model") for name in CALLS}
    assert mapped == _subcommands()
    assert {function for _, function in CALLS.values()} <= set(api.__all__) == set(jawport.__all__) - {"__version__"}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_each_subcommand_calls_its_api_function(name, converted_folder, tmp_path, monkeypatch, capsys):
    arguments, function = CALLS[name]
    reached = []

    def stand_in(*args, **kwargs):
        reached.append(function)
        raise Reached(f"reached api.{function}")

    monkeypatch.setattr(api, function, stand_in)
    argv = [a.format(out=tmp_path / "out", model=converted_folder, recordings=artisynth_recordings_folder())
            for a in arguments]
    assert main(argv) == EXIT_INPUT
    assert reached == [function] and f"reached api.{function}" in capsys.readouterr().err


def test_the_api_returns_one_type_per_function():
    """Every return typed, and no ``A | B`` result a caller must sort out."""
    for name in api.__all__:
        returned = typing.get_type_hints(getattr(api, name)).get("return")
        assert returned is not None and typing.get_origin(returned) not in (typing.Union, types.UnionType), name


def test_a_jaw_study_and_an_opensim_study_each_have_their_api_function():
    with pytest.raises(ModelError, match="jawport.run_opensim_inverse runs it"):
        api.run_inverse("handle-force-target")
    with pytest.raises(ModelError, match="jawport.run_inverse runs it"):
        api.run_opensim_inverse("toy")
    assert api.run_inverse("toy", step_s=0.1).scenario == "toy"


def test_the_jaw_only_and_the_whole_model_conversions_each_have_their_api_function(tmp_path):
    with pytest.raises(ModelError, match="jawport.convert_whole_model converts it"):
        api.convert_artisynth(tmp_path / "out", artisynth="jawlarynxdemo")
    with pytest.raises(ModelError, match="jawport.convert_artisynth converts it"):
        api.convert_whole_model(tmp_path / "out", artisynth="jawmodel")
    assert not Path(tmp_path / "out").exists()
