"""Straight-line muscles acting on the body: active columns, passive force and damping.

For one pose, each muscle's tension is affine in its activation, T = a*F_act(l) + F_pas(l)
+ d*ldot, and acts along the unit vector from the insertion to the origin. The generalized
force is J^T * direction * T. Damping enters the step implicitly as the matrix
sum d * J^T n n^T J. Millard muscles (rigid tendon, :mod:`jawport.muscles.millard`) take the
lengthening speed at the step's start: T = a*F_act(l, ldot) + F_pas(l, ldot), their force-velocity
and fibre damping explicit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from jawport.inverse.plant import RigidBodyPlant
from jawport.inverse.scenario import LinearMuscleLaw, MuscleSpec
from jawport.models.types import PeckParameters

if TYPE_CHECKING:
    from jawport.muscles.millard import MillardMuscle
    from jawport.muscles.peck import PeckArrays

M_TO_MM = 1e3


@dataclass(frozen=True)
class MuscleFrame:
    """The muscles at one pose: generalized forces per unit activation, passive, damping."""

    active_columns: np.ndarray
    passive_forces: np.ndarray
    damping_matrix: np.ndarray
    lengths_m: np.ndarray
    active_force_n: np.ndarray


class MuscleSet:
    """The muscles of a scenario bound to a plant (all linear or all Peck laws)."""

    def __init__(self, muscles: tuple[MuscleSpec, ...], plant: RigidBodyPlant):
        self.plant = plant
        self.origins = np.array([m.origin_m for m in muscles], dtype=float)
        self.offsets = np.array([plant.offset(m.insertion_m) for m in muscles])
        self.rest_lengths_m = np.linalg.norm(
            self.origins - np.array([m.insertion_m for m in muscles], dtype=float), axis=1)
        self.law = _law_arrays(tuple(m.law for m in muscles))

    def frame(self, velocities: np.ndarray) -> MuscleFrame:
        jacobians = self.plant.point_jacobians(self.offsets)
        chords = self.origins - self.plant.point_positions(self.offsets)
        lengths = np.linalg.norm(chords, axis=1)
        directions = chords / lengths[:, None]
        # generalized force of a unit tension along each muscle: J^T n
        unit = np.einsum("kij,ki->kj", jacobians, directions)
        active, passive, damping = self.law.terms(lengths, self.rest_lengths_m, -(unit @ velocities))
        return MuscleFrame(
            active_columns=(unit * active[:, None]).T,
            passive_forces=unit.T @ passive,
            damping_matrix=(unit * damping[:, None]).T @ unit,
            lengths_m=lengths,
            active_force_n=active,
        )


@dataclass(frozen=True)
class LinearLawArrays:
    max_force_n: np.ndarray
    stiffness_n_per_m: np.ndarray
    damping_n_s_per_m: np.ndarray

    def terms(self, lengths_m: np.ndarray, rest_lengths_m: np.ndarray, speeds_m_s: np.ndarray):
        """(active force at full activation, passive force, damping N*s/m) per muscle."""
        return self.max_force_n, self.stiffness_n_per_m * (lengths_m - rest_lengths_m), self.damping_n_s_per_m


@dataclass(frozen=True)
class PeckLawArrays:
    parameters: PeckArrays

    def terms(self, lengths_m: np.ndarray, rest_lengths_m: np.ndarray, speeds_m_s: np.ndarray):
        from jawport.muscles.peck import peck_active_factor, peck_passive_factor

        p = self.parameters
        length_mm = lengths_m * M_TO_MM
        active = p.max_force_n * peck_active_factor(length_mm, p)
        passive = p.max_force_n * p.passive_fraction * peck_passive_factor(length_mm, p)
        return active, passive, p.damping_n_s_per_mm * M_TO_MM


@dataclass(frozen=True)
class MillardLawArrays:
    muscles: MillardMuscle  # a stacked MillardMuscle

    def terms(self, lengths_m: np.ndarray, rest_lengths_m: np.ndarray, speeds_m_s: np.ndarray):
        from jawport.muscles.millard import tendon_force_n

        length_mm, speed_mm_s = lengths_m * M_TO_MM, speeds_m_s * M_TO_MM
        passive, full = tendon_force_n(self.muscles, length_mm, speed_mm_s, np.array([[0.0], [1.0]]))
        return full - passive, passive, np.zeros(len(lengths_m))


def _law_arrays(laws: tuple):
    if all(isinstance(law, LinearMuscleLaw) for law in laws):
        def column(name):
            return np.array([getattr(law, name) for law in laws], dtype=float)
        return LinearLawArrays(column("max_force_n"), column("stiffness_n_per_m"), column("damping_n_s_per_m"))
    if all(isinstance(law, PeckParameters) for law in laws):
        from jawport.muscles.peck import PeckArrays

        return PeckLawArrays(PeckArrays.from_parameters(laws))
    from jawport.models.ported import MillardParameters

    if all(isinstance(law, MillardParameters) for law in laws):
        from jawport.muscles.millard import millard_muscles

        return MillardLawArrays(millard_muscles(laws))
    raise TypeError("a scenario's muscles must all use LinearMuscleLaw, all PeckParameters or all MillardParameters")
