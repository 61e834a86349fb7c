"""The six-compartment right lateral pterygoid of thesis ch. 5, driven to a 9 mm left excursion.

Compartments: inferior head (IHLP, neutral muscle ``rip``) superomedial, inferomedial,
superolateral, inferolateral (``ripsm``, ``ripim``, ``ripsl``, ``ripil``), each with 1/4 of the
head's maximum force; superior head (SHLP, ``rsp``) medial and lateral (``rspm``, ``rspl``),
each with 1/2 of its force. Only these six muscles act; no gravity.

Damping: ch. 5 gives "a frame damping of 0.01 Ns/m and a rotational damping of 0.001 Ns/m for
the mandible". Those are the jaw body's ``frameDamping`` and ``rotaryDamping`` values of the
ArtiSynth jaw, whose units are mm, kg, s (the unit written for the rotational value cannot be
a rotational unit). Translational damping in kg/s is the same number in SI: 0.01 N*s/m.
Rotational damping in kg*mm^2/s is 1e-6 times its SI value: 0.001 kg*mm^2/s = 1e-9 N*m*s,
i.e. negligible beside the jaw's inertia (about 2e-4 kg*m^2 over a 0.01 s step). Reading
0.001 as N*m*s instead would add a damping torque as large as the inertial one.

Attachment points (ArtiSynth frame, mm) are offsets from the head's own landmark pair
(``rip`` and ``rsp`` of the embedded Hannam data, i.e. ``lip``/``lsp`` mirrored), following the
anatomy ch. 5 summarises: the IHLP arises from the lateral surface of the lateral pterygoid
plate, a sheet that is tall (superior-inferior) and faces laterally, and converges on the
pterygoid fovea of the condylar neck; the SHLP arises from the infratemporal surface of the
greater sphenoid wing, a roof that is wide medio-laterally, and inserts on the disc and capsule
across the medial and lateral parts of the condyle.

- IHLP origins: the landmark origin moved 5 mm up (superior parts) or down (inferior parts)
  and 3 mm towards the midline (medial parts) or away from it (lateral parts); IHLP
  insertions: the landmark insertion moved 2 mm up/down and 2 mm medially/laterally, so each
  compartment keeps its place in the fan from origin to fovea.
- SHLP origins: the landmark origin moved 5 mm medially (SPM) or laterally (SPL); SHLP
  insertions: 3 mm medially or laterally on the disc (the disc moves with the condyle here).

Each compartment's Peck optimal length is reset to its own rest length (as ArtiSynth does for
every muscle) and its maximum length scaled by the head's max/opt ratio.

What the constraint layout lets a compartment do: ch. 5 holds the left condyle point with
three planes and the right condyle on one, so the jaw keeps two degrees of freedom, the turn
about the axis through the left condyle along the right articular plane's normal and the hinge
about the intercondylar axis. A pull on the right condyle along that axis (medial or lateral)
moves neither and is taken by the left lateral wall. At ICP the hinge/turn torque ratios are
-0.0039 (IPSM), -0.0038 (IPSL), -0.050 (IPIM), -0.048 (IPIL), -0.0033 (SPM), -0.0031 (SPL):
each medial/lateral pair acts in the same direction of the two-dimensional force space, to
within 0.1 degree, so an L2 solution activates the two members of a pair in a nearly fixed
ratio and they peak together. Only the superior/inferior placement (the hinge moment arm below the
condyle) separates compartments; ch. 5 gives no coordinates that would separate the pairs
(its discussion plans to have the attachments verified by an expert).

Movement: the lower incisor follows an admissible path to 9 mm left (a turn about the left
condyle point along the right articular plane's normal, see
:mod:`jawport.inverse.studies.lateral_path`), with a cubic ease over ``MOVE_S``; the incisor's
forward (3.7 mm) and downward (3.1 mm) drift is the one that turn imposes. Cost terms are
normalised as in ArtiSynth's tracking controller (its default), the position error is chased
in one step (gain 1/h), so the ch. 5 weights keep their meaning. Velocities in the movement
term are in mm/s, as in ArtiSynth's mm model.
"""

from __future__ import annotations

import numpy as np

