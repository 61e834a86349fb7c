"""Passive opening of the original model (DART replica): the muscle lengths the porting needs.

From ICP with zero excitation and gravity on, the replica (:mod:`jawport.porting.engines.replica`)
runs until the jaw is at rest: the fastest of the lower incisor and the two condyle points
moves slower than ``rest_speed_mm_s`` (0.005 mm/s), checked every ``check_every_s`` after
``min_time_s``; ``max_time_s`` bounds the run. With ArtiSynth's jaw damping the last part of
the opening is a slow creep (the condyles slide back up the eminence while the chin drops,
time constant about 10 s), so the rest is reached after some 40 s of simulated time; the
motion is overdamped and quasi-static, and a 10 ms step reproduces a 5 ms step to about 2e-4 mm.

:func:`static_rest` finds the same rest pose without dynamics, as the minimum of gravity's and
the Peck passive springs' potential energy subject to the TMJ surfaces: an engine-free check
that the simulated rest is the model's equilibrium and not a damping artefact.
:func:`pose_matching_lengths` goes the other way: the jaw pose whose muscle lengths best match
given ones (e.g. the passive lengths implied by the thesis's Appendix A), and its gape.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jawport.ground.errors import ModelError, SolverError
from jawport.joints.artisynth_tmj import signed_distance_mm
from jawport.models.types import INCISOR, JawModel, vec3
from jawport.porting.engines.planar_replica import PlanarReplicaSettings, planar_jaw, run_planar_replica
from jawport.porting.engines.replica import (
    ReplicaResult,
    ReplicaSettings,
    RestCriterion,
    build_replica,
    run_replica,
)
from jawport.porting.ported.tmj import artisynth_tmj_of

PASSIVE_TIME_STEP_S = 1e-2


@dataclass(frozen=True)
class PassiveOpeningSettings:
    """Step and stopping rule of the passive opening."""

    time_step_s: float = PASSIVE_TIME_STEP_S
    rest_speed_mm_s: float = 0.005
    min_time_s: float = 1.0
    max_time_s: float = 150.0
    check_every_s: float = 0.1


@dataclass(frozen=True)
class PassiveOpening:
    """Rest lengths (mm, by muscle name), the gape at rest (mm) and the whole run."""

    muscle_lengths_mm: dict[str, float]
    gape_mm: float
    rest_time_s: float
    at_rest: bool
    run: ReplicaResult


def passive_opening(model: JawModel, settings: PassiveOpeningSettings | None = None) -> PassiveOpening:
    """Simulate the passive opening of ``model`` with the replica of its configuration until rest
    (the DART replica; with flat TMJ planes, ``jawdemo``, the planar replica step-converged: a rest
    pose of ArtiSynth's BackwardEuler carries its step artefact)."""
    settings = settings or PassiveOpeningSettings()
    record_every = max(1, int(round(settings.check_every_s / settings.time_step_s)))
    rest = RestCriterion(speed_mm_s=settings.rest_speed_mm_s, min_time_s=settings.min_time_s)
    if model.artisynth.two_sided_tmj:
        planar = PlanarReplicaSettings(stepping="converged", time_step_s=settings.time_step_s,
                                       record_every=record_every)
        run = run_planar_replica(planar_jaw(model), planar, {}, settings.max_time_s, rest=rest)
    else:
        replica = build_replica(model, ReplicaSettings(time_step_s=settings.time_step_s,
                                                       record_every=record_every))
        run = run_replica(replica, {}, settings.max_time_s, rest=rest)
    return PassiveOpening(run.muscle_lengths_mm, float(run.gape_mm()[-1]), float(run.times_s[-1]),
                          run.stopped_at_rest, run)


def passive_opening_lengths(model: JawModel) -> dict[str, float]:
    """Muscle name -> length (mm) at the rest of the passive opening (for the porting step)."""
    opening = passive_opening(model)
    if not opening.at_rest:
        raise SolverError(
            f"passive opening not at rest after {opening.rest_time_s:g} s "
            f"(gape {opening.gape_mm:.3f} mm)")
    return opening.muscle_lengths_mm


def whole_model_lengths_mm(model: JawModel, jaw: JawModel) -> dict[str, float]:
    """Muscle name -> length (mm) the whole model ``model`` is ported from: the passive-opening lengths
    of ``jaw`` (its jaw-only configuration, the hyoid fixed) for the muscles the two share, with the
    same attachments, and the rest lengths of the others (on the hyoid and the larynx, whose own
    passive opening no configuration makes)."""
    shared = shared_muscles(model, jaw)
    opening = passive_opening_lengths(jaw)
    return {m.name: opening[m.name] if m.name in shared else m.rest_length_mm for m in model.muscles}


def shared_muscles(model: JawModel, jaw: JawModel) -> frozenset[str]:
    """The muscles of the whole model ``model`` that its jaw-only configuration ``jaw`` has too, with
    the same attachments (the jaw's muscles: cranium or hyoid to jaw)."""
    def attachments(muscle) -> tuple:
        return muscle.origin_body, muscle.origin_mm, muscle.insertion_body, muscle.insertion_mm

    twins = {m.name: attachments(m) for m in jaw.muscles}
    return frozenset(m.name for m in model.muscles if twins.get(m.name) == attachments(m))


@dataclass(frozen=True)
class StaticRest:
    """A jaw pose reached from ICP: gape (mm), muscle lengths (mm), rotation vector and
    translation; :func:`static_rest` gives the passive jaw's equilibrium pose."""

    gape_mm: float
    muscle_lengths_mm: dict[str, float]
    rotation_vector_rad: tuple[float, float, float]
    translation_mm: tuple[float, float, float]


def _jaw_ends(model: JawModel) -> tuple[np.ndarray, np.ndarray]:
    ends = [m.ends(model.dynamic_body.name) for m in model.muscles]
    return np.array([e.jaw_mm for e in ends]), np.array([e.fixed_mm for e in ends])


def _moved(pose: np.ndarray, points_mm: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return points_mm @ Rotation.from_rotvec(pose[:3]).as_matrix().T + pose[3:]


def _potential_energy_j(model: JawModel, moving: np.ndarray, fixed: np.ndarray):
    opt = np.array([m.peck.opt_length_mm for m in model.muscles])
    span = np.array([m.peck.max_length_mm for m in model.muscles]) - opt
    peak = np.array([m.peck.max_force_n * m.peck.passive_fraction for m in model.muscles])
    body = model.dynamic_body
    weight = -body.mass_kg * np.asarray(model.gravity_mm_s2) * 1e-3
    com = np.array([body.com_mm])

    def energy(pose: np.ndarray) -> float:
        stretch = np.clip(np.linalg.norm(_moved(pose, moving) - fixed, axis=1) - opt, 0.0, None)
        ramp = np.where(stretch < span, 0.5 * stretch**2 / span, stretch - 0.5 * span)
        return 1e-3 * float((peak * ramp).sum() + weight @ _moved(pose, com)[0])

    return energy


def _surface_clearance(model: JawModel) -> list[dict]:
    """SLSQP constraints: every condyle point on the allowed side of its one-sided TMJ surface,
    and on its two-sided planes (``jawdemo``)."""
    tmj = artisynth_tmj_of(model)
    points = np.array([model.marker(s.marker).position_mm for s in tmj.surfaces])
    two_sided = np.array([getattr(s, "two_sided", False) for s in tmj.surfaces])

    def distances(pose: np.ndarray) -> np.ndarray:
        moved = _moved(pose, points)
        return np.array([float(signed_distance_mm(s, p)[0]) for s, p in zip(tmj.surfaces, moved)])

    constraints = [{"type": "ineq", "fun": lambda pose: distances(pose)[~two_sided]}]
    if two_sided.any():
        constraints.append({"type": "eq", "fun": lambda pose: distances(pose)[two_sided]})
    return constraints


def _rest_at(model: JawModel, pose: np.ndarray) -> StaticRest:
    moving, fixed = _jaw_ends(model)
    incisor = np.array([model.marker(INCISOR).position_mm])
    lengths = np.linalg.norm(_moved(pose, moving) - fixed, axis=1)
    return StaticRest(
        gape_mm=float(incisor[0, 2] - _moved(pose, incisor)[0, 2]),
        muscle_lengths_mm={m.name: float(v) for m, v in zip(model.muscles, lengths)},
        rotation_vector_rad=vec3(pose[:3]),
        translation_mm=vec3(pose[3:]))


def _minimise_from_icp(objective, model: JawModel, what: str) -> StaticRest:
    from scipy.optimize import minimize

    solution = minimize(objective, np.zeros(6), method="SLSQP", constraints=_surface_clearance(model),
                        options={"ftol": 1e-14, "maxiter": 1000})
    if not solution.success:
        raise SolverError(f"{what} not found: {solution.message}")
    return _rest_at(model, solution.x)


def static_rest(model: JawModel) -> StaticRest:
    """Minimum potential energy pose under gravity and passive Peck forces, TMJ surfaces as
    inequality constraints (SciPy SLSQP), from ICP."""
    return _minimise_from_icp(_potential_energy_j(model, *_jaw_ends(model)), model, "static rest")


def pose_matching_lengths(model: JawModel, lengths_mm: dict[str, float]) -> StaticRest:
    """The pose (TMJ surfaces respected) whose lengths of the named muscles best match
    ``lengths_mm`` in relative least squares; the muscles not named do not count."""
    moving, fixed = _jaw_ends(model)
    names = [m.name for m in model.muscles]
    unknown = sorted(set(lengths_mm) - set(names))
    if unknown:
        raise ModelError(f"no muscle named {', '.join(unknown)}")
    index = np.array([names.index(n) for n in lengths_mm])
    target = np.array(list(lengths_mm.values()), dtype=float)

    def mismatch(pose: np.ndarray) -> float:
        lengths = np.linalg.norm(_moved(pose, moving[index]) - fixed[index], axis=1)
        return float(np.sum((lengths / target - 1.0) ** 2))

    return _minimise_from_icp(mismatch, model, "pose matching the muscle lengths")
