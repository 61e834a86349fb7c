"""The sweep spec: a TOML file read with ``tomllib`` and checked before anything starts.

Layout (every table but ``[parameters]`` is optional)::

    engine = "fmu"                          # fmu | dart | opensim | replica | inverse
    porting = "passive-opening"             # fmu, dart, opensim: passive-opening | fit
    outputs = ["gape_mm", "max_gape_mm"]    # default: every output of the engine

    [scenario]
    names = ["passive-opening", "maximal-opening"]   # or name = "..."; every sample runs each
    duration_s = 1.0                        # numeric options of the engine's scenarios
    external_loads = "loads.xml"            # the "external-loads" scenario's OpenSim ExternalLoads
                                            # file (relative to the spec's folder)

    [design]
    method = "morris"                       # sobol | morris | montecarlo
    samples = 64                            # sobol: base N (a power of 2); morris: trajectories;
                                            # montecarlo: number of samples
    seed = 2024
    second_order = false                    # sobol only
    levels = 4                              # morris only
    resamples = 100                         # bootstrap resamples for confidence intervals
    confidence = 0.95

    [groups]                                # more muscle groups (the model's own are known too)
    masseter = ["lsm", "rsm", "ldm", "rdm"]

    [parameters.jaw_damping_scale]          # a scalar parameter
    range = [0.5, 1.5]                      # distribution = "uniform" when only a range is given

    [parameters.max_force_scale]            # a muscle parameter, one factor per group...
    per = "group"
    groups = ["close", "open"]              # default: the spec's [groups], else close and open
    distribution = "normal"
    mean = 1.0
    sd = 0.1

    [parameters.tendon_slack_fraction]      # ...or one factor per muscle, or per = "all"
    per = "muscle"
    muscles = ["lip", "rip"]                # default: every muscle
    distribution = "truncnormal"
    mean = 0.1
    sd = 0.02
    range = [0.05, 0.15]

A table column of an output is ``<scenario>_<output>`` (:func:`jawport.sweep.scenarios.column`).
Any problem raises :class:`~jawport.ground.errors.ConversionError` naming the file and line (exit 2).
"""

from __future__ import annotations

import hashlib
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jawport.ground.errors import ConversionError
from jawport.models.types import JawModel
from jawport.porting.methods.catalogue import PORTING_METHODS
from jawport.porting.methods.peck_law import FITTING_METHODS
from jawport.sweep.design_spec import DesignSpec, design_spec
from jawport.sweep.distributions import Distribution
from jawport.sweep.engines import DEFAULT_GROUPS, ENGINE_NAMES, FORMER_NAMES, EngineInfo, engines
from jawport.sweep.parameters import PARAMETER_NAMES, THESIS_ONLY, THESIS_PARAMETERS, parameter
from jawport.sweep.scenarios import EXTERNAL_LOADS, column
from jawport.sweep.spec_checks import SpecChecker, distribution

TOP_LEVEL_KEYS = ("engine", "porting", "outputs", "scenario", "design", "groups", "parameters")
PARAMETER_KEYS = ("distribution", "per", "groups", "muscles", "range", "mean", "sd", "mode", "median", "sigma")
PER = ("muscle", "group", "all")


@dataclass(frozen=True)
class Scenario:
    name: str
    options: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class Factor:
    """One sampled dimension: a scalar parameter, or a muscle parameter for some muscles."""

    name: str                 # column name: "jaw_damping_scale", "max_force_scale[close]", "passive_strain[lip]"
    parameter: str            # the parameter's name
    muscles: tuple[str, ...]  # muscles it sets (empty for a scalar parameter)
    distribution: Distribution


@dataclass(frozen=True)
class SweepSpec:
    path: Path
    digest: str  # sha256 of the spec text
    engine: EngineInfo
    porting: str | None
    scenarios: tuple[Scenario, ...]
    outputs: tuple[str, ...]
    factors: tuple[Factor, ...]
    design: DesignSpec
    external_loads: Path | None = None  # the external-loads scenario's ExternalLoads XML

    @property
    def factor_names(self) -> tuple[str, ...]:
        return tuple(factor.name for factor in self.factors)

    @property
    def columns(self) -> tuple[str, ...]:
        """The output columns of the table: every output of every scenario."""
        return tuple(column(s.name, output) for s in self.scenarios for output in self.outputs)


def _toml_error_line(error: tomllib.TOMLDecodeError) -> tuple[str, int | None]:
    match = re.search(r"\s*\(at line (\d+), column \d+\)\s*$", str(error))
    if match is None:
        return str(error), None
    return str(error)[: match.start()], int(match.group(1))


