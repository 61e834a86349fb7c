"""Section "inverse dynamics on OpenSim models": the thesis's handle on Arm26, the QP beside
OpenSim's own Static Optimization and CMC, and the jaw QP beside ArtiSynth's own inverse run.

Every figure is computed here by the capabilities the tests check:
:mod:`jawport.inverse.studies.handle` (both handle scenarios of the catalogue and the muscles'
static strength), :mod:`jawport.validation.opensim_inverse` (SO and CMC run live) and
:mod:`jawport.validation.artisynth_inverse` (ArtiSynth's recorded inverse run).
"""

from __future__ import annotations

import warnings
from dataclasses import asdict

import numpy as np

from jawport.report.context import ReportContext
from jawport.report.guard import guarded, is_missing

TITLE = "Inverse dynamics on OpenSim models (Arm26) and ArtiSynth's inverse run"
POSE_FORCES_N = (1.0, 5.0, 10.0)
PLOT_POINTS = 200


def _thin(times, columns: dict) -> dict:
    stride = max(1, len(times) // PLOT_POINTS)
    return {"times_s": np.asarray(times)[::stride], **{k: np.asarray(v)[::stride] for k, v in columns.items()}}


def _quiet(run, *args):
    from jawport.inverse.controller import InverseWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)
        return run(*args)


def handle_case(context: ReportContext, name: str) -> dict:
    from jawport.inverse.opensim.run import run_opensim_inverse
    from jawport.inverse.studies.handle import (
        RAMP_N_PER_S,
        applied_force_n,
        arm_points,
        handle_limits,
        handle_scenario,
    )

    result = _quiet(run_opensim_inverse, handle_scenario(name, step_s=context.settings.inverse_step_s))
    limits = handle_limits(name, result)
    goal = RAMP_N_PER_S * result.times_s
    rows = [int(np.argmin(np.abs(goal - f))) for f in POSE_FORCES_N] + [len(goal) - 1]
    poses = arm_points(result.coordinates[rows])
    applied, error_mm = applied_force_n(name, result.times_s, result), 1e3 * result.station_error_m()
    return {"limits": asdict(limits), "step_s": context.settings.inverse_step_s,
            "pose_labels": [f"{'end: ' if k == rows[-1] else ''}{applied[k]:.1f} N, hand {error_mm[k]:.2g} mm off"
                            for k in rows],
            "poses_m": poses,
            "series": _thin(result.times_s, {"force_n": applied_force_n(name, result.times_s, result), "goal_n": goal,
                                             "hand_error_mm": 1e3 * result.station_error_m(),
                                             **{m: result.activation(m) for m in result.muscle_names}}),
            "muscles": list(result.muscle_names)}


def handle_study(context: ReportContext) -> dict:
    from jawport.inverse.studies.handle import HANDLE_SCENARIOS, THESIS, largest_static_pull_n

    context.note("handle")
    found = {name: guarded(handle_case, context, name) for name in HANDLE_SCENARIOS}
    found["static_strength"] = guarded(lambda: asdict(largest_static_pull_n(context.settings.inverse_step_s)))
    found["thesis"] = dict(THESIS)
    return found


def static_optimization_study(context: ReportContext) -> dict:
    from jawport.validation.opensim_inverse import compare_with_static_optimization

    context.note("static optimization")
    found = compare_with_static_optimization()
    largest, when, muscle = found.worst()
    return {"frames": int(found.times_s.size), "largest_difference": largest, "at_time_s": when, "muscle": muscle,
            "mean_difference": float(np.mean(found.differences)), "frames_over_0_01": found.frames_over(0.01),
            "per_muscle_largest_difference": dict(zip(found.muscle_names, found.differences.max(axis=0))),
            "so_peak": dict(zip(found.muscle_names, found.so_activations.max(axis=0))),
            "qp_peak": dict(zip(found.muscle_names, found.qp_activations.max(axis=0))),
            "so_wall_per_frame_ms": 1e3 * found.so_wall_s / found.times_s.size,
            "qp_wall_per_frame_ms": 1e3 * found.qp_wall_s / found.times_s.size,
            "series": _thin(found.times_s, _named_columns("so", found.muscle_names, found.so_activations)
                            | _named_columns("qp", found.muscle_names, found.qp_activations))}


def _named_columns(prefix: str, names, values: np.ndarray) -> dict:
    return {f"{prefix} {name}": values[:, k] for k, name in enumerate(names)}


