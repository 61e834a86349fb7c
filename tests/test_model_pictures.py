"""Pictures of the model: the mesh views (projection, order, shading, clustering, the animated PNG)
and the frames of a chewing run that the report draws (rest, maximal gape, mid-chew, one cycle)."""

from __future__ import annotations

import io

import numpy as np
import pytest

from jawport.report.mesh_views import (
    AMBIENT,
    FRONT,
    SIDE,
    Scene,
    Surface,
    animated_gif,
    clustered,
    draw_scene,
    shaded_faces,
    view_limits,
)
from jawport.report.model_pictures import (
    CLOSED_FRACTION,
    picture_frames,
    posed_scene,
)
from jawport.report.plotting import figure_png

WHITE = (1.0, 1.0, 1.0)


def _square(depth_axis: int, depth: float, size: float = 10.0) -> Surface:
    """A square of two triangles in the plane ``axis depth_axis = depth``."""
    others = [a for a in range(3) if a != depth_axis]
    corners = np.zeros((4, 3))
    corners[:, depth_axis] = depth
    corners[:, others[0]] = [0.0, size, size, 0.0]
    corners[:, others[1]] = [0.0, 0.0, size, size]
    return Surface(corners, np.array([[0, 1, 2], [0, 2, 3]]), WHITE)


def test_the_front_view_draws_left_and_up_and_the_farther_face_first():
    near, far = _square(1, -5.0), _square(1, 20.0)  # y is posterior: the viewer is in front, at -y
    triangles, colours = shaded_faces(Scene((near, far), np.zeros((0, 2, 3))), FRONT)
    assert triangles.shape == (4, 3, 2)
    np.testing.assert_array_equal(triangles[:2], far.vertices_mm[far.faces][:, :, [0, 2]])
    np.testing.assert_allclose(colours, 1.0)  # both face the viewer squarely


def test_the_side_view_looks_from_the_subjects_left_with_the_face_on_the_left():
    near, far = _square(0, 30.0), _square(0, -30.0)  # x is to the subject's left
    triangles, _ = shaded_faces(Scene((near, far), np.zeros((0, 2, 3))), SIDE)
    np.testing.assert_array_equal(triangles[:2], far.vertices_mm[far.faces][:, :, [1, 2]])
    assert SIDE.right == 1  # posterior to the right: the face (anterior, -y) on the left


def test_a_face_seen_edge_on_keeps_only_the_ambient_share_of_its_colour():
    edge_on = _square(0, 0.0)  # in the y-z plane, seen from the front along y
    _, colours = shaded_faces(Scene((edge_on,), np.zeros((0, 2, 3))), FRONT)
    np.testing.assert_allclose(colours, AMBIENT)


def test_clustering_merges_the_vertices_of_a_cell_and_drops_the_faces_that_collapse():
    vertices = np.array([[0.1, 0.1, 0.1], [0.4, 0.2, 0.1], [5.0, 0.2, 0.1], [0.2, 5.0, 0.3]])
    faces = np.array([[0, 1, 2], [0, 2, 3], [1, 2, 3]])
    merged, kept = clustered(vertices, faces, cell_mm=1.0)
    assert len(merged) == 3 and len(kept) == 2
    np.testing.assert_allclose(merged[kept[0, 0]], [0.25, 0.15, 0.1])  # the mean of the first two
    spread = np.array([[0.5, 0.5, 0.5], [3.5, 0.5, 0.5], [0.5, 3.5, 0.5]])
    same, faces_kept = clustered(spread, np.array([[0, 1, 2]]), cell_mm=1.0)
    np.testing.assert_allclose(same[faces_kept[0]], spread)  # one vertex a cell: unchanged


