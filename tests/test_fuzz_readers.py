"""Every reader on mutated valid files: it reads them or refuses them with a ConversionError naming
the file and a line of it; no other exception escapes.

Each test draws files from :func:`fuzzing.mutated` (byte, token, line and, for XML, element
mutations of the seeds). ``$JAWPORT_FUZZ_EXAMPLES`` sets the cases per reader (default 50, the
short run of ``make test``; ``make fuzz`` runs 10,000); with ``$JAWPORT_FUZZ_SUMMARY`` set to a
path, the counts (cases, files read, files refused) are written there as JSON.
"""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from fuzzing import mutated
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jawport.ground.errors import ConversionError
from jawport.models.shipped import hannam2008_folder
from jawport.porting.artisynth import model as artisynth_model
from jawport.porting.artisynth import readers

EXAMPLES = int(os.environ.get("JAWPORT_FUZZ_EXAMPLES", "50"))
SHORT_RUN = 200
FUZZ = settings(max_examples=EXAMPLES, deadline=None, database=None, derandomize=EXAMPLES <= SHORT_RUN,
                suppress_health_check=list(HealthCheck), print_blob=True)
MODEL = hannam2008_folder()
LANDMARKS = tuple(sorted(MODEL.glob("*.landmarkAscii")))
OBJ_HEADER = (MODEL / "cranium_t.obj").read_text().splitlines()[:4]
OBJ_VERTICES = [line for line in (MODEL / "cranium_t.obj").read_text().splitlines() if line.startswith("v ")][:8]


def _seeds(*paths: Path) -> tuple[bytes, ...]:
    return tuple(Path(p).read_bytes() for p in paths)


def obj_seeds() -> tuple[bytes, ...]:
    """Small valid meshes: the shipped files' header and vertices, faces in OBJ's spellings."""
    faces = (["f 1 2 3", "f 1 3 4", "f 5 6 7 8"], ["f 1/1/1 2/2/2 3/3/3", "f 4//4 5//5 6//6"],
             ["f -1 -2 -3", "f -4 -5 -6 -7"], ["g jaw", "usemtl bone", "s 1", "f 1/1 2/2 3/3", "f 6 7 8"])
    extras = ["vn 0 0 1", "vt 0.5 0.5", "# a comment"]
    return tuple("\n".join(OBJ_HEADER + OBJ_VERTICES + extras + f).encode() + b"\n" for f in faces)


# ---------------------------------------------------------------- the tally of cases


class Tally(dict):
    """Cases per reader (a short repr keeps hypothesis's reports readable)."""

    def __repr__(self) -> str:
        return f"Tally({len(self)} readers)"


@pytest.fixture(scope="session")
def tally():
    counts: dict[str, dict[str, int]] = Tally()
    yield counts
    target = os.environ.get("JAWPORT_FUZZ_SUMMARY")
    if target:
        Path(target).parent.mkdir(parents=True, exist_ok=True)
        Path(target).write_text(json.dumps({"examples_per_reader": EXAMPLES, "readers": counts}, indent=1) + "\n")


@pytest.fixture(scope="session")
def fuzz_folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


def line_count(data: bytes) -> int:
    text = data.decode("utf-8", "replace")
    return max(text.count("\n"), len(text.splitlines())) + 1


def read_or_refuse(name: str, tally: dict, read, path: Path, data: bytes, where=None) -> None:
    """Write ``data`` to ``path`` and read it: success, or a ConversionError naming a file and line."""
    counts = tally.setdefault(name, {"cases": 0, "read": 0, "refused": 0})
    counts["cases"] += 1
    path.write_bytes(data)
    try:
        read(path)
    except ConversionError as error:
        counts["refused"] += 1
        assert error.line is not None, f"no line: {error}"
        if where is None:
            assert error.path == path, error
            assert 1 <= error.line <= line_count(data), error
        else:
            assert where(error.path), error
            assert error.line >= 1, error
        assert "\n" not in str(error), error
    else:
        counts["read"] += 1


