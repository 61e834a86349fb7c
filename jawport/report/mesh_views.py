"""Pictures drawn from triangle meshes: orthographic views, shaded faces drawn far to near, lines on top.

Drawn with matplotlib's Agg canvas, as the report's other plots are; the faces of one view are
sorted by depth once and drawn as one ``PolyCollection``. A mesh is first clustered onto a grid of
:data:`CELL_MM` (the vertices of a cell merged into their mean, the faces that collapse dropped),
which halves the faces of the skull and jaw without a visible change at the report's size.
The views :data:`FRONT` and :data:`SIDE` are in ArtiSynth's axes (mm; x to the subject's left, y
posterior, z up); a :class:`View` names the axes of any other frame.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

CELL_MM = 1.5
AMBIENT = 0.35  # the share of a face's colour that does not depend on how it faces the viewer
LINE_COLOUR = "#c0392b"
MARGIN_MM = 5.0
GIF_COLOURS = 128


@dataclass(frozen=True)
class View:
    """An orthographic view: the ArtiSynth axes drawn to the right and up, and the axis the viewer
    looks along (``toward`` +1: towards +axis, -1: towards -axis)."""

    name: str
    right: int
    up: int
    depth: int
    toward: float


FRONT = View("front", right=0, up=2, depth=1, toward=1.0)      # from in front: the subject's left on the right
SIDE = View("left side", right=1, up=2, depth=0, toward=-1.0)  # from the subject's left: the face on the left
VIEWS = (FRONT, SIDE)


@dataclass(frozen=True)
class Surface:
    """A triangle mesh (mm) and its RGB colour (0-1)."""

    vertices_mm: np.ndarray
    faces: np.ndarray
    colour: tuple[float, float, float]


@dataclass(frozen=True)
class Scene:
    """What one picture shows: surfaces, and line segments ``(k, 2, 3)`` (mm) drawn over them in
    ``line_colours`` (one each; all :data:`LINE_COLOUR` if empty)."""

    surfaces: tuple[Surface, ...]
    lines_mm: np.ndarray
    line_colours: tuple[str, ...] = ()


def clustered(vertices_mm: np.ndarray, faces: np.ndarray, cell_mm: float = CELL_MM) -> tuple[np.ndarray, np.ndarray]:
    """The mesh with the vertices of each ``cell_mm`` grid cell merged into their mean, and without
    the faces that lose a corner to the merge."""
    keys = np.floor(np.asarray(vertices_mm, float) / cell_mm).astype(np.int64)
    _, cell_of = np.unique(keys, axis=0, return_inverse=True)
    cell_of = cell_of.ravel()
    merged = np.zeros((int(cell_of.max()) + 1, 3))
    np.add.at(merged, cell_of, vertices_mm)
    merged /= np.bincount(cell_of)[:, None]
    corners = cell_of[np.asarray(faces)]
    whole = (corners[:, 0] != corners[:, 1]) & (corners[:, 1] != corners[:, 2]) & (corners[:, 0] != corners[:, 2])
    return merged, corners[whole]


def shaded_faces(scene: Scene, view: View) -> tuple[np.ndarray, np.ndarray]:
    """The scene's triangles projected on the view's plane, ``(n, 3, 2)``, farthest first, and their
    colours: each surface's colour dimmed by how obliquely the face meets the line of sight."""
    triangles, colours, depths = [], [], []
    for surface in scene.surfaces:
        corners = np.asarray(surface.vertices_mm, float)[surface.faces]
        normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        facing = np.abs(normals[:, view.depth]) / np.maximum(np.linalg.norm(normals, axis=1), 1e-300)
        triangles.append(corners[:, :, [view.right, view.up]])
        colours.append(np.outer(AMBIENT + (1.0 - AMBIENT) * facing, surface.colour))
        depths.append(view.toward * corners[:, :, view.depth].mean(axis=1))
    order = np.argsort(-np.concatenate(depths), kind="stable")
    return np.concatenate(triangles)[order], np.concatenate(colours)[order]


def view_limits(scene: Scene, view: View) -> tuple[tuple[float, float], tuple[float, float]]:
    """The view's extent of the scene's surfaces, with :data:`MARGIN_MM` around."""
    points = np.concatenate([np.asarray(s.vertices_mm, float) for s in scene.surfaces])
    low, high = points.min(axis=0) - MARGIN_MM, points.max(axis=0) + MARGIN_MM
    return (low[view.right], high[view.right]), (low[view.up], high[view.up])


def draw_scene(axis, scene: Scene, view: View, limits=None) -> None:
    """Draw ``scene`` seen from ``view`` into a matplotlib axis, within ``limits`` (mm; by default
    :func:`view_limits`)."""
    from matplotlib.collections import LineCollection, PolyCollection

    triangles, colours = shaded_faces(scene, view)
    lines = np.asarray(scene.lines_mm, float).reshape(-1, 2, 3)[:, :, [view.right, view.up]]
    # both take (n, k, 2) arrays, ten times faster than the lists of their stubs (type: ignore);
    # edges in the face colour close the hairline seams antialiasing leaves between faces
    axis.add_collection(PolyCollection(triangles, facecolors=colours, edgecolors=colours,  # type: ignore[arg-type]
                                       linewidths=0.3))
    axis.add_collection(LineCollection(lines, colors=list(scene.line_colours) or LINE_COLOUR,  # type: ignore[arg-type]
                                       linewidths=0.9, alpha=0.85))
    limits = view_limits(scene, view) if limits is None else limits
    axis.set_xlim(*limits[0])
    axis.set_ylim(*limits[1])
    axis.set_aspect("equal")
    axis.set_xticks([])
    axis.set_yticks([])
    for spine in axis.spines.values():
        spine.set_visible(False)


def views_figure(scenes: Sequence[Scene], titles: Sequence[str], limits: dict, title: str = "",
                 panel_in: float = 2.6, dpi: int = 90, views_across: bool = False):
    """A figure of the scenes, each seen from every view of :data:`VIEWS`: one column per scene and one
    row per view, or with ``views_across`` one row per scene and one column per view."""
    from matplotlib.figure import Figure

    rows, columns = (len(scenes), len(VIEWS)) if views_across else (len(VIEWS), len(scenes))
    figure = Figure(figsize=(panel_in * columns, panel_in * rows + 0.4), dpi=dpi, layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False)
    for s, (scene, heading) in enumerate(zip(scenes, titles)):
        for v, view in enumerate(VIEWS):
            axis = axes[s, v] if views_across else axes[v, s]
            draw_scene(axis, scene, view, limits[view.name])
            axis.set_title(f"{heading}, {view.name}", fontsize=8)
    if title:
        figure.suptitle(title, fontsize=10)
    return figure


def animated_gif(frames: Sequence[bytes], frame_ms: int) -> bytes:
    """A looping GIF of PNG images of one size, each reduced to :data:`GIF_COLOURS` colours of its own
    (a third the size of an animated PNG of the same frames)."""
    from PIL import Image

    images = [Image.open(io.BytesIO(frame)).convert("RGB").quantize(colors=GIF_COLOURS) for frame in frames]
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=frame_ms, loop=0)
    return buffer.getvalue()
