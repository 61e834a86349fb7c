"""libcosim (libcosimpy, the Open Simulation Platform's co-simulation library) runs every FMI 2
variant ``jawport fmu build`` makes (one per TMJ: two-DOF, saloon door, saloon door with the path
tilt) with an observer on the incisor outputs, and gets FMPy's outputs within 1e-12 m at the
same communication points and the same excitations (the maximal opening).

libcosim counts time in integer nanoseconds: its communication points are t_k = k h_ns / 1e9 s
and its steps t_(k+1) - t_k, which differ from FMPy's ``simulate_fmu`` grid (t_k = k h) by an
ulp here and there. FMPy driven on libcosim's points gets the same outputs bit for bit. On
``simulate_fmu``'s own grid the saloon door, whose lateral coordinate grows from 1e-8 rad under
the symmetric openers, carries those ulps to 7e-11 m in 0.3 s (the two-DOF FMU 3e-17 m): that
figure is pinned below 1e-9 m, the tolerance of the other importer comparisons.

libcosim's observers read the outputs after each step, and the variables' start values (in
Initialization Mode, as libcosim does), so the FMI 2 layer must let fmi2GetReal read any
variable there, as the Reference-FMUs do.
"""

from __future__ import annotations

import numpy as np
import pytest
from cosim_run import cosim_fmu_run
from fmu_instance import FmuInstance

from jawport.fmu.tmj_models import FMU_TMJ_MODELS
from jawport.models.excitations import THESIS_OPENERS

OPENERS = dict.fromkeys(THESIS_OPENERS, 1.0)
INCISOR = ("lowerincisor_x", "lowerincisor_y", "lowerincisor_z")
STEP_S = 1e-3
STEPS = 300
TOLERANCE_M = 1e-12
# FMPy's simulate_fmu grid against libcosim's (see above), m.
GRID_TOLERANCE_M = 1e-9
# The incisor moves at least this far (m) in the run: the comparison is of a moving jaw.
LEAST_TRAVEL_M = 0.01


@pytest.fixture(scope="module", params=sorted(FMU_TMJ_MODELS))
def fmi2_fmu(request, rest_length_fmus, saloon_fmu):
    """The FMI 2 FMU of each TMJ the FMU generator realises."""
    if request.param == "two-dof":
        return rest_length_fmus[2].path
    return saloon_fmu(request.param, 2).path


def _nanosecond_points(step_s: float, steps: int) -> np.ndarray:
    """libcosim's communication points: integer nanoseconds, in seconds."""
    return np.arange(steps + 1) * int(round(step_s * 1e9)) / 1e9


def _fmpy_on_points(path, points) -> np.ndarray:
    """The incisor after each step of FMPy's FMU2Slave from points[k] to points[k + 1]."""
    from types import SimpleNamespace

    instance = FmuInstance(SimpleNamespace(path=path), 2, logging=False)
    try:
        instance.set(OPENERS)
        instance.initialize()
        rows = []
        for start, end in zip(points[:-1], points[1:]):
            instance.step(float(start), float(end - start))
            rows.append(instance.get(INCISOR))
        return np.asarray(rows)
    finally:
        instance.free()


def _fmpy_simulated(path) -> np.ndarray:
    import fmpy

    result = fmpy.simulate_fmu(str(path), stop_time=STEPS * STEP_S, step_size=STEP_S, output_interval=STEP_S,
                               start_values=OPENERS, output=list(INCISOR))
    return np.column_stack([result[name] for name in INCISOR])


@pytest.fixture(scope="module")
def observed(fmi2_fmu):
    return cosim_fmu_run(fmi2_fmu, OPENERS, INCISOR, STEP_S, STEPS)


def test_libcosim_observes_the_incisor_fmpy_computes_on_the_same_points(fmi2_fmu, observed):
    reference = _fmpy_on_points(fmi2_fmu, _nanosecond_points(STEP_S, STEPS))
    assert observed.shape == (STEPS, 3)
    assert np.linalg.norm(reference[-1] - observed[0]) > LEAST_TRAVEL_M
    np.testing.assert_allclose(observed, reference, rtol=0, atol=TOLERANCE_M)


def test_libcosim_follows_fmpys_simulate_fmu_within_the_importer_tolerance(fmi2_fmu, observed):
    np.testing.assert_allclose(observed, _fmpy_simulated(fmi2_fmu)[1:], rtol=0, atol=GRID_TOLERANCE_M)
