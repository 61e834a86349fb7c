"""The teeth of the default (jawmodel) conversion: JawModel's bite planes on every engine.

ArtiSynth's JawModel has unilateral bite planes in every configuration (docs/artisynth.md); the
replica holds the bite points on them as unilateral constraints, the ports as the bite contact
law. Issue 21's clench (both masseters at 1 for 0.5 s) lifted the ports' lower incisor 13.7 mm
through the upper teeth; now every engine keeps it at the teeth, within 0.1 mm of the replica
vertically. Along the bite planes the ports slide forward half as far as the replica (the Millard
muscles of the ports against ArtiSynth's Peck muscles, the same gap as in maximal opening): a
shortfall pinned at today's figure (README).

The maximal bite (all closers at 1) presses the teeth and the condyles (the posterior walls, the
ports' stiff lower protrusion limit) with hundreds of newtons: the bite force and the TMJ load
per side on every engine and the replica, pinned, with the spread between the ports.
"""

from __future__ import annotations

import numpy as np
import pytest

from jawport.models.types import INCISOR
from jawport.validation.bite import ENGINES, EXACT_PORTS, REPLICA, maximal_bite

PORTS = tuple(engine for engine in ENGINES if engine != REPLICA)
GOAL_MM = 0.1
# engine -> today's (largest vertical, largest 3D distance) of the lower incisor from the replica's, mm.
CLENCH_FIGURES_MM = {"opensim": (0.0509, 0.956), "dart": (0.0509, 0.956), "fmu": (0.0509, 0.956),
                     "mujoco": (0.0088, 1.091)}


def _incisor_mm(run) -> np.ndarray:
    return 1e3 * np.asarray(run.markers_m[INCISOR])


@pytest.mark.parametrize("engine", PORTS)
def test_the_clench_stops_at_the_teeth_within_0_1_mm_of_the_replica(clench_runs, engine):
    port, replica = _incisor_mm(clench_runs[engine]), _incisor_mm(clench_runs["replica"])
    vertical = float(np.abs(port[:, 1] - replica[:, 1]).max())
    distance = float(np.linalg.norm(port - replica, axis=1).max())
    rise, settled = float(port[:, 1].max() - port[0, 1]), float(port[-1, 1] - port[0, 1])
    print(f"clench, {engine}: incisor up to {vertical:.4f} mm above or below the replica's, {distance:.3f} mm "
          f"from it in 3D; it rises up to {rise:.4f} mm, {settled:.4f} mm at the end (without the teeth 13.7 mm)")
    assert vertical <= GOAL_MM and settled <= 0.07  # the teeth hold it: 13.7 mm up without them
    expected_vertical, expected_distance = CLENCH_FIGURES_MM[engine]
    assert vertical == pytest.approx(expected_vertical, rel=0.1, abs=0.001)
    # A shortfall (README): along the bite planes the ports slide 1.06 mm forward, the replica 2.0 mm.
    assert distance == pytest.approx(expected_distance, abs=0.03)


def test_the_replica_stays_at_the_teeth_and_slides_along_them(clench_runs):
    incisor = _incisor_mm(clench_runs["replica"])
    vertical, forward = incisor[:, 1] - incisor[0, 1], incisor[-1, 0] - incisor[0, 0]
    print(f"clench, replica: incisor within {np.abs(vertical).max():.4f} mm of its start vertically, "
          f"{forward:.3f} mm forward")
    assert np.abs(vertical).max() <= 0.02
    assert forward == pytest.approx(2.005, abs=0.02)
    ports = [_incisor_mm(clench_runs[engine]) for engine in ("opensim", "dart", "fmu")]
    assert [p[-1, 0] - p[0, 0] for p in ports] == pytest.approx([1.063] * 3, abs=0.02)


# engine -> today's settled (bite force, TMJ load) per side, N (the FMU's bite force: its law at its pose).
MAXIMAL_BITE_N = {"replica": (333.8, 324.6), "opensim": (318.6, 315.5), "dart": (318.6, 315.5),
                  "fmu": (318.6, 315.5), "mujoco": (318.0, 315.6)}


@pytest.fixture(scope="module")
def bite(maximal_bite_runs):
    return maximal_bite(maximal_bite_runs)


@pytest.mark.parametrize("engine", sorted(MAXIMAL_BITE_N))
def test_maximal_bite_force_and_tmj_load_per_side(bite, engine):
    found = bite.engines[engine]
    bite_n, tmj_n = MAXIMAL_BITE_N[engine]
    shown = "none" if found.bite_n is None else "{:.1f} N left, {:.1f} N right".format(*found.bite_n)
    print(f"maximal bite, {engine}: bite force {shown}; TMJ load {found.tmj_n[0]:.1f} N left, "
          f"{found.tmj_n[1]:.1f} N right")
    assert found.tmj_n == pytest.approx((tmj_n, tmj_n), abs=0.5)
    assert found.bite_n is None if bite_n is None else found.bite_n == pytest.approx((bite_n, bite_n), abs=0.5)


def test_maximal_bite_spread_between_the_ports_and_from_the_replica(bite):
    spread = {what: bite.port_spread(what, EXACT_PORTS) for what in ("bite", "tmj")}
    every = {what: bite.port_spread(what) for what in ("bite", "tmj")}
    against = {what: bite.versus_replica("opensim", what) for what in ("bite", "tmj")}
    print(f"maximal bite: spread between OpenSim, the DART port and the FMU {100 * spread['bite']:.3f} % (bite), "
          f"{100 * spread['tmj']:.3f} % (TMJ); with MuJoCo {100 * every['bite']:.3f} %, {100 * every['tmj']:.3f} %; "
          f"OpenSim against the replica {100 * against['bite']:+.2f} % (bite), {100 * against['tmj']:+.2f} % (TMJ)")
    assert spread["bite"] <= 1e-3 and spread["tmj"] <= 1e-3
    assert every["bite"] <= 0.02 and every["tmj"] <= 0.02
    # MuJoCo's soft bite contact carries 318.0 N a side, OpenSim's bushings 318.6 N; their condyles 315.6 and 315.5 N
    assert every["bite"] == pytest.approx(0.0018, abs=0.0003)
    assert every["tmj"] == pytest.approx(0.0001, abs=0.0003)
    # A shortfall (README): the ports' Millard closers pull 4.6 % less than the replica's Peck muscles.
    assert against["bite"] == pytest.approx(-0.0457, abs=0.003)
    assert against["tmj"] == pytest.approx(-0.0280, abs=0.003)


# engine -> today's largest distance of the lower incisor from the replica's in the maximal bite (0.3 s), mm.
# MuJoCo's soft constraints (the path equality, the posterior stop and the bite contact at a time constant of
# two steps) hold it at 0.25 ms steps behind the posterior walls; at 0.5 ms they gave 0.204 mm, at 1 ms the jaw
# rattled on them (1.45 mm, the bite force 341-400 N).
MAXIMAL_BITE_INCISOR_MM = {"opensim": 0.0920, "dart": 0.0920, "fmu": 0.0920, "mujoco": 0.0535}


@pytest.mark.parametrize("engine", sorted(MAXIMAL_BITE_INCISOR_MM))
def test_maximal_bite_holds_the_incisor_within_0_1_mm_of_the_replica(bite, engine):
    distance = bite.incisor_from_replica_mm(engine)
    print(f"maximal bite, {engine}: incisor within {distance:.4f} mm of the replica's")
    assert distance <= GOAL_MM
    assert distance == pytest.approx(MAXIMAL_BITE_INCISOR_MM[engine], rel=0.05)
