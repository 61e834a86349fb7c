"""The ported model: the neutral jaw model plus Millard muscle parameters and its TMJ.

Lengths in mm, forces in N, times in s, as in :mod:`jawport.models.types`. The TMJ is one of
the typed joints of :mod:`jawport.joints` (the two-DOF joint or a saloon door in front of it),
built once when the model is ported (:mod:`jawport.porting.ported.tmj`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from jawport.joints.saloon import SaloonTmj
from jawport.joints.two_dof import TwoDofTmj
from jawport.models.types import JawModel, Muscle


@dataclass(frozen=True)
class MillardParameters:
    """A rigid-tendon ``Millard2012EquilibriumMuscle`` as jawport writes it to every engine.

    ``passive_strain_at_one_norm_force`` is the ``FiberForceLengthCurve`` parameter of OpenSim
    (its default 0.7); the time constants are those of OpenSim's first-order activation model.
    The three ``passive_stiffness_*`` / ``passive_curviness`` fields are that curve's optional
    properties: all None (OpenSim then derives them from the strains) or all set.
    The four ``active_*`` fields are the ``ActiveForceLengthCurve``'s properties (its minimum value
    is 0 with a rigid tendon): all None (OpenSim's default curve) or all set (fitted by the porting
    method ``peck-law``).
    ``fiber_damping`` is OpenSim's normalised fibre damping (its default 0.1); jawport writes 0
    because the Peck muscles of the original model have no damping (``damping`` 0 in every row
    of ArtiSynth's muscle table): the jaw's only damping is ArtiSynth's frame damping.
    """

    max_isometric_force_n: float
    optimal_fiber_length_mm: float
    tendon_slack_length_mm: float
    pennation_deg: float
    max_contraction_velocity: float = 10.0
    passive_strain_at_one_norm_force: float = 0.7
    passive_strain_at_zero_force: float = 0.0
    activation_time_constant_s: float = 0.01
    deactivation_time_constant_s: float = 0.04
    minimum_activation: float = 0.0
    passive_stiffness_at_low_force: float | None = None
    passive_stiffness_at_one_norm_force: float | None = None
    passive_curviness: float | None = None
    fiber_damping: float = 0.0
    active_min_norm_fiber_length: float | None = None
    active_transition_norm_fiber_length: float | None = None
    active_max_norm_fiber_length: float | None = None
    active_shallow_ascending_slope: float | None = None


@dataclass(frozen=True)
class DeGrooteParameters:
    """A rigid-tendon ``DeGrooteFregly2016Muscle`` (OpenSim Moco's muscle), as the OpenSim port
    writes it with ``convert --muscle degroote``: the curves are OpenSim's (De Groote et al. 2016),
    shaped by ``passive_fiber_strain_at_one_norm_force`` (OpenSim's default 0.6) and
    ``active_force_width_scale`` (default 1); activation time constants as the Millard port's."""

    max_isometric_force_n: float
    optimal_fiber_length_mm: float
    tendon_slack_length_mm: float
    pennation_deg: float
    max_contraction_velocity: float = 10.0
    passive_fiber_strain_at_one_norm_force: float = 0.6
    active_force_width_scale: float = 1.0
    activation_time_constant_s: float = 0.01
    deactivation_time_constant_s: float = 0.04
    fiber_damping: float = 0.0


@dataclass(frozen=True)
class PortedMuscle:
    muscle: Muscle
    millard: MillardParameters
    passive_opening_length_mm: float
    degroote: DeGrooteParameters | None = None  # set: the OpenSim port writes this muscle instead

    @property
    def name(self) -> str:
        return self.muscle.name


@dataclass(frozen=True)
class PortedModel:
    """What the OpenSim writer, the DART builder and the FMU generator read.

    ``porting_method`` names how the Millard parameters were found; ``tmj`` is the joint every
    engine realises; the ArtiSynth configuration is the source model's (``source.artisynth``);
    ``notes`` lists what the porting approximated, for the conversion manifest.
    """

    source: JawModel
    muscles: tuple[PortedMuscle, ...]
    porting_method: str
    tmj: TwoDofTmj | SaloonTmj
    notes: tuple[str, ...] = field(default=())

    def muscle(self, name: str) -> PortedMuscle:
        for item in self.muscles:
            if item.name == name:
                return item
        raise KeyError(f"no muscle named {name!r}")
