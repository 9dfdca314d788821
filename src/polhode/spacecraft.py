"""The spacecraft model: a rigid hub composed with momentum exchange devices, a damper and torques.

Python objects live here, at the edge: each checks its input and documents its physics.
:mod:`polhode.planning` packs a spacecraft into the flat arrays of :mod:`polhode.core.layout`
that the one compiled right-hand side (:func:`polhode.core.dynamics.rhs`) reads, so composing
models costs no Python call per integration step; the spacecraft itself knows nothing of kernels.

The body inertia is that of the whole vehicle, wheels and fuel included, about its centre of mass
in body axes (lecture slide 33: "la inercia del conjunto no cambia").
"""
from __future__ import annotations

import html
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import _validate as V
from .constants import MU_EARTH, R_EARTH  # noqa: F401  (R_EARTH: part of this module's API)
from .core import layout as L
from .mass.principal_axes import eigenframe

_WHEEL_LAWS = ("constant_speed", "free", "viscous", "torque")


def compile_torque(fn, name):
    """Compile a commanded-torque callable ``tau [N m] = fn(t [s])`` to a numba C callback.

    Accepts a ``numba.cfunc`` with signature ``float64(float64)``, a ``numba.njit`` function, or
    a plain Python function that numba can compile in nopython mode. Anything else raises
    ``ValueError`` naming ``name`` and numba's reason.
    """
    import numba
    from numba.core.ccallback import CFunc
    from numba.core.registry import CPUDispatcher

    from .core.dynamics import TORQUE_SIGNATURE

    if isinstance(fn, CFunc):
        args, ret = numba.core.sigutils.normalize_signature(TORQUE_SIGNATURE)
        if tuple(fn._sig.args) != tuple(args) or fn._sig.return_type != ret:
            raise ValueError(f"{name}: a cfunc torque must have signature {TORQUE_SIGNATURE}, "
                             f"got {fn._sig}")
        return fn
    py = fn.py_func if isinstance(fn, CPUDispatcher) else fn
    try:
        return numba.cfunc(TORQUE_SIGNATURE)(py)
    except Exception as exc:  # numba raises many error types; report its reason
        reason = str(exc).strip().splitlines()
        reason = next((ln for ln in reason if ln.strip()), type(exc).__name__)
        raise ValueError(f"{name}: numba cannot compile the torque callable "
                         f"{getattr(py, '__name__', py)!r} as tau(t) -> float: {reason}") from None


def _table(value, name, *, what):
    """A (n, 2) table of (t [s], value) rows, times strictly increasing."""
    tab = V.finite_array(value, name)
    if tab.ndim != 2 or tab.shape[1] != 2 or tab.shape[0] < 1:
        raise ValueError(f"{name}: expected rows of (t [s], {what}), shape (n, 2), got {tab.shape}")
    if np.any(np.diff(tab[:, 0]) <= 0):
        bad = int(np.argmax(np.diff(tab[:, 0]) <= 0)) + 1
        raise ValueError(f"{name}: times must be strictly increasing; row {bad} "
                         f"(t = {tab[bad, 0]:g} s) is not after row {bad - 1}")
    return tab


def _axis(value, name):
    e, norm = V.unit_vector(value, name)
    if abs(norm - 1.0) > 1e-6:
        warnings.warn(f"{name}: axis of length {norm:g} was normalised to unit length",
                      UserWarning, stacklevel=3)
    return e


