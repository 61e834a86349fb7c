"""The DART port of the ported jaw against DART's own SkelParser and against the OpenSim port."""

from __future__ import annotations

import math

import numpy as np
import opensim
import pytest

from jawport.cli import main
from jawport.models.excitations import THESIS_OPENERS
from jawport.muscles.millard import tendon_force_n
from jawport.porting.formats.storage import read_storage
from jawport.validation.engines import compare_opensim_and_dart, maximal_gape_table

RMSE_TOLERANCE_MM = 0.5
FINAL_GAPE_TOLERANCE_MM = 0.5
# Integration budget of the DART port: a tenth of the 0.5 mm engine-comparison budget.
INTEGRATION_TOLERANCE_MM = 0.05
FORCE_TOLERANCE = 0.01
ACCELERATION_TOLERANCE = 1e-6
TABLE_TOLERANCE = 1e-8


@pytest.fixture(scope="module")
def ported(thesis_port):
    """The thesis workflow with the passive-opening lengths of the DART replica (the real port)."""
    return thesis_port


@pytest.fixture(scope="module")
def written(ported, tmp_path_factory):
    from jawport.porting.formats.opensim import write_opensim_model
    from jawport.porting.formats.skel import write_skel

    opensim.Logger.setLevelString("warn")
    folder = tmp_path_factory.mktemp("port")
    osim = write_opensim_model(ported, folder).osim
    skel = write_skel(ported, folder / f"{ported.source.name}.skel")
    return osim, skel


@pytest.fixture(scope="module")
def port(written):
    from jawport.porting.engines.dart_port import DartPort

    return DartPort.from_skel(written[1])


@pytest.fixture(scope="module")
def comparisons(written, port):
    osim = written[0]
    return {
        "passive": compare_opensim_and_dart(osim, port, {}, 1.0, "passive opening"),
        "maximal": compare_opensim_and_dart(osim, port, dict.fromkeys(THESIS_OPENERS, 1.0), 1.0, "maximal opening"),
    }


def _skeleton_summary(skeleton):
    bodies = []
    for k in range(skeleton.getNumBodyNodes()):
        node = skeleton.getBodyNode(k)
        joint = node.getParentJoint()
        bodies.append((node.getName(), joint.getName(), joint.getType(),
                       node.getMass(), tuple(node.getLocalCOM()), node.getInertia().getMoment().round(15).tolist(),
                       joint.getTransformFromParentBodyNode().matrix().round(15).tolist(),
                       joint.getTransformFromChildBodyNode().matrix().round(15).tolist()))
    dofs = [skeleton.getDof(k).getName() for k in range(skeleton.getNumDofs())]
    return bodies, dofs


def test_skel_file_loads_in_skelparser_with_the_bodies_and_dofs_of_the_in_memory_skeleton(ported, written):
    from jawport.porting.engines.dart_port import build_skeleton, read_skel_skeleton
    from jawport.porting.ported.port_spec import port_spec

    from_file = read_skel_skeleton(written[1])
    in_memory = build_skeleton(port_spec(ported))
    assert _skeleton_summary(from_file) == _skeleton_summary(in_memory)
    assert [from_file.getBodyNode(k).getName() for k in range(4)] == ["cranium", "maxilla", "hyoid", "jaw"]
    assert _skeleton_summary(from_file)[1] == ["tmj_x", "tmj_y", "tmj_rz"]
    for skeleton in (from_file, in_memory):
        skeleton.setPositions(np.array([0.004, -0.002, -0.3]))
    assert np.allclose(from_file.getMassMatrix(), in_memory.getMassMatrix(), rtol=1e-12, atol=0)
    assert np.allclose(from_file.getGravityForces(), in_memory.getGravityForces(), rtol=1e-12, atol=0)


def test_skel_file_reads_back_into_the_same_port_description(ported, written):
    from jawport.porting.formats.skel import read_port_spec
    from jawport.porting.ported.port_spec import port_spec

    assert read_port_spec(written[1]) == port_spec(ported)


