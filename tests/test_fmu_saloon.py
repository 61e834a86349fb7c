"""The saloon-door TMJ in the FMU (variants saloon and saloon-path) against the DART saloon-door port.

The FMUs are those of the thesis workflow's saloon-door ports (``saloon_fmu`` of conftest.py,
built once per session). Goals: the right lateral pterygoid (rip, rsp) excited for 0.5 s from
ICP moves the lower incisor at least 5 mm to the left, within 0.2 mm (the largest distance over
the run) of :func:`~jawport.porting.engines.dart_saloon.simulate_dart_saloon` with the same model;
the left one (lip, lsp) mirrors it within 0.1 mm; without lateral force the jaw moves as the
two-DOF FMU's does. The FMU leaves out the phantom bodies' masses (1e-6 kg each), which the DART
port includes: the comparison holds them. What was measured is pinned in :data:`MEASURED`.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmu_probe import compile_probe, rows_text, run_probe, unzip_fmu

from jawport.fmu.variables import BITE_PARAMETERS
from jawport.joints.saloon import VARIANTS
from jawport.models import frames

RIGHT = {"rip": 1.0, "rsp": 1.0}
LEFT = {"lip": 1.0, "lsp": 1.0}
DRIVES = {"opening": {"lad": 1.0, "rad": 1.0}, "protrusion": {"lip": 1.0, "rip": 1.0, "lsp": 1.0, "rsp": 1.0}}
INCISOR = ("lowerincisor_x", "lowerincisor_y", "lowerincisor_z")
COORDINATES = ("tmj_opening", "tmj_protrusion", "tmj_lateral")
SPEEDS = ("tmj_opening_speed", "tmj_protrusion_speed", "tmj_lateral_speed")
LATERAL_PARAMETERS = ("tmj_lateral_lower_limit", "tmj_lateral_upper_limit", "tmj_lateral_limit_stiffness",
                      "tmj_lateral_damping")
STEP_S = 1e-3
DURATION_S = 0.5
DART_STEP_S = 2.5e-4
DART_REPORT_STEP_S = 0.005
M_TO_MM = 1e3
# What the runs measured (mm): the incisor's final lateral movement under rip + rsp, its largest
# distance to the DART saloon-door port over the run, the largest distance of the left run to
# the mirrored right run, and the largest incisor distance to the two-DOF FMU without lateral force.
MEASURED = {
    "saloon": {"lateral_mm": -15.36, "dart_mm": 0.018, "mirror_mm": 1.5e-4},
    "saloon-path": {"lateral_mm": -9.23, "dart_mm": 0.019, "mirror_mm": 1.6e-3},
}
TWO_DOF_DIFFERENCE_MM = {("saloon", "opening"): 2.4e-5, ("saloon-path", "opening"): 9.5e-6,
                         ("saloon-path", "protrusion"): 5.1e-5}


def _simulate(path, start_values, outputs=INCISOR, stop_time=DURATION_S):
    import fmpy

    return fmpy.simulate_fmu(str(path), stop_time=stop_time, step_size=STEP_S, output_interval=STEP_S,
                             start_values=dict(start_values), output=list(outputs))


def _columns(result, names) -> np.ndarray:
    return np.column_stack([result[name] for name in names])


def _moved_mm(result) -> np.ndarray:
    incisor = _columns(result, INCISOR)
    return (incisor - incisor[0]) * M_TO_MM


@pytest.fixture(scope="module")
def right_runs(saloon_fmu):
    """The rip + rsp run of each variant's FMI 2 FMU: incisor, coordinates and their rates."""
    return {variant: _simulate(saloon_fmu(variant, 2).path, RIGHT, (*INCISOR, *COORDINATES, *SPEEDS))
            for variant in VARIANTS}


@pytest.fixture(scope="module")
def two_dof_fmu(thesis_port, saloon_ports, tmp_path_factory):
    """The two-DOF FMU of the thesis port with the joint the saloon door holds behind its pins (the
    two-DOF joint's default laws, no teeth). The two-DOF port's own joint has jawmodel's teeth and
    stiff posterior stop: the digastrics' opening retrudes the condyles, and the stop moves the
    incisor 1.04 mm from the saloon door's path."""
    import dataclasses

    from jawport.fmu.build import build_fmu

    ported = dataclasses.replace(thesis_port, tmj=saloon_ports["saloon"].tmj.two_dof)
    return build_fmu(ported, tmp_path_factory.mktemp("two_dof") / "two_dof.fmu", 2)


