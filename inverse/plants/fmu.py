"""The jaw FMU (FMI 2 co-simulation) as the closed loop's plant: one ``fmi2DoStep`` per step.

The QP's excitations are the FMU's inputs for the step; the FMU integrates it with its own
Millard muscles (activation dynamics), two-DOF TMJ, limits, damping and bite contact. Its
outputs ``tmj_opening``, ``tmj_protrusion`` and their rates give the jaw's motion through the
two-DOF joint of the port the FMU was built from, its ``<muscle>_activation`` outputs the
activations the next step's excitations start from.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from jawport.fmu.forward import muscle_inputs
from jawport.ground.errors import SolverError
from jawport.inverse.plants.motion import JawMotion, two_dof_motion
from jawport.inverse.plants.muscles import port_muscles
from jawport.porting.engines.dart_port import activation_constants
from jawport.porting.ported.port_spec import PortSpec

STATE_OUTPUTS = ("tmj_opening", "tmj_protrusion", "tmj_opening_speed", "tmj_protrusion_speed")


class FmuJawPlant:
    """An FMU of a two-DOF port (``spec``: the port it was built from), instantiated once and
    stepped by the caller."""

    name = "fmu"
    displacement = "trapezoid"  # how a step's end velocity moves the jaw (see jawport.inverse.controller)

    def __init__(self, fmu_path: Path, spec: PortSpec):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.tmj, self.activation_law, self.muscles = spec.tmj, activation_constants(spec), port_muscles(spec)
        description = read_model_description(str(fmu_path))
        references = {v.name: v.valueReference for v in description.modelVariables}
        self.muscle_names = tuple(muscle_inputs(Path(fmu_path)))
        self._inputs = [references[name] for name in self.muscle_names]
        self._outputs = [references[name] for name in STATE_OUTPUTS]
        self._activations = [references[f"{name}_activation"] for name in self.muscle_names]
        self._folder = tempfile.TemporaryDirectory(prefix="jawport-fmu-plant-")
        unzipped = extract(str(fmu_path), unzipdir=self._folder.name)
        self.fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                             modelIdentifier=description.coSimulation.modelIdentifier, instanceName="jawport")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.time_s = 0.0

    def motion(self) -> JawMotion:
        opening, protrusion, opening_speed, protrusion_speed = self.fmu.getReal(self._outputs)
        return two_dof_motion(self.tmj, (opening, protrusion), (opening_speed, protrusion_speed))

    def activations(self) -> np.ndarray:
        """The ``<muscle>_activation`` outputs (the law: the constants of the port it was built from)."""
        return np.array(self.fmu.getReal(self._activations))

    def advance(self, excitations: np.ndarray, step_s: float) -> None:
        from fmpy.fmi1 import FMICallException

        self.fmu.setReal(self._inputs, [float(v) for v in excitations])
        try:
            self.fmu.doStep(self.time_s, step_s)
        except FMICallException as error:
            raise SolverError(f"the FMU stopped the run at t={self.time_s:.4f} s ({error})") from None
        self.time_s += step_s

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()
        self._folder.cleanup()
