"""The jaw FMUs as the FMI cross-check rules ask an exporting tool to submit them.

The rules (modelica/fmi-cross-check, ``FMI-CROSS-CHECK-RULES.md``, version 4.1, sections 9.1.4,
9.1.5 and appendix B; ``README.md``) put each exported FMU in
``fmus/<FMI version>/<cs|me>/<platform>/<tool>/<tool version>/<model name>/`` with:

- ``<name>.fmu``;
- ``<name>_in.csv``: the input signals, every input of modelDescription.xml (linear
  interpolation between rows); here the maximal opening (the thesis's opener set at 1, every
  other excitation and the external force 0);
- ``<name>_ref.csv``: the reference result, at most about 10 variables, StartTime to StopTime;
  here the lower incisor and the TMJ's force on the jaw at each condyle;
- ``<name>_ref.opt``: ``StartTime``, ``StopTime``, ``StepSize``, ``RelTol``;
- ``README.md``.

CSV files as appendix B has them: comma-separated, the names quoted in the first line, time
first, numbers as C literals (``%.17g``); every file under 1 MB (checked when written). The
reference is the FMU's run in FMPy at the step of ``_ref.opt`` (Model Exchange: FMPy's CVode at
its ``RelTol``), the excitations given as start values; an importer reproduces it from
``_in.csv`` and ``_ref.opt``. Where the FMI Compliance Checker is given or on PATH
(:mod:`jawport.fmu.compliance`), each FMI 2 variant has its ``<name>_cc.log`` (section 9.1.5),
and the README gives the checker's counts; without it the README says it was not run.

The variants are data (:data:`VARIANTS`): each TMJ, FMI version and interface type. One FMU
serves both interface types of a TMJ and FMI version; a Model Exchange variant needs an FMU
with that interface and is refused without it.
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jawport.fmu.build import build_fmu
from jawport.fmu.compliance import CHECKED_FMI_VERSIONS, ME_EULER_STEP_S, CheckerRun, CheckerSummary, run_checker
from jawport.fmu.platforms import HOST_PLATFORM
from jawport.fmu.tmj_models import FMU_TMJ_MODELS
from jawport.ground.errors import ModelError
from jawport.models.excitations import THESIS_OPENERS
from jawport.porting.ported.port_spec import PortSpec
from jawport.version import __version__

TOOL = "jawport"
INTERFACE_TYPES = {"cs": "CoSimulation", "me": "ModelExchange"}
MAXIMAL_OPENING = dict.fromkeys(THESIS_OPENERS, 1.0)
REFERENCE_OUTPUTS = tuple(f"{name}_{axis}" for name in ("lowerincisor", "tmj_left_force", "tmj_right_force")
                          for axis in "xyz")
START_S = 0.0
STOP_S = 1.0
STEP_S = 1e-3
RELATIVE_TOLERANCE = 1e-6
MAX_FILE_BYTES = 1_000_000


@dataclass(frozen=True)
class CrossCheckVariant:
    """One FMU of the package: its TMJ (a kind of :data:`~jawport.fmu.tmj_models.FMU_TMJ_MODELS`), FMI
    version and interface type."""

    tmj: str
    fmi_version: int
    interface: str = "cs"

    @property
    def model_name(self) -> str:
        return FMU_TMJ_MODELS[self.tmj].crosscheck_name

    def folder(self) -> Path:
        """The variant's folder in the package."""
        return (Path("fmus") / f"{self.fmi_version}.0" / self.interface / HOST_PLATFORM / TOOL / __version__
                / self.model_name)


VARIANTS = tuple(CrossCheckVariant(tmj, version, interface) for tmj in ("two-dof", "saloon") for version in (2, 3)
                 for interface in INTERFACE_TYPES)


def csv_text(names: Sequence[str], rows: np.ndarray) -> str:
    """A CSV of the cross-check rules: quoted names, then rows of C literals."""
    header = ",".join(f'"{name}"' for name in names)
    lines = (",".join(f"{float(value):.17g}" for value in row) for row in np.atleast_2d(rows))
    return "\n".join([header, *lines]) + "\n"


def ref_opt_text() -> str:
    return (f"StartTime, {START_S!r}\nStopTime, {STOP_S!r}\nStepSize, {STEP_S!r}\n"
            f"RelTol, {RELATIVE_TOLERANCE!r}\n")


