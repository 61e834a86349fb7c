"""The DART port's C kernel against its numpy path: same dynamics, same runs, to round-off."""

from __future__ import annotations

import numpy as np
import pytest

from jawport.ground.errors import ModelError, SolverError
from jawport.models.excitations import THESIS_OPENERS
from jawport.porting.engines import dart_kernel as kernel
from jawport.porting.formats.external_loads import ExternalLoad, ExternalLoads

ACCELERATION_ROUND_OFF = 1e-11  # relative, beside 1e-9 of the largest acceleration
PATH_ROUND_OFF_M = 1e-12


def test_the_kernel_is_available_where_the_tests_run():
    """A C compiler is a prerequisite of the tests (the FMU needs it too): no compiler is a failure."""
    assert kernel.kernel_available()


def _port(ported):
    from jawport.porting.engines.dart_port import DartPort

    return DartPort.from_ported(ported)


@pytest.fixture(scope="module")
def port(rest_length_port):
    return _port(rest_length_port)


@pytest.fixture(scope="module")
def jawdemo_port(model):
    from jawport.porting.methods.thesis import port_thesis_workflow

    port = _port(port_thesis_workflow(model.configured("jawdemo"), None))
    assert port.spec.tmj.two_dof.bite_contact is not None
    return port


def _kernel_model(port, excitations=None):
    from jawport.porting.engines.dart_port import M_TO_MM, activation_constants, excitation_vector

    return kernel.KernelModel.of(port, excitation_vector(port, excitations or {}), activation_constants(port.spec),
                                 M_TO_MM)


def _random_states(count: int, seed: int, muscles: int):
    rng = np.random.default_rng(seed)
    return [(np.array([rng.uniform(-0.05, 0.6), rng.uniform(-0.002, 0.025)]),
             np.array([rng.uniform(-3, 3), rng.uniform(-0.08, 0.08)]), rng.uniform(0, 1, muscles))
            for _ in range(count)]


def _assert_same_accelerations(port, model, states):
    for state in states:
        expected, found = port.accelerations(*state), model.accelerations(*state)
        assert found == pytest.approx(expected, rel=ACCELERATION_ROUND_OFF, abs=1e-9 * np.abs(expected).max())


def test_kernel_accelerations_equal_the_numpy_dynamics_at_random_states(port):
    _assert_same_accelerations(port, _kernel_model(port), _random_states(100, 7, len(port.muscle_names)))


def test_kernel_accelerations_keep_the_bite_contact(jawdemo_port):
    states = _random_states(40, 11, len(jawdemo_port.muscle_names))
    states += [(np.array([-0.02, 0.0]), np.zeros(2), np.full(len(jawdemo_port.muscle_names), 0.3))]
    tmj = jawdemo_port.spec.tmj.two_dof
    assert np.any(tmj.contact_generalized_force_si(-0.02, 0.0) != 0)
    _assert_same_accelerations(jawdemo_port, _kernel_model(jawdemo_port), states)


@pytest.mark.parametrize("excitations", [{}, dict.fromkeys(THESIS_OPENERS, 1.0)], ids=["passive", "maximal"])
@pytest.mark.parametrize("step_s", [1e-3, 2.5e-3])
def test_kernel_runs_follow_the_numpy_runs(port, excitations, step_s):
    from jawport.porting.engines.dart_port import simulate_dart_port

    runs = [simulate_dart_port(port, excitations, 0.3, step_s=step_s, kernel=k) for k in ("numpy", "c")]
    for name in runs[0].markers_m:
        assert np.max(np.abs(runs[1].markers_m[name] - runs[0].markers_m[name])) < PATH_ROUND_OFF_M
    assert np.max(np.abs(runs[1].activations - runs[0].activations)) < 1e-12
    assert runs[1].gape_mm()[-1] == pytest.approx(runs[0].gape_mm()[-1], abs=1e-9)


def test_kernel_runs_apply_the_external_loads_at_the_stage_times(port):
    from jawport.porting.engines.dart_port import simulate_dart_port

    times = np.linspace(0.0, 0.2, 21)
    force = np.column_stack([np.sin(30 * times), -40.0 * times, 0.5 * np.cos(times)])
    point = np.column_stack([0.048 + 0.01 * times, 0.0418 + 0 * times, 0.02 * times**2])
    torque = np.column_stack([0 * times, 0.1 * times, -0.2 * np.sin(times)])
    loads = ExternalLoads("l", "l", (ExternalLoad("bite", "jaw", "ground", "jaw", times, force, point, torque),))
    runs = [simulate_dart_port(port, {}, 0.2, step_s=1e-3, external_loads=loads, kernel=k) for k in ("numpy", "c")]
    unloaded = simulate_dart_port(port, {}, 0.2, step_s=1e-3, kernel="c")
    incisor = "lowerincisor"
    assert np.max(np.abs(runs[1].markers_m[incisor] - runs[0].markers_m[incisor])) < PATH_ROUND_OFF_M
    assert np.max(np.abs(runs[1].markers_m[incisor] - unloaded.markers_m[incisor])) > 1e-5


def test_an_error_in_dart_s_callback_surfaces_from_the_kernel(port):
    from dataclasses import replace

    class Broken:
        def generalized_forces(self, node, time_s):
            raise RuntimeError("broken loads")

    broken = _kernel_model(replace(port, external_loads=Broken()))
    with pytest.raises(RuntimeError, match="broken loads"):
        broken.accelerations(np.zeros(2), np.zeros(2), np.full(len(port.muscle_names), 0.1))


def test_kernel_choice_is_checked(port):
    from jawport.porting.engines.dart_port import resolve_kernel, simulate_dart_port

    assert resolve_kernel("auto", "ros2") == "c"
    assert resolve_kernel("auto", "rk4") == "numpy"
    with pytest.raises(ModelError, match="ROS2 only"):
        simulate_dart_port(port, {}, 0.01, method="rk4", kernel="c")
    with pytest.raises(ModelError, match="unknown kernel"):
        simulate_dart_port(port, {}, 0.01, kernel="fortran")


def test_the_kernel_library_is_built_once_into_the_cache_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("JAWPORT_CACHE_DIR", str(tmp_path))
    kernel.load_kernel()
    built = sorted(p.name for p in tmp_path.iterdir())
    assert len(built) == 1 and built[0].startswith("dart_kernel-") and built[0].endswith(".so")
    stamp = (tmp_path / built[0]).stat().st_mtime_ns
    kernel.load_kernel()
    assert sorted(p.name for p in tmp_path.iterdir()) == built
    assert (tmp_path / built[0]).stat().st_mtime_ns == stamp


def test_with_a_cache_that_cannot_be_written_the_kernel_is_compiled_and_loaded_all_the_same(tmp_path, monkeypatch):
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder\n")
    monkeypatch.setenv("JAWPORT_CACHE_DIR", str(blocked / "cache"))
    assert kernel.load_kernel().jaw_max_muscles() > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


def test_a_missing_compiler_is_named(tmp_path, monkeypatch):
    monkeypatch.setenv("JAWPORT_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "no-such-compiler-jawport")
    assert not kernel.kernel_available()
    with pytest.raises(SolverError, match="no-such-compiler-jawport"):
        kernel.load_kernel()


def test_without_a_compiler_the_port_runs_its_numpy_path(port, tmp_path, monkeypatch):
    from jawport.porting.engines.dart_port import resolve_kernel, simulate_dart_port

    monkeypatch.setenv("JAWPORT_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "no-such-compiler-jawport")
    assert resolve_kernel("auto", "ros2") == "numpy"
    assert simulate_dart_port(port, {}, 0.01).gape_mm().shape == (3,)
