"""``forces.sto``: muscle, TMJ, bite-contact and external forces out of every engine's run.

OpenSim's own analyses are the oracle of the OpenSim port's figures: ``ForceReporter`` (muscle
tensions, the bite contact's bushing forces) and ``JointReaction`` (the TMJ on the jaw, in ground)
run by OpenSim's ``AnalyzeTool`` on the run's own states. The other engines are compared with the
OpenSim port on the same conversion over 1 s of maximal opening (the default conversion), 1 s of a
full clench against the bite planes (jawdemo, fit) and 0.3 s of the maximal bite (the default
conversion, all closers: its teeth and posterior stop engaged): the largest difference over the
run, whose transients (activation rise, the teeth's impact) the fixed-step engines resolve to their
step, and the largest after the first 0.2 s. The replica (ArtiSynth's model: Peck muscles, its
constraints' forces) stands beside them in maximal opening and the maximal bite; its tensions differ
from the ports' Millard muscles' by the muscle models (jawdemo's planar replica records no
constraint forces).
"""

from __future__ import annotations

import numpy as np
import pytest

import jawport
from jawport.cli import main
from jawport.models.excitations import THESIS_OPENERS
from jawport.porting.formats.storage import read_storage, read_storage_table

CLOSERS = ("lat", "rat", "lmt", "rmt", "lpt", "rpt", "ldm", "rdm", "lsm", "rsm", "lmp", "rmp")
DURATION_S = 1.0
SETTLED_S = 0.2


@pytest.fixture(scope="module")
def jawdemo_fmu(jawdemo_conversion, tmp_path_factory):
    """``jawport fmu build`` of the jawdemo fit conversion (conftest.py): the configuration with teeth."""
    fmu = tmp_path_factory.mktemp("forces") / "hannam2008.fmu"
    assert main(["fmu", "build", str(jawdemo_conversion), "-o", str(fmu)]) == 0
    return fmu


def _analyses(osim, states_table, duration_s: float, folder):
    """OpenSim's ForceReporter and JointReaction (the TMJ on the jaw, in ground) on a run's states."""
    from jawport.porting.engines.opensim import opensim_module

    opensim = opensim_module()
    states = folder / "states.sto"
    opensim.STOFileAdapter.write(states_table, str(states))
    model = opensim.Model(str(osim))
    model.initSystem()
    reporter = opensim.ForceReporter()
    reporter.setName("ForceReporter")
    reaction = opensim.JointReaction()
    reaction.setName("JointReaction")
    settings = ((reaction.setJointNames, "tmj"), (reaction.setOnBody, "child"), (reaction.setInFrame, "ground"))
    for setter, value in settings:
        names = opensim.ArrayStr()
        names.append(value)
        setter(names)
    model.addAnalysis(reporter)
    model.addAnalysis(reaction)
    tool = opensim.AnalyzeTool()
    tool.setName("oracle")
    tool.setModel(model)
    tool.setStatesFileName(str(states))
    tool.setLoadModelAndInput(True)
    tool.setInitialTime(0.0)
    tool.setFinalTime(duration_s)
    tool.setResultsDir(str(folder))
    tool.run()
    return (read_storage(folder / "oracle_ForceReporter_forces.sto"),
            read_storage(folder / "oracle_JointReaction_ReactionLoads.sto"))


def _at(times, columns, wanted):
    index = np.searchsorted(times, np.asarray(wanted) - 1e-9)
    assert np.allclose(times[index], wanted, atol=1e-9)
    return {name: np.asarray(values)[index] for name, values in columns.items()}


def test_opensim_forces_are_opensims_force_reporter_and_joint_reaction(jawdemo_conversion, tmp_path):
    from jawport.porting.engines.opensim import simulate_constant_excitations

    run = simulate_constant_excitations(jawdemo_conversion / "hannam2008.osim", dict.fromkeys(CLOSERS, 1.0), 0.3)
    (times, forces), (reaction_times, reactions) = _analyses(jawdemo_conversion / "hannam2008.osim", run.states, 0.3,
                                                             tmp_path)
    forces, reactions = _at(times, forces, run.times_s), _at(reaction_times, reactions, run.times_s)
    muscles = [name[: -len("_tension")] for name in run.forces if name.endswith("_tension")]
    largest = max(np.abs(forces[m]).max() for m in muscles)
    tension = max(np.abs(run.forces[f"{m}_tension"] - forces[m]).max() for m in muscles)
    total = {axis: run.forces[f"tmj_left_force_{axis}"] + run.forces[f"tmj_right_force_{axis}"] for axis in "xyz"}
    joint = max(np.abs(total[axis] - reactions[f"tmj_on_jaw_in_ground_f{axis}"]).max() for axis in "xyz")
    bite = max(np.abs(run.forces[f"bite_lbite_force_{axis}"]
                      - forces[f"bite_contact_lbite.jaw_lbite.force.{axis.upper()}"]).max() for axis in "xyz")
    print(f"clench, 0.3 s: forces.sto vs ForceReporter, largest tension difference {tension:.2e} N "
          f"({tension / largest:.1e} of the largest, {largest:.1f} N); TMJ force vs JointReaction {joint:.2e} N; "
          f"bite contact {bite:.2e} N; the TMJ carries {np.abs(total['y']).max():.1f} N")
    assert tension <= 1e-6 * largest and joint <= 1e-6 and bite <= 1e-6
    assert np.abs(total["y"]).max() > 100.0 and np.abs(run.forces["bite_lbite_force_y"]).max() > 100.0


