"""The jaw FMU's muscle, joint and damping constants as parameters, and fmi2Reset / fmi3Reset.

A parameter set through FMPy before initialization must give the trajectory of an FMU built
with that value as its default: for the muscles, from the ported model changed with
``dataclasses.replace`` on its MillardParameters; for the coordinate laws, the articular path,
the damping and gravity, from the FMU constants changed the same way. Both FMUs derive their
working constants in the same C code from the same doubles, so the figure measured is the
bitwise 0; the tolerance is 1e-9 m. Many samples run in one instance through reset must equal
fresh instances exactly. Every test of an FMU runs on the two-DOF FMU and on the saloon-door
FMU (variant saloon-path; the ``kind_fmus`` of conftest.py; its path parameters also move the
pins' path tilt, its lateral coordinate's law is changed with the others).
"""

from __future__ import annotations

import math
import shutil
from dataclasses import replace

import numpy as np
import pytest

from jawport.fmu.build import build_fmu, build_fmu_of_constants
from jawport.fmu.constants import jaw_constants
from jawport.models.excitations import THESIS_OPENERS
from jawport.porting.ported.port_spec import port_spec

OPENERS = dict.fromkeys(THESIS_OPENERS, 1.0)
CLOSERS = {"lat": 0.4, "rmt": 0.6, "lsm": 0.3}
INCISOR = ("lowerincisor_x", "lowerincisor_y", "lowerincisor_z")
STEP_S = 1e-3
DURATION_S = 0.3
M_TO_MM = 1e3
# (muscle, the MillardParameters changed) -> their new values, in the model's units.
MUSCLE_CHANGES = {
    "lip": {"max_isometric_force_n": 80.0, "optimal_fiber_length_mm": 21.0, "pennation_deg": 12.0},
    "rad": {"tendon_slack_length_mm": 4.5, "activation_time_constant_s": 0.02, "deactivation_time_constant_s": 0.06},
    "lat": {"max_isometric_force_n": 300.0, "pennation_deg": 0.0, "optimal_fiber_length_mm": 70.0},
}


@pytest.fixture(scope="module")
def ported(fmu_kind, request):
    """The port whose FMUs are conftest.py's ``kind_fmus``."""
    if fmu_kind != "two-dof":
        return request.getfixturevalue("saloon_ports")[fmu_kind]
    return request.getfixturevalue("rest_length_port")


def _coordinates(tmj, row, suffix: str = "") -> np.ndarray:
    """The joint's coordinates (rad, mm, rad) at a sample of an FMU run, or their rates (suffix "_speed")."""
    return np.array([row[name + suffix] * (M_TO_MM if name == "tmj_protrusion" else 1.0) for name in tmj.coordinates])


def _changed_model(ported):
    muscles = tuple(replace(m, millard=replace(m.millard, **MUSCLE_CHANGES[m.name])) if m.name in MUSCLE_CHANGES
                    else m for m in ported.muscles)
    return replace(ported, muscles=muscles)


def _muscle_start_values() -> dict[str, float]:
    """The FMU parameters (SI) of MUSCLE_CHANGES, converted as the FMU generator converts them."""
    convert = {"max_isometric_force_n": ("max_isometric_force", 1.0),
               "optimal_fiber_length_mm": ("optimal_fiber_length", 1e-3),
               "tendon_slack_length_mm": ("tendon_slack_length", 1e-3),
               "activation_time_constant_s": ("activation_time_constant", 1.0),
               "deactivation_time_constant_s": ("deactivation_time_constant", 1.0)}
    values = {}
    for muscle, changes in MUSCLE_CHANGES.items():
        for field, value in changes.items():
            if field == "pennation_deg":
                values[f"{muscle}_pennation_angle_at_optimal"] = math.radians(value)
            else:
                name, scale = convert[field]
                values[f"{muscle}_{name}"] = value * scale
    return values


def _simulate(path, start_values, outputs=INCISOR, **options):
    import fmpy

    return fmpy.simulate_fmu(str(path), stop_time=DURATION_S, step_size=STEP_S, output_interval=STEP_S,
                             start_values=dict(start_values), output=list(outputs), **options)


def _columns(result, names) -> np.ndarray:
    return np.column_stack([result[name] for name in names])


