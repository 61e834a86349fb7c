"""OpenSim's CMC tutorial motion (Arm26 elbow flexion) as a study of the QP on an OpenSim model.

``prescribed=True`` poses each frame as OpenSim's Static Optimization poses it (same states,
same accelerations, the muscles' own activation bounds, L2); otherwise OpenSim simulates Arm26
forward and the QP tracks the motion step by step (one step per motion frame), as CMC does.
"""

from __future__ import annotations

from jawport.inverse.opensim.scenario import DEFAULT_L2, CoordinateGoal, OpenSimModelSpec, OpenSimScenario
from jawport.inverse.scenario import Regularisation
from jawport.inverse.studies.handle import arm26_model_path, arm26_motion_path

LOWPASS_HZ = 6.0


def tutorial_scenario(prescribed: bool, l2: float = DEFAULT_L2, duration_s: float | None = None) -> OpenSimScenario:
    name = "arm26-tutorial-" + ("prescribed" if prescribed else "tracking")
    return OpenSimScenario(name, OpenSimModelSpec(arm26_model_path()),
                           coordinates=CoordinateGoal(arm26_motion_path(), lowpass_hz=LOWPASS_HZ),
                           regularisation=Regularisation(l2=l2), duration_s=duration_s, prescribed=prescribed)
