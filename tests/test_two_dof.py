"""The two-DOF TMJ spec: the articular path's tangent extension and ArtiSynth's jaw damping."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jawport.joints.artisynth_tmj import articular_surface
from jawport.joints.two_dof import PROTRUSION_UPPER_MM, CubicPath
from jawport.porting.ported.tmj import two_dof_tmj_of


@pytest.fixture(scope="module")
def tmj(model):
    return two_dof_tmj_of(model)


def test_path_is_the_cubic_up_to_its_length_and_its_end_tangent_beyond():
    path = CubicPath()
    a, b, c = path.coefficients
    inside = np.linspace(-2.0, 12.0, 57)
    assert path.height_mm(inside) == pytest.approx(((a * inside + b) * inside + c) * inside, abs=1e-12)
    end_height, end_slope = float(path.height_mm(12.0)), float(path.slope(12.0))
    assert end_height == pytest.approx(-5.0) and end_slope == pytest.approx(math.radians(-10.0))
    beyond = np.linspace(12.0 + 1e-9, 25.0, 27)
    assert path.height_mm(beyond) == pytest.approx(end_height + end_slope * (beyond - 12.0), abs=1e-12)
    assert path.slope(beyond) == pytest.approx(np.full(beyond.size, end_slope), abs=1e-15)
    assert np.all(path.curvature(beyond) == 0.0)


def test_path_is_c1_at_the_end_of_the_cubic():
    path, step = CubicPath(), 1e-7
    for function in (path.height_mm, path.slope):
        assert float(function(12.0 + step)) == pytest.approx(float(function(12.0 - step)), abs=1e-6)
    forward = (float(path.height_mm(12.0 + step)) - float(path.height_mm(12.0))) / step
    assert forward == pytest.approx(float(path.slope(12.0)), abs=1e-6)


def test_extension_runs_along_artisynths_last_articular_plane(model):
    """The last of ArtiSynth's 20 chords extends to infinity; the tangent differs by < 0.05 mm at 16 mm."""
    condyle = np.asarray(model.marker("ltmj").position_mm)
    (y0, z0), (y1, z1) = articular_surface("LTMJ", "ltmj", condyle).points_yz_mm[-2:]
    chord_slope = (z1 - z0) / -(y1 - y0)
    travel = 16.2
    chord_height = (z1 - condyle[2]) + chord_slope * (travel - 12.0)
    assert abs(float(CubicPath().height_mm(travel)) - chord_height) < 0.05


def test_protrusion_limit_lies_beyond_the_replicas_travel(tmj):
    # DART replica: condyles 16.2 mm forward under the passive-stiffness load, 14.6 mm in maximal opening.
    assert tmj.protrusion_law.upper == PROTRUSION_UPPER_MM > 16.2
    assert tmj.protrusion_law.lower == 0.0


def test_jaw_damping_comes_from_the_model_and_acts_at_the_jaw_origin(model, tmj):
    assert tmj.jaw_damping.point_mm == (0.0, 0.0, 0.0)
    assert tmj.jaw_damping.translational_n_s_per_m == model.damping_translational == 403.0
    assert tmj.jaw_damping.rotational_n_m_s_per_rad == model.damping_rotational == 1.089
    assert tmj.opening_law.damping == 0.0 and tmj.protrusion_law.damping == 0.0


def test_point_jacobian_equals_differences_of_move_points(tmj):
    point, step = np.array([3.0, -80.0, 10.0]), 1e-6
    for opening, protrusion in ((0.0, 0.0), (0.4, 6.0), (0.6, 15.0)):
        columns = [(tmj.move_points(point, opening + step, protrusion)
                    - tmj.move_points(point, opening - step, protrusion)),
                   (tmj.move_points(point, opening, protrusion + step)
                    - tmj.move_points(point, opening, protrusion - step))]
        expected = np.column_stack(columns) / (2 * step)
        assert tmj.point_jacobian_mm(point, opening, protrusion) == pytest.approx(expected, abs=1e-6)


def test_damping_matrix_is_frame_damping_in_the_coordinates(tmj):
    """Power d_t |v|^2 + d_r w^2 of the jaw origin equals qdot^T D qdot; D is coupled."""
    qdot = np.array([0.7, -0.02])
    for opening, protrusion in ((0.0, 0.0), (0.5, 8.0), (0.3, 14.0)):
        matrix = tmj.damping_matrix_si(opening, protrusion)
        jacobian = tmj.point_jacobian_mm((0.0, 0.0, 0.0), opening, protrusion) * np.array([1e-3, 1.0])
        velocity = jacobian @ qdot
        power = 403.0 * velocity @ velocity + 1.089 * qdot[0] ** 2
        assert qdot @ matrix @ qdot == pytest.approx(power, rel=1e-12)
        assert matrix == pytest.approx(matrix.T)
        assert abs(matrix[0, 1]) > 1.0  # N*s: opening drives the condyle along the path
