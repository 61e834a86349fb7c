"""What ``forces.sto`` holds, one place for its column names and for the rules shared by the engines.

Columns (SI, OpenSim's frame: x anterior, y up, z right), each engine writing those it has:

- ``<muscle>_tension`` (N, the tendon force), ``<muscle>_activation``, ``<muscle>_fiber_length``
  (m, the ported rigid-tendon Millard muscle's fibre at the muscle's length);
- ``tmj_left_force_x|y|z|magnitude`` and ``tmj_right_...`` (N): the force the TMJ exerts on the
  jaw at each condyle. The joint's resultant wrench on the jaw (constraint and coordinate limit
  forces; not the jaw damping, the bite contact or external loads, which act on the jaw from
  ground) is split between the condyle points as the FMU splits it (:func:`split_between_condyles`);
- ``bite_<point>_force_x|y|z|magnitude`` (N): the bite contact's force on the jaw at each bite point;
- ``external_force_x|y|z`` (N): the external load applied (its force);
- ``bolus_<name>_force`` (N): each active food bolus's push on the jaw (the whole model).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from jawport.models.frames import MM_TO_M

FORCES_FILE = "forces.sto"
AXES = ("x", "y", "z")
TMJ_SIDES = ("left", "right")


def bolus_column(name: str) -> str:
    """The column of food bolus ``name``'s force."""
    return f"bolus_{name}_force"


def muscle_columns(names: Sequence[str], tensions_n, activations, fiber_lengths_m=None) -> dict[str, np.ndarray]:
    """The muscle columns of (samples, muscles) arrays; ``fiber_lengths_m`` may be None (not known)."""
    tensions, activations = np.asarray(tensions_n, dtype=float), np.asarray(activations, dtype=float)
    columns = {}
    for k, name in enumerate(names):
        columns[f"{name}_tension"] = tensions[:, k]
        columns[f"{name}_activation"] = activations[:, k]
        if fiber_lengths_m is not None:
            columns[f"{name}_fiber_length"] = np.asarray(fiber_lengths_m, dtype=float)[:, k]
    return columns


def vector_columns(prefix: str, vectors, magnitude: bool = True) -> dict[str, np.ndarray]:
    """``<prefix>_x|y|z`` (and ``_magnitude``) of (samples, 3) vectors."""
    vectors = np.asarray(vectors, dtype=float).reshape(-1, 3)
    columns = {f"{prefix}_{axis}": vectors[:, k] for k, axis in enumerate(AXES)}
    if magnitude:
        columns[f"{prefix}_magnitude"] = np.linalg.norm(vectors, axis=1)
    return columns


def split_between_condyles(force, moment, left_m, right_m) -> tuple[np.ndarray, np.ndarray]:
    """The joint's wrench (force, moment about the condyles' mid-point; ground) as one force at each
    condyle point: the two sum to the force, their moments about the mid-point equal the moment's part
    perpendicular to the intercondylar axis, and they share the force along that axis equally."""
    left, right = np.asarray(left_m, dtype=float), np.asarray(right_m, dtype=float)
    axis = left - right
    half_width = 0.5 * np.linalg.norm(axis)
    axis = axis / (2.0 * half_width)
    moment = np.asarray(moment, dtype=float)
    across = moment - np.dot(moment, axis) * axis
    difference = np.cross(across / half_width, axis)
    force = np.asarray(force, dtype=float)
    return 0.5 * (force + difference), 0.5 * (force - difference)


def tmj_columns(sides) -> dict[str, np.ndarray]:
    """The TMJ columns of per-sample (left, right) forces, as :func:`split_between_condyles` gives them."""
    return {**vector_columns("tmj_left_force", [left for left, _ in sides]),
            **vector_columns("tmj_right_force", [right for _, right in sides])}


def bite_contact_columns(contact, tracks_m: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The bite contact law's force on the jaw at each bite point, of the points' world tracks (m)."""
    from jawport.models.frames import point_from_si, vector_to_si

    points_mm = np.stack([point_from_si(tracks_m[name]) for name in contact.names], axis=1)
    forces = np.array([vector_to_si(contact.forces_n(points)) for points in points_mm])
    found = {}
    for k, name in enumerate(contact.names):
        found.update(vector_columns(f"bite_{name}_force", forces[:, k]))
    return found


def millard_fiber_lengths_m(parameters: Sequence, lengths_m) -> np.ndarray:
    """Fibre lengths (m) of rigid-tendon Millard muscles at musculotendon lengths (samples, muscles)."""
    from jawport.muscles.millard import fiber_length_mm, millard_muscles

    muscle = millard_muscles(list(parameters))
    return np.asarray(fiber_length_mm(muscle, np.asarray(lengths_m, dtype=float) / MM_TO_M)) * MM_TO_M
