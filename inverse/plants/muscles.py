"""The muscles of a port as the controller's muscles: each port's straight-line Millard muscle
(SI points at ICP, its fitted parameters), for a closed loop whose QP models its plant's muscles."""

from __future__ import annotations

from jawport.inverse.scenario import MuscleSpec
from jawport.porting.ported.port_spec import PortSpec


def port_muscles(spec: PortSpec) -> tuple[MuscleSpec, ...]:
    return tuple(MuscleSpec(m.name, m.fixed_point_m, m.jaw_point_m, m.millard) for m in spec.muscles)
