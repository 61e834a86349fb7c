"""The jaw QP on the target of ArtiSynth's own inverse run (``models/artisynth_recordings/inverse``).

What the recording fixes: ArtiSynth's TrackingController moved the ``lowerincisor`` marker of a
jaw-only JawModel (fixed hyoid) along ``target_positions.txt`` (a cubic from ICP 19.3 mm down
and 2.9 mm back at 0.5 s and back to ICP at 1 s, starting at 2 ms) with 25 exciters: the 12
bilateral muscle exciters ``bi_<muscle>`` (both sides of each muscle of ``muscleList.txt``) and
the 13 group exciters ``bi_<group>`` of ``muscleGroupsInfo.txt`` (``retracthyoid`` and
``infrahyoid`` have no muscle in the jaw-only model). A muscle's excitation is the plain sum of
its exciters' (ArtiSynth's ``ExcitationUtils``, gain 1); Peck muscles have no activation
dynamics, so excitation is activation.

What it does not fix (the RootModel that recorded it is in neither ArtiSynth repository): the
joint, damping and step. Chosen here, JawDemo's: the flat two-sided TMJ plane at 40 degrees
through each condyle (bilateral; JawDemo's posterior walls, lateral walls and bite planes are
one-sided and this opening moves away from them, so they are left out), the frame and rotary
damping of :data:`~jawport.models.configuration.JAWDEMO` (the frame damping at the jaw frame's
origin, the world origin at ICP, where ArtiSynth and the ports apply it), gravity, steps of STEP_S. The
QP follows ArtiSynth's tracking controller's defaults: cost terms normalised (Frobenius norm of
each term, L2 weight over the number of exciters), L2 weight 1e-4, the target velocity plus the
position error over its chase time 0.01 s, velocities in mm/s.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from jawport.inverse.scenario import (
    ExciterSpec,
    InverseScenario,
    MovementTarget,
    PlaneConstraintSpec,
    Regularisation,
)
from jawport.inverse.studies.jaw import identity_pose, jaw_body, jaw_muscle, marker_m, tmj_planes
from jawport.models.configuration import JAWDEMO
from jawport.models.frames import point_to_si
from jawport.models.shipped import artisynth_recordings_folder, hannam2008_folder
from jawport.models.types import JawModel

NAME = "artisynth-inverse"
INCISOR = "lowerincisor"
STEP_S = 0.005
DURATION_S = 1.0
L2 = 1e-4
CHASE_TIME_S = 0.01
VELOCITY_SCALE = 1e3  # m/s -> mm/s, as in ArtiSynth's mm model
TMJ_PLANES = ("l_articular", "r_articular")
JAW_FRAME_ORIGIN_M = (0.0, 0.0, 0.0)  # the jaw frame is the world frame at ICP (docs/artisynth.md)


def inverse_folder() -> Path:
    return artisynth_recordings_folder() / "inverse"


def exciters(model: JawModel) -> tuple[ExciterSpec, ...]:
    """ArtiSynth's 25 exciters in its order: bi_<muscle> of muscleList.txt, then bi_<group>."""
    from jawport.porting.artisynth.readers import read_muscle_groups, read_name_list

    folder = hannam2008_folder()
    muscles = {m.name for m in model.muscles}
    bilateral = [line.fields[0] for line in read_name_list(folder / "muscleList.txt")]
    groups = {g.name: g.muscles for g in model.groups}
    found = [ExciterSpec(f"bi_{a}", tuple(f"{side}{a}" for side in "lr" if f"{side}{a}" in muscles))
             for a in bilateral]
    found += [ExciterSpec(f"bi_{row.abbrev}", groups.get(row.abbrev, ()))
              for row in read_muscle_groups(folder / "muscleGroupsInfo.txt")]
    return tuple(found)


def incisor_target():
    """Time (s) -> the target of the lower incisor (m, SI frame), ArtiSynth's cubic probe."""
    from jawport.porting.artisynth.probes import read_probe

    values_at = read_probe(inverse_folder() / "target_positions.txt").interpolant()
    return lambda time_s: point_to_si(values_at([time_s])[0])


def tmj(model: JawModel) -> tuple[PlaneConstraintSpec, ...]:
    planes = {plane.name: plane for plane in tmj_planes(model, identity_pose(marker_m(model, "ltmj")))}
    return tuple(planes[name] for name in TMJ_PLANES)


def artisynth_inverse_scenario(model: JawModel, step_s: float = STEP_S, l2: float = L2,
                               l1: float = 0.0) -> InverseScenario:
    pose = identity_pose(marker_m(model, "ltmj"))
    movement = MovementTarget(tuple(marker_m(model, INCISOR)), incisor_target(), velocity_scale=VELOCITY_SCALE,
                              position_gain_per_s=1.0 / CHASE_TIME_S)
    damping = (JAWDEMO.damping_translational_n_s_per_m, JAWDEMO.damping_rotational_n_m_s_per_rad)
    return InverseScenario(
        name=NAME, body=dataclasses.replace(jaw_body(model, pose, gravity=True, damping=damping),
                                            damping_point_m=JAW_FRAME_ORIGIN_M),
        muscles=tuple(jaw_muscle(m, pose) for m in model.muscles), constraints=tmj(model), movement=movement,
        regularisation=Regularisation(l2=l2, l1=l1), exciters=exciters(model), duration_s=DURATION_S, step_s=step_s,
        normalise_terms=True)
