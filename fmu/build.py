"""Build a jaw FMU: generate the C sources, compile them with the system C compiler, zip.

The FMU holds modelDescription.xml, a library per platform (:mod:`jawport.fmu.platforms`: the
Linux one in ``binaries/linux64`` for FMI 2, ``binaries/x86_64-linux`` for FMI 3, linked against
libc and libm only; the Windows DLL in ``binaries/win64``, ``binaries/x86_64-windows``), and
``sources/`` with every C file and the FMI headers, declared for an importer that rebuilds it
(FMI 2: ``<SourceFiles>`` in modelDescription.xml; FMI 3: ``sources/buildDescription.xml``).
"""

from __future__ import annotations

import re
import shutil
import tempfile
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from jawport.fmu.c_source import GeneratedSources, generate_sources
from jawport.fmu.constants import DEFAULT_INTERNAL_STEP_S, DEFAULT_MAX_SUBSTEPS, JawConstants, jaw_constants
from jawport.fmu.model_description import build_description_fmi3, model_description_fmi2, model_description_fmi3
from jawport.fmu.platforms import HOST_PLATFORM, PLATFORMS, Platform, buildable_platforms
from jawport.fmu.tmj_models import FMU_TMJ_MODELS
from jawport.fmu.variables import fmu_variables
from jawport.ground.compiler import cached_library
from jawport.ground.compiler import compile_library as build_shared_library
from jawport.ground.errors import ConversionError, MissingExtraError, ModelError
from jawport.ground.staging import write_bytes_atomically
from jawport.models.ported import PortedModel
from jawport.porting.ported.port_spec import PortSpec, port_spec

PLATFORM_FOLDER = {version: PLATFORMS[HOST_PLATFORM].folder(version) for version in (2, 3)}  # the Linux library's
FMI_HEADERS = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
               3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
COMPILE_FLAGS = PLATFORMS[HOST_PLATFORM].flags


def description_of(tmj_kind: str) -> str:
    """The modelDescription.xml description of an FMU with the TMJ ``tmj_kind``."""
    model = FMU_TMJ_MODELS[tmj_kind]
    return (f"ArtiSynth Hannam 2008 jaw ported to Millard muscles and {model.joint} (jawport), "
            "damped as in ArtiSynth (translational damping at the jaw frame origin, rotational damping); inputs: "
            "muscle excitations and an external force at a jaw point; muscle, joint and damping constants are "
            "parameters; TMJ reaction outputs: constraint and coordinate limit forces, without the jaw damping and "
            "the external force; integrator: linearly implicit variable-step BDF2 (first substep ROS2) with "
            f"{model.substep}")


@dataclass(frozen=True)
class FmuBuild:
    """What :func:`build_fmu` wrote."""

    path: Path
    fmi_version: int
    model_identifier: str
    guid: str
    variable_count: int
    platforms: tuple[str, ...] = (HOST_PLATFORM,)


def model_identifier_for(name: str) -> str:
    identifier = re.sub(r"\W", "_", name)
    return identifier if re.match(r"[A-Za-z_]", identifier) else f"jaw_{identifier}"


def fmi_header_folder() -> Path:
    """The FMI headers shipped with FMPy."""
    try:
        import fmpy
    except ImportError:
        raise MissingExtraError("fmpy", "the FMI headers of an FMU") from None
    return Path(fmpy.__file__).parent / "c-code"


def _write_sources(folder: Path, generated: GeneratedSources, fmi_version: int) -> None:
    folder.mkdir(parents=True)
    for name, text in generated.files.items():
        (folder / name).write_text(text)
    for name in FMI_HEADERS[fmi_version]:
        shutil.copyfile(fmi_header_folder() / name, folder / name)


def compile_library(sources: Path, files, output: Path, compiler: list[str] | None = None) -> None:
    """Compile ``files`` of the folder ``sources`` into the shared library ``output`` (the FMU's flags)."""
    build_shared_library(sources, files, output, COMPILE_FLAGS, compiler)