def test_a_scene_is_drawn_within_the_limits_of_its_surfaces():
    from matplotlib.figure import Figure

    scene = Scene((_square(1, 0.0),), np.array([[[0.0, 0.0, 0.0], [10.0, 0.0, 10.0]]]))
    limits = view_limits(scene, FRONT)
    assert limits == ((-5.0, 15.0), (-5.0, 15.0))
    figure = Figure(figsize=(2, 2), dpi=50)
    axis = figure.subplots()
    draw_scene(axis, scene, FRONT)
    assert axis.get_xlim() == (-5.0, 15.0) and len(axis.collections) == 2
    assert figure_png(figure)[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_animation_is_a_looping_gif_of_every_frame():
    from matplotlib.figure import Figure
    from PIL import Image

    frames = []
    for shift in (0.0, 5.0, 10.0):
        figure = Figure(figsize=(2, 2), dpi=40)
        draw_scene(figure.subplots(), Scene((_square(1, 0.0),), np.array([[[shift, 0, 0], [shift, 0, 10]]])), FRONT,
                   ((-5.0, 15.0), (-5.0, 15.0)))
        frames.append(figure_png(figure))
    image = Image.open(io.BytesIO(animated_gif(frames, 100)))
    assert image.format == "GIF" and image.n_frames == 3 and image.info["loop"] == 0
    assert image.info["duration"] == 100


# ---------------------------------------------------------------- the frames of a run


def _two_cycles(samples: int = 401) -> tuple[np.ndarray, np.ndarray]:
    """An incisor that opens 10 mm then 20 mm (up displacement, mm), sampled every 5 ms."""
    t = np.linspace(0.0, 2.0, samples)
    return t, np.where(t < 1.0, -5.0, -10.0) * (1.0 - np.cos(2.0 * np.pi * t))


def test_the_maximal_gape_is_where_the_incisor_is_lowest_and_its_cycle_is_around_it():
    t, up = _two_cycles()
    frames = picture_frames(up, None, cycle_frames=11)
    assert t[frames.maximal_gape] == pytest.approx(1.5)
    start, end = frames.cycle[0], frames.cycle[-1]
    closed = up[frames.maximal_gape] * (1.0 - CLOSED_FRACTION)  # 10 % of the way down
    assert up[start] >= closed and up[start + 1] < closed and t[start] == pytest.approx(1.1, abs=0.01)
    assert up[end] >= closed and up[end - 1] < closed and t[end] == pytest.approx(1.9, abs=0.01)
    assert len(frames.cycle) == 11
    assert frames.mid_chew == (start + end) // 2  # no bolus: the middle of the cycle


def test_mid_chew_is_where_the_bolus_pushes_back_hardest():
    t, up = _two_cycles()
    force = np.exp(-((t - 0.95) / 0.02) ** 2) * 80.0
    assert t[picture_frames(up, force, 5).mid_chew] == pytest.approx(0.95)
    assert picture_frames(up, np.zeros_like(t), 5).mid_chew == picture_frames(up, None, 5).mid_chew


def test_a_run_that_only_opens_has_its_cycle_from_its_last_closed_sample_to_its_end():
    up = -np.linspace(0.0, 3.0, 21) ** 2
    frames = picture_frames(up, None, cycle_frames=6)
    closed = up.min() * (1.0 - CLOSED_FRACTION)
    start = frames.cycle[0]
    assert up[start] >= closed > up[start + 1] and start > 0
    assert frames.maximal_gape == 20 and frames.cycle[-1] == 20


def test_a_posed_scene_moves_the_dynamic_bodies_and_their_muscle_ends_only():
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model
    from jawport.report.model_pictures import model_surfaces, rest_poses

    model = read_artisynth_model(hannam2008_folder(), artisynth="jawlarynxdemo")
    surfaces = model_surfaces(model)
    assert set(surfaces) == {"jaw", "cranium", "maxilla", "hyoid", "thyroid", "cricoid"}
    down = rest_poses(["jaw"])
    down["jaw"]["translation_mm"] = [0.0, 0.0, -10.0]
    rest, moved = posed_scene(model, surfaces, {}), posed_scene(model, surfaces, down)
    for name, before, after in zip(surfaces, rest.surfaces, moved.surfaces):
        shift = np.asarray(after.vertices_mm) - np.asarray(before.vertices_mm)
        np.testing.assert_allclose(shift, np.broadcast_to([0.0, 0.0, -10.0 if name == "jaw" else 0.0], shift.shape))
    ends = moved.lines_mm - rest.lines_mm
    on_jaw = np.array([[m.origin_body == "jaw", m.insertion_body == "jaw"] for m in model.muscles])
    np.testing.assert_allclose(ends[on_jaw], np.broadcast_to([0.0, 0.0, -10.0], ends[on_jaw].shape))
    np.testing.assert_allclose(ends[~on_jaw], 0.0)
    assert on_jaw.sum() >= 24 and len(model.muscles) > 24
