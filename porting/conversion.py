"""One conversion: a ported jaw model written as every output of ``jawport convert``.

:func:`convert` writes ``<name>.osim`` (with ``Geometry/``), ``<name>.skel``, ``<name>.xml``
(MuJoCo's MJCF, for the TMJs MuJoCo can carry), ``muscle_properties.csv`` and ``manifest.json``
into a folder, whole or not at all; a saloon-door TMJ is checked first (every OpenSim ``SimmSpline``
within 1e-6 rad of the exact function, measured with OpenSim). :func:`read_conversion` reads a
folder written so back: its manifest and the files named there; :func:`port_spec_from` the ported jaw that a conversion
folder, a ``.skel`` file or an ArtiSynth model folder stands for.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

from jawport.ground.errors import ConversionError
from jawport.ground.staging import staged_directory, write_bytes_atomically
from jawport.ground.text_lines import read_text
from jawport.models.ported import PortedModel
from jawport.models.shipped import hannam2008_folder
from jawport.models.types import JawModel
from jawport.porting.artisynth.model import read_artisynth_model
from jawport.porting.engines.opensim_functions import check_spline_errors
from jawport.porting.formats.manifest import conversion_manifest, manifest_bytes, sha256_of, shown_path
from jawport.porting.formats.mjcf import mjcf_entry, mjcf_refusal, write_mjcf
from jawport.porting.formats.muscle_table import muscle_properties_csv
from jawport.porting.formats.opensim import mesh_files_of, write_opensim_model
from jawport.porting.formats.skel import read_port_spec, write_skel
from jawport.porting.formats.whole_model_manifest import WHOLE_MODEL_KIND, whole_model_manifest
from jawport.porting.methods.catalogue import DEFAULT_METHOD, port
from jawport.porting.methods.peck_law import METHOD as PECK_LAW
from jawport.porting.methods.peck_law import port_whole_peck_law
from jawport.porting.ported.port_spec import PortSpec, port_spec

MUSCLE_TABLE = "muscle_properties.csv"
MANIFEST = "manifest.json"
MJCF_SUFFIX = ".xml"


@dataclass(frozen=True)
class Conversion:
    """A conversion output folder: its files and what its manifest records."""

    folder: Path
    osim: Path
    skel: Path
    muscle_table: Path
    manifest: dict
    mjcf: Path | None = None

    @property
    def porting_method(self) -> str:
        return self.manifest["porting_method"]

    @property
    def tmj_kind(self) -> str:
        return self.manifest["tmj"]["kind"]

    @property
    def artisynth(self) -> str:
        return self.manifest["artisynth"]

    @property
    def passive_lengths_mm(self) -> dict[str, float] | None:
        """The passive-opening lengths the conversion ported from (muscle name -> mm)."""
        lengths = self.manifest.get("passive_opening_lengths_mm")
        return None if lengths is None else {name: float(value) for name, value in lengths.items()}


def convert(ported: PortedModel, model_folder: Path, output: Path, options: dict[str, str] | None = None) -> Conversion:
    """Write every output of one conversion into ``output``, whole or not at all.

    The MJCF is written for the TMJs MuJoCo can carry (:func:`~jawport.porting.formats.mjcf.mjcf_refusal`
    says why not; the manifest's ``mjcf`` entry records it)."""
    spline_errors = check_spline_errors(ported.tmj)
    spec = port_spec(ported)
    with staged_directory(output) as stage:
        model_files = write_opensim_model(ported, stage)
        skel = write_skel(spec, stage / f"{model_files.osim.stem}.skel")
        mjcf = None
        if mjcf_refusal(spec) is None:
            mjcf = write_mjcf(spec, stage / f"{model_files.osim.stem}{MJCF_SUFFIX}", mesh_files_of(ported.source))
        table = stage / MUSCLE_TABLE
        write_bytes_atomically(table, muscle_properties_csv(ported).encode())
        outputs = [model_files.osim, skel, *([mjcf.path] if mjcf else []), *model_files.meshes, table]
        document = conversion_manifest(ported, model_folder, stage, outputs, options, spline_errors)
        document["mjcf"] = mjcf_entry(spec, mjcf)
        write_bytes_atomically(stage / MANIFEST, manifest_bytes(document))
    output = Path(output)
    return Conversion(output, output / model_files.osim.name, output / skel.name, output / MUSCLE_TABLE, document,
                      None if mjcf is None else output / mjcf.path.name)


# The jaw-only configuration whose passive opening gives the whole model's jaw muscles their lengths:
# JawLarynxDemo's jaw is JawModel's (the same muscles, attachments and TMJ surfaces; the hyoid fixed).
WHOLE_MODEL_JAW = "jawmodel"
# How the whole model's muscles can be ported: the thesis workflow (the default) or peck-law.
WHOLE_MODEL_METHODS = (DEFAULT_METHOD, PECK_LAW)
# The whole-model manifest's record of each muscle's Millard parameters, which the DART port runs.
PORTED_MUSCLES_KEY = "porting_millard"


@dataclass(frozen=True)
class WholeConversion:
    """A whole-model conversion folder: its OpenSim model, its DART skeleton and its manifest, and the
    whole model they were written from."""

    folder: Path
    osim: Path
    skel: Path
    manifest: Path
    model: JawModel


def convert_whole_model(model: JawModel, model_folder: Path, output: Path, options: dict[str, str]) -> WholeConversion:
    """Write the whole model's conversion into ``output``, whole or not at all: its OpenSim model
    (:mod:`~.formats.opensim_whole`, the thesis workflow from the jaw-only configuration's passive
    opening for the jaw muscles and from the rest lengths for the others) with its meshes, its DART
    skeleton (:mod:`~.formats.skel_whole`) and its manifest (:mod:`~.formats.whole_model_manifest`)."""
    from jawport.porting.formats.opensim_whole import write_whole_opensim_model
    from jawport.porting.formats.skel_whole import write_whole_skel

    ported, lengths = whole_ported_model(model, model_folder, method=options.get("porting", WHOLE_MODEL_METHODS[0]))
    with staged_directory(output) as stage:
        written = write_whole_opensim_model(ported, stage)
        skel = write_whole_skel(model, stage / f"{written.osim.stem}.skel")
        document = whole_model_manifest(model, model_folder, options)
        document["porting_lengths_mm"] = lengths
        document["porting_notes"] = list(ported.notes)
        document[PORTED_MUSCLES_KEY] = {m.name: dataclasses.asdict(m.millard) for m in ported.muscles}
        document["outputs"] = [{"path": shown_path(p, stage), "sha256": sha256_of(p)}
                               for p in (written.osim, skel, *written.meshes)]
        write_bytes_atomically(stage / MANIFEST, manifest_bytes(document))
    output = Path(output)
    return WholeConversion(output, output / written.osim.name, output / skel.name, output / MANIFEST, model)


def whole_ported_model(model: JawModel, model_folder: Path, lengths_mm: dict[str, float] | None = None,
                       method: str = WHOLE_MODEL_METHODS[0]) -> tuple[PortedModel, dict[str, float]]:
    """The whole model ported as its conversion ports it, by ``method`` (:data:`WHOLE_MODEL_METHODS`):
    the thesis workflow (the jaw muscles from the passive opening of :data:`WHOLE_MODEL_JAW`, the
    others from their rest lengths; or from ``lengths_mm``, a conversion's record of them) or
    ``peck-law`` (:func:`~jawport.porting.methods.peck_law.port_whole_peck_law`), and those lengths (mm)."""
    from jawport.porting.methods.passive_opening import whole_model_lengths_mm
    from jawport.porting.methods.thesis import port_thesis_workflow
    from jawport.porting.ported.tmj import two_dof_tmj_of

    if method not in WHOLE_MODEL_METHODS:
        raise ConversionError(f"the whole model is ported by {' or '.join(WHOLE_MODEL_METHODS)}, not {method!r}")
    jaw = read_artisynth_model(model_folder, artisynth=WHOLE_MODEL_JAW)
    if lengths_mm is None:
        lengths_mm = whole_model_lengths_mm(model, jaw)
    tmj = two_dof_tmj_of(model)
    if method == PECK_LAW:
        return port_whole_peck_law(model, jaw, lengths_mm, tmj), lengths_mm
    return port_thesis_workflow(model, lengths_mm, tmj=tmj), lengths_mm


def recorded_whole_port(folder: Path) -> PortedModel:
    """The whole model of a whole-model conversion folder as its conversion ported it: its muscles'
    Millard parameters as the manifest records them (ported again, by the recorded method from the
    recorded lengths, for a manifest that records none)."""
    conversion, model_folder = read_whole_conversion(folder)
    method, lengths = recorded_porting_method(folder), recorded_porting_lengths(folder)
    recorded = (_whole_model_manifest(folder) or {}).get(PORTED_MUSCLES_KEY)
    if recorded is None or lengths is None:
        return whole_ported_model(conversion.model, model_folder, lengths, method)[0]
    return ported_from_record(conversion.model, method, lengths, recorded, folder / MANIFEST)


def ported_from_record(model: JawModel, method: str, lengths_mm: dict[str, float], recorded,
                       manifest: Path) -> PortedModel:
    """``model`` ported with the Millard parameters ``recorded`` (muscle name -> field -> number or
    None, a manifest's :data:`PORTED_MUSCLES_KEY`); a ConversionError at that key's line of
    ``manifest`` where a muscle's entry is missing or not such a table."""
    from jawport.models.ported import MillardParameters, PortedMuscle
    from jawport.porting.ported.tmj import two_dof_tmj_of

    fields = {f.name: f for f in dataclasses.fields(MillardParameters)}
    required = {name for name, f in fields.items() if f.default is dataclasses.MISSING}

    def is_value(name: str, value) -> bool:  # a number, or None where the field may be None
        return _is_number(value) or (value is None and fields[name].default is None)

    muscles = []
    for muscle in model.muscles:
        entry = recorded.get(muscle.name) if isinstance(recorded, dict) else None
        if not (isinstance(entry, dict) and required <= set(entry) <= set(fields) and muscle.name in lengths_mm
                and all(is_value(name, value) for name, value in entry.items())):
            raise ConversionError(f"'{PORTED_MUSCLES_KEY}' has no Millard parameters of muscle {muscle.name!r}",
                                  manifest, _key_line(read_text(manifest), PORTED_MUSCLES_KEY))
        muscles.append(PortedMuscle(muscle, MillardParameters(**entry), lengths_mm[muscle.name]))
    return PortedModel(model, tuple(muscles), porting_method=method, tmj=two_dof_tmj_of(model))


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def recorded_porting_method(folder: Path) -> str:
    """The porting method a whole-model conversion's manifest records (its options' ``porting``; the
    thesis workflow where it records none)."""
    options = (_whole_model_manifest(folder) or {}).get("options")
    method = options.get("porting") if isinstance(options, dict) else None
    return method if method in WHOLE_MODEL_METHODS else WHOLE_MODEL_METHODS[0]


def recorded_porting_lengths(folder: Path) -> dict[str, float] | None:
    """The porting lengths (mm) a whole-model conversion's manifest records, or None where it records
    none that is a muscle -> number table."""
    document = _whole_model_manifest(folder) or {}
    lengths = document.get("porting_lengths_mm")
    if not isinstance(lengths, dict) or not all(_is_number(v) for v in lengths.values()):
        return None
    return {str(name): float(value) for name, value in lengths.items()}


def read_whole_conversion(folder: Path) -> tuple[WholeConversion, Path]:
    """A whole-model conversion folder (its ``.osim`` and ``.skel`` as its manifest names them, its model
    read again) and the ArtiSynth model folder it was converted from; a ConversionError otherwise."""
    folder = Path(folder)
    osim, skel = whole_conversion_files(folder)
    model = whole_model_of(folder)
    assert model is not None  # whole_conversion_files refuses any other folder
    conversion = WholeConversion(folder, osim, skel, folder / MANIFEST, model)
    return conversion, _model_folder(_whole_model_manifest(folder) or {})


def whole_conversion_files(folder: Path) -> tuple[Path, Path]:
    """The ``.osim`` and the ``.skel`` a whole-model conversion's manifest names (the model is not read)."""
    folder = Path(folder)
    document = _whole_model_manifest(folder)
    if document is None:
        raise ConversionError("not a whole-model conversion (convert --artisynth jawlarynxdemo)", folder)
    files = [entry.get("path", "") for entry in document.get("outputs", []) if isinstance(entry, dict)]
    found = {suffix: [f for f in files if isinstance(f, str) and f.endswith(suffix) and "/" not in f]
             for suffix in (".osim", ".skel")}
    if len(found[".osim"]) != 1 or len(found[".skel"]) != 1:
        raise ConversionError("the manifest's outputs do not name one .osim and one .skel", folder / MANIFEST)
    return folder / found[".osim"][0], folder / found[".skel"][0]


def _whole_model_manifest(folder: Path) -> dict | None:
    """The manifest of a whole-model conversion folder, or None (no manifest, not JSON, jaw-only)."""
    path = Path(folder) / MANIFEST
    try:
        document = json.loads(read_text(path)) if path.is_file() else {}
    except (json.JSONDecodeError, RecursionError):
        return None  # read_conversion names what is wrong with it
    return document if isinstance(document, dict) and document.get("kind") == WHOLE_MODEL_KIND else None


def is_whole_model_conversion(folder: Path) -> bool:
    """Whether ``folder`` holds a whole-model conversion (its manifest says so; nothing else is read)."""
    return _whole_model_manifest(folder) is not None


def whole_model_of(folder: Path) -> JawModel | None:
    """The whole model a conversion folder holds (read again from its model folder, in its
    configuration), or None for a jaw-only conversion."""
    document = _whole_model_manifest(folder)
    if document is None:
        return None
    return read_artisynth_model(_model_folder(document), _options(document).get("body_list") or None,
                                artisynth=str(document.get("artisynth")))


def _options(document: dict) -> dict:
    """A whole-model manifest's conversion options ({} where it has none)."""
    options = document.get("options")
    return options if isinstance(options, dict) else {}


def _model_folder(document: dict) -> Path:
    """The ArtiSynth model folder a whole-model manifest was converted from (default: the embedded one)."""
    return Path(_options(document).get("model_dir") or hannam2008_folder())


def whole_model_refusal(document: dict) -> str:
    """Why a whole-model conversion has no MuJoCo port and no FMU, naming the parts."""
    dynamic = [b.get("name") for b in document.get("bodies", []) if isinstance(b, dict) and b.get("dynamic")]
    return (f"the whole model ({document.get('artisynth')}) runs on the replica, OpenSim and DART only (--engine "
            "replica, opensim or dart): jawport's MuJoCo engine and the FMU "
            f"carry one dynamic body, the jaw; this one has {', '.join(map(str, dynamic))}, muscles and "
            f"{len(document.get('springs', []))} membrane strands and springs between moving bodies, the "
            f"cricothyroid hinge and {len(document.get('boluses', []))} food boluses")


def is_conversion(folder: Path) -> bool:
    """Whether ``folder`` holds the manifest of a conversion."""
    return (Path(folder) / MANIFEST).is_file()


def read_conversion(folder: Path) -> Conversion:
    """A folder written by :func:`convert`: its manifest and the model files it names.

    A manifest that is not JSON, or lacks (or mistypes) what the readers of a conversion use,
    is a ConversionError at its line."""
    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise ConversionError("not a conversion output folder (no manifest.json; run `jawport convert`)", folder)
    text = read_text(path)
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise ConversionError(f"not valid JSON ({error.msg}, column {error.colno})", path, error.lineno) from None
    except RecursionError:
        raise ConversionError("not a manifest (nested too deeply)", path, 1) from None
    if isinstance(document, dict) and document.get("kind") == WHOLE_MODEL_KIND:
        raise ConversionError(whole_model_refusal(document), folder)
    _check_manifest(document, path, text)
    files = {entry["path"] for entry in document["outputs"]}
    found = {suffix: sorted(f for f in files if f.endswith(suffix)) for suffix in (".osim", ".skel")}
    if len(found[".osim"]) != 1 or len(found[".skel"]) != 1:
        raise ConversionError("the manifest's outputs do not name one .osim and one .skel", path,
                              _key_line(text, "outputs"))
    mjcf = sorted(f for f in files if f.endswith(MJCF_SUFFIX) and "/" not in f)
    return Conversion(folder, folder / found[".osim"][0], folder / found[".skel"][0], folder / MUSCLE_TABLE,
                      document, folder / mjcf[0] if len(mjcf) == 1 else None)


def _key_line(text: str, key: str) -> int:
    """The line of ``"key":`` in a JSON text (1 if it is not there)."""
    at = text.find(f'"{key}"')
    return 1 if at < 0 else text.count("\n", 0, at) + 1


def _check_manifest(document, path: Path, text: str) -> None:
    """The manifest's entries that conversions are read by: their presence and type."""
    from jawport.porting.methods.catalogue import PORTING_METHODS
    from jawport.porting.ported.tmj import TMJ_KINDS

    if not isinstance(document, dict):
        raise ConversionError("expected a JSON object at the top of the manifest", path, 1)
    outputs = document.get("outputs")
    if not isinstance(outputs, list) or not all(isinstance(e, dict) and isinstance(e.get("path"), str)
                                                for e in outputs):
        raise ConversionError("'outputs' must be a list of {\"path\": ...} entries", path, _key_line(text, "outputs"))
    tmj = document.get("tmj")
    if not isinstance(tmj, dict) or tmj.get("kind") not in TMJ_KINDS:
        raise ConversionError(f"'tmj' must be an object whose 'kind' is one of {', '.join(TMJ_KINDS)}", path,
                              _key_line(text, "tmj"))
    if document.get("porting_method") not in PORTING_METHODS:
        raise ConversionError(f"'porting_method' must be one of {', '.join(PORTING_METHODS)}", path,
                              _key_line(text, "porting_method"))
    if not isinstance(document.get("artisynth"), str):
        raise ConversionError("'artisynth' must be a string", path, _key_line(text, "artisynth"))
    lengths = document.get("passive_opening_lengths_mm")
    if lengths is not None and not (isinstance(lengths, dict) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0
            for v in lengths.values())):
        raise ConversionError("'passive_opening_lengths_mm' must map muscle names to positive lengths", path,
                              _key_line(text, "passive_opening_lengths_mm"))


def port_spec_from(source: Path | None) -> PortSpec:
    """The ported jaw (SI description) that ``source`` stands for.

    A conversion folder or a ``.skel`` file: the model as converted (its porting method and TMJ);
    an ArtiSynth model folder (or None: the embedded model): that model ported with the
    defaults of ``jawport convert``.
    """
    if source is not None and Path(source).is_file() and Path(source).suffix == ".skel":
        return read_port_spec(source)
    if source is not None and is_conversion(source):
        return read_port_spec(read_conversion(source).skel)
    folder = hannam2008_folder() if source is None else Path(source)
    if not folder.is_dir():
        raise ConversionError("expected a conversion folder, a .skel file or an ArtiSynth model folder", folder)
    return port_spec(port(read_artisynth_model(folder)))
