"""The whole jaw-and-hyoid model of JawLarynxDemo (``--artisynth jawlarynxdemo``): what the reader
makes of bodyListAll.txt and muscleListAll.txt, the figures from ArtiSynth's sources, the
conversion, and one-line errors for broken inputs."""

from __future__ import annotations

import functools
import json
import math
import re
from unittest import mock

import numpy as np
import pytest
from conftest import model_folder_with
from hypothesis import given, settings
from hypothesis import strategies as st

from jawport.cli import main
from jawport.ground.errors import ConversionError, ModelError
from jawport.models.configuration import JAWLARYNXDEMO
from jawport.models.shipped import hannam2008_folder
from jawport.porting.artisynth import readers
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.simulation import replica_model

# Fixture folder -> (replaced file, line the message must point at, a fragment of the message).
WHOLE_BAD_INPUTS = {
    "whole_membrane_odd_points": ("lthMem.landmarkAscii", 5, "pairs of membrane points"),
    "whole_membrane_typo": ("lthMem.landmarkAscii", 20, "membrane 'thMem': this point lies"),
    "whole_original_body_list": ("bodyListAll.txt", 2, "maxilla_smooth.obj"),
    "whole_unknown_muscle": ("muscleListAll.txt", 4, "'xy' is not defined in muscleInfo.txt"),
    "whole_missing_peck_row": ("muscleListAll.txt", 15, "'th' has no row in peck_muscles.csv"),
}


