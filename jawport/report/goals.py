"""The report's summary: each validation figure beside its goal, met or not, from the sections' figures.

:func:`validation_goals` reads the section figures of ``report.json`` (nothing is computed
again) and returns one row per figure: what is measured, jawport's value, the goal and
whether it is met (``None`` when the figure is missing or has no numeric goal). The goals are
the project's targets and the seed thesis's figures that the README's results table cites.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

from jawport.report.tables import number_text

MOMENT_ARM_RMS_MM = 0.1
PORT_AGREEMENT_MM = 0.5
FMU_AGREEMENT_MM = 0.2
LATERAL_EXCURSION_MM = 5.0
STIFFNESS_FIT_MM = 2.0
REST_LENGTH_MM = 0.001
OFL_PERCENT = 3.0
OFL_MUSCLES = 10
THESIS_PORT_REST_GAPE_MM = 11.3  # the seed thesis's OpenSim port at rest: a reference, not ArtiSynth's figure
RECORDING_RMSE_MM = 0.5    # the replica against ArtiSynth's own recordings
RECORDING_EXCESS_MM = 0.5  # a port against a recording: at most this far beyond the converged replica's figure
SO_LARGEST_DIFFERENCE = 0.01
HANDLE_FORCE_N = 10.0
TOY = {"muscle3_activation_final": (0.96, 0.01), "muscle6_activation_final": (0.781, 0.01),
       "reaction_force_final_n": (50.0, 1.0)}
DART_SPEED_UP = 2.0
BITE_SPREAD = 0.02


@dataclass(frozen=True)
class Goal:
    section: str
    figure: str
    value: str
    goal: str
    met: bool | None
    note: str = ""


class Missing(Exception):
    """A figure the report could not compute (the reason is the message)."""


def _get(sections: dict, *path):
    value = sections
    for key in path:
        if isinstance(value, dict) and "missing" in value:
            raise Missing(value["missing"])
        if not isinstance(value, dict) or key not in value:
            raise Missing(f"no {'.'.join(map(str, path))} in the report")
        value = value[key]
    if isinstance(value, dict) and "missing" in value:
        raise Missing(value["missing"])
    return value


def _mm(value: float) -> str:
    return f"{number_text(value)} mm"


def _recordings(sections):
    """The headline: the replica and every port of the fit method against ArtiSynth's stiffness recording."""
    tracks = _get(sections, "artisynth_recordings", "tracks")
    replica = tracks["replica_jawdemo_artisynth"]
    yield ("artisynth_recordings", f"{replica['label']} vs ArtiSynth's recording, incisor RMSE",
           _mm(replica["rmse_vs_recording_mm"]), f"below {number_text(RECORDING_RMSE_MM)} mm",
           replica["rmse_vs_recording_mm"] < RECORDING_RMSE_MM)
    converged = tracks["replica_jawdemo_converged"]["rmse_vs_recording_mm"]
    for engine in ("opensim", "dart", "mujoco", "fmu"):
        port = tracks.get(f"{engine}_jawdemo_fit")
        if port is None:
            continue
        yield ("artisynth_recordings", f"{port['label']} vs the converged replica, incisor RMSE",
               _mm(port["rmse_vs_converged_replica_mm"]), f"below {number_text(PORT_AGREEMENT_MM)} mm",
               port["rmse_vs_converged_replica_mm"] < PORT_AGREEMENT_MM)
        yield ("artisynth_recordings", f"{port['label']} vs ArtiSynth's recording, incisor RMSE",
               _mm(port["rmse_vs_recording_mm"]),
               f"below the converged replica's {_mm(converged)} + {number_text(RECORDING_EXCESS_MM)} mm",
               port["rmse_vs_recording_mm"] < converged + RECORDING_EXCESS_MM)


def _arm26(sections):
    """The headline of the inverse: the QP against OpenSim's Static Optimization, and the handle force."""
    so = _get(sections, "opensim_inverse", "static_optimization")
    yield ("opensim_inverse", "Arm26: QP vs OpenSim's Static Optimization, largest activation difference",
           number_text(so["largest_difference"]), f"below {number_text(SO_LARGEST_DIFFERENCE)}",
           so["largest_difference"] < SO_LARGEST_DIFFERENCE)
    ratio = so["so_wall_per_frame_ms"] / so["qp_wall_per_frame_ms"]
    yield ("opensim_inverse", "Arm26: wall time per frame, Static Optimization over the QP", f"{number_text(ratio)}x",
           "the QP faster", ratio > 1.0)
    handle = _get(sections, "opensim_inverse", "handle", "handle-force-target", "limits")
    thesis = _get(sections, "opensim_inverse", "handle", "thesis")
    reached = number_text(thesis["force_target_reached_n"])
    yield ("opensim_inverse", "Arm26 handle: force reached for a 10 N target",
           f"{number_text(handle['force_at_10n'])} N",
           f"{number_text(HANDLE_FORCE_N)} N within 0.1 N (thesis reached {reached} N)",
           abs(handle["force_at_10n"] - HANDLE_FORCE_N) <= 0.1)


