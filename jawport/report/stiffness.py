"""Section "passive stiffness": the DART Peck replica and both OpenSim ports under an incisor load.

Figures of :func:`jawport.validation.stiffness.compare_passive_stiffness` (paths in mm,
OpenSim ground frame; downward
incisor load 0 -> 5 N over 4.5 s, back to 0 at 10 s, muscles unexcited): incisor RMSE of the
fit-method and thesis-workflow OpenSim ports against the replica. Issue 3 asks the fit to stay
within 2 mm RMSE and reports the thesis workflow beside it.
"""

from __future__ import annotations

import numpy as np

from jawport.report.context import ReportContext

TITLE = "Passive stiffness under an incisor load"
DESCRIPTION = ("How the OpenSim ports and the DART replica give way under a 5 N downward incisor load: the passive "
               "stiffness of the muscles.")
FIT_TARGET_RMSE_MM = 2.0


def _track(track) -> dict:
    return {"porting_method": track.porting_method, "rmse_3d_mm": track.rmse_3d_mm,
            "rmse_vertical_mm": track.rmse_vertical_mm, "max_distance_mm": track.max_distance_mm,
            "final_gape_mm": track.final_gape_mm, "wall_s": track.wall_s,
            "incisor_mm": 1e3 * np.asarray(track.incisor_m)}


def compute(context: ReportContext) -> dict:
    from jawport.validation.stiffness import compare_passive_stiffness

    duration = context.settings.stiffness_duration_s
    context.note(f"replica and two OpenSim ports, {duration:g} s each")
    result = compare_passive_stiffness(context.model, context.passive_lengths_mm, context.scratch("stiffness"),
                                       fitted=context.fitted, thesis=context.thesis, duration_s=duration)
    return {"times_s": result.times_s, "replica_incisor_mm": 1e3 * np.asarray(result.replica_incisor_m),
            "replica_final_gape_mm": result.replica_final_gape_mm, "replica_wall_s": result.replica_wall_s,
            "replica_min_distance_mm": result.replica_min_distance_mm,
            "fit": _track(result.fit), "thesis_workflow": _track(result.thesis),
            "fit_target_rmse_mm": FIT_TARGET_RMSE_MM}


def tables(data: dict) -> list:
    from jawport.report.tables import table

    rows = [("DART replica (reference)", None, None, None, data["replica_final_gape_mm"], "")]
    for key in ("fit", "thesis_workflow"):
        track = data[key]
        note = f"target < {data['fit_target_rmse_mm']:g} mm" if key == "fit" else "reported beside it"
        rows.append((f"OpenSim port, {track['porting_method']}", track["rmse_3d_mm"], track["rmse_vertical_mm"],
                     track["max_distance_mm"], track["final_gape_mm"], note))
    return [table("passive-stiffness",
                  f"Incisor path vs the replica under the incisor load ({data['times_s'][-1]:g} s)",
                  ("model", "RMSE 3D [mm]", "RMSE vertical [mm]", "max distance [mm]", "final gape [mm]", "note"),
                  rows)]


def plots(data: dict) -> list:
    from jawport.report.plotting import Panel, Series, panel_plot

    times = data["times_s"]
    paths = {"DART replica (Peck)": (data["replica_incisor_mm"], "k-"),
             "OpenSim port, fit": (data["fit"]["incisor_mm"], "b--"),
             "OpenSim port, thesis workflow": (data["thesis_workflow"]["incisor_mm"], "r:")}
    series = tuple(Series(label, times, np.asarray(path)[:, 1] - np.asarray(path)[0, 1], style)
                   for label, (path, style) in paths.items())
    panel = Panel("incisor vertical displacement", series, "time [s]", "vertical (up) [mm]")
    return [panel_plot("plot-passive-stiffness", "Passive stiffness: incisor under the 5 N load", [panel],
                       columns=1, panel_width_in=7.0)]
