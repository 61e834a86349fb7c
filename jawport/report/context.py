"""What a report is built from: the model folder, an optional conversion output, settings.

Expensive objects several sections need (the neutral model, the ported model) are computed
once per report by :class:`ReportContext` and shared through it; nothing is global.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

CONVERTED_OSIM = "hannam2008.osim"
CONVERTED_SKEL = "hannam2008.skel"
CONVERTED_MANIFEST = "manifest.json"
CONVERTED_FMU = "hannam2008.fmu"
CONVERTED_TABLE = "muscle_properties.csv"
CONVERSION_OUTPUTS = (CONVERTED_MANIFEST, CONVERTED_OSIM, CONVERTED_SKEL, CONVERTED_FMU, CONVERTED_TABLE)


@dataclass(frozen=True)
class ReportSettings:
    """How much each section computes; the quick settings keep the same code paths."""

    opening_samples: int = 41
    force_length_samples: int = 121
    passive_duration_s: float = 1.0
    maximal_duration_s: float = 1.0
    lateral_duration_s: float = 0.5
    timing_duration_s: float = 1.0
    report_step_s: float = 0.005
    inverse_step_s: float = 0.01

    @classmethod
    def quick(cls) -> "ReportSettings":
        return cls(opening_samples=11, force_length_samples=41, passive_duration_s=0.3,
                   maximal_duration_s=0.3, lateral_duration_s=0.2, timing_duration_s=0.2,
                   inverse_step_s=0.05)


class ReportContext:
    """The inputs of one report and the objects its sections share."""

    def __init__(self, model_folder: Path, converted_dir: Path | None, settings: ReportSettings,
                 workdir: Path):
        self.model_folder = Path(model_folder)
        self.converted_dir = None if converted_dir is None else Path(converted_dir)
        self.settings = settings
        self.workdir = Path(workdir)
        self.measured_s: dict[str, float] = {}
        self.progress = None

    def note(self, label: str) -> None:
        """Announce a long sub-step on the report's progress display, if it has one."""
        if self.progress is not None:
            self.progress.detail(label)

    @cached_property
    def model(self):
        from jawport.porting.artisynth.model import read_artisynth_model

        return read_artisynth_model(self.model_folder)

    @cached_property
    def tmj(self):
        from jawport.joints.two_dof import two_dof_tmj_for

        return two_dof_tmj_for(self.model)

    @cached_property
    def passive_lengths_mm(self):
        """Muscle lengths after the passive opening, as ``jawport convert`` finds them (or None)."""
        from jawport.commands.convert import passive_opening_lengths

        began = time.perf_counter()
        lengths = passive_opening_lengths(self.model)
        self.measured_s["passive_opening_lengths"] = time.perf_counter() - began
        return lengths

    @cached_property
    def ported(self):
        """The thesis-workflow port (``jawport convert``'s default) from the passive lengths."""
        from jawport.porting.methods.thesis import port_thesis_workflow

        return port_thesis_workflow(self.model, self.passive_lengths_mm)

    @cached_property
    def fitted(self):
        """The force-length-fit port, composed as ``jawport convert --porting fit`` composes it."""
        from jawport.porting.methods.fit import port_fit

        return port_fit(self.model, self.passive_lengths_mm)

    @cached_property
    def osim_path(self) -> Path:
        """The conversion's ``.osim`` when the conversion output holds one, else one written here."""
        from jawport.porting.formats.opensim import write_opensim_model

        return self.artifact(CONVERTED_OSIM, lambda: write_opensim_model(self.ported, self.scratch("opensim")).osim)

    @cached_property
    def fit_osim_path(self) -> Path:
        """The force-length-fit port (two-DOF TMJ) written into the report's work folder."""
        from jawport.porting.formats.opensim import write_opensim_model

        return write_opensim_model(self.fitted, self.scratch("opensim-fit")).osim

    @cached_property
    def dart_port(self):
        """The DART port: from the conversion's ``.skel`` when there is one, else from the ported model."""
        from jawport.porting.engines.dart_port import DartPort

        skel = self.converted_file(CONVERTED_SKEL)
        if skel is not None and skel.is_file():
            return DartPort.from_skel(skel)
        return DartPort.from_ported(self.ported)

    @cached_property
    def fmu_path(self) -> Path:
        """The FMU of ``jawport fmu build`` beside the conversion output, else one built here (FMI 2)."""
        from jawport.fmu.build import build_fmu

        return self.artifact(CONVERTED_FMU, lambda: build_fmu(self.ported, self.scratch("fmu") / CONVERTED_FMU).path)

    def artifact(self, name: str, make) -> Path:
        """``name`` from the conversion output if it is there, else ``make()`` (a path)."""
        converted = self.converted_file(name)
        if converted is not None and converted.is_file():
            return converted
        return Path(make())

    def converted_file(self, name: str) -> Path | None:
        """``name`` in the conversion output, or None when the report computes everything itself."""
        return None if self.converted_dir is None else self.converted_dir / name

    def scratch(self, name: str) -> Path:
        """A fresh folder under the report's temporary work folder."""
        return Path(tempfile.mkdtemp(prefix=f"{name}.", dir=self.workdir))
