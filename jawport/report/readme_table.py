"""The README's results table, generated from ``report.json`` (the report is its only source).

The table goes between the marker comments ``<!-- results:start -->`` and
``<!-- results:end -->``; everything outside them is kept byte for byte.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import MappingProxyType
from typing import Any

from jawport.ground.errors import ConversionError

START_MARKER = "<!-- results:start -->"
END_MARKER = "<!-- results:end -->"
ENGINE_LABELS = MappingProxyType({
    "dart_replica": "DART replica", "opensim_port": "OpenSim port", "opensim_fit_port": "OpenSim fit port",
    "dart_port": "DART port", "mujoco_port": "MuJoCo port", "fmu": "FMU"})


def read_report(path: Path) -> dict:
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConversionError("report.json not found (run `jawport report` first)", path) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ConversionError(f"not a readable report.json ({error})", path) from None


def _get(data, *path: str) -> tuple[Any, str | None]:
    """The value at ``path``, or the reason it is missing, as ("missing", reason)."""
    for key in path:
        if isinstance(data, dict) and "missing" in data:
            return None, data["missing"]
        if not isinstance(data, dict) or key not in data:
            return None, f"no {'.'.join(path)} in report.json"
        data = data[key]
    if isinstance(data, dict) and "missing" in data:
        return None, data["missing"]
    return data, None


def _cell(value, reason, template: str = "{:.2f}") -> str:
    if reason is not None:
        short = reason if len(reason) <= 70 else reason[:67] + "..."
        return f"missing: {short}".replace("|", "/")
    return template.format(value) if isinstance(value, (int, float)) else str(value)


def appendix_rows(sections: dict) -> list[tuple[str, str, str]]:
    rows, reason = _get(sections, "appendix_a", "muscles")
    if reason is not None:
        return [("Appendix A (rest length, slack, OFL)", _cell(None, reason), "Appendix A")]
    rest = max(abs(r["rest_length_mm"] - r["thesis_rest_length_mm"]) for r in rows)
    worst = max(abs(r["ofl_difference_percent"]) for r in rows)
    abbrevs = {r["muscle"][1:] for r in rows}
    within = {a for a in abbrevs if all(abs(r["ofl_difference_percent"]) <= 3.0 for r in rows if r["muscle"][1:] == a)}
    found = [("rest length vs Appendix A, largest difference", f"{rest:.4f} mm", "0.001 mm"),
             ("OFL, thesis workflow, within 3 % of Appendix A (both sides)", f"{len(within)} of {len(abbrevs)} "
              f"muscles (worst {worst:.1f} %)", "at least 10 of 12 muscles")]
    fits = [abs(r["fit_ofl_difference_percent"]) for r in rows if r.get("fit_ofl_difference_percent") is not None]
    if fits:
        found.append(("OFL, force-length fit, largest difference from Appendix A", f"{max(fits):.1f} %", "-"))
    return found


def force_length_rows(sections: dict) -> list[tuple[str, str, str]]:
    medians, reason = _get(sections, "force_length", "median_rms_fraction")
    if reason is not None:
        return [("force-length RMS error / max force (median)", _cell(None, reason), "-")]
    return [("force-length RMS error / max force, median: thesis workflow / fit",
             f"{100 * medians['thesis_workflow']:.2f} % / {100 * medians['fit']:.2f} %", "-")]


def geometry_rows(sections: dict) -> list[tuple[str, str, str]]:
    found = []
    for engine, label in (("opensim", "OpenSim"), ("dart", "DART"), ("mujoco", "MuJoCo")):
        table, reason = _get(sections, "muscle_geometry", "differences_vs_neutral", engine)
        if reason is None and not table:
            table, reason = None, "no figures"
        if reason is not None:
            _, engine_reason = _get(sections, "muscle_geometry", "engines", engine)
            found.append((f"{label} moment arm vs neutral model, worst muscle RMS",
                          _cell(None, engine_reason or reason), "< 0.1 mm"))
            continue
        worst = max(v["moment_arm_mm_rms_diff"] for v in table.values() if "missing" not in v)
        found.append((f"{label} moment arm vs neutral model, worst muscle RMS", f"{worst:.2e} mm", "< 0.1 mm"))
    return found


def forward_rows(sections: dict) -> list[tuple[str, str, str]]:
    forward, reason = _get(sections, "forward")
    if reason is not None:
        return [("forward simulations", _cell(None, reason), "-")]
    found = []
    references = {"passive_opening": "(not yet at rest)", "maximal_opening":
                  "thesis OpenSim port 44.6 mm, ArtiSynth 38 mm, literature 50 mm"}
    for scenario, reference in references.items():
        figures = forward[scenario]
        parts = [f"{ENGINE_LABELS[e]} {_cell(*_get(figures, 'runs', e, 'final_gape_mm'), '{:.1f} mm')}"
                 for e in ENGINE_LABELS]
        found.append((f"{scenario.replace('_', ' ')} gape at {figures['duration_s']:g} s", "; ".join(parts), reference))
    rest, reason = _get(forward, "passive_opening_at_rest")
    if reason is None:
        replica, port = rest["dart_replica"], rest["fmu_same_time"]
        port_text = _cell(*_get(port, "gape_mm"), "{:.1f} mm")
        implied_text = _cell(*_get(rest, "appendix_a_pose", "gape_mm"), "{:.1f} mm")
        found.append(("passive opening gape at rest", f"DART replica {replica['gape_mm']:.1f} mm (rest after "
                      f"{replica['rest_time_s']:g} s); pose of Appendix A's passive lengths {implied_text}; "
                      f"port (FMU, same time) {port_text}", "thesis OpenSim port 11.3 mm"))
    for scenario in ("passive_opening", "maximal_opening"):
        parts = [f"{ENGINE_LABELS[e]} "
                 f"{_cell(*_get(forward, scenario, 'versus_dart_replica', e, 'incisor_rmse_mm'), '{:.2f} mm')}"
                 for e in ("opensim_port", "opensim_fit_port")]
        found.append((f"{scenario.replace('_', ' ')}: OpenSim ports vs DART replica incisor RMSE",
                      "; ".join(parts), "-"))
    for scenario in ("passive_opening", "maximal_opening"):
        value, reason = _get(forward, scenario, "opensim_port_vs_dart_port", "incisor_rmse_mm")
        found.append((f"{scenario.replace('_', ' ')}: OpenSim port vs DART port incisor RMSE",
                      _cell(value, reason, "{:.2e} mm"), "< 0.5 mm"))
    for scenario in ("passive_opening", "maximal_opening"):
        value, reason = _get(forward, scenario, "versus_dart_port", "mujoco_port", "incisor_rmse_mm")
        found.append((f"{scenario.replace('_', ' ')}: MuJoCo port vs DART port incisor RMSE",
                      _cell(value, reason, "{:.3f} mm"), "< 0.5 mm"))
    value, reason = _get(forward, "maximal_opening", "versus_dart_port", "fmu", "incisor_rmse_mm")
    found.append(("maximal opening: FMU vs DART port incisor RMSE", _cell(value, reason, "{:.2e} mm"), "< 0.2 mm"))
    lateral = forward["lateral_excursion"]
    labels = {**ENGINE_LABELS, "opensim_port": "OpenSim saloon-door port", "dart_port": "DART saloon-door port",
              "fmu": "FMU saloon-door port"}
    labels.pop("opensim_fit_port")
    labels.pop("mujoco_port")
    parts = [f"{labels[e]} {_cell(*_get(lateral, 'runs', e, 'final_lateral_mm'), '{:.1f} mm')}" for e in labels]
    found.append((f"lateral excursion (rip, rsp) to the left at {lateral['duration_s']:g} s", "; ".join(parts),
                  "at least 5 mm"))
    return found


def stiffness_rows(sections: dict) -> list[tuple[str, str, str]]:
    fit, reason = _get(sections, "passive_stiffness", "fit", "rmse_3d_mm")
    thesis, _ = _get(sections, "passive_stiffness", "thesis_workflow", "rmse_3d_mm")
    value = None if reason else f"fit {fit:.2f} mm / thesis workflow {thesis:.2f} mm"
    return [("passive stiffness (5 N incisor load, 10 s): OpenSim port vs DART replica incisor RMSE",
             _cell(value, reason), "fit < 2 mm; thesis workflow beside it")]


def bite_rows(sections: dict) -> list[tuple[str, str, str]]:
    engines, reason = _get(sections, "maximal_bite", "engines")
    if reason is not None:
        return [("maximal bite force per side (all closers at 1)", _cell(None, reason), "-")]
    rows = _bite_rows(sections["maximal_bite"], "")
    for method, found in sections["maximal_bite"].get("ported_by", {}).items():
        rows += _bite_rows(found, f", ported by {method}")
    return rows


def _bite_rows(found: dict, how: str) -> list[tuple[str, str, str]]:
    engines = found["engines"]
    bite = "; ".join(f"{name} {e['bite_n'][0]:.1f} N" for name, e in engines.items() if e["bite_n"] is not None)
    tmj = "; ".join(f"{name} {e['tmj_n'][0]:.1f} N" for name, e in engines.items())
    spread, ports = found["bite_spread"], ", ".join(found["spread_engines"])
    return [(f"maximal bite force per side (all closers at 1){how}", f"{bite} (spread of {ports} {100 * spread:.2f} %)",
             "spread within 2 %; none in Hannam et al. 2008 or the thesis"),
            (f"TMJ load per side in the maximal bite{how}", tmj, "-")]


def chewing_rows(sections: dict) -> list[tuple[str, str, str]]:
    """The whole model on ArtiSynth's chewing recordings: the replica as the recordings show the model,
    and each port (OpenSim, DART) against the recording and the sources' replica (incisor / hyoid RMSE)."""
    label = "chewing recordings (incisor / hyoid RMSE)"
    runs, reason = _get(sections, "chewing", "runs")
    if reason is not None:
        return [(label, _cell(None, reason), "-")]
    replica = "; ".join(f"{r['recording']}/ {r['rmse_mm']['lowerincisor']:.2f} / {r['rmse_mm']['hyoidRef']:.2f} mm"
                        for key, r in runs.items() if key.endswith("_as_recorded") and "missing" not in r)
    rows = [(f"{label}: replica as the recordings show the model, vs the recording", replica or "-", "0.5 mm")]
    ports, reason = _get(sections, "chewing", "ports")
    if reason is not None:
        return [*rows, (f"{label}: the ports of the whole model", _cell(None, reason), "-")]
    entries = [e for e in ports.values() if "missing" not in e]
    for port in dict.fromkeys(e["label"] for e in entries):
        mine = [e for e in entries if e["label"] == port]
        rows.append((f"{label}: {port}, vs the recording",
                     "; ".join(f"{e['recording']}/ {e['rmse_mm']['lowerincisor']:.2f} / "
                               f"{e['rmse_mm']['hyoidRef']:.2f} mm" for e in mine), "1.0 mm"))
        rows.append((f"{label}: {port}, vs the sources' replica",
                     "; ".join(f"{e['recording']}/ {e['versus_replica_rmse_mm']['lowerincisor']:.2f} / "
                               f"{e['versus_replica_rmse_mm']['hyoidRef']:.2f} mm" for e in mine
                               if e["versus_replica_rmse_mm"]) or "-", "0.5 mm"))
    return rows


