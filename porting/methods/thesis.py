"""Peck (ArtiSynth) to Millard (OpenSim) muscle parameters, the thesis workflow (ch. 6).

Tendon slack length = ``slack_fraction`` of the rest (ICP) length; optimal fibre length =
(L_passive - l_ts) / cos(pennation), where L_passive is the muscle's length after a passive
opening of the original model.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from jawport.ground.errors import ModelError
from jawport.models.ported import MillardParameters, PortedModel, PortedMuscle
from jawport.models.types import JawModel, Muscle
from jawport.porting.ported.tmj import Tmj, two_dof_tmj_of

DEFAULT_SLACK_FRACTION = 0.1


def tendon_slack_length_mm(rest_length_mm: float, slack_fraction: float = DEFAULT_SLACK_FRACTION) -> float:
    if not 0 <= slack_fraction < 1:
        raise ModelError(f"tendon slack fraction must be in [0, 1), got {slack_fraction}")
    return slack_fraction * rest_length_mm


def optimal_fiber_length_mm(passive_length_mm: float, tendon_slack_mm: float, pennation_deg: float) -> float:
    """Equation (2) of the thesis, ch. 6."""
    if not 0 <= pennation_deg < 90:
        raise ModelError(f"pennation must be in [0, 90) degrees, got {pennation_deg}")
    fiber_along_tendon = passive_length_mm - tendon_slack_mm
    if fiber_along_tendon <= 0:
        raise ModelError(
            f"passive length {passive_length_mm:.3f} mm is not longer than the tendon slack "
            f"length {tendon_slack_mm:.3f} mm"
        )
    return fiber_along_tendon / math.cos(math.radians(pennation_deg))


def port_muscle_thesis(muscle: Muscle, passive_length_mm: float,
                       slack_fraction: float = DEFAULT_SLACK_FRACTION) -> PortedMuscle:
    slack = tendon_slack_length_mm(muscle.rest_length_mm, slack_fraction)
    millard = MillardParameters(
        max_isometric_force_n=muscle.peck.max_force_n,
        optimal_fiber_length_mm=optimal_fiber_length_mm(passive_length_mm, slack, muscle.pennation_deg),
        tendon_slack_length_mm=slack,
        pennation_deg=muscle.pennation_deg,
    )
    return PortedMuscle(muscle, millard, passive_length_mm)


def port_thesis_workflow(model: JawModel, passive_lengths_mm: Mapping[str, float] | None,
                         slack_fraction: float = DEFAULT_SLACK_FRACTION, tmj: Tmj | None = None) -> PortedModel:
    """Port every muscle; without passive-opening lengths the rest lengths stand in for them.

    ``tmj`` is the joint the ported model carries (default: the two-DOF TMJ of ``model``)."""
    notes = []
    if passive_lengths_mm is None:
        passive_lengths_mm = {m.name: m.rest_length_mm for m in model.muscles}
        notes.append("passive-opening lengths not simulated: rest (ICP) lengths used in their place")
    missing = [m.name for m in model.muscles if m.name not in passive_lengths_mm]
    if missing:
        raise ModelError(f"no passive-opening length for muscle(s) {', '.join(missing)}")
    muscles = tuple(port_muscle_thesis(m, passive_lengths_mm[m.name], slack_fraction) for m in model.muscles)
    notes.append(f"tendon slack length = {slack_fraction:g} x rest length; rigid tendon")
    return PortedModel(model, muscles, porting_method="passive-opening", tmj=tmj or two_dof_tmj_of(model),
                       notes=tuple(notes))
