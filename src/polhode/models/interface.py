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

``h_d`` and ``E_d`` must depend on the state only (not on t).

**Translating devices** (``translating = True``: a point mass, a pendulum bob, a slosh mass, a
hinged panel: a part whose centre of mass moves relative to the hub) describe their motion
about the hub's centre of mass with the reduced mass ``mu = m M_hub / (m + M_hub)`` (exact for
one device alone on the hub) and give a third function, so that polhode can couple several of
them exactly through the moving centre of mass of the whole vehicle
(:mod:`polhode.models.coupling`, where the equations are derived)::

    coupling(t, x, p, w, out)     out[0:3] = rho, out[3:6] = u,
                                  out[6:9] = c, out[9:18] = K (row-major),
                                  out[18:24] = C as (xx, yy, zz, xy, xz, yz),
                                  out[24:27] = pi, out[27:27 + 3 n] = D (n x 3, row-major)

with ``rho`` the position of its moving centre of mass from the hub's centre of mass (m),
``u = rho' + w x rho`` its velocity relative to the hub's centre of mass in N (m/s), and its
inertial acceleration relative to that point, ``a = rho'' + w' x rho + 2 w x rho' + w x (w x
rho)``, as its own equations give it under an extra force ``phi`` (N) applied at that point:
``a = c + K w' + C phi`` (``c`` in m/s^2, ``K`` in m, ``C`` symmetric in 1/kg); its state
derivatives change by ``D phi`` and the motor power by ``pi . phi`` (W; ``pi`` in m/s). The
same force changes the body's equation by ``K^T phi`` (the reciprocity of a symmetric mass
matrix, :mod:`polhode.models.coupling`). :func:`coupling_point` and
:func:`coupling_coordinate` write these numbers for a point moved by coordinates of its own.
Its :meth:`Model.translating_masses` gives ``(m, M_hub)``. ``coupling`` is called only when
two or more translating devices share a hub of finite mass; with one, or with a heavy hub
(``spacecraft_mass=None``), the reduced-mass equations above are exact and polhode runs them
alone.

A device that has vectors in body axes implements :meth:`Model.rotated`; polhode integrates a
spacecraft with devices in its body axes (the principal-axes change of variables of the RK4 fast
path is not applied, so ``rotated`` is used only by analyses that change axes).