@pytest.fixture(scope="module")
def converted_whole(tmp_path_factory):
    """One whole-model conversion (its folder) and the lines convert printed."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("whole") / "out"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["convert", "--artisynth", "jawlarynxdemo", "-o", str(out)]) == 0
    return out, printed.getvalue().splitlines()


@pytest.fixture(scope="module")
def whole_conversion(converted_whole):
    return converted_whole[0]


@pytest.fixture(scope="module")
def conversion_lines(converted_whole):
    return converted_whole[1]


READ_OBJ = readers.read_obj


@functools.lru_cache(maxsize=None)
def _mesh(path):
    return READ_OBJ(path)


@pytest.fixture
def meshes_read_once():
    """The broken-input cases read the same meshes: each is parsed once (what is tested is the file
    the case breaks)."""
    with mock.patch.object(readers, "read_obj", _mesh):
        yield


@pytest.fixture(scope="module")
def whole():
    return read_artisynth_model(hannam2008_folder(), artisynth="jawlarynxdemo")


def test_the_whole_model_has_the_four_dynamic_bodies_with_artisynths_mass_properties(whole):
    dynamic = {b.name: b for b in whole.dynamic_bodies}
    assert list(dynamic) == ["jaw", "hyoid", "thyroid", "cricoid"]
    assert {b.name for b in whole.bodies if not b.dynamic} == {"cranium", "maxilla", "sternum"}
    assert [dynamic[n].mass_kg for n in ("jaw", "hyoid", "thyroid", "cricoid")] == [0.2, 0.01, 0.047, 0.047]
    assert dynamic["thyroid"].com_mm == (0.0, 14.92, -14.24)
    assert dynamic["hyoid"].inertia_kg_mm2[1] == (0.0, 1.6109, 1.9663)
    assert whole.body("sternum").mesh is None
    assert whole.marker("hyoidRef").position_mm == (0.0, 1.6876, 7.12046)


def test_the_whole_model_has_forty_muscles_between_any_two_bodies(whole):
    assert len(whole.muscles) == 40
    pairs = {(m.origin_body, m.insertion_body) for m in whole.muscles}
    assert {("jaw", "hyoid"), ("maxilla", "hyoid"), ("hyoid", "thyroid"), ("thyroid", "cricoid"),
            ("hyoid", "sternum"), ("thyroid", "sternum"), ("cranium", "jaw")} <= pairs
    lth = whole.muscle("lth")
    assert (lth.peck.max_force_n, lth.peck.tendon_ratio) == (20.0, 0.5)
    assert lth.peck.opt_length_mm == pytest.approx(lth.rest_length_mm)
    assert whole.muscle("rsteh").peck.max_force_n == 50.0
    assert all(m.peck.damping_n_s_per_mm == pytest.approx(1e-3) for m in whole.muscles)


def test_the_membranes_are_meshes_of_strands_with_the_demos_stiffness(whole):
    kinds = [s.name.rstrip("0123456789") for s in whole.springs]
    assert {k: kinds.count(k) for k in set(kinds)} == {"lthMem": 10, "rthMem": 10, "lctrMem": 13, "rctrMem": 13,
                                                       "lphc": 1, "rphc": 1}
    membranes = [s for s in whole.springs if s.kind == "membrane"]
    assert {(s.stiffness_n_per_m, s.damping_n_s_per_m) for s in membranes} == {(385.6, 0.001)}
    assert all(s.rest_length_mm == pytest.approx(s.length_mm) for s in membranes)
    first = next(s for s in whole.springs if s.name == "lctrMem0")
    assert (first.body_a, first.body_b) == ("cricoid", "sternum")
    assert first.point_b_mm[2] == pytest.approx(-39.9111 + 10.0)  # the trachea offset, mm
    right = next(s for s in whole.springs if s.name == "rthMem3")
    left = next(s for s in whole.springs if s.name == "lthMem3")
    assert right.point_a_mm == (-left.point_a_mm[0], *left.point_a_mm[1:])
    pharynx = next(s for s in whole.springs if s.name == "lphc")
    assert (pharynx.stiffness_n_per_m, pharynx.rest_length_mm) == (200.0, 26.0)
    assert pharynx.length_mm == pytest.approx(27.88, abs=0.01)


def test_the_boluses_and_the_cricothyroid_hinge_are_artisynths(whole):
    bolus = {b.name: b for b in whole.boluses}
    assert bolus["rightbolus"].active and not bolus["leftbolus"].active
    assert (bolus["rightbolus"].contact_marker, bolus["rightbolus"].plane) == ("rbite", "RBITE")
    assert bolus["rightbolus"].stiffness_n_per_mm == pytest.approx(3.5)
    (hinge,) = whole.joints
    assert (hinge.body_a, hinge.body_b, hinge.point_mm, hinge.axis) == ("cricoid", "thyroid", (0.0, 23.0, -24.0),
                                                                      (1.0, 0.0, 0.0))


def test_the_configuration_is_jawlarynxdemos(whole):
    configuration = whole.artisynth
    assert configuration is JAWLARYNXDEMO
    assert (configuration.integrator, configuration.max_step_s, configuration.tmj_surfaces) == (
        "SymplecticEuler", 1e-4, "curved")
    assert (whole.damping_translational, whole.damping_rotational) == (20.0, 2e-4)
    assert (configuration.larynx.damping_translational_n_s_per_m,
            configuration.larynx.damping_rotational_n_m_s_per_rad) == (10.0, 1e-4)


def test_the_jaw_only_model_is_unchanged_by_the_whole_models_files():
    jaw_only = read_artisynth_model(hannam2008_folder())
    assert len(jaw_only.muscles) == 24 and [b.name for b in jaw_only.dynamic_bodies] == ["jaw"]
    assert not jaw_only.springs and not jaw_only.boluses and not jaw_only.joints
    assert "hyoidRef" not in {m.name for m in jaw_only.markers}
    assert {s.path.name for s in jaw_only.sources}.isdisjoint({"bodyListAll.txt", "muscleListAll.txt"})
    with pytest.raises(ModelError, match="cannot run as jawlarynxdemo"):
        jaw_only.configured("jawlarynxdemo")


def test_convert_writes_the_whole_models_manifest_which_the_replica_reads(whole_conversion, conversion_lines):
    out = whole_conversion
    osim_line, skel_line, manifest_line = conversion_lines
    assert "40 muscles, 48 membrane strands and springs" in manifest_line and "hannam2008.osim" in osim_line
    assert "hannam2008.skel" in skel_line
    assert sorted(p.name for p in out.iterdir()) == ["Geometry", "hannam2008.osim", "hannam2008.skel", "manifest.json"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert (manifest["artisynth"], manifest["kind"]) == ("jawlarynxdemo", "whole")
    assert {e["path"] for e in manifest["inputs"]} >= {"bodyListAll.txt", "muscleListAll.txt", "lthMem.landmarkAscii"}
    assert len(manifest["springs"]) == 48 and len(manifest["muscles"]) == 40
    assert {e["path"] for e in manifest["outputs"]} >= {"hannam2008.osim", "hannam2008.skel", "Geometry/hyoid_t.obj"}
    again = replica_model(out)
    assert again.artisynth.name == "jawlarynxdemo" and len(again.springs) == 48


@pytest.mark.parametrize("option", [["--tmj", "saloon"], ["--porting", "fit"]])
def test_the_whole_model_refuses_the_options_it_cannot_port_with(tmp_path, capsys, option):
    code = main(["convert", "--artisynth", "jawlarynxdemo", *option, "-o", str(tmp_path / "out")])
    assert code == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    assert "two-DOF TMJ and the thesis workflow" in message and not (tmp_path / "out").exists()


@pytest.mark.parametrize("case", sorted(WHOLE_BAD_INPUTS))
def test_a_broken_whole_model_input_is_one_line_exit_2_and_no_output(tmp_path, capsys, case, meshes_read_once):
    folder = model_folder_with(tmp_path, case)
    file_name, line, fragment = WHOLE_BAD_INPUTS[case]
    code = main(["convert", str(folder), "--artisynth", "jawlarynxdemo", "-o", str(tmp_path / "out")])
    assert code == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    assert re.match(rf"^jawport: error: {re.escape(str(folder / file_name))}:{line}: \S", message), message
    assert fragment in message
    assert not (tmp_path / "out").exists()


def test_a_broken_whole_model_input_is_refused_by_the_reader(tmp_path, meshes_read_once):
    folder = model_folder_with(tmp_path, "whole_membrane_odd_points")
    with pytest.raises(ConversionError, match=r"lthMem\.landmarkAscii:5: expected \(origin, insertion\) pairs"):
        read_artisynth_model(folder, artisynth="jawlarynxdemo")
    read_artisynth_model(folder)  # the jaw-only model does not read the membranes


def test_muscle_points_of_the_whole_model_lie_on_their_bodies(whole):
    for muscle in whole.muscles:
        for body, point in ((muscle.origin_body, muscle.origin_mm), (muscle.insertion_body, muscle.insertion_mm)):
            mesh = whole.body(body).mesh
            if mesh is None:
                continue
            vertices = np.asarray(mesh.vertices_mm)
            nearest = float(np.min(np.linalg.norm(vertices - np.asarray(point), axis=1)))
            assert nearest < 12.0, (muscle.name, body, nearest)
    assert math.isclose(whole.muscle("lsteh").rest_length_mm, whole.muscle("rsteh").rest_length_mm)




@pytest.mark.parametrize("command", [["fmu", "build", "{out}", "-o", "{tmp}/jaw.fmu"],
                                     ["simulate", "{out}", "--engine", "mujoco", "--duration", "0.1", "-o",
                                      "{tmp}/run"]])
def test_mujoco_and_the_fmu_refuse_the_whole_model_in_one_line_naming_its_parts(whole_conversion, tmp_path,
                                                                                capsys, command):
    capsys.readouterr()
    code = main([part.format(out=whole_conversion, tmp=tmp_path) for part in command])
    assert code == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    assert "runs on the replica, OpenSim and DART only" in message and "hyoid, thyroid, cricoid" in message
    assert "cricothyroid hinge" in message and "2 food boluses" in message
    assert list(tmp_path.iterdir()) == []


def test_the_whole_models_osim_loads_and_runs_in_opensim(whole_conversion):
    """OpenSim 4.6 loads the whole model: 40 muscles, the hyoid and thyroid on free joints, the cricoid
    pinned to the thyroid, muscles with both ends on moving bodies, 48 springs, the bolus as a stock
    force element; and it integrates 20 ms."""
    from jawport.porting.engines.opensim import opensim_module

    osim = opensim_module()
    model = osim.Model(str(whole_conversion / "hannam2008.osim"))
    state = model.initSystem()
    assert model.getMuscles().getSize() == 40 and model.getNumBodies() == 4
    joints = {model.getJointSet().get(k).getName(): model.getJointSet().get(k).getConcreteClassName()
              for k in range(model.getJointSet().getSize())}
    assert joints["hyoid_free"] == "FreeJoint" and joints["cricothyroid"] == "PinJoint"
    path = osim.GeometryPath.safeDownCast(model.getMuscles().get("lth").getPath()) if hasattr(
        osim.GeometryPath, "safeDownCast") else model.getMuscles().get("lth").getGeometryPath()
    frames_of_points = {path.getPathPointSet().get(k).getParentFrame().getName() for k in range(2)}
    assert frames_of_points == {"hyoid", "thyroid"}
    kinds = [model.getForceSet().get(k).getConcreteClassName() for k in range(model.getForceSet().getSize())]
    assert kinds.count("PointToPointSpring") == 48 and kinds.count("ExpressionBasedPointToPointForce") == 1
    manager = osim.Manager(model)
    manager.initialize(state)
    assert manager.integrate(0.02).getTime() == pytest.approx(0.02)


def test_the_whole_models_jaw_is_ported_as_the_jaw_only_model_is_with_its_bite_planes(whole_conversion,
                                                                                        converted_folder, whole):
    """The jaw muscles take the jaw-only configuration's passive-opening lengths, so their Millard
    parameters are the default conversion's; the others keep their rest lengths; the bite planes are
    the jaw-only document's bite contact, element for element."""
    from lxml import etree

    def forces(osim):
        return {e.get("name"): e for e in etree.parse(str(osim)).getroot().find("Model/ForceSet/objects")}

    mine, jaw_only = forces(whole_conversion / "hannam2008.osim"), forces(converted_folder / "hannam2008.osim")
    shared = [name for name, element in jaw_only.items() if element.tag == "Millard2012EquilibriumMuscle"]
    assert len(shared) == 24
    for name in shared:
        for field in ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
                      "pennation_angle_at_optimal"):
            assert mine[name].findtext(field) == jaw_only[name].findtext(field), (name, field)
    for name in ("bite_contact_lbite", "bite_contact_rbite"):
        assert etree.tostring(mine[name], method="c14n") == etree.tostring(jaw_only[name], method="c14n")
    lengths = json.loads((whole_conversion / "manifest.json").read_text())["porting_lengths_mm"]
    passive = json.loads((converted_folder / "manifest.json").read_text())["passive_opening_lengths_mm"]
    assert {name: lengths[name] for name in shared} == {name: passive[name] for name in shared}
    others = {m.name: m.rest_length_mm for m in whole.muscles if m.name not in shared}
    assert len(others) == 16 and {name: lengths[name] for name in others} == others


