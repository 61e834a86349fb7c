"""What the FMU holds of each TMJ kind, in one table: the C model file and the header of its working
constants, what the model description says of the joint and of its integrator's substep, and the
model's name in the cross-check package. Keyed by the kind's name (``PortSpec.tmj.kind``, the
constants' ``tmj_kind``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FmuTmjModel:
    """One TMJ kind's C model (``model_file``, ``constants_header``), the model description's words
    for its ``joint`` and its ``substep``, and its ``crosscheck_name``."""

    model_file: str
    constants_header: str
    joint: str
    substep: str
    crosscheck_name: str

    @property
    def c_files(self) -> tuple[str, str]:
        return self.model_file, self.constants_header


_SALOON_JOINT = ("the saloon-door TMJ{tilt} (two coordinates of the two-DOF TMJ behind condyle pins on "
                 "near-vertical axes, coupled to the lateral coordinate tmj_lateral by a C2 blend ramp, with "
                 "leak compensation{path})")
_FORWARD_DIFFERENCES = ("a forward-difference Jacobian, fixed substep internal_step, one model evaluation (the "
                        "dynamics and their six differences) per substep")

FMU_TMJ_MODELS = {
    "two-dof": FmuTmjModel(
        "jaw_model.c", "jaw_two_dof.h",
        "a two-DOF TMJ with a bite contact (JawModel's bite planes: a stiff one-sided law at two bite points, "
        "parameters bite_contact_*; stiffness 0 switches it off)",
        "the analytic Jacobian, fixed substep internal_step, one model evaluation per substep", "Hannam2008TwoDof"),
    "saloon": FmuTmjModel("jaw_saloon.c", "jaw_saloon.h", _SALOON_JOINT.format(tilt="", path=""),
                          _FORWARD_DIFFERENCES, "Hannam2008Saloon"),
    "saloon-path": FmuTmjModel(
        "jaw_saloon.c", "jaw_saloon.h",
        _SALOON_JOINT.format(tilt=" with the path tilt",
                             path="; each pin tilts so that the other condyle follows the articular path"),
        _FORWARD_DIFFERENCES, "Hannam2008SaloonPath"),
}
