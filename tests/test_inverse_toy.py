"""Thesis ch. 3 toy: movement and reaction-force targets together (DART plant, cvxpy QP)."""

from __future__ import annotations

import cvxpy  # noqa: F401 - a test dependency: its absence fails the run
import dartpy  # noqa: F401 - a test dependency: its absence fails the run
import numpy as np
import pytest

from jawport.inverse.controller import run_inverse  # noqa: E402
from jawport.inverse.studies.toy import toy_scenario  # noqa: E402


@pytest.fixture(scope="module")
def toy_run():
    return run_inverse(toy_scenario(step_s=0.01))


def test_only_muscles_3_and_6_are_active(toy_run):
    others = [toy_run.activation(f"muscle{k}") for k in (1, 2, 4, 5)]
    assert max(float(a.max()) for a in others) < 0.05
    assert toy_run.activation("muscle3")[-1] > 0.5
    assert toy_run.activation("muscle6")[-1] > 0.5


def test_peak_activations_match_the_thesis(toy_run):
    # thesis ch. 3: muscle 3 at 96 %, muscle 6 at 78.1 % when both goals peak (t = 5 s)
    assert toy_run.times_s[-1] == pytest.approx(5.0)
    assert toy_run.activation("muscle3")[-1] == pytest.approx(0.96, abs=0.05)
    assert toy_run.activation("muscle6")[-1] == pytest.approx(0.781, abs=0.05)


def test_reaction_force_reaches_50_newtons(toy_run):
    assert toy_run.force("plane")[-1] == pytest.approx(50.0, abs=1.0)
    assert np.max(np.abs(toy_run.force("plane") - toy_run.force_goals_n[:, 0])) < 1.0


def test_body_tracks_the_50_cm_movement(toy_run):
    assert np.max(np.linalg.norm(toy_run.tracked_m - toy_run.target_m, axis=1)) < 0.01
    np.testing.assert_allclose(toy_run.tracked_m[-1], [0.0, 0.5, 0.5], atol=0.01)


def test_body_stays_on_the_inclined_plane(toy_run):
    normal = np.array([0.0, -1.0, 1.0]) / np.sqrt(2.0)
    assert np.max(np.abs(toy_run.tracked_m @ normal)) < 1e-4