@dataclass(frozen=True)
class Wheel:
    """An axisymmetric reaction wheel or rotor (lecture slides 33-36).

    Parameters
    ----------
    axis : (3,) array_like
        Spin axis ``e_i`` in body axes (normalised; a warning if it was far from unit).
    inertia : float
        Axial moment of inertia ``I_R`` (kg m^2), > 0.
    speed : float
        Initial speed relative to the body ``Omega`` (rad/s).
    law : {"constant_speed", "free", "viscous", "torque"}
        Motor law: speed held by the motor (the lecture's dual-spin case); no torque; viscous
        friction ``u = -c Omega`` (a viscous ring nutation damper); commanded torque ``u = tau(t)``
        from ``torque`` (minus ``friction * Omega`` if ``friction`` is given).
    friction : float
        Viscous coefficient ``c`` (N m s), >= 0.
    torque : (n, 2) array_like or callable
        Commanded motor torque: a table of rows ``(t [s], tau [N m])``, linear between rows and
        held constant outside; or a function ``tau(t)`` that numba compiles (a ``numba.cfunc``
        ``float64(float64)``, an ``njit`` function or plain numeric Python), called inside the
        compiled integrator with no Python round-trip.
    """

    axis: ArrayLike                     # stored as the unit (3,) ndarray
    inertia: float
    speed: float = 0.0
    law: str = "constant_speed"
    friction: float = 0.0
    torque: ArrayLike | Callable[[float], float] | None = None

    def __post_init__(self):
        object.__setattr__(self, "axis", _axis(self.axis, "wheel.axis"))
        object.__setattr__(self, "inertia", V.scalar(self.inertia, "wheel.inertia", positive=True))
        object.__setattr__(self, "speed", V.scalar(self.speed, "wheel.speed"))
        V.choice(self.law, "wheel.law", _WHEEL_LAWS)
        object.__setattr__(self, "friction",
                           V.scalar(self.friction, "wheel.friction", nonnegative=True))
        if self.law == "viscous" and self.friction == 0.0:
            raise ValueError("wheel.friction: a 'viscous' wheel needs friction > 0 (N m s)")
        if self.law == "torque":
            if self.torque is None:
                raise ValueError("wheel.torque: law 'torque' needs a table of (t [s], tau [N m])")
            if callable(self.torque):
                object.__setattr__(self, "torque", compile_torque(self.torque, "wheel.torque"))
            else:
                object.__setattr__(self, "torque",
                                   _table(self.torque, "wheel.torque", what="tau [N m]"))
        elif self.torque is not None:
            raise ValueError(f"wheel.torque: a torque table needs law='torque', not {self.law!r}")


@dataclass(frozen=True)
class CMG:
    """A single-gimbal control moment gyro with its rotor at constant speed.

    The rotor momentum ``h = I_R Omega`` (N m s) lies along ``s(delta) = s0 cos delta +
    (g x s0) sin delta``; the gimbal turns at the commanded rate. Gimbal inertia and the rotor's
    transverse inertia are neglected (standard simplified CMG model; Wie, *Space Vehicle Dynamics
    and Control*, 2nd ed., 7.3).

    Parameters
    ----------
    gimbal_axis, spin_axis : (3,) array_like
        ``g`` and ``s0`` in body axes; they must be perpendicular.
    momentum : float
        Rotor angular momentum ``h`` (N m s), > 0.
    angle : float
        Initial gimbal angle ``delta`` (rad).
    rate : float or (n, 2) array_like
        Gimbal rate (rad/s): a constant, or a table of rows ``(t [s], rate [rad/s])``.
    """

    gimbal_axis: ArrayLike              # stored as unit (3,) ndarrays
    spin_axis: ArrayLike
    momentum: float
    angle: float = 0.0
    rate: ArrayLike = 0.0               # a constant or an (n, 2) table

    def __post_init__(self):
        g = _axis(self.gimbal_axis, "cmg.gimbal_axis")
        s = _axis(self.spin_axis, "cmg.spin_axis")
        if abs(float(g @ s)) > 1e-9:
            raise ValueError("cmg.spin_axis: must be perpendicular to cmg.gimbal_axis "
                             f"(their dot product is {float(g @ s):g})")
        object.__setattr__(self, "gimbal_axis", g)
        object.__setattr__(self, "spin_axis", s)
        object.__setattr__(self, "momentum", V.scalar(self.momentum, "cmg.momentum", positive=True))
        object.__setattr__(self, "angle", V.scalar(self.angle, "cmg.angle"))
        if np.ndim(self.rate) == 0:
            object.__setattr__(self, "rate", V.scalar(self.rate, "cmg.rate"))
        else:
            object.__setattr__(self, "rate", _table(self.rate, "cmg.rate", what="rate [rad/s]"))


