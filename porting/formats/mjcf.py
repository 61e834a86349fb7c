"""The ported jaw as MuJoCo's MJCF (``<name>.xml``), beside the ``.osim`` and the ``.skel``.

Built from the same :class:`~jawport.porting.ported.port_spec.PortSpec` as the ``.skel`` (SI, x anterior,
y up, z right; every body frame is the world frame at ICP), with the ``.osim``'s meshes
(``Geometry/``, OBJ in metres in that frame). What each part becomes:

- bodies: the fixed bodies as bodies without joints (MuJoCo welds them), drawn by their meshes;
  the jaw with its mass, centre of mass and full inertia;
- the two-DOF TMJ: on the jaw, ``tmj_protrusion`` (slide along x), ``tmj_drop`` (slide along
  y) and ``tmj_opening`` (hinge about -z), all through the TMJ centre, as the DART port's planar
  joint (x, y, phi) = (s, H(s), -theta). The articular path y = H(s) is a joint equality with
  ``polycoef`` (MuJoCo's polynomial coupling of two joints). Its polynomial is the path's cubic,
  exactly, up to the cubic's length; beyond it ArtiSynth's path runs on along its end tangent,
  which no polynomial carries, so past the cubic's end the MJCF follows the cubic on
  (:func:`path_error_mm` gives the difference). The coordinates' soft limits are the joints'
  ``range`` (MuJoCo's own soft limit constraint);
- the jaw damping (ArtiSynth's frame damping, a force on the velocity of a jaw point and a
  torque on the angular velocity): hinge damping for the torque (the angular velocity is the
  hinge speed), and for the force two ``general`` actuators with a site transmission to a
  reference site at the damped point's ICP position, gain 0 and affine bias ``-d v`` (MuJoCo's
  Cartesian point actuator: the force along a fixed world axis at the jaw point);
- markers as sites of their bodies (named as the markers);
- muscles as spatial tendons from the fixed site to the jaw site (straight lines, as in every
  port), each pulled by two actuators fitted to the ported Millard muscle over the lengths the
  TMJ reaches (:mod:`jawport.muscles.mujoco_muscle`): a MuJoCo ``muscle`` actuator (control =
  excitation; force-length, force-velocity, activation dynamics) and ``<muscle>_passive`` (MuJoCo's
  passive curve as its bias, with a length scale of its own);
- each muscle's ported Millard parameters (maximal force, optimal fibre and tendon slack lengths,
  pennation) as custom numeric data ``<muscle>_millard``, from which runs report fibre lengths;
- jawdemo's bite contact: a sphere of :data:`BITE_SPHERE_RADIUS_M` at each bite point on the
  jaw against a plane fixed in the maxilla through the sphere's ICP surface point, with the
  contact's normal; MuJoCo's soft contact replaces the penalty law of the other engines.

A saloon-door TMJ is not written: its pins and phantom bodies switch which pin carries the jaw
by a blended coupling that MuJoCo's joint equality (a polynomial of one joint) cannot express
(:func:`mjcf_refusal`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from jawport.ground.errors import ModelError
from jawport.ground.staging import write_bytes_atomically
from jawport.joints.kinds import two_dof_joint
from jawport.joints.two_dof import OPENING, PROTRUSION, PROTRUSION_UPPER_MM, TwoDofTmj
from jawport.models.frames import MM_TO_M, point_from_si, point_to_si, vector_to_si
from jawport.models.types import JAW_BODY
from jawport.muscles.mujoco_muscle import MujocoMuscle, fit_mujoco_muscle
from jawport.porting.ported.port_spec import PortSpec, SkelMuscle

DROP = "tmj_drop"
PATH_EQUALITY = "tmj_path"
DAMPING_SITE = "jaw_damping_point"
DAMPING_REFERENCE = "jaw_damping_reference"
DAMPING_ACTUATORS = ("jaw_damping_x", "jaw_damping_y")
PASSIVE_SUFFIX = "_passive"
# <custom><numeric name="<muscle>_millard" data="max force N, optimal fibre mm, tendon slack mm, pennation deg">
MILLARD_NUMERIC = "_millard"
DEFAULT_TIMESTEP_S = 1e-3
# The path equality's and the bite contact's softness (MuJoCo solref: time constant, damping ratio;
# the time constant MuJoCo's smallest safe one, two time steps) and impedance (solimp, also the
# joint limits').
CONSTRAINT_DAMPING_RATIO = 1.0
CONSTRAINT_IMPEDANCE = (0.99, 0.999, 0.001)
BITE_SPHERE_RADIUS_M = 1e-3
# A protrusion law at least this stiff (N/mm^2; jawmodel's posterior stop, 1e5) stands for ArtiSynth's
# posterior walls: its MuJoCo limit takes the path equality's time constant. Softer laws (jawdemo's 50)
# keep MuJoCo's default limit (0.02 s), as soft as they are.
WALL_STIFFNESS = 1e4
# The time step of a port with such walls: the maximal bite (all closers at 1) presses the bite points
# and the condyles with about 320 N each, which constraints at a 2 ms time constant (at 1 ms steps) let
# go of, the jaw rattling on them (incisor 1.45 mm from the replica's, the bite force 341-400 N); at
# 0.5 ms steps (a 1 ms time constant) the bite holds 0.20 mm from the replica's, at 0.25 ms 0.053 mm
# (318.0 N a side, OpenSim 318.6 N): within the 0.1 mm the other ports keep, at half the speed.
WALL_TIMESTEP_S = 2.5e-4
BITE_TOOTH_SUFFIX = "_tooth"
OPENING_GRID = 19
PROTRUSION_GRID = 11
MESH_FOLDER = "Geometry"


def mjcf_refusal(spec: PortSpec) -> str | None:
    """Why the MJCF of ``spec`` cannot be written, or None."""
    if two_dof_joint(spec.tmj) is None:
        return (f"MuJoCo cannot carry the {spec.tmj.kind} TMJ: its pins hand the jaw over by a blended "
                "coupling, and MuJoCo's joint equality is a polynomial of one joint")
    return None


def _text(values) -> str:
    return " ".join(repr(float(v) + 0.0) for v in np.ravel(values))


def _sub(parent, tag: str, **attributes) -> etree._Element:
    return etree.SubElement(parent, tag, {k: v if isinstance(v, str) else _text(v) for k, v in attributes.items()})


@dataclass(frozen=True)
class MjcfMuscle:
    """A muscle of the MJCF: its ends and the fitted MuJoCo muscle."""

    spec: SkelMuscle
    actuator: MujocoMuscle


def path_polynomial_si(tmj: TwoDofTmj) -> tuple[float, float, float, float, float]:
    """``polycoef`` of the path equality: drop (m) as a polynomial of protrusion (m)."""
    a, b, c = tmj.path.coefficients  # drop in mm of travel in mm
    return 0.0, c, b / MM_TO_M, a / MM_TO_M**2, 0.0


def path_error_mm(tmj: TwoDofTmj, protrusion_mm) -> np.ndarray:
    """Drop of the MJCF's path minus the TMJ's (mm) at forward travel ``protrusion_mm``."""
    s = np.asarray(protrusion_mm, dtype=float)
    a, b, c = tmj.path.coefficients
    return ((a * s + b) * s + c) * s - tmj.path.height_mm(s)


def length_span_m(tmj: TwoDofTmj, muscle: SkelMuscle) -> tuple[float, float]:
    """Shortest and longest length (m) of a muscle over the TMJ's opening range and protrusion
    from ICP to the protrusion limit."""
    jaw_mm, fixed_mm = point_from_si(muscle.jaw_point_m), point_from_si(muscle.fixed_point_m)
    lengths = [np.linalg.norm(tmj.move_points(jaw_mm, opening, travel) - fixed_mm)
               for opening in np.linspace(*tmj.opening_range_rad, OPENING_GRID)
               for travel in np.linspace(0.0, PROTRUSION_UPPER_MM, PROTRUSION_GRID)]
    return min(lengths) * MM_TO_M, max(lengths) * MM_TO_M


def mjcf_muscles(spec: PortSpec) -> tuple[MjcfMuscle, ...]:
    """Every muscle with its MuJoCo actuator fitted over its length span."""
    tmj = spec.tmj.two_dof
    return tuple(MjcfMuscle(m, fit_mujoco_muscle(m.millard, length_span_m(tmj, m))) for m in spec.muscles)


def timestep_of(tmj: TwoDofTmj) -> float:
    """The MJCF's time step for ``tmj``: :data:`WALL_TIMESTEP_S` behind ArtiSynth's posterior walls."""
    return WALL_TIMESTEP_S if tmj.protrusion_law.stiffness >= WALL_STIFFNESS else DEFAULT_TIMESTEP_S


def mjcf_document(spec: PortSpec, muscles: tuple[MjcfMuscle, ...], mesh_files: dict[str, str],
                  timestep_s: float | None = None) -> bytes:
    """The MJCF text of ``spec`` with ``muscles`` (:func:`mjcf_muscles`); ``mesh_files`` maps body
    names to mesh file names in ``Geometry/``; the time step is :func:`timestep_of` the TMJ's unless given."""
    refusal = mjcf_refusal(spec)
    if refusal is not None:
        raise ModelError(refusal)
    tmj = spec.tmj.two_dof
    timestep_s = timestep_of(tmj) if timestep_s is None else timestep_s
    root = etree.Element("mujoco", model=spec.name)
    _sub(root, "compiler", angle="radian", meshdir=MESH_FOLDER, autolimits="true", inertiafromgeom="false")
    _sub(root, "option", timestep=[timestep_s], gravity=spec.gravity_m_s2, integrator="implicitfast")
    _assets(root, mesh_files)
    world = _sub(root, "worldbody")
    _sub(world, "site", name=DAMPING_REFERENCE, pos=point_to_si(tmj.jaw_damping.point_mm), size=[1e-3])
    for body in spec.bodies:
        element = (_jaw_body(world, spec, tmj, timestep_s) if body.name == JAW_BODY
                   else _sub(world, "body", name=body.name))
        if body.name in mesh_files:
            _sub(element, "geom", name=f"{body.name}_mesh", type="mesh", mesh=body.name, contype="0",
                 conaffinity="0", group="1")
        for marker in spec.markers:
            if marker.body == body.name:
                _sub(element, "site", name=marker.name, pos=marker.position_m, size=[1e-3])
        for item in muscles:
            if item.spec.fixed_body == body.name:
                _sub(element, "site", name=f"{item.spec.name}_origin", pos=item.spec.fixed_point_m, size=[5e-4])
            if body.name == JAW_BODY:
                _sub(element, "site", name=f"{item.spec.name}_insertion", pos=item.spec.jaw_point_m, size=[5e-4])
    if tmj.bite_contact is not None:
        _bite_contact(root, world, tmj, timestep_s)
    _sub(_sub(root, "equality"), "joint", name=PATH_EQUALITY, joint1=DROP, joint2=PROTRUSION,
         polycoef=path_polynomial_si(tmj), solref=[2 * timestep_s, CONSTRAINT_DAMPING_RATIO],
         solimp=CONSTRAINT_IMPEDANCE)
    _tendons(root, muscles)
    _actuators(root, muscles, tmj)
    _millard_numerics(root, muscles)
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")


