"""An inverse-dynamics study on an OpenSim model: the model, what to track, force targets.

Plain data, like :class:`jawport.inverse.scenario.InverseScenario`: the runner
(:mod:`jawport.inverse.opensim.run`) builds the model, checks every name against it and
prepares the motion before the first step, so a mistake ends the run before any output.

SI units throughout (m, kg, s, N, rad); directions and stations are in OpenSim's frames (ground
for directions, the named body for station points).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from jawport.inverse.opensim.plant import StationPoint
from jawport.inverse.scenario import ForceTarget, Regularisation, Trajectory

DEFAULT_L2 = 1e-4
DEFAULT_L1 = 1e-3
L2_WITH_L1 = 1e-9
DEFAULT_COORDINATE_GAIN_PER_S = 30.0


@dataclass(frozen=True)
class HandleConstraint:
    """A body point held on a plane through its initial position: a handle.

    OpenSim 4.6 has no point-in-plane constraint; this one is a ConstantDistanceConstraint
    between the point and a ground point ``radius_m`` away along ``-pull_direction``: one row,
    its force along the plane's normal, and its sphere within d^2 / (2 radius) of the plane for
    a slide d (0.05 mm for 10 cm at 100 m). Its multiplier (the rod's tension) is the force with
    which the body pulls the handle along ``pull_direction``.
    """

    name: str
    station: StationPoint
    pull_direction: tuple[float, float, float]
    radius_m: float = 100.0


@dataclass(frozen=True)
class PointLoad:
    """An external force on a body point: ``rate_n_per_s * t`` along ``direction`` (ground frame)."""

    name: str
    station: StationPoint
    direction: tuple[float, float, float]
    rate_n_per_s: float

    def magnitude_n(self, time_s: float) -> float:
        return self.rate_n_per_s * time_s


@dataclass(frozen=True)
class OpenSimModelSpec:
    """An .osim file, the pose it starts in (default coordinate values) and components to add."""

    path: Path
    pose: tuple[tuple[str, float], ...] = ()
    handles: tuple[HandleConstraint, ...] = ()
    loads: tuple[PointLoad, ...] = ()
    external_loads: Path | None = None


@dataclass(frozen=True)
class CoordinateGoal:
    """Follow the coordinates of a motion file (every unlocked coordinate of the model).

    Per step the goal velocity is ``(q_d(t+h) - q_d(t))/h + gain (q_d(t) - q(t))``; with
    ``prescribed`` motion it is ``u_d + h udot_d`` at the motion's own state.
    """

    motion: Path
    lowpass_hz: float = 6.0
    weight: float = 1.0
    position_gain_per_s: float = DEFAULT_COORDINATE_GAIN_PER_S


@dataclass(frozen=True)
class StationGoal:
    """A body point that should follow ``position_m(t)``, or stay where it starts when None."""

    station: StationPoint
    position_m: Trajectory | None = None
    weight: float = 1e4
    position_gain_per_s: float = 20.0


@dataclass(frozen=True)
class OpenSimScenario:
    """A complete study: with ``prescribed`` each motion frame is solved at the motion's own
    state (the problem of OpenSim's Static Optimization); otherwise OpenSim simulates the model
    forward, one QP per step. ``duration_s`` / ``step_s`` default to the motion's length and
    frame interval. ``stop_station_error_m`` ends a run whose station leaves its goal by more."""

    name: str
    model: OpenSimModelSpec
    coordinates: CoordinateGoal | None = None
    station: StationGoal | None = None
    forces: tuple[ForceTarget, ...] = ()
    regularisation: Regularisation = field(default_factory=lambda: Regularisation(l2=DEFAULT_L2))
    duration_s: float | None = None
    step_s: float | None = None
    prescribed: bool = False
    constraint_stabilisation: float = 0.2
    stop_station_error_m: float | None = None


def model_regularisation(reg: str, weight: float | None) -> Regularisation:
    """--reg/--weight for a run on an OpenSim model: L2 uses the weight; L1 adds L2 1e-9."""
    if reg == "l1":
        return Regularisation(l2=L2_WITH_L1, l1=DEFAULT_L1 if weight is None else weight)
    return Regularisation(l2=DEFAULT_L2 if weight is None else weight)
