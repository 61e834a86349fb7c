"""Millard muscles that carry ArtiSynth's Peck law whole: the porting method ``peck-law``.

ArtiSynth's Peck axial muscle (:mod:`jawport.muscles.peck`) is a force-length law and nothing else:
its excitation is its activation, its tension does not depend on how fast it shortens, and it has
no pennation (the angles the other methods carry are the seed thesis's literature values, its
Appendix A, Table 3). The ``fit`` method fits the Millard force-length curves to Peck's but keeps
three things of Millard's that Peck's law lacks, and they set the ports apart from the original
(on the jawmodel conversion, in OpenSim, against the replica; ``tests/test_peck_law.py``):

- the pennation, which takes cos(pennation) off the tension along the path (4.3 % for the
  superficial masseter's 16.5 degrees), so that the ports' maximal bite is 4.6 % weaker;
- the force-velocity curve at 10 optimal fibre lengths a second, the largest part of the
  maximal opening's 4.9 mm RMSE;
- OpenSim's activation time constants (10 ms, 40 ms), which lag the masseters' clench.

This method fits the same curves with no pennation, and the active force-length curve's four
properties too (OpenSim's default curve is far wider than Peck's cosine at short fibres: the
geniohyoid's active fit error falls from 8.0 % to 1.1 % of its maximal force), and writes a Millard
muscle whose force-velocity and activation dynamics are too fast to act on the jaw's movements:
:data:`MAX_CONTRACTION_VELOCITY` optimal lengths a second, and activation and deactivation time
constants of :data:`ACTIVATION_TIME_CONSTANT_S` and :data:`DEACTIVATION_TIME_CONSTANT_S` (OpenSim's
ratio of 1 to 4). The activation stays a state: OpenSim's ``ignore_activation_dynamics`` would take the
excitation as activation, but OpenSim 4.6 then holds every unexcited muscle at 0.01, which the
replica's muscles are not. A time constant of 2 ms keeps MuJoCo's explicit activation update
stable at its 1 ms step (its activation time constant scales down to half at zero activation).

The whole jaw-and-hyoid model (:func:`port_whole_peck_law`) takes, for the jaw's muscles, the
parameters of its jaw-only configuration ported by this method (the fit needs a fixed end, which
the jaw-only model gives them: the hyoid is fixed there); its other muscles (hyoid, larynx) keep
the thesis workflow's lengths from their rest lengths, without pennation and with the same
force-velocity and activation.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from jawport.models.ported import MillardParameters, PortedModel, PortedMuscle
from jawport.models.types import JawModel, Muscle
from jawport.porting.methods import fit
from jawport.porting.methods.fit import OPENING_SAMPLES, PROTRUSION_SAMPLES, fit_muscles, muscle_lengths_mm
from jawport.porting.methods.passive_opening import shared_muscles
from jawport.porting.methods.thesis import port_muscle_thesis
from jawport.porting.ported.tmj import Tmj, two_dof_tmj_of

METHOD = "peck-law"
# The methods that fit the Millard curves to the Peck curves.
FITTING_METHODS = (fit.METHOD, METHOD)
MAX_CONTRACTION_VELOCITY = 1e4  # optimal fibre lengths a second
ACTIVATION_TIME_CONSTANT_S = 0.002
DEACTIVATION_TIME_CONSTANT_S = 0.008


def without_pennation(model: JawModel) -> JawModel:
    """``model`` with every muscle's pennation 0, as ArtiSynth's Peck muscles have it."""
    return dataclasses.replace(model, muscles=tuple(dataclasses.replace(m, pennation_deg=0.0) for m in model.muscles))


def with_peck_dynamics(fitted: MillardParameters) -> MillardParameters:
    """A fitted Millard muscle with the force-velocity and activation dynamics of :data:`METHOD`."""
    return dataclasses.replace(fitted, pennation_deg=0.0, max_contraction_velocity=MAX_CONTRACTION_VELOCITY,
                               activation_time_constant_s=ACTIVATION_TIME_CONSTANT_S,
                               deactivation_time_constant_s=DEACTIVATION_TIME_CONSTANT_S)


def port_peck_law(model: JawModel, passive_lengths_mm: Mapping[str, float], tmj: Tmj | None = None) -> PortedModel:
    """Port every muscle of ``model`` by :data:`METHOD`: the force-length fit of the ``fit`` method
    without pennation and with the active curve's properties (over ``tmj``'s two-DOF range, default
    the two-DOF TMJ of ``model``), with Peck's instant force-velocity and activation. The
    passive-opening lengths are only recorded."""
    tmj = tmj or two_dof_tmj_of(model)
    fits = fit_muscles(without_pennation(model), muscle_lengths_mm(model, tmj), fit_active_curve=True)
    muscles = tuple(PortedMuscle(m, with_peck_dynamics(fits[m.name]), passive_lengths_mm[m.name])
                    for m in model.muscles)
    notes = ("ArtiSynth's Peck law carried whole: no pennation (the Peck muscles have none); Millard optimal "
             "fibre length, tendon slack, all passive-curve and active-curve properties fitted to the Peck "
             "force-length curves "
             f"over a {OPENING_SAMPLES} x {PROTRUSION_SAMPLES} opening x protrusion grid of the two-DOF TMJ range; "
             f"rigid tendon; max contraction velocity {MAX_CONTRACTION_VELOCITY:g} optimal lengths/s, activation "
             f"time constants {ACTIVATION_TIME_CONSTANT_S * 1e3:g} ms and {DEACTIVATION_TIME_CONSTANT_S * 1e3:g} ms "
             "(Peck's force has no speed dependence and its excitation is its activation)",)
    return PortedModel(model, muscles, porting_method=METHOD, tmj=tmj, notes=notes)


def port_whole_peck_law(model: JawModel, jaw: JawModel, lengths_mm: Mapping[str, float], tmj: Tmj) -> PortedModel:
    """Port the whole model ``model`` by :data:`METHOD`: its muscles shared with its jaw-only
    configuration ``jaw`` as :func:`port_peck_law` ports them there, the others by the thesis
    workflow from ``lengths_mm`` without pennation, all with Peck's force-velocity and activation."""
    shared = shared_muscles(model, jaw)
    jaw_port = port_peck_law(jaw, {m.name: lengths_mm.get(m.name, m.rest_length_mm) for m in jaw.muscles})
    muscles = tuple(PortedMuscle(m, jaw_port.muscle(m.name).millard, lengths_mm[m.name]) if m.name in shared
                    else _unpennated_thesis_muscle(m, lengths_mm[m.name]) for m in model.muscles)
    notes = (*jaw_port.notes, f"the {len(shared)} jaw muscles ported as in {jaw.artisynth.name} (the hyoid fixed); "
             f"the other {len(muscles) - len(shared)} by the thesis workflow from their rest lengths without "
             "pennation, with the same force-velocity and activation")
    return PortedModel(model, muscles, porting_method=METHOD, tmj=tmj, notes=notes)


def _unpennated_thesis_muscle(muscle: Muscle, length_mm: float) -> PortedMuscle:
    """The thesis workflow's port of ``muscle`` from ``length_mm`` as if unpennated, with Peck's dynamics."""
    thesis = port_muscle_thesis(dataclasses.replace(muscle, pennation_deg=0.0), length_mm).millard
    return PortedMuscle(muscle, with_peck_dynamics(thesis), length_mm)
