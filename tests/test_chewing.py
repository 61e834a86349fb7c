"""ArtiSynth's chewing recordings and the whole-model replica: the recordings' excitations read from
their probes, what the recordings themselves show about the model that made them, and the replica
stepped as ArtiSynth steps it (SymplecticEuler at 0.1 ms) beside them."""

from __future__ import annotations

import numpy as np
import pytest

from jawport.ground.errors import ConversionError
from jawport.models.shipped import hannam2008_folder
from jawport.porting.artisynth.chewing import (
    CHEWING_ART,
    CLOSERS_REST_EXCITATION,
    probe_excitations,
    read_chewing_recording,
    read_raw_table,
)
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.artisynth.probe_bindings import read_probe_bindings
from jawport.porting.engines.larynx_replica import LarynxReplicaSettings
from jawport.validation.chewing_recordings import (
    as_recorded,
    chewing_comparison,
    chewing_folder,
    recorded_strengths,
    with_strengths,
)

PRINT_STEP = 0.01  # the recordings' %8.2f


@pytest.fixture(scope="module")
def whole():
    return read_artisynth_model(hannam2008_folder(), artisynth="jawlarynxdemo")


@pytest.fixture(scope="module")
def recorded():
    """Each chewing recording's output probes, read once."""
    return {name: read_chewing_recording(chewing_folder(name)) for name in CHEWING_ART}


@pytest.fixture(scope="module")
def probes(whole):
    """Each chewing recording's excitation probes, read once."""
    return {name: probe_excitations(chewing_folder(name) / CHEWING_ART[name], whole) for name in CHEWING_ART}


def _recorded_columns(name: str, raw: str) -> list[str]:
    art = chewing_folder(name) / CHEWING_ART[name]
    (probe,) = [b for b in read_probe_bindings(art) if b.attached_file.name == raw]
    return [path.split("/")[-1].split(":")[0] for path in probe.properties]


@pytest.mark.parametrize(("name", "shift_s", "differing"), [
    ("leftchew", -1e-4, 2), ("hingeopenchew", -1e-4, 0), ("leftchew", 0.0, 81), ("hingeopenchew", 0.0, 34)])
def test_probe_excitations_equal_the_recorded_net_excitations_one_step_earlier(recorded, probes, name, shift_s,
                                                                              differing):
    """The recorded net excitation at t is the probes' value at t - 0.1 ms (the step's start), printed
    with 2 decimals: equal in all values but lip's first two milliseconds (its probe starts at 0)."""
    times, values = recorded[name].series("musclesExcitation")
    excitations = probes[name].trace(times + shift_s)
    columns = _recorded_columns(name, "musclesExcitation.raw")
    difference = np.array([np.round(excitations[muscle], 2) - values[:, k] for k, muscle in enumerate(columns)])
    assert values.size == 28 * len(times)
    assert int((np.abs(difference) > 1e-9).sum()) == differing
    assert np.abs(difference).max() < 2 * PRINT_STEP + 1e-9


def test_the_closers_rest_at_a_thousandth_of_their_maximal_force_in_the_recordings(whole, recorded):
    _, forces = recorded["leftchew"].series("musclesForceNorm")
    columns = _recorded_columns("leftchew", "musclesForceNorm.raw")
    closers = next(g.muscles for g in whole.groups if g.name == "close")
    for k, muscle in enumerate(columns):
        expected = CLOSERS_REST_EXCITATION * whole.muscle(muscle).peck.max_force_n if muscle in closers else 0.0
        # half a print step, and 1 mN for the first millisecond's motion (muscle damping, 1 N*s/m)
        assert forces[0, k] == pytest.approx(expected, abs=PRINT_STEP / 2 + 1e-3), muscle