def _assets(root, mesh_files: dict[str, str]) -> None:
    asset = _sub(root, "asset")
    for body, file in mesh_files.items():
        _sub(asset, "mesh", name=body, file=file, inertia="shell")


def _jaw_body(world, spec: PortSpec, tmj: TwoDofTmj, timestep_s: float) -> etree._Element:
    jaw = next(b for b in spec.bodies if b.name == JAW_BODY)
    body = _sub(world, "body", name=JAW_BODY)
    matrix = np.asarray(jaw.inertia_kg_m2)
    _sub(body, "inertial", pos=jaw.com_m, mass=[jaw.mass_kg],
         fullinertia=[matrix[0, 0], matrix[1, 1], matrix[2, 2], matrix[0, 1], matrix[0, 2], matrix[1, 2]])
    centre = spec.tmj_centre_m
    protrusion = tmj.protrusion_law
    wall = {"solreflimit": [2 * timestep_s, CONSTRAINT_DAMPING_RATIO]} if protrusion.stiffness >= WALL_STIFFNESS else {}
    _sub(body, "joint", name=PROTRUSION, type="slide", axis=(1.0, 0.0, 0.0), pos=centre,
         range=(protrusion.lower * MM_TO_M, protrusion.upper * MM_TO_M), solimplimit=CONSTRAINT_IMPEDANCE, **wall)
    _sub(body, "joint", name=DROP, type="slide", axis=(0.0, 1.0, 0.0), pos=centre)
    _sub(body, "joint", name=OPENING, type="hinge", axis=(0.0, 0.0, -1.0), pos=centre,
         range=(tmj.opening_law.lower, tmj.opening_law.upper), damping=[tmj.jaw_damping.rotational_n_m_s_per_rad],
         solimplimit=CONSTRAINT_IMPEDANCE)
    _sub(body, "site", name=DAMPING_SITE, pos=point_to_si(tmj.jaw_damping.point_mm), size=[1e-3])
    return body


