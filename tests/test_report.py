"""The validation report: every section present or named missing, its figures the capabilities' own.

One quick report (``jawport report --quick``: the same code, shorter simulations) is built per
module; its ``report.json`` is compared with what the capability functions return when the
test calls them itself, and its ``index.html`` is loaded from disk in headless Chromium.
"""

from __future__ import annotations

import io
import itertools
import json
import os
import re
import shutil
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from jawport.cli import main
from jawport.models.shipped import hannam2008_folder
from jawport.report.builder import section_names
from jawport.report.context import ReportSettings

QUICK = ReportSettings.quick()
# How far two OpenSim runs of one model may be apart: IntegrationPace splits a run into integrate calls by
# wall time, which moves it by under 1e-9 m (tests/test_opensim_port.py); 2.8e-8 mm seen on a loaded machine.
PACE_BOUND_MM = 1e-6
ARTIFACTS = Path(os.environ.get("JAWPORT_TEST_ARTIFACTS", Path(__file__).resolve().parents[1] / "out" / "test-report"))


def _run_report(tmp: Path, *arguments: str) -> tuple[int, dict, Path]:
    out = tmp / "report"
    code = main(["report", "--quick", "--no-progress", "-o", str(out), *arguments])
    document = json.loads((out / "report.json").read_text()) if (out / "report.json").exists() else {}
    return code, document, out


@pytest.fixture(scope="module")
def built(converted_folder):
    """The quick report beside a conversion, as ``make run`` makes it: it uses the converted models."""
    # a folder of its own: pytest's shared temporary root is pruned by concurrent pytest runs
    with tempfile.TemporaryDirectory(prefix="jawport-test-report.") as folder:
        converted = Path(folder) / "out"
        shutil.copytree(converted_folder, converted)
        code, document, out = _run_report(Path(folder), "--converted", str(converted))
        assert code == 0
        yield document, out


@pytest.fixture(scope="module")
def sections(built):
    return built[0]["sections"]


@pytest.fixture(scope="module")
def ported(thesis_port):
    return thesis_port


def _present(sections, *path):
    """The figures at ``path``, or a skip that names why the report says they are missing."""
    value = sections
    for key in path:
        if isinstance(value, dict) and "missing" in value:
            break
        value = value[key]
    if isinstance(value, dict) and "missing" in value:
        pytest.skip(f"{'.'.join(path)} missing: {value['missing']}")
    return value


def _missing_reasons(value, where=""):
    if isinstance(value, dict):
        if "missing" in value:
            yield where, value["missing"]
            return
        for key, item in value.items():
            yield from _missing_reasons(item, f"{where}.{key}")
    elif isinstance(value, list):
        for k, item in enumerate(value):
            yield from _missing_reasons(item, f"{where}[{k}]")


# ---------------------------------------------------------------- the document


def test_report_json_holds_every_section_or_a_missing_reason(built):
    document, out = built
    assert (out / "index.html").is_file()
    assert tuple(document["sections"]) == section_names()
    for name, data in document["sections"].items():
        assert isinstance(data, dict) and data, name
    for where, reason in _missing_reasons(document["sections"]):
        assert isinstance(reason, str) and reason.strip(), where
    listed = {(m["where"], m["reason"]) for m in document["missing"]}
    assert listed == {(w.lstrip("."), r) for w, r in _missing_reasons(document["sections"])}


def test_missing_reasons_are_one_line_each_and_never_a_traceback(built):
    for entry in built[0]["missing"]:
        assert "\n" not in entry["reason"] and "Traceback" not in entry["reason"], entry


# ---------------------------------------------------------------- summary


def test_summary_matches_the_model_and_the_installed_tools(sections, model):
    summary = _present(sections, "summary")
    assert summary["muscle_count"] == len(model.muscles) == 24
    assert summary["muscles"] == [m.name for m in model.muscles]
    assert [b["name"] for b in summary["bodies"]] == [b.name for b in model.bodies]
    assert sorted(f["sha256"] for f in summary["input_files"]) == sorted(s.sha256 for s in model.sources)
    for tool in ("jawport", "opensim", "dartpy", "numpy", "fmpy", "cvxpy"):
        assert summary["tool_versions"][tool] == metadata.version(tool)


def test_summary_manifest_is_the_conversions(sections, built):
    manifest = _present(sections, "summary", "manifest")
    converted = Path(built[0]["converted_dir"])
    assert manifest["source"] == str(converted / "manifest.json")
    assert manifest["content"] == json.loads((converted / "manifest.json").read_text())


def test_without_a_conversion_the_summary_manifest_is_the_one_convert_writes(ported, tmp_path):
    from jawport.porting.conversion import MANIFEST, convert

    code, document, _ = _run_report(tmp_path, "--only", "summary")
    assert code == 0
    manifest = document["sections"]["summary"]["manifest"]
    convert(ported, hannam2008_folder(), tmp_path / "converted")
    expected = json.loads((tmp_path / "converted" / MANIFEST).read_text())
    assert manifest["source"] == "computed"
    assert manifest["content"]["approximations"] == expected["approximations"]
    assert manifest["content"]["inputs"] == expected["inputs"]
    assert manifest["content"]["passive_opening_lengths_mm"] == expected["passive_opening_lengths_mm"]


# ---------------------------------------------------------------- Appendix A


