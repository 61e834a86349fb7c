"""Section "maximal bite": all closers at 1 against the bite planes on every engine and the replica.

Figures of :mod:`jawport.validation.bite` on the converted model (its two-DOF port written into the
report's work folder, its FMU), and in a full report on the model ported by ``peck-law`` too: the
settled bite force and TMJ load per side (N), the ports' spread, each engine against the replica,
the incisor's distance from the replica's, and what Hannam et al. (2008) and the seed thesis say
about bite forces.
"""

from __future__ import annotations

from jawport.report.context import ReportContext
from jawport.report.goals import BITE_SPREAD

TITLE = "Maximal bite force"
DESCRIPTION = ("All closers at full excitation against the bite planes: the bite force and the TMJ load per side on "
               "every engine and the replica.")


def compute(context: ReportContext) -> dict:
    from jawport.validation.bite import LITERATURE

    ported = context.two_dof_ported
    found = _figures(context, ported, "bite", context.fmu_path)
    others = {method: _figures(context, context.port(method), f"bite-{method}") for method in
              context.settings.bite_porting_methods if method != ported.porting_method}
    return {**found, "literature": [{"source": s, "where": w, "quoted": q} for s, w, q in LITERATURE],
            "ported_by": others}


def _figures(context: ReportContext, ported, scratch: str, fmu=None) -> dict:
    """The maximal bite of ``ported`` on every engine: converted into the scratch folder ``scratch``,
    with ``fmu`` (default: an FMU built there)."""
    from jawport.fmu.build import build_fmu
    from jawport.porting.conversion import convert
    from jawport.validation.bite import EXACT_PORTS, REPLICA, maximal_bite, maximal_bite_runs

    folder = context.scratch(scratch) / "out"
    convert(ported, context.model_folder, folder, {"model_dir": str(context.model_folder),
                                                   "porting": ported.porting_method, "tmj": ported.tmj.kind,
                                                   "artisynth": ported.source.artisynth.name})
    fmu = fmu or build_fmu(ported, context.scratch(scratch) / "jaw.fmu").path
    duration = context.settings.bite_duration_s
    context.note(f"all closers at 1 on five engines ({ported.porting_method}), {duration:g} s each")
    figures = maximal_bite(maximal_bite_runs(folder, fmu, duration))
    exact = [name for name in EXACT_PORTS if name in figures.engines]
    engines = {name: {"bite_n": None if e.bite_n is None else list(e.bite_n), "tmj_n": list(e.tmj_n),
                      "incisor_from_replica_mm": None if name == REPLICA else figures.incisor_from_replica_mm(name),
                      "bite_versus_replica": None if name == REPLICA or e.bite_n is None
                      else figures.versus_replica(name),
                      "tmj_versus_replica": None if name == REPLICA else figures.versus_replica(name, "tmj")}
               for name, e in figures.engines.items()}
    return {"duration_s": duration, "porting_method": ported.porting_method, "engines": engines,
            "spread_engines": exact, "bite_spread": figures.port_spread("bite", exact),
            "tmj_spread": figures.port_spread("tmj", exact), "spread_goal": BITE_SPREAD,
            "bite_spread_all_ports": figures.port_spread("bite"), "tmj_spread_all_ports": figures.port_spread("tmj")}


def _percent(value) -> str:
    return "-" if value is None else f"{100 * value:+.2f} %"


def tables(data: dict) -> list:
    from jawport.report.tables import table

    sources = table("maximal-bite-literature", "What the sources give",
                    ("source", "where", "quoted"), [(s["source"], s["where"], s["quoted"]) for s in data["literature"]])
    others = [_engine_table(found, f"maximal-bite-{method}", f", ported by {method}")
              for method, found in data.get("ported_by", {}).items()]
    return [_engine_table(data, "maximal-bite", ""), *others, sources]


def _engine_table(data: dict, table_id: str, how: str):
    from jawport.report.tables import table

    rows = []
    for name, e in data["engines"].items():
        bite = ("-", "-") if e["bite_n"] is None else e["bite_n"]
        rows.append((name, *bite, *e["tmj_n"], _percent(e["bite_versus_replica"]), _percent(e["tmj_versus_replica"]),
                     "-" if e["incisor_from_replica_mm"] is None else e["incisor_from_replica_mm"]))
    spread = (f"spread of {', '.join(data['spread_engines'])}: bite {100 * data['bite_spread']:.3f} %, TMJ "
              f"{100 * data['tmj_spread']:.3f} % (goal {100 * data['spread_goal']:g} %); of every port: bite "
              f"{100 * data['bite_spread_all_ports']:.1f} %, TMJ {100 * data['tmj_spread_all_ports']:.1f} %")
    return table(table_id, f"Maximal bite{how}, {data['duration_s']:g} s, settled ({spread})",
                 ("engine", "bite left [N]", "bite right [N]", "TMJ left [N]", "TMJ right [N]", "bite vs replica",
                  "TMJ vs replica", "incisor from replica [mm]"), rows)


def plots(data: dict) -> list:
    return []
