"""Moco-ready ports (``convert --muscle degroote``): OpenSim's DeGrooteFregly2016Muscle with the
parameters of the same porting method; it loads in OpenSim 4.6, follows the replica in passive
and maximal opening, and MocoInverse solves its motion."""

from __future__ import annotations

import numpy as np
import opensim
import pytest

from jawport.models import frames
from jawport.models.excitations import THESIS_OPENERS
from jawport.muscles.degroote import active_force_length_multiplier, passive_force_multiplier
from jawport.porting.engines.opensim import simulate_constant_excitations
from jawport.porting.methods.catalogue import with_muscle_model

OPENERS = dict.fromkeys(THESIS_OPENERS, 1.0)
# incisor RMSE (mm) against the DART replica over 1 s: (DeGroote fit port, Millard fit port); the DeGroote
# port's passive figure was 2.063 mm before jawmodel's ports had their teeth and stiff posterior stop
FOLLOWS_REPLICA = {"passive": (1.938, 0.124), "maximal": (5.860, 4.922)}


@pytest.fixture(scope="module")
def degroote_fit_port(fit_port):
    return with_muscle_model(fit_port, "degroote")


@pytest.fixture(scope="module")
def osim_files(fit_port, degroote_fit_port, tmp_path_factory):
    from jawport.porting.formats.opensim import write_opensim_model

    folder = tmp_path_factory.mktemp("moco")
    return {"degroote": write_opensim_model(degroote_fit_port, folder / "degroote").osim,
            "millard": write_opensim_model(fit_port, folder / "millard").osim}


@pytest.mark.parametrize("scale, strain", [(1.0, 0.6), (1.7, 4.0), (2.9, 25.0)])
def test_degroote_curves_are_opensims(scale, strain):
    muscle = opensim.DeGrooteFregly2016Muscle()
    muscle.set_active_force_width_scale(scale)
    muscle.set_passive_fiber_strain_at_one_norm_force(strain)
    muscle.finalizeFromProperties()
    lengths = np.linspace(0.3, 1.7, 15)
    np.testing.assert_allclose(active_force_length_multiplier(lengths, scale),
                               [muscle.calcActiveForceLengthMultiplier(float(x)) for x in lengths], atol=1e-12)
    np.testing.assert_allclose(passive_force_multiplier(lengths, strain),
                               [muscle.calcPassiveForceMultiplier(float(x)) for x in lengths], atol=1e-12)


def test_degroote_port_loads_in_opensim_with_its_fitted_parameters(osim_files, degroote_fit_port):
    model = opensim.Model(str(osim_files["degroote"]))
    model.initSystem()
    muscles = model.getMuscles()
    assert muscles.getSize() == 24
    first = degroote_fit_port.muscles[0]
    written = opensim.DeGrooteFregly2016Muscle.safeDownCast(muscles.get(first.name))
    assert written is not None and written.get_ignore_tendon_compliance()
    assert written.get_optimal_fiber_length() == pytest.approx(first.degroote.optimal_fiber_length_mm * 1e-3)
    assert written.get_active_force_width_scale() == pytest.approx(first.degroote.active_force_width_scale)
    assert 1.0 <= first.degroote.active_force_width_scale <= 3.0
    assert model.getForceSet().get("jaw_damping").getConcreteClassName() == "ExpressionBasedBushingForce"


def test_thesis_workflow_degroote_keeps_its_lengths(thesis_port):
    ported = with_muscle_model(thesis_port, "degroote")
    for item in ported.muscles:
        assert item.degroote.optimal_fiber_length_mm == item.millard.optimal_fiber_length_mm
        assert item.degroote.passive_fiber_strain_at_one_norm_force == 0.6


@pytest.mark.parametrize("scenario", ["passive", "maximal"])
def test_degroote_port_follows_the_replica(model, osim_files, scenario):
    """Today's figures beside the Millard fit port's: DeGroote's passive curve is positive from a
    fibre of 0.2 optimal lengths on, where Peck's is zero up to its optimal length (README)."""
    from jawport.porting.engines.replica import simulate

    excitations = {} if scenario == "passive" else OPENERS
    replica = simulate(model, excitations, 1.0)
    track = replica.trajectories_mm["lowerincisor"]
    reference = frames.vector_to_si(track - track[0])
    found = {}
    for muscle, path in osim_files.items():
        run = simulate_constant_excitations(path, excitations, 1.0)
        incisor = 1e3 * run.marker_displacement_m("lowerincisor")
        along = np.column_stack([np.interp(replica.times_s, run.times_s, incisor[:, k]) for k in range(3)])
        found[muscle] = float(np.sqrt(np.mean(np.sum((along - reference) ** 2, axis=1))))
    degroote, millard = FOLLOWS_REPLICA[scenario]
    assert found["degroote"] == pytest.approx(degroote, abs=0.1)
    assert found["millard"] == pytest.approx(millard, abs=0.02)


def test_moco_tracks_reference_file_goes_beside_its_solution_not_into_the_working_folder(osim_files, tmp_path,
                                                                                        monkeypatch):
    """MocoTrack writes ``<its name>_tracked_states.sto`` when it builds its study; a run from the
    repository once left one there."""
    from jawport.inverse.opensim.moco import _track
    from jawport.porting.formats.storage import write_storage

    working, beside = tmp_path / "working", tmp_path / "solution"
    working.mkdir(), beside.mkdir()
    monkeypatch.chdir(working)
    times = np.linspace(0.0, 0.1, 11)
    states = write_storage(tmp_path / "states.sto", "states", times,
                           {"/jointset/tmj/tmj_opening/value": 0.1 * times,
                            "/jointset/tmj/tmj_protrusion/value": 0.01 * times})
    _track(opensim, osim_files["degroote"], states, 0.0, 0.1, {"/jointset/tmj/tmj_opening/value": 1.0}, 0.05,
           1e-3, beside / "moco_track").initialize()
    assert list(working.iterdir()) == []
    assert [p.name for p in beside.iterdir()] == ["moco_track_tracked_states.sto"]


