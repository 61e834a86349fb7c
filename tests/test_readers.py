"""The ArtiSynth readers and the thesis porting step against the thesis's Appendix A."""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import BAD_INPUTS, model_folder_with

from jawport.ground.errors import ConversionError
from jawport.models.shipped import hannam2008_folder
from jawport.muscles.geometry import muscle_lengths_mm
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.artisynth.readers import read_landmarks
from jawport.porting.formats.muscle_table import read_thesis_appendix_a
from jawport.porting.methods.thesis import port_thesis_workflow
from jawport.porting.ported.tmj import two_dof_tmj_of


@pytest.fixture(scope="module")
def appendix():
    return read_thesis_appendix_a()


def test_reader_finds_24_muscles_and_the_named_markers(model):
    assert len(model.muscles) == 24
    assert [m.name for m in model.muscles[:2]] == ["lat", "rat"]
    names = {m.name for m in model.markers}
    assert {"ltmj", "rtmj", "lowerincisor", "lbite", "rbite"} <= names


def test_right_side_mirrors_left_side_in_x(model):
    for left in (m for m in model.muscles if m.side == "left"):
        right = model.muscle("r" + left.name[1:])
        assert right.origin_mm == pytest.approx((-left.origin_mm[0], *left.origin_mm[1:]), abs=1e-12)
        assert right.insertion_mm == pytest.approx((-left.insertion_mm[0], *left.insertion_mm[1:]), abs=1e-12)
    left, right = model.marker("ltmj").position_mm, model.marker("rtmj").position_mm
    assert right == pytest.approx((-left[0], left[1], left[2]))
    assert model.marker("lowerincisor").position_mm[0] == 0.0


def test_rest_lengths_reproduce_appendix_a_artisynth_column_left_and_right(model, appendix):
    for muscle in model.muscles:
        assert muscle.rest_length_mm == pytest.approx(appendix[muscle.abbrev].artisynth_ofl_mm, abs=1e-3), muscle.name


def test_tendon_slack_reproduces_appendix_a_column(model, appendix):
    ported = port_thesis_workflow(model, None)
    for item in ported.muscles:
        expected = appendix[item.muscle.abbrev].tendon_slack_mm
        assert item.millard.tendon_slack_length_mm == pytest.approx(expected, abs=1e-3), item.name


def test_porting_fed_appendix_a_passive_lengths_returns_appendix_a_optimal_fibre_lengths(model, appendix):
    passive = {m.name: appendix[m.abbrev].implied_passive_length_mm for m in model.muscles}
    ported = port_thesis_workflow(model, passive)
    worst = 0.0
    for item in ported.muscles:
        expected = appendix[item.muscle.abbrev].opensim_ofl_mm
        worst = max(worst, abs(item.millard.optimal_fiber_length_mm - expected))
        assert item.millard.optimal_fiber_length_mm == pytest.approx(expected, abs=1e-4), item.name
    print(f"largest |OFL - Appendix A OFL| = {worst:.2e} mm")


def test_jawport_kinematics_give_rest_lengths_at_icp(model):
    lengths = muscle_lengths_mm(model, two_dof_tmj_of(model), 0.0, 0.0)
    for muscle in model.muscles:
        assert lengths[muscle.name] == pytest.approx(muscle.rest_length_mm, abs=1e-12)


def test_landmark_file_whose_data_disagrees_with_its_header_is_refused(tmp_path):
    source = (hannam2008_folder() / "lat.landmarkAscii").read_text()
    path = tmp_path / "lat.landmarkAscii"
    path.write_text(source.replace("define Markers 2", "define Markers 4"))
    with pytest.raises(ConversionError, match=r"lat\.landmarkAscii:5: 'define Markers 4' but the data section holds 2"):
        read_landmarks(path)


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_is_refused_with_file_and_line(tmp_path, case):
    folder = model_folder_with(tmp_path, case)
    file_name, line = BAD_INPUTS[case]
    with pytest.raises(ConversionError) as caught:
        read_artisynth_model(folder)
    message = str(caught.value)
    assert "\n" not in message
    assert re.match(rf"^{re.escape(str(folder / file_name))}:{line}: \S", message), message


def test_original_body_list_names_the_missing_maxilla_mesh(tmp_path):
    folder = model_folder_with(tmp_path, "original_body_list")
    with pytest.raises(ConversionError, match="maxilla_smooth.obj"):
        read_artisynth_model(folder)


def test_moved_jaw_points_keep_their_distances(model):
    tmj = two_dof_tmj_of(model)
    points = np.array([m.insertion_mm for m in model.muscles[:4]])
    moved = tmj.move_points(points, 0.4, 7.0)
    assert np.linalg.norm(moved[0] - moved[2]) == pytest.approx(np.linalg.norm(points[0] - points[2]), abs=1e-12)