def _bite_contact(root, world, tmj: TwoDofTmj, timestep_s: float) -> None:
    contact = tmj.bite_contact
    assert contact is not None
    normal = vector_to_si(contact.normal)
    pairs = _sub(root, "contact")
    maxilla = world.find("body[@name='maxilla']")
    jaw = world.find(f"body[@name='{JAW_BODY}']")
    for name, point_mm in zip(contact.names, contact.points_mm):
        centre = point_to_si(point_mm)
        _sub(jaw, "geom", name=f"{name}{BITE_TOOTH_SUFFIX}", type="sphere", size=[BITE_SPHERE_RADIUS_M],
             pos=centre + BITE_SPHERE_RADIUS_M * normal, contype="0", conaffinity="0", group="2")
        _sub(maxilla, "geom", name=f"{name}_plane", type="plane", size=(0.01, 0.01, 0.001), pos=centre,
             zaxis=normal, contype="0", conaffinity="0", group="2")
        _sub(pairs, "pair", geom1=f"{name}_plane", geom2=f"{name}{BITE_TOOTH_SUFFIX}", condim="1",
             solref=[2 * timestep_s, CONSTRAINT_DAMPING_RATIO], solimp=CONSTRAINT_IMPEDANCE)


def _tendons(root, muscles) -> None:
    tendon = _sub(root, "tendon")
    for item in muscles:
        spatial = _sub(tendon, "spatial", name=item.spec.name, width="0.0005")
        _sub(spatial, "site", site=f"{item.spec.name}_origin")
        _sub(spatial, "site", site=f"{item.spec.name}_insertion")


