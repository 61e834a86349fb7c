"""The DART port's ROS2 step in C (``dart_kernel.c``), with DART called back for M, C and g.

Usage (what :func:`~jawport.porting.engines.dart_port.simulate_dart_port` does with ``kernel="c"``)::

    model = KernelModel.of(port, excitation, constants, m_to_mm)
    stepper = model.ros2_stepper(step_s, gamma, settled_rate, deltas, refresh_steps, stop_substeps, stop_growth)
    state = stepper.advance(state, count, start_s)      # count steps from start_s

The kernel holds the arithmetic of :meth:`DartPort.accelerations` (muscle lines, the tabulated
Millard forces from :class:`~jawport.muscles.tabulated.TabulatedMillard`'s cubic pieces, the jaw
damping, the coordinate laws, the 2x2 reduction), the activation dynamics and the ROS2 stepper,
all muscles at once (a step's end derivative, which the stops' check needs, starts the next step:
the check costs no evaluation). At every evaluation it writes the planar state x(q), J qdot (and the stage
time) into buffers shared with Python and calls back :func:`_dart_callback`, which sets DART's
skeleton and copies DART's mass matrix and Coriolis-and-gravity forces (plus the external loads'
and the bite contact's generalised forces when the port has them) back: the physics of the skeleton
stays DART's. The results equal the numpy path's to round-off.

The library is compiled at first use with the system C compiler (:func:`jawport.ground.compiler.c_compiler`,
``$CC`` else ``cc``) into the library cache (:func:`jawport.ground.compiler.cached_library`), named by a
hash of the source, compiler and flags, so a changed source or compiler builds anew, and loaded from
there; without a compiler the port uses the numpy path (:func:`kernel_available`). The library
takes the arrays and the callback in a ``jaw_kernel`` structure (:class:`_Kernel` mirrors it field
by field) and is loaded with ``ctypes.PyDLL``: it keeps the interpreter lock, so the callbacks need
not take it again.
"""

from __future__ import annotations

import ctypes
import functools
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from jawport.ground.compiler import c_compiler, cached_library, cached_library_path, compiler_available
from jawport.ground.deferred_signals import Deferral, signals_deferred
from jawport.ground.errors import SolverError

SOURCE = Path(__file__).with_name("dart_kernel.c")
FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra")
LIBRARY_NAME = "dart_kernel.so"  # in the library cache as dart_kernel-<hash>.so
MECHANICAL = 4
_DOUBLES = ctypes.POINTER(ctypes.c_double)
_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int)
_KERNEL_FIELDS: tuple[tuple[str, Any], ...] = (
    ("muscles", ctypes.c_int),
    *((name, ctypes.c_double) for name in ("path_a", "path_b", "path_c", "path_length_mm", "m_to_mm")),
    *((name, _DOUBLES) for name in ("jaw_x", "jaw_y", "fixed_x", "fixed_y", "span_z_squared")),
    *((name, ctypes.c_double) for name in ("damping_x", "damping_y", "damping_translational", "damping_rotational",
                                           "opening_lower", "opening_upper", "opening_stiffness", "opening_damping",
                                           "protrusion_lower", "protrusion_upper", "protrusion_stiffness",
                                           "protrusion_damping")),
    *((name, _DOUBLES) for name in ("tendon_slack_mm", "min_along_tendon_mm", "width_squared_mm2",
                                    "pennation_min_fiber_mm", "min_fiber_mm", "fiber_width_mm", "max_sin_pennation",
                                    "short_tendon_mm", "speed_scale_mm_s", "optimal_fiber_mm", "minimum_activation",
                                    "max_isometric_force_n", "fiber_damping", "curve_x_start", "curve_spacing",
                                    "curve_cubic")),
    ("knots", ctypes.c_int),
    *((name, _DOUBLES) for name in ("activation_time_constant_s", "deactivation_time_constant_s",
                                    "activation_minimum", "excitation", "positions", "velocities", "time_s",
                                    "coordinates", "speeds")),
    ("changed", ctypes.POINTER(ctypes.c_int)),
    *((name, _DOUBLES) for name in ("mass", "bias", "external", "contact")),
    ("dart", _CALLBACK),
)


class _Kernel(ctypes.Structure):
    _fields_ = _KERNEL_FIELDS