def test_appendix_a_rows_are_the_muscle_table_rows(sections, ported):
    from jawport.porting.formats.muscle_table import muscle_property_rows, read_thesis_appendix_a

    appendix = read_thesis_appendix_a()
    rows = _present(sections, "appendix_a")["muscles"]
    expected = muscle_property_rows(ported, appendix)
    assert [r["muscle"] for r in rows] == [r["muscle"] for r in expected]
    for row, table_row in zip(rows, expected):
        for column in ("rest_length_mm", "tendon_slack_length_mm", "passive_opening_length_mm",
                       "optimal_fiber_length_mm"):
            assert row[column] == float(table_row[column]), (row["muscle"], column)
        thesis = appendix[ported.muscle(row["muscle"]).muscle.abbrev]
        assert row["thesis_optimal_fiber_length_mm"] == thesis.opensim_ofl_mm
        assert row["ofl_difference_percent"] == float(table_row["ofl_difference_percent"])
        # Appendix A's ArtiSynth column and tendon slack, as the spine's tests assert
        assert row["rest_length_mm"] == pytest.approx(thesis.artisynth_ofl_mm, abs=1e-3)
        assert row["tendon_slack_length_mm"] == pytest.approx(thesis.tendon_slack_mm, abs=1e-3)


def test_appendix_a_fit_column_is_the_fitted_muscle(sections, model):
    from jawport.porting.methods.fit import fit_muscle, muscle_lengths_mm

    rows = _present(sections, "appendix_a")["muscles"]
    if rows[0]["fit_optimal_fiber_length_mm"] is None:
        pytest.skip(f"fit missing: {sections['appendix_a']['fit_method']}")
    muscle = model.muscle("lat")
    fitted = fit_muscle(muscle, muscle_lengths_mm(model)[muscle.name])
    row = next(r for r in rows if r["muscle"] == "lat")
    assert row["fit_optimal_fiber_length_mm"] == pytest.approx(fitted.optimal_fiber_length_mm, rel=1e-5)


# ---------------------------------------------------------------- geometry


