"""DeGrooteFregly2016 muscles for the OpenSim port (Moco's muscle), by the port's own method.

The thesis workflow (``passive-opening``) keeps its optimal fibre and tendon slack lengths and
OpenSim's default DeGroote curves. The fit (``fit``) fits, per muscle and over the same
opening x protrusion grid as the Millard fit, the DeGroote optimal fibre length, tendon slack
length, passive strain at one norm force and active force width scale to the Peck curves
(:func:`~jawport.porting.methods.fit.fit_degroote_muscle`). The DART, MuJoCo and FMU ports keep
their Millard muscles.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from jawport.models.ported import DeGrooteParameters, MillardParameters, PortedModel
from jawport.porting.methods.fit import fit_degroote_muscle, muscle_lengths_mm
from jawport.porting.methods.peck_law import FITTING_METHODS


def port_degroote(ported: PortedModel) -> PortedModel:
    if ported.porting_method in FITTING_METHODS:
        lengths = muscle_lengths_mm(ported.source, ported.tmj.two_dof)
        fits: dict[tuple, DeGrooteParameters] = {}
        muscles = []
        for item in ported.muscles:
            key = (item.millard, np.asarray(lengths[item.name]).tobytes())
            if key not in fits:
                fits[key] = fit_degroote_muscle(item.muscle, item.millard, lengths[item.name])
            muscles.append(dataclasses.replace(item, degroote=fits[key]))
        note = ("OpenSim muscles: DeGrooteFregly2016Muscle (rigid tendon), optimal fibre length, tendon slack, "
                "passive strain at one norm force and active force width scale fitted to the Peck curves")
    else:
        muscles = [dataclasses.replace(item, degroote=same_lengths(item.millard)) for item in ported.muscles]
        note = ("OpenSim muscles: DeGrooteFregly2016Muscle (rigid tendon) with the thesis workflow's lengths "
                "and OpenSim's default DeGroote curves")
    return dataclasses.replace(ported, muscles=tuple(muscles), notes=(*ported.notes, note))


def same_lengths(millard: MillardParameters) -> DeGrooteParameters:
    return DeGrooteParameters(millard.max_isometric_force_n, millard.optimal_fiber_length_mm,
                              millard.tendon_slack_length_mm, millard.pennation_deg, millard.max_contraction_velocity,
                              activation_time_constant_s=millard.activation_time_constant_s,
                              deactivation_time_constant_s=millard.deactivation_time_constant_s)