def test_the_whole_models_skel_loads_in_darts_skelparser(whole_conversion):
    import dartpy as dart

    world = dart.utils.SkelParser.readWorld(str((whole_conversion / "hannam2008.skel").resolve()))
    skeleton = world.getSkeleton(0)
    joints = {skeleton.getJoint(k).getName(): skeleton.getJoint(k).getType() for k in range(skeleton.getNumJoints())}
    assert joints == {"jaw_free": "FreeJoint", "hyoid_free": "FreeJoint", "thyroid_free": "FreeJoint",
                      "cricothyroid": "RevoluteJoint", "cranium_weld": "WeldJoint", "maxilla_weld": "WeldJoint",
                      "sternum_weld": "WeldJoint"}
    assert skeleton.getNumDofs() == 19
    hyoid = skeleton.getBodyNode("hyoid")
    assert hyoid.getMass() == pytest.approx(0.01) and skeleton.getBodyNode("cricoid").getMass() == pytest.approx(0.047)
    # dartpy gives the count of a body's markers, not the markers
    assert hyoid.getNumMarkers() == 5 and skeleton.getBodyNode("jaw").getNumMarkers() == 13


def test_the_whole_models_skel_runs_in_its_conversion_and_is_refused_in_one_line_without_it(whole_conversion,
                                                                                             tmp_path, capsys):
    """Its muscles, springs and boluses are the conversion's (the .skel has the bodies and joints only)."""
    import shutil

    assert main(["simulate", str(whole_conversion / "hannam2008.skel"), "--engine", "dart", "--duration", "0.01",
                 "-o", str(tmp_path / "run")]) == 0
    assert "hyoidRef_ty" in (tmp_path / "run" / "markers.sto").read_text(encoding="utf-8")
    alone = shutil.copy(whole_conversion / "hannam2008.skel", tmp_path / "alone.skel")
    capsys.readouterr()
    code = main(["simulate", str(alone), "--engine", "dart", "--duration", "0.01", "-o", str(tmp_path / "other")])
    assert code == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    assert "alone.skel" in message and not (tmp_path / "other").exists()


