"""The DART port engine: one skeleton per worker, the sample's muscles and TMJ map per sample.

A sample's ported model (:func:`jawport.sweep.variation.varied_port`) becomes a new SI
description; the DART port keeps the worker's skeleton (the sample changes no body) and builds
the sample's muscle tables (one Hermite table per distinct curve) and articular-path map.
"""

from __future__ import annotations

from collections.abc import Mapping

from jawport.models.types import INCISOR
from jawport.sweep.base import SweepBase, port_base
from jawport.sweep.scenarios import EXTERNAL_LOADS, FORWARD_SCENARIOS, REPORT_STEP_S, incisor_outputs
from jawport.sweep.variation import SampleValues, varied_port


class DartSession:
    """The base port and the DART skeleton the samples share."""

    def __init__(self, base: SweepBase):
        from jawport.models.shipped import hannam2008_folder
        from jawport.porting.artisynth.model import read_artisynth_model
        from jawport.porting.engines.dart_port import DartPort

        self.base = port_base(read_artisynth_model(hannam2008_folder()), base)
        self.skeleton = DartPort.from_ported(self.base.ported).skeleton
        self.loads = base.external_loads

    def evaluate(self, values: SampleValues, scenario: str, options: Mapping[str, float]) -> dict[str, float]:
        from jawport.porting.engines.dart_port import DartPort, simulate_dart_port
        from jawport.porting.ported.port_spec import port_spec

        port = DartPort.from_spec(port_spec(varied_port(self.base, values)), self.skeleton)
        run = simulate_dart_port(port, FORWARD_SCENARIOS[scenario], options["duration_s"],
                                 report_step_s=REPORT_STEP_S, markers=(INCISOR,),
                                 external_loads=self.loads if scenario == EXTERNAL_LOADS else None)
        return incisor_outputs(run.markers_m[INCISOR], "dart")

    def close(self) -> None:
        pass


def open_session(base: SweepBase) -> DartSession:
    return DartSession(base)
