"""The model interface: a device with its own states, defined in one module outside polhode.

A device (a nutation damper, a flexible appendage, an environment torque...) is a subclass of
:class:`Model`, a frozen dataclass that holds its parameters and checks them, and two
numba-compilable functions that state its physics. polhode compiles them to one C callback per
device class and calls it from the right-hand side of every integrator (RK4, DOP853, the batch
engines), from the on-the-fly reductions and from :func:`polhode.stability.linearize`; the
device's states are integrated with the body's, in ``y[layout.device_states]``
(:class:`polhode.core.layout.StateLayout`), and appear in ``Trajectory.device_states``.

The device eliminates its own accelerations, the way the built-in wheels and fuel ball do
(:mod:`polhode.models.equations`). With ``x`` its states, ``p`` its parameters, ``w`` the body
rate omega_BN_B (rad/s), the body's equation of motion is (B components, slide 9)::

    (A - sum_d A_d) w' = M - w x H_builtin + sum_d b_d

where ``A`` is the built-in effective mass matrix (kg m^2) and, for each device d,

* ``h_d(x, w)`` its angular momentum about the centre of mass (N m s), so that
  ``H_B = H_builtin + sum_d h_d``;
* ``E_d(x, w)`` its energy (J): kinetic, plus the potential energy of its springs, so that
  ``T + sum_d E_d`` obeys the energy balance ``W_motor + W_ext - E_diss``;
* ``A_d(x)`` (symmetric, kg m^2) and ``b_d(t, x, w)`` (N m) from writing the time derivative of
  ``h_d`` as ``(d h_d / dt)_B = -A_d w' + g_d`` (its accelerations solved in terms of ``w'``):
  ``b_d = -(w x h_d) - g_d``, plus any external torque the device applies;
* once ``w'`` is known, its state derivatives ``x'`` and its motor, external and dissipated
  powers (W), accumulated into the energy budget.

The two functions (plain Python that numba compiles in nopython mode; ``p`` holds the values of
:meth:`Model.parameter_values`, ``x`` the device's own states)::

    forces(t, x, p, w, out)       out[0:3] = h_d, out[3] = E_d,
                                  out[4:10] = A_d as (xx, yy, zz, xy, xz, yz),
                                  out[10:13] = b_d
    rates(t, x, p, w, wd, dx, power)
                                  dx[:] = x', power[0:3] = (motor, external, dissipated)

``h_d`` and ``E_d`` must depend on the state only (not on t). A device that has vectors in body
axes implements :meth:`Model.rotated`; polhode integrates a spacecraft with devices in its
body axes (the principal-axes change of variables of the RK4 fast path is not applied, so
``rotated`` is used only by analyses that change axes).

``docs/design.md`` ("Adding a model") walks through a spring-mass damper written this way;
:mod:`polhode.models.spring_mass_damper` is that model, in one file (its checks:
``tests/test_model_interface.py``); :mod:`polhode.models.pendulum_damper` another.
"""
from __future__ import annotations

from dataclasses import MISSING, dataclass, fields
from typing import Any, ClassVar

import numpy as np
from numba import carray, cfunc, njit, types

from .. import _validate as V
from ..core.layout import block  # noqa: F401  (part of the interface: slots by name)

#: Phases of a device's compiled entry ``entry(phase, t, x, p, w, out)``.
FORCES = 0
RATES = 1
#: Numbers a device writes in the FORCES phase: h (3), E (1), A_d (6), b_d (3).
N_FORCES = 13
OUT_MOMENTUM, OUT_ENERGY, OUT_MASS, OUT_REACTION = 0, 3, 4, 10

#: The C signature of a device's compiled entry: ``void(phase, t, x*, p*, w*, out*)``. In the
#: FORCES phase ``w`` points at the body rate (3) and ``out`` at :data:`N_FORCES` numbers; in
#: the RATES phase ``w`` at the body rate and its derivative (6) and ``out`` at the state
#: derivatives (n) followed by the three powers.
SIGNATURE = types.void(types.int64, types.float64, types.CPointer(types.float64),
                       types.CPointer(types.float64), types.CPointer(types.float64),
                       types.CPointer(types.float64))


@cfunc(SIGNATURE, cache=True)
def no_device(phase, t, x, p, w, out):
    """Placeholder in the tuple of device entries of a model that has none."""