def input_table(description, excitations: Mapping[str, float]) -> tuple[list[str], np.ndarray]:
    """(names, rows) of ``_in.csv``: time and every input, held from StartTime to StopTime."""
    inputs = [v.name for v in description.modelVariables if v.causality == "input"]
    unknown = sorted(set(excitations) - set(inputs))
    if unknown:
        raise ModelError(f"the FMU has no input {', '.join(unknown)}")
    values = [float(excitations.get(name, 0.0)) for name in inputs]
    return ["time", *inputs], np.array([[START_S, *values], [STOP_S, *values]])


def reference_table(fmu_path: Path, interface: str, excitations: Mapping[str, float]) -> np.ndarray:
    """The FMU's run in FMPy from StartTime to StopTime at StepSize: rows of time and the outputs."""
    import fmpy

    result = fmpy.simulate_fmu(str(fmu_path), start_time=START_S, stop_time=STOP_S, step_size=STEP_S,
                               output_interval=STEP_S, fmi_type=INTERFACE_TYPES[interface],
                               relative_tolerance=RELATIVE_TOLERANCE, start_values=dict(excitations),
                               output=list(REFERENCE_OUTPUTS))
    return np.column_stack([result["time"], *(result[name] for name in REFERENCE_OUTPUTS)])


def checker_text(variant: CrossCheckVariant, summary: CheckerSummary | None) -> str:
    """The README's section on the FMI Compliance Checker."""
    if summary is None:
        return ("No `_cc.log` is included: the FMI Compliance Checker was not run for this package "
                "(`jawport fmu crosscheck --checker PATH`).\n")
    how = (f"forward Euler at {ME_EULER_STEP_S:g} s" if variant.interface == "me"
           else f"a communication step of {STEP_S:g} s")
    return (f"`{variant.model_name}_cc.log`: the FMI Compliance Checker on this FMU as "
            f"{INTERFACE_TYPES[variant.interface]}, with `_in.csv`, to {STOP_S:g} s at {how}: {summary}.\n")


def readme_text(variant: CrossCheckVariant, description: str, checked: CheckerSummary | None = None) -> str:
    opened = ", ".join(MAXIMAL_OPENING)
    solver = (f"FMPy's CVode at the relative tolerance {RELATIVE_TOLERANCE:g}, output every {STEP_S:g} s"
              if variant.interface == "me" else f"a communication step of {STEP_S:g} s")
    return (f"# {variant.model_name}\n\n"
            f"FMI {variant.fmi_version}.0 {INTERFACE_TYPES[variant.interface]} FMU exported by {TOOL} {__version__}: "
            f"{description}\n\n"
            f"## Experiment\n\nThe maximal opening: the excitations {opened} at 1, every other input 0 "
            f"(`{variant.model_name}_in.csv`), from {START_S:g} s to {STOP_S:g} s with {solver} "
            f"(`{variant.model_name}_ref.opt`). {_reproduction(variant)}\n\n"
            f"## Reference\n\n`{variant.model_name}_ref.csv`: the lower incisor (m) and the TMJ's force on the jaw at "
            "each condyle (N), SI units in the FMU's ground frame (x anterior, y up, z right), computed with FMPy "
            "from the FMU's Linux library.\n\n"
            f"## Compliance Checker\n\n{checker_text(variant, checked)}")


def _reproduction(variant: CrossCheckVariant) -> str:
    if variant.interface == "me":
        return ("The importer's own solver integrates the FMU's derivatives; another solver or tolerance gives the "
                "reference to within its accuracy.")
    return ("The FMU integrates with its own fixed internal step (parameter `internal_step`), so an importer at the "
            "same communication step reproduces the reference to rounding.")


def _check_sizes(folder: Path) -> None:
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        if path.stat().st_size >= MAX_FILE_BYTES:
            raise ModelError(f"{path.name} is {path.stat().st_size} bytes; the cross-check rules allow under 1 MB")


def _fmu_of(spec: PortSpec, variant: CrossCheckVariant, path: Path, built: dict[tuple[str, int], Path]) -> None:
    """The variant's FMU at ``path``: built for the first interface type of its TMJ and FMI version,
    copied for the other."""
    key = (variant.tmj, variant.fmi_version)
    if key in built:
        shutil.copyfile(built[key], path)
    else:
        build_fmu(spec, path, variant.fmi_version)
        built[key] = path