def _actuators(root, muscles, tmj: TwoDofTmj) -> None:
    actuator = _sub(root, "actuator")
    for item in muscles:
        fitted = item.actuator
        _sub(actuator, "general", name=item.spec.name, tendon=item.spec.name, dyntype="muscle", gaintype="muscle",
             biastype="none", dynprm=fitted.dynprm, gainprm=fitted.active.gainprm,
             lengthrange=fitted.active.lengthrange_m, ctrlrange=(0.0, 1.0))
    for item in muscles:
        passive = item.actuator.passive
        _sub(actuator, "general", name=f"{item.spec.name}{PASSIVE_SUFFIX}", tendon=item.spec.name,
             gaintype="fixed", gainprm=[0.0], biastype="muscle", biasprm=passive.gainprm,
             lengthrange=passive.lengthrange_m)
    damping = tmj.jaw_damping.translational_n_s_per_m
    for name, gear in zip(DAMPING_ACTUATORS, ((1, 0, 0, 0, 0, 0), (0, 1, 0, 0, 0, 0))):
        _sub(actuator, "general", name=name, site=DAMPING_SITE, refsite=DAMPING_REFERENCE, gear=gear,
             gaintype="fixed", gainprm=[0.0], biastype="affine", biasprm=(0.0, 0.0, -damping))


