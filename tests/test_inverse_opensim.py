"""The QP on an OpenSim model: the plant's quantities are OpenSim's own, the command, its errors."""

from __future__ import annotations

from pathlib import Path

import cvxpy  # noqa: F401 - a test dependency: its absence fails the run
import numpy as np
import opensim  # noqa: F401 - a test dependency: its absence fails the run
import pytest

from jawport.cli import main  # noqa: E402
from jawport.inverse.opensim.model_builder import build_model  # noqa: E402
from jawport.inverse.opensim.plant import OpenSimPlant  # noqa: E402
from jawport.inverse.opensim.scenario import HandleConstraint, OpenSimModelSpec, PointLoad  # noqa: E402
from jawport.inverse.studies.handle import arm26_model_path, arm26_motion_path, hand_station  # noqa: E402
from jawport.porting.formats.storage import read_storage  # noqa: E402

MOTIONS = Path(__file__).parent / "fixtures" / "motions"
POSE = (("r_shoulder_elev", 0.3), ("r_elbow_flex", 1.2))


def plant_of(spec: OpenSimModelSpec) -> OpenSimPlant:
    plant = OpenSimPlant(build_model(spec))
    plant.set_state(plant.positions(), np.array([0.4, -0.7]), 0.0)
    return plant


@pytest.fixture(scope="module")
def arm():
    return plant_of(OpenSimModelSpec(arm26_model_path(), pose=POSE))


def test_moment_arms_are_opensims_own(arm):
    coordinates = arm.model.getCoordinateSet()
    expected = np.array([[muscle.computeMomentArm(arm.state, coordinates.get(name)) for muscle in arm.muscles]
                         for name in arm.coordinate_names])
    np.testing.assert_allclose(arm.moment_arms(), expected, rtol=0, atol=1e-12)
    assert np.abs(expected).max() > 0.01


def test_muscle_columns_are_moment_arm_times_rigid_tendon_force(arm):
    columns, forces = arm.muscle_columns()
    expected = [m.calcInextensibleTendonActiveFiberForce(arm.state, 1.0) for m in arm.muscles]
    np.testing.assert_allclose(forces, expected, rtol=1e-12)
    np.testing.assert_allclose(columns, arm.moment_arms() * forces[None, :], rtol=1e-12)


def test_bias_is_mass_matrix_times_minus_the_free_acceleration(arm):
    import opensim as osim

    arm.set_tensions(np.zeros(len(arm.muscles)))
    arm.model.realizeAcceleration(arm.state)
    udot = arm.state.getUDot().to_numpy()
    np.testing.assert_allclose(arm.bias_forces(), -arm.mass_matrix() @ udot, rtol=1e-9, atol=1e-12)
    assert isinstance(arm.opensim.Vector(2, 0.0), osim.Vector)


def test_bias_sees_an_external_load_through_the_hand_jacobian():
    hand = hand_station()
    loaded = plant_of(OpenSimModelSpec(arm26_model_path(), pose=POSE,
                                       loads=(PointLoad("push", hand, (1.0, 0.0, 0.0), 10.0),)))
    free = plant_of(OpenSimModelSpec(arm26_model_path(), pose=POSE))
    loaded.set_state(loaded.positions(), loaded.velocities(), 2.0)  # the load is 10 N/s * 2 s = 20 N
    expected = free.bias_forces() - free.station_jacobian(hand).T @ np.array([20.0, 0.0, 0.0])
    np.testing.assert_allclose(loaded.bias_forces(), expected, rtol=1e-9, atol=1e-9)


@pytest.fixture(scope="module")
def hanging():
    """Arm26 holding a vertical handle (the hand pulls it down) with relaxed muscles."""
    hand = hand_station()
    plant = plant_of(OpenSimModelSpec(arm26_model_path(), pose=POSE,
                                      handles=(HandleConstraint("handle", hand, (0.0, -1.0, 0.0)),)))
    plant.set_state(plant.positions(), np.zeros(2), 0.0)
    return plant, hand


def test_handle_is_one_row_along_its_normal(hanging):
    plant, hand = hanging
    assert [(c.name, c.first_row, c.rows) for c in plant.constraints] == [("handle", 0, 1)]
    rows = plant.constraint_matrix()
    np.testing.assert_allclose(rows[0], np.array([0.0, -1.0, 0.0]) @ plant.station_jacobian(hand), atol=1e-12)
    assert abs(plant.constraint_errors()[0]) < 1e-9


def test_the_hanging_arm_pulls_its_handle_down_with_a_positive_multiplier(hanging):
    plant, _ = hanging
    plant.set_tensions(np.zeros(len(plant.muscles)))
    pull = plant.multipliers()[0]
    assert pull == pytest.approx(11.44, abs=0.02)  # measured: the relaxed arm's weight on the handle


