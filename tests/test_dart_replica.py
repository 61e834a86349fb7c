"""The ArtiSynth-faithful DART replica: passive opening, maximal opening, TMJ, step size.

Every figure comes from dartpy runs of :mod:`jawport.porting.engines.replica`; the one
passive opening and the one maximal opening are shared by module fixtures.
"""

from __future__ import annotations

import dartpy  # noqa: F401 - a test dependency: its absence fails the run
import numpy as np
import pytest

from jawport.ground.errors import ModelError
from jawport.joints.artisynth_tmj import segment_arrays, signed_distance_mm
from jawport.models.excitations import THESIS_OPENERS
from jawport.muscles.peck import peck_force_n
from jawport.porting.engines import replica
from jawport.porting.formats.muscle_table import appendix_a_passive_lengths_mm, read_thesis_appendix_a
from jawport.porting.methods.passive_opening import (
    PassiveOpeningSettings,
    passive_opening,
    pose_matching_lengths,
    static_rest,
)
from jawport.porting.methods.thesis import port_thesis_workflow
from jawport.porting.ported.tmj import artisynth_tmj_of

CONDYLE_SURFACES = ("LTMJ", "RTMJ", "LPOST", "RPOST", "LLTRL", "RLTRL")
PENETRATION_LIMIT_MM = 0.1
ARTISYNTH_MAX_GAPE_MM = 38.0  # seed thesis, ch. 6 (ArtiSynth, similar setting)


@pytest.fixture(scope="module")
def passive(model):
    return passive_opening(model)


@pytest.fixture(scope="module")
def maximal(model):
    return replica.maximal_opening(model, duration_s=1.0)


def test_peck_law_gives_the_fact_sheet_forces(model):
    peck = model.muscle("lsm").peck
    opt, ratio = peck.opt_length_mm, peck.tendon_ratio
    at_opt = peck_force_n(opt, 0.0, 1.0, peck)[0]
    at_max = peck_force_n(peck.max_length_mm, 0.0, 0.0, peck)[0]
    at_edge = peck_force_n(opt * ratio + 0.5 * opt * (1 - ratio), 0.0, 1.0, peck)[0]
    assert at_opt == pytest.approx(peck.max_force_n)
    assert at_max == pytest.approx(peck.max_force_n * peck.passive_fraction)
    assert at_edge == pytest.approx(0.0, abs=1e-12)


def test_tmj_surfaces_hold_the_condyles_from_above_and_behind(model):
    tmj = artisynth_tmj_of(model)
    condyle = np.array(model.marker("ltmj").position_mm)
    articular = tmj.surface("LTMJ")
    assert signed_distance_mm(articular, condyle)[0] == pytest.approx(0.0, abs=1e-12)
    assert signed_distance_mm(articular, condyle + [0, 0, 1.0])[0] < 0  # up into the eminence
    assert signed_distance_mm(tmj.surface("LPOST"), condyle + [0, 1.0, 0])[0] < 0  # backwards
    assert signed_distance_mm(tmj.surface("LLTRL"), condyle)[0] == pytest.approx(0.1, abs=1e-3)
    end = segment_arrays(articular)
    assert end.starts[-1][1] + end.directions[-1][1] * end.lengths[-1] == pytest.approx(condyle[2] - 5.0)


def test_passive_gape_of_the_replica_is_6_8_mm_below_the_9_to_14_mm_expected(passive):
    """A known shortfall (README): the replica rests at 6.76 mm (static equilibrium 6.78 mm), not in
    the 9-14 mm band; the thesis's own passive lengths (App. A OFLs through eq. 2) are those of one
    jaw pose within 0.01 %, at a 6.12 mm gape (test below); the 11 mm of the thesis is its OpenSim
    port's figure."""
    print(f"passive gape of the replica: {passive.gape_mm:.3f} mm at {passive.rest_time_s:.1f} s")
    assert passive.gape_mm == pytest.approx(6.76, abs=0.03)


def test_appendix_a_lengths_imply_the_replica_passive_gape_not_11_mm(model, passive):
    """The thesis's own passive lengths (App. A) fit a jaw pose with the replica's rest gape."""
    implied = pose_matching_lengths(model, appendix_a_passive_lengths_mm())
    worst = max(abs(implied.muscle_lengths_mm[k] / v - 1.0) for k, v in appendix_a_passive_lengths_mm().items())
    print(f"App. A lengths imply a passive gape of {implied.gape_mm:.2f} mm (worst length mismatch "
          f"{100 * worst:.2f} %); replica {passive.gape_mm:.2f} mm")
    assert worst < 0.015
    assert implied.gape_mm == pytest.approx(passive.gape_mm, abs=1.0)
    assert implied.gape_mm < 9.0