# ---------------------------------------------------------------- ArtiSynth's text files


@FUZZ
@given(data=mutated(_seeds(*LANDMARKS)))
def test_landmark_files(data, tally, fuzz_folder):
    read_or_refuse("landmarks", tally, readers.read_landmarks, fuzz_folder / "lat.landmarkAscii", data)


@FUZZ
@given(data=mutated(_seeds(MODEL / "muscleInfo.txt")))
def test_muscle_info_tables(data, tally, fuzz_folder):
    read_or_refuse("muscle_info", tally, readers.read_muscle_info, fuzz_folder / "muscleInfo.txt", data)


@FUZZ
@given(data=mutated(_seeds(MODEL / "muscleGroupsInfo.txt")))
def test_muscle_group_tables(data, tally, fuzz_folder):
    read_or_refuse("muscle_groups", tally, readers.read_muscle_groups, fuzz_folder / "muscleGroupsInfo.txt", data)


@FUZZ
@given(data=mutated(_seeds(MODEL / "bodyList.txt", MODEL / "bodyListAll.txt")))
def test_body_lists(data, tally, fuzz_folder):
    read_or_refuse("body_list", tally, readers.read_body_list, fuzz_folder / "bodyList.txt", data)


@FUZZ
@given(data=mutated(_seeds(MODEL / "muscleList.txt", MODEL / "muscleListAll.txt", MODEL / "openerMuscleList.txt",
                           MODEL / "closerMuscleList.txt")))
def test_muscle_lists(data, tally, fuzz_folder):
    read_or_refuse("muscle_list", tally, readers.read_name_list, fuzz_folder / "muscleList.txt", data)


@FUZZ
@given(data=mutated(obj_seeds()))
def test_obj_meshes(data, tally, fuzz_folder):
    read_or_refuse("obj", tally, readers.read_obj, fuzz_folder / "mesh.obj", data)


OBJ_FIELD = st.one_of(st.sampled_from(["1", "-1", "0", "+2", "1_0", "3/1/2", "1e3", "nan", "inf", "-0.0", "1e400",
                                        "٣", "4294967297", " "]),
                      st.text(alphabet="0123456789+-.eE_/na", min_size=1, max_size=8))


@FUZZ
@given(kind=st.sampled_from(["v", "f"]), fields=st.lists(OBJ_FIELD, max_size=6), vertex_count=st.integers(0, 12))
def test_the_quick_obj_line_reader_agrees_with_the_careful_one_wherever_it_answers(kind, fields, vertex_count):
    """read_obj reads each line the quick way first, the careful way where the quick way gives None."""
    from jawport.ground.text_lines import SourceLine

    line = SourceLine(Path("mesh.obj"), 1, (kind, *fields))
    quick = readers._plain_vertex(list(line.fields)) if kind == "v" else \
        readers._plain_triangles(list(line.fields), vertex_count)
    if quick is None:
        return
    careful = readers._vertex(line) if kind == "v" else readers._triangles(line, vertex_count)
    assert quick == careful


@FUZZ
@given(data=mutated(_seeds(MODEL / "peck_muscles.csv")))
def test_peck_tables(data, tally, fuzz_folder):
    read_or_refuse("peck_csv", tally, artisynth_model.read_peck_table, fuzz_folder / "peck_muscles.csv", data)


@FUZZ
@given(data=mutated(_seeds(MODEL / "pennation.csv")))
def test_pennation_tables(data, tally, fuzz_folder):
    read_or_refuse("pennation_csv", tally, artisynth_model.read_pennation_table, fuzz_folder / "pennation.csv", data)


# ---------------------------------------------------------------- one file of a model folder


FOLDER_FILES = ("muscleInfo.txt", "muscleList.txt", "muscleGroupsInfo.txt", "bodyList.txt", "peck_muscles.csv",
                "pennation.csv", "jawFixedMarkers.landmarkAscii", "maxillaFixedMarkers.landmarkAscii",
                "hyoidFixedMarkers.landmarkAscii", "lat.landmarkAscii", "lsp.landmarkAscii")