def test_neutral_lengths_and_moment_arms_are_muscle_geometry_s(sections, model):
    from jawport.muscles.geometry import moment_arm, muscle_length_mm
    from jawport.porting.ported.tmj import two_dof_tmj_of

    geometry = _present(sections, "muscle_geometry")
    openings = geometry["opening_rad"]
    assert len(openings) == QUICK.opening_samples
    tmj = two_dof_tmj_of(model)
    for name in ("lat", "rgh", "lip"):
        muscle = model.muscle(name)
        for k in (0, len(openings) // 2, len(openings) - 1):
            assert geometry["neutral"][name]["length_mm"][k] == muscle_length_mm(model, tmj, muscle, openings[k], 0.0)
            assert geometry["neutral"][name]["moment_arm_mm"][k] == pytest.approx(
                moment_arm(model, tmj, muscle, "tmj_opening", openings[k], 0.0), abs=1e-12)


@pytest.mark.parametrize("engine", ["opensim", "dart"])
def test_engine_differences_are_those_of_the_reported_curves(sections, model, engine):
    curves = _present(sections, "muscle_geometry", "engines", engine)
    differences = sections["muscle_geometry"]["differences_vs_neutral"][engine]
    neutral = sections["muscle_geometry"]["neutral"]
    for muscle in model.muscles:
        for quantity in ("length_mm", "moment_arm_mm"):
            delta = np.array(curves[muscle.name][quantity]) - np.array(neutral[muscle.name][quantity])
            assert differences[muscle.name][f"{quantity}_rms_diff"] == pytest.approx(
                float(np.sqrt(np.mean(delta**2))), rel=1e-9, abs=1e-15)
            assert differences[muscle.name][f"{quantity}_max_abs_diff"] == pytest.approx(
                float(np.max(np.abs(delta))), rel=1e-9, abs=1e-15)


def test_opensim_curves_are_what_opensim_computes_on_the_written_model(sections, ported, tmp_path):
    import opensim

    from jawport.porting.formats.opensim import write_opensim_model

    curves = _present(sections, "muscle_geometry", "engines", "opensim")
    openings = sections["muscle_geometry"]["opening_rad"]
    osim = opensim.Model(str(write_opensim_model(ported, tmp_path).osim))
    state = osim.initSystem()
    opening = osim.getCoordinateSet().get("tmj_opening")
    for k in (0, len(openings) - 1):
        opening.setValue(state, openings[k], True)
        osim.realizePosition(state)
        for name in ("lat", "rdm", "lgh"):
            muscle = osim.getMuscles().get(name)
            assert curves[name]["length_mm"][k] == pytest.approx(1e3 * muscle.getLength(state), abs=1e-9)
            assert curves[name]["moment_arm_mm"][k] == pytest.approx(
                1e3 * muscle.computeMomentArm(state, opening), abs=1e-9)


# ---------------------------------------------------------------- force-length


def test_force_length_errors_are_fit_report_s(sections, model, ported):
    from jawport.porting.methods.fit import force_length_error, muscle_lengths_mm

    figures = _present(sections, "force_length")["muscles"]
    lengths = muscle_lengths_mm(model)
    for name in ("lat", "rsp", "lgh"):
        muscle = model.muscle(name)
        expected = force_length_error(muscle, ported.muscle(name).millard, lengths[name])
        reported = figures[name]["error"]["thesis_workflow"]
        assert reported["rms_fraction"] == pytest.approx(expected.rms_fraction, rel=1e-12)
        assert reported["passive_rms_n"] == pytest.approx(expected.passive_rms_n, rel=1e-12)
        assert figures[name]["length_range_mm"] == pytest.approx([lengths[name].min(), lengths[name].max()])
        assert len(figures[name]["curves"]["peck_active_n"]) == QUICK.force_length_samples


# ---------------------------------------------------------------- forward simulations


def _final_gape(run: dict) -> float:
    return -run["incisor_mm"][-1][1]


def test_opensim_and_fmu_runs_are_the_capabilities_own(sections, built):
    from jawport.models.excitations import THESIS_OPENERS
    from jawport.porting.engines.opensim import simulate_constant_excitations

    forward = _present(sections, "forward")
    opensim_run = _present(sections, "forward", "maximal_opening", "runs", "opensim_port")
    excitations = dict.fromkeys(THESIS_OPENERS, 1.0)
    assert forward["maximal_opening"]["excitations"] == excitations
    assert opensim_run["final_gape_mm"] == pytest.approx(_final_gape(opensim_run))
    model_path = Path(opensim_run["source"])
    if model_path.is_file():  # written into the report's temporary folder, gone after the run
        run = simulate_constant_excitations(model_path, excitations, QUICK.maximal_duration_s)
        assert opensim_run["final_gape_mm"] == pytest.approx(-1e3 * run.marker_displacement_m("lowerincisor")[-1, 1])


def test_fit_port_runs_are_the_fitted_models_own(sections, model, fit_port, tmp_path):
    from jawport.models import frames
    from jawport.porting.engines.opensim import simulate_constant_excitations
    from jawport.porting.engines.replica import simulate
    from jawport.porting.formats.opensim import write_opensim_model

    forward = _present(sections, "forward", "passive_opening")
    reported = _present(forward, "runs", "opensim_fit_port")
    osim = write_opensim_model(fit_port, tmp_path).osim
    run = simulate_constant_excitations(osim, {}, QUICK.passive_duration_s, report_step_s=QUICK.report_step_s)
    np.testing.assert_allclose(reported["incisor_mm"], 1e3 * run.marker_displacement_m("lowerincisor"),
                               atol=PACE_BOUND_MM)
    replica = simulate(model, {}, QUICK.passive_duration_s).trajectories_mm["lowerincisor"]
    replica_mm = frames.vector_to_si(replica - replica[0])
    times = np.asarray(forward["runs"]["dart_replica"]["times_s"])
    port_mm = np.column_stack([np.interp(times, reported["times_s"], np.asarray(reported["incisor_mm"])[:, k])
                               for k in range(3)])
    expected = float(np.sqrt(np.mean(np.sum((port_mm - replica_mm) ** 2, axis=1))))
    versus = forward["versus_dart_replica"]["opensim_fit_port"]["incisor_rmse_mm"]
    assert versus == pytest.approx(expected, rel=1e-6)
    assert versus < forward["versus_dart_replica"]["opensim_port"]["incisor_rmse_mm"]
    lateral = sections["forward"]["lateral_excursion"]["runs"]
    assert lateral["opensim_fit_port"]["missing"].startswith("not run")
    # the saloon-door FMU beside the saloon-door DART port it is built from
    assert lateral["fmu"]["final_lateral_mm"] == pytest.approx(lateral["dart_port"]["final_lateral_mm"], abs=0.2)
    assert lateral["fmu"]["final_lateral_mm"] >= 5.0


def test_port_comparison_is_compare_opensim_and_dart_s(sections, ported, tmp_path):
    from jawport.porting.engines.dart_port import DartPort
    from jawport.porting.formats.opensim import write_opensim_model
    from jawport.validation.engines import compare_opensim_and_dart

    scenario = _present(sections, "forward", "passive_opening")
    reported = scenario["opensim_port_vs_dart_port"]
    opensim_mm, dart_mm = (np.asarray(scenario["runs"][name]["incisor_mm"]) for name in ("opensim_port", "dart_port"))
    from_the_reported_paths = float(np.sqrt(np.mean(np.sum((opensim_mm - dart_mm) ** 2, axis=1))))
    assert reported["incisor_rmse_mm"] == pytest.approx(from_the_reported_paths, rel=1e-9)
    osim = write_opensim_model(ported, tmp_path).osim
    expected = compare_opensim_and_dart(osim, DartPort.from_ported(ported), {}, QUICK.passive_duration_s, "passive")
    # a second run of the same ports: OpenSim's run is split into integrate calls by wall time, so the two
    # agree to PACE_BOUND_MM (CI measured 2.2e-9 mm, and 2.5e-8 mm on the final gape difference with the
    # machine loaded by a second test run)
    assert reported["incisor_rmse_mm"] == pytest.approx(expected.incisor_rmse_mm, abs=PACE_BOUND_MM)
    assert reported["final_gape_difference_mm"] == pytest.approx(expected.final_gape_difference_mm,
                                                                 abs=PACE_BOUND_MM)


def test_replica_run_is_dart_replica_simulate(sections, model):
    from jawport.models import frames
    from jawport.porting.engines.replica import simulate

    run = _present(sections, "forward", "passive_opening", "runs", "dart_replica")
    result = simulate(model, {}, QUICK.passive_duration_s)
    expected = frames.vector_to_si(result.trajectories_mm["lowerincisor"][-1]
                                   - result.trajectories_mm["lowerincisor"][0])
    np.testing.assert_allclose(run["incisor_mm"][-1], expected, atol=1e-9)
    assert run["final_gape_mm"] == pytest.approx(result.gape_mm()[-1], abs=1e-9)


def test_artisynth_recording_figures_are_the_validation_s(sections, model):
    from jawport.validation.artisynth_recordings import (
        compare_tracks,
        recording_track,
        replica_track,
        stiffness_recording,
    )

    data = _present(sections, "artisynth_recordings")
    recording = stiffness_recording()
    track = replica_track(model.configured("jawdemo"), recording, "artisynth", QUICK.recording_duration_s)
    expected = compare_tracks(track, recording_track(recording, QUICK.recording_duration_s))
    entry = data["tracks"]["replica_jawdemo_artisynth"]
    assert entry["rmse_vs_recording_mm"] == pytest.approx(expected.rmse_mm, abs=1e-12)
    assert data["duration_s"] == QUICK.recording_duration_s and data["marker"] == "lowerincisor"
    # the jawdemo thesis-workflow ports beside the fit ports of tests/test_artisynth_recordings.py
    for engine in ("opensim", "dart"):
        thesis = data["tracks"][f"{engine}_jawdemo_passive-opening"]
        assert thesis["rmse_vs_converged_replica_mm"] == pytest.approx(5.03, abs=0.2)
        assert thesis["rmse_vs_recording_mm"] == pytest.approx(4.92, abs=0.2)
    # the FMU of each configuration's port follows its DART port on the recording
    for configuration in ("jawdemo", "jawmodel"):
        tracks = {e: data["tracks"][f"{e}_{configuration}_passive-opening"] for e in ("dart", "fmu")}
        apart = np.linalg.norm(np.subtract(tracks["fmu"]["displacement_mm"], tracks["dart"]["displacement_mm"]), axis=1)
        assert apart.max() < 0.2 and tracks["fmu"]["label"] == f"FMU (passive-opening), {configuration}"


def test_thesis_gapes_stand_beside_the_runs(sections):
    from jawport.validation.engines import THESIS_MAXIMAL_GAPE_MM

    forward = _present(sections, "forward")
    assert forward["passive_opening"]["thesis_gape_mm"] == {"thesis OpenSim port": 11.3}
    assert forward["maximal_opening"]["thesis_gape_mm"] == dict(THESIS_MAXIMAL_GAPE_MM)
    assert dict(THESIS_MAXIMAL_GAPE_MM) == {"thesis OpenSim port": 44.6, "ArtiSynth": 38.0, "literature": 50.0}


def test_passive_rest_is_passive_opening_s(sections, model):
    from jawport.porting.methods.passive_opening import passive_opening

    rest = _present(sections, "forward", "passive_opening_at_rest")
    opening = passive_opening(model)
    assert rest["dart_replica"]["gape_mm"] == opening.gape_mm
    assert rest["dart_replica"]["rest_time_s"] == opening.rest_time_s


def test_appendix_a_pose_is_pose_matching_lengths_s(sections, model):
    from jawport.porting.formats.muscle_table import appendix_a_passive_lengths_mm
    from jawport.porting.methods.passive_opening import pose_matching_lengths

    implied = _present(sections, "forward", "passive_opening_at_rest", "appendix_a_pose")
    assert implied["gape_mm"] == pose_matching_lengths(model, appendix_a_passive_lengths_mm()).gape_mm
    assert 0.0 <= implied["worst_length_mismatch_percent"] < 1.5


def test_passive_stiffness_rmse_is_the_rms_distance_of_the_reported_paths(sections):
    stiffness = _present(sections, "passive_stiffness")
    replica = np.array(stiffness["replica_incisor_mm"])
    for key in ("fit", "thesis_workflow"):
        distance = np.linalg.norm(np.array(stiffness[key]["incisor_mm"]) - replica, axis=1)
        assert stiffness[key]["rmse_3d_mm"] == pytest.approx(float(np.sqrt(np.mean(distance**2))), rel=1e-9)
    assert (len(stiffness["times_s"]) == replica.shape[0]
            and stiffness["times_s"][-1] == pytest.approx(QUICK.stiffness_duration_s))


# ---------------------------------------------------------------- inverse and timings


def test_toy_figures_are_run_inverse_s(sections):
    from jawport.inverse.controller import run_inverse
    from jawport.inverse.studies.toy import toy_scenario

    toy = _present(sections, "inverse", "toy")
    result = run_inverse(toy_scenario(step_s=QUICK.inverse_step_s))
    assert toy["muscle3_activation_final"] == pytest.approx(float(result.activation("muscle3")[-1]), rel=1e-6)
    assert toy["muscle6_activation_final"] == pytest.approx(float(result.activation("muscle6")[-1]), rel=1e-6)
    assert toy["reaction_force_final_n"] == pytest.approx(float(result.force("plane")[-1]), rel=1e-6)
    assert toy["thesis"]["muscle3_activation"] == 0.96 and toy["thesis"]["muscle6_activation"] == 0.781


def test_bruxism_and_lateral_pterygoid_figures_are_run_inverse_s(sections, model):
    from jawport.inverse.controller import run_inverse
    from jawport.inverse.studies.bruxism import BITE_NAME, bruxism_scenario
    from jawport.inverse.studies.lateral_pterygoid import lateral_pterygoid_scenario

    lateral = _present(sections, "inverse", "lateral_pterygoid", "cases", "l2_0.1")
    result = run_inverse(lateral_pterygoid_scenario(model, l2=0.1, step_s=QUICK.inverse_step_s))
    for name in result.muscle_names:
        assert lateral["peak_activation"][name] == pytest.approx(float(result.activation(name).max()),
                                                                 rel=1e-6, abs=1e-9)
    molar = _present(sections, "inverse", "bruxism", "bruxism-molar-out")
    result = run_inverse(bruxism_scenario(model, "bruxism-molar-out", step_s=QUICK.inverse_step_s, l2=0.01))
    assert molar["bite_force_n"]["last"] == pytest.approx(float(result.force(BITE_NAME)[-1]), rel=1e-6)


def test_fmu_run_is_what_fmpy_gives_for_the_built_fmu(sections, ported, tmp_path):
    import fmpy

    from jawport.fmu.build import build_fmu
    from jawport.models.excitations import THESIS_OPENERS

    run = _present(sections, "forward", "maximal_opening", "runs", "fmu")
    fmu = build_fmu(ported, tmp_path / "jaw.fmu").path
    excitations = dict.fromkeys(THESIS_OPENERS, 1.0)
    result = fmpy.simulate_fmu(str(fmu), stop_time=QUICK.maximal_duration_s, step_size=QUICK.report_step_s,
                               output_interval=QUICK.report_step_s, start_values=excitations,
                               output=["lowerincisor_y"])
    assert run["final_gape_mm"] == pytest.approx(1e3 * (result["lowerincisor_y"][0] - result["lowerincisor_y"][-1]),
                                                 abs=1e-9)


def test_timings_are_measured_and_their_ratios_consistent(sections):
    forward = _present(sections, "timings", "forward")
    runs = forward["runs"]
    for name, ratio in forward["wall_time_ratios"].items():
        slower, faster = name.split("_over_")
        assert ratio == pytest.approx(runs[slower]["wall_s"] / runs[faster]["wall_s"])
    for run in runs.values():
        if "missing" not in run:
            assert run["wall_s"] > 0
            assert run["real_time_factor"] == pytest.approx(forward["simulated_s"] / run["wall_s"])


# ---------------------------------------------------------------- the page in a browser


@pytest.fixture(scope="module")
def rendered(built):
    from jawport.report.browser import find_chromium, render_page

    try:
        find_chromium()
    except Exception as error:  # noqa: BLE001
        if os.environ.get("CI"):
            raise  # .ci/run installs Chromium: its absence there is a failure, not a skip
        pytest.skip(str(error))
    return render_page(built[1] / "index.html")


def test_page_shows_the_appendix_a_table(rendered, sections):
    tables = {t["id"]: t["rows"] for t in rendered.tables}
    if "missing" in sections["appendix_a"]:
        assert "appendix_a" in rendered.text and sections["appendix_a"]["missing"] in rendered.text
        return
    assert tables["appendix-a"] == 24
    assert "Appendix A" in rendered.text


def test_page_renders_every_plot(rendered, built):
    document, out = built
    expected = [plot["id"] for plots in document["plots"].values() for plot in plots]
    assert expected, "the report has no plot"
    images = {image["id"]: image for image in rendered.images}
    assert sorted(images) == sorted(expected)
    for plot_id in expected:
        image = images[plot_id]
        assert image["complete"] and image["width"] > 100 and image["height"] > 100, plot_id
        assert image["distinct_colours"] > 2, plot_id


def test_page_screenshot_is_saved_and_not_blank(rendered):
    from PIL import Image

    path = ARTIFACTS / "screenshot.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(rendered.screenshot_png)
    with Image.open(io.BytesIO(rendered.screenshot_png)) as image:
        low, high = image.convert("L").getextrema()
        assert image.width >= 1000 and image.height >= 1000
    assert high - low > 100
    print(f"screenshot: {path}")


def test_page_names_what_is_missing(rendered, built):
    for entry in built[0]["missing"]:
        assert entry["reason"] in rendered.text


NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w.])")
HASH = re.compile(r"^[0-9a-f]{64}$")