def test_the_recorded_lateral_pterygoids_pull_less_than_the_sources_law_gives(whole, recorded, probes):
    """A shortfall the recordings show: the closers' recorded force is excitation x maximal force to
    0.3 % once the jaw is closed; the inferior and superior lateral pterygoids' is 0.70-0.75 and 0.49-0.64
    of it over the whole opening (the current JawModel's Peck law gives 0.99 and 0.54 at rest)."""
    times, forces = recorded["leftchew"].series("musclesForceNorm")
    columns = _recorded_columns("leftchew", "musclesForceNorm.raw")
    excitations = probes["leftchew"].trace(times - 1e-4)

    def gain(muscle: str, when) -> float:
        k = columns.index(muscle)
        chosen = when & (excitations[muscle] > 0.02)
        return float(np.median(forces[chosen, k] / (excitations[muscle][chosen]
                                                     * whole.muscle(muscle).peck.max_force_n)))

    closed = (times > 0.58) & (times < 0.68)
    opening = times < 0.45
    assert [round(gain(m, closed), 3) for m in ("lat", "rat", "lsm", "rmp")] == pytest.approx([1.0] * 4, abs=0.003)
    assert gain("lip", opening) == pytest.approx(0.737, abs=0.01)
    assert gain("rip", opening) == pytest.approx(0.72, abs=0.03)
    assert gain("lsp", opening) == pytest.approx(0.57, abs=0.02)
    assert gain("rsp", opening) == pytest.approx(0.55, abs=0.04)


def test_an_exciter_probe_drives_its_groups_muscles_on_its_side(probes):
    excitations = probes["hingeopenchew"]
    exciters = [d for d in excitations.probes if d.exciter]
    names = {tuple(excitations.names[k] for k in d.muscles) for d in exciters}
    assert ("ram", "rpm") in names and ("lpd", "lsh") in names
    exchanged = excitations.with_sides_exchanged()
    at = np.linspace(0.0, 1.0, 11)
    assert np.array_equal(exchanged.trace(at)["lam"], excitations.trace(at)["ram"])


def test_a_raw_table_with_a_short_row_is_refused_at_its_line(tmp_path):
    path = tmp_path / "incisorDisp.raw"
    path.write_text(" 0.001  0.00  0.00  0.00\n 0.002  0.00  0.00\n")
    with pytest.raises(ConversionError, match=r"incisorDisp\.raw:2: expected 4 numbers"):
        read_raw_table(path)


# ---------------------------------------------------------------- the replica beside the recordings


def test_the_first_30_ms_of_leftchew_with_the_sides_exchanged_and_as_labelled(whole, recorded):
    """leftchew's motion is the mirror image of what its labels drive: exchanged, the incisor goes
    left first as recorded; as labelled it goes right."""
    exchanged = chewing_comparison(whole, "leftchew", 0.03)
    labelled = chewing_comparison(whole, "leftchew", 0.03, exchange_sides=False)
    assert exchanged.points["lowerincisor"].rmse_mm == pytest.approx(0.332, abs=0.005)
    assert labelled.points["lowerincisor"].rmse_mm == pytest.approx(0.513, abs=0.005)
    assert exchanged.points["hyoidRef"].rmse_mm == pytest.approx(0.340, abs=0.005)
    _, incisor = recorded["leftchew"].series("incisorDisp")
    assert incisor[29, 0] > 0.2  # left, at 30 ms
    assert exchanged.run.displacements_mm["lowerincisor"][-1, 0] > 0.4
    assert labelled.run.displacements_mm["lowerincisor"][-1, 0] < -0.4