``docs/design.md`` ("Adding a model") walks through a spring-mass damper written this way;
:mod:`polhode.models.spring_mass_damper` is that model, in one file (its checks:
``tests/test_model_interface.py``); :mod:`polhode.models.pendulum_damper` another.
"""
from __future__ import annotations

import hashlib
import math
import os
from dataclasses import MISSING, dataclass, fields
from typing import Any, ClassVar

import numpy as np
from numba import carray, cfunc, njit, types

from .. import _kernel_cache as KC
from .. import _validate as V
from .._jit import kernel
from ..core.layout import block  # part of the interface: slots by name
from .time_scales import TimeScales, device_modes

#: Phases of a device's compiled entry ``entry(phase, t, x, p, w, out)``.
FORCES = 0
RATES = 1
COUPLING = 2
#: Numbers a device writes in the FORCES phase: h (3), E (1), A_d (6), b_d (3).
N_FORCES = 13
OUT_MOMENTUM, OUT_ENERGY, OUT_MASS, OUT_REACTION = 0, 3, 4, 10
#: Numbers a translating device writes in the COUPLING phase before its ``D`` (3 per state):
#: rho (3), u (3), c (3), K (9), C (6), pi (3).
CP_POSITION, CP_VELOCITY, CP_ACCELERATION, CP_K, CP_COMPLIANCE, CP_POWER, N_COUPLING = block(
    position=3, velocity=3, acceleration=3, k=9, compliance=6, power=3)
#: where ``D`` starts (n rows of 3, one per state)
CP_STATES_D = N_COUPLING

#: The C signature of a device's compiled entry: ``void(phase, t, x*, p*, w*, out*)``. In the
#: FORCES phase ``w`` points at the body rate (3) and ``out`` at :data:`N_FORCES` numbers; in
#: the RATES phase ``w`` at the body rate and its derivative (6) and ``out`` at the state
#: derivatives (n) followed by the three powers; in the COUPLING phase (translating devices
#: only) ``w`` at the body rate (3) and ``out`` at :data:`N_COUPLING` + 3 n numbers.
SIGNATURE = types.void(types.int64, types.float64, types.CPointer(types.float64),
                       types.CPointer(types.float64), types.CPointer(types.float64),
                       types.CPointer(types.float64))


@cfunc(SIGNATURE, cache=True)
def no_device(phase, t, x, p, w, out):
    """Placeholder in the tuple of device entries of a model that has none."""


def check_scalars(model, prefix, **rules):
    """In a device's ``__post_init__``: check and store its scalar fields, each error naming
    ``prefix.field``. ``rules`` maps a field to ``"positive"``, ``"nonnegative"``, ``"finite"``
    or ``"positive or None"`` (an optional field): the scalar rules of
    :func:`polhode.validate.check_fields`, which it calls."""
    V.check_fields(model, prefix, **rules)


def damping_from_ratio(device, name, inertia):
    """Set ``device.damping`` from its ``damping_ratio`` (when given): ``c = 2 zeta sqrt(k J)``
    for a spring ``k`` on an oscillator of inertia ``J`` (kg or kg m^2: the reduced mass of a
    spring-mass damper, ``mu L^2`` of a pendulum), the ratio of ``c`` to its critical value
    (Den Hartog, *Mechanical Vibrations*, 1956, ch. 2). The spring's own frequency: the spin
    adds a centrifugal stiffness that the ratio does not count. The ratio becomes ``damping``
    (``damping_ratio`` is then None, so that copies and ``dataclasses.replace`` work on
    ``damping``). Refuses a ratio beside a nonzero ``damping``, a negative or non-finite ratio,
    and a ratio without a spring."""
    if getattr(device, "damping_ratio", None) is None:
        return
    _set_damping(device, _ratio_damping(device, name, device.stiffness, inertia))


def damping_from_frequency(device, name, inertia, frequency):
    """:func:`damping_from_ratio` for an oscillator whose stiffness is not a spring of its own (a
    slosh pendulum's is centrifugal): its stiffness is ``k = J w_n^2`` (N m/rad) from its
    generalized inertia ``inertia`` J (kg m^2) and undamped natural frequency ``w_n`` (rad/s),
    so ``c = 2 zeta sqrt(k J) = 2 zeta J w_n`` (N m s/rad). ``frequency()`` gives ``w_n``; it
    is called only when a ratio is given, and raises naming the field that is missing. Refuses
    (naming ``name.damping_ratio``) a frequency that is not > 0, and what
    :func:`damping_from_ratio` refuses."""
    if getattr(device, "damping_ratio", None) is None:
        return
    wn = float(frequency())
    if not (math.isfinite(wn) and wn > 0.0):
        raise ValueError(f"{name}.damping_ratio: the oscillator has no natural frequency to be "
                         f"a ratio of (w_n = {wn:g} rad/s); give damping instead")
    _set_damping(device, _ratio_damping(device, name, inertia * wn * wn, inertia))


def _ratio_damping(device, name, stiffness, inertia):
    """``c = 2 zeta sqrt(k J)`` of ``device.damping_ratio`` zeta on the stiffness ``k`` and the
    inertia ``J``, after the checks of :func:`damping_from_ratio` (errors naming ``name``)."""
    zeta = float(device.damping_ratio)
    if not (math.isfinite(zeta) and zeta >= 0.0):
        raise ValueError(f"{name}.damping_ratio: must be a finite number >= 0, got {zeta!r}")
    if device.damping != 0.0:
        raise ValueError(f"{name}.damping_ratio: give damping or damping_ratio, not both "
                         f"(damping = {device.damping:g})")
    if not stiffness > 0.0:
        raise ValueError(f"{name}.damping_ratio: needs a spring (stiffness > 0) to be a ratio "
                         "of; give damping instead")
    return 2.0 * zeta * math.sqrt(stiffness * inertia)


def _set_damping(device, damping):
    object.__setattr__(device, "damping", damping)
    object.__setattr__(device, "damping_ratio", None)    # now in damping (copies, replace)


def reduced_mass(mass, spacecraft_mass=None):
    """``m M / (m + M)`` (kg): the mass of a point on a hub of mass M as seen in the motion about
    the system's centre of mass (the two-body reduction); ``m`` without M (a heavy hub). With
    several translating devices on one hub this is the device's own share of the kinetic
    energy's mass matrix; :mod:`polhode.models.coupling` adds the rest."""
    if spacecraft_mass is None:
        return mass
    return mass * spacecraft_mass / (mass + spacecraft_mass)


class PointMass:
    """Mixin of a device whose moving part translates with respect to the hub: its fields
    ``mass`` (kg) and ``spacecraft_mass`` (the hub's mass, kg, or None) give
    :attr:`reduced_mass` and :meth:`translating_masses`; the device implements ``coupling``
    (module docstring)."""

    translating: ClassVar[bool] = True

    @property
    def reduced_mass(self) -> float:
        """``mu = m M / (m + M)`` (kg), or ``m`` without ``spacecraft_mass``."""
        return reduced_mass(self.mass, self.spacecraft_mass)  # type: ignore[attr-defined]

    def translating_masses(self) -> tuple[float, float | None]:
        """``(m, M_hub)`` (kg): the moving mass and the hub's mass (None: a heavy hub)."""
        return self.mass, self.spacecraft_mass  # type: ignore[attr-defined]


@kernel
def coupling_point(out, r1, r2, r3, u1, u2, u3, c1, c2, c3):
    """In a device's ``coupling``: write ``rho`` (m), ``u`` (m/s) and ``c`` (m/s^2) and the
    share of a point carried by the body, ``K = [rho x]^T`` (``w' x rho``; m), ``C = 0`` and
    ``pi = 0``. Each coordinate that moves the point then adds its share
    (:func:`coupling_coordinate`); ``D`` is the device's to write."""
    out[CP_POSITION], out[CP_POSITION + 1], out[CP_POSITION + 2] = r1, r2, r3
    out[CP_VELOCITY], out[CP_VELOCITY + 1], out[CP_VELOCITY + 2] = u1, u2, u3
    out[CP_ACCELERATION], out[CP_ACCELERATION + 1], out[CP_ACCELERATION + 2] = c1, c2, c3
    k = CP_K        # w' x rho = K w': K = [[0, r3, -r2], [-r3, 0, r1], [r2, -r1, 0]]
    out[k], out[k + 1], out[k + 2] = 0.0, r3, -r2
    out[k + 3], out[k + 4], out[k + 5] = -r3, 0.0, r1
    out[k + 6], out[k + 7], out[k + 8] = r2, -r1, 0.0
    for j in range(6):
        out[CP_COMPLIANCE + j] = 0.0
    out[CP_POWER], out[CP_POWER + 1], out[CP_POWER + 2] = 0.0, 0.0, 0.0


@kernel
def coupling_coordinate(out, t1, t2, t3, m1, m2, m3, J):
    """In a device's ``coupling``: the share of one coordinate ``q`` that moves the point,
    ``rho' = t q' + ...``, whose own equation is ``J q'' + m . w' = Q + t . phi`` (``t`` in m per
    unit of q, ``m`` the coupling of ``q'`` into the device's momentum, ``J`` its generalized
    inertia; the coordinates of one device orthogonal in this sense): ``K -= t m^T / J`` and
    ``C += t t^T / J`` (module docstring; the device adds ``t / J`` to its row of ``D``)."""
    k = CP_K
    ti = (t1, t2, t3)
    mi = (m1, m2, m3)
    for r in range(3):
        for s in range(3):
            out[k + 3 * r + s] -= ti[r] * mi[s] / J
    o = CP_COMPLIANCE
    out[o] += t1 * t1 / J
    out[o + 1] += t2 * t2 / J
    out[o + 2] += t3 * t3 / J
    out[o + 3] += t1 * t2 / J
    out[o + 4] += t1 * t3 / J
    out[o + 5] += t2 * t3 / J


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
    #: True for a device whose moving part translates relative to the hub (its centre of mass
    #: moves): it gives ``coupling`` and :meth:`translating_masses` (module docstring).
    translating: ClassVar[bool] = False

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if cls.__dict__.get("file_table"):
            _register(cls)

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

    def translating_masses(self) -> tuple[float, float | None]:
        """A translating device's ``(m, M_hub)`` (kg): its moving mass and the hub's mass, the
        ``M`` of its reduced mass (None: a heavy hub)."""
        raise NotImplementedError(f"{type(self).__name__}.translating_masses")

    @staticmethod
    def forces(t, x, p, w, out):
        raise NotImplementedError

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        raise NotImplementedError

    @staticmethod
    def coupling(t, x, p, w, out):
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

    def evaluate_coupling(self, x, w) -> np.ndarray:
        """The COUPLING-phase numbers (:data:`N_COUPLING` + 3 n) of a translating device at the
        state ``x`` and body rate ``w``."""
        out = np.zeros(N_COUPLING + 3 * len(type(self).states))
        self.compiled().coupling(0.0, np.ascontiguousarray(x, dtype=float),
                                 np.ascontiguousarray(self.parameter_values(), dtype=float),
                                 np.ascontiguousarray(w, dtype=float), out)
        return out

    def evaluate(self, x, w) -> np.ndarray:
        """The FORCES-phase numbers (:data:`N_FORCES`) at the state ``x`` and body rate ``w``."""
        out = np.zeros(N_FORCES)
        self.compiled().forces(0.0, np.ascontiguousarray(x, dtype=float),
                               np.ascontiguousarray(self.parameter_values(), dtype=float),
                               np.ascontiguousarray(w, dtype=float), out)
        return out

    def time_scales(self, omega, hub_inertia):
        """Its time scales (:class:`polhode.models.time_scales.TimeScales`): the modes of its
        own motion at its initial state on a hub turning at ``omega`` (rad/s; ``hub_inertia``
        3x3 kg m^2), from its compiled ``rates`` (:func:`polhode.models.time_scales.device_modes`),
        and the rate of the fastest (rad/s). A device may override this with a closed form."""
        modes = device_modes(self, omega, hub_inertia)
        return TimeScales(max((abs(m) for m in modes), default=0.0), modes)


def momentum_derivative(dev, x):
    """``d h_d / d w`` (3x3) of ``dev`` at its state ``x`` (``h_d`` is linear in ``w``)."""
    h, _ = dev.momentum_energy(np.vstack([np.zeros(3), np.eye(3)]), np.tile(x, (4, 1)))
    return (h[1:] - h[0]).T


@dataclass(frozen=True)
class CompiledDevice:
    """A device class compiled: ``entry`` (a numba ``cfunc`` of :data:`SIGNATURE`), ``forces``,
    ``rates`` and, for a translating device, ``coupling`` (the jitted Python functions, for
    evaluations off the hot path; ``coupling`` None otherwise)."""

    entry: Any
    forces: Any
    rates: Any
    n_states: int
    n_params: int
    coupling: Any = None

    @property
    def n_coupling(self) -> int:
        """The numbers its COUPLING phase writes (0 for a device that does not translate)."""
        return 0 if self.coupling is None else N_COUPLING + 3 * self.n_states


_COMPILED: dict = {}
_FILE_DEVICES: dict = {}
_JITTED: dict = {}          # a device's Python function -> its numba dispatcher

#: The entry-point group through which an installed package offers its devices to scenario
#: files: ``<file_table> = "<module>:<class>"``, in its ``pyproject.toml`` under
#: ``[project.entry-points."polhode.devices"]``. A file that names the table imports the module
#: then (:func:`file_device`); nothing is imported before.
ENTRY_POINT_GROUP = "polhode.devices"


def _register(cls):
    """Record a class that declares a ``file_table`` (``Model.__init_subclass__``, when the
    class is defined). A class of the same module and name replaces the one before (a module
    reloaded); another class is refused for a table already taken, which would otherwise
    depend on which module was imported last."""
    table = cls.__dict__["file_table"]
    if not isinstance(table, str) or not table.isidentifier():
        raise ValueError(f"{cls.__name__}.file_table: expected a TOML key (letters, digits and "
                         f"'_', not starting with a digit), got {table!r}")
    old = _FILE_DEVICES.get(table)
    if old is not None and (old.__module__, old.__qualname__) != (cls.__module__,
                                                                  cls.__qualname__):
        raise ValueError(f"{cls.__name__}.file_table: {table!r} is already the table of "
                         f"{old.__module__}.{old.__qualname__}")
    _FILE_DEVICES[table] = cls


def file_devices() -> dict:
    """The device classes that scenario files can hold among those imported so far:
    ``{file_table: class}``, in the order they were defined (:mod:`polhode.models` imports the
    built-in ones). :func:`file_device` finds the others."""
    return dict(_FILE_DEVICES)


def advertised_devices() -> dict:
    """``{file_table: "module:class"}`` of the devices that installed packages offer through
    :data:`ENTRY_POINT_GROUP` (read from their metadata; nothing is imported)."""
    from importlib.metadata import entry_points

    return {ep.name: ep.value for ep in entry_points(group=ENTRY_POINT_GROUP)}


def file_device(table: str):
    """The device class whose scenario-file table is ``table``, or None when no device has it.

    A class already defined is found at once, whatever the order of imports; else the entry
    points of :data:`ENTRY_POINT_GROUP` are searched (each time: a package installed while
    polhode runs is seen) and the one named ``table`` is loaded, importing its module. Raises
    ``ValueError`` naming the table when two packages offer it, when the entry point cannot be
    loaded (its exception's type and message) or when it does not give that table's class."""
    cls = _FILE_DEVICES.get(table)
    if cls is not None:
        return cls
    from importlib.metadata import entry_points

    found = [ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name == table]
    if not found:
        return None
    where = [f"{ep.value!r} ({ep.dist.name if ep.dist else 'unknown package'})" for ep in found]
    if len(found) > 1:
        raise ValueError(f"{table}: offered by {len(found)} installed packages "
                         f"({', '.join(where)}, entry-point group {ENTRY_POINT_GROUP!r}); "
                         "uninstall all but one")
    try:
        obj = found[0].load()
    except Exception as exc:  # any error of the package's import: report it, with its type
        raise ValueError(f"{table}: the entry point {where[0]} of group "
                         f"{ENTRY_POINT_GROUP!r} cannot be loaded: {type(exc).__name__}: "
                         f"{exc}") from exc
    cls = _FILE_DEVICES.get(table)       # the import defined the class, which registered it
    if cls is None or (isinstance(obj, type) and obj is not cls):
        what = (f"class {obj.__qualname__} with file_table = {obj.__dict__.get('file_table')!r}"
                if isinstance(obj, type) else repr(obj))
        raise ValueError(f"{table}: the entry point {where[0]} of group "
                         f"{ENTRY_POINT_GROUP!r} gives {what}, not a subclass of "
                         f"polhode.models.interface.Model with file_table = {table!r}")
    return cls


#: The C entry of a device class, generated with its sizes written in (no closure, so numba
#: can cache it on disk; :func:`_compile`). A function of its own name: two devices' entries
#: loaded in one process must not share a symbol.
_ENTRY = '''\
# the C entry of {owner}, generated by polhode.models.interface (device key {key})
def {name}(phase, t, xp, pp, wp, outp):
    x = carray(xp, ({nx1},))[:{nx}]
    p = carray(pp, ({npar},))
    if phase == {forces_phase}:
        forces(t, x, p, carray(wp, (3,)), carray(outp, ({n_forces},)))
{coupling}    else:
        w = carray(wp, (6,))
        out = carray(outp, ({nx3},))
        rates(t, x, p, w[:3], w[3:], out[:{nx}], out[{nx}:])
'''
_ENTRY_COUPLING = '''\
    elif phase == {phase}:
        coupling(t, x, p, carray(wp, (3,)), carray(outp, ({ncp},)))
'''


def _jitted(func, key, opts):
    """``func`` compiled by numba once per process, cached on disk under its device ``key``
    where it has one (:func:`polhode._kernel_cache.function_key`)."""
    found = _JITTED.get(func)
    if found is None:
        found = _JITTED[func] = njit(**opts)(func)
        if key is not None:
            KC.attach_device(found, key)
    return found


def _compile(cls):
    """The class compiled (:class:`CompiledDevice`). Its functions are jitted with polhode's
    options (:mod:`polhode._jit`) and its entry generated as source (:data:`_ENTRY`); all are
    cached on disk under the key of their sources (:func:`polhode._kernel_cache.function_key`),
    so that a second process loads them instead of compiling (1-5 s per class): a closure
    or code without a source file is compiled in each process."""
    from numba.core import config, sigutils
    from numba.core.ccallback import CFunc

    # (ignore: numba.config sets its options at import, by name, unseen by mypy)
    if config.DISABLE_JIT:  # type: ignore[attr-defined]
        raise ValueError(f"{cls.__name__}: devices of the model interface run as compiled C "
                         "callbacks; unset NUMBA_DISABLE_JIT to use them")
    if not (isinstance(cls.states, tuple) and all(isinstance(s, str) for s in cls.states)):
        raise ValueError(f"{cls.__name__}.states: expected a tuple of state names")
    if not (isinstance(cls.parameter_size, int) and cls.parameter_size >= 0):
        raise ValueError(f"{cls.__name__}.parameter_size: expected an integer >= 0")
    if not isinstance(cls.translating, bool):
        raise ValueError(f"{cls.__name__}.translating: expected True or False")
    opts = dict(fastmath=False, error_model="numpy", nogil=True)
    names = ("forces", "rates", "coupling") if cls.translating else ("forces", "rates")
    python = {name: getattr(cls, name) for name in names}
    nx = len(cls.states)
    sizes = dict(nx=nx, nx1=max(nx, 1), nx3=nx + 3, npar=max(cls.parameter_size, 1),
                 forces_phase=FORCES, n_forces=N_FORCES,
                 owner=f"{cls.__module__}.{cls.__qualname__}",
                 coupling=_ENTRY_COUPLING.format(phase=COUPLING, ncp=N_COUPLING + 3 * nx)
                 if cls.translating else "")
    keys = {n: KC.function_key(f) for n, f in python.items()}
    parts = list(keys.values())
    key = None if None in parts else hashlib.sha256(
        repr((_ENTRY.format(key="", name="entry", **sizes), parts)).encode()).hexdigest()[:32]
    name = "entry_" + (key or f"{id(cls):x}")
    source = _ENTRY.format(key=key, name=name, **sizes)
    path = f"<the C entry of {cls.__name__}>"
    if key is not None:             # the generated source beside its cache (tracebacks, reading)
        try:
            found = KC.device_dir(key) / f"{name}.py"
            found.parent.mkdir(parents=True, exist_ok=True)
            if not found.is_file() or found.read_text() != source:
                tmp = found.with_suffix(f".{os.getpid()}.tmp")
                tmp.write_text(source)
                os.replace(tmp, found)
            path = str(found)
        except OSError:             # a cache that cannot be written: compiled in this process
            key = None
    try:
        jitted = {n: _jitted(f, keys[n], opts) for n, f in python.items()}
        # __name__: numba imports the module of a cached function's environment by this name
        namespace = {"__name__": __name__, "carray": carray, **jitted}
        exec(compile(source, path, "exec"), namespace)
        entry = CFunc(namespace[name], sigutils.normalize_signature(SIGNATURE), locals={},
                      options=opts)         # what numba.cfunc does, with the cache of the key
        if key is not None:
            KC.attach_device(entry, key)
        entry.compile()
    except Exception as exc:  # numba raises many error types; report its reason
        reason = next((ln for ln in str(exc).strip().splitlines() if ln.strip()),
                      type(exc).__name__)
        what = "/".join(names)
        raise ValueError(f"{cls.__name__}: numba cannot compile {what}: {reason}") from None
    return CompiledDevice(entry, jitted["forces"], jitted["rates"], nx, cls.parameter_size,
                          jitted.get("coupling"))