FOLDER_SEEDS = {name: _seeds(MODEL / name) for name in FOLDER_FILES}


@pytest.fixture(scope="session")
def model_copy(tmp_path_factory) -> Path:
    """The embedded model as links, with meshes read once (a mutated file is never a mesh here)."""
    folder = tmp_path_factory.mktemp("fuzz-model")
    for entry in MODEL.iterdir():
        (folder / entry.name).symlink_to(entry)
    return folder


READ_OBJ = readers.read_obj


@functools.lru_cache(maxsize=None)
def _mesh(path: Path):
    return READ_OBJ(path)


def read_model_and_joints(folder: Path) -> None:
    from jawport.porting.ported.tmj import TMJ_KINDS, artisynth_tmj_of, tmj_of

    model = artisynth_model.read_artisynth_model(folder)
    for kind in TMJ_KINDS:
        tmj_of(model, kind)
    artisynth_tmj_of(model)


@FUZZ
@given(choice=st.sampled_from(FOLDER_FILES).flatmap(
    lambda name: mutated(FOLDER_SEEDS[name]).map(lambda data: (name, data))))
def test_model_folders_with_one_mutated_file(choice, tally, model_copy):
    name, data = choice
    target = model_copy / name
    target.unlink()
    try:
        with mock.patch.object(readers, "read_obj", _mesh):
            read_or_refuse("model_folder", tally, lambda _: read_model_and_joints(model_copy), target, data,
                           where=lambda path: path is not None and Path(path).parent == model_copy)
    finally:
        target.unlink(missing_ok=True)
        target.symlink_to(MODEL / name)


def _raw_seeds() -> tuple[bytes, ...]:
    """The first rows of chewing recordings' output probes (a 3-vector, a scalar, 8 constraint forces)."""
    names = ("leftchew/incisorDisp.raw", "leftchew/rightBolusForce.raw", "hingeopenchew/jawConForces.raw")
    folder = MODEL.parent / "artisynth_recordings"
    return tuple(b"".join((folder / name).read_bytes().splitlines(keepends=True)[:12]) for name in names)


@FUZZ
@given(data=mutated(_raw_seeds()))
def test_recorded_output_probes(data, tally, fuzz_folder):
    from jawport.porting.artisynth.chewing import read_raw_table

    read_or_refuse("raw_output_probe", tally, read_raw_table, fuzz_folder / "incisorDisp.raw", data)


WHOLE_MODEL_FILES = ("bodyListAll.txt", "muscleListAll.txt", "peck_muscles.csv", "lthMem.landmarkAscii",
                     "lctrMem.landmarkAscii", "thyroidFixedMarkers.landmarkAscii", "lth.landmarkAscii",
                     "lsteh.landmarkAscii")
WHOLE_MODEL_SEEDS = {name: _seeds(MODEL / name) for name in WHOLE_MODEL_FILES}


@FUZZ
@given(choice=st.sampled_from(WHOLE_MODEL_FILES).flatmap(
    lambda name: mutated(WHOLE_MODEL_SEEDS[name]).map(lambda data: (name, data))))
def test_whole_model_folders_with_one_mutated_file(choice, tally, model_copy):
    name, data = choice
    target = model_copy / name
    target.unlink()
    try:
        with mock.patch.object(readers, "read_obj", _mesh):
            read_or_refuse("whole_model_folder", tally,
                           lambda _: artisynth_model.read_artisynth_model(model_copy, artisynth="jawlarynxdemo"),
                           target, data, where=lambda path: path is not None and Path(path).parent == model_copy)
    finally:
        target.unlink(missing_ok=True)
        target.symlink_to(MODEL / name)


# ---------------------------------------------------------------- what jawport writes, read back


class SeedFiles(dict):
    """Seed files by reader (a short repr keeps hypothesis's reports readable)."""

    def __repr__(self) -> str:
        return f"SeedFiles({', '.join(self)})"