def _variables(path):
    from fmpy import read_model_description

    return {v.name: v for v in read_model_description(str(path)).modelVariables}


# ---------------------------------------------------------------- the package


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("version", [2, 3])
def test_fmpy_validate_reports_no_problem_for_the_saloon_door_fmus(saloon_fmu, variant, version):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(saloon_fmu(variant, version).path)) == []


@pytest.mark.parametrize("variant", VARIANTS)
def test_model_description_describes_the_saloon_door_and_adds_its_lateral_coordinate(saloon_fmu, saloon_ports,
                                                                                    two_dof_fmu, variant):
    from fmpy import read_model_description

    path = saloon_fmu(variant, 2).path
    description = read_model_description(str(path)).description
    assert "saloon-door TMJ" in description and "forward-difference Jacobian" in description
    assert ("path tilt" in description) == (variant == "saloon-path")
    variables, two_dof = _variables(path), _variables(two_dof_fmu.path)
    added = {"tmj_lateral", "tmj_lateral_speed", "tmj_lateral_acceleration", *LATERAL_PARAMETERS}
    bite = {spec.name for spec in BITE_PARAMETERS}  # the two-DOF TMJ's bite contact, which the saloon door has not
    assert set(variables) - set(two_dof) == added and set(two_dof) - set(variables) == bite
    assert {variables[n].causality for n in ("tmj_lateral", "tmj_lateral_speed")} == {"output"}
    law = saloon_ports[variant].tmj.lateral_law
    assert [float(variables[n].start) for n in LATERAL_PARAMETERS] == [law.lower, law.upper, law.stiffness,
                                                                       law.damping]


def test_jawport_fmu_build_of_a_saloon_conversion_folder_builds_the_saloon_door_fmu(saloon_fmu, saloon_ports,
                                                                                    tmp_path):
    """``jawport fmu build out-saloon/`` of the folder ``jawport convert --tmj saloon -o out-saloon``
    writes (the conversion the command makes, of the port it makes, without porting again)."""
    from fmpy import read_model_description

    from jawport.cli import main
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.conversion import convert

    folder = tmp_path / "out-saloon"
    convert(saloon_ports["saloon"], hannam2008_folder(), folder, {"porting": "passive-opening", "tmj": "saloon"})
    assert main(["fmu", "build", str(folder), "-o", str(tmp_path / "jaw.fmu")]) == 0
    built = read_model_description(str(tmp_path / "jaw.fmu"))
    assert built.guid == saloon_fmu("saloon", 2).guid, "the conversion's FMU is the saloon port's (same constants)"


# ---------------------------------------------------------------- the joint


@pytest.mark.parametrize("variant", VARIANTS)
def test_incisor_output_is_where_the_saloon_door_joint_puts_it(right_runs, saloon_ports, variant):
    ported = saloon_ports[variant]
    incisor_mm = ported.source.marker("lowerincisor").position_mm
    rows = right_runs[variant][::25]
    worst = 0.0
    for row in rows:
        q = (row["tmj_opening"], row["tmj_protrusion"] * M_TO_MM, row["tmj_lateral"])
        expected = frames.point_to_si(ported.tmj.move_points(incisor_mm, *q))
        worst = max(worst, float(np.max(np.abs(expected - np.array([row[n] for n in INCISOR])))))
    lateral = right_runs[variant]["tmj_lateral"]
    print(f"{variant}: incisor vs SaloonTmj.move_points at most {worst:.2e} m; lateral up to {lateral.max():.3f} rad")
    assert lateral.max() > 0.05 and np.any(np.abs(lateral[::25]) < ported.tmj.ramp.width_rad / 2)
    assert worst < 1e-12