def test_the_replica_runs_a_whole_conversion_and_writes_the_hyoid_and_the_bolus(whole_conversion, tmp_path, capsys):
    from jawport.porting.formats.storage import read_storage

    out = tmp_path / "run"
    assert main(["simulate", str(whole_conversion), "--engine", "replica", "--excite", "lip=0.05", "--duration",
                 "0.01", "--report-step", "0.005", "-o", str(out)]) == 0
    assert "hyoidRef" in capsys.readouterr().out
    _, markers = read_storage(out / "markers.sto")
    assert {"hyoidRef_tx", "hyoidRef_ty", "hyoidRef_tz"} <= set(markers)
    hyoid_m = np.array([markers[f"hyoidRef_{a}"][0] for a in ("tx", "ty", "tz")])
    # ArtiSynth's (0, 1.6876, 7.12046) mm in OpenSim's frame (x anterior = -y, y up = z, z right = -x), m
    assert hyoid_m == pytest.approx([-1.6876e-3, 7.12046e-3, 0.0], abs=2e-4)
    _, forces = read_storage(out / "forces.sto")
    assert "bolus_rightbolus_force" in forces and "lth_tension" in forces


# ---------------------------------------------------------------- the whole model on DART and OpenSim


@pytest.fixture(scope="module")
def whole_dart_port(whole_conversion):
    import jawport
    from jawport.porting.engines.dart_whole import WholeDartPort

    port = jawport.load_dart_model(whole_conversion)
    assert isinstance(port, WholeDartPort) and port.skeleton.getNumDofs() == 19
    return port