def test_skel_reader_names_file_and_line_of_a_bad_attribute(written, tmp_path):
    from jawport.ground.errors import ConversionError
    from jawport.porting.formats.skel import read_port_spec

    text = written[1].read_text().replace('jaw_point_m="', 'jaw_point_m="x', 1)
    broken = tmp_path / "broken.skel"
    broken.write_text(text)
    with pytest.raises(ConversionError, match=r"broken\.skel:\d+: <muscle> needs numeric attribute 'jaw_point_m'"):
        read_port_spec(broken)


def test_tabulated_millard_curves_equal_the_exact_curves(port):
    rng = np.random.default_rng(7)
    muscle = port.muscles.muscle
    rest = muscle.tendon_slack_length_mm / 0.1
    for _ in range(200):
        length = rest * rng.uniform(0.5, 2.0, rest.size)
        speed = rng.uniform(-600.0, 600.0, rest.size)
        activation = rng.uniform(0.0, 1.0, rest.size)
        exact = tendon_force_n(muscle, length, speed, activation)
        tabulated = port.muscles.tendon_force_n(length, speed, activation)
        assert np.max(np.abs(tabulated - exact) / muscle.max_isometric_force_n) < TABLE_TOLERANCE


def _opensim_model(osim):
    model = opensim.Model(str(osim))
    state = model.initSystem()
    return model, state


def _random_states(count, seed=11):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = np.array([rng.uniform(-0.05, 0.6), rng.uniform(0.0, 0.016)])  # past the cubic's 12 mm
        qdot = np.array([rng.uniform(-3.0, 3.0), rng.uniform(-0.08, 0.08)])
        yield q, qdot, rng.uniform(0.0, 1.0, 24)


def _set_opensim_state(model, state, q, qdot, activations):
    coordinates = model.getCoordinateSet()
    for k, name in enumerate(("tmj_opening", "tmj_protrusion")):
        coordinates.get(name).setValue(state, float(q[k]), False)
        coordinates.get(name).setSpeedValue(state, float(qdot[k]))
    muscles = model.getMuscles()
    for k in range(muscles.getSize()):
        muscles.get(k).setActivation(state, float(activations[k]))


def test_dart_millard_forces_equal_opensim_at_20_random_states(written, port):
    model, state = _opensim_model(written[0])
    muscles = model.getMuscles()
    assert [muscles.get(k).getName() for k in range(muscles.getSize())] == list(port.muscle_names)
    worst = 0.0
    for q, qdot, activations in _random_states(20):
        _set_opensim_state(model, state, q, qdot, activations)
        model.realizeDynamics(state)
        reference = np.array([muscles.get(k).getTendonForce(state) for k in range(muscles.getSize())])
        ours = port.muscle_tensions_n(q, qdot, activations)
        floor = 1e-4 * port.muscles.muscle.max_isometric_force_n
        worst = max(worst, float(np.max(np.abs(ours - reference) / np.maximum(np.abs(reference), floor))))
    print(f"largest relative muscle-force difference DART vs OpenSim: {worst:.2e}")
    assert worst < FORCE_TOLERANCE


def test_reduced_dynamics_accelerations_equal_opensim(written, port):
    model, state = _opensim_model(written[0])
    coordinates = model.getCoordinateSet()
    for q, qdot, activations in _random_states(5, seed=3):
        _set_opensim_state(model, state, q, qdot, activations)
        model.realizeAcceleration(state)
        reference = np.array([coordinates.get(n).getAccelerationValue(state)
                              for n in ("tmj_opening", "tmj_protrusion")])
        ours = port.accelerations(q, qdot, activations)
        assert np.allclose(ours, reference, rtol=ACCELERATION_TOLERANCE, atol=1e-9 * np.abs(reference).max())


