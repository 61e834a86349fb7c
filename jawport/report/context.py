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
from typing import TYPE_CHECKING

from jawport.porting.ported.tmj import DEFAULT_TMJ, saloon_door_kind

if TYPE_CHECKING:
    from jawport.report.progress import Progress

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
    stiffness_duration_s: float = 10.0
    bite_duration_s: float = 0.3
    bite_porting_methods: tuple[str, ...] = ("peck-law",)  # the maximal bite of these ports too (not in --quick)
    recording_duration_s: float = 20.0
    recording_porting_methods: tuple[str, ...] = ("fit", "passive-opening")
    report_step_s: float = 0.005
    inverse_step_s: float = 0.01
    cmc_end_s: float | None = None  # OpenSim's CMC beside the QP up to this time (None: the whole motion)
    # the plants the jaw QP runs on in closed loop on ArtiSynth's inverse target (none in --quick: a
    # jawdemo conversion and an FMU build, then four 1 s runs)
    closed_loop_plants: tuple[str, ...] = ("opensim", "fmu", "dart", "replica")
    moco_beside_qp: bool = True  # MocoInverse on the jaw beside the closed-loop QP (about 15 s; not in --quick)

    @classmethod
    def quick(cls) -> "ReportSettings":
        return cls(opening_samples=11, force_length_samples=41, passive_duration_s=0.3,
                   maximal_duration_s=0.3, lateral_duration_s=0.2, timing_duration_s=0.2,
                   stiffness_duration_s=1.0, bite_duration_s=0.2, bite_porting_methods=(), recording_duration_s=1.0,
                   recording_porting_methods=("passive-opening",),
                   inverse_step_s=0.05, cmc_end_s=0.1, closed_loop_plants=(), moco_beside_qp=False)


