"""Open a closed-loop plant by name from a conversion folder (default: the embedded model
converted as ``jawport convert --artisynth jawdemo --porting fit``, the configuration of
ArtiSynth's recordings, into a scratch folder that goes with the plant)."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from jawport.ground.errors import ModelError

PLANTS = ("opensim", "dart", "fmu", "replica")
DEFAULT_ARTISYNTH = "jawdemo"
DEFAULT_PORTING = "fit"


@contextmanager
def opened_plant(name: str, conversion: Path | None = None, fmu: Path | None = None) -> Iterator[object]:
    """The plant ``name`` of the conversion folder ``conversion`` (an FMU built from it, or ``fmu``);
    closed, and its scratch files removed, on leaving."""
    if name not in PLANTS:
        raise ModelError(f"unknown plant {name!r}; expected one of {', '.join(PLANTS)}")
    with tempfile.TemporaryDirectory(prefix="jawport-plant-") as scratch:
        folder = Path(conversion) if conversion is not None else default_conversion(Path(scratch) / "port")
        plant = _plant(name, folder, Path(scratch), fmu)
        try:
            yield plant
        finally:
            plant.close()


def default_conversion(output: Path, muscle: str = "millard") -> Path:
    """The embedded model in JawDemo's configuration, ported by the fit (OpenSim muscles
    ``muscle``, as ``convert --muscle``), written to ``output``."""
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.model import read_artisynth_model
    from jawport.porting.conversion import convert
    from jawport.porting.methods.catalogue import port, with_muscle_model
    from jawport.porting.ported.tmj import DEFAULT_TMJ

    folder = hannam2008_folder()
    model = read_artisynth_model(folder).configured(DEFAULT_ARTISYNTH)
    convert(with_muscle_model(port(model, DEFAULT_PORTING, DEFAULT_TMJ), muscle), folder, output,
            {"model_dir": str(folder), "body_list": "", "porting": DEFAULT_PORTING, "muscle": muscle,
             "tmj": DEFAULT_TMJ, "artisynth": DEFAULT_ARTISYNTH})
    return output


def _plant(name: str, folder: Path, scratch: Path, fmu: Path | None):
    from jawport.porting.conversion import is_conversion, port_spec_from, read_conversion

    if not is_conversion(folder):
        raise ModelError(f"{folder}: the {name} plant needs a conversion folder (jawport convert -o FOLDER)")
    conversion = read_conversion(folder)
    if name == "replica":
        from jawport.inverse.plants.replica import ReplicaJawPlant
        from jawport.porting.simulation import replica_model

        return ReplicaJawPlant(replica_model(folder))
    if name == "opensim":
        from jawport.inverse.plants.muscles import port_muscles
        from jawport.inverse.plants.opensim import OpenSimJawPlant

        return OpenSimJawPlant(conversion.osim, port_muscles(port_spec_from(folder)))
    from jawport.joints.kinds import two_dof_joint

    if two_dof_joint(port_spec_from(folder).tmj) is None:
        raise ModelError(f"{folder}: the {name} plant needs the two-DOF TMJ, the conversion has {conversion.tmj_kind}")
    if name == "dart":
        from jawport.inverse.plants.dart import DartJawPlant

        return DartJawPlant(conversion.skel)
    return _fmu_plant(conversion, scratch, fmu)


def _fmu_plant(conversion, scratch: Path, fmu: Path | None):
    from jawport.fmu.build import build_fmu
    from jawport.inverse.plants.fmu import FmuJawPlant
    from jawport.porting.conversion import port_spec_from

    spec = port_spec_from(conversion.folder)
    path = fmu if fmu is not None else build_fmu(spec, scratch / "plant.fmu", 2).path
    return FmuJawPlant(path, spec)
