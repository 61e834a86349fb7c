"""The whole jaw-and-hyoid model (``jawlarynxdemo``) as DART's SKEL XML, for DART's ``SkelParser``.

One skeleton: the fixed bodies (cranium, maxilla, sternum) welded to the world; the jaw, the hyoid
and the thyroid on free joints; the cricoid on a revolute joint to the thyroid at the cricothyroid
articulation, about z (ArtiSynth's x, the hinge axis). Bodies carry their mass, centre of mass and
inertia (SI, x anterior, y up, z right) and their markers; every body frame is the world frame at
ICP. What SKEL cannot express (the muscles between the bodies, the membranes and springs, the food
bolus, ArtiSynth's one-sided TMJ surfaces) is described in the conversion's ``manifest.json``; the
file has no ``<jawport>`` element: the whole model's DART port
(:mod:`~jawport.porting.engines.dart_whole`) takes the ``.osim``'s force elements from the model the
conversion was made from, and moves the jaw on the ``.osim``'s two-DOF TMJ.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from lxml import etree

from jawport.ground.staging import write_bytes_atomically
from jawport.models import frames
from jawport.models.types import JawModel

FREE_BODIES = ("jaw", "hyoid", "thyroid")
WELDED_MASS_KG = 1e-6


def _text(values) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.ravel(values))


def _sub(parent, tag: str, text: str | None = None, **attributes):
    element = etree.SubElement(parent, tag, {k: str(v) for k, v in attributes.items()})
    if text is not None:
        element.text = text
    return element


def _body(skeleton, model: JawModel, body) -> None:
    element = _sub(skeleton, "body", name=body.name)
    _sub(element, "transformation", "0 0 0 0 0 0")
    inertia = _sub(element, "inertia")
    # a welded body's mass does not move anything; SKEL needs a positive one
    _sub(inertia, "mass", _text(body.mass_kg if body.dynamic else WELDED_MASS_KG))
    _sub(inertia, "offset", _text(frames.point_to_si(body.com_mm)))
    matrix = frames.inertia_to_si(body.inertia_kg_mm2) if body.dynamic else np.eye(3) * WELDED_MASS_KG * 1e-6
    moment = _sub(inertia, "moment_of_inertia")
    for tag, (i, j) in (("ixx", (0, 0)), ("iyy", (1, 1)), ("izz", (2, 2)),
                        ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyz", (1, 2))):
        _sub(moment, tag, _text(matrix[i, j]))
    for marker in model.markers:
        if marker.body == body.name:
            _sub(_sub(element, "marker", name=marker.name), "offset", _text(frames.point_to_si(marker.position_mm)))


def _joints(skeleton, model: JawModel) -> None:
    hinges = {joint.body_a: joint for joint in model.joints}
    for body in model.bodies:
        if body.name in hinges:
            hinge = hinges[body.name]
            element = _sub(skeleton, "joint", type="revolute", name=hinge.name)
            _sub(element, "parent", hinge.body_b)
            _sub(element, "child", body.name)
            _sub(element, "transformation", _text([*frames.point_to_si(hinge.point_mm), 0.0, 0.0, 0.0]))
            _sub(_sub(element, "axis"), "xyz", _text(np.abs(frames.vector_to_si(hinge.axis))))
            continue
        kind = "free" if body.name in FREE_BODIES else "weld"
        element = _sub(skeleton, "joint", type=kind, name=f"{body.name}_{kind}")
        _sub(element, "parent", "world")
        _sub(element, "child", body.name)


def whole_skel_document(model: JawModel) -> bytes:
    """The ``.skel`` text (UTF-8 bytes) of the whole model's bodies, joints and markers."""
    root = etree.Element("skel", version="1.0")
    root.append(etree.Comment(" jawport: the jaw-and-hyoid model's bodies; SI units, x anterior, y up, z right "))
    world = _sub(root, "world", name=model.name)
    physics = _sub(world, "physics")
    _sub(physics, "time_step", _text(model.artisynth.max_step_s))
    _sub(physics, "gravity", _text(frames.vector_to_si(model.gravity_mm_s2) * frames.MM_TO_M))
    skeleton = _sub(world, "skeleton", name=model.name)
    _sub(skeleton, "mobile", "true")
    parents_first = sorted(model.bodies, key=lambda b: b.name in {j.body_a for j in model.joints})
    for body in parents_first:
        _body(skeleton, model, body)
    _joints(skeleton, model)
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")


def write_whole_skel(model: JawModel, path: Path) -> Path:
    write_bytes_atomically(Path(path), whole_skel_document(model))
    return Path(path)
