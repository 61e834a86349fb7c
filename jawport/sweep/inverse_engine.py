"""The inverse engine: a jaw study of the inverse catalogue on the sample's Peck model.

A sample scales the Peck maximum forces and the jaw damping of the neutral model and may set
the QP's L2 weight (``l2_weight``; default: the study's, as ``jawport inverse`` uses it); the
study's scenario is built from that model and solved step by step
(:func:`jawport.inverse.controller.run_inverse`). Warnings of unmet targets are part of what a
sweep measures, not errors: they are silenced and the outputs say how far the targets were.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping

from jawport.sweep.base import SweepBase
from jawport.sweep.scenarios import inverse_result_outputs
from jawport.sweep.variation import SampleValues, varied_peck_model


def study_scenario(model, name: str, step_s: float, l2: float):
    """The InverseScenario of a jaw study of the catalogue, on ``model``."""
    from jawport.inverse.studies.catalogue import regularisation

    l2 = regularisation(name, "l2", None)[0] if math.isnan(l2) else l2
    if name == "lateral-pterygoid":
        from jawport.inverse.studies.lateral_pterygoid import lateral_pterygoid_scenario

        return lateral_pterygoid_scenario(model, l2=l2, step_s=step_s)
    if name == "artisynth-inverse":
        from jawport.inverse.studies.artisynth_inverse import artisynth_inverse_scenario

        return artisynth_inverse_scenario(model, step_s=step_s, l2=l2)
    from jawport.inverse.studies.bruxism import bruxism_scenario

    return bruxism_scenario(model, name, step_s=step_s, l2=l2)


class InverseSession:
    def __init__(self, base: SweepBase):
        from jawport.models.shipped import hannam2008_folder
        from jawport.porting.artisynth.model import read_artisynth_model

        self.model = read_artisynth_model(hannam2008_folder())
        self.muscles = tuple(m.name for m in self.model.muscles)

    def evaluate(self, values: SampleValues, scenario: str, options: Mapping[str, float]) -> dict[str, float]:
        from jawport.inverse.controller import run_inverse

        model = varied_peck_model(self.model, values)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = run_inverse(study_scenario(model, scenario, options["step_s"], values.scalar("l2_weight")))
        return inverse_result_outputs(result, self.muscles)

    def close(self) -> None:
        pass


def open_session(base: SweepBase) -> InverseSession:
    return InverseSession(base)