@dataclass(frozen=True)
class FuelBall:
    """Viscous fuel-ball damper: a full spherical tank of viscous fuel (Rahn & Barba 1991;
    slide 30).

    Parameters
    ----------
    inertia : float
        Fuel inertia ``J`` (kg m^2), > 0 and smaller than the smallest principal moment.
    viscosity : float
        Viscous coupling coefficient ``Delta`` (N m s), > 0.
    rate : (3,) array_like
        Initial fuel rate relative to the body ``sigma`` (rad/s, B components).
    """

    inertia: float
    viscosity: float
    rate: ArrayLike = (0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "inertia",
                           V.scalar(self.inertia, "fuel_ball.inertia", positive=True))
        object.__setattr__(self, "viscosity",
                           V.scalar(self.viscosity, "fuel_ball.viscosity", positive=True))
        object.__setattr__(self, "rate", V.vector3(self.rate, "fuel_ball.rate"))


@dataclass(frozen=True)
class BodyTorque:
    """A constant body-fixed torque ``M_B`` (N m), e.g. a misaligned thruster (slide 40)."""

    torque: ArrayLike                   # stored as a (3,) ndarray

    def __post_init__(self):
        object.__setattr__(self, "torque", V.vector3(self.torque, "body_torque.torque"))


@dataclass(frozen=True)
class InertialTorque:
    """A constant inertially fixed torque ``M_N`` (N m, N components)."""

    torque: ArrayLike                   # stored as a (3,) ndarray

    def __post_init__(self):
        object.__setattr__(self, "torque", V.vector3(self.torque, "inertial_torque.torque"))


def circular_mean_motion(mu, radius):
    """Mean motion ``n = sqrt(mu / R^3)`` (rad/s) of a circular orbit of radius ``R`` (m) about
    a body of gravitational parameter ``mu`` (m^3/s^2); ``sqrt(mu / R) / R`` where ``R^3``
    leaves the float range (R > 5.6e102 m)."""
    try:
        return math.sqrt(mu / radius ** 3)
    except OverflowError:
        return math.sqrt(mu / radius) / radius


@dataclass(frozen=True)
class CircularOrbit:
    """A circular orbit of radius ``radius`` (m) about a spherical planet (slides 47-48).

    ``mu`` (m^3/s^2) defaults to Earth's, ``planet_radius`` (m) to Earth's equatorial radius; the
    orbit must clear the planet. ``mean_motion`` n = sqrt(mu / R^3) (rad/s).
    """

    radius: float
    mu: float = MU_EARTH
    planet_radius: float = R_EARTH

    def __post_init__(self):
        object.__setattr__(self, "radius", V.scalar(self.radius, "orbit.radius", positive=True))
        object.__setattr__(self, "mu", V.scalar(self.mu, "orbit.mu", positive=True))
        object.__setattr__(self, "planet_radius",
                           V.scalar(self.planet_radius, "orbit.planet_radius", nonnegative=True))
        if self.radius <= self.planet_radius:
            raise ValueError(f"orbit.radius: {self.radius:g} m is not above the planet's surface "
                             f"(planet_radius = {self.planet_radius:g} m)")
        n = self.mean_motion
        if not (0.0 < n < math.inf and 0.0 < 3.0 * n * n < math.inf):
            raise ValueError(f"orbit.radius: {self.radius:g} m with mu = {self.mu:g} m^3/s^2 "
                             f"gives a mean motion n = {n:g} rad/s whose 3 n^2 (the "
                             "gravity-gradient scale) is not a positive finite number")

    @property
    def mean_motion(self) -> float:
        """n = sqrt(mu / R^3), rad/s."""
        return circular_mean_motion(self.mu, self.radius)

    @property
    def period(self) -> float:
        """Orbital period 2 pi / n, s."""
        return 2.0 * math.pi / self.mean_motion