JACOBIAN_PROBE = r"""
#include <stdio.h>
#include "jaw_saloon.c"
int main(void)
{
    jm_model model;
    jm_evaluation ev;
    double q[3], qd[3], activation[JM_MUSCLE_COUNT];
    int i, j;
    jm_model_reset(&model);
    for (i = 0; i < JM_MUSCLE_COUNT; i++) activation[i] = model.state.excitation[i] = 0.5;
    while (scanf("%lf %lf %lf %lf %lf %lf %lf %lf %lf", &q[0], &q[1], &q[2], &qd[0], &qd[1], &qd[2],
                 &model.state.external_force[0], &model.state.external_force[1], &model.state.external_force[2]) == 9) {
        evaluate(&model.constants, &model.state, q, qd, activation, &ev);
        for (i = 0; i < 3; i++) printf("%.17g ", ev.qdd[i]);
        for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) printf("%.17g ", ev.stiffness[i][j]);
        for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) printf("%.17g ", ev.damping[i][j]);
        for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) printf("%.17g ", ev.inverse_mass[i][j]);
        printf("\n");
    }
    return 0;
}
"""
# States (opening rad, protrusion m, lateral rad, their rates): in and out of the blend band, on
# the cubic and on its tangent extension; central-difference steps.
PROBE_STATES = ((0.2, 0.005, 0.05, 1.5, 0.03, 0.4), (0.1, 0.002, 0.001, -1.0, 0.02, -0.3),
                (0.05, 0.008, -0.003, 0.5, -0.01, 0.1), (0.3, 0.014, -0.12, 0.5, 0.05, -0.2))
PROBE_STEPS = (1e-6, 1e-8, 1e-7, 1e-5, 1e-7, 1e-5)
PROBE_FORCE_N = (2.0, -3.0, 4.0)


@pytest.fixture(scope="module")
def jacobian_probe(saloon_fmu, tmp_path_factory):
    """variant -> the probe program compiled against that FMU's sources."""
    folder = tmp_path_factory.mktemp("probe")
    return {variant: compile_probe(JACOBIAN_PROBE, unzip_fmu(saloon_fmu(variant, 2).path, folder / variant) / "sources",
                                   folder / f"probe_{variant}")
            for variant in VARIANTS}


def _probe(probe, rows) -> np.ndarray:
    return run_probe(probe, rows_text(rows))


@pytest.mark.parametrize("variant", VARIANTS)
def test_forward_difference_jacobian_matches_central_differences(jacobian_probe, variant):
    """The integrator's d qdd / d (q, qd) against central differences of qdd (relative to each column)."""
    steps = np.array(PROBE_STEPS)
    rows = []
    for state in map(np.array, PROBE_STATES):
        rows.append((*state, 0.0, 0.0, 0.0))
        for k in range(6):
            rows += [(*(state + sign * steps[k] * np.eye(6)[k]), 0.0, 0.0, 0.0) for sign in (1.0, -1.0)]
    table = _probe(jacobian_probe[variant], rows).reshape(len(PROBE_STATES), 13, 30)
    worst = 0.0
    for block in table:
        forward = np.hstack([block[0, 3:12].reshape(3, 3), block[0, 12:21].reshape(3, 3)])
        central = np.column_stack([(block[1 + 2 * k, :3] - block[2 + 2 * k, :3]) / (2 * steps[k]) for k in range(6)])
        worst = max(worst, float(np.max(np.abs(forward - central).max(axis=0) / np.abs(central).max(axis=0))))
    print(f"{variant}: forward-difference Jacobian vs central differences: worst {worst:.2e} of its column")
    assert worst < 1e-5


def _point_jacobian_si(tmj, point_mm, q) -> np.ndarray:
    """d position (m) / d (opening rad, protrusion m, lateral rad) of a jaw point, by central
    differences of the joint spec's move_points."""
    steps = (1e-6, 1e-6, 1e-6)  # rad, mm, rad
    columns = []
    for k, step in enumerate(steps):
        shift = np.eye(3)[k] * step
        moved = [frames.point_to_si(tmj.move_points(point_mm, *(np.asarray(q) + sign * shift))) for sign in (1, -1)]
        columns.append((moved[0] - moved[1]) / (2 * step) * (M_TO_MM if k == 1 else 1.0))
    return np.column_stack(columns)


@pytest.mark.parametrize("variant", VARIANTS)
def test_external_force_acts_through_the_joint_specs_jacobian(jacobian_probe, saloon_ports, variant):
    """M (qdd with F - qdd without) = Je^T F, Je the incisor's Jacobian of SaloonTmj.move_points."""
    ported = saloon_ports[variant]
    incisor_mm = ported.source.marker("lowerincisor").position_mm
    rows = [row for state in PROBE_STATES for row in ((*state, 0.0, 0.0, 0.0), (*state, *PROBE_FORCE_N))]
    table = _probe(jacobian_probe[variant], rows).reshape(len(PROBE_STATES), 2, 30)
    worst = 0.0
    for state, (free, loaded) in zip(PROBE_STATES, table):
        q_mm = (state[0], state[1] * M_TO_MM, state[2])
        expected = _point_jacobian_si(ported.tmj, incisor_mm, q_mm).T @ np.array(PROBE_FORCE_N)
        got = np.linalg.solve(loaded[21:30].reshape(3, 3), loaded[:3] - free[:3])
        worst = max(worst, float(np.max(np.abs(got - expected)) / np.max(np.abs(expected))))
    print(f"{variant}: external force's generalized force vs Je^T F of the joint spec: worst {worst:.2e}")
    assert worst < 1e-6