def test_model_command_tracks_the_tutorial_motion(tmp_path, capsys):
    out = tmp_path / "track"
    assert main(["inverse", "--model", str(arm26_model_path()), "--track", str(arm26_motion_path()),
                 "--step", "0.05", "-o", str(out)]) == 0
    assert "19 steps written" in capsys.readouterr().out
    for stem in ("activations", "reaction_forces", "tracking"):
        assert (out / f"{stem}.sto").is_file()
        assert (out / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    times, activations = read_storage(out / "activations.sto")
    assert list(activations) == ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]
    assert min(a.min() for a in activations.values()) >= 0.01 - 1e-9  # the muscles' own min control
    _, tracking = read_storage(out / "tracking.sto")
    error = np.degrees(tracking["tracked_r_elbow_flex"] - tracking["target_r_elbow_flex"])
    assert np.sqrt(np.mean(error ** 2)) < 1.0
    assert times[-1] == pytest.approx(0.95, abs=1e-3)
    assert np.degrees(tracking["target_r_elbow_flex"][-1]) == pytest.approx(89.556, abs=0.01)
    assert np.degrees(tracking["tracked_r_elbow_flex"][-1]) == pytest.approx(89.646, abs=0.02)  # 50 ms steps
    assert not list(Path.cwd().glob("opensim.log"))


def test_prescribed_command_solves_every_frame(tmp_path, capsys):
    out = tmp_path / "so"
    assert main(["inverse", "--model", str(arm26_model_path()), "--track", str(arm26_motion_path()),
                 "--prescribed", "-o", str(out)]) == 0
    assert "121 frames written" in capsys.readouterr().out
    times, activations = read_storage(out / "activations.sto")
    assert len(times) == 121
    assert activations["BIClong"].max() == pytest.approx(0.236, abs=0.002)