def test_the_whole_dart_ports_position_rates_are_dart_s_own(whole_dart_port):
    """The free joints' positions (rotation vector, origin) move at the rates the port integrates (dr/dt =
    Jl(r)^-1 w, dp/dt = v) as DART's own integratePositions moves them; the jaw's map (opening,
    protrusion -> its free joint) has the velocities and the bias acceleration of its derivatives."""
    from jawport.porting.engines.dart_whole import rotation_vector_rate

    skeleton, rng, step = whole_dart_port.skeleton, np.random.default_rng(3), 1e-7
    for _ in range(5):
        positions, velocities = 0.4 * rng.normal(size=19), rng.normal(size=19)
        skeleton.setPositions(positions)
        skeleton.setVelocities(velocities)
        skeleton.integratePositions(step)
        rates = (skeleton.getPositions() - positions) / step
        for start in (0, 6, 12):
            assert np.allclose(rates[start:start + 3], rotation_vector_rate(positions[start:start + 3],
                                                                            velocities[start:start + 3]), atol=1e-5)
            assert np.allclose(rates[start + 3:start + 6], velocities[start + 3:start + 6], atol=1e-5)
    q, u = np.zeros((1, 15)), np.zeros((1, 15))
    q[0, :2], u[0, :2] = (0.25, 0.003), (2.0, 0.02)
    positions, velocities, _, bias = whole_dart_port.dart_state(q, u)
    later, later_velocities, _, _ = whole_dart_port.dart_state(q + step * u, u)
    assert np.allclose((later - positions)[0, :6] / step, velocities[0, :6], atol=1e-6)
    assert np.allclose((later_velocities - velocities)[0, :6] / step, bias[0, :6], atol=1e-5)


def test_the_whole_dart_port_evaluates_a_batch_of_states_as_it_evaluates_each(whole_dart_port):
    """The forward-difference Jacobian's 30 columns are one batch; each row equals the state's own
    derivative to round-off (DART's quantities that depend on the positions alone are reused along a
    batch whose positions repeat)."""
    rng = np.random.default_rng(5)
    base = whole_dart_port.initial_state()
    states = np.tile(base, (4, 1))
    states[:, :30] += 1e-3 * rng.normal(size=(4, 30))
    states[2, :15] = states[1, :15]  # a row that moves the speeds only
    states[:, 30:] = rng.uniform(0.0, 1.0, size=(4, 40))
    excitation = rng.uniform(0.0, 1.0, size=40)
    batch = whole_dart_port.derivatives(states, excitation)
    each = np.array([whole_dart_port.derivative(state, excitation) for state in states])
    assert np.abs(batch - each).max() <= 1e-9 * np.abs(each).max()