def tracking_study(context: ReportContext) -> dict:
    from jawport.validation.opensim_inverse import compare_tracking_with_cmc

    context.note("CMC")
    found = compare_tracking_with_cmc(context.settings.cmc_end_s)
    return {"window_s": [found.start_s, found.end_s],
            "qp": {n: asdict(v) for n, v in found.qp.items()}, "cmc": {n: asdict(v) for n, v in found.cmc.items()},
            "qp_peak_activations": found.qp_peak_activations, "cmc_peak_activations": found.cmc_peak_activations,
            "qp_wall_per_step_ms": 1e3 * found.qp_wall_s / found.qp_steps,
            "cmc_wall_per_window_ms": 1e3 * found.cmc_wall_s / found.cmc_windows,
            "qp_series": _thin(found.qp_series["times_s"], _errors(found.qp_series) | found.qp_series["activations"]),
            "cmc_series": _thin(found.cmc_series["times_s"], found.cmc_series["activations"]),
            "cmc_errors": _thin(found.cmc_series["error_times_s"], _errors(found.cmc_series))}


def _errors(series: dict) -> dict:
    return {f"error {name}": error for name, error in series["errors_deg"].items()}


def artisynth_study(context: ReportContext) -> dict:
    from jawport.validation.artisynth_inverse import compare_with_artisynth_inverse

    context.note("ArtiSynth inverse")
    found = compare_with_artisynth_inverse(context.model).summary()
    plants = context.settings.closed_loop_plants
    if plants:
        found["closed_loop"] = closed_loop_study(context, plants)
        for name, figures in found["closed_loop"].items():
            found["figures"][f"closed loop on the {name} plant: incisor off its target RMS / max [mm]; net "
                             "excitation RMS difference; the six opening exciters' RMS difference"] = (
                f"{figures['qp_error_rms_mm']:.4f} / {figures['qp_error_max_mm']:.4f}; "
                f"{figures['net_difference_rms']:.4f}; {figures['opening_exciters_rms_difference']:.4f}")
    return found


def closed_loop_study(context: ReportContext, plants) -> dict:
    """The QP in closed loop on each plant of the jawdemo fit conversion (made in the workdir)."""
    from jawport.inverse.plants.catalogue import default_conversion, opened_plant
    from jawport.validation.artisynth_inverse import compare_with_artisynth_inverse

    folder = default_conversion(context.workdir / "closed-loop-port")
    found = {}
    for name in plants:
        context.note(f"ArtiSynth inverse, closed loop on {name}")
        with opened_plant(name, folder) as plant:
            found[name] = compare_with_artisynth_inverse(context.model, plant=plant).closed_loop_figures()
    return found


def compute(context: ReportContext) -> dict:
    return {"handle": guarded(handle_study, context),
            "static_optimization": guarded(static_optimization_study, context),
            "tracking": guarded(tracking_study, context),
            "artisynth_inverse": guarded(artisynth_study, context),
            **({"beside_moco": guarded(moco_study, context)} if context.settings.moco_beside_qp else {})}


def moco_study(context: ReportContext) -> dict:
    """Inverse beside Moco: MocoInverse on the jawdemo DeGroote port beside the QP's closed loop
    on the Millard OpenSim port, on ArtiSynth's inverse target (:mod:`jawport.validation.jaw_moco`)."""
    from jawport.inverse.plants.catalogue import default_conversion
    from jawport.validation.jaw_moco import compare_jaw_with_moco

    context.note("inverse beside Moco")
    millard = context.workdir / "closed-loop-port"
    if not millard.is_dir():
        default_conversion(millard)
    degroote = default_conversion(context.workdir / "moco-port", "degroote")
    found = compare_jaw_with_moco(context.model, degroote / "hannam2008.osim", millard, context.workdir)
    figures = found.figures()
    left = [k for k, name in enumerate(found.muscle_names) if name.startswith("l")]
    return {"figures": {k: v for k, v in figures.items() if k != "peaks_qp_moco"},
            "peaks_qp_moco": figures["peaks_qp_moco"],
            "series": {"times_s": found.times_s,
                       **{f"qp {found.muscle_names[k]}": found.qp_excitations[:, k] for k in left},
                       **{f"moco {found.muscle_names[k]}": found.moco_inverse_activations[:, k] for k in left}},
            "plotted_muscles": [found.muscle_names[k] for k in left]}


# ------------------------------------------------------------------ tables

