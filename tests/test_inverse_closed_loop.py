"""The jaw QP in closed loop on the real engines, on ArtiSynth's inverse target: each step solved on
the plant's own state, the plant integrating it (the OpenSim and DART ports and the FMU of the
jawdemo fit conversion, the planar replica); tracking and excitations beside ArtiSynth's run."""

from __future__ import annotations

import cvxpy  # noqa: F401 - a test dependency: its absence fails the run
import dartpy  # noqa: F401 - a test dependency: its absence fails the run
import fmpy  # noqa: F401 - a test dependency: its absence fails the run
import numpy as np
import opensim  # noqa: F401 - a test dependency: its absence fails the run
import pytest

from jawport.cli import main
from jawport.inverse.closed_loop import closed_loop_run, sync_body
from jawport.inverse.plants.catalogue import PLANTS, opened_plant
from jawport.inverse.plants.motion import two_dof_motion
from jawport.inverse.studies.artisynth_inverse import artisynth_inverse_scenario
from jawport.models.frames import point_to_si
from jawport.validation.artisynth_inverse import OPENING_EXCITERS, compare_with_artisynth_inverse

# measured: incisor RMS / max off the target (mm), net muscle excitation and the six exciters'
# excitations beside ArtiSynth's (RMS difference)
MEASURED = {
    "opensim": (0.0189, 0.081, 0.0073, 0.0052),
    "fmu": (0.0194, 0.088, 0.0053, 0.0046),
    "dart": (0.0135, 0.051, 0.0050, 0.0045),
    "replica": (0.1600, 0.294, 0.0016, 0.0017),
}


def rms(values) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


@pytest.fixture(scope="module")
def comparisons(model, jawdemo_conversion, jawdemo_fmus):
    """Each plant's closed loop on ArtiSynth's inverse target, beside ArtiSynth's run."""
    found = {}
    for name in PLANTS:
        fmu = jawdemo_fmus[2].path if name == "fmu" else None
        with opened_plant(name, jawdemo_conversion, fmu) as plant:
            found[name] = compare_with_artisynth_inverse(model, plant=plant)
    return found


def test_two_dof_motion_moves_jaw_points_as_the_joint_does(jawdemo_fit_port):
    from jawport.porting.ported.port_spec import port_spec

    tmj = port_spec(jawdemo_fit_port).tmj
    point_mm = np.array([0.0, 60.0, -40.0])
    q, qdot, h = np.array([0.3, 0.004]), np.array([1.5, 0.02]), 1e-6
    motion = two_dof_motion(tmj, q, qdot)
    moved = point_to_si(tmj.move_points(point_mm, q[0], 1e3 * q[1]))
    np.testing.assert_allclose(motion.point_m(point_to_si(point_mm)), moved, atol=1e-12)
    later = point_to_si(tmj.move_points(point_mm, q[0] + h * qdot[0], 1e3 * (q[1] + h * qdot[1])))
    np.testing.assert_allclose(motion.point_velocity_m_s(moved), (later - moved) / h, atol=1e-6)


def test_the_controllers_jaw_is_where_opensims_jaw_is(model, jawdemo_conversion):
    scenario = artisynth_inverse_scenario(model)
    with opened_plant("opensim", jawdemo_conversion) as plant:
        run, _ = closed_loop_run(scenario, plant)
        excitations = np.where(np.isin(plant.muscle_names, ("lip", "rip", "ldm", "rdm")), 0.5, 0.0)
        for _ in range(20):
            plant.advance(excitations, 0.005)
        sync_body(run, plant)
        marker = plant.model.getMarkerSet().get("lowerincisor")
        plant.model.realizeVelocity(plant.state)
        np.testing.assert_allclose(run.plant.point_position(run.track_offset),
                                   marker.getLocationInGround(plant.state).to_numpy(), atol=1e-12)
        np.testing.assert_allclose(np.array(run.plant.body.getLinearVelocity(run.track_offset)),
                                   marker.getVelocityInGround(plant.state).to_numpy(), atol=1e-12)
        assert np.linalg.norm(marker.getLocationInGround(plant.state).to_numpy() - marker_icp(plant)) > 1e-3


def marker_icp(plant) -> np.ndarray:
    state = plant.model.initializeState()
    return plant.model.getMarkerSet().get("lowerincisor").getLocationInGround(state).to_numpy()


@pytest.mark.parametrize("name", PLANTS)
def test_closed_loop_tracking_error_and_excitations_beside_artisynth(comparisons, name):
    """Goal 0.05 mm RMS on the OpenSim port and the FMU, met with each muscle bounded to the
    activation its plant can reach over the step (without the bound: 0.125 and 0.136 mm, the
    deactivation lagging the opening's start); the replica's figure is a shortfall (README): its
    ArtiSynth stepping (mass-only velocity correction) resists the TMJ's sliding."""
    found = comparisons[name]
    error_rms, error_max, net_rms, six_rms = MEASURED[name]
    assert found.plant == name
    assert rms(found.artisynth_error_mm()) == pytest.approx(0.0271, abs=0.001)  # ArtiSynth's own, beside it
    assert rms(found.qp_error_mm()) == pytest.approx(error_rms, abs=0.015)
    assert found.qp_error_mm().max() == pytest.approx(error_max, abs=0.05)
    assert rms(found.net_difference()) == pytest.approx(net_rms, abs=0.001)
    assert rms(found.opening_exciters_difference()) == pytest.approx(six_rms, abs=0.001)
    assert found.closed_loop_figures()["opening_exciters_rms_difference"] == pytest.approx(six_rms, abs=0.001)
    peaks = dict(zip(found.exciter_names, found.qp_excitations.max(axis=0)))
    assert set(sorted(peaks, key=peaks.get, reverse=True)[:6]) == set(OPENING_EXCITERS)