def inverse_rows(sections: dict) -> list[tuple[str, str, str]]:
    toy, reason = _get(sections, "inverse", "toy")
    if reason is not None:
        found = [("toy: muscle 3 / muscle 6 activation", _cell(None, reason), "96 % / 78.1 %")]
    else:
        found = [("toy: muscle 3 / muscle 6 activation at 5 s",
                  f"{100 * toy['muscle3_activation_final']:.1f} % / {100 * toy['muscle6_activation_final']:.1f} %",
                  "96 % / 78.1 %"),
                 ("toy: reaction force at 5 s", f"{toy['reaction_force_final_n']:.1f} N", "50 N")]
    cases, reason = _get(sections, "inverse", "lateral_pterygoid", "cases")
    if reason is not None:
        found.append(("lateral pterygoid: mean active compartments L2 / L1", _cell(None, reason), "L1 fewer"))
    else:
        found.append(("lateral pterygoid: mean active compartments, L2 0.1 / L1 0.1",
                      f"{cases['l2_0.1']['mean_active_compartments']:.2f} / "
                      f"{cases['l1_0.1']['mean_active_compartments']:.2f}",
                      "fewer with L1"))
    return found


def _track_figure(tracks: dict, key: str, field: str) -> str:
    value, reason = _get(tracks, key, field)
    return _cell(value, reason, "{:.3f} mm")


