"""Pictures of the whole jaw-and-hyoid model in a chewing run: its meshes with the muscle lines.

The stills show the model at rest (ICP), at the run's maximal gape and at mid-chew, each from the
front and from the left side; the animation shows one chewing cycle, front and side beside each
other. The frames are chosen from the run's incisor path and bolus forces
(:func:`picture_frames`) and kept in the report's data as each dynamic body's pose, so that the
pictures are drawn from the model's own meshes (:mod:`jawport.report.mesh_views`).

- **Maximal gape**: the sample where the lower incisor is lowest.
- **One chewing cycle**: around the maximal gape, from the last sample before it to the first
  after it where the incisor is back within :data:`CLOSED_FRACTION` of the way up to its highest
  point on that side.
- **Mid-chew**: the sample of the largest bolus force (the teeth on the food), or the middle of
  the cycle when no bolus pushes back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jawport.report.mesh_views import (
    VIEWS,
    Scene,
    Surface,
    animated_gif,
    clustered,
    view_limits,
    views_figure,
)
from jawport.report.plotting import Plot, figure_png, image_base64

CLOSED_FRACTION = 0.9
UP_AXIS = 2  # ArtiSynth's z
CYCLE_FRAMES = 24
QUICK_CYCLE_FRAMES = 3
FRAME_MS = 120
BONE = (0.90, 0.86, 0.76)
CARTILAGE = (0.70, 0.80, 0.90)
BODY_COLOURS = {"thyroid": CARTILAGE, "cricoid": CARTILAGE}


@dataclass(frozen=True)
class PictureFrames:
    """Sample indices of a run: the maximal gape, mid-chew, and one chewing cycle's frames."""

    maximal_gape: int
    mid_chew: int
    cycle: tuple[int, ...]


def picture_frames(incisor_up_mm: np.ndarray, bolus_force_n: np.ndarray | None, cycle_frames: int) -> PictureFrames:
    """The frames of a run from its incisor's upward displacement and its total bolus force (or None)."""
    up = np.asarray(incisor_up_mm, float)
    gape = int(np.argmin(up))
    start, end = _cycle_bounds(up, gape)
    cycle = tuple(int(i) for i in np.unique(np.linspace(start, end, cycle_frames).round().astype(int)))
    force = np.zeros_like(up) if bolus_force_n is None else np.asarray(bolus_force_n, float)
    mid_chew = int(np.argmax(force)) if np.any(force > 0.0) else (start + end) // 2
    return PictureFrames(gape, mid_chew, cycle)


def _cycle_bounds(up: np.ndarray, gape: int) -> tuple[int, int]:
    before, after = up[: gape + 1], up[gape:]
    closed_before = up[gape] + CLOSED_FRACTION * (before.max() - up[gape])
    closed_after = up[gape] + CLOSED_FRACTION * (after.max() - up[gape])
    start = int(np.flatnonzero(before >= closed_before)[-1])
    end = gape + int(np.flatnonzero(after >= closed_after)[0])
    return start, end


def poses_at(rotations: dict, translations_mm: dict, index: int) -> dict:
    """Each body's pose at sample ``index``, as the report keeps it."""
    return {body: {"rotation": np.asarray(rotations[body][index]).tolist(),
                   "translation_mm": np.asarray(translations_mm[body][index]).tolist()} for body in rotations}


def rest_poses(bodies) -> dict:
    return {body: {"rotation": np.eye(3).tolist(), "translation_mm": [0.0, 0.0, 0.0]} for body in bodies}


def pictures_entry(run, quick: bool) -> dict:
    """The report's data of a run's pictures: the poses of the stills and of one chewing cycle."""
    up = run.displacements_mm["lowerincisor"][:, UP_AXIS]
    force = np.sum(list(run.bolus_force_n.values()), axis=0) if run.bolus_force_n else None
    frames = picture_frames(up, force, QUICK_CYCLE_FRAMES if quick else CYCLE_FRAMES)
    stills = [("at rest (ICP)", None), ("maximal gape", frames.maximal_gape), ("mid-chew", frames.mid_chew)]
    return {
        "stills": [{"label": label, "time_s": 0.0 if index is None else float(run.times_s[index]),
                    "poses": rest_poses(run.rotations) if index is None
                    else poses_at(run.rotations, run.translations_mm, index)} for label, index in stills],
        "cycle": [{"time_s": float(run.times_s[i]), "poses": poses_at(run.rotations, run.translations_mm, i)}
                  for i in frames.cycle],
    }


# ---------------------------------------------------------------- drawing


def model_surfaces(model) -> dict[str, Surface]:
    """Every body's mesh, clustered for drawing, in its colour."""
    surfaces = {}
    for body in model.bodies:
        if body.mesh is not None:
            vertices, faces = clustered(np.asarray(body.mesh.vertices_mm, float), np.asarray(body.mesh.faces))
            surfaces[body.name] = Surface(vertices, faces, BODY_COLOURS.get(body.name, BONE))
    return surfaces


def posed_scene(model, surfaces: dict[str, Surface], poses: dict) -> Scene:
    """The model's surfaces and muscle lines with its dynamic bodies at ``poses``."""
    def placed(body: str, points_mm) -> np.ndarray:
        points = np.asarray(points_mm, float)
        if body not in poses:
            return points
        return points @ np.asarray(poses[body]["rotation"]).T + np.asarray(poses[body]["translation_mm"])

    moved = tuple(Surface(placed(name, s.vertices_mm), s.faces, s.colour) for name, s in surfaces.items())
    lines = np.array([(placed(m.origin_body, m.origin_mm), placed(m.insertion_body, m.insertion_mm))
                      for m in model.muscles]).reshape(-1, 2, 3)
    return Scene(moved, lines)


def pictures_plots(model, entry: dict, recording: str) -> list[Plot]:
    """The stills figure and the animated chewing cycle of one run's pictures entry."""
    surfaces = model_surfaces(model)
    rest = posed_scene(model, surfaces, entry["stills"][0]["poses"])
    limits = {view.name: view_limits(rest, view) for view in VIEWS}
    scenes = [posed_scene(model, surfaces, still["poses"]) for still in entry["stills"]]
    titles = [f"{still['label']} ({still['time_s']:.3f} s)" for still in entry["stills"]]
    title = f"The jaw-and-hyoid model on {recording}/ (replica): meshes and muscle lines"
    stills = figure_png(views_figure(scenes, titles, limits, title))
    frames = [figure_png(views_figure([posed_scene(model, surfaces, frame["poses"])], [f"{frame['time_s']:.3f} s"],
                                      limits, dpi=80, views_across=True)) for frame in entry["cycle"]]
    cycle_title = f"One chewing cycle of {recording}/ (replica; animated)"
    return [Plot(f"plot-model-{recording}", title, image_base64(stills)),
            Plot(f"plot-model-cycle-{recording}", cycle_title, image_base64(animated_gif(frames, FRAME_MS)), "gif")]