def test_jaw_damping_wrench_gives_the_neutral_damping_matrix(port):
    tmj = port.spec.tmj
    for q, qdot, _ in _random_states(5, seed=5):
        jacobian = port.set_state(q, qdot)
        found = jacobian.T @ port.damping_generalized_forces(jacobian @ qdot)
        expected = -tmj.damping_matrix_si(q[0], q[1] * 1e3) @ qdot
        assert found == pytest.approx(expected, rel=1e-10, abs=1e-12)


def test_skel_file_keeps_the_jaw_damping_and_the_zero_fibre_damping(ported, port):
    from jawport.porting.ported.tmj import two_dof_tmj_of

    assert port.spec.tmj == two_dof_tmj_of(ported.source)
    assert port.spec.tmj.jaw_damping.translational_n_s_per_m == ported.source.damping_translational
    assert all(m.millard.fiber_damping == 0.0 for m in port.spec.muscles)
    assert np.all(port.muscles.muscle.fiber_damping == 0.0)


def test_planar_map_follows_the_path_and_its_tangent_extension(port):
    path = port.spec.tmj.path
    for travel_mm in (0.0, 5.0, 11.99, 12.0, 12.01, 15.0, 19.0):
        assert port.planar.positions(0.0, travel_mm * 1e-3)[1] * 1e3 == pytest.approx(float(path.height_mm(travel_mm)),
                                                                                       abs=1e-12)
        assert port.planar.jacobian(travel_mm * 1e-3)[1, 1] == pytest.approx(float(path.slope(travel_mm)), abs=1e-12)
        curvature = port.planar.bias_acceleration(travel_mm * 1e-3, 1.0)[1] / 1e3
        assert curvature == pytest.approx(float(path.curvature(travel_mm)), abs=1e-12)


def test_gravity_alone_accelerates_the_jaw_as_dart_and_the_mapping_say(ported):
    from dataclasses import replace

    from jawport.porting.engines.dart_port import DartPort
    from jawport.porting.ported.port_spec import port_spec

    spec = port_spec(ported)
    no_muscles = DartPort.from_spec(replace(spec, muscles=spec.muscles[:0]))
    q, qdot = np.array([0.2, 0.003]), np.zeros(2)
    jacobian = no_muscles.set_state(q, qdot)
    mass = no_muscles.skeleton.getMassMatrix()
    expected = np.linalg.solve(jacobian.T @ mass @ jacobian,
                               -jacobian.T @ no_muscles.skeleton.getGravityForces() + no_muscles.law_forces(q, qdot))
    assert np.allclose(no_muscles.accelerations(q, qdot, np.zeros(0)), expected, rtol=1e-12)
    # Gravity alone opens the jaw (positive opening acceleration) at ICP.
    assert no_muscles.accelerations(np.zeros(2), np.zeros(2), np.zeros(0))[0] > 0


def test_step_halving_changes_the_maximal_opening_path_by_less_than_0_05_mm(port):
    from jawport.porting.engines.dart_port import DEFAULT_STEP_S, step_halving_difference_mm

    difference = step_halving_difference_mm(port, dict.fromkeys(THESIS_OPENERS, 1.0), 1.0)
    print(f"step halving ({DEFAULT_STEP_S:g} s -> {DEFAULT_STEP_S / 2:g} s), 1 s maximal opening: {difference:.4f} mm")
    assert difference < INTEGRATION_TOLERANCE_MM


def test_rosenbrock_default_follows_the_rk4_reference_at_1e_4_s(port):
    from jawport.porting.engines.dart_port import RK4_STEP_S, simulate_dart_port

    excitations = dict.fromkeys(THESIS_OPENERS, 1.0)
    reference = simulate_dart_port(port, excitations, 0.1, step_s=RK4_STEP_S, method="rk4")
    default = simulate_dart_port(port, excitations, 0.1)
    difference = np.linalg.norm(reference.markers_m["lowerincisor"] - default.markers_m["lowerincisor"], axis=1)
    print(f"ROS2 (default) vs RK4 at {RK4_STEP_S:g} s, 0.1 s maximal opening: {np.max(difference) * 1e3:.4f} mm")
    assert np.max(difference) * 1e3 < INTEGRATION_TOLERANCE_MM


