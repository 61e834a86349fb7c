"""Thesis ch. 4: grinding with movement, bite-force and posterior-constraint goals (Table 1)."""

from __future__ import annotations

import warnings

import cvxpy  # noqa: F401 - a test dependency: its absence fails the run
import dartpy  # noqa: F401 - a test dependency: its absence fails the run
import numpy as np
import pytest

from jawport.inverse.controller import InverseWarning, run_inverse  # noqa: E402
from jawport.inverse.studies.bruxism import CASES, INITIATION_S, POSTERIOR_NAME, bruxism_scenario  # noqa: E402
from jawport.models.shipped import hannam2008_folder  # noqa: E402
from jawport.porting.artisynth.model import read_artisynth_model  # noqa: E402

CLOSERS = ("lat", "rat", "lmt", "rmt", "lpt", "rpt", "lsm", "rsm", "ldm", "rdm", "lmp", "rmp")
# Mean activations during the molar-out movement, as measured (the masseter does not lead there).
MOLAR_OUT_LAT_MEAN = 0.820
MOLAR_OUT_LSM_MEAN = 0.712


@pytest.fixture(scope="module")
def runs():
    model = read_artisynth_model(hannam2008_folder())
    return {name: run_inverse(bruxism_scenario(model, name, step_s=0.01)) for name in CASES}


def during_movement(result):
    return result.times_s > INITIATION_S + 1e-9


@pytest.mark.parametrize("name", list(CASES))
def test_bite_force_goal_is_met_within_2_percent(runs, name):
    r = runs[name]
    moving = during_movement(r)
    error = np.abs(r.force("bite")[moving] / r.force_goals_n[moving, 0] - 1.0)
    assert error.max() < 0.02


@pytest.mark.parametrize("name", list(CASES))
def test_posterior_force_follows_table_1_within_10_percent(runs, name):
    r = runs[name]
    moving = during_movement(r)
    goal = r.force_goals_n[moving, 1]
    first, last = CASES[name].posterior_n
    assert goal[-1] == pytest.approx(last, rel=1e-3)
    assert abs(goal[0] - first) < 0.02 * abs(last - first) + 0.1
    assert np.max(np.abs(r.force(POSTERIOR_NAME)[moving] / goal - 1.0)) < 0.10


@pytest.mark.parametrize("name", list(CASES))
def test_masseter_precondition_is_exact(runs, name):
    r = runs[name]
    np.testing.assert_allclose(r.activation("ldm"), r.activation("lsm"), atol=1e-6)
    np.testing.assert_allclose(r.activation("lsm"), 2.0 * r.activation("rsm"), atol=1e-6)
    np.testing.assert_allclose(r.activation("rsm"), r.activation("rdm"), atol=1e-6)
    assert r.activation("lsm")[during_movement(r)].min() > 0.3


def closer_means(result) -> dict[str, float]:
    moving = during_movement(result)
    return {m: float(result.activation(m)[moving].mean()) for m in CLOSERS}


@pytest.mark.parametrize("name", [name for name in CASES if name != "bruxism-molar-out"])
def test_working_side_masseter_is_the_most_activated_closer(runs, name):
    means = closer_means(runs[name])
    top = max(means, key=means.get)
    assert top in ("lsm", "ldm"), f"{name}: {top} {means[top]:.3f} > left masseter {means['lsm']:.3f}"


def test_molar_out_left_anterior_temporalis_leads_the_masseter_at_todays_figures(runs):
    """A known shortfall (README): friction 0.3 x 200 N and the 110 N posterior goal of Table 1
    together need the left anterior temporalis; the thesis's own run reached only 74 N on the
    posterior wall (see inverse/studies/bruxism.py)."""
    means = closer_means(runs["bruxism-molar-out"])
    print(f"molar-out: lat {means['lat']:.3f}, lsm {means['lsm']:.3f}")
    assert max(means, key=means.get) == "lat"
    assert means["lat"] == pytest.approx(MOLAR_OUT_LAT_MEAN, abs=0.02)
    assert means["lsm"] == pytest.approx(MOLAR_OUT_LSM_MEAN, abs=0.02)


def test_molar_inwards_right_temporalis_rises_while_left_falls(runs):
    r = runs["bruxism-molar-in"]
    moving = np.flatnonzero(during_movement(r))
    first, last = moving[0], moving[-1]
    right = sum(r.activation(m) for m in ("rat", "rmt", "rpt"))
    left = sum(r.activation(m) for m in ("lat", "lmt", "lpt"))
    assert right[last] > right[first] + 0.05
    assert left[last] < left[first] - 0.05


@pytest.mark.parametrize("name", list(CASES))
def test_incisor_tracks_the_grinding_path(runs, name):
    r = runs[name]
    assert np.max(np.linalg.norm(r.tracked_m - r.target_m, axis=1)) < 2e-4


@pytest.fixture(scope="module")
def molar_out_variants():
    model = read_artisynth_model(hannam2008_folder())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InverseWarning)  # the unseen friction misses goals
        return {
            "none": run_inverse(bruxism_scenario(model, "bruxism-molar-out", friction=False)),
            "after": run_inverse(bruxism_scenario(model, "bruxism-molar-out", friction_seen_by_solver=False)),
        }


def test_friction_needs_extra_lateral_effort(runs, molar_out_variants):
    moving = during_movement(runs["bruxism-molar-out"])
    with_friction = runs["bruxism-molar-out"].activation("rip")[moving].mean()
    without = molar_out_variants["none"].activation("rip")[moving].mean()
    assert with_friction > without + 0.1


def test_friction_unseen_by_the_solver_disturbs_the_force_goals(runs, molar_out_variants):
    seen, after = runs["bruxism-molar-out"], molar_out_variants["after"]
    moving = during_movement(seen)
    def worst(r):
        return np.max(np.abs(r.force(POSTERIOR_NAME)[moving] - r.force_goals_n[moving, 1]))
    assert worst(after) > 5.0 * worst(seen)
