"""Section "model summary": bodies, muscles, joints, tool versions, input hashes, manifest."""

from __future__ import annotations

import json
from importlib import metadata

from jawport.report.context import CONVERSION_OUTPUTS, CONVERTED_MANIFEST, ReportContext
from jawport.report.guard import guarded, missing

TITLE = "Model summary"
DESCRIPTION = ("What the report was built from: the bodies, muscles and joints of the model, the tool versions, the "
               "input files and the conversion manifest.")
TOOLS = ("jawport", "opensim", "dartpy", "numpy", "fmpy", "cvxpy")


def tool_versions() -> dict[str, str]:
    """Installed distribution versions, read from package metadata (nothing is imported)."""
    versions = {}
    for name in TOOLS:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def compute(context: ReportContext) -> dict:
    model = context.model
    return {
        "model": model.name,
        "model_folder": str(context.model_folder),
        "bodies": [_body(b) for b in model.bodies],
        "muscles": [m.name for m in model.muscles],
        "muscle_count": len(model.muscles),
        "markers": [m.name for m in model.markers],
        "joints": guarded(_joints, context),
        "tool_versions": tool_versions(),
        "input_files": [{"path": _relative(s.path, context), "sha256": s.sha256} for s in model.sources],
        "manifest": guarded(_manifest, context),
        "conversion_outputs": conversion_outputs(context),
    }


def conversion_outputs(context: ReportContext) -> dict:
    """Which files of ``jawport convert`` / ``jawport fmu build`` the report found and used."""
    if context.converted_dir is None:
        return {"folder": None, "note": "no conversion output given: every model was made by the report"}
    found: dict[str, object] = {"folder": str(context.converted_dir)}
    for name in CONVERSION_OUTPUTS:
        path = context.converted_dir / name
        found[name] = "present" if path.is_file() else missing(f"{path} not found; the report made its own")
    return found


def _body(body) -> dict:
    return {"name": body.name, "dynamic": body.dynamic, "mass_kg": body.mass_kg,
            "com_mm": list(body.com_mm), "mesh": None if body.mesh is None else body.mesh.source.name}


def _joints(context: ReportContext) -> list[dict]:
    tmj = context.tmj
    return [_two_dof_joint(tmj), guarded(_saloon_joint, context)]


def _saloon_joint(context: ReportContext) -> dict:
    """The saloon-door TMJ the lateral-excursion runs use, as ``jawport convert --tmj`` records it."""
    from jawport.porting.engines.opensim_functions import check_spline_errors
    from jawport.porting.formats.manifest import tmj_entry

    saloon = context.saloon_ported.tmj
    return {"name": f"tmj ({saloon.variant})", **tmj_entry(saloon, check_spline_errors(saloon))}


def _two_dof_joint(tmj) -> dict:
    return {
        "name": "tmj (two-dof)",
        "centre_mm": list(tmj.centre_mm),
        "coordinates": {
            "tmj_opening": {"unit": "rad", "range": list(tmj.opening_range_rad)},
            "tmj_protrusion": {"unit": "mm", "range": list(tmj.protrusion_range_mm)},
        },
    }


def _relative(path, context: ReportContext) -> str:
    try:
        return str(path.relative_to(context.model_folder))
    except ValueError:
        return str(path)


def _manifest(context: ReportContext) -> dict:
    path = context.converted_file(CONVERTED_MANIFEST)
    if path is None:
        return {"source": "computed", "content": _computed_manifest(context)}
    if not path.is_file():
        return missing(f"{path} not found (run `jawport convert -o {path.parent}`)")
    try:
        return {"source": str(path), "content": json.loads(path.read_text(encoding="utf-8"))}
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        return missing(f"{path} is not readable JSON ({error})")


def _computed_manifest(context: ReportContext) -> dict:
    """The manifest ``jawport convert`` would write for the report's model (without its outputs)."""
    from jawport.porting.engines.opensim_functions import check_spline_errors
    from jawport.porting.formats.manifest import model_manifest

    return model_manifest(context.ported, context.model_folder, check_spline_errors(context.ported.tmj))


def tables(data: dict) -> list:
    from jawport.report.tables import key_value_table, table

    found = [
        table("summary-bodies", "Bodies", ("body", "dynamic", "mass [kg]", "COM [mm]", "mesh"),
              [(b["name"], b["dynamic"], b["mass_kg"], _triple(b["com_mm"]), b["mesh"]) for b in data["bodies"]]),
        key_value_table("summary-counts", "Model", {
            "model": data["model"], "muscles": data["muscle_count"], "markers": len(data["markers"]),
            "joints": ", ".join(j.get("name", "-") for j in data["joints"]) if isinstance(data["joints"], list)
            else "-"}),
        key_value_table("summary-tools", "Tool versions", data["tool_versions"]),
        table("summary-inputs", "Input files", ("file", "SHA-256"),
              [(f["path"], f["sha256"]) for f in data["input_files"]], folded=True),
    ]
    manifest = data["manifest"]
    if "content" in manifest and isinstance(manifest["content"], dict):
        found.append(key_value_table("summary-manifest", f"Conversion manifest ({manifest['source']})",
                                     {k: _compact(v) for k, v in manifest["content"].items()}))
    return found


def _triple(values) -> str:
    return ", ".join(f"{v:.2f}" for v in values)


def _compact(value) -> str:
    """A manifest entry on one line: file lists by their paths (the hashes are in the input-files table)."""
    if isinstance(value, list) and value and all(isinstance(v, dict) and "sha256" in v for v in value):
        value = f"{len(value)} files: " + ", ".join(str(v.get("path", "?")) for v in value)
    text = value if isinstance(value, str) else json.dumps(value)
    if len(text) <= 600:
        return text
    cut = text.rfind(" ", 0, 600)
    return text[:cut if cut > 0 else 600] + " ..."


def plots(data: dict) -> list:
    return []