class ReportContext:
    """The inputs of one report and the objects its sections share."""

    def __init__(self, model_folder: Path, converted_dir: Path | None, settings: ReportSettings,
                 workdir: Path):
        self.model_folder = Path(model_folder)
        self.converted_dir = None if converted_dir is None else Path(converted_dir)
        self.settings = settings
        self.workdir = Path(workdir)
        self.measured_s: dict[str, float] = {}
        self.progress: Progress | None = None
        self.sweep_dir: Path | None = None  # a `jawport sweep` folder for the sweep section
        self._ports: dict[tuple[str, str], object] = {}

    def note(self, label: str) -> None:
        """Announce a long sub-step on the report's progress display, if it has one."""
        if self.progress is not None:
            self.progress.detail(label)

    @cached_property
    def model(self):
        from jawport.porting.artisynth.model import read_artisynth_model

        return read_artisynth_model(self.model_folder)

    @cached_property
    def conversion(self):
        """The conversion output the report was given (its manifest and files), or None."""
        from jawport.ground.errors import ConversionError
        from jawport.porting.conversion import is_conversion, read_conversion

        if self.converted_dir is None or not is_conversion(self.converted_dir):
            return None
        try:
            return read_conversion(self.converted_dir)
        except ConversionError:
            return None  # the summary names what is wrong with the folder; the report makes its own models

    @cached_property
    def passive_lengths_mm(self):
        """Muscle lengths after the passive opening, as ``jawport convert`` finds them (the
        conversion's, recorded in its manifest, when the report is given one)."""
        from jawport.porting.methods.passive_opening import passive_opening_lengths

        if self.conversion is not None and self.conversion.passive_lengths_mm is not None:
            return self.conversion.passive_lengths_mm
        began = time.perf_counter()
        lengths = passive_opening_lengths(self.model)
        self.measured_s["passive_opening_lengths"] = time.perf_counter() - began
        return lengths

    def port(self, method: str, tmj: str = DEFAULT_TMJ):
        """The model ported by ``method`` with the TMJ ``tmj``, from the shared passive lengths (cached)."""
        from jawport.porting.methods.catalogue import port

        key = (method, tmj)
        if key not in self._ports:
            self._ports[key] = port(self.model, method, tmj, self.passive_lengths_mm)
        return self._ports[key]

    @property
    def converted_choice(self) -> tuple[str, str]:
        """(porting method, TMJ) of the conversion, or ``jawport convert``'s defaults without one."""
        if self.conversion is None:
            return "passive-opening", DEFAULT_TMJ
        return self.conversion.porting_method, self.conversion.tmj_kind

    @property
    def ported(self):
        """The converted model: the conversion's porting method and TMJ (default: the thesis workflow)."""
        return self.port(*self.converted_choice)

    @property
    def thesis(self):
        """The thesis-workflow port (two-DOF TMJ)."""
        return self.port("passive-opening")

    @property
    def fitted(self):
        """The force-length-fit port (two-DOF TMJ), composed as ``jawport convert --porting fit`` composes it."""
        return self.port("fit")

    @property
    def two_dof_ported(self):
        """The converted porting method with the two-DOF TMJ (the FMU's and the two-DOF engines' model)."""
        return self.port(*self._two_dof_choice)

    @property
    def _two_dof_choice(self) -> tuple[str, str]:
        return self.converted_choice[0], DEFAULT_TMJ

    @property
    def _conversion_is_two_dof(self) -> bool:
        """Whether the conversion is the two-DOF port the report runs (so its files serve)."""
        return self.conversion is not None and self.converted_choice == self._two_dof_choice

    @property
    def saloon_ported(self):
        """The converted model with a saloon-door TMJ (the conversion's, else the plain saloon door)."""
        method, tmj = self.converted_choice
        return self.port(method, saloon_door_kind(tmj))

    @property
    def tmj(self):
        """The two-DOF joint of the ported models."""
        return self.ported.tmj.two_dof

    @cached_property
    def osim_path(self) -> Path:
        """The two-DOF OpenSim port of the converted method: the conversion's ``.osim`` when it is one."""
        from jawport.porting.formats.opensim import write_opensim_model

        if self._conversion_is_two_dof:
            return self.conversion.osim
        return write_opensim_model(self.two_dof_ported, self.scratch("opensim")).osim

    @cached_property
    def fit_osim_path(self) -> Path:
        """The force-length-fit port (two-DOF TMJ) written into the report's work folder."""
        from jawport.porting.formats.opensim import write_opensim_model

        return write_opensim_model(self.fitted, self.scratch("opensim-fit")).osim

    @cached_property
    def dart_port(self):
        """The two-DOF DART port of the converted method: from the conversion's ``.skel`` when it is one."""
        from jawport.porting.engines.dart_port import DartPort

        if self._conversion_is_two_dof:
            return DartPort.from_skel(self.conversion.skel)
        return DartPort.from_ported(self.two_dof_ported)

    @cached_property
    def mujoco_port(self):
        """The MuJoCo port of the converted method (two-DOF TMJ): the conversion's MJCF when it has one."""
        from jawport.porting.engines.mujoco import MujocoPort
        from jawport.porting.formats.mjcf import write_mjcf
        from jawport.porting.ported.port_spec import port_spec

        if self.conversion is not None and self.conversion.mjcf is not None:
            return MujocoPort.from_mjcf(self.conversion.mjcf)
        written = write_mjcf(port_spec(self.two_dof_ported), self.scratch("mujoco") / "hannam2008.xml", {})
        return MujocoPort.from_mjcf(written.path)

    @cached_property
    def fmu_path(self) -> Path:
        """The FMU of ``jawport fmu build`` beside the conversion output, else one built here (FMI 2)."""
        from jawport.fmu.build import build_fmu

        return self.artifact(CONVERTED_FMU,
                             lambda: build_fmu(self.two_dof_ported, self.scratch("fmu") / CONVERTED_FMU).path)

    def artifact(self, name: str, make) -> Path:
        """``name`` from the conversion output if it is there, else ``make()`` (a path)."""
        converted = self.converted_file(name)
        if converted is not None and converted.is_file():
            return converted
        return Path(make())

    def converted_file(self, name: str) -> Path | None:
        """``name`` in the conversion output, or None when the report computes everything itself."""
        return None if self.converted_dir is None else self.converted_dir / name

    def shown(self, path: Path) -> str:
        """A path as the report shows it: the user's files by their path, the report's own temporary
        files (deleted after the run) by their name."""
        path = Path(path)
        try:
            path.resolve().relative_to(self.workdir.resolve())
        except ValueError:
            return str(path)
        return f"{path.name} (made by the report)"

    def scratch(self, name: str) -> Path:
        """A fresh folder under the report's temporary work folder."""
        return Path(tempfile.mkdtemp(prefix=f"{name}.", dir=self.workdir))