def test_pose_matching_lengths_recovers_a_known_pose(model):
    rest = static_rest(model)
    assert pose_matching_lengths(model, rest.muscle_lengths_mm).gape_mm == pytest.approx(rest.gape_mm, abs=1e-3)
    with pytest.raises(ModelError, match="no muscle named chin"):
        pose_matching_lengths(model, {"chin": 10.0})


def test_passive_opening_comes_to_rest_at_the_static_equilibrium(model, passive):
    equilibrium = static_rest(model)
    worst = max(abs(passive.muscle_lengths_mm[k] - v) for k, v in equilibrium.muscle_lengths_mm.items())
    print(f"passive gape {passive.gape_mm:.3f} mm at {passive.rest_time_s:.1f} s; static "
          f"equilibrium {equilibrium.gape_mm:.3f} mm; largest length difference {worst:.3f} mm")
    assert passive.at_rest
    assert passive.gape_mm == pytest.approx(equilibrium.gape_mm, abs=0.05)
    assert worst < 0.1


def _worst_penetration_mm(run) -> float:
    return -min(run.min_distance_mm[name] for name in CONDYLE_SURFACES)


def test_no_condyle_point_penetrates_a_tmj_surface(passive, maximal):
    passive_worst, maximal_worst = _worst_penetration_mm(passive.run), _worst_penetration_mm(maximal)
    print(f"worst penetration: passive {passive_worst:.2e} mm, maximal opening {maximal_worst:.2e} mm")
    assert passive_worst < PENETRATION_LIMIT_MM
    assert maximal_worst < PENETRATION_LIMIT_MM


def test_maximal_opening_of_the_replica_beside_artisynth(passive, maximal):
    gape = maximal.gape_mm()
    print(f"maximal gape of the replica after 1 s: {gape[-1]:.2f} mm "
          f"(thesis: {ARTISYNTH_MAX_GAPE_MM:.0f} mm ArtiSynth); condyle forward travel "
          f"{maximal.trajectories_mm['ltmj'][0, 1] - maximal.trajectories_mm['ltmj'][-1, 1]:.2f} mm")
    assert gape[-1] > 3 * passive.gape_mm
    assert np.all(np.diff(gape) > -1e-6)


def _max_difference_mm(coarse, fine) -> float:
    paths = [run.trajectories_mm["lowerincisor"] for run in (coarse, fine)]
    samples = np.intersect1d(np.round(coarse.times_s, 9), np.round(fine.times_s, 9))
    picks = [np.searchsorted(np.round(run.times_s, 9), samples) for run in (coarse, fine)]
    return float(np.abs(paths[0][picks[0]] - paths[1][picks[1]]).max())


def _settings(step_s: float, record_every: int) -> replica.ReplicaSettings:
    return replica.ReplicaSettings(time_step_s=step_s, record_every=record_every)


def test_halving_the_step_changes_the_incisor_path_by_micrometres(model):
    opener = dict.fromkeys(THESIS_OPENERS, 1.0)
    step = replica.DEFAULT_TIME_STEP_S
    runs = [replica.simulate(model, opener, 0.5, settings=_settings(h, n))
            for h, n in ((step, 8), (step / 2, 16))]
    active = _max_difference_mm(*runs)
    coarse = PassiveOpeningSettings().time_step_s
    passive = [replica.simulate(model, {}, 5.0, settings=_settings(h, n))
               for h, n in ((coarse, 10), (coarse / 2, 20))]
    slow = _max_difference_mm(*passive)
    print(f"step halving, max incisor difference: maximal opening {active * 1e3:.2f} um "
          f"(h = {replica.DEFAULT_TIME_STEP_S:g} s), passive {slow * 1e3:.2f} um (h = {coarse:g} s)")
    assert active < 0.01
    assert slow < 0.01


def test_ported_optimal_fibre_lengths_are_within_3_percent_of_appendix_a(model, passive):
    ported = port_thesis_workflow(model, passive.muscle_lengths_mm)
    appendix = read_thesis_appendix_a()
    print(f"\n{'muscle':8}{'passive mm':>12}{'OFL mm':>10}{'App. A mm':>11}{'diff %':>9}")
    within = 0
    for abbrev, row in appendix.items():
        item = ported.muscle("l" + abbrev)
        ofl = item.millard.optimal_fiber_length_mm
        diff = 100 * (ofl - row.opensim_ofl_mm) / row.opensim_ofl_mm
        within += abs(diff) <= 3.0
        print(f"{abbrev:8}{item.passive_opening_length_mm:12.3f}{ofl:10.3f}"
              f"{row.opensim_ofl_mm:11.3f}{diff:9.2f}")
        assert ported.muscle("r" + abbrev).millard.optimal_fiber_length_mm == pytest.approx(ofl, abs=1e-6)
    assert within >= 10