def test_the_runs_body_poses_carry_the_tracked_markers_from_icp_to_where_the_run_has_them(whole):
    """x = R x_ICP + t of each marker's body, at every sample, gives the displacements the run reports."""
    run = chewing_comparison(whole, "leftchew", 0.01).run
    assert set(run.rotations) == {body.name for body in whole.dynamic_bodies}
    moved = 0.0
    for name in ("lowerincisor", "hyoidRef", "ltmj"):
        marker = whole.marker(name)
        at_icp = np.asarray(marker.position_mm)
        placed = run.rotations[marker.body] @ at_icp + run.translations_mm[marker.body]
        np.testing.assert_allclose(placed - at_icp, run.displacements_mm[name], rtol=0, atol=1e-12)
        moved = max(moved, float(np.abs(run.displacements_mm[name]).max()))
    rotations = np.concatenate(list(run.rotations.values()))
    np.testing.assert_allclose(rotations @ rotations.transpose(0, 2, 1), np.broadcast_to(np.eye(3), rotations.shape),
                               atol=1e-12)
    assert moved > 0.05  # the poses are not the rest pose


# ---------------------------------------------------------------- whole recorded runs (slow: 25-40 s each)


@pytest.fixture(scope="module")
def leftchew_runs(whole):
    strengths = recorded_strengths(whole)
    return {"sources": chewing_comparison(whole, "leftchew"),
            "recorded strengths": chewing_comparison(with_strengths(whole, strengths), "leftchew"),
            "strengths": strengths}


def _figures(comparison) -> dict[str, float]:
    points = comparison.points
    return {"incisor": points["lowerincisor"].rmse_mm, "hyoid": points["hyoidRef"].rmse_mm,
            "ltmj": points["ltmj"].rmse_mm, "rtmj": points["rtmj"].rmse_mm}


@pytest.mark.slow
def test_leftchew_whole_run_with_the_sources_and_with_the_recorded_pterygoid_strengths(leftchew_runs):
    """Shortfall (goal 0.5 mm and 5 %): the sources' model follows leftchew at 2.97 mm incisor RMSE;
    with the lateral pterygoids at the strengths the recording's own force probe shows (0.735, 0.568
    of the sources'), 1.48 mm, the condyles at 0.36 mm, the hyoid 1.28 mm."""
    assert leftchew_runs["strengths"] == pytest.approx({"ip": 0.735, "sp": 0.568}, abs=0.002)
    assert _figures(leftchew_runs["sources"]) == pytest.approx(
        {"incisor": 2.967, "hyoid": 0.958, "ltmj": 2.084, "rtmj": 1.602}, abs=0.02)
    assert _figures(leftchew_runs["recorded strengths"]) == pytest.approx(
        {"incisor": 1.479, "hyoid": 1.276, "ltmj": 0.360, "rtmj": 0.354}, abs=0.02)
    replica, recorded = leftchew_runs["recorded strengths"].bolus_peak_n["rightbolus"]
    assert recorded == 32.1
    assert replica / recorded - 1 == pytest.approx(0.133, abs=0.01)
    assert leftchew_runs["sources"].bolus_peak_n["rightbolus"][0] / recorded - 1 == pytest.approx(0.171, abs=0.01)


@pytest.mark.slow
def test_leftchew_as_labelled_and_with_the_medial_walls_is_farther(whole):
    """The inferences of docs/artisynth.md, by their figures: the labels as written (6.39 mm) and the
    two later constraint rows (the medial walls) enabled (4.00 mm) both move the replica away."""
    labelled = chewing_comparison(whole, "leftchew", exchange_sides=False)
    medial = chewing_comparison(whole, "leftchew", settings=LarynxReplicaSettings(medial_walls=True))
    assert _figures(labelled)["incisor"] == pytest.approx(6.386, abs=0.02)
    assert _figures(medial)["incisor"] == pytest.approx(3.996, abs=0.02)
    assert _figures(medial)["hyoid"] == pytest.approx(2.876, abs=0.02)


@pytest.mark.slow
def test_hingeopenchew_whole_run(whole):
    """Shortfall: 1.18 mm incisor and 1.21 mm hyoid RMSE, the bolus peak 15 % above the recorded 31.7 N."""
    comparison = chewing_comparison(whole, "hingeopenchew")
    assert _figures(comparison) == pytest.approx({"incisor": 1.175, "hyoid": 1.206, "ltmj": 0.449, "rtmj": 0.125},
                                                 abs=0.02)
    replica, recorded = comparison.bolus_peak_n["rightbolus"]
    assert (recorded, replica / recorded - 1) == pytest.approx((31.66, 0.147), abs=0.01)