@pytest.mark.parametrize("case", ["passive", "maximal"])
def test_opensim_and_dart_ports_follow_the_same_incisor_path_for_1_s(comparisons, case):
    result = comparisons[case]
    print(result.summary())
    assert result.duration_s == pytest.approx(1.0)
    assert result.incisor_rmse_mm < RMSE_TOLERANCE_MM
    assert result.final_gape_difference_mm < FINAL_GAPE_TOLERANCE_MM


def test_maximal_gape_of_the_opensim_port_is_reported_beside_the_thesis(comparisons):
    maximal, passive = comparisons["maximal"], comparisons["passive"]
    table = maximal_gape_table(maximal.max_gape_opensim_mm)
    print("maximal gape (opener set ip, sp, ad, gh bilateral at full excitation, 1 s):")
    for label, value in table:
        print(f"  {label:24s} {value:6.1f} mm")
    assert math.isfinite(table[0][1])
    assert maximal.max_gape_opensim_mm > passive.max_gape_opensim_mm + 10.0


def _read_markers(folder):
    times, columns = read_storage(folder / "markers.sto")
    return times, columns


@pytest.mark.parametrize("engine", ["opensim", "dart"])
def test_simulate_command_writes_marker_and_coordinate_storage_files(written, engine, tmp_path):
    model = written[0] if engine == "opensim" else written[1]
    out = tmp_path / engine
    code = main(["simulate", str(model), "--engine", engine, "--excite", "lip=1", "--excite", "rip=1",
                 "--duration", "0.05", "-o", str(out)])
    assert code == 0
    times, columns = _read_markers(out)
    assert times[-1] == pytest.approx(0.05)
    assert {f"{m}_{a}" for m in ("lowerincisor", "ltmj", "rtmj") for a in ("tx", "ty", "tz")} == set(columns)
    assert columns["lowerincisor_tx"][-1] > columns["lowerincisor_tx"][0]
    _, coordinates = read_storage(out / "coordinates.sto")
    assert set(coordinates) == {"tmj_opening", "tmj_protrusion"}
    table = opensim.TimeSeriesTable(str(out / "markers.sto"))
    assert (table.getNumRows(), table.getNumColumns()) == (times.size, 9)


def test_simulate_command_gives_the_same_paths_for_both_engines(written, tmp_path):
    runs = {}
    for engine, model in (("opensim", written[0]), ("dart", written[1].parent)):
        out = tmp_path / engine
        assert main(["simulate", str(model), "--engine", engine, "--excite", "lad=1", "--excite", "rad=1",
                     "--duration", "0.1", "-o", str(out)]) == 0
        runs[engine] = _read_markers(out)[1]
    for name in ("lowerincisor_tx", "lowerincisor_ty", "ltmj_tx", "rtmj_ty"):
        assert np.max(np.abs(runs["opensim"][name] - runs["dart"][name])) * 1e3 < INTEGRATION_TOLERANCE_MM


@pytest.mark.parametrize("excite", ["lip", "lip=2", "=1"])
def test_simulate_command_refuses_a_malformed_excitation(written, excite, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["simulate", str(written[1]), "--engine", "dart", "--excite", excite, "--duration", "0.01",
              "-o", str(tmp_path / "o")])
    assert stop.value.code == 2
    assert "expected MUSCLE=VALUE" in capsys.readouterr().err


@pytest.mark.parametrize("arguments, message", [
    (["--engine", "dart", "--excite", "nosuch=1"], "no muscle named nosuch"),
    (["--engine", "opensim"], "needs a .osim model"),
])
def test_simulate_command_refuses_a_bad_model_or_muscle_with_one_line(written, arguments, message, tmp_path,
                                                                      capsys):
    code = main(["simulate", str(written[1]), *arguments, "--duration", "0.01", "-o", str(tmp_path / "o")])
    error = capsys.readouterr().err
    assert code == 2
    assert message in error and error.count("\n") == 1
    assert not (tmp_path / "o").exists()