@pytest.mark.parametrize("version", [2, 3])
def test_muscle_parameters_set_through_fmpy_equal_an_fmu_of_the_changed_model(ported, kind_fmus, tmp_path, version):
    changed = build_fmu(_changed_model(ported), tmp_path / "changed.fmu", version)
    names = (*INCISOR, *(f"{m}_force" for m in MUSCLE_CHANGES), *(f"{m}_activation" for m in MUSCLE_CHANGES))
    excitations = {**OPENERS, **CLOSERS}
    set_values = _columns(_simulate(kind_fmus[version].path, {**excitations, **_muscle_start_values()}, names), names)
    built = _columns(_simulate(changed.path, excitations, names), names)
    default = _columns(_simulate(kind_fmus[version].path, excitations, names), names)
    difference = float(np.max(np.abs(set_values - built)))
    effect_mm = float(np.max(np.linalg.norm(set_values[:, :3] - default[:, :3], axis=1)) * 1e3)
    print(f"FMI {version}: muscle parameters set vs built in: largest difference {difference:.2e}; "
          f"the change moves the incisor up to {effect_mm:.3f} mm")
    assert effect_mm > 0.1, "the changed parameters must change the motion for the comparison to mean something"
    assert np.max(np.abs(set_values[:, :3] - built[:, :3])) < 1e-9
    assert difference < 1e-9


def test_muscle_forces_with_changed_parameters_match_millard_py(ported, kind_fmus):
    """The constants the C code derives at initialization (fibre width, shortest fibre, inverse
    time constants) are those of jawport.muscles.millard for the changed parameters too."""
    from jawport.muscles.millard import millard_muscle, tendon_force_n

    model = _changed_model(ported)
    tmj = model.tmj
    names = [*tmj.coordinates, *(f"{c}_speed" for c in tmj.coordinates),
             *(f"{m}_force" for m in MUSCLE_CHANGES), *(f"{m}_activation" for m in MUSCLE_CHANGES)]
    result = _simulate(kind_fmus[2].path, {**OPENERS, **CLOSERS, **_muscle_start_values()}, names)
    worst = 0.0
    for row in result[::10]:
        q, qdot = _coordinates(tmj, row), _coordinates(tmj, row, "_speed")
        for name in MUSCLE_CHANGES:
            item = model.muscle(name)
            ends = item.muscle.ends()
            jaw_mm, fixed_mm = ends.jaw_mm, ends.fixed_mm

            def length(qq):
                return np.linalg.norm(tmj.move_points(jaw_mm, *qq) - np.asarray(fixed_mm))

            gradient = [(length(q + d) - length(q - d)) / 2e-6 for d in np.eye(len(q)) * 1e-6]
            force = float(tendon_force_n(millard_muscle(item.millard), length(q), float(np.dot(gradient, qdot)),
                                         row[f"{name}_activation"]))
            worst = max(worst, abs(force - row[f"{name}_force"]) / item.millard.max_isometric_force_n)
    print(f"muscle forces with changed parameters vs millard.py: worst {worst:.2e} of the maximum isometric force")
    assert worst < 1e-6


def _changed_joint(k, tmj, source):
    """The constants with other coordinate laws, articular path (from ArtiSynth's path
    parameters), jaw damping and gravity; the FMU parameters that say the same; and the joint
    with the changed path (the saloon door's pins tilt along it)."""
    from jawport.fmu.constants import path_cubic_si
    from jawport.porting.ported.tmj import saloon_tmj_of

    path = replace(tmj.two_dof.path, length_mm=6.0, drop_mm=2.5, end_slope_deg=-20.0)
    p = k.parameters
    parameters = replace(
        p, opening=replace(p.opening, upper=0.35, stiffness=500.0), protrusion=replace(p.protrusion, upper=0.011,
                                                                                        stiffness=2e7),
        path_cubic=path_cubic_si(path), path_length=path.length_mm * 1e-3, translational_damping=200.0,
        rotational_damping=0.5, gravity=5.0)
    values = {"tmj_opening_upper_limit": 0.35, "tmj_opening_limit_stiffness": 500.0,
              "tmj_protrusion_upper_limit": 0.011, "tmj_protrusion_limit_stiffness": 2e7,
              "tmj_path_length": path.length_mm * 1e-3, "translational_damping": 200.0, "rotational_damping": 0.5,
              "gravity": 5.0, **{f"tmj_path_cubic_{c}": v for c, v in zip("abc", path_cubic_si(path))}}
    if tmj.kind == "two-dof":
        return replace(k, parameters=parameters), values, replace(tmj, path=path)
    parameters = replace(parameters, lateral=replace(p.lateral, upper=0.001, stiffness=5000.0))
    values.update({"tmj_lateral_upper_limit": 0.001, "tmj_lateral_limit_stiffness": 5000.0})
    return replace(k, parameters=parameters), values, saloon_tmj_of(source, tmj.kind, path=path)


# Protruders and openers, and on the saloon door more on the right: the jaw also turns to the left.
JOINT_RUN_EXCITATIONS = {"two-dof": {**OPENERS, "lip": 1.0, "rip": 1.0, "lpt": 0.0},
                         "saloon-path": {**OPENERS, "lip": 0.6, "lsp": 0.6}}