@dataclass(frozen=True)
class WrittenMjcf:
    """The MJCF :func:`write_mjcf` wrote and the muscles it holds."""

    path: Path
    muscles: tuple[MjcfMuscle, ...]


def _millard_numerics(root, muscles) -> None:
    """Each muscle's ported Millard parameters as a ``<custom><numeric>`` (:data:`MILLARD_NUMERIC`), for
    readers that report its fibre length (MuJoCo ignores custom data)."""
    custom = _sub(root, "custom")
    for item in muscles:
        millard = item.spec.millard
        _sub(custom, "numeric", name=f"{item.spec.name}{MILLARD_NUMERIC}",
             data=(millard.max_isometric_force_n, millard.optimal_fiber_length_mm, millard.tendon_slack_length_mm,
                   millard.pennation_deg))


def millard_parameters_of(model, name: str):
    """The ported Millard parameters an MJCF's custom numeric holds for muscle ``name``."""
    from jawport.models.ported import MillardParameters

    force, optimal_mm, slack_mm, pennation_deg = (float(v) for v in model.numeric(f"{name}{MILLARD_NUMERIC}").data)
    return MillardParameters(force, optimal_mm, slack_mm, pennation_deg)


def write_mjcf(spec: PortSpec, path: Path, mesh_files: dict[str, str],
               timestep_s: float | None = None) -> WrittenMjcf:
    """Write the MJCF of ``spec`` atomically to ``path`` (meshes expected in ``Geometry/`` beside it)."""
    muscles = mjcf_muscles(spec)
    write_bytes_atomically(Path(path), mjcf_document(spec, muscles, mesh_files, timestep_s))
    return WrittenMjcf(Path(path), muscles)


# Forward travels (mm) at which the manifest gives the path's error beyond the cubic.
PATH_ERROR_TRAVELS_MM = (12.0, 14.0, 16.0, PROTRUSION_UPPER_MM)


def mjcf_entry(spec: PortSpec, written: WrittenMjcf | None) -> dict:
    """The manifest's account of the MJCF: written or refused, and what it approximates, measured."""
    refusal = mjcf_refusal(spec)
    if refusal is not None or written is None:
        return {"written": False, "reason": refusal or "not written"}
    tmj = spec.tmj.two_dof
    return {
        "written": True,
        "path_equality": "polycoef of the articular cubic (exact to the cubic's length, then the cubic goes on)",
        "path_error_mm_beyond_cubic": {f"{s:g}": float(path_error_mm(tmj, s)) for s in PATH_ERROR_TRAVELS_MM},
        "muscle_fit_error_of_max_force": {
            m.spec.name: {"active_rms": m.actuator.active_rms_error, "active_max": m.actuator.active_max_error,
                          "passive_rms": m.actuator.passive_rms_error, "passive_max": m.actuator.passive_max_error}
            for m in written.muscles},
        "approximations": list(MJCF_APPROXIMATIONS),
    }


MJCF_APPROXIMATIONS = (
    "muscles: each Millard muscle is two MuJoCo actuators on its straight spatial tendon, a muscle actuator "
    "(MuJoCo's piecewise-quadratic force-length and force-velocity, fitted) and a passive one (MuJoCo's "
    "passive curve, fitted); MuJoCo's activation dynamics with the Millard time constants",
    "TMJ limits: MuJoCo's soft joint limits on the coordinates' ranges replace the quadratic soft limit laws",
    "bite contact (jawdemo): MuJoCo's soft contact of a sphere at each bite point with the bite plane "
    "replaces the penalty law",
    "integration: MuJoCo's implicitfast at the MJCF's time step",
)