def test_ports_track_within_0_05_mm_over_the_whole_run_and_once_the_opening_is_under_way(comparisons):
    for name in ("opensim", "fmu", "dart"):
        found = comparisons[name]
        settled = (found.times_s > 0.15) & (found.times_s < 0.75)
        assert rms(found.qp_error_mm()) < 0.05 and rms(found.qp_error_mm()[settled]) < 0.05, name


def test_closed_loop_command_writes_the_plants_controls(jawdemo_conversion, tmp_path, capsys):
    out = tmp_path / "replica"
    assert main(["inverse", "artisynth-inverse", "--plant", "replica", "--plant-model", str(jawdemo_conversion),
                 "--step", "0.01", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "closed loop on the replica plant" in printed and "controls.sto" in printed
    from jawport.porting.formats.storage import read_storage

    times, columns = read_storage(out / "controls.sto")
    assert "lip" in columns and columns["lip"].max() > 0.01
    # each of the 100 steps held: its value at its start and 1e-7 s before its end
    assert len(times) == 200 and times[0] == 0.0 and times[-1] == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(times[1::2][:-1] - times[2::2], -1e-7, atol=1e-9)
    np.testing.assert_array_equal(columns["lip"][0::2], columns["lip"][1::2])


def test_affine_prediction_is_labelled_as_such(tmp_path, capsys):
    assert main(["inverse", "toy", "--step", "0.1", "-o", str(tmp_path / "toy")]) == 0
    assert "the QP's own affine prediction (no forward simulation)" in capsys.readouterr().out


@pytest.mark.parametrize("arguments, message", [
    (["toy", "--plant", "opensim"], "--plant opensim runs artisynth-inverse only"),
    (["artisynth-inverse", "--plant-model", "x"], "--plant-model needs --plant"),
    (["artisynth-inverse", "--plant", "mujoco"], "invalid choice: 'mujoco'"),
])
def test_bad_plant_is_one_line_exit_2_and_no_output(tmp_path, capsys, arguments, message):
    out = tmp_path / "out"
    try:
        code = main(["inverse", *arguments, "-o", str(out)])
    except SystemExit as exit_:  # argparse's refusal of a choice
        code = exit_.code
    assert code == 2
    error = capsys.readouterr().err.strip()
    assert message in error and len(error.splitlines()) == 1
    assert not out.exists()


@pytest.fixture(scope="module")
def replays(jawdemo_conversion, jawdemo_fmus, tmp_path_factory):
    """The FMU plant's closed loop through the command line, its controls.sto played forward on every
    engine (open loop), and ``jawport simulate --controls`` on the FMU as a user replays it."""
    from jawport.porting.formats.storage import read_storage
    from jawport.validation.open_loop import replay_drift

    folder = tmp_path_factory.mktemp("replay")
    assert main(["inverse", "artisynth-inverse", "--plant", "fmu", "--plant-model", str(jawdemo_conversion),
                 "-o", str(folder / "loop")]) == 0
    times, columns = read_storage(folder / "loop" / "tracking.sto")
    result = _tracking(times, columns)
    controls = folder / "loop" / "controls.sto"
    assert main(["simulate", str(jawdemo_fmus[2].path), "--engine", "fmu", "--controls", str(controls),
                 "--duration", f"{times[-1]:g}", "-o", str(folder / "replayed")]) == 0
    return result, replay_drift(controls, result, jawdemo_conversion, jawdemo_fmus[2].path), folder


def _tracking(times, columns):
    import dataclasses

    @dataclasses.dataclass(frozen=True)
    class Tracking:  # the fields of an InverseResult that a replay reads
        times_s: np.ndarray
        target_m: np.ndarray
        tracked_m: np.ndarray

    target, tracked = (np.column_stack([columns[f"{kind}_{a}"] for a in "xyz"]) for kind in ("target", "tracked"))
    return Tracking(times, target, tracked)


# measured: the replay's incisor off the target and off the closed loop's own path, RMS and max (mm)
REPLAYED = {"opensim": (0.048, 0.029, 0.059), "dart": (0.120, 0.057, 0.090), "fmu": (0.0695, 0.0, 0.0),
            "mujoco": (0.179, 0.208, 0.375), "replica": (4.278, 4.325, 7.148)}


def test_the_closed_loops_controls_replayed_on_its_own_plant_retrace_its_path(replays):
    """controls.sto holds each step's excitations over the step: the FMU, stepped as in the loop,
    retraces the loop's incisor path to the storage files' ten digits (2e-11 m at 5 cm); the command
    line's replay writes the same markers."""
    from jawport.porting.formats.storage import read_storage

    result, drifts, folder = replays
    assert drifts["fmu"].drift_mm.max() < 2e-8
    times, columns = read_storage(folder / "replayed" / "markers.sto")
    incisor = np.column_stack([np.interp(result.times_s, times, columns[f"lowerincisor_t{a}"]) for a in "xyz"])
    assert np.abs(incisor - result.tracked_m).max() < 2e-11


@pytest.mark.parametrize("name", sorted(REPLAYED))
def test_open_loop_replay_drift_per_engine(replays, name):
    """Without the loop's feedback each engine drifts by what its dynamics differ from the FMU's:
    the Millard ports by tenths of a mm at most, the replica (Peck muscles without activation
    dynamics, for which these excitations were not computed) by millimetres."""
    figures = replays[1][name].figures()
    off_target, drift_rms, drift_max = REPLAYED[name]
    assert figures["off_target_rms_mm"] == pytest.approx(off_target, abs=0.01)
    assert figures["drift_rms_mm"] == pytest.approx(drift_rms, abs=0.01)
    assert figures["drift_max_mm"] == pytest.approx(drift_max, abs=0.02)