def significant_digits(number: str) -> int:
    """Significant digits of a decimal numeral as written (``0.001234`` has 4, ``1200`` has 2)."""
    mantissa = re.split(r"[eE]", number.lstrip("-"))[0]
    digits = mantissa.replace(".", "").lstrip("0")
    return len(digits if "." in mantissa else digits.rstrip("0"))


def test_page_cells_show_no_minus_zero_and_at_most_four_significant_digits(rendered):
    cells = [cell for cell in rendered.cells if not HASH.match(cell["text"].strip())]
    assert len(cells) > 100
    for cell in cells:
        for number in NUMBER.findall(cell["text"]):
            assert float(number) != 0 or not number.startswith("-"), (cell, number)
            assert significant_digits(number) <= 4, (cell, number)


def test_page_opens_with_the_goals_and_says_it_is_quick(rendered, built):
    document = built[0]
    assert document["mode"]["kind"] == "quick"
    assert "(quick)" in rendered.title and "Quick report (jawport report --quick)" in rendered.text
    assert rendered.tables[0]["id"] == "validation-goals"
    assert rendered.tables[0]["rows"] == len(document["goals"]) >= 12
    assert rendered.text.index("Summary:") < rendered.text.index("Contents") < rendered.text.index("Not computed")
    for goal in document["goals"]:
        assert goal["met"] in (True, False, None) and goal["figure"]