def _handle_table(handle: dict):
    from jawport.report.tables import table

    force, external = handle["handle-force-target"], handle["handle-external-force"]
    thesis = handle["thesis"]

    def limit(case, key, template="{:.2f}"):
        if is_missing(case):
            return "missing"
        value = case["limits"][key]
        return "never" if value is None else template.format(value)

    strength = handle["static_strength"]
    rows = [
        ("force on the handle at the 10 N goal [N]", limit(force, "force_at_10n", "{:.4f}"), "10 (applied)",
         thesis["force_target_reached_n"]),
        ("hand off its goal at 10 N [mm]", limit(force, "hand_error_at_10n_mm", "{:.2e}"),
         limit(external, "hand_error_at_10n_mm", "{:.3f}"), "-"),
        ("works (force within 2 %, hand within 1 mm) up to [N]", limit(force, "working_up_to_n"),
         limit(external, "working_up_to_n"), "force target beyond 10 N"),
        ("hand leaves its goal by more than 1 mm at [N]", limit(force, "hand_over_1mm_at_n"),
         limit(external, "hand_over_1mm_at_n"), "-"),
        ("hand leaves its goal by more than 10 mm at [N]", limit(force, "hand_over_10mm_at_n"),
         limit(external, "hand_over_10mm_at_n"), f"external force: folds at {thesis['external_force_fold_n']} N"),
        ("largest force on the hand [N]", limit(force, "largest_force_n"), limit(external, "largest_force_n"), "-"),
        ("static strength at the pose (LP) [N]",
         "missing" if is_missing(strength) else f"{strength['force_n']:.2f}", "(same)", "-"),
    ]
    return table("opensim-inverse-handle", "Handle on Arm26 (thesis ch. 3, fig. 17): reaction-force target "
                 "beside the same load as an external force; thesis activations: " + thesis["activations"],
                 ("figure", "force target", "external force", "thesis"), rows)


def _activation_table(handle: dict):
    from jawport.report.tables import table

    force, external = handle["handle-force-target"], handle["handle-external-force"]
    if is_missing(force) or is_missing(external):
        return None
    muscles = force["muscles"]
    return table("opensim-inverse-handle-activations", "Handle: activations at 10 N",
                 ("muscle", "force target", "external force"),
                 [(m, force["limits"]["activations_at_10n"][m], external["limits"]["activations_at_10n"][m])
                  for m in muscles])


def _so_table(so: dict):
    from jawport.report.tables import table

    rows = [(m, so["so_peak"][m], so["qp_peak"][m], so["per_muscle_largest_difference"][m]) for m in so["so_peak"]]
    caption = (f"QP (prescribed motion) beside OpenSim's StaticOptimization, {so['frames']} frames: largest "
               f"|a_QP - a_SO| {so['largest_difference']:.4f} ({so['muscle']}, t = {so['at_time_s']:.3f} s), "
               f"frames over 0.01: {so['frames_over_0_01']}")
    return table("opensim-inverse-so", caption, ("muscle", "SO peak", "QP peak", "largest |difference|"), rows)


def _tracking_table(tracking: dict):
    from jawport.report.tables import table

    rows = [(n, tracking["qp"][n]["rms_deg"], tracking["cmc"][n]["rms_deg"], tracking["qp"][n]["max_deg"],
             tracking["cmc"][n]["max_deg"], tracking["qp"][n]["rms_deg_vs_file"], tracking["cmc"][n]["rms_deg_vs_file"])
            for n in tracking["qp"]]
    start, end = tracking["window_s"]
    return table("opensim-inverse-tracking", f"Tracking the CMC tutorial's elbow flexion, {start:.2f}-{end:.2f} s "
                 "(deg; against the 6 Hz filtered motion both track, and against the motion file)",
                 ("coordinate", "QP RMS", "CMC RMS", "QP max", "CMC max", "QP RMS vs file", "CMC RMS vs file"), rows)


def _timing_table(data: dict):
    from jawport.report.tables import table

    so, tracking = data["static_optimization"], data["tracking"]
    rows = []
    if not is_missing(so):
        rows += [("OpenSim StaticOptimization, per frame (whole run / frames)", so["so_wall_per_frame_ms"]),
                 ("QP, prescribed motion, per frame (set-up included)", so["qp_wall_per_frame_ms"])]
    if not is_missing(tracking):
        rows += [("QP tracking with OpenSim simulating, per step", tracking["qp_wall_per_step_ms"]),
                 ("OpenSim CMC, per 10 ms window", tracking["cmc_wall_per_window_ms"])]
    return table("opensim-inverse-timing", "Wall times in this report's run [ms] (benchmarks/opensim_inverse.py "
                 "measures the per-frame costs without set-up)", ("what", "ms"), rows)