class _Stepper(ctypes.Structure):
    _fields_ = (("step_s", ctypes.c_double), ("gamma", ctypes.c_double), ("settled_rate", ctypes.c_double),
                ("deltas", ctypes.c_double * MECHANICAL), ("refresh_steps", ctypes.c_int), ("steps", ctypes.c_long),
                ("mechanical", ctypes.c_double * (MECHANICAL * MECHANICAL)), ("stop_substeps", ctypes.c_int),
                ("stop_growth", ctypes.c_double), ("stops_in_jacobian", ctypes.c_double * 2), ("cache", _DOUBLES),
                ("cached", ctypes.c_int))


# ---------------------------------------------------------------- building and loading the library


def kernel_available() -> bool:
    """Whether the kernel can be built here: a C compiler is on PATH (or the library is cached)."""
    return compiler_available() or _library_path().is_file()


def _library_path() -> Path:
    return cached_library_path(SOURCE.parent, [SOURCE.name], FLAGS, c_compiler(), LIBRARY_NAME)


def load_kernel() -> ctypes.PyDLL:
    """The kernel library, compiled into the library cache first if it is not there."""
    path = _library_path()
    if path.is_file():
        return _declared(ctypes.PyDLL(str(path)))
    # compiled into the cache and loaded from a copy, so that a cache that cannot be written still serves
    with tempfile.TemporaryDirectory(prefix="jawport-kernel-") as scratch:
        copy = Path(scratch) / LIBRARY_NAME
        cached_library(SOURCE.parent, [SOURCE.name], copy, FLAGS)
        return _declared(ctypes.PyDLL(str(copy)))


def _declared(library: ctypes.PyDLL) -> ctypes.PyDLL:
    """``library`` with the kernel functions' argument and result types."""
    library.jaw_ros2_steps.argtypes = (ctypes.POINTER(_Kernel), ctypes.POINTER(_Stepper), _DOUBLES, ctypes.c_int,
                                       ctypes.c_double)
    library.jaw_max_muscles.argtypes = ()
    library.jaw_max_muscles.restype = ctypes.c_int
    library.jaw_accelerations.argtypes = (ctypes.POINTER(_Kernel), _DOUBLES, _DOUBLES, _DOUBLES, _DOUBLES,
                                          ctypes.c_double)
    return library


# ---------------------------------------------------------------- the model the kernel evaluates


def _pointer(array: np.ndarray):
    return array.ctypes.data_as(_DOUBLES)


def _vector(values, count: int) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(np.asarray(values, dtype=float), (count,)))


@dataclass(frozen=True)
class _Buffers:
    """Arrays shared by the kernel and the callback (the kernel writes the state, DART the rest);
    the mass matrix column-major, as DART returns it (a plain copy)."""

    positions: np.ndarray
    velocities: np.ndarray
    time_s: np.ndarray
    coordinates: np.ndarray
    speeds: np.ndarray
    mass: np.ndarray
    bias: np.ndarray
    external: np.ndarray
    contact: np.ndarray

    @classmethod
    def new(cls) -> "_Buffers":
        sizes = {"positions": 3, "velocities": 3, "time_s": 1, "coordinates": 2, "speeds": 2, "mass": (3, 3),
                 "bias": 3, "external": 3, "contact": 2}
        return cls(**{name: np.zeros(size, order="F") for name, size in sizes.items()})


def _muscle_arrays(tabulated, count: int) -> dict[str, np.ndarray]:
    """The Millard constants and curve tables of :class:`TabulatedMillard`, as the kernel reads them."""
    if tabulated is None:
        return {"curve_cubic": np.zeros(4)}
    muscle, curves = tabulated.muscle, tabulated.curves
    per_muscle = {
        "tendon_slack_mm": muscle.tendon_slack_length_mm, "min_along_tendon_mm": tabulated.min_along_tendon_mm,
        "width_squared_mm2": tabulated.width_squared_mm2, "pennation_min_fiber_mm": tabulated.pennation_min_fiber_mm,
        "min_fiber_mm": tabulated.min_fiber_mm, "fiber_width_mm": tabulated.fiber_width_mm,
        "max_sin_pennation": tabulated.max_sin_pennation, "short_tendon_mm": tabulated.short_tendon_mm,
        "speed_scale_mm_s": tabulated.speed_scale_mm_s, "optimal_fiber_mm": muscle.optimal_fiber_length_mm,
        "minimum_activation": muscle.minimum_activation, "max_isometric_force_n": muscle.max_isometric_force_n,
        "fiber_damping": tabulated.damping,
    }
    arrays = {name: _vector(values, count) for name, values in per_muscle.items()}
    arrays["curve_x_start"] = _vector(curves.x_start, 3 * count)
    arrays["curve_spacing"] = _vector(curves.spacing, 3 * count)
    arrays["curve_cubic"] = np.ascontiguousarray(curves.cubic, dtype=float)
    return arrays


