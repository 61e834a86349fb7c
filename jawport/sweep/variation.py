"""One sample's parameter values applied to the model: the varied port, TMJ and Peck model.

A sample gives scalar values (``{parameter: value}``) and muscle values (``{parameter: {muscle:
value}}``); a parameter or muscle it does not name keeps its default
(:data:`jawport.sweep.parameters.PARAMETERS`). The thesis workflow is re-run per sample from
the passive-opening lengths found once per sweep (tendon slack = fraction x rest length,
optimal fibre length by eq. 2 with the offset pennation, which stays at 0 or above); the scales and the passive strain
then change the ported Millard parameters; the TMJ path slope and the damping scale change the
two-DOF TMJ every engine of the port realises.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

from jawport.joints.two_dof import TwoDofTmj
from jawport.models.ported import MillardParameters, PortedModel
from jawport.models.types import JawModel, Muscle
from jawport.porting.methods.thesis import port_muscle_thesis
from jawport.sweep.parameters import parameter

Scalars = Mapping[str, float]
MuscleValues = Mapping[str, Mapping[str, float]]


@dataclass(frozen=True)
class SampleValues:
    """A sample's parameter values after group expansion."""

    scalars: Scalars
    muscles: MuscleValues

    def scalar(self, name: str) -> float:
        return float(self.scalars.get(name, parameter(name).default_value))

    def of_muscle(self, name: str, muscle: str) -> float:
        return float(self.muscles.get(name, {}).get(muscle, parameter(name).default_value))


@dataclass(frozen=True)
class PortBase:
    """What every sample of a port engine starts from: the model, the passive-opening lengths
    (found once per sweep) and the porting method's port of them."""

    model: JawModel
    passive_lengths_mm: Mapping[str, float]
    ported: PortedModel

    @property
    def method(self) -> str:
        return self.ported.porting_method


def _thesis_millard(muscle: Muscle, passive_length_mm: float, values: SampleValues) -> MillardParameters:
    offset = values.of_muscle("pennation_offset_deg", muscle.name)
    shifted = dataclasses.replace(muscle, pennation_deg=max(muscle.pennation_deg + offset, 0.0))
    return port_muscle_thesis(shifted, passive_length_mm,
                              values.of_muscle("tendon_slack_fraction", muscle.name)).millard


def _scaled(millard: MillardParameters, name: str, values: SampleValues) -> MillardParameters:
    """The scales applied; the passive strain replaced only where the sample sets it (a fit port
    has its own)."""
    strain = values.muscles.get("passive_strain", {}).get(name, millard.passive_strain_at_one_norm_force)
    return dataclasses.replace(
        millard,
        max_isometric_force_n=millard.max_isometric_force_n * values.of_muscle("max_force_scale", name),
        optimal_fiber_length_mm=millard.optimal_fiber_length_mm * values.of_muscle("optimal_fiber_length_scale", name),
        passive_strain_at_one_norm_force=float(strain))


def varied_millard(base: PortBase, values: SampleValues) -> dict[str, MillardParameters]:
    """The Millard parameters of every muscle for one sample, by muscle name."""
    found = {}
    for ported in base.ported.muscles:
        millard = ported.millard
        if base.method == "passive-opening":
            millard = _thesis_millard(ported.muscle, base.passive_lengths_mm[ported.name], values)
        found[ported.name] = _scaled(millard, ported.name, values)
    return found


def varied_tmj(tmj: TwoDofTmj, values: SampleValues) -> TwoDofTmj:
    """The two-DOF TMJ with the sample's articular path slope and jaw damping."""
    scale = values.scalar("jaw_damping_scale")
    damping = dataclasses.replace(tmj.jaw_damping,
                                  translational_n_s_per_m=tmj.jaw_damping.translational_n_s_per_m * scale,
                                  rotational_n_m_s_per_rad=tmj.jaw_damping.rotational_n_m_s_per_rad * scale)
    path = dataclasses.replace(tmj.path, start_slope_deg=values.scalar("tmj_path_slope_deg"))
    return dataclasses.replace(tmj, path=path, jaw_damping=damping)


def varied_port(base: PortBase, values: SampleValues) -> PortedModel:
    """The ported model of one sample (two-DOF TMJ)."""
    millard = varied_millard(base, values)
    muscles = tuple(dataclasses.replace(m, millard=millard[m.name]) for m in base.ported.muscles)
    return dataclasses.replace(base.ported, muscles=muscles, tmj=varied_tmj(base.ported.tmj.two_dof, values))


def varied_peck_model(model: JawModel, values: SampleValues) -> JawModel:
    """The neutral model with the sample's Peck maximum forces and jaw damping (replica, inverse)."""
    muscles = tuple(dataclasses.replace(m, peck=dataclasses.replace(
        m.peck, max_force_n=m.peck.max_force_n * values.of_muscle("max_force_scale", m.name)))
        for m in model.muscles)
    scale = values.scalar("jaw_damping_scale")
    artisynth = dataclasses.replace(
        model.artisynth, damping_translational_n_s_per_m=model.artisynth.damping_translational_n_s_per_m * scale,
        damping_rotational_n_m_s_per_rad=model.artisynth.damping_rotational_n_m_s_per_rad * scale)
    return dataclasses.replace(model, muscles=muscles, artisynth=artisynth)