@pytest.mark.slow
def test_moco_inverse_solves_the_degroote_ports_own_motion(osim_files, tmp_path):
    from jawport.inverse.opensim.moco import moco_inverse
    from jawport.porting.formats.storage import write_storage

    run = simulate_constant_excitations(osim_files["degroote"], {k: 0.3 for k in OPENERS}, 0.3, report_step_s=0.01)
    kinematics = write_storage(tmp_path / "kinematics.sto", "kinematics", run.times_s,
                               {f"/jointset/tmj/{name}/value": run.coordinates[name]
                                for name in ("tmj_opening", "tmj_protrusion")})
    result = moco_inverse(osim_files["degroote"], kinematics, 0.0, 0.29, solution_path=tmp_path / "moco.sto")
    assert result.success and result.status == "Solve_Succeeded"
    assert (tmp_path / "moco.sto").is_file()
    assert len(result.activations) == 24
    ip = result.activations["/forceset/lip"]
    assert 0.1 < ip[len(ip) // 2] < 0.6  # the forward run's 0.3, through Moco's own muscle solution


@pytest.fixture(scope="module")
def arm26_beside_moco():
    from jawport.validation.moco_inverse import compare_arm26_with_moco

    return compare_arm26_with_moco()


@pytest.mark.slow
def test_arm26_qp_beside_moco_inverse_on_the_same_degroote_model(arm26_beside_moco):
    """Goal RMS 0.02; today 0.023 (Moco's activation dynamics and force-velocity, which the
    QP's Static Optimization problem leaves out; README). Wall times: benchmarks/moco_inverse.py."""
    found = arm26_beside_moco
    figures = found.figures()
    assert figures["moco_status"] == "Solve_Succeeded"
    assert found.muscle_names == ("TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA")
    assert figures["rms_interior"] == pytest.approx(0.0232, abs=0.003)
    assert figures["max_interior"] == pytest.approx(0.0437, abs=0.01)
    assert figures["rms_whole"] > figures["rms_interior"]  # Moco's free start and end activations


@pytest.fixture(scope="module")
def jaw_beside_moco(model, jawdemo_fit_port, tmp_path_factory):
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.conversion import convert
    from jawport.porting.formats.opensim import write_opensim_model
    from jawport.validation.jaw_moco import compare_jaw_with_moco

    folder = tmp_path_factory.mktemp("jaw_moco")
    millard = folder / "millard"
    convert(jawdemo_fit_port, hannam2008_folder(), millard, {"artisynth": "jawdemo", "porting": "fit"})
    degroote = write_opensim_model(with_muscle_model(jawdemo_fit_port, "degroote"), folder / "degroote").osim
    return compare_jaw_with_moco(model, degroote, millard, folder / "solutions")


@pytest.mark.slow
def test_jaw_moco_inverse_beside_the_closed_loop_qp(jaw_beside_moco):
    found = jaw_beside_moco
    figures = found.figures()
    assert found.solutions["moco_inverse"].is_file() and found.solutions["kinematics"].is_file()
    assert figures["qp_error_rms_mm"] == pytest.approx(0.0189, abs=0.005)
    assert figures["qp_vs_moco_inverse_rms"] == pytest.approx(0.0154, abs=0.003)
    qp, moco = figures["peaks_qp_moco"]["lip"]
    assert qp == pytest.approx(0.112, abs=0.01) and moco == pytest.approx(0.106, abs=0.01)  # ArtiSynth 0.104


def test_target_coordinates_bring_the_incisor_onto_the_target(jawdemo_fit_port, tmp_path):
    from jawport.inverse.studies.artisynth_inverse import incisor_target
    from jawport.porting.formats.storage import read_storage
    from jawport.porting.ported.port_spec import port_spec
    from jawport.validation.jaw_moco import COORDINATE_PATHS, target_kinematics

    spec = port_spec(jawdemo_fit_port)
    times, columns = read_storage(target_kinematics(spec, tmp_path / "kinematics.sto"))
    incisor = frames.point_from_si(np.asarray(spec.marker("lowerincisor").position_m))
    for k in (0, 30, 50, 80):
        moved = spec.tmj.move_points(incisor, columns[COORDINATE_PATHS[0]][k], 1e3 * columns[COORDINATE_PATHS[1]][k])
        np.testing.assert_allclose(moved, frames.point_from_si(incisor_target()(times[k])), atol=1e-6)


def test_report_section_inverse_beside_moco_plots_each_left_muscle():
    from jawport.report.opensim_inverse import _moco_plot, _moco_table

    times = np.linspace(0.0, 1.0, 11)
    moco = {"figures": {"qp_error_rms_mm": 0.12, "qp_vs_moco_inverse_rms": 0.015,
                        "wall_s": {"moco_inverse": 12.7, "qp_closed_loop": 4.1}},
            "peaks_qp_moco": {"lip": (0.112, 0.106), "rip": (0.112, 0.106)},
            "series": {"times_s": times, "qp lip": times, "moco lip": times ** 2},
            "plotted_muscles": ["lip"]}
    plot = _moco_plot(moco)
    assert plot.plot_id == "plot-inverse-beside-moco" and plot.image_base64
    table = _moco_table(moco)
    assert "lip peak: QP / MocoInverse" in str(table) and "rip" not in str(table)
