"""The toy model of thesis ch. 3: one small rigid body on an inclined plane, six axial muscles.

The plane contains the x axis and the direction (0, 1, 1) (45 degrees), so its normal is
(0, 1, -1)/sqrt(2); the reaction force on the body points along (0, -1, 1)/sqrt(2) when the
muscles press the body into the plane. Muscles 1-6 pull along +x, -x, +y, -y, +z, -z at the
start: each runs from a fixed origin 5 m from the body along its axis to the body's centre
(ArtiSynth's simple axial muscle: max force 40 N, damping 0.1 N*s/m, stiffness 0). The
thesis does not give the origin distance; with straight muscles the lines of action turn as
the body moves, and the distance sets how muscles 3 and 6 share the load at the end of the
movement. No gravity. Targets: the centre moves +50 cm in y and z over 5 s (linear ramp) and
the plane's normal force ramps from 0 to 50 N.
"""

from __future__ import annotations

import numpy as np

from jawport.inverse.scenario import (
    ForceTarget,
    InverseScenario,
    LinearMuscleLaw,
    MovementTarget,
    MuscleSpec,
    PlaneConstraintSpec,
    Regularisation,
    RigidBodySpec,
)

ORIGIN_DISTANCE_M = 5.0
MAX_FORCE_N = 40.0
DAMPING_N_S_PER_M = 0.1
MASS_KG = 0.1
INERTIA_KG_M2 = 1e-4
DURATION_S = 5.0
TRAVEL_M = 0.5
FORCE_GOAL_N = 50.0
AXES = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))
PLANE_NAME = "plane"


def toy_muscles() -> tuple[MuscleSpec, ...]:
    law = LinearMuscleLaw(MAX_FORCE_N, stiffness_n_per_m=0.0, damping_n_s_per_m=DAMPING_N_S_PER_M)
    return tuple(
        MuscleSpec(f"muscle{k + 1}", tuple(ORIGIN_DISTANCE_M * np.array(axis, dtype=float)), (0.0, 0.0, 0.0), law)
        for k, axis in enumerate(AXES))


def toy_position(time_s: float) -> np.ndarray:
    fraction = min(max(time_s / DURATION_S, 0.0), 1.0)
    return np.array([0.0, TRAVEL_M * fraction, TRAVEL_M * fraction])


def toy_force(time_s: float) -> float:
    return FORCE_GOAL_N * min(max(time_s / DURATION_S, 0.0), 1.0)


def toy_scenario(step_s: float = 0.01, l2: float = 1e-3, l1: float = 0.0,
                 force_weight: float = 100.0) -> InverseScenario:
    body = RigidBodySpec("toy", MASS_KG, (0.0, 0.0, 0.0), tuple(tuple(r) for r in INERTIA_KG_M2 * np.eye(3)))
    plane = PlaneConstraintSpec(PLANE_NAME, (0.0, 0.0, 0.0), (0.0, -1.0, 1.0))
    return InverseScenario(
        name="toy", body=body, muscles=toy_muscles(), constraints=(plane,),
        movement=MovementTarget((0.0, 0.0, 0.0), toy_position, weight=1.0),
        forces=(ForceTarget(PLANE_NAME, toy_force, weight=force_weight),),
        regularisation=Regularisation(l2=l2, l1=l1),
        duration_s=DURATION_S, step_s=step_s,
    )
