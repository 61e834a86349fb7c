"""The jaw FMU in a System Structure and Parameterization (SSP 1.0) package, one parameter set per
configuration of the model, so that an importer switches configurations without a new FMU.

The package (a ZIP archive, ``.ssp``) holds, as SSP 1.0 lays it out:

- ``resources/<model identifier>.fmu``: the FMI 2 co-simulation FMU of the first configuration;
- ``resources/<set>.ssv``: a parameter set (``ssv:ParameterSet``) per configuration: every FMU
  parameter at the value the FMU built for that configuration starts it at;
- ``<set>.ssd``: a system structure (``ssd:SystemStructureDescription`` version 1.0) per
  configuration: one component ``jaw`` (the FMU, its variables as connectors) whose parameter
  binding is that configuration's set; ``SystemStructure.ssd``, the package's default, is the
  first configuration's. An importer switches configuration by loading another ``.ssd`` (SSP's
  variants) or by binding another ``.ssv``.

A configuration is the model as ``jawport convert`` ports it under one ArtiSynth configuration
(``jawmodel``, ``jawdemo``) and one porting method (``passive-opening``, ``fit``, ``peck-law``), with the two-DOF
TMJ. Only what is an FMU parameter can change between sets: a configuration whose fixed data
differ from the FMU's (the fitting methods' passive force-length curves, tabulated into the FMU when it is
built) is refused, naming what differs.
"""

from __future__ import annotations

import dataclasses
import tempfile
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from jawport.fmu.build import build_fmu_of_constants, model_identifier_for
from jawport.fmu.constants import JawConstants, MuscleData
from jawport.fmu.variables import FmuVariable, fmu_variables
from jawport.ground.errors import ModelError
from jawport.ground.staging import write_bytes_atomically

SSD_NAMESPACE = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NAMESPACE = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NAMESPACE = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
SSP_VERSION = "1.0"
FMU_TYPE = "application/x-fmu-sharedlibrary"
DEFAULT_SSD = "SystemStructure.ssd"
COMPONENT = "jaw"
SSP_FMI_VERSION = 2
# What the FMU fixes, named for a refusal (JawConstants's and MuscleData's fields).
FIXED_DATA = {
    "mass_kg": "the jaw's mass", "com_m": "the jaw's centre of mass", "inertia_zz_kg_m2": "the jaw's inertia",
    "inertia_xz_kg_m2": "the jaw's inertia", "inertia_yz_kg_m2": "the jaw's inertia", "centre_m": "the TMJ centre",
    "damping_point_m": "the damped jaw point", "left_condyle_m": "the left condyle",
    "right_condyle_m": "the right condyle", "incisor_m": "the lower incisor",
    "gravity_direction": "gravity's direction",
    "tmj_kind": "the TMJ", "saloon": "the saloon door's pins", "jaw_point_m": "jaw attachment points",
    "fixed_point_m": "skull attachment points", "max_contraction_velocity": "maximum contraction velocities",
    "fiber_damping": "fibre damping", "minimum_activation": "minimum activations",
    "maximum_pennation_angle_rad": "maximum pennation angles",
    "minimum_active_norm_fiber_length": "shortest active fibre lengths",
    "active_curve": "active force-length curves", "passive_curve": "passive force-length curves",
    "velocity_curve": "force-velocity curves",
}
CURVE_FIELDS = ("active_curve", "passive_curve", "velocity_curve")


@dataclass(frozen=True)
class SspBuild:
    """What :func:`write_ssp` wrote: the package, its FMU's name in it and the parameter sets."""

    path: Path
    fmu_resource: str
    parameter_sets: tuple[str, ...]


