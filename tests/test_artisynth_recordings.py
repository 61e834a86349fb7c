"""ArtiSynth's JawDemo configuration and its stiffness recording as ground truth.

The recording (``models/artisynth_recordings/stiffness/``: +-4 N on the lower incisor, 20 s)
runs through the planar replica stepped as ArtiSynth's BackwardEuler does and step-converged,
and through the OpenSim and DART ports of ``jawdemo`` (fit method and thesis workflow). The
first 2 s (the gravity drop, one closing peak on the bite planes and one opening peak) run in
``make test``; the whole 20 s under the ``slow`` marker. Figures measured on this machine are
pinned with their tolerance.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from jawport.cli import main
from jawport.ground.errors import ModelError
from jawport.models.configuration import CONFIGURATIONS, JAWDEMO, JAWMODEL
from jawport.porting.formats.skel import read_port_spec
from jawport.porting.ported.tmj import artisynth_tmj_of, two_dof_tmj_of
from jawport.validation.artisynth_recordings import (
    compare_tracks,
    dart_track,
    opensim_track,
    recording_track,
    replica_track,
    stiffness_recording,
)

WINDOW_S = 2.0
TARGET_RMSE_MM = 0.5


@pytest.fixture(scope="module")
def jawdemo(jawdemo_model):
    return jawdemo_model


@pytest.fixture(scope="module")
def recording():
    return stiffness_recording()


@pytest.fixture(scope="module")
def window(recording):
    return recording_track(recording, WINDOW_S)


@pytest.fixture(scope="module")
def artisynth_run(jawdemo, recording):
    return replica_track(jawdemo, recording, "artisynth", WINDOW_S)


@pytest.fixture(scope="module")
def converged_run(jawdemo, recording):
    return replica_track(jawdemo, recording, "converged", WINDOW_S)


@pytest.fixture(scope="module")
def jawdemo_ports(jawdemo, jawdemo_fit_port):
    """The fit port (conftest.py, shared with the FMU's bite contact tests) and the thesis workflow's."""
    from jawport.porting.methods.catalogue import port
    from jawport.porting.methods.passive_opening import passive_opening_lengths

    return {"fit": jawdemo_fit_port, "passive-opening": port(jawdemo, "passive-opening", "two-dof",
                                                             passive_opening_lengths(jawdemo))}


# ---------------------------------------------------------------- the configurations


def test_the_configurations_are_named_after_artisynth_classes_and_jawmodel_stays_the_default(model):
    assert set(CONFIGURATIONS) == {"jawmodel", "jawdemo", "jawlarynxdemo"}
    assert model.artisynth is JAWMODEL
    assert (JAWDEMO.tmj_surfaces, JAWDEMO.integrator, JAWDEMO.max_step_s) == ("planar", "BackwardEuler", 1e-3)
    assert (JAWDEMO.damping_translational_n_s_per_m, JAWDEMO.damping_rotational_n_m_s_per_rad) == (10.0, 1e-4)
    assert JAWDEMO.lateral_wall_offset_mm == 0.0
    with pytest.raises(ModelError, match="unknown ArtiSynth configuration 'jawlarynx'"):
        model.configured("jawlarynx")
    with pytest.raises(ModelError, match="the jawmodel model cannot run as jawlarynxdemo"):
        model.configured("jawlarynxdemo")


def test_jawdemo_holds_each_condyle_on_a_two_sided_40_degree_plane(jawdemo):
    tmj = artisynth_tmj_of(jawdemo)
    plane = tmj.surface("LTMJ")
    assert plane.two_sided and plane.origin_mm == jawdemo.marker("ltmj").position_mm
    assert plane.normal == pytest.approx((0.0, math.sin(math.radians(40)), -math.cos(math.radians(40))))
    assert not any(getattr(tmj.surface(name), "two_sided", False) for name in ("LPOST", "LLTRL", "LBITE"))


def test_jawdemo_two_dof_joint_runs_straight_at_40_degrees_with_the_bite_contact(jawdemo, model):
    joint = two_dof_tmj_of(jawdemo)
    a, b, c = joint.path.coefficients
    assert (a, b) == pytest.approx((0.0, 0.0), abs=1e-15) and c == pytest.approx(-math.tan(math.radians(40)))
    assert joint.jaw_damping.point_mm == (0.0, 0.0, 0.0) and joint.jaw_damping.translational_n_s_per_m == 10.0
    assert joint.bite_contact.names == ("lbite", "rbite")
    teeth = two_dof_tmj_of(model).bite_contact  # jawmodel: the same planes, a stiffer law
    assert teeth.names == ("lbite", "rbite") and teeth.normal == joint.bite_contact.normal
    assert (teeth.stiffness_n_per_mm2, joint.bite_contact.stiffness_n_per_mm2) == (1e5, 2000.0)
    assert (two_dof_tmj_of(model).protrusion_law.stiffness, joint.protrusion_law.stiffness) == (1e5, 50.0)
    # closing presses the bite points into their planes: the contact opens the jaw
    assert joint.contact_generalized_force_si(-0.002, 0.0)[0] > 0
    assert np.all(joint.contact_generalized_force_si(0.01, 0.0) == 0)


# ---------------------------------------------------------------- the recording's conditions


def test_the_art_file_gives_the_recording_conditions(recording):
    assert recording.marker == "lowerincisor" and recording.model == "models/jawmodel"
    assert recording.load_property.endswith("frameMarkers/lowerincisor:externalForce")
    assert recording.output_property.endswith("frameMarkers/lowerincisor:displacement")
    assert (recording.duration_s, recording.output_interval_s) == (20.0, 0.01)
    assert len(recording.times_s) == 2000 and recording.times_s[0] == pytest.approx(0.01)
    assert recording.load(0.5) == pytest.approx([0.0, 0.0, 4.0])
    assert recording.load(1.5) == pytest.approx([0.0, 0.0, -4.0])


def test_the_load_follows_artisynth_s_pre_2014_cubic_ends(recording):
    tangents = recording.load.probe.tangents()[:, 2]
    assert tangents[0] == 0.0 and tangents[-1] == pytest.approx(4000.0) and tangents[1] == pytest.approx(0.0)
    current = dataclasses.replace(recording.load.probe, ends="current").tangents()[:, 2]
    assert current[0] == pytest.approx(8000.0)


# ---------------------------------------------------------------- the replica


def test_artisynth_stepping_reproduces_the_recording(artisynth_run, window):
    difference = compare_tracks(artisynth_run, window)
    print(f"\nreplica, ArtiSynth stepping, first {WINDOW_S:g} s: RMSE {difference.rmse_mm:.4f} mm, "
          f"max {difference.max_mm:.4f} mm at {difference.max_at_s:g} s (wall {artisynth_run.wall_s:.1f} s)")
    assert difference.rmse_mm < TARGET_RMSE_MM
    assert difference.rmse_mm == pytest.approx(0.0593, abs=0.002)
    assert difference.max_mm == pytest.approx(0.146, abs=0.005)


def test_step_converged_replica_is_converged_and_1_9_mm_from_artisynth_stepping(jawdemo, recording, converged_run,
                                                                               artisynth_run, window):
    half = replica_track(jawdemo, recording, "converged", WINDOW_S, time_step_s=5e-4)
    halving = compare_tracks(converged_run, half)
    apart = compare_tracks(converged_run, artisynth_run)
    to_recording = compare_tracks(converged_run, window)
    print(f"\nstep-converged replica: step halving {halving.rmse_mm:.4f} mm RMS; vs ArtiSynth stepping "
          f"{apart.rmse_mm:.3f} mm RMS (max {apart.max_mm:.3f} mm); vs recording {to_recording.rmse_mm:.3f} mm")
    assert halving.rmse_mm < 0.02
    assert apart.rmse_mm == pytest.approx(1.89, abs=0.05)
    assert to_recording.rmse_mm == pytest.approx(1.88, abs=0.05)


def test_artisynth_stepping_is_refused_for_jawmodel(model, recording):
    with pytest.raises(ModelError, match="step-converged only"):
        replica_track(model, recording, "artisynth", 0.1)


@pytest.mark.slow
def test_the_whole_recording_with_artisynth_stepping_and_the_step_converged_replica(jawdemo, recording):
    reference = recording_track(recording, recording.duration_s)
    end = compare_tracks(replica_track(jawdemo, recording, "artisynth"), reference)
    start = compare_tracks(replica_track(jawdemo, recording, "artisynth", load_at="step_start"), reference)
    converged = compare_tracks(replica_track(jawdemo, recording, "converged"), reference)
    print(f"\n20 s: ArtiSynth stepping {end.rmse_mm:.4f} mm (load at step start {start.rmse_mm:.4f} mm), "
          f"step-converged {converged.rmse_mm:.3f} mm")
    assert end.rmse_mm == pytest.approx(0.0620, abs=0.002) and end.max_mm == pytest.approx(0.146, abs=0.005)
    assert start.rmse_mm == pytest.approx(0.0448, abs=0.002)
    assert converged.rmse_mm == pytest.approx(1.90, abs=0.05)


# ---------------------------------------------------------------- the ports


RUNS = {"opensim": lambda ported, recording, folder, duration: opensim_track(ported, recording, folder, duration),
        "dart": lambda ported, recording, folder, duration: dart_track(ported, recording, duration)}


def _port_figures(ports, recording, converged, window, duration, tmp_path, engines):
    figures = {}
    for method, ported in ports.items():
        for engine in engines[method]:
            track = RUNS[engine](ported, recording, tmp_path / method, duration)
            figures[engine, method] = (compare_tracks(track, converged), compare_tracks(track, window))
            print(f"\n{track.label}: vs step-converged replica {figures[engine, method][0].rmse_mm:.3f} mm RMSE, "
                  f"vs recording {figures[engine, method][1].rmse_mm:.3f} mm (wall {track.wall_s:.1f} s)")
    return figures


def test_fit_ports_follow_the_step_converged_replica(jawdemo_ports, recording, converged_run, window, tmp_path):
    """The thesis-workflow ports stand beside them in the report (tests/test_report.py, 1 s) and
    in the slow test (20 s)."""
    engines = {"fit": ("opensim", "dart"), "passive-opening": ()}
    figures = _port_figures(jawdemo_ports, recording, converged_run, window, WINDOW_S, tmp_path, engines)
    for engine in ("opensim", "dart"):
        to_replica, to_recording = figures[engine, "fit"]
        assert to_replica.rmse_mm < TARGET_RMSE_MM
        assert to_replica.rmse_mm == pytest.approx(0.128, abs=0.02)
        assert to_recording.rmse_mm == pytest.approx(1.91, abs=0.1)


def test_the_bite_contact_holds_the_closed_jaw(jawdemo_ports, recording, converged_run):
    ported = jawdemo_ports["fit"]
    tmj = dataclasses.replace(ported.tmj, bite_contact=None)
    without = dart_track(dataclasses.replace(ported, tmj=tmj), recording, 0.5)
    with_contact = dart_track(ported, recording, 0.5)
    gap = compare_tracks(without, converged_run)
    held = compare_tracks(with_contact, converged_run)
    print(f"\nDART fit port, first 0.5 s, vs step-converged replica: with bite contact {held.rmse_mm:.3f} mm RMSE "
          f"(max {held.max_mm:.3f}), without {gap.rmse_mm:.3f} mm (max {gap.max_mm:.3f})")
    assert held.rmse_mm < TARGET_RMSE_MM < gap.rmse_mm


@pytest.mark.slow
def test_fit_ports_over_the_whole_recording(jawdemo, jawdemo_ports, recording, tmp_path):
    reference = recording_track(recording, recording.duration_s)
    converged = replica_track(jawdemo, recording, "converged")
    engines = dict.fromkeys(jawdemo_ports, ("opensim", "dart"))
    figures = _port_figures(jawdemo_ports, recording, converged, reference, recording.duration_s, tmp_path, engines)
    for engine in ("opensim", "dart"):
        assert figures[engine, "fit"][0].rmse_mm < TARGET_RMSE_MM
        assert figures[engine, "fit"][0].rmse_mm == pytest.approx(0.125, abs=0.02)
        assert figures[engine, "fit"][1].rmse_mm == pytest.approx(1.93, abs=0.1)
        assert figures[engine, "passive-opening"][0].rmse_mm == pytest.approx(7.16, abs=0.2)


# ---------------------------------------------------------------- the command line


@pytest.fixture(scope="module")
def jawdemo_conversion(tmp_path_factory):
    out = tmp_path_factory.mktemp("jawdemo") / "out"
    assert main(["convert", "--artisynth", "jawdemo", "-o", str(out)]) == 0
    return out


def test_convert_records_the_configuration_and_its_joint(jawdemo_conversion):
    manifest = json.loads((jawdemo_conversion / "manifest.json").read_text())
    assert manifest["artisynth"] == "jawdemo" and manifest["options"]["artisynth"] == "jawdemo"
    slope_deg = -math.degrees(math.tan(math.radians(40)))
    assert manifest["tmj"]["articular_path"]["start_slope_deg"] == pytest.approx(slope_deg)
    assert manifest["tmj"]["bite_contact"]["points_mm"]["lbite"] == [24.8, -20.4, 47.0]
    assert any("straight path descending at 40 degrees" in a for a in manifest["approximations"])
    spec = read_port_spec(jawdemo_conversion / "hannam2008.skel")
    assert spec.tmj.bite_contact.names == ("lbite", "rbite")
    assert spec.tmj.path.drop_mm == pytest.approx(10.069, abs=1e-3)


def test_simulate_runs_the_replica_of_the_converted_configuration(jawdemo_conversion, tmp_path, capsys):
    from jawport.porting.formats.storage import read_storage

    assert main(["simulate", str(jawdemo_conversion), "--engine", "replica", "--duration", "0.05",
                 "-o", str(tmp_path / "run")]) == 0
    assert "replica (jawdemo, artisynth stepping)" in capsys.readouterr().out
    times, columns = read_storage(tmp_path / "run" / "markers.sto")
    assert times[-1] == pytest.approx(0.05) and columns["lowerincisor_ty"][-1] < columns["lowerincisor_ty"][0]
    assert main(["simulate", str(jawdemo_conversion), "--engine", "opensim", "--stepping", "converged",
                 "--duration", "0.05", "-o", str(tmp_path / "bad")]) == 2
