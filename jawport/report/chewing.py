"""Section "chewing": the whole jaw-and-hyoid model's replica on ArtiSynth's chewing recordings.

``leftchew/`` and ``hingeopenchew/`` (JawLarynxDemo, :mod:`jawport.validation.chewing_recordings`)
run on the replica of ``jawlarynxdemo`` stepped as ArtiSynth steps it (SymplecticEuler at 0.1 ms),
driven by each recording's own excitation probes, as the sources give the model and as the
recordings show it differed (the lateral pterygoid strengths of ``leftchew/``'s force probe, the
pharyngeal springs at rest at ICP, the boluses crushed at 0.9 of their maximal resistance). Figures: RMSE and maximum
of the incisor, hyoid and condyles against the recording (mm), the bolus-force peak beside the
recorded one, the OpenSim and DART ports of the whole model (as ``jawport convert --artisynth
jawlarynxdemo`` writes it, and in a full report with ``--porting peck-law`` too) against the recording
and the sources' replica, and the
chewing-cycle plots (the incisor envelope in the frontal and sagittal planes,
the hyoid path, the bolus force against time), each beside ArtiSynth's recording. Pictures of the
model itself in the first run there is of :data:`PICTURED_RUNS` (:mod:`jawport.report.model_pictures`):
its meshes and muscle lines at rest, at maximal gape and at mid-chew, and one chewing cycle animated.
Quick reports run the first 0.02 s.
"""

from __future__ import annotations

import functools

import numpy as np

from jawport.report.context import ReportContext
from jawport.report.guard import guarded, is_missing

TITLE = "Chewing: the jaw-and-hyoid model on ArtiSynth's chewing recordings"
TARGET_RMSE_MM = 0.5
TARGET_PORT_RMSE_TO_RECORDING_MM = 1.0  # the ports' goal against the recording (against the replica: 0.5 mm)
TARGET_BOLUS_PEAK = 0.05
QUICK_DURATION_S = 0.02
MARKERS = ("lowerincisor", "hyoidRef", "ltmj", "rtmj")
PICTURED_RUNS = ("leftchew_as_recorded", "leftchew_sources", "hingeopenchew_as_recorded", "hingeopenchew_sources")


def _run_entry(comparison, label: str, quick: bool) -> dict:
    from jawport.report.model_pictures import pictures_entry

    run = comparison.run
    return {"label": label, "recording": comparison.recording, "duration_s": comparison.duration_s,
            "sides_exchanged": comparison.exchange_sides,
            "rmse_mm": {m: comparison.points[m].rmse_mm for m in MARKERS},
            "max_mm": {m: comparison.points[m].max_mm for m in MARKERS},
            "bolus_peak_n": {b: peaks[0] for b, peaks in comparison.bolus_peak_n.items()},
            "recorded_bolus_peak_n": {b: peaks[1] for b, peaks in comparison.bolus_peak_n.items()},
            "times_s": run.times_s, "displacement_mm": {m: run.displacements_mm[m] for m in MARKERS[:2]},
            "bolus_force_n": dict(run.bolus_force_n), "pictures": pictures_entry(run, quick)}


def _recorded(name: str, duration_s: float) -> dict:
    from jawport.porting.artisynth.chewing import read_chewing_recording
    from jawport.validation.chewing_recordings import BOLUS_PROBES, RECORDED_POINTS, chewing_folder

    recording = read_chewing_recording(chewing_folder(name))
    times, _ = recording.series("incisorDisp")
    keep = times <= duration_s + 1e-9
    return {"times_s": times[keep],
            "displacement_mm": {m: recording.values[RECORDED_POINTS[m]][keep] for m in MARKERS[:2]},
            "bolus_force_n": {b: recording.values[stem][: int(keep.sum()), 0] for b, stem in BOLUS_PROBES.items()}}


def compute(context: ReportContext) -> dict:
    from jawport.porting.artisynth.model import read_artisynth_model
    from jawport.validation.chewing_recordings import (
        SIDES_EXCHANGED,
        chewing_comparison,
        recorded_strengths,
        with_crush_force,
        with_springs_at_rest,
        with_strengths,
    )

    model = read_artisynth_model(context.model_folder, artisynth="jawlarynxdemo")
    quick = context.settings.recording_duration_s < 20.0
    duration = QUICK_DURATION_S if quick else None
    strengths = recorded_strengths(model)
    variants = (("sources", model, "replica, the sources' model"),
                ("as_recorded", with_crush_force(with_springs_at_rest(with_strengths(model, strengths))),
                 "replica, as the recordings show the model"))
    runs, recorded = {}, {}
    for name in SIDES_EXCHANGED:
        for key, variant, label in variants:
            context.note(f"jaw-and-hyoid replica on {name}/ ({label})")
            runs[f"{name}_{key}"] = guarded(
                lambda n=name, v=variant, text=label: _run_entry(chewing_comparison(v, n, duration), text, quick))
        entry = next((r for k, r in runs.items() if k.startswith(name) and not is_missing(r)), None)
        recorded[name] = _recorded(name, entry["duration_s"] if entry else QUICK_DURATION_S)
    ports = guarded(_port_entries, context, model, runs, duration)
    return {"model_folder": str(context.model_folder), "target_rmse_mm": TARGET_RMSE_MM,
            "target_port_rmse_to_recording_mm": TARGET_PORT_RMSE_TO_RECORDING_MM,
            "target_bolus_peak": TARGET_BOLUS_PEAK, "recorded_strengths": strengths, "runs": runs, "recorded": recorded,
            "ports": ports, "stepping": "SymplecticEuler at 0.1 ms (ArtiSynth's)"}