def _muscle_differences(muscles: tuple[MuscleData, ...], base: JawConstants, k: JawConstants) -> list[str]:
    found = []
    for field in dataclasses.fields(MuscleData):
        if field.name == "name":
            continue
        if field.name in CURVE_FIELDS:
            changed = [m.name for m, b in zip(muscles, base.muscles)
                       if k.curves[getattr(m, field.name)] != base.curves[getattr(b, field.name)]]
        else:
            changed = [m.name for m, b in zip(muscles, base.muscles)
                       if getattr(m, field.name) != getattr(b, field.name)]
        if changed:
            found.append(f"the {FIXED_DATA[field.name]} of {len(changed)} muscles ({', '.join(changed[:3])}"
                         f"{', ...' if len(changed) > 3 else ''})")
    return found


def fixed_differences(k: JawConstants, base: JawConstants) -> list[str]:
    """What the FMU of ``base`` fixes (no parameter carries it) that ``k`` has otherwise."""
    if k.muscle_names != base.muscle_names:
        return [f"the muscles ({len(k.muscles)} against the FMU's {len(base.muscles)})"]
    found = []
    for field in dataclasses.fields(JawConstants):
        if field.name in FIXED_DATA and getattr(k, field.name) != getattr(base, field.name):
            found.append(FIXED_DATA[field.name])
    return list(dict.fromkeys(found)) + _muscle_differences(k.muscles, base, k)


def parameter_values(k: JawConstants) -> dict[str, FmuVariable]:
    """Every FMU parameter of ``k`` (its start is ``k``'s value), by name."""
    return {v.name: v for v in fmu_variables(k) if v.causality == "parameter"}


def _element(parent, tag: str, **attributes):
    from lxml import etree

    return etree.SubElement(parent, tag, {k: v for k, v in attributes.items() if v is not None})


def _serialise(root) -> bytes:
    from lxml import etree

    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def ssv_document(name: str, k: JawConstants) -> bytes:
    """The parameter set ``name``: every FMU parameter at ``k``'s value (in the FMU's units, SI)."""
    from lxml import etree

    root = etree.Element(f"{{{SSV_NAMESPACE}}}ParameterSet", {"version": SSP_VERSION, "name": name},
                         nsmap={"ssv": SSV_NAMESPACE})
    parameters = _element(root, f"{{{SSV_NAMESPACE}}}Parameters")
    for variable in parameter_values(k).values():
        parameter = _element(parameters, f"{{{SSV_NAMESPACE}}}Parameter", name=variable.name)
        assert variable.start is not None  # a parameter has its start value
        _element(parameter, f"{{{SSV_NAMESPACE}}}Real", value=repr(float(variable.start)))
    return _serialise(root)


CONNECTOR_KINDS = {"input": "input", "output": "output", "parameter": "parameter"}


def ssd_document(name: str, fmu_resource: str, ssv_resource: str, variables) -> bytes:
    """The system structure of the configuration ``name``: the FMU as component ``jaw`` bound to its set."""
    from lxml import etree

    nsmap = {"ssd": SSD_NAMESPACE, "ssc": SSC_NAMESPACE, "ssv": SSV_NAMESPACE}
    root = etree.Element(f"{{{SSD_NAMESPACE}}}SystemStructureDescription", {"version": SSP_VERSION, "name": name},
                         nsmap=nsmap)
    system = _element(root, f"{{{SSD_NAMESPACE}}}System", name="jaw_system",
                      description=f"the jaw FMU with the parameters of the configuration {name}")
    elements = _element(system, f"{{{SSD_NAMESPACE}}}Elements")
    component = _element(elements, f"{{{SSD_NAMESPACE}}}Component", name=COMPONENT, type=FMU_TYPE,
                         source=fmu_resource)
    connectors = _element(component, f"{{{SSD_NAMESPACE}}}Connectors")
    for variable in variables:
        if variable.causality in CONNECTOR_KINDS:
            connector = _element(connectors, f"{{{SSD_NAMESPACE}}}Connector", name=variable.name,
                                 kind=CONNECTOR_KINDS[variable.causality])
            _element(connector, f"{{{SSC_NAMESPACE}}}Real")
    bindings = _element(component, f"{{{SSD_NAMESPACE}}}ParameterBindings")
    _element(bindings, f"{{{SSD_NAMESPACE}}}ParameterBinding", source=ssv_resource)
    _element(root, f"{{{SSD_NAMESPACE}}}DefaultExperiment", startTime="0.0")
    return _serialise(root)


