"""C99 source of a jaw FMU: the generated files plus the fixed model and FMI layers.

The generator writes ``jaw_generated.h`` (sizes, value references, instantiation token) and
``jaw_constants.c`` (every number of the model as one constant structure); the physics, the
integrator and the FMI 2 / FMI 3 layers are the fixed files of ``jawport/fmu/c``.
"""

from __future__ import annotations

import hashlib
import uuid
from dataclasses import dataclass
from importlib import resources

from jawport.fmu.constants import (CurveConstants, DampingConstants, JawConstants, LawConstants, MuscleConstants,
                                   PathConstants)
from jawport.fmu.variables import reference_macros

MODEL_SOURCES = ("jaw_model.c", "jaw_variables.c", "jaw_constants.c")
FIXED_FILES = ("jaw_model.h", "jaw_model.c", "jaw_curves.h", "jaw_variables.h", "jaw_variables.c",
               "fmi2_layer.c", "fmi3_layer.c")
LAYER_SOURCE = {2: "fmi2_layer.c", 3: "fmi3_layer.c"}


@dataclass(frozen=True)
class GeneratedSources:
    """File name -> text of every C file of one model, and the model's instantiation token."""

    files: dict[str, str]
    guid: str

    def sources_for(self, fmi_version: int) -> tuple[str, ...]:
        return (*MODEL_SOURCES, LAYER_SOURCE[fmi_version])


def _number(value: float) -> str:
    return f"{float(value):.17g}"


def _array(values) -> str:
    return "{" + ", ".join(_number(v) for v in values) + "}"


def _pieces_name(index: int) -> str:
    return f"JM_CURVE_PIECES_{index}"


def _pieces(curve: CurveConstants, index: int) -> str:
    rows = ",\n    ".join(_array(row) for segment in curve.segments for row in segment.pieces)
    return f"static const double {_pieces_name(index)}[][6] = {{\n    {rows}\n}};\n"


def _curve(curve: CurveConstants, index: int) -> str:
    segments, first = [], 0
    for s in curve.segments:
        count = len(s.pieces)
        segments.append(f"{{{_number(s.x_start)}, {_number(s.x_end)}, {_number(count / (s.x_end - s.x_start))}, "
                        f"{first}, {count}}}")
        first += count
    ends = ", ".join(_number(v) for v in (curve.x0, curve.x1, curve.y0, curve.y1, curve.dydx0, curve.dydx1))
    return f"{{{len(curve.segments)}, {{{', '.join(segments)}}}, {ends}, {_pieces_name(index)}}}"


def _muscle(m: MuscleConstants) -> str:
    numbers = ", ".join(_number(v) for v in (
        m.max_isometric_force_n, m.optimal_fiber_length_m, m.tendon_slack_length_m, m.parallelogram_height_m,
        m.minimum_fiber_length_m, m.minimum_fiber_length_along_tendon_m, m.max_contraction_velocity,
        m.fiber_damping, m.activation_time_constant_s, m.deactivation_time_constant_s, m.minimum_activation))
    return (f'{{"{m.name}", {_array(m.jaw_point_m)}, {_array(m.fixed_point_m)}, {numbers}, '
            f"{m.active_curve}, {m.passive_curve}, {m.velocity_curve}, {_number(1.0 / m.optimal_fiber_length_m)}, "
            f"{_number(1.0 / (m.optimal_fiber_length_m * m.max_contraction_velocity))}, "
            f"{_number(1.0 / m.activation_time_constant_s)}, {_number(1.0 / m.deactivation_time_constant_s)}}}")


def _law(law: LawConstants) -> str:
    return _array((law.lower, law.upper, law.stiffness, law.damping))


def _path(path: PathConstants) -> str:
    return f"{{{_array(path.cubic)}, {_number(path.length_m)}, {_number(path.end_drop_m)}, {_number(path.end_slope)}}}"


def _damping(damping: DampingConstants) -> str:
    return (f"{{{_array(damping.point_m)}, {_number(damping.translational_n_s_per_m)}, "
            f"{_number(damping.rotational_n_m_s_per_rad)}}}")


def constants_source(k: JawConstants) -> str:
    """jaw_constants.c: the model's numbers."""
    muscles = ",\n    ".join(_muscle(m) for m in k.muscles)
    curves = ",\n    ".join(_curve(c, i) for i, c in enumerate(k.curves))
    pieces = "\n".join(_pieces(c, i) for i, c in enumerate(k.curves))
    head = ", ".join([_number(k.mass_kg), _array(k.com_m), _number(k.inertia_zz_kg_m2), _number(k.inertia_xz_kg_m2),
                      _number(k.inertia_yz_kg_m2), _array(k.centre_m), _path(k.path), _damping(k.damping),
                      _array(k.left_condyle_m),
                      _array(k.right_condyle_m), _array(k.incisor_m), _array(k.gravity_direction),
                      _number(k.gravity_m_s2), _number(k.internal_step_s), _number(k.initial_activation),
                      _law(k.opening), _law(k.protrusion)])
    return (f"/* Constants of the jaw model {k.model_name!r}, written by jawport (SI units). */\n"
            '#include "jaw_model.h"\n\n'
            f"{pieces}\n"
            f"const jm_constants JM_CONSTANTS = {{\n    {head},\n"
            f"    {{\n    {muscles}\n    }},\n    {{\n    {curves}\n    }}\n}};\n")


def model_guid(constants_text: str) -> str:
    digest = hashlib.sha256(constants_text.encode()).digest()
    return "{" + str(uuid.UUID(bytes=digest[:16], version=4)) + "}"


def generated_header(k: JawConstants, guid: str) -> str:
    """jaw_generated.h: sizes, value references and the instantiation token."""
    macros = {"JM_MUSCLE_COUNT": len(k.muscles), "JM_CURVE_COUNT": len(k.curves),
              "JM_MAX_SEGMENTS": max(len(c.segments) for c in k.curves),
              **reference_macros()}
    lines = [f"#define {name} {value}" for name, value in macros.items()]
    return ("/* Sizes and value references of the jaw FMU, written by jawport. */\n"
            "#ifndef JAW_GENERATED_H\n#define JAW_GENERATED_H\n\n" + "\n".join(lines)
            + f'\n#define JM_GUID "{guid}"\n\n#endif\n')


def fixed_file(name: str) -> str:
    return resources.files("jawport.fmu").joinpath("c", name).read_text()


def generate_sources(k: JawConstants) -> GeneratedSources:
    """All C files of the FMU of ``k``."""
    if not k.muscles:
        raise ValueError("a jaw FMU needs at least one muscle")
    constants = constants_source(k)
    guid = model_guid(constants)
    files = {name: fixed_file(name) for name in FIXED_FILES}
    files["jaw_constants.c"] = constants
    files["jaw_generated.h"] = generated_header(k, guid)
    return GeneratedSources(files, guid)