@dataclass(frozen=True)
class GravityGradient:
    """Gravity-gradient torque on a circular orbit, full nonlinear form (slide 53):
    ``M = 3 n^2 c x (I c)``, ``c`` the unit vector from the spacecraft to the planet's centre in
    body axes. The inertial frame N is the orbit frame A at t = 0 (see docs/conventions.md)."""

    orbit: CircularOrbit

    def __post_init__(self):
        if not isinstance(self.orbit, CircularOrbit):
            raise ValueError("gravity_gradient.orbit: expected a polhode.CircularOrbit")


_TORQUES = (BodyTorque, InertialTorque, GravityGradient)


@dataclass(frozen=True)
class Spacecraft:
    """A spacecraft: rigid hub inertia plus wheels, CMGs, a fuel-ball damper and torques.

    Parameters
    ----------
    inertia : (3,) or (3, 3) array_like
        Whole-vehicle inertia about the centre of mass in body axes, kg m^2: three principal
        moments (body axes are then principal) or a full symmetric tensor (Euler's equations are
        then solved in full tensor form, ``I w' + w x (I w) = M``, slide 9).
    wheels, cmgs : sequence of :class:`Wheel`, :class:`CMG`
    damper : :class:`FuelBall` or None
    torques : sequence of :class:`BodyTorque`, :class:`InertialTorque`, :class:`GravityGradient`
    name : str
        A label for reports.
    energy_budget : bool
        For a model that is not a bare rigid body, integrate the motor work, the external work
        and the dissipated energy alongside the state (three more states, :attr:`Trajectory.work
        <polhode.trajectory.Trajectory.work>`), so that ``T(t) - T(0) = W_motor + W_ext -
        E_diss`` can be checked. ``False`` leaves them out: the other states are the same (bit
        for bit with RK4), and RK4 is 10-45 % faster with a wheel or gravity gradient.

    Examples
    --------
    >>> sc = Spacecraft([10, 30, 20])
    >>> sc.inertia.diagonal().tolist()
    [10.0, 30.0, 20.0]
    """

    inertia: ArrayLike                  # stored as the validated (3, 3) ndarray
    wheels: Sequence[Wheel] = ()        # stored as a tuple
    cmgs: Sequence[CMG] = ()
    damper: FuelBall | None = None
    torques: Sequence[BodyTorque | InertialTorque | GravityGradient] = ()
    name: str = "spacecraft"
    energy_budget: bool = True

    def __post_init__(self):
        object.__setattr__(self, "inertia", V.inertia_tensor(self.inertia, "inertia"))
        for attr, cls in (("wheels", Wheel), ("cmgs", CMG)):
            items = tuple(getattr(self, attr))
            for i, it in enumerate(items):
                if not isinstance(it, cls):
                    raise ValueError(f"{attr}[{i}]: expected a polhode.{cls.__name__}, got {it!r}")
            object.__setattr__(self, attr, items)
        torques = tuple(self.torques)
        for i, tq in enumerate(torques):
            if not isinstance(tq, _TORQUES):
                raise ValueError(f"torques[{i}]: expected BodyTorque, InertialTorque or "
                                 f"GravityGradient, got {tq!r}")
        if sum(isinstance(tq, GravityGradient) for tq in torques) > 1:
            raise ValueError("torques: at most one GravityGradient")
        object.__setattr__(self, "torques", torques)
        if self.damper is not None:
            if not isinstance(self.damper, FuelBall):
                raise ValueError(f"damper: expected a polhode.FuelBall, got {self.damper!r}")
            imin = float(np.linalg.eigvalsh(self.inertia)[0])
            if not self.damper.inertia < imin:
                raise ValueError(f"fuel_ball.inertia: J = {self.damper.inertia:g} kg m^2 must be "
                                 f"smaller than the smallest principal moment {imin:g} kg m^2")
        for i, w in enumerate(self.wheels):
            e = w.axis
            if not w.inertia < float(e @ self.inertia @ e):
                raise ValueError(f"wheels[{i}].inertia: I_R = {w.inertia:g} kg m^2 must be smaller "
                                 f"than the vehicle's moment about the wheel axis "
                                 f"{float(e @ self.inertia @ e):g} kg m^2")
        A = self.effective_inertia()
        if not np.linalg.eigvalsh(A)[0] > 0:
            raise ValueError("wheels: the free wheels and fuel leave the hub with a non-positive "
                             "inertia (I - J Id - sum I_R e e^T is not positive definite)")
        if not isinstance(self.energy_budget, (bool, np.bool_)):
            raise ValueError(f"energy_budget: expected True or False, got {self.energy_budget!r}")
        if self.name is not None and not isinstance(self.name, str):
            raise ValueError(f"name: expected a string, got {self.name!r}")

    def __repr__(self):
        parts = [f"inertia={np.round(self.inertia, 6).tolist()}"]
        for attr in ("wheels", "cmgs", "torques"):
            if getattr(self, attr):
                parts.append(f"{len(getattr(self, attr))} {attr}")
        if self.damper is not None:
            parts.append(f"fuel ball J={self.damper.inertia:g}, Delta={self.damper.viscosity:g}")
        return f"Spacecraft({self.name!r}, " + ", ".join(parts) + ")"

    def _repr_markdown_(self):
        rows = [("name", html.escape(str(self.name))),
                ("inertia [kg m²]", np.round(self.inertia, 6).tolist())]
        rows += [(f"wheel {i + 1}", f"axis {np.round(w.axis, 4).tolist()}, I_R = {w.inertia:g} "
                  f"kg m², {w.law}, speed {w.speed:g} rad/s") for i, w in enumerate(self.wheels)]
        rows += [(f"CMG {i + 1}", f"h = {c.momentum:g} N m s, gimbal {np.round(c.gimbal_axis, 4)}")
                 for i, c in enumerate(self.cmgs)]
        if self.damper is not None:
            rows.append(("fuel ball", f"J = {self.damper.inertia:g} kg m², "
                                      f"Δ = {self.damper.viscosity:g} N m s"))
        rows += [("torque", type(t).__name__) for t in self.torques]
        return ("**Spacecraft**\n\n| | |\n|---|---|\n"
                + "\n".join(f"| {k} | {v} |" for k, v in rows) + "\n")

    # ----- derived -------------------------------------------------------------------------
    @property
    def is_rigid(self) -> bool:
        """True for a torque-free rigid body (no wheels, CMGs, damper or torques)."""
        return not (self.wheels or self.cmgs or self.damper or self.torques)

    @property
    def orbit(self) -> CircularOrbit | None:
        """The orbit of the gravity-gradient torque, or None."""
        for tq in self.torques:
            if isinstance(tq, GravityGradient):
                return tq.orbit
        return None

    def effective_inertia(self, inertia: ArrayLike | None = None,
                          damper_inertia: ArrayLike | None = None) -> np.ndarray:
        """``A = I - J Id - sum_{torque-law wheels} I_R e e^T`` (kg m^2), the matrix that
        multiplies ``w'`` once wheel and fuel accelerations are eliminated (slides 30, 34).

        ``inertia`` (N, 3, 3) and ``damper_inertia`` (N,) give ``A`` for N runs of the same
        devices with those values instead of this spacecraft's (:mod:`polhode.batch`)."""
        if inertia is None and damper_inertia is None:
            return self._mass_matrix(self.inertia, ())
        runs = (np.asarray(self.inertia) if inertia is None
                else V.finite_array(inertia, "inertia", (None, 3, 3)))
        J = None
        if damper_inertia is not None:
            if self.damper is None:
                raise ValueError("damper_inertia: this spacecraft has no fuel ball")
            J = V.finite_array(damper_inertia, "damper_inertia", (None,))
            if inertia is not None and len(J) != len(runs):
                raise ValueError(f"damper_inertia: {len(J)} runs, but inertia has {len(runs)}")
        return self._mass_matrix(runs, (), J)

    def _mass_matrix(self, inertia, absolute, damper_inertia=None):
        """:meth:`effective_inertia` from ``inertia`` (kg m^2), leaving out the wheels whose
        indices are in ``absolute`` (carried by their absolute rate, their axial inertia
        already taken out of ``inertia``)."""
        A = np.array(inertia, dtype=float)
        if self.damper is not None:
            J = (self.damper.inertia if damper_inertia is None
                 else np.asarray(damper_inertia, dtype=float)[:, None, None])
            A -= J * np.eye(3)
        for i, w in enumerate(self.wheels):
            if w.law != "constant_speed" and i not in absolute:
                A -= w.inertia * np.outer(w.axis, w.axis)
        return A

    def with_torques(self, torques: Sequence) -> Spacecraft:
        """A copy with ``torques`` appended."""
        from dataclasses import replace
        return replace(self, torques=tuple(self.torques) + tuple(torques))

    @property
    def accumulates(self) -> bool:
        """True when the state carries the work and dissipation accumulators (``energy_budget``
        and not a bare rigid body)."""
        return bool(self.energy_budget) and not self.is_rigid

    @property
    def layout(self) -> L.StateLayout:
        """Where each block of the state vector lies (:class:`polhode.core.layout.StateLayout`)."""
        return L.StateLayout(len(self.wheels), len(self.cmgs), self.damper is not None,
                             self.accumulates)

    def state_size(self) -> int:
        return self.layout.size

    def in_principal_axes(self) -> tuple[Spacecraft, np.ndarray | None]:
        """The same spacecraft described in its principal axes P: ``(spacecraft_P, C_BP)``.

        ``C_BP`` (3x3, right-handed, columns the principal axes in B components, moments
        ascending) maps P components to B components, ``v_B = C_BP v_P``. In P the inertia is
        exactly ``diag(I1, I2, I3)``; wheel and CMG axes, body-fixed torques and the fuel rate are
        rotated (``v_P = C_BP^T v_B``); inertially fixed torques and the orbit are unchanged. The
        equations of motion are covariant under the constant rotation, so both descriptions
        have the same motion (Hughes, *Spacecraft Attitude Dynamics*, 2.3). Returns
        ``(self, None)`` when the inertia is already diagonal.
        """
        inertia = np.asarray(self.inertia)
        off = inertia - np.diag(inertia.diagonal())
        if not np.any(off):
            return self, None
        moments, C = eigenframe(self.inertia)
        return self._rotated(C, np.diag(moments)), C

    def _rotated(self, C, inertia):
        """This spacecraft in the body axes P with ``v_B = C v_P``, given its inertia there (the
        caller's exact form of ``C^T I C``)."""
        from dataclasses import replace

        R = C.T
        torques = tuple(BodyTorque(R @ tq.torque) if isinstance(tq, BodyTorque) else tq
                        for tq in self.torques)
        damper = None if self.damper is None else replace(self.damper, rate=R @ self.damper.rate)
        return replace(self, inertia=inertia,
                       wheels=tuple(replace(w, axis=R @ w.axis) for w in self.wheels),
                       cmgs=tuple(replace(c, gimbal_axis=R @ c.gimbal_axis,
                                          spin_axis=R @ c.spin_axis) for c in self.cmgs),
                       damper=damper, torques=torques)

    def free_wheels(self) -> list[int]:
        """Indices of the free wheels (no motor torque, no friction): their axial momentum
        ``I_R (e . w + Omega)`` is constant (slide 34 with u = 0)."""
        return [i for i, w in enumerate(self.wheels) if w.law == "free" and w.friction == 0.0]

    def initial_state(self, q0: ArrayLike, omega0: ArrayLike) -> np.ndarray:
        """The state vector at t = 0 (see :mod:`polhode.core.layout`)."""
        lay = self.layout
        y = np.zeros(lay.size)
        y[lay.q] = q0
        y[lay.omega] = omega0
        y[lay.wheel_speed] = [w.speed for w in self.wheels]
        y[lay.gimbal_angle] = [c.angle for c in self.cmgs]
        if self.damper is not None:
            y[lay.fuel_rate] = self.damper.rate
        return y