@pytest.mark.parametrize("version", [2, 3])
def test_joint_damping_and_gravity_parameters_equal_an_fmu_built_with_them(ported, fmu_kind, kind_fmus, tmp_path,
                                                                          version):
    from jawport.models.frames import point_to_si

    k, values, tmj = _changed_joint(jaw_constants(port_spec(ported)), ported.tmj, ported.source)
    changed = build_fmu_of_constants(k, tmp_path / "changed.fmu", version)
    excitations = JOINT_RUN_EXCITATIONS[fmu_kind]
    names = (*INCISOR, *tmj.coordinates)
    set_values = _simulate(kind_fmus[version].path, {**excitations, **values}, names)
    built = _simulate(changed.path, excitations, names)
    default = _simulate(kind_fmus[version].path, excitations, names)
    difference = float(np.max(np.abs(_columns(set_values, names) - _columns(built, names))))
    effect_mm = float(np.max(np.linalg.norm(_columns(set_values, INCISOR) - _columns(default, INCISOR), axis=1)) * 1e3)
    reach_mm = float(np.max(set_values["tmj_protrusion"])) * 1e3
    print(f"FMI {version}: joint, damping, gravity parameters set vs built in: largest difference {difference:.2e}; "
          f"the change moves the incisor up to {effect_mm:.2f} mm; protrusion up to {reach_mm:.2f} mm")
    assert effect_mm > 0.5 and reach_mm > tmj.two_dof.path.length_mm, "the run must leave the changed cubic"
    assert difference < 1e-9
    incisor_mm = ported.source.marker("lowerincisor").position_mm
    expected = np.array([point_to_si(tmj.move_points(incisor_mm, *_coordinates(tmj, row))) for row in set_values])
    assert np.max(np.abs(expected - _columns(set_values, INCISOR))) < 1e-12, "the set path is the changed CubicPath"
    if fmu_kind != "two-dof":
        lateral = float(np.max(set_values["tmj_lateral"]))
        print(f"lateral up to {lateral:.4f} rad (default run {float(np.max(default['tmj_lateral'])):.4f} rad)")
        assert lateral > values["tmj_lateral_upper_limit"], "the run must press into the changed lateral limit"


# ---------------------------------------------------------------- reset


def _samples(count: int) -> list[dict[str, float]]:
    """Different excitations and parameters per sample (sample 0: the defaults)."""
    rng = np.random.default_rng(3)
    samples = [dict(OPENERS)]
    for _ in range(count - 1):
        sample = {name: float(rng.uniform(0.2, 1.0)) for name in OPENERS}
        sample.update({"lat": float(rng.uniform(0.0, 0.5)), "lip_max_isometric_force": float(rng.uniform(50, 120)),
                       "rad_tendon_slack_length": float(rng.uniform(0.003, 0.005)),
                       "translational_damping": float(rng.uniform(200, 500)), "external_force_y": -3.0})
        samples.append(sample)
    samples.append(dict(OPENERS))  # the defaults again, after changed parameters
    return samples


@pytest.mark.parametrize("version", [2, 3])
def test_samples_run_in_one_instance_through_reset_equal_fresh_instances(kind_fmus, version):
    from fmpy import extract, instantiate_fmu, read_model_description

    path = kind_fmus[version].path
    description = read_model_description(str(path))
    folder = extract(str(path))
    names = (*INCISOR, "lip_force", "lat_activation", "tmj_left_force_y")
    samples = _samples(6)
    fresh = [_columns(_simulate(path, sample, names), names) for sample in samples]
    fmu = instantiate_fmu(folder, description, "CoSimulation")
    reused = []
    for sample in samples:
        reused.append(_columns(_simulate(folder, sample, names, model_description=description, fmu_instance=fmu),
                               names))
        fmu.reset()
    fmu.freeInstance()
    shutil.rmtree(folder, ignore_errors=True)
    assert all(np.array_equal(a, b) for a, b in zip(fresh, reused))
    assert np.array_equal(reused[0], reused[-1]), "a reset restores the default parameters"
    assert not np.array_equal(reused[0], reused[1])
    print(f"FMI {version}: {len(samples)} runs through reset equal fresh instances exactly")


# ---------------------------------------------------------------- jawport fmu build


def test_fmu_build_writes_the_max_substeps_default_it_is_given(tmp_path):
    from fmpy import read_model_description

    from jawport.cli import main

    output = tmp_path / "jaw.fmu"
    assert main(["fmu", "build", "--max-substeps", "50", "-o", str(output)]) == 0
    starts = {v.name: v.start for v in read_model_description(str(output)).modelVariables}
    assert float(starts["max_substeps"]) == 50.0


def test_fmu_build_refuses_a_max_substeps_below_one(tmp_path, capsys):
    from jawport.cli import main

    assert main(["fmu", "build", "--max-substeps", "0", "-o", str(tmp_path / "jaw.fmu")]) == 2
    assert "--max-substeps must be at least 1, got 0" in capsys.readouterr().err
    assert not (tmp_path / "jaw.fmu").exists()