def _differences(run, reference) -> dict:
    tensions = [k for k in reference.forces if k.endswith("_tension")]
    largest = max(np.abs(reference.forces[k]).max() for k in tensions)
    settled = reference.times_s >= SETTLED_S - 1e-9

    def worst(keys, where=slice(None)):
        return max(np.abs(run.forces[k] - reference.forces[k])[where].max() for k in keys)

    tmj = [k for k in reference.forces if k.startswith("tmj_")]
    return {"tension": worst(tensions) / largest, "tmj_n": worst(tmj), "settled_tension": worst(tensions, settled)
            / largest, "settled_tmj_n": worst(tmj, settled)}


@pytest.fixture(scope="module")
def runs(converted_folder, converted_fmu, jawdemo_conversion, jawdemo_fmu, maximal_bite_runs):
    """(scenario, engine) -> run, every engine on the conversion of its scenario; "bite" is the maximal
    bite of the default conversion (conftest.py, shared with tests/test_teeth.py)."""
    from jawport.fmu.forward import simulate_fmu_forward
    from jawport.models.types import TRACKED_MARKERS
    from jawport.porting.engines.dart_port import simulate_dart_port

    found = {("bite", engine): run for engine, run in maximal_bite_runs.items()}
    for scenario, folder, model_fmu, excitations in (
            ("maximal", converted_folder, converted_fmu, dict.fromkeys(THESIS_OPENERS, 1.0)),
            ("clench", jawdemo_conversion, jawdemo_fmu, dict.fromkeys(CLOSERS, 1.0))):
        for engine in ("opensim", "dart", "mujoco"):
            found[scenario, engine] = jawport.simulate(folder, engine=engine, excitations=excitations,
                                                       duration_s=DURATION_S)
        found[scenario, "dart_0.5ms"] = simulate_dart_port(jawport.load_dart_model(folder), excitations, DURATION_S,
                                                           step_s=5e-4, markers=TRACKED_MARKERS)
        found[scenario, "fmu"] = simulate_fmu_forward(model_fmu, excitations, DURATION_S, 0.005)
    found["maximal", "replica"] = jawport.simulate(converted_folder, engine="replica", duration_s=DURATION_S,
                                                   excitations=dict.fromkeys(THESIS_OPENERS, 1.0))
    return found


# (scenario, engine) -> today's (tension / largest, TMJ N, after 0.2 s: tension / largest, TMJ N) against OpenSim.
AGREEMENT = {
    ("maximal", "dart"): (0.0333, 3.37, 0.0002, 0.03),
    ("maximal", "dart_0.5ms"): (0.0032, 0.377, 2e-5, 0.001),
    ("maximal", "fmu"): (0.0084, 0.442, 0.0003, 0.05),
    ("maximal", "mujoco"): (0.0315, 1.919, 0.024, 2.0),
    ("clench", "dart"): (0.0185, 3.822, 0.0001, 0.015),
    ("clench", "dart_0.5ms"): (0.0036, 0.576, 1e-5, 0.001),
    ("clench", "fmu"): (0.327, 65.26, 2e-5, 0.002),
    ("clench", "mujoco"): (0.807, 96.54, 0.17, 58.0),
    # The maximal bite of the default conversion: the teeth's and the posterior stop's impact is the
    # transient; settled, the DART port and the FMU agree with OpenSim to 0.002 N.
    ("bite", "dart"): (0.0032, 14.31, 1e-5, 0.002),
    ("bite", "fmu"): (0.0076, 8.692, 1e-5, 0.001),
    ("bite", "mujoco"): (0.0089, 3.437, 0.005, 0.7),
    # The replica is ArtiSynth's model, not a port: Peck muscles at full force from the first instant (no
    # activation dynamics) against the thesis workflow's Millard muscles; settled, 5.3 % of the largest
    # tension and 9.1 N at the TMJ in the maximal bite, 21 % and 40 N in maximal opening (README).
    ("maximal", "replica"): (1.030, 39.70, 0.21, 40.0),
    ("bite", "replica"): (1.053, 186.6, 0.054, 9.2),
}