@pytest.mark.slow
def test_the_replica_is_step_converged_at_artisynths_step(whole):
    """SymplecticEuler at 0.1 ms and at 0.05 ms over leftchew's opening and first chewing stroke (0.6 s):
    0.072 mm RMS apart at the incisor and 0.010 mm at the hyoid, 1/40 and 1/100 of the replica's distance
    from the recording."""
    full = chewing_comparison(whole, "leftchew", 0.6)
    half = chewing_comparison(whole, "leftchew", 0.6, settings=LarynxReplicaSettings(time_step_s=5e-5, record_every=20))
    rms = {}
    for marker in ("lowerincisor", "hyoidRef"):
        difference = np.linalg.norm(full.run.displacements_mm[marker] - half.run.displacements_mm[marker], axis=1)
        rms[marker] = float(np.sqrt(np.mean(difference**2)))
    assert rms == pytest.approx({"lowerincisor": 0.072, "hyoidRef": 0.010}, abs=0.005)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "expected", "bolus_off"), [
    ("leftchew", {"incisor": 1.203, "hyoid": 0.604, "ltmj": 0.577, "rtmj": 0.351}, -0.033),
    ("hingeopenchew", {"incisor": 0.772, "hyoid": 1.353, "ltmj": 0.431, "rtmj": 0.117}, -0.020)])
def test_the_whole_runs_as_the_recordings_show_the_model(whole, name, expected, bolus_off):
    """Shortfall (goal 0.5 mm): with the recorded pterygoid strengths, the pharyngeal springs at rest at
    ICP and the bolus crushed at 0.9 of its maximal resistance, leftchew's incisor at 1.20 mm and hyoid at
    0.60 mm, hingeopenchew's incisor at 0.77 mm and hyoid at 1.35 mm; the bolus peaks within 5 %
    (-3.3 %, -2.0 %)."""
    comparison = chewing_comparison(as_recorded(whole), name)
    assert _figures(comparison) == pytest.approx(expected, abs=0.02)
    replica, recorded = comparison.bolus_peak_n["rightbolus"]
    assert replica / recorded - 1 == pytest.approx(bolus_off, abs=0.01)


def test_a_bolus_with_a_crush_force_is_crushed_after_its_first_step_over_it():
    from jawport.porting.engines.larynx_replica import Bolus, BolusState, bolus_force_n

    bolus = Bolus("b", np.zeros(3), None, 10.0, 3.5, 0.01, 0.001, crush_force_n=31.5)
    state = BolusState()
    assert bolus_force_n(bolus, state, 5.0, -10.0) == 0.0 and state.crushed  # crushed at the start
    assert bolus_force_n(bolus, state, 10.5, 0.0) == 0.0 and not state.crushed  # opened past the diameter
    assert bolus_force_n(bolus, state, 4.0, -100.0) == pytest.approx(3.5 * 6 + 1.0)  # squeezed, damped
    assert bolus_force_n(bolus, state, 0.95, -50.0) == pytest.approx(3.5 * 9.05 + 0.5) and state.crushed
    assert bolus_force_n(bolus, state, 0.9, -50.0) == 0.0
    without = Bolus("b", np.zeros(3), None, 10.0, 3.5, 0.01, 0.001)
    state = BolusState(crushed=False)
    assert bolus_force_n(without, state, 0.5, 0.0) == pytest.approx(33.25) and not state.crushed
    assert bolus_force_n(without, state, 0.0005, 0.0) == 0.0 and state.crushed