def _appendix(sections):
    rows = _get(sections, "appendix_a", "muscles")
    rest = max(abs(r["rest_length_mm"] - r["thesis_rest_length_mm"]) for r in rows if "thesis_rest_length_mm" in r)
    yield ("appendix_a", "rest length vs the thesis's Appendix A, largest difference", _mm(rest),
           f"at most {number_text(REST_LENGTH_MM)} mm", rest <= REST_LENGTH_MM)
    abbrevs = sorted({r["muscle"][1:] for r in rows if r.get("ofl_difference_percent") is not None})
    within = [a for a in abbrevs if all(abs(r["ofl_difference_percent"]) <= OFL_PERCENT
                                        for r in rows if r["muscle"][1:] == a)]
    yield ("appendix_a", f"optimal fibre length (thesis workflow) within {number_text(OFL_PERCENT)} % of Appendix A",
           f"{len(within)} of {len(abbrevs)} muscles", f"at least {OFL_MUSCLES} of 12 muscles",
           len(within) >= OFL_MUSCLES)


def _geometry(sections):
    for engine, label in (("opensim", "OpenSim"), ("dart", "DART"), ("mujoco", "MuJoCo")):
        table = _get(sections, "muscle_geometry", "differences_vs_neutral", engine)
        worst = max(v["moment_arm_mm_rms_diff"] for v in table.values() if "missing" not in v)
        yield ("muscle_geometry", f"{label} moment arms vs the neutral model, worst muscle's RMS difference",
               _mm(worst), f"below {number_text(MOMENT_ARM_RMS_MM)} mm", worst < MOMENT_ARM_RMS_MM)


def _forward(sections):
    for scenario in ("passive_opening", "maximal_opening"):
        rmse = _get(sections, "forward", scenario, "opensim_port_vs_dart_port", "incisor_rmse_mm")
        yield ("forward", f"{scenario.replace('_', ' ')}: OpenSim port vs DART port, incisor RMSE", _mm(rmse),
               f"below {number_text(PORT_AGREEMENT_MM)} mm", rmse < PORT_AGREEMENT_MM)
    for scenario in ("passive_opening", "maximal_opening"):
        rmse = _get(sections, "forward", scenario, "versus_dart_port", "mujoco_port", "incisor_rmse_mm")
        yield ("forward", f"{scenario.replace('_', ' ')}: MuJoCo port vs DART port, incisor RMSE", _mm(rmse),
               f"below {number_text(PORT_AGREEMENT_MM)} mm", rmse < PORT_AGREEMENT_MM)
    rmse = _get(sections, "forward", "maximal_opening", "versus_dart_port", "fmu", "incisor_rmse_mm")
    yield ("forward", "maximal opening: FMU vs DART port, incisor RMSE", _mm(rmse),
           f"below {number_text(FMU_AGREEMENT_MM)} mm", rmse < FMU_AGREEMENT_MM)
    runs = _get(sections, "forward", "lateral_excursion", "runs")
    lateral = {e: runs[e]["final_lateral_mm"] for e in ("opensim_port", "dart_port", "fmu")
               if "missing" not in runs.get(e, {})}
    if not lateral:
        raise Missing("no saloon-door port ran the lateral excursion")
    text = ", ".join(f"{e.replace('_', ' ')} {_mm(v)}" for e, v in lateral.items())
    yield ("forward", "lateral excursion to the left (saloon-door ports)", text,
           f"at least {number_text(LATERAL_EXCURSION_MM)} mm", min(lateral.values()) >= LATERAL_EXCURSION_MM)


def _rest(sections):
    """A reference row: the seed thesis's 11.3 mm rest gape was its OpenSim port's, not ArtiSynth's."""
    gape = _get(sections, "forward", "passive_opening_at_rest", "dart_replica", "gape_mm")
    yield ("forward", "passive opening gape at rest, DART replica (a reference figure, no goal)", _mm(gape),
           f"the seed thesis's OpenSim port rested at {number_text(THESIS_PORT_REST_GAPE_MM)} mm", None)


def _stiffness(sections):
    rmse = _get(sections, "passive_stiffness", "fit", "rmse_3d_mm")
    yield ("passive_stiffness", "passive stiffness under a 5 N incisor load: fit port vs DART replica, incisor RMSE",
           _mm(rmse), f"below {number_text(STIFFNESS_FIT_MM)} mm", rmse < STIFFNESS_FIT_MM)


def _toy(sections):
    toy = _get(sections, "inverse", "toy")
    labels = {"muscle3_activation_final": "toy (ch. 3): muscle 3 activation at 5 s",
              "muscle6_activation_final": "toy (ch. 3): muscle 6 activation at 5 s",
              "reaction_force_final_n": "toy (ch. 3): reaction force at 5 s"}
    for key, (target, tolerance) in TOY.items():
        value = toy[key]
        unit = " N" if key.endswith("_n") else ""
        yield ("inverse", labels[key], f"{number_text(value)}{unit}",
               f"{number_text(target)}{unit} (thesis), within {number_text(tolerance)}{unit}",
               abs(value - target) <= tolerance)


