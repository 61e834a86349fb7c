"""The variables of the jaw FMU: one table for the C value references and modelDescription.xml.

Inputs are the muscle excitations (named after the muscles, 0..1); outputs are SI values in
the SI frame of :mod:`jawport.models.frames` (x anterior, y up, z right). The TMJ reaction
outputs are the wrench the joint exerts on the jaw (the constraint force of the reduced
model plus the coordinate force laws, i.e. the soft limits), split between the two condyle
points: the two forces sum to the wrench's force, their moments about the joint centre equal
its moment perpendicular to the intercondylar axis, and they share the force along that axis
equally. The jaw damping is not part of them: as in ArtiSynth it is frame damping, a force at
a jaw point and a torque that act on the jaw from ground, not through the joint; it is set by
the parameters ``translational_damping`` and ``rotational_damping``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

Causality = Literal["parameter", "input", "output", "independent"]
Variability = Literal["fixed", "tunable", "continuous"]

TIME_REFERENCE = 0
EXCITATION_REFERENCE = 1
PARAMETER_REFERENCE = 100
STATE_REFERENCE = 200
ACTIVATION_REFERENCE = 300
FORCE_REFERENCE = 400
MAX_MUSCLES = 99

# (name, C macro suffix, unit, description); in value-reference order from STATE_REFERENCE.
STATE_OUTPUTS = (
    ("tmj_opening", "OPENING", "rad", "TMJ opening angle about the intercondylar axis"),
    ("tmj_protrusion", "PROTRUSION", "m", "forward travel of the TMJ centre along its path"),
    ("tmj_opening_speed", "OPENING_SPEED", "rad/s", "rate of tmj_opening"),
    ("tmj_protrusion_speed", "PROTRUSION_SPEED", "m/s", "rate of tmj_protrusion"),
)
VECTOR_OUTPUTS = (
    ("lowerincisor", "INCISOR", "m", "lower-incisor point position"),
    ("tmj_left_force", "LEFT_FORCE", "N",
     "force of the TMJ on the jaw at the left condyle (its share of the joint's resultant wrench: "
     "constraint and coordinate limit forces, not the jaw damping)"),
    ("tmj_right_force", "RIGHT_FORCE", "N",
     "force of the TMJ on the jaw at the right condyle (its share of the joint's resultant wrench: "
     "constraint and coordinate limit forces, not the jaw damping)"),
)
# (name, C macro suffix, unit, variability, description)
PARAMETERS = (
    ("gravity", "GRAVITY", "m/s2", "tunable", "magnitude of gravity (downwards)"),
    ("translational_damping", "TRANSLATIONAL_DAMPING", "N.s/m", "tunable",
     "jaw damping: force -translational_damping times the velocity of the damped jaw point (jaw frame origin)"),
    ("rotational_damping", "ROTATIONAL_DAMPING", "N.m.s/rad", "tunable",
     "jaw damping: torque -rotational_damping times the jaw's angular velocity"),
    ("internal_step", "INTERNAL_STEP", "s", "fixed", "longest internal integration substep"),
    ("initial_activation", "INITIAL_ACTIVATION", "1", "fixed", "activation of every muscle at the start"),
)

UNITS = {  # SI base-unit exponents of each unit used
    "s": {"s": 1}, "m": {"m": 1}, "rad": {"rad": 1}, "m/s": {"m": 1, "s": -1},
    "rad/s": {"rad": 1, "s": -1}, "N": {"kg": 1, "m": 1, "s": -2}, "m/s2": {"m": 1, "s": -2},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1}, "N.s/m": {"kg": 1, "s": -1}, "1": {},
}


@dataclass(frozen=True)
class FmuVariable:
    name: str
    value_reference: int
    causality: Causality
    variability: Variability
    unit: str | None
    description: str
    start: float | None = None

    @property
    def initial(self) -> str | None:
        if self.causality == "parameter":
            return "exact"
        return "calculated" if self.causality == "output" else None


def fmu_variables(muscle_names: Sequence[str], parameter_defaults: dict[str, float]) -> tuple[FmuVariable, ...]:
    """Every variable, in value-reference order."""
    if len(muscle_names) > MAX_MUSCLES:
        raise ValueError(f"at most {MAX_MUSCLES} muscles fit the value-reference layout")
    time = FmuVariable("time", TIME_REFERENCE, "independent", "continuous", "s", "simulation time")
    inputs = tuple(FmuVariable(name, EXCITATION_REFERENCE + i, "input", "continuous", "1",
                               f"excitation of muscle {name}", 0.0) for i, name in enumerate(muscle_names))
    parameters = tuple(FmuVariable(name, PARAMETER_REFERENCE + i, "parameter", variability, unit, text,
                                   float(parameter_defaults[name]))
                       for i, (name, _, unit, variability, text) in enumerate(PARAMETERS))
    return (time, *inputs, *parameters, *_outputs(muscle_names))


def _outputs(muscle_names: Sequence[str]) -> tuple[FmuVariable, ...]:
    states = [FmuVariable(name, STATE_REFERENCE + i, "output", "continuous", unit, text)
              for i, (name, _, unit, text) in enumerate(STATE_OUTPUTS)]
    reference = STATE_REFERENCE + len(STATE_OUTPUTS)
    vectors = []
    for name, _, unit, text in VECTOR_OUTPUTS:
        for axis in "xyz":
            vectors.append(FmuVariable(f"{name}_{axis}", reference, "output", "continuous", unit, f"{text}, {axis}"))
            reference += 1
    activations = [FmuVariable(f"{name}_activation", ACTIVATION_REFERENCE + i, "output", "continuous", "1",
                               f"activation of muscle {name}") for i, name in enumerate(muscle_names)]
    forces = [FmuVariable(f"{name}_force", FORCE_REFERENCE + i, "output", "continuous", "N",
                          f"tendon force of muscle {name} (tension)") for i, name in enumerate(muscle_names)]
    return (*states, *vectors, *activations, *forces)


def reference_macros() -> dict[str, int]:
    """The JM_VR_* macros of jaw_generated.h."""
    macros = {"JM_VR_TIME": TIME_REFERENCE, "JM_VR_EXCITATION": EXCITATION_REFERENCE,
              "JM_VR_ACTIVATION": ACTIVATION_REFERENCE, "JM_VR_FORCE": FORCE_REFERENCE}
    macros.update({f"JM_VR_{suffix}": PARAMETER_REFERENCE + i for i, (_, suffix, *_) in enumerate(PARAMETERS)})
    macros.update({f"JM_VR_{suffix}": STATE_REFERENCE + i for i, (_, suffix, *_) in enumerate(STATE_OUTPUTS)})
    first = STATE_REFERENCE + len(STATE_OUTPUTS)
    macros.update({f"JM_VR_{suffix}": first + 3 * i for i, (_, suffix, *_) in enumerate(VECTOR_OUTPUTS)})
    return macros