def one_line_error(capsys, arguments: list[str], out: Path) -> str:
    assert main([*arguments, "-o", str(out)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("jawport: error: "), captured.err
    assert "Traceback" not in captured.err
    assert not out.exists()
    return lines[0]


def model_arguments(motion: Path = None, *extra: str) -> list[str]:
    return ["inverse", "--model", str(arm26_model_path()), "--track", str(motion or arm26_motion_path()), *extra]


def test_a_model_without_the_named_constraint_is_one_line(tmp_path, capsys):
    line = one_line_error(capsys, model_arguments(None, "--reaction-force", "handle=10"), tmp_path / "x")
    assert "--reaction-force handle=10" in line and "no constraint named 'handle'" in line
    assert "(its constraints: none)" in line


@pytest.mark.parametrize("motion, line, expected", [
    ("unknown_coordinate.mot", 11, "column 'r_wrist_flex' is not a coordinate of model 'arm26'"),
    ("missing_coordinate.mot", 11, "no column for coordinate 'r_shoulder_elev'"),
    ("nan_value.mot", 18, "column 'r_elbow_flex': expected a finite number, found 'nan'"),
])
def test_a_bad_motion_is_one_line_naming_its_file_and_line(tmp_path, capsys, motion, line, expected):
    path = MOTIONS / motion
    found = one_line_error(capsys, model_arguments(path), tmp_path / "x")
    assert found.startswith(f"jawport: error: {path}:{line}: "), found
    assert expected in found


@pytest.mark.parametrize("target, expected", [
    ("handle=nan", "expected a finite number of newtons, found 'nan'"),
    ("handle=inf", "expected a finite number of newtons"),
    ("handle", "expected NAME=TARGET"),
    ("handle=ten", "expected the target as a number of newtons"),
])
def test_a_bad_force_target_is_one_line_naming_the_option(tmp_path, capsys, target, expected):
    found = one_line_error(capsys, model_arguments(None, "--reaction-force", target), tmp_path / "x")
    assert f"--reaction-force {target}" in found and expected in found


def test_a_force_target_on_a_two_row_constraint_is_one_line(tmp_path, capsys):
    import opensim as osim

    model = build_model(OpenSimModelSpec(arm26_model_path()))
    hand = hand_station()
    line = osim.PointOnLineConstraint(model.getGround(), osim.Vec3(0, 1, 0), osim.Vec3(0.0, 0.5, 0.3),
                                      model.getBodySet().get(hand.body), osim.Vec3(*hand.point_m))
    line.setName("rail")
    model.addConstraint(line)
    model.finalizeConnections()
    path = tmp_path / "arm26_rail.osim"
    model.printToXML(str(path))
    arguments = ["inverse", "--model", str(path), "--track", str(arm26_motion_path()), "--reaction-force", "rail=5"]
    found = one_line_error(capsys, arguments, tmp_path / "x")
    assert "constraint 'rail' has 2 multipliers" in found


@pytest.mark.parametrize("arguments, expected", [
    (["inverse"], "expected a study (toy, "),
    (["inverse", "--model", "arm26.osim"], "--model needs --track"),
    (["inverse", "--model", "no/such/model.osim", "--track", "m.mot"], "no/such/model.osim: file not found"),
    (["inverse", "toy", "--model", "arm26.osim", "--track", "m.mot"], "not both"),
    (["inverse", "handle-force-target", "--reaction-force", "handle=5"], "--reaction-force goes with --model"),
])
def test_misused_options_are_one_line(tmp_path, capsys, arguments, expected):
    assert expected in one_line_error(capsys, arguments, tmp_path / "x")


def test_missing_external_loads_file_is_one_line(tmp_path, capsys):
    found = one_line_error(capsys, model_arguments(None, "--external-loads", str(tmp_path / "loads.xml")),
                           tmp_path / "x")
    assert f"{tmp_path / 'loads.xml'}: file not found" in found


EXTERNAL_LOADS = Path(__file__).parent / "fixtures" / "external_loads" / "hand_load.xml"


def test_bias_sees_the_forces_of_an_external_loads_file():
    from jawport.inverse.opensim.plant import StationPoint

    loaded = plant_of(OpenSimModelSpec(arm26_model_path(), pose=POSE, external_loads=EXTERNAL_LOADS))
    free = plant_of(OpenSimModelSpec(arm26_model_path(), pose=POSE))
    hand_origin = StationPoint(hand_station().body, (0.0, 0.0, 0.0))
    expected = free.bias_forces() - free.station_jacobian(hand_origin).T @ np.array([20.0, 0.0, 0.0])
    np.testing.assert_allclose(loaded.bias_forces(), expected, rtol=1e-9, atol=1e-9)


def test_command_with_external_loads_pulls_harder_on_the_shoulder(tmp_path):
    out = tmp_path / "loaded"
    assert main([*model_arguments(None, "--external-loads", str(EXTERNAL_LOADS), "--prescribed"), "-o", str(out)]) == 0
    _, activations = read_storage(out / "activations.sto")
    assert activations["TRIlong"].max() == pytest.approx(0.197, abs=0.005)  # 0.01 without the 20 N push


def held_pose_motion(path: Path, pose, rows: int = 61, step_s: float = 1 / 60) -> Path:
    """A motion holding ``pose`` (radians) for ``rows`` frames."""
    names = [name for name, _ in pose]
    lines = ["held", "version=1", f"nRows={rows}", f"nColumns={len(names) + 1}", "inDegrees=no", "endheader",
             "\t".join(["time", *names])]
    lines += ["\t".join([f"{k * step_s:.6f}", *(f"{value:.10f}" for _, value in pose)]) for k in range(rows)]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_command_meets_a_reaction_force_target_on_the_models_handle(tmp_path):
    from jawport.inverse.studies.handle import PULL_DIRECTION, handle_pose

    model = build_model(OpenSimModelSpec(arm26_model_path(), pose=handle_pose(),
                                         handles=(HandleConstraint("handle", hand_station(), PULL_DIRECTION),)))
    model.finalizeConnections()
    osim = tmp_path / "arm26_handle.osim"
    model.printToXML(str(osim))
    motion = held_pose_motion(tmp_path / "held.mot", handle_pose())
    out = tmp_path / "pull"
    assert main(["inverse", "--model", str(osim), "--track", str(motion), "--reaction-force", "handle=10",
                 "-o", str(out)]) == 0
    _, forces = read_storage(out / "reaction_forces.sto")
    _, tracking = read_storage(out / "tracking.sto")
    assert forces["handle"][-1] == pytest.approx(10.0, rel=0.02)
    assert np.all(tracking["goal_handle"] == 10.0)
    error = np.degrees(tracking["tracked_r_elbow_flex"] - tracking["target_r_elbow_flex"])
    assert np.abs(error).max() < 0.1


def test_assembling_a_step_twice_gives_the_same_step():
    from jawport.inverse.opensim.run import OpenSimRun
    from jawport.inverse.studies.arm26_tutorial import tutorial_scenario

    run = OpenSimRun(tutorial_scenario(prescribed=True))
    first, second = run.assemble(), run.assemble()
    np.testing.assert_array_equal(first.values.movement_matrix, second.values.movement_matrix)
    np.testing.assert_array_equal(first.affine.velocities0, second.affine.velocities0)