def check_scalars(model, prefix, **rules):
    """In a device's ``__post_init__``: check and store its scalar fields, each error naming
    ``prefix.field``. ``rules`` maps a field to ``"positive"``, ``"nonnegative"``, ``"finite"``
    or ``"positive or None"`` (an optional field)."""
    for name, rule in rules.items():
        value = getattr(model, name)
        if rule == "positive or None":
            if value is None:
                continue
            rule = "positive"
        kw = {rule: True} if rule in ("positive", "nonnegative") else {}
        object.__setattr__(model, name, V.scalar(value, f"{prefix}.{name}", **kw))


def reduced_mass(mass, spacecraft_mass=None):
    """``m M / (m + M)`` (kg): the mass of a point on a hub of mass M as seen in the motion about
    the system's centre of mass (the two-body reduction); ``m`` without M (a heavy hub)."""
    if spacecraft_mass is None:
        return mass
    return mass * spacecraft_mass / (mass + spacecraft_mass)


class PointMass:
    """Mixin of a device whose moving part translates with respect to the hub: its fields
    ``mass`` (kg) and ``spacecraft_mass`` (kg or None) give :attr:`reduced_mass`."""

    @property
    def reduced_mass(self) -> float:
        """``mu = m M / (m + M)`` (kg), or ``m`` without ``spacecraft_mass``."""
        return reduced_mass(self.mass, self.spacecraft_mass)  # type: ignore[attr-defined]


@dataclass(frozen=True)
class Model:
    """Base class of a device defined with the model interface (module docstring).

    A subclass declares ``states`` (the names of its states, one float each) and
    ``parameter_size`` (its parameter slots by name with :func:`block`, e.g. ``AXIS, MASS,
    SIZE = block(axis=3, mass=1)``), and defines ``forces`` and ``rates`` as static methods
    that numba can compile; its instances give :meth:`parameter_values` and
    :meth:`initial_state` and check their fields in ``__post_init__`` (errors name the field).
    """

    states: ClassVar[tuple[str, ...]] = ()
    parameter_size: ClassVar[int] = 0
    #: Its array of tables in scenario files, ``[[spacecraft.<file_table>]]`` (any number of
    #: devices), or None (API only). Its error messages name fields as ``<file_table minus the
    #: final s>.field`` (``pendulum_damper.length``), so that a file's error names the key path.
    file_table: ClassVar[str | None] = None
    #: How a file's values are read, field -> ``"number"``, ``"vector"`` (3 numbers),
    #: ``"angle"`` (rad or with a unit), ``"rate"`` (rad/s or with a unit) or ``"inertia"``
    #: (3 moments or a 3x3 tensor); the dataclass fields without a default are required.
    file_fields: ClassVar[dict[str, str]] = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if cls.__dict__.get("file_table"):
            _FILE_DEVICES[cls.file_table] = cls

    @classmethod
    def required_fields(cls) -> tuple[str, ...]:
        """The fields without a default (what a file must give)."""
        return tuple(f.name for f in fields(cls)
                     if f.default is MISSING and f.default_factory is MISSING)

    def parameter_values(self) -> np.ndarray:
        """The ``parameter_size`` numbers that ``forces`` and ``rates`` read as ``p``."""
        raise NotImplementedError(f"{type(self).__name__}.parameter_values")

    def initial_state(self) -> np.ndarray:
        """The device's states at t = 0, in the order of ``states``."""
        raise NotImplementedError(f"{type(self).__name__}.initial_state")

    def rotated(self, R) -> Model:
        """The same device described in other body axes, ``v' = R v`` (3x3)."""
        raise NotImplementedError(f"{type(self).__name__}.rotated: this device cannot be "
                                  "described in other body axes")

    @staticmethod
    def forces(t, x, p, w, out):
        raise NotImplementedError

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        raise NotImplementedError

    # ----- the compiled form (polhode's side of the interface) --------------------------------
    @classmethod
    def compiled(cls) -> CompiledDevice:
        """The device class compiled: its C entry and the jitted ``forces`` (cached per class)."""
        found = _COMPILED.get(cls)
        if found is None:
            found = _COMPILED[cls] = _compile(cls)
        return found

    def momentum_energy(self, omega, x):
        """Its share of ``H_B`` (n, 3; N m s) and of the energy (n,; J) at sampled body rates
        ``omega`` (n, 3) and states ``x`` (n, len(states)), from its own ``forces``."""
        forces = self.compiled().forces
        p = np.ascontiguousarray(self.parameter_values(), dtype=float)
        x = np.ascontiguousarray(x, dtype=float)
        omega = np.ascontiguousarray(omega, dtype=float)
        out = np.zeros((len(x), N_FORCES))
        for k in range(len(x)):
            forces(0.0, x[k], p, omega[k], out[k])
        return out[:, OUT_MOMENTUM:OUT_MOMENTUM + 3], out[:, OUT_ENERGY]

    def locked_inertia(self) -> np.ndarray:
        """Its share of the vehicle's inertia held at its initial state, as if welded to the
        body: ``d h_d / d w`` (3x3 kg m^2; ``h_d`` is linear in the body rate)."""
        return momentum_derivative(self, np.asarray(self.initial_state(), dtype=float))

    def evaluate_rates(self, x, w, wd) -> tuple[np.ndarray, np.ndarray]:
        """The RATES phase at the state ``x``, body rate ``w`` and its derivative ``wd``:
        ``(x', powers)``, the powers (W) being (motor, external, dissipated)."""
        dx, power = np.zeros(len(type(self).states)), np.zeros(3)
        self.compiled().rates(0.0, np.ascontiguousarray(x, dtype=float),
                              np.ascontiguousarray(self.parameter_values(), dtype=float),
                              np.ascontiguousarray(w, dtype=float),
                              np.ascontiguousarray(wd, dtype=float), dx, power)
        return dx, power

    def evaluate(self, x, w) -> np.ndarray:
        """The FORCES-phase numbers (:data:`N_FORCES`) at the state ``x`` and body rate ``w``."""
        out = np.zeros(N_FORCES)
        self.compiled().forces(0.0, np.ascontiguousarray(x, dtype=float),
                               np.ascontiguousarray(self.parameter_values(), dtype=float),
                               np.ascontiguousarray(w, dtype=float), out)
        return out