def _lateral_pterygoid(sections):
    cases = _get(sections, "inverse", "lateral_pterygoid", "cases")
    l2, l1 = cases["l2_0.1"]["mean_active_compartments"], cases["l1_0.1"]["mean_active_compartments"]
    yield ("inverse", "lateral pterygoid (ch. 5): mean active compartments, L2 0.1 / L1 0.1",
           f"{number_text(l2)} / {number_text(l1)}", "fewer with L1", l1 < l2)


CHEWING_RMSE_MM = 0.5
CHEWING_BOLUS_PEAK = 0.05


def _chewing(sections):
    runs = _get(sections, "chewing", "runs")
    for key, run in runs.items():
        if "missing" in run:
            raise Missing(run["missing"])
        where = _chewing_run(run)
        yield from _chewing_rmse(where, "the recording", run["rmse_mm"], CHEWING_RMSE_MM)
        for bolus, peak in run["bolus_peak_n"].items():
            recorded = run["recorded_bolus_peak_n"][bolus]
            if recorded > 0:
                off = peak / recorded - 1
                yield ("chewing", f"{where}: {bolus} force peak vs the recorded {number_text(recorded)} N",
                       f"{number_text(peak)} N ({100 * off:+.1f} %)",
                       f"within {number_text(100 * CHEWING_BOLUS_PEAK)} %", abs(off) <= CHEWING_BOLUS_PEAK)


def _chewing_ports(sections):
    ports = _get(sections, "chewing", "ports")
    if "missing" in ports:
        raise Missing(ports["missing"])
    to_recording = _get(sections, "chewing", "target_port_rmse_to_recording_mm")
    to_replica = _get(sections, "chewing", "target_rmse_mm")
    for run in ports.values():
        if "missing" in run:
            raise Missing(run["missing"])
        where = _chewing_run(run)
        yield from _chewing_rmse(where, "the recording", run["rmse_mm"], to_recording)
        yield from _chewing_rmse(where, "the sources' replica", run["versus_replica_rmse_mm"], to_replica)


def _chewing_run(run: dict) -> str:
    return f"{run['recording']}/, {run['label']} ({number_text(run['duration_s'])} s)"


def _chewing_rmse(where: str, against: str, rmse_mm: dict, goal_mm: float):
    """The incisor's and the hyoid's RMSE rows (those ``rmse_mm`` holds) against ``goal_mm``."""
    for marker, name in (("lowerincisor", "incisor"), ("hyoidRef", "hyoid")):
        if marker in rmse_mm:
            rmse = rmse_mm[marker]
            yield ("chewing", f"{where}: {name} RMSE vs {against}", _mm(rmse), f"at most {number_text(goal_mm)} mm",
                   rmse <= goal_mm)


def _timings(sections):
    ratio = _get(sections, "timings", "forward", "wall_time_ratios", "opensim_port_over_dart_port")
    yield ("timings", "wall time of the OpenSim port over the DART port", f"{number_text(ratio)}x",
           f"DART at least {number_text(DART_SPEED_UP)}x faster", ratio >= DART_SPEED_UP)


def _bite(sections):
    bite = _get(sections, "maximal_bite")
    spread, engines = bite["bite_spread"], ", ".join(bite["spread_engines"])
    yield ("maximal_bite", f"maximal bite force per side: spread between the ports ({engines})",
           f"{number_text(100 * spread)} %", f"within {number_text(100 * BITE_SPREAD)} %", spread <= BITE_SPREAD)
    port, replica = (bite["engines"][name]["bite_n"][0] for name in ("opensim", "replica"))
    yield ("maximal_bite", "maximal bite force per side: OpenSim port / replica",
           f"{number_text(port)} N / {number_text(replica)} N", "none given by Hannam et al. 2008 or the thesis", None)


CHECKS: tuple[tuple[str, str, Callable], ...] = (  # the headline figures first
    ("artisynth_recordings", "ArtiSynth's recordings", _recordings),
    ("opensim_inverse", "Arm26", _arm26),
    ("appendix_a", "Appendix A", _appendix),
    ("muscle_geometry", "moment arms", _geometry),
    ("forward", "forward simulations", _forward),
    ("forward", "passive opening at rest", _rest),
    ("passive_stiffness", "passive stiffness", _stiffness),
    ("maximal_bite", "maximal bite", _bite),
    ("inverse", "toy", _toy),
    ("inverse", "lateral pterygoid", _lateral_pterygoid),
    ("chewing", "chewing recordings", _chewing),
    ("chewing", "the whole model's OpenSim and DART ports on the chewing recordings", _chewing_ports),
    ("timings", "timings", _timings),
)


def validation_goals(sections: dict) -> list[dict]:
    """One row per validation figure of the sections present (a missing figure: ``met`` None, why)."""
    rows = []
    for section, label, check in CHECKS:
        if section not in sections:
            continue
        try:
            rows += [Goal(*row) for row in check(sections)]
        except Missing as reason:
            rows.append(Goal(section, label, "not computed", "", None, str(reason)))
        except (KeyError, TypeError, ValueError) as error:
            rows.append(Goal(section, label, "not computed", "", None, f"figures incomplete ({error})"))
    return [asdict(row) for row in rows]