def test_every_section_says_in_one_sentence_what_it_shows(rendered, built):
    sections = {s["id"]: s["what"] for s in rendered.sections}
    for name in built[0]["sections"]:
        sentence = sections[f"section-{name}"]
        assert sentence.endswith(".") and not re.search(r"\.\s+[A-Z]", sentence) and len(sentence) > 30, \
            (name, sentence)


def test_glossary_explains_the_labels_and_the_muscle_abbreviations(rendered, built):
    glossary = built[0]["glossary"]
    for label in ("dart_replica", "opensim_port", "opensim_fit_port", "dart_port", "fmu", "thesis workflow"):
        assert label in glossary["labels"] and glossary["labels"][label] in rendered.text
    assert glossary["muscles"]["at"] == "Anterior Temporal" and len(glossary["muscles"]) == 12
    tables = {t["id"]: t["rows"] for t in rendered.tables}
    assert tables["glossary-muscles"] == 12 + len(glossary["compartments"])


def test_page_and_report_json_name_no_temporary_folder(rendered, built):
    document, out = built
    text = (out / "report.json").read_text() + rendered.text
    assert "jawport-report." not in text and "(the report's temporary folder)" not in rendered.text


# ---------------------------------------------------------------- inverse dynamics on OpenSim models


def test_opensim_inverse_section_figures_are_the_capabilities_figures(sections):
    data = sections["opensim_inverse"]
    assert not list(_missing_reasons(data))  # OpenSim, cvxpy and DART are test dependencies: nothing may be missing
    force = data["handle"]["handle-force-target"]["limits"]
    assert force["force_at_10n"] == pytest.approx(10.0, rel=0.02) and force["hand_error_at_10n_mm"] < 1.0
    assert data["handle"]["handle-external-force"]["limits"]["hand_over_10mm_at_n"] == pytest.approx(101.0, abs=2.0)
    assert data["handle"]["static_strength"]["force_n"] == pytest.approx(95.31, abs=0.05)
    assert data["static_optimization"]["frames_over_0_01"] == 0
    assert all(v["rms_deg"] < 1.0 for v in data["tracking"]["qp"].values())
    assert data["tracking"]["window_s"][1] == pytest.approx(QUICK.cmc_end_s, abs=1e-5)
    assert data["artisynth_inverse"]["qp_error_rms_mm"] < data["artisynth_inverse"]["artisynth_error_rms_mm"]


