"""Run a jaw FMU with FMPy under constant excitations; the incisor path comes back in mm.

The excitations are the inputs' start values (held constant, as ``tests/test_fmu.py`` drives
the FMU); the communication step is the caller's.
"""

from __future__ import annotations

import numpy as np

INCISOR_OUTPUTS = ("lowerincisor_x", "lowerincisor_y", "lowerincisor_z")


def simulate_fmu_incisor(fmu_path, excitations: dict, duration_s: float, step_s: float):
    """(times s, incisor displacement from the start (n, 3) mm, SI axes) of an FMU run."""
    import fmpy

    result = fmpy.simulate_fmu(str(fmu_path), stop_time=duration_s, step_size=step_s, output_interval=step_s,
                               start_values={k: float(v) for k, v in excitations.items()},
                               output=list(INCISOR_OUTPUTS))
    incisor = np.column_stack([result[name] for name in INCISOR_OUTPUTS])
    return np.asarray(result["time"], dtype=float), 1e3 * (incisor - incisor[0])
