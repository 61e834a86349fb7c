"""Thesis ch. 5: six lateral-pterygoid compartments, 9 mm left excursion, L1 vs L2."""

from __future__ import annotations

import cvxpy  # noqa: F401 - a test dependency: its absence fails the run
import dartpy  # noqa: F401 - a test dependency: its absence fails the run
import numpy as np
import pytest

from jawport.inverse.controller import run_inverse  # noqa: E402
from jawport.inverse.studies.lateral_pterygoid import COMPARTMENT_NAMES, lateral_pterygoid_scenario  # noqa: E402

L1_WEIGHTS = (0.01, 0.1)
INITIAL = ("ripsm", "rspm")
FINE = ("ripim", "ripsl")


@pytest.fixture(scope="module")
def l2_run(model):
    return run_inverse(lateral_pterygoid_scenario(model, l2=0.1))


@pytest.fixture(scope="module")
def l1_runs(model):
    return {w: run_inverse(lateral_pterygoid_scenario(model, l2=1e-9, l1=w)) for w in L1_WEIGHTS}


def active_counts(result) -> np.ndarray:
    """Compartments above 10 % of the step's largest activation, for steps with any activity."""
    top = result.activations.max(axis=1)
    busy = top > 1e-6
    return (result.activations[busy] > 0.1 * top[busy, None]).sum(axis=1)


def test_model_has_the_six_compartments_with_quarter_and_half_forces(model):
    scenario = lateral_pterygoid_scenario(model)
    assert scenario.muscle_names == COMPARTMENT_NAMES
    forces = {m.name: m.law.max_force_n for m in scenario.muscles}
    for name in ("ripsm", "ripim", "ripsl", "ripil"):
        assert forces[name] == pytest.approx(model.muscle("rip").peck.max_force_n / 4)
    for name in ("rspm", "rspl"):
        assert forces[name] == pytest.approx(model.muscle("rsp").peck.max_force_n / 2)
    assert scenario.body.gravity_m_s2 == (0.0, 0.0, 0.0)


def test_incisor_target_is_9_mm_to_the_left(model):
    scenario = lateral_pterygoid_scenario(model)
    travel = scenario.movement.position_m(scenario.duration_s) - scenario.movement.position_m(0.0)
    assert -travel[2] == pytest.approx(9e-3, abs=1e-6)  # SI z points right
    assert np.hypot(travel[0], travel[1]) < 5e-3  # forward and down along the right articular plane


# Peak times (s) of the L2 0.1 run as measured: every compartment peaks at 0.70-0.74 s.
PEAK_TIMES_S = {"ripsm": 0.74, "ripim": 0.73, "ripsl": 0.74, "ripil": 0.73, "rspm": 0.72, "rspl": 0.70}


def test_no_group_leads_all_compartments_peak_together_at_todays_times(l2_run):
    """A known shortfall (README): the thesis's initial group does not peak before the fine-control
    group; each medial/lateral pair pulls the same way within 0.1 deg, so IPSL peaks with IPSM
    (see inverse/studies/lateral_pterygoid.py)."""
    peaks = {m: float(l2_run.times_s[np.argmax(l2_run.activation(m))]) for m in COMPARTMENT_NAMES}
    print("peak times (s): " + ", ".join(f"{m} {t:.2f}" for m, t in peaks.items()))
    assert peaks == pytest.approx(PEAK_TIMES_S, abs=0.015)
    assert max(peaks[m] for m in INITIAL) >= min(peaks[m] for m in FINE)


def test_l1_activates_fewer_compartments_than_l2(l2_run, l1_runs):
    l2_mean = active_counts(l2_run).mean()
    for weight, run in l1_runs.items():
        assert active_counts(run).mean() < l2_mean, f"L1 weight {weight}"
