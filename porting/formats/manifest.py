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
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from jawport.joints.kinds import Tmj, visit
from jawport.joints.saloon import SaloonTmj
from jawport.joints.two_dof import TwoDofTmj
from jawport.models.ported import PortedModel
from jawport.porting.formats.opensim import OPENSIM_DOCUMENT_VERSION
from jawport.version import __version__

TWO_DOF_APPROXIMATIONS = (
    "TMJ: ArtiSynth's unilateral constraints at each condyle point (curved articular surface as "
    "20 planar segments, posterior wall, lateral wall with its offset and +/-1 degree; medial "
    "walls disabled) are replaced by the thesis's two-DOF joint: one CustomJoint at the condyle "
    "mid-point, rotation tmj_opening about the intercondylar axis and translation tmj_protrusion "
    "along the cubic articular path (a SimmSpline that reproduces the cubic; beyond 12 mm the path "
    "continues along its end tangent, as ArtiSynth's last planar segment extends), with soft quadratic "
    "limits (ExpressionBasedCoordinateForce; protrusion 0 to 20 mm) instead of unilateral planes",
    "TMJ: lateral and asymmetric jaw movements are impossible with the two-DOF joint; both condyles "
    "move together and cannot separate from the articular path",
)
SALOON_APPROXIMATIONS = (
    "TMJ: ArtiSynth's unilateral constraints at each condyle point are replaced by the saloon-door "
    "TMJ (thesis ch. 6): a pin at each condyle point, coupled to the phantom coordinate tmj_lateral "
    "through C2 blended SimmSpline couplers, in front of the two-DOF joint (tmj_opening, "
    "tmj_protrusion along the articular path); the jaw turns about one condyle at a time",
    "TMJ: the condyles cannot leave the articular path; lateral movement is a turn about a pin, "
    "not the sliding of ArtiSynth's unilateral surfaces",
)
COMMON_APPROXIMATIONS = (
    "bite planes (unilateral, 10 degrees) are dropped",
    "jaw damping: ArtiSynth's frame damping of the configuration is kept: a zero-stiffness "
    "BushingForce between ground and the jaw at the jaw frame origin (the world origin at ICP); "
    "the coordinate force laws carry no damping, and the Millard fibre damping is 0 because the "
    "Peck muscles have none",
    "muscles: ArtiSynth's Peck axial muscles become Millard2012EquilibriumMuscle with rigid tendon, "
    "OpenSim's default curves, first-order activation dynamics (0.01/0.04 s) and minimum "
    "activation 0; straight-line paths from origin to insertion",
    "integration: ArtiSynth's integrator and step are not carried over; OpenSim chooses its integrator",
)


JAWDEMO_APPROXIMATIONS = (
    "TMJ (ArtiSynth configuration jawdemo): ArtiSynth's flat two-sided planes at 40 degrees through the "
    "condyle points, with the one-sided posterior and lateral walls, become the two-DOF joint along a straight "
    "path descending at 40 degrees (the cubic path with zero cubic and square terms); the posterior walls "
    "are the protrusion law's soft lower limit at 0 mm; lateral and asymmetric movements are impossible",
    "bite planes (one-sided, 10 degrees) become a stiff one-sided contact law at the bite points lbite and "
    "rbite: F = k max(-d, 0)^2 along the plane normal (k in N/mm^2, d the signed distance in mm), an "
    "ExpressionBasedBushingForce per point in OpenSim",
)


@dataclass(frozen=True)
class _Approximations:
    """What a port with a TMJ approximates or drops of the ArtiSynth model run in ``configuration``."""

    configuration: str

    def two_dof(self, tmj: TwoDofTmj) -> list[str]:
        if self.configuration == "jawdemo":
            common = [a for a in COMMON_APPROXIMATIONS if not a.startswith("bite planes")]
            return [*JAWDEMO_APPROXIMATIONS, *common]
        return [*TWO_DOF_APPROXIMATIONS, *COMMON_APPROXIMATIONS]

    def saloon(self, tmj: SaloonTmj) -> list[str]:
        return [*SALOON_APPROXIMATIONS, *COMMON_APPROXIMATIONS]


def port_approximations(tmj: Tmj, configuration: str = "jawmodel") -> list[str]:
    """What a port with the TMJ ``tmj`` approximates or drops of the ArtiSynth model run in the
    ArtiSynth ``configuration``."""
    return visit(tmj, _Approximations(configuration))


@dataclass(frozen=True)
class _SaloonDoorEntry:
    """The saloon door's part of the manifest's TMJ entry (none for the two-DOF joint)."""

    spline_errors: tuple

    def two_dof(self, tmj: TwoDofTmj) -> dict | None:
        return None

    def saloon(self, tmj: SaloonTmj) -> dict | None:
        return _saloon_entry(tmj, self.spline_errors)


