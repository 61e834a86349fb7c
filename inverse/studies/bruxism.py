"""Sleep-bruxism grinding on the Hannam jaw (thesis ch. 4): movement plus bite-force goals.

The jaw (24 Peck muscles of the neutral model, gravity, the model's frame damping) is held by
three bilateral planes on the left (working) condyle (articular, posterior, lateral: the
condyle can only rotate), one articular plane at 40 degrees on the right condyle and a bite
plane (10 degrees forward-down) at the left first molar (the model's ``lbite`` point) or the
left canine (the jaw fixed marker ``jaw1_l``, 16 mm left of the midline and 7 mm behind the
lower incisor, which is where the lower canine sits).

Scenarios (Table 1): outwards grinding from ICP to a left lateral position
(``EXCURSION_M`` of lower-incisor travel to the left, along the one path the constraints
admit) and inwards grinding back to ICP, each on the molar or the canine. Timeline: 0.3 s
initiation (jaw held, bite and posterior goals rise from 0 on a cubic), then 0.7 s movement
on a cubic; the posterior goal follows Table 1 (cubic from first to last value) during the
movement. Bite goals: 200 N molar, 150 N canine. Static friction 0.3 at the bite point. The
masseter precondition ties all four heads: ldm = lsm = 2*rdm = 2*rsm. Movement-term
velocities are in mm/s (ArtiSynth's mm model); force goals weigh 1e4 per (N*s)^2 of impulse
error, L2 0.01.

Friction is a known external force of each step, seen by the QP, as in ch. 4 (see
:class:`jawport.inverse.scenario.FrictionSpec`). On the molar, outwards, its 60 N oppose the
molar's leftward and forward slide: the right lateral pterygoid and posterior mylohyoid must
turn the jaw harder (ch. 4 reports both strongly active, rpm up to 68 %), their forward pull
unloads the left posterior wall, and holding the Table 1 posterior goal (30 N to 110 N) then
takes the backward and upward pull of the left temporalis, which also carries bite force in
place of the masseter (ch. 4: masseter 87 % falling to 65 %, anterior temporalis rising to
80 %). Ch. 4's own run reached only 74 N on the posterior wall; goals met as Table 1 states
leave the left anterior temporalis above the masseter on average in this case.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jawport.inverse.scenario import (
    ForceTarget,
    FrictionSpec,
    InverseScenario,
    LinearPrecondition,
    MovementTarget,
    Regularisation,
)
from jawport.inverse.studies.jaw import (
    bite_plane,
    jaw_body,
    jaw_muscle,
    marker_m,
    sagittal_normal,
    tmj_planes,
)
from jawport.inverse.studies.lateral_path import bite_constrained_pose, point_track, pose_series
from jawport.models.types import INCISOR, LEFT_CONDYLE, JawModel

INITIATION_S = 0.3
MOVEMENT_S = 0.7
EXCURSION_M = 5e-3
FRICTION = 0.3
BITE_NAME = "bite"
POSTERIOR_NAME = "l_posterior"
MASSETER_PRECONDITIONS = (
    LinearPrecondition((("ldm", 1.0), ("lsm", -1.0))),
    LinearPrecondition((("lsm", 1.0), ("rsm", -2.0))),
    LinearPrecondition((("rsm", 1.0), ("rdm", -1.0))),
)


@dataclass(frozen=True)
class BruxismCase:
    """One row of Table 1: tooth, direction, bite goal and posterior goal (first, last) in N."""

    name: str
    tooth_marker: str
    outwards: bool
    bite_n: float
    posterior_n: tuple[float, float]


CASES = {
    "bruxism-molar-out": BruxismCase("bruxism-molar-out", "lbite", True, 200.0, (30.0, 110.0)),
    "bruxism-molar-in": BruxismCase("bruxism-molar-in", "lbite", False, 200.0, (45.0, 20.0)),
    "bruxism-canine-out": BruxismCase("bruxism-canine-out", "jaw1_l", True, 150.0, (30.0, 82.5)),
    "bruxism-canine-in": BruxismCase("bruxism-canine-in", "jaw1_l", False, 150.0, (50.0, 26.2)),
}


def _cubic(fraction: float) -> float:
    fraction = min(max(fraction, 0.0), 1.0)
    return fraction * fraction * (3.0 - 2.0 * fraction)


def goal_profile(first: float, last: float):
    """0 -> first over the initiation, first -> last over the movement (cubic segments)."""
    def goal(time_s: float) -> float:
        if time_s <= INITIATION_S:
            return first * _cubic(time_s / INITIATION_S)
        return first + (last - first) * _cubic((time_s - INITIATION_S) / MOVEMENT_S)
    return goal


def excursion_profile(outwards: bool):
    start, end = (0.0, EXCURSION_M) if outwards else (EXCURSION_M, 0.0)
    return lambda t: start + (end - start) * _cubic((t - INITIATION_S) / MOVEMENT_S)


def lateral_poses(model: JawModel, tooth_marker: str, excursions: np.ndarray):
    pivot, incisor = marker_m(model, LEFT_CONDYLE), marker_m(model, INCISOR)
    planes = [(marker_m(model, "rtmj"), sagittal_normal(40.0)),
              (marker_m(model, tooth_marker), sagittal_normal(10.0))]
    return pose_series(lambda s, guess: bite_constrained_pose(pivot, planes, incisor, s, guess), excursions)


def bruxism_scenario(model: JawModel, case_name: str, step_s: float = 0.01, l2: float = 0.01,
                     l1: float = 0.0, force_weight: float = 1e4, friction: bool = True,
                     friction_seen_by_solver: bool = True) -> InverseScenario:
    case = CASES[case_name]
    excursions = np.linspace(0.0, EXCURSION_M, 11)
    poses = lateral_poses(model, case.tooth_marker, excursions)
    start = poses[0] if case.outwards else poses[-1]
    incisor = marker_m(model, INCISOR)
    track = point_track(poses, excursions, incisor)
    excursion = excursion_profile(case.outwards)
    constraints = (*tmj_planes(model, start), bite_plane(BITE_NAME, marker_m(model, case.tooth_marker), start))
    return InverseScenario(
        name=case.name,
        body=jaw_body(model, start, gravity=True, damping=(model.damping_translational, model.damping_rotational)),
        muscles=tuple(jaw_muscle(m, start) for m in model.muscles),
        constraints=constraints,
        movement=MovementTarget(tuple(start.apply(incisor)), lambda t: track(excursion(t)),
                                velocity_scale=1e3, position_gain_per_s=10.0),
        forces=(ForceTarget(BITE_NAME, goal_profile(case.bite_n, case.bite_n), weight=force_weight),
                ForceTarget(POSTERIOR_NAME, goal_profile(*case.posterior_n), weight=force_weight)),
        preconditions=MASSETER_PRECONDITIONS,
        friction=(FrictionSpec(BITE_NAME, FRICTION, friction_seen_by_solver),) if friction else (),
        regularisation=Regularisation(l2=l2, l1=l1),
        duration_s=INITIATION_S + MOVEMENT_S, step_s=step_s,
    )