def _shipped_model() -> JawModel:
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model

    return read_artisynth_model(hannam2008_folder())


def load_spec(path: str | Path, model: JawModel | None = None) -> SweepSpec:
    """Read and check a sweep spec for ``model`` (default: the shipped one); raise
    ConversionError (``file:line: message``) if it is bad."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise ConversionError(f"cannot read the spec: {error.strerror}", path) from None
    try:
        text = raw.decode("utf-8")
        data = tomllib.loads(text)
    except UnicodeDecodeError:
        raise ConversionError("the spec is not UTF-8 text", path) from None
    except tomllib.TOMLDecodeError as error:
        message, line = _toml_error_line(error)
        raise ConversionError(f"invalid TOML: {message}", path, line) from None
    return parse_spec(data, SpecChecker(path, text), hashlib.sha256(raw).hexdigest(), model or _shipped_model())


def parse_spec(data: Mapping[str, Any], check: SpecChecker, digest: str, model: JawModel) -> SweepSpec:
    check.known_keys(data, TOP_LEVEL_KEYS)
    if data.get("engine") in FORMER_NAMES:
        data = {**data, "engine": FORMER_NAMES[data["engine"]]}
    engine = engines(model)[check.choice(data, "engine", "fmu", ENGINE_NAMES, "engine", "engine")]
    porting = _porting(check, engine, data)
    outputs = engine.outputs
    if "outputs" in data:
        outputs = check.names(data["outputs"], engine.outputs, "output", "outputs")
    scenarios = _scenarios(check, engine, data.get("scenario", {}))
    loads = _external_loads(check, engine, data.get("scenario", {}), scenarios)
    design = design_spec(check, data.get("design", {}))
    groups = _groups(check, model, data.get("groups"))
    parameters = check.table(data.get("parameters", {}), "parameters")
    if not parameters:
        raise check.fail("the spec sweeps no parameter: add a [parameters.NAME] table",
                         *(("parameters",) if "parameters" in data else ()))
    muscles = tuple(m.name for m in model.muscles)
    factors = [f for name, table in parameters.items()
               for f in _factors(check, engine, porting, groups, muscles, name, table)]
    if design.method == "morris":
        for factor in factors:
            if not factor.distribution.bounded:
                raise check.fail(f"Morris needs bounded distributions: '{factor.parameter}' is "
                                 f"{factor.distribution.kind} (use uniform, triangular or truncnormal)",
                                 "parameters", factor.parameter, "distribution")
    return SweepSpec(check.path, digest, engine, porting, scenarios, outputs, tuple(factors), design, loads)


def _porting(check: SpecChecker, engine: EngineInfo, data: Mapping[str, Any]) -> str | None:
    if not engine.ports:
        if "porting" in data:
            raise check.fail(f"'porting' does not apply to the {engine.name} engine (it runs the original "
                             f"Peck model)", "porting")
        return None
    return check.choice(data, "porting", "passive-opening", PORTING_METHODS, "porting method", "porting")


def _scenarios(check: SpecChecker, engine: EngineInfo, value: Any) -> tuple[Scenario, ...]:
    table = check.table(value, "scenario")
    known = tuple(engine.scenarios)
    if "name" in table and "names" in table:
        raise check.fail("give 'name' or 'names', not both", "scenario", "names")
    if "names" in table:
        names = check.names(table["names"], known, "scenario", "scenario", "names")
    else:
        names = (check.choice(table, "name", known[0], known, f"scenario for engine '{engine.name}'",
                              "scenario"),)
    defaults = engine.scenarios[names[0]]
    check.known_keys(table, ("name", "names", *defaults, *(("external_loads",) if EXTERNAL_LOADS in known else ())),
                     "scenario")
    options = {**defaults, **{k: check.number(table, k, "scenario") for k in table if k in defaults}}
    if (EXTERNAL_LOADS in names) != ("external_loads" in table):
        raise check.fail("the external-loads scenario and 'external_loads' (its ExternalLoads file) go together",
                         "scenario", "external_loads" if "external_loads" in table else
                         ("names" if "names" in table else "name"))
    for name, number in options.items():
        if number <= 0:
            raise check.fail(f"'{name}' must be positive", "scenario", name)
    return tuple(Scenario(name, tuple(sorted(options.items()))) for name in names)


def _external_loads(check: SpecChecker, engine: EngineInfo, table, scenarios: tuple[Scenario, ...]) -> Path | None:
    """The ExternalLoads file of the external-loads scenario, read and checked for the engine now."""
    from jawport.ground.errors import ModelError
    from jawport.porting.simulation import external_loads_for

    if "external_loads" not in table:
        return None
    if not isinstance(table["external_loads"], str):
        raise check.fail("'external_loads' must be the path of an ExternalLoads XML", "scenario", "external_loads")
    path = (check.path.parent / table["external_loads"]).resolve()
    duration = max(dict(s.options).get("duration_s", 0.0) for s in scenarios)
    loads = external_loads_for(path, duration)  # a bad file: its own error at its own line
    try:
        applicable_loads(engine.name, loads)
    except ModelError as error:
        raise check.fail(str(error), "scenario", "external_loads") from None
    return path


def applicable_loads(engine: str, loads) -> None:
    """Raise ModelError when ``engine`` cannot apply ``loads`` as ``jawport simulate`` would."""
    if engine == "fmu":
        from jawport.fmu.forward import fmu_force_point

        fmu_force_point(loads)
    elif engine == "replica":
        from jawport.porting.simulation import incisor_load_of

        incisor_load_of(loads)


def _groups(check: SpecChecker, model: JawModel, value: Any) -> tuple[dict[str, tuple[str, ...]], tuple[str, ...]]:
    """(every known group, the groups ``per = "group"`` takes by default)."""
    known = {group.name: tuple(group.muscles) for group in model.groups}
    if value is None:
        return known, DEFAULT_GROUPS
    table = check.table(value, "groups")
    if not table:
        raise check.fail("[groups] defines no group", "groups")
    muscles = tuple(m.name for m in model.muscles)
    own = {name: check.names(members, muscles, "muscle", "groups", name) for name, members in table.items()}
    return {**known, **own}, tuple(own)


def _check_parameter(check: SpecChecker, engine: EngineInfo, porting: str | None, name: str, key) -> None:
    if name not in PARAMETER_NAMES:
        raise check.fail(f"unknown parameter '{name}' (known: {', '.join(PARAMETER_NAMES)})", *key)
    support = engine.support[name]
    if support.how == "refused":
        raise check.fail(f"engine '{engine.name}' cannot vary '{name}': {support.note}", *key)
    if porting in FITTING_METHODS and name in THESIS_PARAMETERS:
        raise check.fail(f"'{name}' {THESIS_ONLY}", *key)


def _factors(check: SpecChecker, engine: EngineInfo, porting: str | None, groups, muscles: tuple[str, ...],
             name: str, value: Any) -> list[Factor]:
    key = ("parameters", name)
    table = check.table(value, *key)
    check.known_keys(table, PARAMETER_KEYS, *key)
    _check_parameter(check, engine, porting, name, key)
    law = distribution(check, table, key)
    if not parameter(name).per_muscle:
        for field in ("per", "groups", "muscles"):
            if field in table:
                raise check.fail(f"'{field}' does not apply to '{name}', which is not a muscle parameter", *key, field)
        return [Factor(name, name, (), law)]
    per = table.get("per")
    if per not in PER:
        raise check.fail(f"'{name}' is a muscle parameter: set per = \"muscle\", \"group\" or \"all\"",
                         *key, *(("per",) if "per" in table else ()))
    if per == "all":
        return [Factor(name, name, muscles, law)]
    if per == "group":
        return _group_factors(check, groups, name, table, law, key)
    if "groups" in table:
        raise check.fail("'groups' applies to per = \"group\"; use 'muscles'", *key, "groups")
    chosen = check.names(table["muscles"], muscles, "muscle", *key, "muscles") if "muscles" in table else muscles
    return [Factor(f"{name}[{muscle}]", name, (muscle,), law) for muscle in chosen]


def _group_factors(check: SpecChecker, groups, name: str, table, law, key) -> list[Factor]:
    known, default = groups
    if "muscles" in table:
        raise check.fail("'muscles' applies to per = \"muscle\"; use 'groups'", *key, "muscles")
    chosen = check.names(table["groups"], tuple(known), "group", *key, "groups") if "groups" in table else default
    seen: dict[str, str] = {}
    for group in chosen:
        for muscle in known[group]:
            if muscle in seen:
                raise check.fail(f"muscle '{muscle}' is in groups '{seen[muscle]}' and '{group}': '{name}' would be "
                                 f"set twice", *key, *(("groups",) if "groups" in table else ()))
            seen[muscle] = group
    return [Factor(f"{name}[{group}]", name, known[group], law) for group in chosen]
