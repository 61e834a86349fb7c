"""The saloon-door outputs of ``jawport convert --tmj saloon|saloon-path``.

:func:`write_saloon_models` writes the OpenSim model (``<name>.osim``, meshes as the two-DOF
writer writes them) and the DART model (``<name>.skel``) of a ported jaw with the saloon-door
TMJ, after checking that every OpenSim SimmSpline stays within 1e-6 rad of the exact
function; :func:`saloon_manifest_entry` is what the conversion manifest records about the
joint: variant, parameters and approximation errors.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from jawport.joints.saloon import SaloonTmj, saloon_tmj_for
from jawport.models.ported import PortedModel
from jawport.porting.formats.opensim_saloon import (MAX_SPLINE_ERROR_RAD, SplineError, check_spline_errors,
                                            write_saloon_opensim_model)
from jawport.porting.formats.opensim import write_opensim_model

TMJ_CHOICES = ("two-dof", "saloon", "saloon-path")


@dataclass(frozen=True)
class SaloonOutputs:
    """Files written for one saloon-door conversion and the manifest entry describing them."""

    osim: Path
    skel: Path
    meshes: tuple[Path, ...]
    manifest_entry: dict


def write_saloon_models(ported: PortedModel, variant: str, folder: Path, name: str | None = None,
                        **joint_parameters) -> SaloonOutputs:
    """Write ``<folder>/<name>.osim`` (+ meshes) and ``<folder>/<name>.skel`` with the saloon-door TMJ.

    ``joint_parameters`` go to :func:`~jawport.joints.saloon.saloon_tmj_for` (blend width,
    path, pin axis, lateral range); bad ones raise ConversionError before anything is written.
    """
    from jawport.porting.engines.dart_saloon import write_saloon_skel

    saloon = saloon_tmj_for(ported.source, variant, **joint_parameters)
    errors = check_spline_errors(saloon)
    folder = Path(folder)
    name = name or ported.source.name
    two_dof_files = write_opensim_model(_as_two_dof(ported), folder, name)
    osim = write_saloon_opensim_model(ported, saloon, two_dof_files.osim)
    skel = write_saloon_skel(ported, saloon, folder / f"{name}.skel")
    return SaloonOutputs(osim, skel, two_dof_files.meshes, saloon_manifest_entry(saloon, errors))


def _as_two_dof(ported: PortedModel) -> PortedModel:
    import dataclasses

    return dataclasses.replace(ported, tmj="two-dof")


def saloon_manifest_entry(saloon: SaloonTmj, errors: tuple[SplineError, ...]) -> dict:
    """Variant, parameters and approximation errors of a saloon-door TMJ, JSON-ready."""
    return {
        "variant": saloon.variant,
        "blend_width_rad": saloon.ramp.width_rad,
        "blend_leak_rad": saloon.ramp.leak_rad,
        "lateral_range_rad": list(saloon.lateral_range_rad),
        "pin_axis_left": list(saloon.left.axis),
        "pin_axis_right": list(saloon.right.axis),
        "articular_path": {"length_mm": saloon.two_dof.path.length_mm, "drop_mm": saloon.two_dof.path.drop_mm,
                           "start_slope_deg": saloon.two_dof.path.start_slope_deg,
                           "end_slope_deg": saloon.two_dof.path.end_slope_deg},
        "approximation": {
            "opensim_simmspline_max_error_rad": max(e.value_rad for e in errors),
            "opensim_simmspline_limit_rad": MAX_SPLINE_ERROR_RAD,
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