# ---------------------------------------------------------------- the movements


@pytest.fixture(scope="module")
def dart_runs(saloon_ports):
    """The DART saloon-door port's rip + rsp run of each variant (RK4 at DART_STEP_S)."""
    from jawport.porting.engines.dart_saloon import DartSaloon, simulate_dart_saloon

    return {variant: simulate_dart_saloon(DartSaloon.from_ported(saloon_ports[variant]), RIGHT, DURATION_S,
                                          step_s=DART_STEP_S, report_step_s=DART_REPORT_STEP_S)
            for variant in VARIANTS}


@pytest.mark.parametrize("variant", VARIANTS)
def test_right_lateral_pterygoid_moves_the_incisor_left_within_0_2_mm_of_the_dart_saloon_port(right_runs, dart_runs,
                                                                                           variant):
    moved = _moved_mm(right_runs[variant])
    reference = dart_runs[variant].markers_m["lowerincisor"]
    sampled = _columns(right_runs[variant], INCISOR)[::round(DART_REPORT_STEP_S / STEP_S)]
    assert sampled.shape == reference.shape
    distance_mm = np.linalg.norm(sampled - reference, axis=1) * M_TO_MM
    print(f"{variant}: incisor {moved[-1, 2]:.3f} mm along z (DART {(reference[-1, 2] - reference[0, 2]) * 1e3:.3f}); "
          f"distance to the DART saloon-door port at most {distance_mm.max():.4f} mm")
    assert moved[-1, 2] <= -5.0
    assert distance_mm.max() < 0.2
    assert moved[-1, 2] == pytest.approx(MEASURED[variant]["lateral_mm"], abs=0.05)
    assert distance_mm.max() == pytest.approx(MEASURED[variant]["dart_mm"], abs=0.01)


# What the phantom bodies' masses (1e-6 kg, 1e-3 kg mm^2 each) move the DART port's incisor in
# the rip + rsp run (mm), measured against phantoms 1000 times lighter.
PHANTOM_EFFECT_MM = {"saloon": 4.1e-7, "saloon-path": 6.9e-5}


@pytest.mark.slow
@pytest.mark.parametrize("variant", VARIANTS)
def test_the_phantom_masses_the_fmu_leaves_out_move_the_dart_port_far_less_than_the_goal(saloon_ports, dart_runs,
                                                                                        variant):
    """Why the FMU may leave out the phantom bodies: in the DART saloon-door port they move the
    incisor by less than 1e-3 mm (goal 0.2 mm)."""
    import dataclasses

    from jawport.joints.saloon import PhantomInertia
    from jawport.porting.engines.dart_saloon import DartSaloon, simulate_dart_saloon
    from jawport.porting.ported.port_spec import port_spec

    spec = port_spec(saloon_ports[variant])
    phantom = spec.tmj.phantom
    light = PhantomInertia(phantom.mass_kg * 1e-3, phantom.inertia_kg_mm2 * 1e-3)
    lighter = DartSaloon.from_spec(dataclasses.replace(spec, tmj=dataclasses.replace(spec.tmj, phantom=light)))
    run = simulate_dart_saloon(lighter, RIGHT, DURATION_S, step_s=DART_STEP_S, report_step_s=DART_REPORT_STEP_S)
    effect = float(np.max(np.linalg.norm(run.markers_m["lowerincisor"] - dart_runs[variant].markers_m["lowerincisor"],
                                         axis=1)) * M_TO_MM)
    print(f"{variant}: phantom masses move the DART port's incisor by at most {effect:.2e} mm")
    assert effect < 1e-3
    assert effect == pytest.approx(PHANTOM_EFFECT_MM[variant], rel=0.5)


