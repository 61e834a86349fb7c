"""Section "force-length curves per muscle": Peck (ArtiSynth) vs Millard (ported), both methods, and
the MJCF's MuJoCo muscle actuators fitted to the converted method's Millard muscles.

Errors are :func:`jawport.porting.methods.fit.fit_report` over the muscle's lengths in the
two-DOF TMJ's range of motion (RMS error / max force, active at full activation and passive);
the curves are :func:`~jawport.porting.methods.fit.peck_tension_n` and
:func:`~jawport.porting.methods.fit.millard_tension_n` sampled over that length range.
"""

from __future__ import annotations

import numpy as np

from jawport.report.context import ReportContext

TITLE = "Force-length curves: Peck vs Millard vs MuJoCo"
DESCRIPTION = ("How far the Millard curves of both porting methods are from ArtiSynth's Peck curves over each "
               "muscle's range of lengths.")
METHODS = ("thesis_workflow", "fit")


def _error(error) -> dict:
    return {"rms_fraction": error.rms_fraction, "active_rms_fraction": error.active_rms_fraction,
            "passive_rms_fraction": error.passive_rms_fraction, "active_rms_n": error.active_rms_n,
            "passive_rms_n": error.passive_rms_n, "max_force_n": error.max_force_n}


def curves(muscle, parameters_by_method: dict, lengths_mm: np.ndarray) -> dict:
    from jawport.porting.methods.fit import millard_tension_n, peck_tension_n

    active, passive = peck_tension_n(muscle, lengths_mm)
    found = {"length_mm": lengths_mm, "peck_active_n": active, "peck_passive_n": passive}
    for method, parameters in parameters_by_method.items():
        active, passive = millard_tension_n(parameters, lengths_mm)
        found[f"{method}_active_n"], found[f"{method}_passive_n"] = active, passive
    return found


def mujoco_curves(fitted, millard_parameters, muscle, lengths_mm: np.ndarray) -> dict:
    """The MJCF's two actuators of one muscle (isometric, full activation and passive) at the
    lengths, with their RMS errors / max force against the Millard muscle they were fitted to
    and against Peck."""
    from jawport.models.frames import MM_TO_M
    from jawport.muscles.mujoco_muscle import active_force_n, passive_force_n
    from jawport.porting.methods.fit import millard_tension_n, peck_tension_n

    lengths_m = lengths_mm * MM_TO_M
    active, passive = active_force_n(fitted.active, lengths_m, 0.0, 1.0), passive_force_n(fitted.passive, lengths_m)
    references = {"millard": millard_tension_n(millard_parameters, lengths_mm),
                  "peck": peck_tension_n(muscle, lengths_mm)}
    scale = muscle.peck.max_force_n
    errors = {name: {"active_rms_fraction": float(np.sqrt(np.mean((active - ref[0]) ** 2))) / scale,
                     "passive_rms_fraction": float(np.sqrt(np.mean((passive - ref[1]) ** 2))) / scale}
              for name, ref in references.items()}
    return {"active_n": active, "passive_n": passive, "error": errors}


def compute(context: ReportContext) -> dict:
    from jawport.porting.formats.mjcf import mjcf_muscles
    from jawport.porting.methods.fit import fit_report
    from jawport.porting.ported.port_spec import port_spec

    rows = fit_report(context.model, context.fitted, context.thesis, context.tmj)
    mujoco = {m.spec.name: m.actuator for m in mjcf_muscles(port_spec(context.two_dof_ported))}
    muscles: dict[str, dict] = {}
    for row in rows:
        muscle = context.model.muscle(row.muscle)
        lengths = np.linspace(row.min_length_mm, row.max_length_mm, context.settings.force_length_samples)
        parameters = {"thesis_workflow": context.thesis.muscle(row.muscle).millard, "fit": row.fitted}
        muscles[row.muscle] = {
            "length_range_mm": [row.min_length_mm, row.max_length_mm],
            "error": {"thesis_workflow": _error(row.thesis_error), "fit": _error(row.fit_error)},
            "curves": curves(muscle, parameters, lengths),
            "mujoco": mujoco_curves(mujoco[row.muscle], context.two_dof_ported.muscle(row.muscle).millard, muscle,
                                    lengths),
        }
    return {"metric": "sqrt((rms_active^2 + rms_passive^2) / 2) / max force over the range of motion",
            "mujoco_fitted_to": context.two_dof_ported.porting_method,
            "muscles": muscles,
            "median_rms_fraction": {m: float(np.median([v["error"][m]["rms_fraction"] for v in muscles.values()]))
                                    for m in METHODS}}


def tables(data: dict) -> list:
    from jawport.report.tables import table

    rows = []
    for name, item in data["muscles"].items():
        thesis, fit = item["error"]["thesis_workflow"], item["error"]["fit"]
        rows.append((name, *item["length_range_mm"], 100 * thesis["rms_fraction"],
                     100 * thesis["active_rms_fraction"], 100 * thesis["passive_rms_fraction"],
                     100 * fit["rms_fraction"], 100 * fit["active_rms_fraction"], 100 * fit["passive_rms_fraction"]))
    columns = ("muscle", "min length [mm]", "max length [mm]", "thesis RMS/Fmax [%]", "(active)", "(passive)",
               "fit RMS/Fmax [%]", "(active)", "(passive)")
    mujoco_rows = [(name, *(100 * item["mujoco"]["error"][ref][f"{part}_rms_fraction"]
                            for ref in ("millard", "peck") for part in ("active", "passive")))
                   for name, item in data["muscles"].items()]
    mujoco_columns = ("muscle", "vs Millard active RMS/Fmax [%]", "vs Millard passive [%]", "vs Peck active [%]",
                      "vs Peck passive [%]")
    return [table("force-length-errors", "Force-length RMS error / max force over the range of motion", columns, rows),
            table("force-length-mujoco", f"MuJoCo's fitted muscle actuators (fitted to the {data['mujoco_fitted_to']} "
                  "Millard muscles) against Millard and Peck over the range of motion", mujoco_columns, mujoco_rows)]


def plots(data: dict) -> list:
    from jawport.report.plotting import Panel, Series, panel_plot

    found = []
    for part, label in (("active", "active (full activation)"), ("passive", "passive")):
        panels = []
        for name, item in data["muscles"].items():
            c = item["curves"]
            series = (Series("Peck", c["length_mm"], c[f"peck_{part}_n"], "k-"),
                      Series("Millard, thesis workflow", c["length_mm"], c[f"thesis_workflow_{part}_n"], "r--"),
                      Series("Millard, fit", c["length_mm"], c[f"fit_{part}_n"], "b:"),
                      Series(f"MuJoCo ({data['mujoco_fitted_to']})", c["length_mm"], item["mujoco"][f"{part}_n"],
                             "g-."))
            panels.append(Panel(name, series, "length [mm]", "tension [N]"))
        found.append(panel_plot(f"plot-force-length-{part}", f"Force-length, {label}: Peck vs Millard vs MuJoCo",
                                panels, columns=6))
    return found
