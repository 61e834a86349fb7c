"""How ArtiSynth runs the dynjaw model: the settings that are not in its data files.

ArtiSynth's ``JawModel`` class builds the model with its own defaults; demos such as
``JawDemo`` construct it with other arguments and override some settings. A configuration
names one such set, after the ArtiSynth class that applies it, in SI units (ArtiSynth's model
units are mm, kg, s: its frame damping in kg/s is the same number in N*s/m, its rotary
damping in kg*mm^2/s is 1e-6 times the value in N*m*s).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal

TmjSurfaces = Literal["curved", "planar"]
Integrator = Literal["RungeKutta4", "BackwardEuler"]


@dataclass(frozen=True)
class ArtisynthConfiguration:
    """One way ArtiSynth runs the jaw.

    ``tmj_surfaces``: ``"curved"`` is the one-sided articular surface sampled from the cubic
    path (``curvJoint`` true); ``"planar"`` a flat plane through each condyle at the condylar
    angle. ``damping_*`` are the jaw body's frame and rotary damping; ``integrator`` and
    ``max_step_s`` ArtiSynth's integrator and step; ``lateral_wall_offset_mm`` the offset of
    the lateral walls from the condyle points (negative: outward).
    """

    name: str
    tmj_surfaces: TmjSurfaces
    damping_translational_n_s_per_m: float
    damping_rotational_n_m_s_per_rad: float
    integrator: Integrator
    max_step_s: float
    lateral_wall_offset_mm: float


# JawModel's defaults: frame damping 0.403 and rotary damping 1089, each times the model's
# force-unit factor 1000 (kg*mm/s^2 per N), RK4 at 1e-4 s, the curved articular surface.
JAWMODEL = ArtisynthConfiguration(
    name="jawmodel", tmj_surfaces="curved", damping_translational_n_s_per_m=403.0,
    damping_rotational_n_m_s_per_rad=1.089, integrator="RungeKutta4", max_step_s=1e-4,
    lateral_wall_offset_mm=-0.1)

CONFIGURATIONS = MappingProxyType({configuration.name: configuration for configuration in (JAWMODEL,)})