def _artisynth_table(artisynth: dict):
    from jawport.report.tables import table

    rows = [(k, v) for k, v in artisynth["figures"].items()]
    return table("opensim-inverse-artisynth", "The jaw QP on ArtiSynth's inverse target beside ArtiSynth's own run "
                 f"({artisynth['description']})", ("figure", "value"), rows)


def tables(data: dict) -> list:
    found = []
    handle = data["handle"]
    if not is_missing(handle):
        found.append(_handle_table(handle))
        activations = _activation_table(handle)
        if activations is not None:
            found.append(activations)
    if not is_missing(data["static_optimization"]):
        found.append(_so_table(data["static_optimization"]))
    if not is_missing(data["tracking"]):
        found.append(_tracking_table(data["tracking"]))
    found.append(_timing_table(data))
    if not is_missing(data["artisynth_inverse"]):
        found.append(_artisynth_table(data["artisynth_inverse"]))
    if "beside_moco" in data and not is_missing(data["beside_moco"]):  # (not computed in --quick)
        found.append(_moco_table(data["beside_moco"]))
    return found


def _moco_table(moco: dict):
    from jawport.report.tables import table

    figures = moco["figures"]
    rows = [("incisor off the target, closed-loop QP, RMS [mm]", f"{figures['qp_error_rms_mm']:.4f}"),
            ("MocoInverse: the coordinates prescribed (incisor on the target)", "0"),
            ("per-muscle activation, QP - MocoInverse, RMS", f"{figures['qp_vs_moco_inverse_rms']:.4f}"),
            ("wall time: MocoInverse / closed-loop QP (OpenSim's integration included) [s]",
             f"{figures['wall_s']['moco_inverse']:.1f} / {figures['wall_s']['qp_closed_loop']:.1f}")]
    rows += [(f"{name} peak: QP / MocoInverse", f"{qp:.4f} / {moco_peak:.4f}")
             for name, (qp, moco_peak) in moco["peaks_qp_moco"].items() if name.startswith("l")]
    return table("inverse-beside-moco", "Inverse beside Moco (ArtiSynth's inverse target)", ("figure", "value"), rows)


# ------------------------------------------------------------------ plots

def _poses_plot(handle: dict):
    """Thesis fig. 17: the arm (shoulder, elbow, hand; sagittal plane) at 1, 5 and 10 N and where
    each version stops, the force-target version above, the external-force version below."""
    from matplotlib.figure import Figure

    cases = [(n, handle[n]) for n in ("handle-force-target", "handle-external-force") if not is_missing(handle[n])]
    columns = len(cases[0][1]["pose_labels"])
    figure = Figure(figsize=(2.6 * columns, 2.8 * len(cases) + 0.4), dpi=90, layout="constrained")
    axes = figure.subplots(len(cases), columns, squeeze=False)
    for row, (name, case) in enumerate(cases):
        start = np.asarray(case["poses_m"][0])
        for column, (label, pose) in enumerate(zip(case["pose_labels"], case["poses_m"])):
            axis = axes[row, column]
            pose = np.asarray(pose)
            axis.plot(start[:, 0], start[:, 1], color="0.8", linewidth=3)
            axis.plot(pose[:, 0], pose[:, 1], "o-", color="C0" if row == 0 else "C3", linewidth=2)
            if name == "handle-force-target":
                axis.axvline(start[2, 0], color="k", linestyle=":", linewidth=1)
            axis.set_aspect("equal")
            axis.set_xlim(-0.1, 0.35)
            axis.set_ylim(0.4, 0.85)
            axis.set_title(f"{name.replace('handle-', '')}: {label}", fontsize=8)
            axis.tick_params(labelsize=6)
    figure.suptitle("Arm26 holding the handle (x forward, y up, m); grey: initial pose; dotted: the handle's plane",
                    fontsize=9)
    from jawport.report.plotting import figure_plot

    return figure_plot("plot-opensim-inverse-poses", "Handle: arm poses (thesis fig. 17)", figure)