RECORDING_ENGINES = (("opensim", "OpenSim"), ("dart", "DART"), ("mujoco", "MuJoCo"), ("fmu", "FMU"))


def recording_rows(sections: dict) -> list[tuple[str, str, str]]:
    tracks, reason = _get(sections, "artisynth_recordings", "tracks")
    if reason is not None:
        return [("ArtiSynth's stiffness recording", _cell(None, reason), "replica <= 0.5 mm")]
    duration = sections["artisynth_recordings"]["duration_s"]
    where = f"ArtiSynth's stiffness recording ({duration:g} s)"
    ports = "; ".join(f"{engine} fit {_track_figure(tracks, f'{key}_jawdemo_fit', 'rmse_vs_converged_replica_mm')}, "
                      f"thesis workflow "
                      f"{_track_figure(tracks, f'{key}_jawdemo_passive-opening', 'rmse_vs_converged_replica_mm')}"
                      for key, engine in RECORDING_ENGINES)
    recorded = "; ".join(f"{engine} fit {_track_figure(tracks, f'{key}_jawdemo_fit', 'rmse_vs_recording_mm')}"
                         for key, engine in RECORDING_ENGINES)
    return [(f"{where}: replica (jawdemo, ArtiSynth's stepping) incisor RMSE",
             _track_figure(tracks, "replica_jawdemo_artisynth", "rmse_vs_recording_mm"), "<= 0.5 mm"),
            (f"{where}: step-converged replica vs ArtiSynth's stepping, RMS",
             _track_figure(tracks, "replica_jawdemo_artisynth", "rmse_vs_converged_replica_mm"), "reported"),
            (f"{where}: jawdemo ports vs step-converged replica, RMSE", ports, "fit <= 0.5 mm"),
            (f"{where}: jawdemo ports vs the recording, RMSE", recorded, "reported")]


