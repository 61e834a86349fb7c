"""The written .osim, loaded in OpenSim 4.6, against jawport's model and kinematics."""

from __future__ import annotations

import math

import numpy as np
import opensim
import pytest
from lxml import etree

from jawport.ground.errors import ModelError
from jawport.models import frames
from jawport.models.shipped import hannam2008_folder
from jawport.muscles.geometry import moment_arm, moment_arms_over_opening
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.engines.opensim import simulate_constant_excitations
from jawport.porting.formats.opensim import OPENING, PROTRUSION, write_opensim_model
from jawport.porting.methods.thesis import port_thesis_workflow
from jawport.porting.ported.tmj import two_dof_tmj_of

# Fact sheet (shared/artisynth_dynjaw/README.md): values as written in JawModel.java, then
# rotated by -90 degrees about z into the model frame.
FACT_COM_SOURCE_MM = (9.53, 0.0, 36.08)
FACT_INERTIA_SOURCE = {"xx": 92.19, "yy": 182.2, "zz": 125.2, "xy": -1.122, "xz": -10.7, "yz": 1.345}


@pytest.fixture(scope="module")
def jaw():
    return read_artisynth_model(hannam2008_folder())


@pytest.fixture(scope="module")
def tmj(jaw):
    return two_dof_tmj_of(jaw)


@pytest.fixture(scope="module")
def osim_path(jaw, tmp_path_factory):
    folder = tmp_path_factory.mktemp("opensim_port")
    return write_opensim_model(port_thesis_workflow(jaw, None), folder).osim


@pytest.fixture(scope="module")
def loaded(osim_path):
    model = opensim.Model(str(osim_path))
    state = model.initSystem()
    return model, state


def set_pose(model, state, opening_rad, protrusion_m, opening_speed=0.0, protrusion_speed=0.0):
    coordinates = model.getCoordinateSet()
    coordinates.get(OPENING).setValue(state, opening_rad, False)
    coordinates.get(PROTRUSION).setValue(state, protrusion_m, False)
    coordinates.get(OPENING).setSpeedValue(state, opening_speed)
    coordinates.get(PROTRUSION).setSpeedValue(state, protrusion_speed)
    model.realizeVelocity(state)


def as_numpy(vec3) -> np.ndarray:
    return np.array([vec3.get(k) for k in range(3)])


def test_model_loads_with_24_rigid_tendon_millard_muscles(loaded):
    model, _ = loaded
    muscles = model.getMuscles()
    assert muscles.getSize() == 24
    for k in range(24):
        muscle = opensim.Millard2012EquilibriumMuscle.safeDownCast(muscles.get(k))
        assert muscle is not None
        assert muscle.get_ignore_tendon_compliance()
        assert muscle.getMinimumActivation() == 0.0
    assert model.getCoordinateSet().getSize() == 2
    assert as_numpy(model.getGravity()) == pytest.approx([0.0, -9.8, 0.0])


def test_default_pose_is_icp_with_opensim_lengths_equal_to_rest_lengths(jaw, loaded):
    model, _ = loaded
    state = model.initSystem()
    for name in (OPENING, PROTRUSION):
        assert model.getCoordinateSet().get(name).getValue(state) == 0.0
    model.realizePosition(state)
    for muscle in jaw.muscles:
        length_m = model.getMuscles().get(muscle.name).getLength(state)
        assert length_m == pytest.approx(muscle.rest_length_mm * 1e-3, abs=1e-6), muscle.name


def test_markers_at_default_pose_are_the_icp_markers_in_si(jaw, loaded):
    model, state = loaded
    set_pose(model, state, 0.0, 0.0)
    for marker in jaw.markers:
        found = as_numpy(model.getMarkerSet().get(marker.name).getLocationInGround(state))
        assert found == pytest.approx(frames.point_to_si(marker.position_mm), abs=1e-12), marker.name


def fact_sheet_model_frame():
    angle = math.radians(-90.0)
    rotation = np.array([[math.cos(angle), -math.sin(angle), 0], [math.sin(angle), math.cos(angle), 0], [0, 0, 1]])
    i = FACT_INERTIA_SOURCE
    inertia = np.array([[i["xx"], i["xy"], i["xz"]], [i["xy"], i["yy"], i["yz"]], [i["xz"], i["yz"], i["zz"]]])
    return rotation @ np.array(FACT_COM_SOURCE_MM), rotation @ inertia @ rotation.T


def test_jaw_com_and_inertia_in_ground_match_the_fact_sheet(loaded):
    model, state = loaded
    set_pose(model, state, 0.0, 0.0)
    body = model.getBodySet().get("jaw")
    com_mm, inertia_kg_mm2 = fact_sheet_model_frame()
    com_ground = as_numpy(body.findStationLocationInGround(state, body.getMassCenter()))
    assert com_ground == pytest.approx(frames.point_to_si(com_mm), abs=1e-12)
    rotation = body.getTransformInGround(state).R().asMat33()
    r_gb = np.array([[rotation.get(a, b) for b in range(3)] for a in range(3)])
    moments, products = as_numpy(body.getInertia().getMoments()), as_numpy(body.getInertia().getProducts())
    in_body = np.diag(moments)
    in_body[0, 1] = in_body[1, 0] = products[0]
    in_body[0, 2] = in_body[2, 0] = products[1]
    in_body[1, 2] = in_body[2, 1] = products[2]
    in_ground = r_gb @ in_body @ r_gb.T
    assert in_ground == pytest.approx(frames.inertia_to_si(inertia_kg_mm2), abs=1e-15)
    assert body.getMass() == 0.2