def _extra_forces(port, buffers: _Buffers, m_to_mm: float):
    """The function that writes the external loads' and the bite contact's generalised forces into
    the buffers (DART's skeleton already set), or None when the port has neither."""
    loads, tmj = port.external_loads, port.spec.tmj.two_dof
    if loads is None and tmj.bite_contact is None:
        return None

    def extra() -> None:
        if loads is not None:
            buffers.external[:] = loads.generalized_forces(port.jaw, float(buffers.time_s[0]))
        if tmj.bite_contact is not None:
            buffers.contact[:] = tmj.contact_generalized_force_si(float(buffers.coordinates[0]),
                                                                  float(buffers.coordinates[1]) * m_to_mm)

    return extra


def _dart_callback(port, buffers: _Buffers, changed, errors: list, m_to_mm: float, signals):
    """The kernel's call back into DART: set the skeleton at the buffers' state, copy M (when the
    positions changed) and C + g (and the external loads' and bite contact's forces) into the
    buffers; 0, or 1 on an exception. M(x) depends on the positions only, so reusing it is exact.
    ``changed`` (two ints the kernel writes) says whether the positions and the velocities changed.
    ``signals()`` raises a signal that came during the kernel's call (:mod:`jawport.ground.deferred_signals`)."""
    skeleton, extra = port.skeleton, _extra_forces(port, buffers, m_to_mm)
    positions, velocities, mass, bias = buffers.positions, buffers.velocities, buffers.mass, buffers.bias

    def dart() -> int:
        try:
            signals()
            if not (np.isfinite(positions).all() and np.isfinite(velocities).all()):
                raise SolverError("DART port integration diverged (a non-finite state; DART is not given it)")
            if changed[0]:
                skeleton.setPositions(positions)
                mass[...] = skeleton.getMassMatrix()
            if changed[1]:
                skeleton.setVelocities(velocities)
            bias[...] = skeleton.getCoriolisAndGravityForces()
            if extra is not None:
                extra()
            return 0
        except BaseException as error:  # re-raised by the caller once the kernel returns
            errors.append(error)
            return 1

    return _CALLBACK(dart)