def tmj_entry(tmj: Tmj, spline_errors=()) -> dict:
    """The TMJ of a ported model, JSON-ready: kind, parameters and (saloon door) approximation errors."""
    two_dof = tmj.two_dof
    entry = {
        "kind": tmj.kind,
        "coordinates": list(tmj.coordinates),
        "centre_mm": list(two_dof.centre_mm),
        "articular_path": {"length_mm": two_dof.path.length_mm, "drop_mm": two_dof.path.drop_mm,
                           "start_slope_deg": two_dof.path.start_slope_deg,
                           "end_slope_deg": two_dof.path.end_slope_deg},
        "jaw_damping": {"point_mm": list(two_dof.jaw_damping.point_mm),
                        "translational_n_s_per_m": two_dof.jaw_damping.translational_n_s_per_m,
                        "rotational_n_m_s_per_rad": two_dof.jaw_damping.rotational_n_m_s_per_rad},
    }
    contact = two_dof.bite_contact
    if contact is not None:
        entry["bite_contact"] = {"points_mm": dict(zip(contact.names, map(list, contact.points_mm))),
                                 "normal": list(contact.normal), "stiffness_n_per_mm2": contact.stiffness_n_per_mm2}
    saloon_door = visit(tmj, _SaloonDoorEntry(tuple(spline_errors)))
    if saloon_door is not None:
        entry["saloon_door"] = saloon_door
    return entry


def _saloon_entry(saloon, errors) -> dict:
    return {
        "blend_width_rad": saloon.ramp.width_rad,
        "blend_leak_rad": saloon.ramp.leak_rad,
        "lateral_range_rad": list(saloon.lateral_range_rad),
        "pin_axis_left": list(saloon.left.axis),
        "pin_axis_right": list(saloon.right.axis),
        "approximation": {
            "opensim_simmspline_max_error_rad": max((e.value_rad for e in errors), default=None),
            "opensim_simmspline_errors": [{"function": e.name, "value_rad": e.value_rad,
                                           "first_derivative": e.first, "second_derivative": e.second}
                                          for e in errors],
            "dart_coupling_error_rad": 0.0,
            "dart_coupling": "reduced coordinates (opening, protrusion, lateral): pin angles and tilts are "
                             "evaluated exactly from the lateral coordinate at every step",
        },
        "notes": [
            "the jaw damping (ArtiSynth's frame damping) acts on the jaw body as in the two-DOF port; "
            "the lateral coordinate law has soft limits only",
            "with variant 'saloon' (pins translating strictly forward) a forward pull on both condyles "
            "balanced by the articular path makes lateral = 0 an unstable equilibrium; 'saloon-path' "
            "keeps it stable",
        ],
    }


def sha256_of(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def tool_versions() -> dict[str, str]:
    """Versions of jawport, Python and the libraries the conversion uses (no engine import)."""
    versions = {"jawport": __version__, "python": platform.python_version(),
                "opensim_document_version": OPENSIM_DOCUMENT_VERSION}
    for package in ("lxml", "numpy", "scipy", "opensim", "mujoco"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = "not installed"
    return versions


def conversion_manifest(ported: PortedModel, model_folder: Path, output_folder: Path, outputs: list[Path],
                        options: dict[str, str] | None = None, spline_errors=()) -> dict:
    """The manifest of one conversion; ``outputs`` are files in ``output_folder``."""
    document = model_manifest(ported, model_folder, spline_errors)
    document["options"] = options or {}
    document["outputs"] = [{"path": shown_path(p, output_folder), "sha256": sha256_of(p)} for p in outputs]
    return document


def model_manifest(ported: PortedModel, model_folder: Path | None = None, spline_errors=()) -> dict:
    """Inputs, tools, approximations, TMJ and notes of a ported model (no outputs).

    Input paths are relative to ``model_folder`` (default: the folder holding the inputs).
    """
    model = ported.source
    if model_folder is None and model.sources:
        model_folder = Path(os.path.commonpath([str(s.path.parent) for s in model.sources]))
    return {
        "model": model.name,
        "artisynth": model.artisynth.name,
        "inputs": [{"path": shown_path(s.path, model_folder), "sha256": s.sha256} for s in model.sources],
        "tools": tool_versions(),
        "approximations": port_approximations(ported.tmj, model.artisynth.name),
        "reader_notes": list(model.notes),
        "porting_method": ported.porting_method,
        "passive_opening_lengths": passive_length_source(ported),
        "passive_opening_lengths_mm": {m.name: m.passive_opening_length_mm for m in ported.muscles},
        "tmj": tmj_entry(ported.tmj, spline_errors),
        "porting_notes": list(ported.notes),
    }


def passive_length_source(ported: PortedModel) -> str:
    """Whether the passive-opening lengths were simulated or the rest lengths stood in."""
    if all(m.passive_opening_length_mm == m.muscle.rest_length_mm for m in ported.muscles):
        return "rest lengths (ICP) stood in for the passive-opening lengths"
    return "from a passive-opening simulation"


def manifest_bytes(document: dict) -> bytes:
    return (json.dumps(document, indent=2, sort_keys=False) + "\n").encode()


def shown_path(path: Path, folder: Path | None) -> str:
    """``path`` relative to ``folder`` when inside it."""
    if folder is None:
        return str(path)
    path, folder = Path(path).resolve(), Path(folder).resolve()
    try:
        return str(path.relative_to(folder))
    except ValueError:
        return str(path)
