"""The parameters a sweep can vary, and which engine varies which.

Porting parameters change how the ArtiSynth model becomes the ported (Millard) model; they are
applied by :mod:`jawport.sweep.variation` before an engine sees the model. Muscle parameters
take one value per muscle (a spec sets them per muscle, per group of muscles or for all at
once); scalar parameters one value per sample.

Every engine says for every parameter whether it varies it without rebuilding anything
("set": a value set per sample), by rebuilding part of itself per sample ("rebuilt": what is
rebuilt is named) or not at all (refused, with the reason, which a spec naming it gets as a
one-line error at the spec's line). :func:`support_table` writes that table for the notes.
"""

from __future__ import annotations

from dataclasses import dataclass

from jawport.porting.methods.thesis import DEFAULT_SLACK_FRACTION

THESIS_ONLY = ("applies to the thesis workflow only (porting = \"passive-opening\"); the fitting methods find it by "
               "fitting")
PECK = "the {engine} engine runs Peck muscles: the Millard porting parameters do not apply"
NO_CUBIC = "the {engine} engine has ArtiSynth's TMJ surfaces, not the port's articular cubic"
FORWARD_ONLY = "applies to the inverse engine only"


@dataclass(frozen=True)
class SweepParameter:
    """A parameter a spec may sweep; ``default_value`` is its value when a sample does not set it."""

    name: str
    per_muscle: bool
    default_value: float
    unit: str
    description: str


PARAMETERS = (
    SweepParameter("tendon_slack_fraction", True, DEFAULT_SLACK_FRACTION, "1",
                   "tendon slack length over the rest (ICP) length; the optimal fibre length follows by "
                   "the thesis's eq. 2"),
    SweepParameter("pennation_offset_deg", True, 0.0, "deg",
                   "added to the muscle's pennation angle (not below 0) before it is ported (eq. 2 then "
                   "gives the optimal fibre length)"),
    SweepParameter("max_force_scale", True, 1.0, "1", "scales the maximum (isometric) force"),
    SweepParameter("optimal_fiber_length_scale", True, 1.0, "1", "scales the ported optimal fibre length"),
    SweepParameter("passive_strain", True, 0.7, "1",
                   "Millard passive force-length curve: fibre strain at one normalised force"),
    SweepParameter("tmj_path_slope_deg", False, -40.0, "deg",
                   "start slope of the articular path (the cubic's dz/ds as an angle, negative down)"),
    SweepParameter("jaw_damping_scale", False, 1.0, "1",
                   "scales ArtiSynth's translational and rotational jaw damping"),
    SweepParameter("l2_weight", False, float("nan"), "1",
                   "L2 regularisation weight of the inverse QP (default: the study's)"),
)
PARAMETER_NAMES = tuple(p.name for p in PARAMETERS)
MILLARD_PARAMETERS = ("tendon_slack_fraction", "pennation_offset_deg", "optimal_fiber_length_scale",
                      "passive_strain")
THESIS_PARAMETERS = ("tendon_slack_fraction", "pennation_offset_deg")


@dataclass(frozen=True)
class Support:
    """How an engine takes one parameter: ``how`` is "set", "rebuilt" or "refused"; ``note`` says
    what is rebuilt per sample, or why the parameter is refused."""

    how: str
    note: str = ""


def parameter(name: str) -> SweepParameter:
    return next(p for p in PARAMETERS if p.name == name)


def _refused(reason: str, engine: str) -> Support:
    return Support("refused", reason.format(engine=engine))


def fmu_support() -> dict[str, Support]:
    """The FMU's muscle, joint and damping constants are parameters; its curves are tabulated at build."""
    support = {name: Support("set", "FMU parameters of one instance, reset between samples")
               for name in PARAMETER_NAMES if name not in ("passive_strain", "l2_weight")}
    support["passive_strain"] = Support(
        "refused", "the FMU tabulates its passive force-length curves when it is built: sweep "
                   "passive_strain on the dart or opensim engine")
    support["l2_weight"] = _refused(FORWARD_ONLY, "fmu")
    return support


def dart_port_support() -> dict[str, Support]:
    support = {name: Support("rebuilt", "the muscle tables and the TMJ map per sample; the skeleton is kept")
               for name in PARAMETER_NAMES if name != "l2_weight"}
    support["jaw_damping_scale"] = Support("set", "the jaw damping of the reduced dynamics")
    support["l2_weight"] = _refused(FORWARD_ONLY, "dart")
    return support


def opensim_support() -> dict[str, Support]:
    support = {name: Support("rebuilt", "a new .osim model per sample") for name in PARAMETER_NAMES}
    support["l2_weight"] = _refused(FORWARD_ONLY, "opensim")
    return support


def peck_support(engine: str) -> dict[str, Support]:
    """The replica and the inverse studies: Peck muscles on ArtiSynth's TMJ surfaces or planes."""
    support = {name: _refused(PECK, engine) for name in MILLARD_PARAMETERS}
    support["tmj_path_slope_deg"] = _refused(NO_CUBIC, engine)
    support["max_force_scale"] = Support("rebuilt", "the Peck muscle arrays per sample")
    support["jaw_damping_scale"] = Support("set", "the jaw damping")
    support["l2_weight"] = (Support("set", "the QP's regularisation") if engine == "inverse"
                            else _refused(FORWARD_ONLY, engine))
    return support


def support_table(engines: dict[str, dict[str, Support]]) -> list[str]:
    """Markdown rows: parameter | one column per engine (set / rebuilt / refused)."""
    names = list(engines)
    rows = ["| parameter | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for name in PARAMETER_NAMES:
        rows.append(f"| {name} | " + " | ".join(engines[e][name].how for e in names) + " |")
    return rows