def test_opensim_inverse_section_shows_its_tables_and_pictures(built):
    document = built[0]
    assert {"opensim-inverse-handle", "opensim-inverse-so", "opensim-inverse-tracking",
            "opensim-inverse-artisynth"} <= set(document["tables"]["opensim_inverse"])
    assert [p["id"] for p in document["plots"]["opensim_inverse"]] == [
        "plot-opensim-inverse-poses", "plot-opensim-inverse-handle", "plot-opensim-inverse-so",
        "plot-opensim-inverse-tracking", "plot-opensim-inverse-artisynth"]


# ---------------------------------------------------------------- broken inputs


def test_report_from_a_broken_partial_output_folder_names_what_is_missing(tmp_path, capsys):
    converted = tmp_path / "out"
    converted.mkdir()
    (converted / "manifest.json").write_text("{ not json")
    (converted / "hannam2008.osim").write_text("<OpenSimDocument><broken")
    code, document, out = _run_report(tmp_path, "--converted", str(converted), "--only", "summary,muscle_geometry")
    captured = capsys.readouterr()
    assert code == 0 and "Traceback" not in captured.err
    assert captured.out.splitlines()[0].startswith(f"{out / 'index.html'}: ")
    summary = document["sections"]["summary"]
    assert "manifest.json is not readable JSON" in summary["manifest"]["missing"]
    assert "hannam2008.fmu not found" in summary["conversion_outputs"]["hannam2008.fmu"]["missing"]
    assert summary["conversion_outputs"]["hannam2008.osim"] == "present"
    # without a readable manifest the folder is no conversion: the report makes its own models
    assert "missing" not in document["sections"]["muscle_geometry"]["engines"]["opensim"]
    wheres = {m["where"] for m in document["missing"]}
    assert {"summary.manifest", "summary.conversion_outputs.hannam2008.fmu"} <= wheres
    html = (out / "index.html").read_text()
    assert "manifest.json is not readable JSON" in html


def test_report_beside_a_conversion_reads_its_manifest(converted_folder, tmp_path, capsys):
    shutil.copytree(converted_folder, tmp_path / "out")
    code = main(["report", "--quick", "--no-progress", "--only", "summary", "-o", str(tmp_path / "out" / "report")])
    assert code == 0
    document = json.loads((tmp_path / "out" / "report" / "report.json").read_text())
    summary = document["sections"]["summary"]
    written = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert summary["manifest"] == {"source": str(tmp_path / "out" / "manifest.json"), "content": written}
    assert summary["conversion_outputs"]["hannam2008.osim"] == "present"
    assert "hannam2008.fmu not found" in summary["conversion_outputs"]["hannam2008.fmu"]["missing"]
    assert capsys.readouterr().out.startswith(f"{tmp_path / 'out' / 'report' / 'index.html'}: ")


def test_report_of_a_missing_model_folder_is_one_line_and_exit_2(tmp_path, capsys):
    code = main(["report", str(tmp_path / "nowhere"), "-o", str(tmp_path / "report")])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.err.strip().count("\n") == 0 and "nowhere" in captured.err
    assert not (tmp_path / "report").exists()