@pytest.mark.parametrize("variant", VARIANTS)
def test_left_lateral_pterygoid_mirrors_the_right_within_0_1_mm(saloon_fmu, right_runs, variant):
    left = _moved_mm(_simulate(saloon_fmu(variant, 2).path, LEFT))
    mirrored = _moved_mm(right_runs[variant]) * np.array([1.0, 1.0, -1.0])
    difference = float(np.max(np.linalg.norm(left - mirrored, axis=1)))
    print(f"{variant}: left run {left[-1, 2]:.3f} mm along z; the mirrored right run differs by {difference:.2e} mm")
    assert left[-1, 2] >= 5.0
    assert difference < 0.1
    assert difference == pytest.approx(MEASURED[variant]["mirror_mm"], rel=0.5)


@pytest.mark.parametrize("variant, drive", list(TWO_DOF_DIFFERENCE_MM))
def test_without_lateral_force_the_saloon_door_fmu_moves_as_the_two_dof_fmu(saloon_fmu, two_dof_fmu, variant, drive):
    saloon = _simulate(saloon_fmu(variant, 2).path, DRIVES[drive], (*INCISOR, "tmj_lateral"))
    two_dof = _simulate(two_dof_fmu.path, DRIVES[drive])
    assert np.max(np.linalg.norm(_moved_mm(two_dof), axis=1)) > 5.0
    difference = float(np.max(np.linalg.norm(_columns(saloon, INCISOR) - _columns(two_dof, INCISOR), axis=1)) * M_TO_MM)
    print(f"{variant} {drive}: incisor differs from the two-DOF FMU's by at most {difference:.2e} mm; "
          f"lateral at most {np.max(np.abs(saloon['tmj_lateral'])):.1e} rad")
    assert difference < 1e-3
    assert difference == pytest.approx(TWO_DOF_DIFFERENCE_MM[variant, drive], rel=0.5)


def test_a_symmetric_protrusion_breaks_symmetry_with_pins_that_translate_forward(saloon_fmu, two_dof_fmu):
    """The known shortfall of the plain saloon door (README; joints/saloon.py, Stability), as in
    the OpenSim port: a bilateral forward pull makes lateral = 0 unstable, the drift grows from
    rounding error to 3.6 mm."""
    saloon = _simulate(saloon_fmu("saloon", 2).path, DRIVES["protrusion"])
    two_dof = _simulate(two_dof_fmu.path, DRIVES["protrusion"])
    drift = float(np.max(np.linalg.norm(_columns(saloon, INCISOR) - _columns(two_dof, INCISOR), axis=1)) * M_TO_MM)
    print(f"saloon protrusion: incisor drifts {drift:.3f} mm from the two-DOF path")
    assert drift == pytest.approx(3.6, abs=0.5)


@pytest.mark.parametrize("variant", VARIANTS)
def test_step_halving_shows_second_order_convergence_with_the_forward_difference_jacobian(saloon_fmu, variant):
    import fmpy

    def incisor(internal_step):
        result = fmpy.simulate_fmu(str(saloon_fmu(variant, 2).path), stop_time=DURATION_S, step_size=2e-3,
                                   output_interval=2e-3, start_values={**RIGHT, "internal_step": internal_step},
                                   output=list(INCISOR))
        return _columns(result, INCISOR)

    runs = {h: incisor(h) for h in (1e-3, 5e-4, 2.5e-4)}
    coarse = float(np.max(np.linalg.norm(runs[1e-3] - runs[5e-4], axis=1)) * M_TO_MM)
    fine = float(np.max(np.linalg.norm(runs[5e-4] - runs[2.5e-4], axis=1)) * M_TO_MM)
    print(f"{variant} step halving: 1 ms -> 0.5 ms {coarse:.4f} mm, 0.5 ms -> 0.25 ms {fine:.4f} mm")
    assert coarse < 0.1
    assert coarse / fine > 3.0


def test_fmi2_and_fmi3_saloon_door_fmus_give_the_same_outputs(saloon_fmu, right_runs):
    fmi3 = _simulate(saloon_fmu("saloon-path", 3).path, RIGHT, (*INCISOR, *COORDINATES, *SPEEDS))
    names = (*INCISOR, *COORDINATES, *SPEEDS)
    assert np.max(np.abs(_columns(fmi3, names) - _columns(right_runs["saloon-path"], names))) < 1e-12


# ---------------------------------------------------------------- the TMJ reaction outputs


