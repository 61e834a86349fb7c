"""The named studies of thesis ch. 3-5 (the jaw, the toy, the Arm26 handle) and how --reg/--weight
map onto their regularisation."""

from __future__ import annotations

from typing import TYPE_CHECKING

from jawport.inverse.scenario import InverseScenario
from jawport.inverse.studies.artisynth_inverse import L2 as ARTISYNTH_L2
from jawport.inverse.studies.handle import HANDLE_SCENARIOS
from jawport.inverse.studies.handle import L2 as HANDLE_L2

SCENARIOS = ("toy", "bruxism-molar-out", "bruxism-molar-in", "bruxism-canine-out",
             "bruxism-canine-in", "lateral-pterygoid", "artisynth-inverse", *HANDLE_SCENARIOS)
DEFAULT_L2 = ({"toy": 1e-3, "lateral-pterygoid": 0.1, "artisynth-inverse": ARTISYNTH_L2}
              | {name: HANDLE_L2 for name in HANDLE_SCENARIOS})
BRUXISM_L2 = 0.01
DEFAULT_L1 = 0.05
L2_WITH_L1 = 1e-9

if TYPE_CHECKING:
    from jawport.inverse.opensim.scenario import OpenSimScenario


def regularisation(name: str, reg: str, weight: float | None) -> tuple[float, float]:
    """(l2, l1) for a scenario: L2 uses the weight; L1 adds L2 1e-9 as ch. 5 does."""
    if reg == "l1":
        return L2_WITH_L1, DEFAULT_L1 if weight is None else weight
    default = DEFAULT_L2.get(name, BRUXISM_L2)
    return (default if weight is None else weight), 0.0


def build_scenario(name: str, reg: str = "l2", weight: float | None = None,
                   step_s: float = 0.01) -> InverseScenario | OpenSimScenario:
    """The study's InverseScenario (DART plant), or OpenSimScenario for the Arm26 handle."""
    l2, l1 = regularisation(name, reg, weight)
    if name in HANDLE_SCENARIOS:
        from jawport.inverse.studies.handle import handle_scenario

        return handle_scenario(name, l2=l2, l1=l1, step_s=step_s)
    if name == "toy":
        from jawport.inverse.studies.toy import toy_scenario

        return toy_scenario(step_s=step_s, l2=l2, l1=l1)
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model

    model = read_artisynth_model(hannam2008_folder())
    if name == "artisynth-inverse":
        from jawport.inverse.studies.artisynth_inverse import artisynth_inverse_scenario

        return artisynth_inverse_scenario(model, step_s=step_s, l2=l2, l1=l1)
    if name == "lateral-pterygoid":
        from jawport.inverse.studies.lateral_pterygoid import lateral_pterygoid_scenario

        return lateral_pterygoid_scenario(model, l2=l2, l1=l1, step_s=step_s)
    from jawport.inverse.studies.bruxism import bruxism_scenario

    return bruxism_scenario(model, name, step_s=step_s, l2=l2, l1=l1)