@pytest.fixture(scope="module")
def chewing_on_both_ports(whole_conversion, tmp_path_factory):
    """The first 0.2 s of leftchew's excitation probes (``artisynth-probe --art``) through ``simulate
    --controls`` on OpenSim and on DART: each run's markers.sto and forces.sto."""
    from jawport.models.shipped import artisynth_recordings_folder
    from jawport.porting.formats.storage import read_storage_table

    folder = tmp_path_factory.mktemp("whole-chewing")
    controls = folder / "leftchew.sto"
    art = artisynth_recordings_folder() / "leftchew" / "leftchew.art"
    assert main(["artisynth-probe", "--art", str(art), "-o", str(controls), "--interpolation", "pre2014",
                 "--model", str(whole_conversion)]) == 0
    runs = {}
    for engine in ("opensim", "dart"):
        out = folder / engine
        assert main(["simulate", str(whole_conversion), "--engine", engine, "--controls", str(controls),
                     "--duration", "0.2", "-o", str(out)]) == 0
        runs[engine] = {name: read_storage_table(out / name) for name in ("markers.sto", "forces.sto")}
    return runs


def test_the_whole_model_chews_on_opensim_and_dart_alike(chewing_on_both_ports):
    """The same conversion, the same controls: DART's port (ROS2 at 1 ms) follows OpenSim's integrator
    (RMS / largest distance over 0.2 s of leftchew) at the incisor to 0.015 / 0.027 mm and at the hyoid
    to 0.027 / 0.12 mm (its 0.5 ms steps move the hyoid 0.05 mm: the step's share); the muscle
    tensions, the TMJ's and the bite contact's forces agree within 1 N; both write the bolus force."""
    opensim, dart = (chewing_on_both_ports[e] for e in ("opensim", "dart"))
    figures = {}
    for marker in ("lowerincisor", "hyoidRef"):
        columns = [f"{marker}_{axis}" for axis in ("tx", "ty", "tz")]
        distance = np.linalg.norm(np.column_stack([opensim["markers.sto"].column(c) - dart["markers.sto"].column(c)
                                                   for c in columns]), axis=1) * 1e3
        figures[marker] = (float(np.sqrt(np.mean(distance**2))), float(distance.max()))
    assert figures["lowerincisor"] == pytest.approx((0.0147, 0.0269), abs=0.003)
    assert figures["hyoidRef"] == pytest.approx((0.0266, 0.1171), abs=0.005)
    forces = {name: float(np.abs(opensim["forces.sto"].column(name) - dart["forces.sto"].column(name)).max())
              for name in opensim["forces.sto"].labels}
    assert set(forces) == set(dart["forces.sto"].labels)
    assert "bolus_rightbolus_force" in forces and "tmj_left_force_magnitude" in forces
    assert max(v for k, v in forces.items() if k.endswith("_tension")) < 1.0
    assert max(v for k, v in forces.items() if k.startswith(("tmj_", "bite_"))) < 1.0


def test_the_whole_models_dart_port_refuses_external_loads_in_one_line(whole_conversion, tmp_path, capsys):
    from jawport.models.shipped import artisynth_recordings_folder

    probe = tmp_path / "incforce.mot"
    assert main(["artisynth-probe", str(artisynth_recordings_folder() / "stiffness" / "incforce.txt"), "-o",
                 str(probe), "--interpolation", "pre2014", "--step", "0.005", "--force-on", "lowerincisor"]) == 0
    capsys.readouterr()
    code = main(["simulate", str(whole_conversion), "--engine", "dart", "--duration", "0.01", "--external-loads",
                 str(probe.with_name("incforce_external_loads.xml")), "-o", str(tmp_path / "run")])
    assert code == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    assert "external loads are applied by the jaw-only DART ports" in message and not (tmp_path / "run").exists()


def test_a_whole_skel_whose_joints_are_not_the_whole_models_is_refused_in_one_line(whole_conversion, tmp_path, capsys):
    import shutil

    folder = tmp_path / "edited"
    shutil.copytree(whole_conversion, folder)
    skel = folder / "hannam2008.skel"
    skel.write_text(skel.read_text(encoding="utf-8").replace('type="revolute"', 'type="weld"'), encoding="utf-8")
    capsys.readouterr()
    code = main(["simulate", str(folder), "--engine", "dart", "--duration", "0.01", "-o", str(tmp_path / "run")])
    assert code == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    assert "hannam2008.skel" in message and "cricoid on a RevoluteJoint" in message
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("broken", [{"bogus": 1.0}, {"max_isometric_force_n": "strong"}, None])
def test_a_manifest_whose_recorded_muscles_are_broken_is_refused_in_one_line(whole_conversion, tmp_path, capsys,
                                                                             broken):
    import shutil

    folder = tmp_path / "edited"
    shutil.copytree(whole_conversion, folder)
    manifest = folder / "manifest.json"
    document = json.loads(manifest.read_text(encoding="utf-8"))
    document["porting_millard"]["lat"] = broken
    manifest.write_text(json.dumps(document, indent=2), encoding="utf-8")
    line = next(k for k, text in enumerate(manifest.read_text().splitlines(), 1) if '"porting_millard"' in text)
    capsys.readouterr()
    code = main(["simulate", str(folder), "--engine", "dart", "--duration", "0.01", "-o", str(tmp_path / "run")])
    assert code == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    assert f"manifest.json:{line}" in message and "no Millard parameters of muscle 'lat'" in message
    assert not (tmp_path / "run").exists()