def test_moment_arms_about_opening_match_jawport_kinematics(jaw, tmj, loaded):
    model, state = loaded
    openings = np.linspace(*tmj.opening_range_rad, 46)
    coordinate = model.getCoordinateSet().get(OPENING)
    worst = {}
    for protrusion_mm in (0.0, 6.0):
        opensim_arms = {m.name: [] for m in jaw.muscles}
        for q in openings:
            set_pose(model, state, float(q), protrusion_mm * 1e-3)
            for m in jaw.muscles:
                opensim_arms[m.name].append(model.getMuscles().get(m.name).computeMomentArm(state, coordinate) * 1e3)
        for m in jaw.muscles:
            ours = moment_arms_over_opening(jaw, tmj, m, openings, protrusion_mm)
            rmse = float(np.sqrt(np.mean((np.array(opensim_arms[m.name]) - ours) ** 2)))
            worst[m.name] = max(worst.get(m.name, 0.0), rmse)
    print(f"largest moment-arm RMSE about tmj_opening: {max(worst.values()):.3e} mm")
    assert all(value < 0.1 for value in worst.values()), worst


def test_moment_arms_about_protrusion_match_jawport_kinematics(jaw, tmj, loaded):
    model, state = loaded
    coordinate = model.getCoordinateSet().get(PROTRUSION)
    for opening, protrusion_mm in ((0.0, 0.0), (0.3, 4.0), (0.6, 10.0)):
        set_pose(model, state, opening, protrusion_mm * 1e-3)
        for m in jaw.muscles:
            found = model.getMuscles().get(m.name).computeMomentArm(state, coordinate)
            assert found == pytest.approx(moment_arm(jaw, tmj, m, PROTRUSION, opening, protrusion_mm), abs=1e-6)


def test_joint_centre_follows_the_articular_path_and_its_extension_within_a_micrometre(tmj, loaded):
    model, state = loaded
    body = model.getBodySet().get("jaw")
    centre = opensim.Vec3(*frames.point_to_si(tmj.centre_mm))
    worst = 0.0
    low, high = tmj.protrusion_range_mm[0] - 2, tmj.protrusion_law.upper + 2
    assert high > tmj.path.length_mm + 4  # the tangent extension beyond the cubic is checked too
    for travel_mm in np.linspace(low, high, int(round((high - low) * 20)) + 1):
        set_pose(model, state, 0.0, travel_mm * 1e-3)
        found = as_numpy(body.findStationLocationInGround(state, centre))
        expected_mm = np.asarray(tmj.centre_mm) + [0.0, -travel_mm, float(tmj.path.height_mm(travel_mm))]
        worst = max(worst, float(np.max(np.abs(found - frames.point_to_si(expected_mm)))))
    print(f"largest joint-centre deviation from the articular path: {worst:.2e} m")
    assert worst < 1e-6


def test_jaw_points_follow_two_dof_kinematics_at_an_open_protruded_pose(jaw, tmj, loaded):
    model, state = loaded
    set_pose(model, state, 0.5, 8e-3)
    for name in ("lowerincisor", "ltmj", "rbite"):
        marker = jaw.marker(name)
        found = as_numpy(model.getMarkerSet().get(name).getLocationInGround(state))
        expected = frames.point_to_si(tmj.move_points(marker.position_mm, 0.5, 8.0))
        assert found == pytest.approx(expected, abs=1e-9), name


def test_coordinate_force_laws_equal_the_numpy_laws(tmj, loaded):
    model, state = loaded
    forces = {name: opensim.ExpressionBasedCoordinateForce.safeDownCast(model.getForceSet().get(f"{name}_law"))
              for name in (OPENING, PROTRUSION)}
    for q, qdot in ((-0.2, 0.5), (0.0, -1.0), (0.3, 0.0), (0.8, 2.0)):
        set_pose(model, state, q, 0.0, opening_speed=qdot)
        expected = float(tmj.opening_law.generalized_force(q, qdot))
        assert forces[OPENING].calcExpressionForce(state) == pytest.approx(expected, rel=1e-12, abs=1e-12)
    for q_mm, qdot_mm in ((-1.5, 3.0), (0.0, -20.0), (6.0, 1.0), (13.0, -2.0)):
        set_pose(model, state, 0.0, q_mm * 1e-3, protrusion_speed=qdot_mm * 1e-3)
        expected_n = float(tmj.protrusion_law.generalized_force(q_mm, qdot_mm))
        assert forces[PROTRUSION].calcExpressionForce(state) == pytest.approx(expected_n, rel=1e-12, abs=1e-9)