@pytest.fixture(scope="module")
def whole_osim(tmp_path_factory):
    from jawport.cli import main

    out = tmp_path_factory.mktemp("whole-osim") / "out"
    assert main(["convert", "--artisynth", "jawlarynxdemo", "-o", str(out)]) == 0
    return out / "hannam2008.osim"


def _port_figures(run, others: dict, recording) -> dict[str, float]:
    """The incisor's and the hyoid's RMSE (mm) of a port's run against other runs and the recording."""
    from jawport.validation.chewing_recordings import RECORDED_POINTS, track_difference

    figures = {}
    for marker in ("lowerincisor", "hyoidRef"):
        tracks = {name: (other.times_s, other.displacements_mm[marker]) for name, other in others.items()}
        tracks["recording"] = recording.series(RECORDED_POINTS[marker])
        for name, (times, values) in tracks.items():
            figures[f"{marker} vs {name}"] = track_difference(run.times_s, run.displacements_mm[marker], times,
                                                              values).rmse_mm
    return figures


@pytest.mark.slow
def test_the_whole_models_opensim_port_on_the_chewing_recordings(whole, whole_osim, leftchew_runs, recorded):
    """Shortfall (goal 0.5 mm from the replica, 1.0 mm from the recording): the .osim (two-DOF TMJ, its
    jaw muscles from jawmodel's passive opening and the others from their rest lengths, the bite
    planes, the bolus without its crush state) is 5.7 mm RMSE from the step-converged replica on
    leftchew, 4.1 mm from the recording; hingeopenchew 2.8 mm. From the rest lengths and without the
    bite planes it was 10.7, 8.6 and 3.0 mm (the closers held the jaw from opening, and drove the incisor
    9.6 mm up through the upper teeth)."""
    from jawport.validation.chewing_recordings import opensim_chewing, track_difference

    run = opensim_chewing(whole_osim, whole, "leftchew", 1.0)
    figures = _port_figures(run, {"replica": leftchew_runs["sources"].run}, recorded["leftchew"])
    assert figures == pytest.approx({"lowerincisor vs replica": 5.718, "lowerincisor vs recording": 4.136,
                                     "hyoidRef vs replica": 2.705, "hyoidRef vs recording": 2.346}, abs=0.05)
    hinge = opensim_chewing(whole_osim, whole, "hingeopenchew", 1.0)
    times, values = recorded["hingeopenchew"].series("incisorDisp")
    assert track_difference(hinge.times_s, hinge.displacements_mm["lowerincisor"], times, values).rmse_mm == \
        pytest.approx(2.783, abs=0.05)


@pytest.mark.slow
def test_the_whole_models_dart_port_on_the_chewing_recordings(whole, whole_osim, leftchew_runs, recorded):
    """The .skel's DART port (:mod:`~jawport.porting.engines.dart_whole`, the .osim's force elements on
    DART's dynamics) follows the OpenSim port on the whole of leftchew (incisor 0.016 mm and hyoid 0.011
    mm RMSE) and of hingeopenchew (incisor 0.016 mm RMSE, 0.10 mm at most), so it falls short of the
    goals as the OpenSim port does (the Millard muscles and the two-DOF TMJ; test above). Its bolus
    peaks at 36.3 N, 13 % above the recorded 32.1 N."""
    from jawport import load_dart_model
    from jawport.validation.chewing_recordings import dart_chewing, opensim_chewing, track_difference

    port = load_dart_model(whole_osim.parent)
    run = dart_chewing(port, whole, "leftchew", 1.252)
    opensim = opensim_chewing(whole_osim, whole, "leftchew", 1.252)
    figures = _port_figures(run, {"opensim": opensim, "replica": leftchew_runs["sources"].run}, recorded["leftchew"])
    assert figures == pytest.approx({"lowerincisor vs opensim": 0.0155, "hyoidRef vs opensim": 0.0108,
                                     "lowerincisor vs replica": 5.724, "lowerincisor vs recording": 4.139,
                                     "hyoidRef vs replica": 2.705, "hyoidRef vs recording": 2.346}, abs=0.005)
    times, forces = recorded["leftchew"].series("rightBolusForce")
    recorded_peak = float(forces[times <= 1.252, 0].max())
    peak = float(run.forces["bolus_rightbolus_force"].max())
    assert (recorded_peak, peak) == pytest.approx((32.1, 36.27), abs=0.05)
    hinge = dart_chewing(port, whole, "hingeopenchew", 1.0)
    hinge_opensim = opensim_chewing(whole_osim, whole, "hingeopenchew", 1.0)
    times, values = recorded["hingeopenchew"].series("incisorDisp")
    incisor = hinge.displacements_mm["lowerincisor"]
    versus = track_difference(hinge.times_s, incisor, hinge_opensim.times_s,
                              hinge_opensim.displacements_mm["lowerincisor"])
    assert (versus.rmse_mm, versus.max_mm) == pytest.approx((0.0158, 0.1007), abs=0.005)
    assert track_difference(hinge.times_s, incisor, times, values).rmse_mm == pytest.approx(2.788, abs=0.01)