@pytest.fixture(scope="module")
def recorded_port(whole_conversion):
    """(model, lengths, record, manifest) of the whole conversion's recorded muscles."""
    from jawport.porting.conversion import read_whole_conversion, recorded_porting_lengths

    document = json.loads((whole_conversion / "manifest.json").read_text(encoding="utf-8"))
    return (read_whole_conversion(whole_conversion)[0].model, recorded_porting_lengths(whole_conversion),
            document["porting_millard"], whole_conversion / "manifest.json")


RECORD_VALUES = st.one_of(st.none(), st.booleans(), st.floats(allow_nan=False), st.integers(), st.text(max_size=3),
                          st.lists(st.floats(), max_size=2))


@settings(max_examples=200, deadline=None, database=None, derandomize=True)
@given(edits=st.dictionaries(st.sampled_from(["max_isometric_force_n", "pennation_deg", "passive_curviness",
                                               "active_max_norm_fiber_length", "fiber_damping", "bogus"]),
                             st.one_of(RECORD_VALUES, st.just("drop")), max_size=3),
       whole_entry=st.one_of(st.none(), RECORD_VALUES))
def test_a_recorded_muscle_is_read_or_refused_with_a_conversion_error(recorded_port, edits, whole_entry):
    from jawport.ground.errors import ConversionError
    from jawport.porting.conversion import ported_from_record

    model, lengths, record, manifest = recorded_port
    entry = {k: v for k, v in record["lat"].items() if edits.get(k) != "drop"}
    entry.update({k: v for k, v in edits.items() if v != "drop"})
    edited = {**record, "lat": entry if whole_entry is None else whole_entry}
    try:
        ported = ported_from_record(model, "passive-opening", lengths, edited, manifest)
    except ConversionError as error:
        assert "'porting_millard' has no Millard parameters of muscle 'lat'" in str(error)
        return
    millard = ported.muscle("lat").millard
    assert all(isinstance(getattr(millard, name), (int, float)) for name in ("max_isometric_force_n", "pennation_deg",
                                                                            "fiber_damping"))


def test_the_dart_port_takes_the_porting_lengths_the_manifest_records_and_they_port_the_model_as_convert_did(
        whole_conversion):
    from jawport.porting.conversion import read_whole_conversion, recorded_porting_lengths, whole_ported_model

    conversion, model_folder = read_whole_conversion(whole_conversion)
    recorded = recorded_porting_lengths(whole_conversion)
    assert recorded is not None and len(recorded) == 40
    again, lengths = whole_ported_model(conversion.model, model_folder)
    assert lengths == recorded
    from_record, _ = whole_ported_model(conversion.model, model_folder, recorded)
    assert [m.millard for m in from_record.muscles] == [m.millard for m in again.muscles]
    from jawport.porting.conversion import recorded_whole_port

    assert [m.millard for m in recorded_whole_port(whole_conversion).muscles] == [m.millard for m in again.muscles]


def test_another_skel_in_a_whole_models_folder_runs_as_its_own_port(whole_conversion, converted_folder, tmp_path):
    import shutil

    folder = tmp_path / "whole"
    shutil.copytree(whole_conversion, folder)
    shutil.copy(converted_folder / "hannam2008.skel", folder / "jaw.skel")
    assert main(["simulate", str(folder / "jaw.skel"), "--engine", "dart", "--duration", "0.01", "-o",
                 str(tmp_path / "run")]) == 0
    assert "hyoidRef" not in (tmp_path / "run" / "markers.sto").read_text(encoding="utf-8")