def check_carried(configurations: Mapping[str, JawConstants]) -> JawConstants:
    """The first configuration (the FMU's), once every other differs from it in parameters only."""
    names = list(configurations)
    if not names:
        raise ModelError("an SSP needs at least one configuration")
    base = configurations[names[0]]
    for name in names[1:]:
        differences = fixed_differences(configurations[name], base)
        if differences:
            raise ModelError(f"configuration {name} cannot be a parameter set of the {names[0]} FMU: it changes "
                             f"{'; '.join(differences)}, which the FMU fixes when it is built (no parameter "
                             "carries them); write an SSP of its own for it")
    return base


def write_ssp(configurations: Mapping[str, JawConstants], output: Path) -> SspBuild:
    """Write the SSP of ``configurations`` (set name -> the FMU constants of that configuration; the
    first is the FMU's and the default) to ``output`` (whole or not at all)."""
    base = check_carried(configurations)
    fmu_resource = f"resources/{model_identifier_for(base.model_name)}.fmu"
    variables = fmu_variables(base)
    with tempfile.TemporaryDirectory(prefix="jawport-ssp-") as temporary:
        fmu = Path(temporary) / "jaw.fmu"
        build_fmu_of_constants(base, fmu, SSP_FMI_VERSION)
        files = {fmu_resource: fmu.read_bytes()}
        for index, (name, k) in enumerate(configurations.items()):
            ssv = f"resources/{name}.ssv"
            files[ssv] = ssv_document(name, k)
            ssd = ssd_document(name, fmu_resource, ssv, variables)
            files[f"{name}.ssd"] = ssd
            if index == 0:
                files[DEFAULT_SSD] = ssd
        write_bytes_atomically(Path(output), _zipped(files))
    return SspBuild(Path(output), fmu_resource, tuple(configurations))


def _zipped(files: Mapping[str, bytes]) -> bytes:
    with tempfile.TemporaryFile() as stream:
        with zipfile.ZipFile(stream, "w", zipfile.ZIP_DEFLATED) as archive:
            for name, data in sorted(files.items()):
                archive.writestr(name, data)
        stream.seek(0)
        return stream.read()


def configuration_name(artisynth: str, porting: str) -> str:
    return f"{artisynth}-{porting}"


def configuration_constants(model, artisynth: str, porting: str) -> JawConstants:
    """The FMU constants of ``model`` (a JawModel) as ``jawport convert --artisynth ARTISYNTH
    --porting PORTING`` ports it (two-DOF TMJ)."""
    from jawport.fmu.constants import jaw_constants
    from jawport.porting.methods.catalogue import port
    from jawport.porting.methods.passive_opening import passive_opening_lengths
    from jawport.porting.ported.port_spec import port_spec

    configured = model.configured(artisynth)
    ported = port(configured, porting, "two-dof", passive_opening_lengths(configured))
    return jaw_constants(port_spec(ported))


def write_configurations_ssp(output: Path, artisynth: Sequence[str] = ("jawmodel", "jawdemo"),
                             porting: Sequence[str] = ("passive-opening",), model=None) -> SspBuild:
    """Write the SSP of ``model`` (a JawModel; default: the embedded model) with a parameter set for
    every ArtiSynth configuration of ``artisynth`` under every method of ``porting``."""
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model

    model = read_artisynth_model(hannam2008_folder()) if model is None else model
    configurations = {configuration_name(a, p): configuration_constants(model, a, p)
                      for p in porting for a in artisynth}
    return write_ssp(configurations, Path(output))