class KernelModel:
    """The kernel's view of one :class:`~jawport.porting.engines.dart_port.DartPort` at constant excitations.

    Holds the arrays the kernel points into (they must outlive it), the callback and the library.
    """

    errors: list[BaseException]  # raised in the DART callback, raised again once the kernel returns

    def __init__(self, port, excitation: np.ndarray, constants, m_to_mm: float):
        self.library, self.port, self.errors, self.buffers = load_kernel(), port, [], _Buffers.new()
        count, most = len(port.muscle_names), self.library.jaw_max_muscles()
        if count > most:
            raise SolverError(f"the C kernel takes at most {most} muscles, the port has {count}")
        geometry, tmj = port.geometry, port.spec.tmj.two_dof
        self.arrays = {"jaw_x": geometry.jaw_x, "jaw_y": geometry.jaw_y, "fixed_x": geometry.fixed_x,
                       "fixed_y": geometry.fixed_y, "span_z_squared": geometry.span_z_squared}
        self.arrays = {name: _vector(values, count) for name, values in self.arrays.items()}
        self.arrays |= _muscle_arrays(port.muscles, count)
        rising, falling, minimum = constants
        self.arrays |= {"activation_time_constant_s": _vector(rising, count),
                        "deactivation_time_constant_s": _vector(falling, count),
                        "activation_minimum": _vector(minimum, count),
                        "excitation": np.array(_vector(excitation, count))}  # its own, set_excitation writes it
        self.changed = (ctypes.c_int * 2)()
        self.evaluated = np.zeros(MECHANICAL + count + 2)  # q, qdot, activations, qddot
        self.deferral = Deferral()
        self.callback = _dart_callback(port, self.buffers, self.changed, self.errors, m_to_mm,
                                       lambda: self.deferral.raise_pending())
        self.kernel = _Kernel(muscles=count, **self._scalars(port, tmj, m_to_mm),
                              knots=port.muscles.curves.knots if port.muscles is not None else 0,
                              dart=self.callback, changed=ctypes.cast(self.changed, ctypes.POINTER(ctypes.c_int)),
                              **{name: _pointer(a) for name, a in self.arrays.items()},
                              **{name: _pointer(getattr(self.buffers, name)) for name in _Buffers.__annotations__})
        views = (self.evaluated, self.evaluated[2:], self.evaluated[MECHANICAL:], self.evaluated[-2:])
        self._evaluate = functools.partial(self.library.jaw_accelerations, ctypes.byref(self.kernel),
                                           *map(_pointer, views))

    @classmethod
    def of(cls, port, excitation, constants, m_to_mm: float) -> "KernelModel":
        return cls(port, excitation, constants, m_to_mm)

    @staticmethod
    def _scalars(port, tmj, m_to_mm: float) -> dict[str, float]:
        planar, geometry, damping = port.planar, port.geometry, tmj.jaw_damping
        opening, protrusion = tmj.opening_law, tmj.protrusion_law
        return {"path_a": planar.a, "path_b": planar.b, "path_c": planar.c, "path_length_mm": planar.length_mm,
                "m_to_mm": m_to_mm, "damping_x": geometry.damping_x, "damping_y": geometry.damping_y,
                "damping_translational": damping.translational_n_s_per_m,
                "damping_rotational": damping.rotational_n_m_s_per_rad,
                "opening_lower": opening.lower, "opening_upper": opening.upper,
                "opening_stiffness": opening.stiffness, "opening_damping": opening.damping,
                "protrusion_lower": protrusion.lower, "protrusion_upper": protrusion.upper,
                "protrusion_stiffness": protrusion.stiffness, "protrusion_damping": protrusion.damping}

    def call(self, function, *args) -> None:
        """``function(*args)``, a call into the kernel, with signals held back from the callback; then
        :meth:`check` its status."""
        with signals_deferred() as self.deferral:
            status = function(*args)
        self.check(status)

    def check(self, status: int) -> None:
        """Raise what the callback raised, or a SolverError for another failure of the kernel."""
        if status == 0:
            return
        if self.errors:
            raise self.errors.pop()
        raise SolverError(f"the DART port's C kernel failed (status {status})")

    def accelerations(self, q, qdot, activations, time_s: float = 0.0) -> np.ndarray:
        """qddot of the reduced dynamics, as :meth:`DartPort.accelerations` computes it."""
        state = self.evaluated
        state[:2], state[2:MECHANICAL], state[MECHANICAL:-2] = q, qdot, activations
        self.call(self._evaluate, float(time_s))
        return state[-2:].copy()

    def set_excitation(self, excitation) -> None:
        """The excitations of the steps that follow (a controls file's, step by step)."""
        self.arrays["excitation"][:] = excitation

    def ros2_stepper(self, step_s: float, gamma: float, settled_rate: float, deltas, refresh_steps: int,
                     stop_substeps: int = 0, stop_growth: float = 0.0):
        return KernelStepper(self, step_s, gamma, settled_rate, deltas, refresh_steps, stop_substeps, stop_growth)


class KernelStepper:
    """ROS2 at a fixed step in the kernel; its step count and W^-1 persist across calls."""

    def __init__(self, model: KernelModel, step_s: float, gamma: float, settled_rate: float, deltas,
                 refresh_steps: int, stop_substeps: int = 0, stop_growth: float = 0.0):
        self.model = model
        size = MECHANICAL + len(model.port.muscle_names)
        self.cache = np.zeros(2 * size + 3)  # a step's end: state, derivative, stops' forces, time
        self.stepper = _Stepper(step_s=step_s, gamma=gamma, settled_rate=settled_rate,
                                deltas=(ctypes.c_double * MECHANICAL)(*deltas), refresh_steps=refresh_steps, steps=0,
                                stop_substeps=stop_substeps, stop_growth=stop_growth, cache=_pointer(self.cache),
                                cached=0)
        self.state = np.zeros(size)
        self._call = functools.partial(model.library.jaw_ros2_steps, ctypes.byref(model.kernel),
                                       ctypes.byref(self.stepper), _pointer(self.state))

    def advance(self, state: np.ndarray, count: int, start_s: float) -> np.ndarray:
        """The state after ``count`` steps (a new array), step i at time ``start_s + i * step_s``."""
        self.state[:] = state
        self.model.call(self._call, count, start_s)
        return self.state.copy()

    def __call__(self, state: np.ndarray, time_s: float = 0.0) -> np.ndarray:
        return self.advance(state, 1, time_s)