from jawport.inverse.scenario import InverseScenario, MovementTarget, MuscleSpec, Regularisation
from jawport.inverse.studies.jaw import identity_pose, jaw_body, marker_m, sagittal_normal, scaled_peck, tmj_planes
from jawport.inverse.studies.lateral_path import point_track, smooth_excursion, turn_about_normal
from jawport.models.frames import point_to_si
from jawport.models.types import INCISOR, LEFT_CONDYLE, JawModel, Muscle

EXCURSION_M = 9e-3
MOVE_S = 1.0
KG_MM2_TO_KG_M2 = 1e-6
DAMPING = (0.01, 0.001 * KG_MM2_TO_KG_M2)  # (N*s/m, N*m*s) from ch. 5's ArtiSynth values
COMPARTMENT_NAMES = ("ripsm", "ripim", "ripsl", "ripil", "rspm", "rspl")
# (up, medial) offsets in mm of origin and insertion: +1 superior / medial, -1 inferior / lateral
IHLP_PARTS = {"ripsm": (1, 1), "ripim": (-1, 1), "ripsl": (1, -1), "ripil": (-1, -1)}
SHLP_PARTS = {"rspm": 1, "rspl": -1}
IHLP_ORIGIN_MM = (5.0, 3.0)
IHLP_INSERTION_MM = (2.0, 2.0)
SHLP_ORIGIN_MEDIAL_MM = 5.0
SHLP_INSERTION_MEDIAL_MM = 3.0


def _moved(point_mm, up_mm: float, medial_mm: float) -> np.ndarray:
    """Right-side point moved up (+z) and towards the midline (+x, since right is -x)."""
    return np.asarray(point_mm, dtype=float) + np.array([medial_mm, 0.0, up_mm])


def _compartment(head: Muscle, name: str, fraction: float, origin_mm, insertion_mm) -> MuscleSpec:
    rest_mm = float(np.linalg.norm(np.asarray(origin_mm) - np.asarray(insertion_mm)))
    return MuscleSpec(name, tuple(point_to_si(origin_mm)), tuple(point_to_si(insertion_mm)),
                      scaled_peck(head, fraction, rest_mm))


def compartments(model: JawModel) -> tuple[MuscleSpec, ...]:
    """The six compartments at ICP (origins on the skull, insertions on the jaw)."""
    ip, sp = model.muscle("rip"), model.muscle("rsp")
    specs = []
    for name, (up, medial) in IHLP_PARTS.items():
        origin = _moved(ip.origin_mm, up * IHLP_ORIGIN_MM[0], medial * IHLP_ORIGIN_MM[1])
        insertion = _moved(ip.insertion_mm, up * IHLP_INSERTION_MM[0], medial * IHLP_INSERTION_MM[1])
        specs.append(_compartment(ip, name, 0.25, origin, insertion))
    for name, medial in SHLP_PARTS.items():
        origin = _moved(sp.origin_mm, 0.0, medial * SHLP_ORIGIN_MEDIAL_MM)
        insertion = _moved(sp.insertion_mm, 0.0, medial * SHLP_INSERTION_MEDIAL_MM)
        specs.append(_compartment(sp, name, 0.5, origin, insertion))
    return tuple(specs)


def incisor_target(model: JawModel):
    """Time (s) -> lower incisor position (m) along the admissible 9 mm left excursion."""
    pivot, incisor = marker_m(model, LEFT_CONDYLE), marker_m(model, INCISOR)
    excursions = np.linspace(0.0, EXCURSION_M, 19)
    poses = [turn_about_normal(pivot, sagittal_normal(40.0), incisor, s) for s in excursions]
    track = point_track(poses, excursions, incisor)
    return lambda t: track(smooth_excursion(t, 0.0, MOVE_S, 0.0, EXCURSION_M))


def lateral_pterygoid_scenario(model: JawModel, l2: float = 0.1, l1: float = 0.0,
                               step_s: float = 0.01, duration_s: float = MOVE_S) -> InverseScenario:
    pose = identity_pose(marker_m(model, LEFT_CONDYLE))
    movement = MovementTarget(tuple(marker_m(model, INCISOR)), incisor_target(model),
                              velocity_scale=1e3, position_gain_per_s=1.0 / step_s)
    return InverseScenario(
        name="lateral-pterygoid", body=jaw_body(model, pose, gravity=False, damping=DAMPING),
        muscles=compartments(model), constraints=tmj_planes(model, pose), movement=movement,
        regularisation=Regularisation(l2=l2, l1=l1), duration_s=duration_s, step_s=step_s,
        normalise_terms=True)