def _generalized_damping(model, state, q, qdot) -> np.ndarray:
    """M (udot with the jaw damping - udot without): its generalized force as OpenSim applies it."""
    bushing = model.getForceSet().get("jaw_damping")
    accelerations = []
    for applied in (False, True):
        bushing.setAppliesForce(state, applied)
        set_pose(model, state, q[0], q[1], qdot[0], qdot[1])
        model.realizeAcceleration(state)
        accelerations.append(state.getUDot().to_numpy())
    mass = opensim.Matrix()
    model.getMatterSubsystem().calcM(state, mass)
    return mass.to_numpy() @ (accelerations[1] - accelerations[0])


def test_jaw_damping_bushing_applies_the_neutral_damping_matrix(tmj, loaded):
    model, state = loaded
    assert model.getForceSet().get("jaw_damping").getConcreteClassName() == "BushingForce"
    for q, qdot in (((0.0, 0.0), (0.5, -0.01)), ((0.3, 0.004), (1.0, 0.02)), ((0.6, 0.016), (-2.0, 0.05))):
        expected = -tmj.damping_matrix_si(q[0], q[1] * 1e3) @ np.array(qdot)
        assert _generalized_damping(model, state, q, qdot) == pytest.approx(expected, rel=1e-6, abs=1e-9)


def test_jaw_damping_is_the_models_frame_damping_and_the_laws_carry_none(jaw, tmj, loaded):
    model, _ = loaded
    bushing = opensim.BushingForce.safeDownCast(model.getForceSet().get("jaw_damping"))
    assert bushing.get_translational_damping().to_numpy() == pytest.approx([jaw.damping_translational] * 3)
    assert bushing.get_rotational_damping().to_numpy() == pytest.approx([jaw.damping_rotational] * 3)
    assert bushing.get_translational_stiffness().to_numpy() == pytest.approx([0.0] * 3)
    assert tmj.opening_law.damping == 0.0 and tmj.protrusion_law.damping == 0.0


def test_millard_fibre_damping_is_written_as_zero(loaded):
    model, _ = loaded
    muscles = model.getMuscles()
    for k in range(muscles.getSize()):
        assert opensim.Millard2012EquilibriumMuscle.safeDownCast(muscles.get(k)).get_fiber_damping() == 0.0


def test_rotation_axes_of_the_tmj_are_independent(osim_path):
    document = etree.parse(str(osim_path))
    axes = [document.find(f".//CustomJoint/SpatialTransform/TransformAxis[@name='rotation{k}']/axis").text
            for k in (1, 2, 3)]
    matrix = np.array([[float(v) for v in axis.split()] for axis in axes])
    assert abs(np.linalg.det(matrix)) == pytest.approx(1.0)


def test_half_second_without_excitation_opens_the_jaw_under_gravity(osim_path):
    run = simulate_constant_excitations(osim_path, {}, 0.5)
    assert run.times_s[-1] == pytest.approx(0.5)
    drop_mm = -run.marker_displacement_m("lowerincisor")[-1, 1] * 1e3
    print(f"incisor drop after 0.5 s without excitation: {drop_mm:.3f} mm")
    assert drop_mm > 0.5
    assert np.all(np.diff(run.coordinates[OPENING]) > 0)
    assert set(run.markers_m) == {"lowerincisor", "ltmj", "rtmj"}


def test_simulation_driver_refuses_unknown_muscles_and_bad_excitations(osim_path):
    with pytest.raises(ModelError, match="no muscle named lxx"):
        simulate_constant_excitations(osim_path, {"lxx": 1.0}, 0.1)
    with pytest.raises(ModelError, match="must be in \\[0, 1\\]"):
        simulate_constant_excitations(osim_path, {"lat": 1.5}, 0.1)


def _run_in_parts(osim_path, parts: int) -> np.ndarray:
    """The incisor of a maximal opening whose report intervals are each integrated in ``parts`` calls."""
    from unittest import mock

    from jawport.models.excitations import THESIS_OPENERS
    from jawport.porting.engines import opensim as engine

    class FixedPace(engine.IntegrationPace):
        FIRST_PARTS = parts

        def took(self, seconds: float) -> None:
            self.parts = parts
    with mock.patch.object(engine, "IntegrationPace", FixedPace):
        run = simulate_constant_excitations(osim_path, dict.fromkeys(THESIS_OPENERS, 1.0), 0.2)
    return run.marker_displacement_m("lowerincisor")


def test_the_calls_an_interval_is_integrated_in_move_the_run_by_under_1e_9_m(osim_path):
    """IntegrationPace sets the calls by wall time (so a loaded machine splits a run differently):
    one call or ten an interval, the incisor 3.1e-11 m apart over 0.2 s (1.7e-10 m over 0.5 s),
    within the pace's bound. Two runs of one model in OpenSim agree to this bound, not to the last
    bit (PACE_BOUND_MM in tests/test_report.py)."""
    apart_m = float(np.max(np.abs(_run_in_parts(osim_path, 1) - _run_in_parts(osim_path, 10))))
    print(f"one call against ten an interval: {apart_m:.3g} m")
    assert 1e-13 < apart_m < 1e-9