def _check(variant: CrossCheckVariant, folder: Path, checker: Path | None) -> CheckerSummary | None:
    """The Compliance Checker's run on an FMI 2 variant, logged as ``<name>_cc.log``; None without a checker."""
    if checker is None or variant.fmi_version not in CHECKED_FMI_VERSIONS:
        return None
    name = variant.model_name
    step = ME_EULER_STEP_S if variant.interface == "me" else STEP_S
    run = CheckerRun(variant.interface, STOP_S, step, folder / f"{name}_in.csv")
    return run_checker(checker, folder / f"{name}.fmu", run, folder / f"{name}_cc.log")


def write_variant(spec: PortSpec, variant: CrossCheckVariant, root: Path,
                  built: dict[tuple[str, int], Path] | None = None, checker: Path | None = None) -> Path:
    """Write one variant's folder under ``root`` (its FMU copied from ``built`` where one is there);
    returns the folder."""
    from fmpy import read_model_description

    folder = root / variant.folder()
    folder.mkdir(parents=True)
    name = variant.model_name
    fmu_path = folder / f"{name}.fmu"
    _fmu_of(spec, variant, fmu_path, {} if built is None else built)
    description = read_model_description(str(fmu_path))
    if variant.interface == "me" and description.modelExchange is None:
        raise ModelError(f"{name}: the FMI {variant.fmi_version} FMU has no Model Exchange interface")
    (folder / f"{name}_in.csv").write_text(csv_text(*input_table(description, MAXIMAL_OPENING)))
    reference = reference_table(fmu_path, variant.interface, MAXIMAL_OPENING)
    (folder / f"{name}_ref.csv").write_text(csv_text(["time", *REFERENCE_OUTPUTS], reference))
    (folder / f"{name}_ref.opt").write_text(ref_opt_text())
    checked = _check(variant, folder, checker)
    (folder / "README.md").write_text(readme_text(variant, description.description or "", checked))
    _check_sizes(folder)
    return folder


def write_crosscheck_package(specs: Mapping[str, PortSpec], root: Path,
                             variants: Sequence[CrossCheckVariant] = VARIANTS,
                             checker: Path | None = None) -> list[Path]:
    """Write every variant (its TMJ's ported jaw from ``specs``) under ``root``, each FMI 2 variant
    checked by ``checker`` (the Compliance Checker) when given; returns their folders."""
    missing = sorted({v.tmj for v in variants} - set(specs))
    if missing:
        raise ModelError(f"no ported jaw with the TMJ {', '.join(missing)} for the cross-check package")
    built: dict[tuple[str, int], Path] = {}
    return [write_variant(specs[variant.tmj], variant, root, built, checker) for variant in variants]


def variant_specs(model, variants: Sequence[CrossCheckVariant] = VARIANTS) -> dict[str, PortSpec]:
    """TMJ -> ``model`` (a JawModel) ported as ``jawport convert --tmj TMJ`` ports it, for each TMJ
    of ``variants`` (one passive opening for all)."""
    from jawport.porting.methods.catalogue import port
    from jawport.porting.methods.passive_opening import passive_opening_lengths
    from jawport.porting.ported.port_spec import port_spec

    lengths = passive_opening_lengths(model)
    return {tmj: port_spec(port(model, tmj=tmj, passive_lengths_mm=lengths))
            for tmj in dict.fromkeys(v.tmj for v in variants)}


def write_crosscheck(output: Path, model=None, checker: Path | None = None) -> list[Path]:
    """Write the cross-check package of ``model`` (a JawModel; default: the embedded model) into the
    folder ``output`` (whole or not at all), the FMI 2 variants checked by ``checker`` when given;
    returns the variants' folders."""
    from jawport.ground.staging import staged_directory
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model

    specs = variant_specs(read_artisynth_model(hannam2008_folder()) if model is None else model)
    with staged_directory(Path(output)) as stage:
        folders = write_crosscheck_package(specs, stage, checker=checker)
        return [Path(output) / folder.relative_to(stage) for folder in folders]