def momentum_derivative(dev, x):
    """``d h_d / d w`` (3x3) of ``dev`` at its state ``x`` (``h_d`` is linear in ``w``)."""
    h, _ = dev.momentum_energy(np.vstack([np.zeros(3), np.eye(3)]), np.tile(x, (4, 1)))
    return (h[1:] - h[0]).T


@dataclass(frozen=True)
class CompiledDevice:
    """A device class compiled: ``entry`` (a numba ``cfunc`` of :data:`SIGNATURE`), ``forces``
    and ``rates`` (the jitted Python functions, for evaluations off the hot path)."""

    entry: Any
    forces: Any
    rates: Any
    n_states: int
    n_params: int


_COMPILED: dict = {}
_FILE_DEVICES: dict = {}


def file_devices() -> dict:
    """The device classes that scenario files can hold: ``{file_table: class}``, in the order
    their modules were imported (:mod:`polhode.models` imports them all)."""
    return dict(_FILE_DEVICES)


def _compile(cls):
    from numba.core import config

    if config.DISABLE_JIT:
        raise ValueError(f"{cls.__name__}: devices of the model interface run as compiled C "
                         "callbacks; unset NUMBA_DISABLE_JIT to use them")
    if not (isinstance(cls.states, tuple) and all(isinstance(s, str) for s in cls.states)):
        raise ValueError(f"{cls.__name__}.states: expected a tuple of state names")
    if not (isinstance(cls.parameter_size, int) and cls.parameter_size >= 0):
        raise ValueError(f"{cls.__name__}.parameter_size: expected an integer >= 0")
    opts = dict(fastmath=False, error_model="numpy", nogil=True)
    forces = njit(**opts)(cls.forces)
    rates = njit(**opts)(cls.rates)
    nx = len(cls.states)
    npar = max(cls.parameter_size, 1)

    def entry(phase, t, xp, pp, wp, outp):
        x = carray(xp, (max(nx, 1),))[:nx]
        p = carray(pp, (npar,))
        if phase == FORCES:
            forces(t, x, p, carray(wp, (3,)), carray(outp, (N_FORCES,)))
        else:
            w = carray(wp, (6,))
            out = carray(outp, (nx + 3,))
            rates(t, x, p, w[:3], w[3:], out[:nx], out[nx:])

    try:
        compiled = cfunc(SIGNATURE, **opts)(entry)
    except Exception as exc:  # numba raises many error types; report its reason
        reason = next((ln for ln in str(exc).strip().splitlines() if ln.strip()),
                      type(exc).__name__)
        raise ValueError(f"{cls.__name__}: numba cannot compile forces/rates: {reason}") from None
    return CompiledDevice(compiled, forces, rates, nx, cls.parameter_size)