def library_path(platform: Platform, fmi_version: int, identifier: str) -> str:
    """Where an FMU keeps its library for ``platform`` (relative to the FMU's root)."""
    return f"binaries/{platform.folder(fmi_version)}/{identifier}{platform.library_suffix}"


def _compile_platforms(root: Path, files, platforms: Sequence[Platform], fmi_version: int, identifier: str) -> None:
    """Each platform's library, through the library cache (the same sources built again are copied)."""
    for platform in platforms:
        cached_library(root / "sources", files, root / library_path(platform, fmi_version, identifier),
                       platform.flags, platform.compiler())


def _zip_folder(folder: Path) -> bytes:
    with tempfile.TemporaryFile() as stream:
        with zipfile.ZipFile(stream, "w", zipfile.ZIP_DEFLATED) as archive:
            for path in sorted(p for p in folder.rglob("*") if p.is_file()):
                archive.write(path, path.relative_to(folder).as_posix())
        stream.seek(0)
        return stream.read()


def _model_description(fmi_version: int, k: JawConstants, identifier: str, generated: GeneratedSources,
                       variables) -> bytes:
    if fmi_version == 3:
        return model_description_fmi3(k.model_name, identifier, generated.guid, description_of(k.tmj_kind), variables)
    return model_description_fmi2(k.model_name, identifier, generated.guid, description_of(k.tmj_kind), variables,
                                  generated.sources_for(2))


def check_fmu_name(output: Path) -> None:
    """Refuse an output whose file name does not end in .fmu (FMI importers look for it)."""
    if Path(output).suffix != ".fmu":
        raise ConversionError(f"-o {output}: an FMU's file name ends in .fmu (FMI importers look for it), "
                              f"e.g. {Path(output).with_suffix('.fmu')}")


def build_fmu(model: PortedModel | PortSpec, output: Path, fmi_version: int = 2,
              internal_step_s: float = DEFAULT_INTERNAL_STEP_S, max_substeps: int = DEFAULT_MAX_SUBSTEPS,
              platforms: Sequence[str] = (HOST_PLATFORM,)) -> FmuBuild:
    """Write the co-simulation FMU of a ported model (or of its SI description, e.g. read back
    from a ``.skel``) to ``output`` (whole or not at all), with a library for each of
    ``platforms``; the internal step and the most substeps per communication step are the
    defaults of those parameters."""
    spec = model if isinstance(model, PortSpec) else port_spec(model)
    return build_fmu_of_constants(jaw_constants(spec, internal_step_s, max_substeps), output, fmi_version, platforms)


def build_fmu_of_constants(k: JawConstants, output: Path, fmi_version: int = 2,
                           platforms: Sequence[str] = (HOST_PLATFORM,)) -> FmuBuild:
    """Write the co-simulation FMU of the constants ``k`` to ``output`` (whole or not at all)."""
    if fmi_version not in PLATFORM_FOLDER:
        raise ModelError(f"FMI version must be 2 or 3, not {fmi_version}")
    targets = buildable_platforms(platforms)
    variables = fmu_variables(k)  # first: it refuses what the FMU cannot hold
    generated = generate_sources(k)
    identifier = model_identifier_for(k.model_name)
    with tempfile.TemporaryDirectory(prefix="jawport-fmu-") as temporary:
        root = Path(temporary) / "fmu"
        _write_sources(root / "sources", generated, fmi_version)
        if fmi_version == 3:
            (root / "sources" / "buildDescription.xml").write_bytes(
                build_description_fmi3(identifier, generated.sources_for(3)))
        _compile_platforms(root, generated.sources_for(fmi_version), targets, fmi_version, identifier)
        (root / "modelDescription.xml").write_bytes(_model_description(fmi_version, k, identifier, generated,
                                                                       variables))
        write_bytes_atomically(Path(output), _zip_folder(root))
    return FmuBuild(Path(output), fmi_version, identifier, generated.guid, len(variables),
                    tuple(p.name for p in targets))