def test_progress_is_a_bar_on_a_terminal_and_lines_otherwise():
    from jawport.report.progress import Progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    plain, terminal = io.StringIO(), Terminal()
    for stream in (plain, terminal):
        progress = Progress(2, stream)
        progress.start("first")
        progress.start("second")
        progress.done()
    assert plain.getvalue().splitlines()[:2] == ["[1/2] first", "[2/2] second"]
    assert "\r[" in terminal.getvalue() and "#" * 28 in terminal.getvalue()


def test_results_table_script_rewrites_only_between_the_markers(built, tmp_path):
    import subprocess
    import sys

    readme = tmp_path / "README.md"
    readme.write_text("# jawport\n\nbefore\n<!-- results:start -->\nold table\n<!-- results:end -->\nafter\n")
    script = Path(__file__).resolve().parents[1] / "scripts" / "results_table.py"
    subprocess.run([sys.executable, str(script), str(built[1] / "report.json"), "--readme", str(readme)], check=True)
    text = readme.read_text()
    assert text.startswith("# jawport\n\nbefore\n<!-- results:start -->\n")
    assert text.endswith("<!-- results:end -->\nafter\n")
    assert "old table" not in text and "| " in text
    assert re.search(r"ArtiSynth's stepping\) incisor RMSE \| 0\.0[4-7]\d mm \| <= 0\.5 mm", text)
    assert re.search(r"handle \(Arm26\): force target at 10 N / hand off its goal \| 10\.000 N", text)
    assert re.search(r"QP vs OpenSim SO, largest activation difference \(121 frames\) \| 0\.004\d", text)
    again = readme.read_text()
    subprocess.run([sys.executable, str(script), str(built[1] / "report.json"), "--readme", str(readme)], check=True)
    assert readme.read_text() == again
    broken = tmp_path / "NO_MARKERS.md"
    broken.write_text("# nothing\n")
    result = subprocess.run([sys.executable, str(script), str(built[1] / "report.json"), "--readme", str(broken)],
                            capture_output=True, text=True)
    assert result.returncode == 2 and "results:start" in result.stderr and "Traceback" not in result.stderr
    assert broken.read_text() == "# nothing\n"