def opensim_inverse_rows(sections: dict) -> list[tuple[str, str, str]]:
    handle, reason = _get(sections, "opensim_inverse", "handle")
    if reason is not None:
        return [("inverse on OpenSim models (Arm26)", _cell(None, reason), "-")]
    target, external = handle["handle-force-target"]["limits"], handle["handle-external-force"]["limits"]
    found = [("handle (Arm26): force target at 10 N / hand off its goal",
              f"{target['force_at_10n']:.3f} N / {target['hand_error_at_10n_mm']:.1e} mm", "9.86 N (thesis)"),
             ("handle: force target held (2 %, 1 mm) up to / the muscles' static strength",
              f"{target['working_up_to_n']:.1f} N / {handle['static_strength']['force_n']:.1f} N", "beyond 10 N"),
             ("handle: external force, hand more than 10 mm off at",
              _cell(external["hand_over_10mm_at_n"], None if external["hand_over_10mm_at_n"] else "not reached",
                    "{:.1f} N"), "folds at ~6.5 N (thesis)")]
    so, reason = _get(sections, "opensim_inverse", "static_optimization")
    if reason is None:
        found += [(f"Arm26 tutorial: QP vs OpenSim SO, largest activation difference ({so['frames']} frames)",
                   f"{so['largest_difference']:.4f}", "< 0.01"),
                  ("Arm26 tutorial: OpenSim SO / QP whole runs over their frames (set-up and model loads included)",
                   f"{so['so_wall_per_frame_ms'] / so['qp_wall_per_frame_ms']:.1f}x "
                   f"({so['so_wall_per_frame_ms']:.2f} / {so['qp_wall_per_frame_ms']:.2f} ms)",
                   "per frame at least 10x (benchmarks/opensim_inverse.py)")]
    tracking, reason = _get(sections, "opensim_inverse", "tracking")
    if reason is None:
        qp, cmc = tracking["qp"], tracking["cmc"]
        found.append(("Arm26 tutorial tracking, RMS shoulder / elbow: QP; CMC",
                      f"{qp['r_shoulder_elev']['rms_deg']:.4f} / {qp['r_elbow_flex']['rms_deg']:.4f} deg; "
                      f"{cmc['r_shoulder_elev']['rms_deg']:.4f} / {cmc['r_elbow_flex']['rms_deg']:.4f} deg", "< 1 deg"))
    artisynth, reason = _get(sections, "opensim_inverse", "artisynth_inverse")
    if reason is None:
        found.append(("ArtiSynth's inverse run: incisor off its target, RMS: QP on its own affine prediction "
                      "(no forward simulation) / ArtiSynth's TrackingController on its forward run",
                      f"{artisynth['qp_error_rms_mm']:.4f} / {artisynth['artisynth_error_rms_mm']:.4f} mm", "-"))
        closed = artisynth.get("closed_loop", {})
        if closed:
            found.append(("ArtiSynth's inverse run, QP in closed loop (the plant integrates each step): incisor "
                          "off its target, RMS",
                          "; ".join(f"{name} {figures['qp_error_rms_mm']:.3f} mm" for name, figures in closed.items()),
                          "OpenSim port, FMU <= 0.05 mm"))
    return found


