"""C99 source of a jaw FMU: the generated files plus the fixed model and FMI layers.

The generator writes ``jaw_generated.h`` (sizes, value references, log categories, the
instantiation token) and ``jaw_constants.c``: the model's fixed data (``JM_DATA``), the
parameters' defaults (``JM_DEFAULT_PARAMETERS``) and the parameter table (``JM_PARAMETERS``:
value reference, name, member, variability, rule, declared min and max), all with designated initialisers. The
physics, the integrator, the FMI layer (``jaw_fmi.c``) and its thin FMI 2 / FMI 3 entry files are
the fixed files of ``jawport/fmu/c``:
one model file per TMJ (``jaw_model.c`` the two-DOF joint, ``jaw_saloon.c`` the saloon door, each
with the header of its working constants), the rest shared.
"""

from __future__ import annotations

import dataclasses
import hashlib
import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources

from jawport.fmu.constants import CurveConstants, JawConstants, MuscleData
from jawport.fmu.model_description import LOG_CATEGORIES
from jawport.fmu.tmj_models import FMU_TMJ_MODELS
from jawport.fmu.variables import FmuVariable, fmu_variables, reference_macros

COMMON_FILES = ("jaw_model.h", "jaw_curves.h", "jaw_joint.h", "jaw_linear.h", "jaw_muscles.h", "jaw_integrator.h",
                "jaw_outputs.h", "jaw_variables.h", "jaw_variables.c", "jaw_fmi.h", "jaw_fmi.c", "fmi2_layer.c",
                "fmi3_layer.c")
LAYER_SOURCE = {2: "fmi2_layer.c", 3: "fmi3_layer.c"}


@dataclass(frozen=True)
class GeneratedSources:
    """File name -> text of every C file of one model, and the model's instantiation token."""

    files: dict[str, str]
    guid: str
    model_source: str

    def sources_for(self, fmi_version: int) -> tuple[str, ...]:
        return (self.model_source, "jaw_variables.c", "jaw_constants.c", "jaw_fmi.c", LAYER_SOURCE[fmi_version])


@dataclass(frozen=True)
class Raw:
    """C text written as it is (an identifier, an expression)."""

    text: str


def _number(value: float) -> str:
    return f"{float(value):.17g}"