@pytest.fixture(scope="module")
def whole_peck_law_osim(tmp_path_factory):
    """``convert --artisynth jawlarynxdemo --porting peck-law``'s .osim."""
    from jawport.cli import main

    out = tmp_path_factory.mktemp("whole-peck-law") / "out"
    assert main(["convert", "--artisynth", "jawlarynxdemo", "--porting", "peck-law", "-o", str(out)]) == 0
    return out / "hannam2008.osim"


@pytest.mark.slow
def test_the_whole_model_ported_by_peck_law_takes_the_jaw_only_ports_jaw_muscles(whole_peck_law_osim):
    """The manifest records the muscles as the conversion ported them, and the DART port runs those: the
    jaw muscles as the jaw-only (jawmodel) peck-law port has them, the hyoid and laryngeal muscles
    unpennated; porting again by the recorded method gives the same parameters."""
    from jawport.porting.conversion import (
        read_whole_conversion,
        recorded_porting_lengths,
        recorded_porting_method,
        recorded_whole_port,
        whole_ported_model,
    )
    from jawport.porting.methods.catalogue import port
    from jawport.porting.methods.peck_law import MAX_CONTRACTION_VELOCITY

    folder = whole_peck_law_osim.parent
    conversion, model_folder = read_whole_conversion(folder)
    assert recorded_porting_method(folder) == "peck-law"
    recorded = recorded_whole_port(folder)
    again, _ = whole_ported_model(conversion.model, model_folder, recorded_porting_lengths(folder), "peck-law")
    assert [m.millard for m in recorded.muscles] == [m.millard for m in again.muscles]
    jaw_only = port(read_artisynth_model(model_folder, artisynth="jawmodel"), "peck-law")
    jaw_names = {m.name for m in jaw_only.muscles}
    assert len(jaw_names) == 24 and len(recorded.muscles) == 40
    for item in recorded.muscles:
        if item.name in jaw_names:
            assert item.millard == jaw_only.muscle(item.name).millard
        assert (item.millard.pennation_deg, item.millard.max_contraction_velocity) == (0.0, MAX_CONTRACTION_VELOCITY)