def _port_entries(context: ReportContext, model, runs: dict, duration: float | None) -> dict:
    """The whole model converted as ``jawport convert --artisynth jawlarynxdemo`` converts it (and, in a
    full report, with ``--porting peck-law`` too), its ``.osim`` run in OpenSim and its ``.skel`` in DART
    on each recording, against the recording and the sources' replica."""
    from jawport.porting.conversion import WHOLE_MODEL_METHODS

    entries = {}
    for method in WHOLE_MODEL_METHODS if duration is None else WHOLE_MODEL_METHODS[:1]:
        entries.update(_method_port_entries(context, model, runs, duration, method,
                                            method != WHOLE_MODEL_METHODS[0]))
    return entries


def _method_port_entries(context: ReportContext, model, runs: dict, duration: float | None, method: str,
                         named: bool) -> dict:
    """:func:`_port_entries` of one porting method (``named``: its name in the keys and labels)."""
    from jawport.porting.artisynth.chewing import read_chewing_recording
    from jawport.porting.conversion import convert_whole_model
    from jawport.porting.simulation import whole_dart_port
    from jawport.validation.chewing_recordings import SIDES_EXCHANGED, chewing_folder, dart_chewing, opensim_chewing

    conversion = convert_whole_model(model, context.model_folder, context.workdir / f"whole-model-{method}",
                                     {"porting": method})
    dart = functools.cache(lambda: whole_dart_port(conversion.folder))  # built once, for the first run that needs it
    suffix, label_suffix = (f"_{method.replace('-', '_')}", f" ({method})") if named else ("", "")
    ports = {"opensim": ("OpenSim port of the whole model", lambda n, t: opensim_chewing(conversion.osim, model, n, t)),
             "dart": ("DART port of the whole model", lambda n, t: dart_chewing(dart(), model, n, t))}
    entries = {}
    for name in SIDES_EXCHANGED:
        recording = read_chewing_recording(chewing_folder(name))
        replica = runs.get(f"{name}_sources", {"missing": "no replica run"})
        seconds = duration if duration is not None else float(recording.series("incisorDisp")[0][-1])
        for engine, (label, run) in ports.items():
            text = label + label_suffix
            context.note(f"the {text} on {name}/")
            entries[f"{name}_{engine}{suffix}"] = guarded(
                lambda n=name, c=recording, r=replica, t=seconds, go=run, shown=text: _port_entry(go(n, t), shown, n,
                                                                                                 t, c, r))
    return entries


def _port_entry(run, label: str, name: str, duration_s: float, recording, replica: dict) -> dict:
    from jawport.validation.chewing_recordings import RECORDED_POINTS, track_difference

    errors = {m: track_difference(run.times_s, run.displacements_mm[m], *recording.series(stem))
              for m, stem in RECORDED_POINTS.items()}
    versus = {} if is_missing(replica) else {
        m: track_difference(run.times_s, run.displacements_mm[m], np.asarray(replica["times_s"]),
                            np.asarray(replica["displacement_mm"][m])).rmse_mm for m in MARKERS[:2]}
    return {"label": label, "recording": name, "duration_s": duration_s,
            "rmse_mm": {m: e.rmse_mm for m, e in errors.items()}, "max_mm": {m: e.max_mm for m, e in errors.items()},
            "versus_replica_rmse_mm": versus, "times_s": run.times_s,
            "displacement_mm": {m: run.displacements_mm[m] for m in MARKERS[:2]}}