@pytest.fixture(scope="session")
def written_models(converted_folder, model, passive_lengths, tmp_path_factory) -> dict[str, tuple[bytes, ...]]:
    """The .skel and .osim of a conversion (two-DOF TMJ) and of a saloon-door port."""
    from jawport.porting.formats.opensim import write_opensim_model
    from jawport.porting.formats.skel import write_skel
    from jawport.porting.methods.catalogue import port

    folder = tmp_path_factory.mktemp("fuzz-seeds")
    saloon = port(model, "passive-opening", "saloon-path", passive_lengths)
    osim = write_opensim_model(saloon, folder).osim
    skel = write_skel(saloon, folder / "saloon.skel")
    return SeedFiles(skel=_seeds(converted_folder / "hannam2008.skel", skel),
                     osim=_seeds(converted_folder / "hannam2008.osim", osim),
                     manifest=_seeds(converted_folder / "manifest.json"))


@FUZZ
@given(data=st.data())
def test_skel_files_read_back(data, tally, fuzz_folder, written_models):
    from jawport.porting.formats.skel import read_port_spec

    document = data.draw(mutated(written_models["skel"], xml=True))
    read_or_refuse("skel", tally, read_port_spec, fuzz_folder / "model.skel", document)


@FUZZ
@given(data=st.data())
def test_osim_files_read_back(data, tally, fuzz_folder, written_models):
    from jawport.porting.formats.osim_read import read_osim_outline

    document = data.draw(mutated(written_models["osim"], xml=True))
    read_or_refuse("osim", tally, read_osim_outline, fuzz_folder / "model.osim", document)