@pytest.mark.slow
def test_the_whole_model_ported_by_peck_law_on_the_chewing_recordings(whole, whole_peck_law_osim, leftchew_runs,
                                                                       recorded):
    """Shortfall (goal 0.5 mm from the replica, 1.0 mm from the recording): with Peck's law carried
    whole the OpenSim port follows the replica at 3.44 mm incisor RMSE on leftchew (the thesis workflow's
    5.72 mm), 3.24 mm of it sideways, where the two-DOF TMJ cannot go (vertically 1.01 mm, the thesis
    workflow's 4.48 mm: it opens 27.9 mm, the replica 26.0, the thesis workflow 18.1), and at 0.48 mm on
    hingeopenchew (2.49 mm); the hyoid at 1.63 and 0.64 mm (2.71, 1.87 mm). From the recording it is as
    far as the replica is, or farther (4.41 and 1.54 mm). The DART port follows OpenSim within 0.05 mm."""
    from jawport import load_dart_model
    from jawport.validation.chewing_recordings import dart_chewing, opensim_chewing

    replicas = {"leftchew": leftchew_runs["sources"].run,
                "hingeopenchew": chewing_comparison(whole, "hingeopenchew").run}
    expected = {"leftchew": {"lowerincisor vs replica": 3.441, "lowerincisor vs recording": 4.412,
                             "hyoidRef vs replica": 1.625, "hyoidRef vs recording": 1.956},
                "hingeopenchew": {"lowerincisor vs replica": 0.482, "lowerincisor vs recording": 1.542,
                                  "hyoidRef vs replica": 0.637, "hyoidRef vs recording": 1.330}}
    port = load_dart_model(whole_peck_law_osim.parent)
    for name, figures in expected.items():
        run = opensim_chewing(whole_peck_law_osim, whole, name, 1.0)
        found = _port_figures(run, {"replica": replicas[name]}, recorded[name])
        print(f"peck-law whole model, {name}: " + ", ".join(f"{k} {v:.3f} mm" for k, v in found.items()))
        assert found == pytest.approx(figures, abs=0.02)
        dart = _port_figures(dart_chewing(port, whole, name, 1.0), {"opensim": run}, recorded[name])
        assert dart["lowerincisor vs opensim"] < 0.05 and dart["hyoidRef vs opensim"] < 0.02


@pytest.mark.slow
def test_the_command_line_drives_the_whole_replica_as_the_chewing_validation_does(tmp_path, capsys):
    """artisynth-probe --art leftchew.art --interpolation pre2014 --exchange-sides --rest closers=0.001, then
    simulate --engine replica --controls on a jawlarynxdemo conversion and compare: the first 0.3 s at
    3.287 mm incisor RMSE, the validation's 3.289 mm, and 0.790 mm hyoid against its 0.799 mm (it samples
    its replica at 0.1 ms, compare the run's 1 ms samples); without --exchange-sides and --rest, 4.65 mm."""
    import json

    from jawport.cli import main

    art = chewing_folder("leftchew") / CHEWING_ART["leftchew"]
    conversion, controls, run = tmp_path / "whole", tmp_path / "leftchew.sto", tmp_path / "run"
    assert main(["convert", "--artisynth", "jawlarynxdemo", "-o", str(conversion)]) == 0
    assert main(["artisynth-probe", "--art", str(art), "-o", str(controls), "--interpolation", "pre2014",
                 "--exchange-sides", "--rest", "closers=0.001", "--model", str(conversion)]) == 0
    assert main(["simulate", str(conversion), "--engine", "replica", "--controls", str(controls), "--duration", "0.3",
                 "--report-step", "0.001", "-o", str(run)]) == 0
    assert main(["compare", str(run), str(chewing_folder("leftchew")), "--json", str(tmp_path / "compare.json")]) == 0
    markers = json.loads((tmp_path / "compare.json").read_text(encoding="utf-8"))["markers"]
    validation = chewing_comparison(read_artisynth_model(hannam2008_folder(), artisynth="jawlarynxdemo"), "leftchew",
                                    0.3).points
    assert markers["lowerincisor"]["rmse_mm"] == pytest.approx(3.287, abs=0.002)
    assert markers["lowerincisor"]["rmse_mm"] == pytest.approx(validation["lowerincisor"].rmse_mm, abs=0.005)
    assert (markers["hyoidRef"]["rmse_mm"], validation["hyoidRef"].rmse_mm) == pytest.approx((0.790, 0.799), abs=0.002)