def timing_rows(sections: dict) -> list[tuple[str, str, str]]:
    forward, reason = _get(sections, "timings", "forward")
    if reason is not None:
        return [("forward simulation wall time", _cell(None, reason), "-")]
    parts = [f"{ENGINE_LABELS[e]} {_cell(*_get(forward, 'runs', e, 'wall_s'), '{:.3f} s')}"
             for e in ENGINE_LABELS if e in forward.get("runs", {})]
    ratios = forward["wall_time_ratios"]
    ratio = ratios.get("opensim_port_over_dart_port")
    return [(f"wall time of {forward['simulated_s']:g} s of passive opening", "; ".join(parts), "-"),
            ("OpenSim port / DART port wall-time ratio", _cell(ratio, None if ratio is not None else "not measured"),
             "DART at least 2x faster")]


def results_markdown(document: dict) -> str:
    """The Markdown table (with a line naming the report it came from)."""
    sections = document["sections"]
    rows = [*appendix_rows(sections), *force_length_rows(sections), *geometry_rows(sections),
            *forward_rows(sections), *stiffness_rows(sections), *bite_rows(sections), *recording_rows(sections),
            *chewing_rows(sections), *inverse_rows(sections),
            *opensim_inverse_rows(sections), *timing_rows(sections)]
    lines = [f"Generated by `scripts/results_table.py` from `report.json` of jawport {document['jawport_version']} "
             f"({document['generated_utc']}).",
             "", "| figure | jawport | thesis / target |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines + appendix_table_lines(sections)) + "\n"


def appendix_table_lines(sections: dict) -> list[str]:
    """Appendix A per muscle (left side; the right mirrors it): passive length and both OFLs."""
    rows, reason = _get(sections, "appendix_a", "muscles")
    if reason is not None:
        return []
    lines = ["", "Optimal fibre lengths per muscle (mm), thesis workflow from the replica's passive opening:",
             "", "| muscle | passive-opening length | OFL | Appendix A OFL | difference | OFL (fit) |",
             "|---|---|---|---|---|---|"]
    for row in rows:
        if row["muscle"].startswith("l"):
            lines.append(f"| {row['muscle'][1:]} | {row['passive_opening_length_mm']:.3f} | "
                         f"{row['optimal_fiber_length_mm']:.3f} | {row['thesis_optimal_fiber_length_mm']:.3f} | "
                         f"{row['ofl_difference_percent']:+.2f} % | {row['fit_optimal_fiber_length_mm']:.3f} |")
    return lines


def replace_between_markers(text: str, table: str, path: Path | None = None) -> str:
    start, end = text.find(START_MARKER), text.find(END_MARKER)
    if start < 0 or end < 0 or end < start:
        raise ConversionError(f"expected the markers {START_MARKER} and {END_MARKER} (in that order)", path)
    head = text[: start + len(START_MARKER)]
    return f"{head}\n{table}{text[end:]}"