@pytest.fixture(scope="session")
def conversion_copy(converted_folder, tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("fuzz-conversion")
    for entry in converted_folder.iterdir():
        if entry.name != "manifest.json":
            (folder / entry.name).symlink_to(entry)
    return folder


def read_conversion_fields(path: Path) -> None:
    from jawport.porting.conversion import read_conversion

    conversion = read_conversion(path.parent)
    conversion.porting_method, conversion.tmj_kind, conversion.artisynth, conversion.passive_lengths_mm


@FUZZ
@given(data=st.data())
def test_conversion_manifests(data, tally, conversion_copy, written_models):
    document = data.draw(mutated(written_models["manifest"]))
    read_or_refuse("manifest", tally, read_conversion_fields, conversion_copy / "manifest.json", document)


# ---------------------------------------------------------------- storage and motion files


def storage_seeds() -> tuple[bytes, ...]:
    from jawport.porting.formats.storage import storage_text

    times = np.linspace(0.0, 0.02, 5)
    markers = storage_text("hannam2008_markers", times, {"lowerincisor_tx": np.sin(times), "lowerincisor_ty": -times,
                                                         "ltmj_tz": np.cos(times)})
    motion = storage_text("jaw_motion", times, {"tmj_opening": 10 * times, "tmj_protrusion": times}, in_degrees=True)
    opensim_header = ("Coordinates\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\n\nUnits are S.I. units "
                      "(second, meters, Newtons, ...)\n\nendheader\ntime\ttmj_opening\ttmj_protrusion\n"
                      "0\t0\t0\n0.01\t1.5\t0.0001\n0.02\t3\t0.0002\n")
    return markers.encode(), motion.encode(), opensim_header.encode()


@FUZZ
@given(data=mutated(storage_seeds()))
def test_storage_and_motion_files(data, tally, fuzz_folder):
    from jawport.porting.formats.storage import read_storage

    read_or_refuse("storage", tally, read_storage, fuzz_folder / "motion.sto", data)


def test_the_seeds_are_valid_files(fuzz_folder, written_models):
    """Unmutated, every seed reads: the mutations start from files the readers accept."""
    from jawport.porting.formats.osim_read import read_osim_outline
    from jawport.porting.formats.skel import read_port_spec
    from jawport.porting.formats.storage import read_storage

    for data in obj_seeds():
        (fuzz_folder / "seed.obj").write_bytes(data)
        assert len(readers.read_obj(fuzz_folder / "seed.obj").faces) >= 2
    for data in storage_seeds():
        (fuzz_folder / "seed.sto").write_bytes(data)
        assert read_storage(fuzz_folder / "seed.sto")[0].size in (3, 5)
    from jawport.inverse.opensim.motion import read_motion
    from jawport.porting.artisynth.probes import read_probe

    for suffix, data in probe_file_seeds():
        (fuzz_folder / f"seed{suffix}").write_bytes(data)
        assert read_probe(fuzz_folder / f"seed{suffix}").values.shape[0] >= 2
    for data in motion_seeds():
        (fuzz_folder / "seed.mot").write_bytes(data)
        assert read_motion(fuzz_folder / "seed.mot").times_s.size >= 5
    for data in written_models["skel"]:
        (fuzz_folder / "seed.skel").write_bytes(data)
        assert len(read_port_spec(fuzz_folder / "seed.skel").muscles) == 24
    for data in written_models["osim"]:
        (fuzz_folder / "seed.osim").write_bytes(data)
        assert len(read_osim_outline(fuzz_folder / "seed.osim").muscles) == 24


# ---------------------------------------------------------------- ArtiSynth probes and OpenSim motions


RECORDINGS = MODEL.parent / "artisynth_recordings"


def _head(path: Path, lines: int) -> bytes:
    return ("\n".join(path.read_text().splitlines()[:lines]) + "\n").encode()


def motion_seeds() -> tuple[bytes, ...]:
    from jawport.porting.formats.storage import storage_text

    times = np.linspace(0.0, 0.07, 8)
    jaw = storage_text("jaw_motion", times, {"tmj_opening": 10 * times, "tmj_protrusion": times}, in_degrees=True)
    return _head(MODEL.parent / "arm26" / "arm26_InverseKinematics.mot", 22), jaw.encode()


@FUZZ
@given(data=mutated(motion_seeds()))
def test_opensim_motion_files(data, tally, fuzz_folder):
    from jawport.inverse.opensim.motion import read_motion

    read_or_refuse("motion", tally, read_motion, fuzz_folder / "motion.mot", data)


# ---------------------------------------------------------------- ArtiSynth probe files, .art files, ExternalLoads


PROBES = Path(__file__).parent / "fixtures" / "probes"
LOADS = Path(__file__).parent / "fixtures" / "external_loads"


def probe_file_seeds() -> tuple[tuple[str, bytes], ...]:
    stiffness = RECORDINGS / "stiffness"
    inverse = RECORDINGS / "inverse"
    texts = (PROBES / "linear_explicit.txt", PROBES / "step_implicit.txt")
    recorded = (stiffness / "incforce.txt", inverse / "target_positions.txt", inverse / "computed_excitations.txt",
                inverse / "tracked_positions.txt")
    return (*((".txt", p.read_bytes()) for p in texts), *((".txt", _head(p, 8)) for p in recorded),
            (".txt", b"0 1000000000 1.0\nStep 2 explicit\n0 1 2\n0.5 3 4\n"),
            (".raw", (PROBES / "headerless.raw").read_bytes()), (".raw", _head(stiffness / "incDisp.raw", 10)))


@FUZZ
@given(choice=st.sampled_from(probe_file_seeds()).flatmap(
    lambda seed: mutated((seed[1],)).map(lambda data: (seed[0], data))))
def test_artisynth_probe_files(choice, tally, fuzz_folder):
    from jawport.porting.artisynth.probe_interpolation import DEFAULT_RULE
    from jawport.porting.artisynth.probes import read_probe

    suffix, data = choice

    def read_and_sample(path):
        probe = read_probe(path)
        probe.values_at(np.linspace(probe.start_s, probe.stop_s, 5), DEFAULT_RULE)

    read_or_refuse("probe", tally, read_and_sample, fuzz_folder / f"probe{suffix}", data)


ART_SEEDS = _seeds(RECORDINGS / "stiffness" / "0probes.art", RECORDINGS / "inverse" / "0probes.art")


@FUZZ
@given(data=mutated(ART_SEEDS))
def test_art_probe_bindings(data, tally, fuzz_folder):
    from jawport.porting.artisynth.probe_bindings import read_probe_bindings

    def read_and_bind(path):
        for binding in read_probe_bindings(path):
            binding.channels(3)

    read_or_refuse("art_bindings", tally, read_and_bind, fuzz_folder / "0probes.art", data)


@pytest.fixture(scope="session")
def loads_folder(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("fuzz-loads")
    for name in ("loads.mot", "hand_load.mot"):
        (folder / name).write_bytes((LOADS / name).read_bytes())
    return folder


LOADS_SEEDS = tuple((name, (LOADS / name).read_bytes(), (LOADS / data).read_bytes())
                    for name, data in (("loads.xml", "loads.mot"), ("hand_load.xml", "hand_load.mot")))


@FUZZ
@given(choice=st.tuples(st.sampled_from(LOADS_SEEDS), st.booleans()).flatmap(
    lambda pick: mutated((pick[0][1] if pick[1] else pick[0][2],), xml=pick[1]).map(
        lambda data: (pick[0], pick[1], data))))
def test_external_loads_files(choice, tally, loads_folder):
    from jawport.porting.formats.external_loads import read_external_loads

    (name, xml, mot), mutate_xml, data = choice
    data_name = name.replace(".xml", ".mot")
    (loads_folder / name).write_bytes(xml)
    target = loads_folder / (name if mutate_xml else data_name)
    try:
        read_or_refuse("external_loads", tally, lambda _: read_external_loads(loads_folder / name), target, data,
                       where=lambda path: path is not None and Path(path).parent == loads_folder)
    finally:
        (loads_folder / data_name).write_bytes(mot)


def controls_seeds() -> tuple[bytes, ...]:
    from jawport.porting.formats.storage import storage_text

    times = np.linspace(0.0, 0.5, 6)
    columns = {"lat": 0.5 * times, "/forceset/rat": 1 - times, "lad": 0 * times}
    return (storage_text("controls", times, columns).encode(),
            (Path(__file__).parent / "fixtures" / "controls" / "constant.sto").read_bytes())


@FUZZ
@given(data=mutated(controls_seeds()))
def test_controls_files(data, tally, fuzz_folder):
    from jawport.porting.formats.controls import read_controls

    def read_and_bind(path):
        controls = read_controls(path)
        controls.schedule(["lat", "rat", "lad", "rad"])(0.25)

    read_or_refuse("controls", tally, read_and_bind, fuzz_folder / "controls.sto", data)


@pytest.fixture(scope="session")
def chewing_folder(tmp_path_factory) -> Path:
    """The leftchew and hingeopenchew probe data files, beside which the mutated .art files are read."""
    folder = tmp_path_factory.mktemp("fuzz-chewing")
    for recording in ("leftchew", "hingeopenchew"):
        for data in (RECORDINGS / recording).glob("*.txt"):
            (folder / data.name).write_bytes(data.read_bytes())
    return folder


EXCITATION_ART_SEEDS = _seeds(RECORDINGS / "leftchew" / "leftchew.art",
                              RECORDINGS / "hingeopenchew" / "1hingeopenchewtrans.art")


@FUZZ
@given(data=mutated(EXCITATION_ART_SEEDS))
def test_art_excitation_sets(data, tally, chewing_folder):
    from jawport.porting.artisynth.excitation_probes import art_excitations

    with mock.patch.dict(os.environ, {"JAWPORT_MAX_ROWS": "20000"}):
        read_or_refuse("art_excitations", tally, lambda path: art_excitations(path, 0.01), chewing_folder / "chew.art",
                       data, where=lambda path: path is not None)


def test_every_reader_ran_its_cases(tally):
    """Runs last in this module: each reader saw the configured number of cases (or more, when shrinking)."""
    if len(tally) < 19:
        pytest.skip("a selection of the fuzz tests ran")
    assert all(counts["cases"] >= EXAMPLES for counts in tally.values()), tally