def test_readme_figures_script_draws_the_reports_headline_figures(built, tmp_path):
    import subprocess
    import sys

    script = Path(__file__).resolve().parents[1] / "scripts" / "readme_figures.py"
    done = subprocess.run([sys.executable, str(script), str(built[1] / "report.json"), "-o", str(tmp_path)],
                          capture_output=True, text=True, check=True)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["plot-artisynth-recording.png", "plot-forward-maximal-opening.png",
                     "plot-model-cycle-leftchew.gif", "plot-model-leftchew.png", "plot-opensim-inverse-artisynth.png",
                     "plot-opensim-inverse-so.png"], done.stdout
    assert all((tmp_path / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names if n.endswith(".png"))
    assert (tmp_path / "plot-model-cycle-leftchew.gif").read_bytes()[:6] == b"GIF89a"


def test_model_pictures_script_draws_the_model_at_rest_and_at_maximal_gape(converted_folder, tmp_path):
    import subprocess
    import sys

    script = Path(__file__).resolve().parents[1] / "scripts" / "model_pictures.py"
    out = tmp_path / "model.png"
    done = subprocess.run([sys.executable, str(script), str(converted_folder), "-o", str(out)],
                          capture_output=True, text=True, check=True)
    assert "at rest and at maximal gape" in done.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 50_000


def test_the_summary_leads_with_the_headline_figures_and_folds_the_input_hashes(built):
    document = built[0]
    headline = ("artisynth_recordings", "opensim_inverse")
    sections = [goal["section"] for goal in document["goals"]]
    first_other = next(i for i, s in enumerate(sections) if s not in headline)
    assert set(sections[first_other:]).isdisjoint(headline) and first_other > 0
    rest = next(g for g in document["goals"] if g["figure"].startswith("passive opening gape at rest"))
    assert rest["met"] is None and "11.3 mm" in rest["goal"]  # the thesis's OpenSim port: a reference, no goal
    page = (built[1] / "index.html").read_text(encoding="utf-8")
    assert '<details><summary>Input files</summary><table id="summary-inputs">' in page


def test_the_chewing_section_pictures_the_model_at_rest_at_maximal_gape_at_mid_chew_and_in_one_cycle(built):
    import base64

    from PIL import Image

    from jawport.report.model_pictures import QUICK_CYCLE_FRAMES

    document, out = built
    assert [p["id"] for p in document["plots"]["chewing"]][-2:] == ["plot-model-leftchew", "plot-model-cycle-leftchew"]
    pictures = _present(document["sections"], "chewing", "runs", "leftchew_as_recorded", "pictures")
    assert [still["label"] for still in pictures["stills"]] == ["at rest (ICP)", "maximal gape", "mid-chew"]
    rest, gape = pictures["stills"][0]["poses"], pictures["stills"][1]["poses"]
    assert set(rest) == {"jaw", "hyoid", "thyroid", "cricoid"} and rest["jaw"]["rotation"] == np.eye(3).tolist()
    assert np.linalg.norm(gape["jaw"]["translation_mm"]) > 0.01
    assert len(pictures["cycle"]) == QUICK_CYCLE_FRAMES
    page = (out / "index.html").read_text(encoding="utf-8")
    found = re.search(r'id="plot-model-cycle-leftchew"[^>]*src="data:image/gif;base64,([^"]+)"', page)
    animation = Image.open(io.BytesIO(base64.b64decode(found.group(1))))
    assert animation.n_frames == QUICK_CYCLE_FRAMES and animation.info["loop"] == 0


def test_the_chewing_section_runs_the_whole_models_opensim_and_dart_ports_against_the_recording_and_the_replica(
        built):
    from jawport.validation.chewing_recordings import track_difference

    document = built[0]
    ports = _present(document["sections"], "chewing", "ports")
    assert set(ports) == {"leftchew_opensim", "hingeopenchew_opensim", "leftchew_dart", "hingeopenchew_dart"}
    quick = {"leftchew": (1.110, 0.944), "hingeopenchew": (1.127, 1.045)}
    for (name, (to_recording, to_replica)), engine in itertools.product(quick.items(), ("opensim", "dart")):
        entry = ports[f"{name}_{engine}"]
        replica = document["sections"]["chewing"]["runs"][f"{name}_sources"]
        mine = np.asarray(entry["displacement_mm"]["lowerincisor"])
        versus = track_difference(np.asarray(entry["times_s"]), mine, np.asarray(replica["times_s"]),
                                  np.asarray(replica["displacement_mm"]["lowerincisor"]))
        assert entry["versus_replica_rmse_mm"]["lowerincisor"] == pytest.approx(versus.rmse_mm, rel=1e-12)
        # the quick report's first 20 ms (the whole runs: tests/test_chewing.py, slow)
        assert entry["rmse_mm"]["lowerincisor"] == pytest.approx(to_recording, abs=0.01)
        assert entry["versus_replica_rmse_mm"]["lowerincisor"] == pytest.approx(to_replica, abs=0.01)
    for label in ("OpenSim port of the whole model", "DART port of the whole model"):
        goals = [g for g in document["goals"] if label in g["figure"]]
        assert len(goals) == 8 and all(g["met"] in (True, False) for g in goals)
    from jawport.report.chewing import tables

    (port_table,) = [t for t in tables(document["sections"]["chewing"]) if t.table_id == "chewing-ports"]
    largest = port_table.columns.index("incisor max vs recording [mm]")
    assert [row[largest] for row in port_table.rows] == [entry["max_mm"]["lowerincisor"] for entry in ports.values()]


def test_the_readme_tables_bite_rows_give_each_porting_method_the_report_ran():
    from jawport.report.readme_table import bite_rows

    def found(opensim_n: float) -> dict:
        return {"engines": {"opensim": {"bite_n": [opensim_n, opensim_n], "tmj_n": [315.5, 315.5]},
                            "replica": {"bite_n": [333.8, 333.8], "tmj_n": [324.6, 324.6]}},
                "bite_spread": 0.0, "spread_engines": ["opensim"]}

    sections = {"maximal_bite": {**found(318.6), "ported_by": {"peck-law": found(334.2)}}}
    rows = bite_rows(sections)
    assert [cells[0] for cells in rows] == [
        "maximal bite force per side (all closers at 1)", "TMJ load per side in the maximal bite",
        "maximal bite force per side (all closers at 1), ported by peck-law",
        "TMJ load per side in the maximal bite, ported by peck-law"]
    assert rows[2][1] == "opensim 334.2 N; replica 333.8 N (spread of opensim 0.00 %)"
    del sections["maximal_bite"]["ported_by"]  # a report of an earlier version, or --quick
    assert len(bite_rows(sections)) == 2


def test_the_readme_tables_chewing_rows_give_the_replica_and_each_port_or_why_not():
    from jawport.report.readme_table import chewing_rows

    run = {"recording": "leftchew", "rmse_mm": {"lowerincisor": 1.204, "hyoidRef": 0.6}}
    port = {"label": "OpenSim port of the whole model", "recording": "leftchew",
            "rmse_mm": {"lowerincisor": 4.133, "hyoidRef": 2.345},
            "versus_replica_rmse_mm": {"lowerincisor": 5.718, "hyoidRef": 2.704}}
    dart = {**port, "label": "DART port of the whole model", "rmse_mm": {"lowerincisor": 4.141, "hyoidRef": 2.349}}
    sections = {"chewing": {"runs": {"leftchew_as_recorded": run, "leftchew_sources": run},
                            "ports": {"leftchew_opensim": port, "leftchew_dart": dart}}}
    rows = chewing_rows(sections)
    assert [(cells[1], cells[2]) for cells in rows] == [("leftchew/ 1.20 / 0.60 mm", "0.5 mm"),
                                                        ("leftchew/ 4.13 / 2.35 mm", "1.0 mm"),
                                                        ("leftchew/ 5.72 / 2.70 mm", "0.5 mm"),
                                                        ("leftchew/ 4.14 / 2.35 mm", "1.0 mm"),
                                                        ("leftchew/ 5.72 / 2.70 mm", "0.5 mm")]
    assert [cells[0].split(": ")[1] for cells in rows[1:]] == [
        "OpenSim port of the whole model, vs the recording", "OpenSim port of the whole model, vs the sources' replica",
        "DART port of the whole model, vs the recording", "DART port of the whole model, vs the sources' replica"]
    sections["chewing"]["ports"] = {"missing": "OpenSim failed"}
    assert chewing_rows(sections)[-1][1] == "missing: OpenSim failed"
    assert chewing_rows({})[0][1].startswith("missing: no chewing.runs")
