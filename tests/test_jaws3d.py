"""The recorded human jaw movement (JAWS3D, ``models/artisynth_recordings/sydney``): its pose
probes as two-DOF TMJ coordinates, ``jawport artisynth-probe --jaw-orientation``, the QP tracking
it on the OpenSim port, and bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import opensim  # noqa: F401 - a test dependency: its absence fails the run
import pytest

from jawport.cli import main
from jawport.models.frames import point_from_si
from jawport.models.shipped import artisynth_recordings_folder

FIXTURES = Path(__file__).parent / "fixtures"
RECORDING = artisynth_recordings_folder() / "sydney"
QP_RMS_IN_MOCO_WINDOW_MM = 0.0819  # measured: the unfiltered QP's incisor RMS over MocoTrack's window


def test_the_recording_ships_with_its_licence():
    for name in ("jawPosition.txt", "jawAxisangle.txt", "posProbe.art", "poseProbe.art", "sydney.m"):
        assert (RECORDING / name).is_file()
    assert (RECORDING.parent / "LICENSE").is_file()
    assert "sydney/" in (RECORDING.parent / "README.md").read_text()


def test_pose_probes_become_coordinates_that_reach_the_sagittal_path(jawdemo_fit_port):
    from jawport.porting.jaws3d import incisor_path_mm, two_dof_motion_of
    from jawport.porting.ported.port_spec import port_spec

    spec = port_spec(jawdemo_fit_port)
    incisor = point_from_si(np.asarray(spec.marker("lowerincisor").position_m))
    times, path = incisor_path_mm(RECORDING / "jawPosition.txt", RECORDING / "jawAxisangle.txt", incisor)
    assert len(times) == 1017 and times[-1] == pytest.approx(15.106)
    # sydney.m: position (-y, -x, z) mm and the opening angle about ArtiSynth's x, at the jaw frame (world at ICP)
    angle = 0.21
    assert np.max(np.loadtxt(RECORDING / "jawAxisangle.txt", skiprows=2)[:, 4]) == pytest.approx(angle)
    motion = two_dof_motion_of(spec.tmj.two_dof, incisor, times, path)
    sagittal = np.linalg.norm((motion.reached_mm - motion.target_mm)[:, 1:], axis=1)
    assert sagittal.max() < 1e-9
    lateral = np.abs(motion.target_mm[:, 0])
    np.testing.assert_allclose(motion.miss_mm(), lateral, atol=1e-9)  # all that is missed is lateral
    assert float(np.sqrt(np.mean(lateral ** 2))) == pytest.approx(1.959, abs=0.002)
    assert motion.saturated_intervals() == []
    assert np.degrees(motion.opening_rad.max()) == pytest.approx(3.82, abs=0.05)
    assert motion.protrusion_mm.max() == pytest.approx(9.40, abs=0.05)


def test_saturated_intervals_are_the_runs_of_clipped_poses():
    from jawport.porting.jaws3d import JawsMotion

    flags = np.array([False, True, True, False, True, False])
    motion = JawsMotion(np.arange(6) * 0.5, *(np.zeros(6),) * 2, np.zeros((6, 3)), np.zeros((6, 3)), flags)
    assert motion.saturated_intervals() == [(0.5, 1.0), (2.0, 2.0)]


def test_artisynth_probe_writes_the_motion(jawdemo_conversion, tmp_path, capsys):
    from jawport.porting.formats.storage import read_storage

    out = tmp_path / "sydney.mot"
    assert main(["artisynth-probe", str(RECORDING / "jawPosition.txt"), "--jaw-orientation",
                 str(RECORDING / "jawAxisangle.txt"), "--model", str(jawdemo_conversion), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "1017 poses" in printed and "in 0 interval(s)" in printed
    times, columns = read_storage(out)
    assert list(columns) == ["tmj_opening", "tmj_protrusion"] and len(times) == 1017


@pytest.mark.parametrize("arguments, where", [
    (["artisynth-probe", str(FIXTURES / "jaws3d_broken_row" / "jawPosition.txt"), "--jaw-orientation",
      str(RECORDING / "jawAxisangle.txt")], "jawPosition.txt:11: expected a number"),
    (["inverse", "--track", str(FIXTURES / "jaws3d_unknown_coordinate" / "sydney.mot")],
     "column 'tmj_lateral_shift' is not a coordinate"),
])
def test_bad_input_is_one_line_exit_2_and_no_output(jawdemo_conversion, tmp_path, capsys, arguments, where):
    out = tmp_path / ("out.mot" if arguments[0] == "artisynth-probe" else "out")
    model = jawdemo_conversion if arguments[0] == "artisynth-probe" else jawdemo_conversion / "hannam2008.osim"
    assert main([*arguments, "--model", str(model), "-o", str(out)]) == 2
    error = capsys.readouterr().err.strip()
    assert where in error and len(error.splitlines()) == 1
    assert not out.exists()


@pytest.fixture(scope="module")
def qp_tracking(jawdemo_conversion, tmp_path_factory):
    """The QP tracking the unfiltered recording on the OpenSim port (1007 steps)."""
    from jawport.validation.jaws3d import track_recording

    return track_recording(jawdemo_conversion, tmp_path_factory.mktemp("sydney"))


@pytest.mark.slow
def test_qp_tracks_the_recording_on_the_opensim_port(model, qp_tracking):
    """Goal: incisor RMS <= 0.5 mm wherever the model can follow (all of the sagittal path)."""
    groups = {g.name: g.muscles for g in model.groups if g.name in ("open", "close")}
    figures = qp_tracking.figures(groups)
    assert figures["incisor_rms_mm"] == pytest.approx(0.081, abs=0.01)
    assert figures["incisor_max_mm"] == pytest.approx(0.293, abs=0.05)
    assert figures["saturated_intervals"] == [] and figures["steps"] == 1007
    assert figures["group_peak_mean_activation"]["close"] == pytest.approx(0.0058, abs=0.002)
    assert figures["group_peak_mean_activation"]["open"] == pytest.approx(0.0040, abs=0.002)


@pytest.mark.slow
def test_moco_track_beside_the_qp_over_the_recordings_largest_movement(jawdemo_fit_port, jawdemo_conversion,
                                                                      qp_tracking, tmp_path):
    """MocoTrack (DeGroote port, 40 ms mesh, about 11 minutes on 2 cores) over 4.4-6.0 s, beside the QP
    (Millard port, every 15 ms frame) over the same window, both off the recorded sagittal path."""
    from jawport.porting.formats.opensim import write_opensim_model
    from jawport.porting.methods.catalogue import with_muscle_model
    from jawport.validation.jaws3d import MOCO_WINDOW_S, moco_track_recording

    degroote = write_opensim_model(with_muscle_model(jawdemo_fit_port, "degroote"), tmp_path / "degroote").osim
    track = moco_track_recording(jawdemo_conversion, degroote, tmp_path)
    figures = track.figures()
    assert figures["status"] == "Solve_Succeeded" and track.solution_path.is_file()
    assert figures["window_s"] == pytest.approx(MOCO_WINDOW_S, abs=1e-9)
    assert figures["incisor_rms_mm"] == pytest.approx(0.187, abs=0.03)
    assert figures["incisor_max_mm"] == pytest.approx(0.493, abs=0.1)
    inside = (qp_tracking.times_s >= MOCO_WINDOW_S[0]) & (qp_tracking.times_s <= MOCO_WINDOW_S[1])
    qp_rms = float(np.sqrt(np.mean(qp_tracking.incisor_error_mm[inside] ** 2)))
    assert qp_rms == pytest.approx(QP_RMS_IN_MOCO_WINDOW_MM, abs=0.01)


def test_the_default_filter_tracks_the_recording_from_its_first_time(model, jawdemo_conversion, tmp_path):
    """OpenSim's filtered frames begin half a frame before the recording, at a pose its padding mirrors
    behind the posterior wall and into the teeth; a run started there clenched and stayed 1.48 mm RMS
    off. Started at the recording's first time, the filtered run is off the recorded path by what the
    filter smooths away."""
    from jawport.inverse.opensim.motion import DEFAULT_LOWPASS_HZ
    from jawport.validation.jaws3d import track_recording

    groups = {g.name: g.muscles for g in model.groups if g.name in ("open", "close")}
    tracking = track_recording(jawdemo_conversion, tmp_path, DEFAULT_LOWPASS_HZ)
    figures = tracking.figures(groups)
    assert tracking.times_s[0] == pytest.approx(0.014, abs=1e-9)  # one 14 ms step from t = 0, not from -7 ms
    assert figures["incisor_rms_mm"] == pytest.approx(0.150, abs=0.015)
    assert figures["group_peak_mean_activation"]["close"] < 0.05  # no clench at the start
