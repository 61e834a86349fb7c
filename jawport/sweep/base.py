"""What a sweep computes once, before any sample: the base every sample of it varies.

The porting work that no swept parameter changes is done here, on the client, once per sweep
(and kept in ``OUT/base.json``, so a resumed sweep does not redo it): the DART replica's
passive opening (the muscle lengths the thesis workflow ports from), the base port's Millard
parameters (the force-length fit takes about 10 s) and, for the FMU engine, the FMU itself
(``OUT/base.fmu``, whose bytes travel to the workers with the base: remote workers need no
shared file system). Its :attr:`SweepBase.digest` enters every sample's hash: samples of
another base (another model, porting method or jawport version) are other samples.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

from jawport.ground.staging import write_bytes_atomically
from jawport.models.ported import MillardParameters, PortedModel, PortedMuscle
from jawport.models.types import JawModel
from jawport.porting.ported.tmj import two_dof_tmj_of
from jawport.sweep.variation import PortBase
from jawport.version import __version__

if TYPE_CHECKING:
    from jawport.porting.formats.external_loads import ExternalLoads

BASE_JSON = "base.json"
BASE_FMU = "base.fmu"


@dataclass(frozen=True)
class SweepBase:
    """The per-sweep inputs of every sample: engine, porting method, passive-opening lengths (mm),
    the base port's Millard parameters by muscle, and the FMU's bytes for the FMU engine."""

    engine: str
    porting: str | None
    passive_lengths_mm: tuple[tuple[str, float], ...] = ()
    millard: tuple[tuple[str, MillardParameters], ...] = ()
    fmu_bytes: bytes = field(default=b"", repr=False)
    external_loads: ExternalLoads | None = field(default=None, repr=False)  # of the external-loads scenario
    external_loads_sha256: str = ""  # of its XML and data file

    def canonical(self) -> str:
        return json.dumps({"jawport": __version__, "engine": self.engine, "porting": self.porting,
                           "passive_lengths_mm": [[n, float(v).hex()] for n, v in self.passive_lengths_mm],
                           "millard": [[n, _millard_text(p)] for n, p in self.millard],
                           "external_loads": self.external_loads_sha256}, separators=(",", ":"))

    @cached_property
    def digest(self) -> str:
        return hashlib.sha256(self.canonical().encode()).hexdigest()


def _millard_text(parameters: MillardParameters) -> dict:
    return {k: (float(v).hex() if isinstance(v, float) else v) for k, v in asdict(parameters).items()}


def port_base(model: JawModel, base: SweepBase) -> PortBase:
    """The base port of ``base`` on ``model`` (two-DOF TMJ), rebuilt without porting again."""
    lengths = dict(base.passive_lengths_mm)
    millard = dict(base.millard)
    muscles = tuple(PortedMuscle(m, millard[m.name], lengths[m.name]) for m in model.muscles)
    assert base.porting is not None
    ported = PortedModel(model, muscles, porting_method=base.porting, tmj=two_dof_tmj_of(model))
    return PortBase(model, lengths, ported)


def _stored_lengths(out: Path) -> dict[str, float] | None:
    try:
        return json.loads((out / BASE_JSON).read_text())["passive_lengths_mm"]
    except (FileNotFoundError, ValueError, KeyError):
        return None


def _lengths(model: JawModel, out: Path, given: Mapping[str, float] | None) -> dict[str, float]:
    """The replica's passive-opening lengths: given, stored by an earlier run of the sweep, or simulated."""
    from jawport.porting.methods.passive_opening import passive_opening_lengths

    if given is not None:
        return {m.name: float(given[m.name]) for m in model.muscles}
    stored = _stored_lengths(out)
    if stored is not None and set(stored) == {m.name for m in model.muscles}:
        return stored
    return passive_opening_lengths(model)


def _fmu_bytes(ported: PortedModel, out: Path, digest: str) -> bytes:
    from jawport.fmu.build import build_fmu

    path = out / BASE_FMU
    try:
        if json.loads((out / BASE_JSON).read_text()).get("digest") == digest and path.is_file():
            return path.read_bytes()
    except (FileNotFoundError, ValueError):
        pass
    build_fmu(ported, path, 2)
    return path.read_bytes()


def _loads(path: Path | None) -> tuple[ExternalLoads | None, str]:
    """The ExternalLoads of ``path`` and the SHA-256 of its XML and data file (or None, "")."""
    from jawport.porting.formats.external_loads import read_external_loads

    if path is None:
        return None, ""
    loads = read_external_loads(path)
    digest = hashlib.sha256(Path(path).read_bytes())
    if loads.datafile is not None:
        digest.update(Path(loads.datafile).read_bytes())
    return loads, digest.hexdigest()


def prepare_base(engine: str, porting: str | None, model: JawModel, out: Path,
                 passive_lengths_mm: Mapping[str, float] | None = None,
                 external_loads_path: Path | None = None) -> SweepBase:
    """The base of a sweep on ``engine``, computed once (or read back from ``out``) and recorded there."""
    from jawport.porting.methods.catalogue import port

    loads, loads_digest = _loads(external_loads_path)
    if porting is None:
        base = SweepBase(engine, None, external_loads=loads, external_loads_sha256=loads_digest)
    else:
        lengths = _lengths(model, out, passive_lengths_mm)
        ported = port(model, porting, "two-dof", lengths)
        base = SweepBase(engine, porting, tuple(sorted(lengths.items())),
                         tuple((m.name, m.millard) for m in ported.muscles),
                         external_loads=loads, external_loads_sha256=loads_digest)
        if engine == "fmu":
            base = dataclasses.replace(base, fmu_bytes=_fmu_bytes(port_base(model, base).ported, out, base.digest))
    record = {"digest": base.digest, "engine": engine, "porting": porting,
              "passive_lengths_mm": dict(base.passive_lengths_mm),
              "external_loads": None if external_loads_path is None else
              {"path": str(external_loads_path), "sha256": loads_digest}}
    write_bytes_atomically(out / BASE_JSON, json.dumps(record, indent=1).encode())
    return base
