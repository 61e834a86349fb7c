"""The TMJ of a jaw model, built once from its markers when the model is ported.

``jawport convert --tmj`` chooses one of :data:`TMJ_KINDS`; the result is a typed joint of
:mod:`jawport.joints` that the ported model carries, so that every writer, engine and the FMU
read the same joint instead of rebuilding it. The joints sit at the model's condyle markers
(``ltmj``, ``rtmj``); the jaw damping is the model's ArtiSynth configuration's. With flat
two-sided TMJ planes (``jawdemo``) the two-DOF joint's path is the planes' straight 40 degree
line. In both configurations the bite planes act through the bite contact law
(:class:`~jawport.joints.two_dof.BiteContact`), as JawModel adds them in every configuration.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from jawport.ground.errors import ConversionError
from jawport.joints.artisynth_tmj import CONDYLAR_ANGLE_DEG, ArtisynthTmj, artisynth_tmj, bite_plane
from jawport.joints.kinds import Tmj
from jawport.joints.saloon import DEFAULT_BLEND_WIDTH_RAD, DEFAULT_LATERAL_RANGE_RAD, VARIANTS, SaloonTmj, saloon_tmj
from jawport.joints.two_dof import BITE_CONTACT_STIFFNESS_N_PER_MM2, BiteContact, CubicPath, JawDamping, TwoDofTmj
from jawport.models.types import JawModel, vec3

DEFAULT_TMJ = TwoDofTmj.kind
TMJ_KINDS = (DEFAULT_TMJ, *VARIANTS)
BITE_MARKERS = ("lbite", "rbite")
# jawmodel's muscles press the bite points on the bite planes and the condyles on the posterior
# walls with hundreds of newtons (all closers at full excitation: 334 N a side at the teeth in the
# replica), which ArtiSynth's unilateral constraints hold exactly. Its bite contact law and its
# protrusion law (whose lower limit at ICP stands for the posterior walls; its upper limit lies
# beyond every run) take this stiffness (N/mm^2 of the quadratic laws in mm): 0.056 mm at the
# maximal bite's 318 N; its heavy jaw damping damps them. Stiffer laws hold the jaw closer (1e7:
# 0.006 mm), but the FMU's integrator gives up on the gape sweep's samples with half the jaw
# damping and short closers (1e6: 33 of its 1000 samples, 3e5: 2, 1e5: none). jawdemo keeps the joint's
# defaults: the few newtons of its recordings' load leave a few hundredths of a millimetre.
JAWMODEL_STOP_STIFFNESS = 1e5


def two_dof_tmj_of(model: JawModel) -> TwoDofTmj:
    """The thesis's two-DOF TMJ, centred between the ``ltmj`` and ``rtmj`` markers, with the bite
    contact (ArtiSynth's bite planes, in both configurations); with flat TMJ planes (``jawdemo``)
    along their straight path, else with the stiff posterior stop (:data:`JAWMODEL_STOP_STIFFNESS`)."""
    joint = dataclasses.replace(_joint_between_condyles(model), bite_contact=bite_contact_of(model))
    if model.artisynth.two_sided_tmj:
        return dataclasses.replace(joint, path=CubicPath.straight(CONDYLAR_ANGLE_DEG))
    stop = dataclasses.replace(joint.protrusion_law, stiffness=JAWMODEL_STOP_STIFFNESS)
    return dataclasses.replace(joint, protrusion_law=stop)


def _joint_between_condyles(model: JawModel) -> TwoDofTmj:
    """The two-DOF joint at the condyles' mid-point with the model's jaw damping and the joint's default laws."""
    left = np.asarray(model.marker("ltmj").position_mm)
    right = np.asarray(model.marker("rtmj").position_mm)
    damping = JawDamping((0.0, 0.0, 0.0), float(model.damping_translational), float(model.damping_rotational))
    return TwoDofTmj(centre_mm=vec3((left + right) / 2), jaw_damping=damping)


def bite_contact_of(model: JawModel) -> BiteContact:
    """ArtiSynth's bite planes at the ``lbite`` and ``rbite`` markers as the bite contact law."""
    points = tuple(vec3(model.marker(name).position_mm) for name in BITE_MARKERS)
    normal = bite_plane("LBITE", BITE_MARKERS[0], points[0]).normal
    # jawdemo's flat planes keep the joint's default; JawModel's curved surfaces (jawmodel, and the whole
    # model of jawlarynxdemo) the stiff stop's
    stiffness = BITE_CONTACT_STIFFNESS_N_PER_MM2 if model.artisynth.two_sided_tmj else JAWMODEL_STOP_STIFFNESS
    return BiteContact(BITE_MARKERS, points, vec3(normal), stiffness)


def saloon_tmj_of(model: JawModel, variant: str = "saloon", blend_width_rad: float = DEFAULT_BLEND_WIDTH_RAD,
                  path: CubicPath | None = None, pin_axis=(0.0, 0.0, 1.0),
                  lateral_range_rad=DEFAULT_LATERAL_RANGE_RAD) -> SaloonTmj:
    """The saloon-door TMJ with pins at the ``ltmj`` and ``rtmj`` markers.

    ``pin_axis`` is the left pin's axis (ArtiSynth axes, mirrored for the right pin); ``path``
    replaces the fact sheet's articular cubic. Raises
    :class:`~jawport.ground.errors.ConversionError` listing every bad parameter, or for ``jawdemo``,
    whose recordings rest on the bite planes. The saloon door carries no bite contact and keeps the
    joint's default laws: its ``jawmodel`` port has no teeth (a shortfall the README names).
    """
    if model.artisynth.two_sided_tmj:
        raise ConversionError(f"the saloon-door TMJ has no bite contact, which the {model.artisynth.name} "
                              "configuration carries (its bite planes): port it with the two-dof TMJ")
    two_dof = _joint_between_condyles(model)
    if path is not None:
        two_dof = dataclasses.replace(two_dof, path=path)
    return saloon_tmj(two_dof, model.marker("ltmj").position_mm, model.marker("rtmj").position_mm, variant,
                      blend_width_rad, pin_axis, lateral_range_rad)


def tmj_of(model: JawModel, kind: str = DEFAULT_TMJ) -> Tmj:
    """The TMJ of ``kind`` (one of :data:`TMJ_KINDS`) with its default parameters: the one place
    where a kind's name becomes its joint."""
    if kind == DEFAULT_TMJ:
        return two_dof_tmj_of(model)
    if kind in VARIANTS:
        return saloon_tmj_of(model, kind)
    raise ConversionError(f"unknown TMJ {kind!r}; expected one of {', '.join(TMJ_KINDS)}")


def is_default_tmj(kind: str) -> bool:
    """Whether ``kind`` names the default TMJ (``jawport convert``'s two-DOF joint)."""
    return kind == DEFAULT_TMJ


def saloon_door_kind(kind: str) -> str:
    """``kind`` when it names a saloon door, else the plain saloon door's name."""
    return kind if kind in VARIANTS else VARIANTS[0]


def artisynth_tmj_of(model: JawModel, include_bite_planes: bool = True) -> ArtisynthTmj:
    """ArtiSynth's own TMJ surfaces of ``model`` (its configuration's), at the ICP marker positions."""
    bites = (model.marker("lbite").position_mm, model.marker("rbite").position_mm) if include_bite_planes else None
    return artisynth_tmj(model.marker("ltmj").position_mm, model.marker("rtmj").position_mm, bites,
                         model.artisynth.lateral_wall_offset_mm, planar_tmj=model.artisynth.two_sided_tmj)