def _jaw_and_fixed_mm(ported_muscle):
    m = ported_muscle.muscle
    return (m.insertion_mm, m.origin_mm) if m.insertion_body == "jaw" else (m.origin_mm, m.insertion_mm)


def test_tmj_reaction_forces_balance_the_turning_jaw(saloon_fmu, saloon_ports):
    """The two condyle forces sum to m a - m g - muscle pulls - jaw damping force, rebuilt from
    the coordinates with the joint spec (the jaw damping acts besides the joint). The reaction
    code is the same for both variants; the plain saloon door's joint spec is the quicker to
    evaluate in Python."""
    variant = "saloon"
    ported = saloon_ports[variant]
    tmj, jaw = ported.tmj, ported.source.dynamic_body
    names = (*COORDINATES, *SPEEDS, *(f"tmj_{side}_force_{a}" for side in ("left", "right") for a in "xyz"),
             *(f"{m.name}_force" for m in ported.muscles))
    result = _simulate(saloon_fmu(variant, 2).path, RIGHT, names, stop_time=0.3)
    q = np.column_stack([result["tmj_opening"], result["tmj_protrusion"] * M_TO_MM, result["tmj_lateral"]])
    qdot = np.column_stack([result["tmj_opening_speed"], result["tmj_protrusion_speed"] * M_TO_MM,
                            result["tmj_lateral_speed"]])
    moving = [np.array(_jaw_and_fixed_mm(m)[0]) for m in ported.muscles]
    points = np.array([jaw.com_mm, tmj.two_dof.jaw_damping.point_mm, *moving])

    def placed(coordinates):
        return np.array([frames.point_to_si(tmj.move_points(points, *row)) for row in coordinates])

    where, delta = placed(q), 1e-6
    velocity = (placed(q + delta * qdot) - placed(q - delta * qdot)) / (2 * delta)
    pulls = np.zeros((len(q), 3))
    for k, m in enumerate(ported.muscles):
        line = frames.point_to_si(_jaw_and_fixed_mm(m)[1]) - where[:, 2 + k]
        pulls += line / np.linalg.norm(line, axis=1)[:, None] * result[f"{m.name}_force"][:, None]
    damping = -tmj.two_dof.jaw_damping.translational_n_s_per_m * velocity[:, 1]
    acceleration = (where[2:, 0] - 2 * where[1:-1, 0] + where[:-2, 0]) / STEP_S**2
    gravity = np.array(ported.source.gravity_mm_s2) @ frames.ARTISYNTH_TO_SI_ROTATION.T * 1e-3 * jaw.mass_kg
    newton = jaw.mass_kg * acceleration - gravity - pulls[1:-1] - damping[1:-1]
    total = sum(np.column_stack([result[f"tmj_{side}_force_{a}"] for a in "xyz"]) for side in ("left", "right"))
    settled, scale = slice(50, None), float(np.max(np.linalg.norm(total, axis=1)))
    error = float(np.max(np.linalg.norm(newton[settled] - total[1:-1][settled], axis=1)))
    print(f"{variant}: TMJ force up to {scale:.2f} N; balance of the jaw within {error:.2e} N")
    assert scale > 1.0
    assert error < 0.01 * scale


def test_the_substep_cost_breakdown_builds_on_the_fmus_own_sources_and_names_each_part(saloon_fmu, tmp_path):
    """``benchmarks/c/saloon_costs.c`` (benchmarks/fmu.py's breakdown of a substep) compiles without a
    warning against a saloon-door FMU's sources and prints each part's cost; no figure is asserted."""
    import subprocess
    from pathlib import Path

    folder = unzip_fmu(saloon_fmu("saloon-path", 2).path, tmp_path / "fmu")
    sources, program = folder / "sources", tmp_path / "saloon_costs"
    source = Path(__file__).resolve().parents[1] / "benchmarks" / "c" / "saloon_costs.c"
    built = subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-I", str(sources), "-o", str(program),
                            str(source), str(sources / "jaw_constants.c"), "-lm"], capture_output=True, text=True)
    assert built.returncode == 0 and built.stderr == "", built.stderr
    printed = subprocess.run([str(program), "200"], capture_output=True, text=True, check=True).stdout.split("\n")
    costs = dict(line.split() for line in printed if line)
    assert list(costs) == ["configure", "motion", "evaluate", "substep"]
    assert all(float(value) > 0.0 for value in costs.values())
