"""The jaw FMU as an engine of ``jawport simulate``: constant excitations or a controls file, optional external loads.

Usage::

    from jawport.fmu.forward import fmu_file, simulate_fmu_forward
    run = simulate_fmu_forward(fmu_file("out/"), {"lad": 0.2}, 2.0, 0.005, external_loads=loads)
    run.markers_m["lowerincisor"]     # (n, 3) m, SI frame; run.coordinates["tmj_opening"] rad

FMPy's ``simulate_fmu`` communicates with a co-simulation FMU at its output interval (its
``step_size`` is for model exchange only), so the FMU is run with the output interval set to a
communication step of at most :data:`COMMUNICATION_STEP_S` dividing the report step, and the
outputs are kept at the report times; excitations are the inputs' start values (held).

External loads (OpenSim's ExternalLoads convention) must be one point force on the jaw, its
force in ground and its point a fixed jaw point (in jaw coordinates, constant in time) and
no torque, which is what the FMU's inputs and parameters express: the point becomes the fixed
parameters ``external_force_point_x/y/z`` (the point's ICP position; the jaw frame is ground's
at ICP), the force the input signal ``external_force_x/y/z``. FMPy interpolates an input signal
linearly and sets it at the start of each communication step, which the FMU holds for the step;
the signal is therefore sampled at the steps' midpoints (value at t_k + h/2 given at t_k), the
midpoint rule for the load's impulse, against OpenSim's continuous ``ExternalForce``.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from jawport.fmu.variables import BITE_POINT_NAMES
from jawport.ground.errors import ConversionError, ModelError, SolverError
from jawport.models.types import INCISOR, JAW_BODY, vec3
from jawport.porting.formats.external_loads import GROUND, ExternalLoads
from jawport.porting.ported.forces import TMJ_SIDES, bite_contact_columns, vector_columns

COMMUNICATION_STEP_S = 1e-3
INCISOR_OUTPUTS = tuple(f"{INCISOR}_{axis}" for axis in "xyz")
COORDINATE_OUTPUTS = ("tmj_opening", "tmj_protrusion")
FORCE_INPUTS = tuple(f"external_force_{axis}" for axis in "xyz")
POINT_PARAMETERS = tuple(f"external_force_point_{axis}" for axis in "xyz")


@dataclass(frozen=True, eq=False)
class FmuRun:
    """Sampled outputs of one FMU run (SI, the FMU's ground frame): the lower incisor and the TMJ."""

    times_s: np.ndarray
    markers_m: Mapping[str, np.ndarray]
    coordinates: Mapping[str, np.ndarray]
    communication_step_s: float
    forces: Mapping[str, np.ndarray] = field(default_factory=dict)


def fmu_file(path: Path) -> Path:
    """``path`` itself when it is an ``.fmu``, else the one ``.fmu`` in the folder ``path``."""
    path = Path(path)
    if path.is_dir():
        found = sorted(path.glob("*.fmu"))
        if len(found) != 1:
            raise ConversionError(f"expected one .fmu file in the folder (jawport fmu build -o {path}/NAME.fmu), "
                                  f"found {len(found)}", path)
        return found[0]
    if not path.is_file():
        raise ConversionError("no such FMU or folder", path)
    if path.suffix != ".fmu":
        raise ConversionError(f"engine fmu needs an .fmu, got {path.suffix or 'no suffix'}", path)
    return path


def simulate_fmu_forward(path: Path, excitations: Mapping[str, float], duration_s: float, report_step_s: float,
                         external_loads: ExternalLoads | None = None, controls=None) -> FmuRun:
    """Run the FMU from its start (ICP at rest); see the module docstring. ``controls`` (a
    :class:`~jawport.porting.formats.controls.Controls`, in place of ``excitations``): the excitation
    inputs of each communication step are set to the excitations at its middle."""
    import fmpy
    from fmpy.fmi1 import FMICallException

    step = communication_step(duration_s, report_step_s)
    messages: list[str] = []
    with unusable_fmu_refused(path, messages):
        muscles = muscle_inputs(path)
    start_values = _excitation_values(muscles, excitations)
    signal = None
    if external_loads is not None:
        point = fmu_force_point(external_loads)
        start_values.update(dict(zip(POINT_PARAMETERS, (float(v) for v in point))))
        signal = force_signal(external_loads, duration_s, step, {m: start_values.get(m, 0.0) for m in muscles})
    if controls is not None:
        signal = control_signal(controls, muscles, duration_s, step, external_loads)
    forces = _force_outputs(muscles)
    try:
        with unusable_fmu_refused(path, messages):
            result = fmpy.simulate_fmu(str(path), stop_time=duration_s, step_size=step, output_interval=step,
                                       start_values=start_values, input=signal,
                                       output=[*INCISOR_OUTPUTS, *COORDINATE_OUTPUTS, *forces.values()],
                                       logger=lambda *entry: messages.append(_log_text(entry[-1])))
    except FMICallException as error:
        raise SolverError(_stopped_run_message(str(error), messages)) from None
    kept = _report_rows(np.asarray(result["time"], dtype=float), duration_s, report_step_s)
    incisor = np.column_stack([result[name][kept] for name in INCISOR_OUTPUTS])
    columns = {column: np.asarray(result[output], dtype=float)[kept] for column, output in forces.items()}
    times = np.asarray(result["time"], dtype=float)[kept]
    if external_loads is not None:
        load = next(load for load in external_loads.loads if load.enabled)
        columns.update(vector_columns("external_force", [load.force_at(t) for t in times], magnitude=False))
    coordinates = {name: np.asarray(result[name], dtype=float)[kept] for name in COORDINATE_OUTPUTS}
    contact = fmu_bite_contact(path, start_values)
    if contact is not None:
        columns.update(bite_contact_columns(contact, bite_point_tracks_m(contact, incisor, coordinates["tmj_opening"])))
    return FmuRun(times, {INCISOR: incisor}, coordinates, step, _with_magnitudes(columns))


def fmu_bite_contact(path: Path, start_values: Mapping[str, float]):
    """The FMU's bite contact (:class:`~jawport.joints.two_dof.BiteContact`) of its ``bite_contact_*``
    parameters (their start values, or those given), or None where it has none or it is off."""
    from fmpy import read_model_description

    from jawport.joints.two_dof import BiteContact
    from jawport.models.frames import ARTISYNTH_TO_SI_ROTATION, MM_TO_M, point_from_si
    from jawport.porting.ported.tmj import BITE_MARKERS

    values = {v.name: float(v.start) for v in read_model_description(str(path)).modelVariables
              if v.name.startswith("bite_contact_") and v.start is not None}
    values.update({k: float(v) for k, v in start_values.items() if k in values})
    if not values.get("bite_contact_stiffness"):
        return None
    normal = np.array([values[f"bite_contact_normal_{axis}"] for axis in "xyz"]) @ ARTISYNTH_TO_SI_ROTATION
    points = [point_from_si([values[f"bite_contact_{which}_point_{axis}"] for axis in "xyz"])
              for which in BITE_POINT_NAMES]
    first, second = (vec3(p) for p in points)
    return BiteContact(BITE_MARKERS, (first, second), vec3(normal / np.linalg.norm(normal)),
                       values["bite_contact_stiffness"] * MM_TO_M**2)


def bite_point_tracks_m(contact, incisor_m: np.ndarray, opening_rad: np.ndarray) -> dict[str, np.ndarray]:
    """World tracks (SI) of the bite points of a run from ICP: the jaw's planar pose from the incisor's
    track (its first sample at ICP) and the opening, a rotation by -opening about the SI z axis."""
    from jawport.models.frames import point_to_si

    c, s = np.cos(opening_rad), np.sin(opening_rad)
    rotations = np.stack([np.stack([c, s, 0 * c], -1), np.stack([-s, c, 0 * c], -1),
                          np.stack([0 * c, 0 * c, 1 + 0 * c], -1)], -2)
    shift = incisor_m - rotations @ incisor_m[0]
    return {name: rotations @ point_to_si(point) + shift for name, point in zip(contact.names, contact.points_mm)}


def _stopped_run_message(error: str, messages: list[str]) -> str:
    """Why the FMU's run stopped: the step it discarded, in its own words (FMPy then fails on the call after
    the discarded step, which the FMU refuses in that state), or FMPy's error and the FMU's first message."""
    discarded = next((m for m in messages if "step discarded" in m), None)
    if discarded is not None:
        return f"fmu: {discarded.removeprefix('fmi2DoStep: ').removeprefix('fmi3DoStep: ')}"
    said = f": {messages[0]}" if messages else ""  # the first: why the step failed
    return f"the FMU stopped the run ({error}){said}"


# How FMPy words its refusals of an FMU that cannot be loaded (it raises a plain Exception).
UNUSABLE_FMU_MESSAGES = ("Failed to instantiate", "Failed to load shared library", "Unsupported", "The FMU does not",
                         "Failed to read the modelDescription", "is not a valid")


@contextlib.contextmanager
def unusable_fmu_refused(path: Path, messages: list[str]) -> Iterator[None]:
    """An FMU that is no zip, holds a library that does not load or refuses to be instantiated (a
    GUID that does not match its library) as a :class:`ConversionError` naming it (exit 2)."""
    import zipfile

    try:
        yield
    except zipfile.BadZipFile as error:
        raise ConversionError(f"not an FMU: {error} (a truncated or damaged file?)", path) from None
    except KeyError as error:  # a zip without the FMU's modelDescription.xml
        raise ConversionError(f"not an FMU: {error}", path) from None
    except Exception as error:
        text = " ".join(str(error).split())
        if type(error) is not Exception or not text.startswith(UNUSABLE_FMU_MESSAGES):
            raise
        if text.startswith("Failed to load shared library"):  # name the library, not FMPy's unpack folder
            library = text.split()[5].rstrip(".")
            text = f"its library {Path(library).name} does not load: {text.rsplit(': ', 1)[-1]}"
        said = f" ({messages[0]})" if messages else ""
        raise ConversionError(f"the FMU cannot be run: {text}{said}", path) from None


def _log_text(message) -> str:
    text = message.decode(errors="replace") if isinstance(message, bytes) else str(message)
    return " ".join(text.split())


def _force_outputs(muscles) -> dict[str, str]:
    """``forces.sto`` column -> the FMU output it is (muscle tension and activation, the TMJ forces)."""
    columns = {}
    for name in muscles:
        columns[f"{name}_tension"] = f"{name}_force"
        columns[f"{name}_activation"] = f"{name}_activation"
    for side in TMJ_SIDES:
        columns.update({f"tmj_{side}_force_{axis}": f"tmj_{side}_force_{axis}" for axis in "xyz"})
    return columns


def _with_magnitudes(columns: dict) -> dict:
    for side in TMJ_SIDES:
        vector = np.column_stack([columns[f"tmj_{side}_force_{axis}"] for axis in "xyz"])
        columns[f"tmj_{side}_force_magnitude"] = np.linalg.norm(vector, axis=1)
    return columns


def _report_rows(times: np.ndarray, duration_s: float, report_step_s: float) -> np.ndarray:
    """Indices of the rows at 0, report step, ... and the duration."""
    count = int(np.ceil(duration_s / report_step_s - 1e-9))
    wanted = np.minimum(np.arange(count + 1) * report_step_s, duration_s)
    index = np.searchsorted(times, wanted - 1e-9)
    if np.any(index >= len(times)) or not np.allclose(times[index], wanted, rtol=0, atol=1e-9):
        raise ModelError("the FMU run did not reach every report time")
    return index


def communication_step(duration_s: float, report_step_s: float) -> float:
    if not duration_s > 0 or not 0 < report_step_s <= duration_s:
        raise ModelError(f"need a positive duration ({duration_s}) and 0 < report step ({report_step_s}) <= duration")
    return report_step_s / int(np.ceil(report_step_s / COMMUNICATION_STEP_S - 1e-9))


def muscle_inputs(path: Path) -> list[str]:
    """The FMU's excitation inputs (every input but the external force)."""
    from fmpy import read_model_description

    inputs = [v.name for v in read_model_description(str(path)).modelVariables if v.causality == "input"]
    return [name for name in inputs if name not in FORCE_INPUTS]


def _excitation_values(muscles: list[str], excitations: Mapping[str, float]) -> dict[str, float]:
    """The excitation inputs' start values, by the engines' one rule
    (:func:`~jawport.models.excitations.excitation_values`)."""
    from jawport.models.excitations import excitation_values

    values = excitation_values(muscles, excitations)
    return {name: float(value) for name, value in zip(muscles, values) if name in excitations}


def fmu_force_point(loads: ExternalLoads) -> np.ndarray:
    """The fixed jaw point (m, jaw = ground axes at ICP) of the one point force the FMU can take."""
    enabled = [load for load in loads.loads if load.enabled]
    if len(enabled) != 1:
        raise ModelError(f"the FMU takes one external point force, the external loads hold {len(enabled)} enabled")
    load = enabled[0]
    problems = [text for wrong, text in (
        (load.body != JAW_BODY, f"applied to {load.body!r}, not {JAW_BODY!r}"),
        (load.force_n is None, "no force"),
        (load.torque_n_m is not None, "a torque"),
        (load.force_frame != GROUND, f"its force expressed in {load.force_frame!r}, not ground"),
        (load.point_m is not None and load.point_frame != JAW_BODY, f"its point expressed in {load.point_frame!r}, "
                                                                    f"not in {JAW_BODY!r}"),
        (load.point_m is not None and np.ptp(load.point_m, axis=0).max(initial=0.0) > 0, "a point that moves"),
    ) if wrong]
    if problems:
        raise ModelError(f"the FMU cannot apply external force {load.name!r}: it has {', '.join(problems)} (the FMU "
                         "takes a ground-frame force at a fixed jaw point)")
    return np.zeros(3) if load.point_m is None else load.point_m[0]


def force_signal(loads: ExternalLoads, duration_s: float, step_s: float,
                 held: Mapping[str, float] | None = None) -> np.ndarray:
    """FMPy input rows: at each communication point t_k the force at the step's midpoint t_k + h/2,
    and the inputs ``held`` (the excitations) at their constant values."""
    load = next(load for load in loads.loads if load.enabled)
    times = np.arange(int(np.ceil(duration_s / step_s - 1e-9)) + 1) * step_s
    return force_rows(times, np.array([load.force_at(t + 0.5 * step_s) for t in times]), held)


def control_signal(controls, muscles: list[str], duration_s: float, step_s: float,
                   loads: ExternalLoads | None = None) -> np.ndarray:
    """FMPy input rows: at each communication point t_k every excitation input at the controls' value at
    the step's midpoint t_k + h/2, and the force inputs at the load's value there (0 without ``loads``:
    FMPy warns of each input a signal leaves out)."""
    excitation_at = controls.schedule(muscles)
    times = np.arange(int(np.ceil(duration_s / step_s - 1e-9)) + 1) * step_s
    excitations = np.array([excitation_at(t + 0.5 * step_s) for t in times]).reshape(len(times), len(muscles))
    columns = dict(zip(muscles, excitations.T))
    forces = np.zeros((len(times), len(FORCE_INPUTS)))
    if loads is not None:
        load = next(load for load in loads.loads if load.enabled)
        forces = np.array([load.force_at(t + 0.5 * step_s) for t in times]).reshape(len(times), len(FORCE_INPUTS))
    columns.update(zip(FORCE_INPUTS, forces.T))
    rows = np.zeros(len(times), dtype=[("time", np.float64), *((name, np.float64) for name in columns)])
    rows["time"] = times
    for name, values in columns.items():
        rows[name] = values
    return rows


def force_rows(times_s: np.ndarray, forces_n: np.ndarray, held: Mapping[str, float] | None = None) -> np.ndarray:
    """FMPy input rows: the force inputs (n x 3, N, ground frame) at ``times_s`` and every input of
    ``held`` at its constant value (FMPy warns of each input a signal leaves out)."""
    held = dict(held or {})
    names = (*held, *FORCE_INPUTS)
    rows = np.zeros(len(times_s), dtype=[("time", np.float64), *((name, np.float64) for name in names)])
    rows["time"] = times_s
    for name, value in held.items():
        rows[name] = value
    for k, name in enumerate(FORCE_INPUTS):
        rows[name] = forces_n[:, k]
    return rows
