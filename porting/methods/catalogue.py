"""The porting methods by name, and :func:`port`: a jaw model to a ported model.

``passive-opening`` is the thesis workflow (ch. 6): tendon slack 10 % of the rest length,
optimal fibre length from the muscle's length after a passive opening of the original model
(the DART replica). ``fit`` fits the Millard parameters to the Peck force-length curves over
the TMJ's range of motion. ``peck-law`` fits them without pennation and gives the muscles
Peck's instant force-velocity and activation (:mod:`jawport.porting.methods.peck_law`). All
three record the passive-opening lengths.
"""

from __future__ import annotations

from collections.abc import Mapping

from jawport.ground.errors import ConversionError
from jawport.models.ported import PortedModel
from jawport.models.types import JawModel
from jawport.porting.methods.fit import port_fit
from jawport.porting.methods.passive_opening import passive_opening_lengths
from jawport.porting.methods.peck_law import FITTING_METHODS, port_peck_law
from jawport.porting.methods.thesis import port_thesis_workflow
from jawport.porting.ported.tmj import tmj_of

PORTING_METHODS = ("passive-opening", *FITTING_METHODS)
DEFAULT_METHOD = "passive-opening"
MUSCLE_MODELS = ("millard", "degroote")
DEFAULT_MUSCLE = "millard"


def port(model: JawModel, method: str = DEFAULT_METHOD, tmj: str = "two-dof",
         passive_lengths_mm: Mapping[str, float] | None = None) -> PortedModel:
    """Port ``model`` by ``method`` with the TMJ ``tmj`` (see :data:`jawport.porting.ported.tmj.TMJ_KINDS`).

    ``passive_lengths_mm`` (muscle name -> mm) are simulated with the replica when not given.
    """
    if method not in PORTING_METHODS:
        raise ConversionError(f"unknown porting method {method!r}; expected one of {', '.join(PORTING_METHODS)}")
    joint = tmj_of(model, tmj)
    lengths = passive_opening_lengths(model) if passive_lengths_mm is None else passive_lengths_mm
    if method == "fit":
        return port_fit(model, lengths, tmj=joint)
    if method == "peck-law":
        return port_peck_law(model, lengths, tmj=joint)
    return port_thesis_workflow(model, lengths, tmj=joint)


def with_muscle_model(ported: PortedModel, muscle_model: str = DEFAULT_MUSCLE) -> PortedModel:
    """``ported`` with its OpenSim muscles as ``muscle_model`` (:data:`MUSCLE_MODELS`): Millard2012
    (as ported) or DeGrooteFregly2016, whose parameters come from the same porting method (the
    thesis workflow's lengths with OpenSim's default curves; or fitted to the Peck curves)."""
    if muscle_model not in MUSCLE_MODELS:
        raise ConversionError(f"unknown muscle model {muscle_model!r}; expected one of {', '.join(MUSCLE_MODELS)}")
    if muscle_model == DEFAULT_MUSCLE:
        return ported
    from jawport.porting.methods.degroote import port_degroote

    return port_degroote(ported)