def initialiser(value, indent: str = "") -> str:
    """A C initialiser of ``value``: a dict (member -> value) or a dataclass gives designated
    members (a dataclass's members that are None left out), a sequence of those designated
    indices, a sequence of numbers a plain list."""
    if isinstance(value, Raw):
        return value.text
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _number(value)
    members: dict[str, object] | list[str]
    if dataclasses.is_dataclass(value):  # a member that is None the C structure has not (another TMJ's)
        members = {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
        value = {name: item for name, item in members.items() if item is not None}
    inner = indent + "    "
    if isinstance(value, dict):
        members = [f".{name} = {initialiser(item, inner)}" for name, item in value.items()]
        return _braced(members, inner, indent)
    if all(isinstance(item, (int, float)) and not isinstance(item, bool) for item in value):
        return "{" + ", ".join(initialiser(float(item)) for item in value) + "}"
    return _braced([f"[{i}] = {initialiser(item, inner)}" for i, item in enumerate(value)], inner, indent)


def _braced(items: Sequence[str], inner: str, indent: str) -> str:
    text = "{" + ", ".join(items) + "}"
    if len(text) + len(indent) <= 110:
        return text
    return "{\n" + ",\n".join(inner + item for item in items) + "\n" + indent + "}"


def _pieces_name(index: int) -> str:
    return f"JM_CURVE_PIECES_{index}"


def _pieces(curve: CurveConstants, index: int) -> str:
    rows = ",\n    ".join(initialiser(row) for segment in curve.segments for row in segment.pieces)
    return f"static const double {_pieces_name(index)}[][6] = {{\n    {rows}\n}};\n"


def _curve(curve: CurveConstants, index: int) -> dict:
    segments, first = [], 0
    for s in curve.segments:
        count = len(s.pieces)
        segments.append({"x_start": s.x_start, "x_end": s.x_end, "inverse_spacing": count / (s.x_end - s.x_start),
                         "first": first, "count": count})
        first += count
    return {"segment_count": len(curve.segments), "segment": segments, "x0": curve.x0, "x1": curve.x1,
            "y0": curve.y0, "y1": curve.y1, "dydx0": curve.dydx0, "dydx1": curve.dydx1,
            "piece": Raw(_pieces_name(index))}


def _muscle(m: MuscleData) -> dict:
    return {"name": m.name, "jaw_point": m.jaw_point_m, "fixed_point": m.fixed_point_m,
            "max_contraction_velocity": m.max_contraction_velocity, "fiber_damping": m.fiber_damping,
            "minimum_activation": m.minimum_activation, "maximum_pennation_angle": m.maximum_pennation_angle_rad,
            "minimum_active_norm_fiber_length": m.minimum_active_norm_fiber_length,
            "active_curve": m.active_curve, "passive_curve": m.passive_curve, "velocity_curve": m.velocity_curve}


def _model_data(k: JawConstants) -> dict:
    data = {"mass": k.mass_kg, "com": k.com_m, "inertia_zz": k.inertia_zz_kg_m2, "inertia_xz": k.inertia_xz_kg_m2,
            "inertia_yz": k.inertia_yz_kg_m2, "centre": k.centre_m, "damping_point": k.damping_point_m,
            "left_condyle": k.left_condyle_m, "right_condyle": k.right_condyle_m, "incisor": k.incisor_m,
            "gravity_direction": k.gravity_direction, "muscle": [_muscle(m) for m in k.muscles],
            "curve": [_curve(c, i) for i, c in enumerate(k.curves)]}
    return data if k.saloon is None else {**data, "saloon": k.saloon}


def _parameter_entry(variable: FmuVariable) -> dict:
    assert variable.rule is not None  # every parameter has its rule
    return {"reference": variable.value_reference, "name": variable.name,
            "offset": Raw(f"offsetof(jm_parameters, {variable.member})"),
            "tunable": variable.variability == "tunable", "rule": Raw(f"JM_RULE_{variable.rule.upper()}"),
            "minimum": variable.minimum, "maximum": variable.maximum}


def parameter_table(variables: Sequence[FmuVariable]) -> list[dict]:
    """The entries of JM_PARAMETERS, in value-reference order (the C code searches it by halves)."""
    parameters = sorted((v for v in variables if v.causality == "parameter"), key=lambda v: v.value_reference)
    return [_parameter_entry(v) for v in parameters]


def constants_source(k: JawConstants) -> str:
    """jaw_constants.c: the model's data, the parameters' defaults and the parameter table."""
    pieces = "\n".join(_pieces(c, i) for i, c in enumerate(k.curves))
    table = parameter_table(fmu_variables(k))
    return (f"/* Constants of the jaw model {k.model_name!r}, written by jawport (SI units). */\n"
            "#include <stddef.h>\n"
            '#include "jaw_variables.h"\n\n'
            f"{pieces}\n"
            f"const jm_model_data JM_DATA = {initialiser(_model_data(k))};\n\n"
            f"const jm_parameters JM_DEFAULT_PARAMETERS = {initialiser(k.parameters)};\n\n"
            f"const jm_parameter JM_PARAMETERS[JM_PARAMETER_COUNT] = {initialiser(table)};\n")


def model_guid(constants_text: str) -> str:
    digest = hashlib.sha256(constants_text.encode()).digest()
    return "{" + str(uuid.UUID(bytes=digest[:16], version=4)) + "}"


def generated_header(k: JawConstants, guid: str) -> str:
    """jaw_generated.h: sizes, value references, log categories and the instantiation token."""
    saloon = k.saloon is not None
    macros = {"JM_COORDINATE_COUNT": 3 if saloon else 2, "JM_SALOON": int(saloon), "JM_MUSCLE_COUNT": len(k.muscles),
              "JM_CURVE_COUNT": len(k.curves), "JM_MAX_SEGMENTS": max(len(c.segments) for c in k.curves),
              "JM_PARAMETER_COUNT": len(parameter_table(fmu_variables(k))),
              "JM_LOG_CATEGORY_COUNT": len(LOG_CATEGORIES), **reference_macros(saloon)}
    lines = [f"#define {name} {value}" for name, value in macros.items()]
    categories = ", ".join(initialiser(name) for name, _ in LOG_CATEGORIES)
    return ("/* Sizes and value references of the jaw FMU, written by jawport. */\n"
            "#ifndef JAW_GENERATED_H\n#define JAW_GENERATED_H\n\n" + "\n".join(lines)
            + "\n/* Log categories by status: warning, discard, error (modelDescription.xml lists them). */"
            + f"\n#define JM_LOG_CATEGORY_NAMES {{{categories}}}"
            + f'\n#define JM_GUID "{guid}"\n\n#endif\n')


def fixed_file(name: str) -> str:
    return resources.files("jawport.fmu").joinpath("c", name).read_text()


def generate_sources(k: JawConstants) -> GeneratedSources:
    """All C files of the FMU of ``k``."""
    if not k.muscles:
        raise ValueError("a jaw FMU needs at least one muscle")
    model = FMU_TMJ_MODELS.get(k.tmj_kind)
    if model is None:
        raise ValueError(f"no jaw FMU model for the TMJ {k.tmj_kind!r}")
    constants = constants_source(k)
    guid = model_guid(constants)
    files = {name: fixed_file(name) for name in (*COMMON_FILES, *model.c_files)}
    files["jaw_constants.c"] = constants
    files["jaw_generated.h"] = generated_header(k, guid)
    return GeneratedSources(files, guid, model.model_file)
