"""Section "Appendix A reproduced": per muscle, jawport's porting beside the thesis's Table 3.

Rows come from :func:`jawport.porting.formats.muscle_table.muscle_property_rows` (the rows of
``muscle_properties.csv``) for the thesis workflow and for the force-length fit; the thesis
values from :func:`jawport.porting.formats.muscle_table.read_thesis_appendix_a`.
"""

from __future__ import annotations

from jawport.report.context import ReportContext
from jawport.report.guard import guarded, is_missing

TITLE = "Appendix A reproduced: muscle properties"
DESCRIPTION = ("Each muscle's rest length, tendon slack and optimal fibre length as jawport ports them, beside the "
               "thesis's Appendix A (Table 3).")
NUMBER_COLUMNS = ("rest_length_mm", "tendon_slack_length_mm", "passive_opening_length_mm",
                  "optimal_fiber_length_mm", "max_isometric_force_n", "pennation_deg")


def percent(value: float, reference: float) -> float:
    return 100.0 * (value - reference) / reference


def method_rows(ported, appendix) -> dict:
    """The muscle table of one ported model, numbers as floats, keyed by muscle."""
    from jawport.porting.formats.muscle_table import muscle_property_rows

    rows = {}
    for row in muscle_property_rows(ported, appendix):
        rows[row["muscle"]] = {k: float(v) if v != "" else None for k, v in row.items() if k != "muscle"}
    return rows


def compute(context: ReportContext) -> dict:
    from jawport.porting.formats.muscle_table import read_thesis_appendix_a

    appendix = read_thesis_appendix_a()
    context.note("passive opening of the replica (thesis workflow)")
    thesis_method = method_rows(context.thesis, appendix)
    context.note("force-length fit of every muscle")
    fit_method = guarded(lambda: method_rows(context.fitted, appendix))
    muscles = []
    for muscle in context.model.muscles:
        thesis = appendix.get(muscle.abbrev)
        mine = thesis_method[muscle.name]
        fit = None if is_missing(fit_method) else fit_method[muscle.name]
        muscles.append(_muscle_row(muscle.name, mine, fit, thesis))
    return {
        "porting_notes": list(context.thesis.notes),
        "passive_lengths_source": "rest lengths (no passive opening)" if context.passive_lengths_mm is None
        else "passive opening of the DART replica",
        "fit_method": fit_method if is_missing(fit_method) else {"notes": list(context.fitted.notes)},
        "muscles": muscles,
    }


def _muscle_row(name: str, mine: dict, fit: dict | None, thesis) -> dict:
    row = {"muscle": name, **{k: mine[k] for k in NUMBER_COLUMNS}}
    row["fit_optimal_fiber_length_mm"] = None if fit is None else fit["optimal_fiber_length_mm"]
    row["fit_tendon_slack_length_mm"] = None if fit is None else fit["tendon_slack_length_mm"]
    if thesis is None:
        return row
    row.update({
        "thesis_rest_length_mm": thesis.artisynth_ofl_mm,
        "thesis_tendon_slack_length_mm": thesis.tendon_slack_mm,
        "thesis_optimal_fiber_length_mm": thesis.opensim_ofl_mm,
        "thesis_implied_passive_length_mm": thesis.implied_passive_length_mm,
        "rest_length_difference_percent": percent(mine["rest_length_mm"], thesis.artisynth_ofl_mm),
        "tendon_slack_difference_percent": percent(mine["tendon_slack_length_mm"], thesis.tendon_slack_mm),
        "ofl_difference_percent": mine["ofl_difference_percent"],
        "fit_ofl_difference_percent": None if fit is None else fit["ofl_difference_percent"],
    })
    return row


TABLE_COLUMNS = (
    ("muscle", "muscle"), ("rest_length_mm", "rest [mm]"), ("thesis_rest_length_mm", "thesis rest [mm]"),
    ("rest_length_difference_percent", "diff [%]"), ("tendon_slack_length_mm", "slack [mm]"),
    ("thesis_tendon_slack_length_mm", "thesis slack [mm]"), ("tendon_slack_difference_percent", "diff [%]"),
    ("passive_opening_length_mm", "passive length [mm]"),
    ("thesis_implied_passive_length_mm", "thesis passive (implied) [mm]"),
    ("optimal_fiber_length_mm", "OFL thesis workflow [mm]"), ("thesis_optimal_fiber_length_mm", "thesis OFL [mm]"),
    ("ofl_difference_percent", "diff [%]"), ("fit_optimal_fiber_length_mm", "OFL fit [mm]"),
    ("fit_ofl_difference_percent", "fit diff [%]"), ("max_isometric_force_n", "max force [N]"),
    ("pennation_deg", "pennation [deg]"),
)


def tables(data: dict) -> list:
    from jawport.report.tables import table

    rows = [[row.get(key) for key, _ in TABLE_COLUMNS] for row in data["muscles"]]
    return [table("appendix-a", "Appendix A: jawport's porting beside the thesis's Table 3 "
                  f"(passive lengths: {data['passive_lengths_source']})", [c for _, c in TABLE_COLUMNS], rows)]


def plots(data: dict) -> list:
    from jawport.report.plotting import Panel, Series, panel_plot

    rows = [r for r in data["muscles"] if "thesis_optimal_fiber_length_mm" in r]
    index = list(range(len(rows)))
    series = [Series("thesis OFL", index, [r["thesis_optimal_fiber_length_mm"] for r in rows], "ko"),
              Series("thesis workflow", index, [r["optimal_fiber_length_mm"] for r in rows], "r^")]
    if rows and rows[0]["fit_optimal_fiber_length_mm"] is not None:
        series.append(Series("force-length fit", index, [r["fit_optimal_fiber_length_mm"] for r in rows], "bs"))
    panel = Panel("optimal fibre length per muscle", tuple(series), "", "OFL [mm]",
                  x_ticks=tuple(r["muscle"] for r in rows))
    return [panel_plot("plot-appendix-a-ofl", "Optimal fibre lengths: jawport vs thesis", [panel], columns=1,
                       panel_width_in=8.0)]