def tables(data: dict) -> list:
    from jawport.report.tables import table

    rows = []
    for key, entry in data["runs"].items():
        if is_missing(entry):
            rows.append((key, None, None, None, None, None, None, entry["missing"]))
            continue
        rmse, largest = entry["rmse_mm"], entry["max_mm"]
        peaks = entry["bolus_peak_n"]
        bolus = ", ".join(f"{b} {peaks[b]:.1f} N (recorded {entry['recorded_bolus_peak_n'][b]:.1f} N)"
                          for b in peaks)
        rows.append((f"{entry['recording']}/: {entry['label']}", rmse["lowerincisor"], largest["lowerincisor"],
                     rmse["hyoidRef"], largest["hyoidRef"], rmse["ltmj"], rmse["rtmj"], bolus))
    columns = ("run", "incisor RMSE [mm]", "incisor max [mm]", "hyoid RMSE [mm]", "hyoid max [mm]",
               "left condyle RMSE [mm]", "right condyle RMSE [mm]", "bolus-force peak")
    return [table("chewing", "The replica of jawlarynxdemo (ArtiSynth's stepping) against the chewing recordings",
                  columns, rows), *_port_tables(data)]


def _port_tables(data: dict) -> list:
    from jawport.report.tables import number_text, table

    ports = data.get("ports", {})
    if is_missing(ports):
        return [table("chewing-ports", "The OpenSim and DART ports of the whole model on the chewing recordings",
                      ("missing",),
                      [(ports["missing"],)])]
    rows = []
    for key, entry in ports.items():
        if is_missing(entry):
            rows.append((key, None, None, None, None, None, None, None, None, entry["missing"]))
            continue
        rmse, largest, versus = entry["rmse_mm"], entry["max_mm"], entry["versus_replica_rmse_mm"]
        rows.append((f"{entry['recording']}/, {entry['label']} ({entry['duration_s']:.3f} s)", rmse["lowerincisor"],
                     largest["lowerincisor"], versus.get("lowerincisor"), rmse["hyoidRef"], largest["hyoidRef"],
                     versus.get("hyoidRef"), rmse["ltmj"], rmse["rtmj"], ""))
    columns = ("recording and port", "incisor RMSE vs recording [mm]", "incisor max vs recording [mm]",
               "incisor RMSE vs replica [mm]", "hyoid RMSE vs recording [mm]", "hyoid max vs recording [mm]",
               "hyoid RMSE vs replica [mm]", "left condyle RMSE [mm]", "right condyle RMSE [mm]", "note")
    goals = (number_text(data["target_port_rmse_to_recording_mm"]), number_text(data["target_rmse_mm"]))
    return [table("chewing-ports", "The OpenSim and DART ports of the whole model (jawport convert --artisynth "
                  "jawlarynxdemo) "
                  f"on the chewing recordings: against the recording (goal {goals[0]} mm) and the sources' replica "
                  f"(goal {goals[1]} mm)", columns, rows)]


def plots(data: dict) -> list:
    from jawport.report.plotting import Panel, Series, panel_plot

    figures = []
    ports = data.get("ports", {})
    entries = {**data["runs"], **({} if is_missing(ports) else ports)}
    for name, recorded in data["recorded"].items():
        runs = [entry for key, entry in entries.items() if key.startswith(name) and not is_missing(entry)]
        styles = ("b-", "g--", "r-.")
        panels = []
        for title, marker, (i, j), labels in (
                ("incisor, frontal plane", "lowerincisor", (0, 2), ("left [mm]", "up [mm]")),
                ("incisor, sagittal plane", "lowerincisor", (1, 2), ("posterior [mm]", "up [mm]")),
                ("hyoid path, sagittal plane", "hyoidRef", (1, 2), ("posterior [mm]", "up [mm]"))):
            path = np.asarray(recorded["displacement_mm"][marker])
            series = [Series("ArtiSynth recording", path[:, i], path[:, j], "k-")]
            for entry, style in zip(runs, styles):
                mine = np.asarray(entry["displacement_mm"][marker])
                series.append(Series(entry["label"], mine[:, i], mine[:, j], style))
            panels.append(Panel(title, tuple(series), *labels))
        series = [Series("ArtiSynth recording", recorded["times_s"], recorded["bolus_force_n"]["rightbolus"], "k-")]
        series += [Series(entry["label"], entry["times_s"], entry["bolus_force_n"].get("rightbolus", []), style)
                   for entry, style in zip(runs, styles) if "bolus_force_n" in entry]
        panels.append(Panel("bolus force (rightbolus)", tuple(series), "time [s]", "force [N]"))
        figures.append(panel_plot(f"plot-chewing-{name}", f"The chewing cycle of {name}/: replica and recording",
                                  panels, columns=4))
    return figures + _model_pictures(data)


def _model_pictures(data: dict) -> list:
    """The model's pictures in the first run of :data:`PICTURED_RUNS` that is there."""
    from pathlib import Path

    from jawport.porting.artisynth.model import read_artisynth_model
    from jawport.report.model_pictures import pictures_plots

    key = next((k for k in PICTURED_RUNS if k in data["runs"] and not is_missing(data["runs"][k])), None)
    if key is None:
        return []
    model = read_artisynth_model(Path(data["model_folder"]), artisynth="jawlarynxdemo")
    entry = data["runs"][key]
    return pictures_plots(model, entry["pictures"], entry["recording"])