@pytest.mark.parametrize("scenario, engine", sorted(AGREEMENT))
def test_every_engine_follows_the_opensim_port(runs, scenario, engine):
    found = _differences(runs[scenario, engine], runs[scenario, "opensim"])
    print(f"{scenario}, {engine} vs OpenSim: tension {found['tension']:.4f} of the largest, TMJ "
          f"{found['tmj_n']:.3f} N; after {SETTLED_S:g} s: {found['settled_tension']:.5f}, "
          f"{found['settled_tmj_n']:.4f} N")
    expected = AGREEMENT[scenario, engine]
    assert found["tension"] == pytest.approx(expected[0], rel=0.05)
    assert found["tmj_n"] == pytest.approx(expected[1], rel=0.05)
    assert found["settled_tension"] <= expected[2] and found["settled_tmj_n"] <= expected[3]


def test_simulate_writes_forces_sto_that_opensim_reads(jawdemo_conversion, tmp_path, capsys):
    from jawport.porting.engines.opensim import opensim_module

    assert main(["simulate", str(jawdemo_conversion), "--engine", "mujoco", "--excite", "closers=1", "--duration",
                 "0.2", "-o", str(tmp_path / "run")]) == 0
    assert "forces.sto: 41 samples of 24 muscles' tension, activation and fibre length, the TMJ force per " \
           "condyle, the bite contact per point" in capsys.readouterr().out
    table = read_storage_table(tmp_path / "run" / "forces.sto")
    assert {"lat_tension", "lat_activation", "lat_fiber_length", "tmj_left_force_magnitude",
            "bite_rbite_force_y"} <= set(table.labels)
    opened = opensim_module().TimeSeriesTable(str(tmp_path / "run" / "forces.sto"))
    assert opened.getNumColumns() == len(table.labels) and opened.getNumRows() == 41


def test_external_loads_are_reported_as_applied(converted_folder, tmp_path):
    from jawport.models.shipped import artisynth_recordings_folder

    loads = tmp_path / "incforce.mot"
    assert main(["artisynth-probe", str(artisynth_recordings_folder() / "stiffness" / "incforce.txt"), "-o",
                 str(loads), "--interpolation", "pre2014", "--force-on", "lowerincisor", "--model",
                 str(converted_folder)]) == 0
    for engine in ("opensim", "dart", "mujoco"):
        run = jawport.simulate(converted_folder, engine=engine, duration_s=1.0,
                               external_loads=tmp_path / "incforce_external_loads.xml")
        assert np.abs(run.forces["external_force_y"]).max() == pytest.approx(4.0, rel=0.01), engine
        assert np.abs(run.forces["external_force_x"]).max() < 1e-9


def test_the_replica_reports_its_peck_tensions_beside_the_fit_port(jawdemo_conversion, tmp_path):
    """The original model's muscles (Peck: the excitation is the activation, no fibre) in the clench,
    beside the jawdemo fit port's Millard muscles, which were fitted to them."""
    assert main(["simulate", str(jawdemo_conversion), "--engine", "replica", "--excite", "closers=1", "--duration",
                 "0.3", "--stepping", "converged", "-o", str(tmp_path / "replica")]) == 0
    assert main(["simulate", str(jawdemo_conversion), "--engine", "opensim", "--excite", "closers=1", "--duration",
                 "0.3", "-o", str(tmp_path / "opensim")]) == 0
    replica, port = (read_storage_table(tmp_path / name / "forces.sto") for name in ("replica", "opensim"))
    assert "lat_fiber_length" not in replica.labels and np.all(replica.column("lat_activation") == 1.0)
    largest = max(np.abs(port.column(f"{m}_tension")).max() for m in CLOSERS)
    difference = max(np.abs(replica.column(f"{m}_tension")[-1] - port.column(f"{m}_tension")[-1]) for m in CLOSERS)
    print(f"clench at 0.3 s: replica (Peck) vs fit port (Millard) tensions, largest difference {difference:.2f} N "
          f"({difference / largest:.3f} of the largest, {largest:.1f} N)")
    assert difference / largest == pytest.approx(0.080, abs=0.005)
