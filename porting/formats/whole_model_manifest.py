"""``manifest.json`` of a whole-model conversion (``jawport convert --artisynth jawlarynxdemo``).

The jaw-and-hyoid model of JawLarynxDemo, as read: every input with its SHA-256, the tools, the
configuration, and each part of the model (bodies with their mass properties, muscles between any
two bodies, membranes and springs, the cricothyroid hinge, the food boluses), in the neutral
model's units (mm, kg, N, s; ArtiSynth's frame). The replica runs such a folder
(``jawport simulate OUT --engine replica``).
"""

from __future__ import annotations

import dataclasses

from jawport.models.types import JawModel
from jawport.porting.formats.manifest import shown_path, tool_versions

WHOLE_MODEL_KIND = "whole"
# What the whole model's .osim (porting/formats/opensim_whole.py) approximates or drops.
OSIM_APPROXIMATIONS = (
    "TMJ: the thesis's two-DOF joint (opening, protrusion along the articular path) in place of ArtiSynth's "
    "one-sided articular surfaces, posterior and lateral walls; the bite planes as the bite contact law",
    "muscles: Millard2012EquilibriumMuscle (rigid tendon) by the thesis workflow, the jaw muscles from the passive "
    "opening of the jaw-only configuration (jawmodel), the others from their rest lengths (porting_lengths_mm; no "
    "configuration opens the hyoid and the larynx passively)",
    "membranes and springs: PointToPointSpring, their 0.001 N*s/m damping dropped",
    "food bolus: an ExpressionBasedPointToPointForce with the bolus law while the bite point closes toward its bite "
    "plane between 0.001 mm and the diameter, without the crush state (no stateful OpenSim force element without a "
    "plugin): it acts on every closing within the diameter; the distance is measured to a ground point 1 m along "
    "the plane's normal (0.05 mm off for a 10 mm sideways shift)",
    "laryngeal bodies' frame damping: zero-stiffness BushingForces at their frame origins",
)


def whole_model_manifest(model: JawModel, model_folder, options: dict[str, str]) -> dict:
    """The manifest of the whole model read from ``model_folder``."""
    return {
        "model": model.name,
        "artisynth": model.artisynth.name,
        "kind": WHOLE_MODEL_KIND,
        "inputs": [{"path": shown_path(s.path, model_folder), "sha256": s.sha256} for s in model.sources],
        "tools": tool_versions(),
        "configuration": _configuration_entry(model),
        "bodies": [_body_entry(b) for b in model.bodies],
        "muscles": [_muscle_entry(m) for m in model.muscles],
        "springs": [dataclasses.asdict(s) for s in model.springs],
        "joints": [dataclasses.asdict(j) for j in model.joints],
        "boluses": [dataclasses.asdict(b) for b in model.boluses],
        "markers": {m.name: {"body": m.body, "position_mm": list(m.position_mm)} for m in model.markers},
        "reader_notes": list(model.notes),
        "osim_approximations": list(OSIM_APPROXIMATIONS),
        "options": options,
        "outputs": [],
    }


def _configuration_entry(model: JawModel) -> dict:
    entry = dataclasses.asdict(model.artisynth)
    assert model.artisynth.larynx is not None  # a whole model has its larynx settings
    entry["boluses_active"] = list(model.artisynth.larynx.boluses.active)
    return entry


def _body_entry(body) -> dict:
    return {"name": body.name, "dynamic": body.dynamic, "mass_kg": body.mass_kg, "com_mm": list(body.com_mm),
            "inertia_kg_mm2": [list(row) for row in body.inertia_kg_mm2],
            "mesh": None if body.mesh is None else body.mesh.source.name}


def _muscle_entry(muscle) -> dict:
    return {"name": muscle.name, "origin_body": muscle.origin_body, "origin_mm": list(muscle.origin_mm),
            "insertion_body": muscle.insertion_body, "insertion_mm": list(muscle.insertion_mm),
            "rest_length_mm": muscle.rest_length_mm, "peck": dataclasses.asdict(muscle.peck),
            "pennation_deg": muscle.pennation_deg}