def _handle_series_plot(handle: dict):
    from jawport.report.plotting import Panel, Series, panel_plot

    panels = []
    for name in ("handle-force-target", "handle-external-force"):
        case = handle[name]
        if is_missing(case):
            continue
        s = case["series"]
        panels.append(Panel(f"{name}: force on the hand", (Series("force", s["times_s"], s["force_n"]),
                                                           Series("goal / load", s["times_s"], s["goal_n"], "k:")),
                            "time [s]", "force [N]"))
        panels.append(Panel(f"{name}: hand off its goal", (Series("hand error", s["times_s"], s["hand_error_mm"]),),
                            "time [s]", "mm", log_y=True))
        panels.append(Panel(f"{name}: activations", tuple(Series(m, s["times_s"], s[m]) for m in case["muscles"]),
                            "time [s]", "activation"))
    return panel_plot("plot-opensim-inverse-handle", "Handle: force, hand error and activations", panels,
                      columns=3, panel_width_in=4.2)


def _so_plot(so: dict):
    from jawport.report.plotting import Panel, Series, panel_plot

    s = so["series"]
    muscles = list(so["so_peak"])
    panels = [Panel(m, (Series("OpenSim SO", s["times_s"], s[f"so {m}"]),
                        Series("QP", s["times_s"], s[f"qp {m}"], "--")), "time [s]", "activation") for m in muscles]
    return panel_plot("plot-opensim-inverse-so", "Activations: OpenSim's Static Optimization and the QP (same problem)",
                      panels, columns=3, panel_width_in=3.6)


def _tracking_plot(tracking: dict):
    from jawport.report.plotting import Panel, Series, panel_plot

    qp, cmc, errors = tracking["qp_series"], tracking["cmc_series"], tracking["cmc_errors"]
    coordinates = list(tracking["qp"])
    panels = [Panel(f"{n}: actual - desired", (Series("QP", qp["times_s"], qp[f"error {n}"]),
                                                Series("CMC", errors["times_s"], errors[f"error {n}"], "--")),
                    "time [s]", "deg") for n in coordinates]
    muscles = [k for k in cmc if k != "times_s"]
    panels += [Panel(m, (Series("QP", qp["times_s"], qp[m]), Series("CMC", cmc["times_s"], cmc[m], "--")),
                     "time [s]", "activation") for m in muscles]
    return panel_plot("plot-opensim-inverse-tracking", "Tracking the tutorial motion: the QP (OpenSim simulating) "
                      "and OpenSim's CMC", panels, columns=4, panel_width_in=3.4)


def _artisynth_plot(artisynth: dict):
    from jawport.report.plotting import Panel, Series, panel_plot

    s = artisynth["series"]
    panels = [Panel("incisor: tracked - target", (Series("jawport QP", s["times_s"], s["qp_error_mm"]),
                                                   Series("ArtiSynth", s["times_s"], s["artisynth_error_mm"], "--")),
                    "time [s]", "mm")]
    panels += [Panel(name, (Series("jawport QP", s["times_s"], s[f"qp {name}"]),
                            Series("ArtiSynth", s["times_s"], s[f"artisynth {name}"], "--")), "time [s]", "excitation")
               for name in artisynth["plotted_exciters"]]
    return panel_plot("plot-opensim-inverse-artisynth", "The jaw QP beside ArtiSynth's inverse run: incisor error "
                      "and exciter excitations", panels, columns=4, panel_width_in=3.4)


def plots(data: dict) -> list:
    found = []
    handle = data["handle"]
    cases = () if is_missing(handle) else (handle["handle-force-target"], handle["handle-external-force"])
    if any(not is_missing(case) for case in cases):
        found += [_poses_plot(handle), _handle_series_plot(handle)]
    if not is_missing(data["static_optimization"]):
        found.append(_so_plot(data["static_optimization"]))
    if not is_missing(data["tracking"]):
        found.append(_tracking_plot(data["tracking"]))
    if not is_missing(data["artisynth_inverse"]):
        found.append(_artisynth_plot(data["artisynth_inverse"]))
    if "beside_moco" in data and not is_missing(data["beside_moco"]):  # (not computed in --quick)
        found.append(_moco_plot(data["beside_moco"]))
    return found


def _moco_plot(moco: dict):
    from jawport.report.plotting import Panel, Series, panel_plot

    s = moco["series"]
    panels = [Panel(name, (Series("QP, closed loop (net excitation)", s["times_s"], s[f"qp {name}"]),
                           Series("MocoInverse (activation)", s["times_s"], s[f"moco {name}"], "--")),
                    "time [s]", "activation") for name in moco["plotted_muscles"]]
    return panel_plot("plot-inverse-beside-moco", "Inverse beside Moco: the jaw's muscles on ArtiSynth's inverse "
                      "target, MocoInverse (DeGroote port) and the closed-loop QP (Millard OpenSim port)", panels,
                      columns=4, panel_width_in=3.4)
