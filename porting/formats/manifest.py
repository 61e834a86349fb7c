"""``manifest.json``: what a conversion read, with which tools, and what it approximated.

The manifest lists every input file with its SHA-256 (paths relative to the model folder
when inside it), the versions of the tools involved, every ArtiSynth feature that the port
approximates or drops, and the notes of the reader and of the muscle porting.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
from importlib import metadata
from pathlib import Path

from jawport.version import __version__
from jawport.models.ported import PortedModel
from jawport.models.types import JawModel
from jawport.porting.formats.opensim import OPENSIM_DOCUMENT_VERSION

PORT_APPROXIMATIONS = (
    "TMJ: ArtiSynth's unilateral constraints at each condyle point (curved articular surface as "
    "20 planar segments, posterior wall, lateral wall with offset -0.1 mm and +/-1 degree; medial "
    "walls disabled) are replaced by the thesis's two-DOF joint: one CustomJoint at the condyle "
    "mid-point, rotation tmj_opening about the intercondylar axis and translation tmj_protrusion "
    "along the cubic articular path (a SimmSpline that reproduces the cubic; beyond 12 mm the path "
    "continues along its end tangent, as ArtiSynth's last planar segment extends), with soft quadratic "
    "limits (ExpressionBasedCoordinateForce; protrusion 0 to 20 mm) instead of unilateral planes",
    "TMJ: lateral and asymmetric jaw movements are impossible with the two-DOF joint; both condyles "
    "move together and cannot separate from the articular path",
    "bite planes (unilateral, 10 degrees) are dropped",
    "jaw damping: ArtiSynth's frame damping (translational 0.403, rotary 1089, times 1000) is kept: "
    "a zero-stiffness BushingForce between ground and the jaw at the jaw frame origin (the world "
    "origin at ICP); the coordinate force laws carry no damping, and the Millard fibre damping is 0 "
    "because the Peck muscles have none",
    "muscles: ArtiSynth's Peck axial muscles become Millard2012EquilibriumMuscle with rigid tendon, "
    "OpenSim's default curves, first-order activation dynamics (0.01/0.04 s) and minimum "
    "activation 0; straight-line paths from origin to insertion",
    "integration: ArtiSynth's RK4 at 1e-4 s is not carried over; OpenSim chooses its integrator",
)


def sha256_of(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def tool_versions() -> dict[str, str]:
    """Versions of jawport, Python and the libraries the conversion uses (no engine import)."""
    versions = {"jawport": __version__, "python": platform.python_version(),
                "opensim_document_version": OPENSIM_DOCUMENT_VERSION}
    for package in ("lxml", "numpy", "scipy", "opensim"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = "not installed"
    return versions


def manifest(ported: PortedModel, model_folder: Path, output_folder: Path, outputs: list[Path],
             options: dict[str, str] | None = None) -> dict:
    """The manifest of one conversion; ``outputs`` are files in ``output_folder``."""
    document = build_manifest(ported.source, ported, model_folder)
    document["options"] = options or {}
    document["outputs"] = [{"path": _shown(p, output_folder), "sha256": sha256_of(p)} for p in outputs]
    return document


def build_manifest(model: JawModel, ported: PortedModel | None = None, model_folder: Path | None = None) -> dict:
    """Inputs, tools, approximations and notes of a model (and of its port, when given).

    Input paths are relative to ``model_folder`` (default: the folder holding the inputs).
    """
    if model_folder is None and model.sources:
        model_folder = Path(os.path.commonpath([str(s.path.parent) for s in model.sources]))
    document = {
        "model": model.name,
        "inputs": [{"path": _shown(s.path, model_folder), "sha256": s.sha256} for s in model.sources],
        "tools": tool_versions(),
        "approximations": list(PORT_APPROXIMATIONS),
        "reader_notes": list(model.notes),
    }
    if ported is not None:
        document.update({
            "porting_method": ported.porting_method,
            "passive_opening_lengths": passive_length_source(ported),
            "tmj": ported.tmj,
            "porting_notes": list(ported.notes),
        })
    return document


def passive_length_source(ported: PortedModel) -> str:
    """Whether the passive-opening lengths were simulated or the rest lengths stood in."""
    if all(m.passive_opening_length_mm == m.muscle.rest_length_mm for m in ported.muscles):
        return "rest lengths (ICP) stood in for the passive-opening lengths"
    return "from a passive-opening simulation"


def manifest_bytes(document: dict) -> bytes:
    return (json.dumps(document, indent=2, sort_keys=False) + "\n").encode()


def _shown(path: Path, folder: Path | None) -> str:
    if folder is None:
        return str(path)
    path, folder = Path(path).resolve(), Path(folder).resolve()
    try:
        return str(path.relative_to(folder))
    except ValueError:
        return str(path)
