"""Reaction wheels and rotors: an axisymmetric rotor on a body-fixed axis (lecture slides 33-36).

Wheel i: axis ``e_i`` (unit, B components), axial inertia ``I_R`` (kg m^2), speed relative to
the body ``Omega_i`` (rad/s, one state). Its momentum adds ``e_i I_R Omega_i`` to ``H_B`` and
its motor torque ``u_i`` (N m) drives it (slide 34)::

    I_R (e_i . w' + Omega_i') = u_i

* ``LAW_SPEED``: the speed is held by the motor, ``Omega_i' = 0`` (the lecture's dual-spin
  rotor); its motor power is ``I_R (e_i . w') Omega_i``.
* ``LAW_TORQUE``: ``u_i = tau_i(t) - c_i Omega_i`` (a table or a compiled callable; ``c_i`` the
  viscous friction, N m s); a free wheel has ``u = 0``. Eliminating ``Omega_i'`` takes
  ``I_R e_i e_i^T`` out of the effective mass matrix and adds ``-e_i u_i`` to the body's side.
  Motor power ``tau_i Omega_i``, dissipated power ``c_i Omega_i^2`` (W).
* ``LAW_ABSOLUTE``: a free wheel carried by its absolute axial rate ``e_i . w + Omega_i``
  (constant), built only by the planner's principal-axes form.

Parameters, per wheel (``W_SIZE`` floats): axis, inertia, friction; codes (``WI_SIZE``
integers): law, table offset, table length (-1: the torque is the callable ``fns[offset]``).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import cast

import numpy as np
from numba import cfunc
from numpy.typing import ArrayLike

from .. import _validate as V
from .._jit import kernel
from ..core.layout import block, structure_callables, structure_wheel_torques, structure_wheels
from ..core.tables import interp
from .time_scales import TimeScales

W_AXIS, W_INERTIA, W_FRICTION, W_SIZE = block(axis=3, inertia=1, friction=1)
WI_LAW, WI_TABLE, WI_LENGTH, WI_SIZE = block(law=1, table=1, length=1)

LAW_SPEED = 0      # speed held by the motor: Omega' = 0
LAW_TORQUE = 1     # motor torque u = tau(t) - c Omega (a free wheel: u = 0)
#: A free wheel described by its absolute axial rate ``y = e . w + Omega`` (its axial momentum
#: over I_R, constant) instead of Omega: ``y' = 0``, no motor power, and the vehicle inertia is
#: then ``I - I_R e e^T`` so that ``H = (I - I_R e e^T) w + I_R y e`` is unchanged. Built only by
#: :func:`polhode.simulate`'s RK4 fast path (:func:`polhode.planning.principal_form`), never with
#: gravity gradient (which reads the inertia as I).
LAW_ABSOLUTE = 2

LAWS = ("constant_speed", "free", "viscous", "torque")

#: Signature of a commanded-torque callable: tau [N m] = f(t [s]).
TORQUE_SIGNATURE = "float64(float64)"


@cfunc(TORQUE_SIGNATURE, cache=True)
def no_torque(t):
    """Placeholder in the tuple of torque callables of a model that has none."""
    return 0.0


def compile_torque(fn, name):
    """Compile a commanded-torque callable ``tau [N m] = fn(t [s])`` to a numba C callback.

    Accepts a ``numba.cfunc`` with signature ``float64(float64)``, a ``numba.njit`` function, or
    a plain Python function that numba can compile in nopython mode. Anything else raises
    ``ValueError`` naming ``name`` and numba's reason.
    """
    import numba
    from numba.core.ccallback import CFunc
    from numba.core.registry import CPUDispatcher

    if isinstance(fn, CFunc):
        args, ret = numba.core.sigutils.normalize_signature(TORQUE_SIGNATURE)
        # (ignores: numba's stub of CFunc leaves out its signature, _sig)
        if tuple(fn._sig.args) != tuple(args) or fn._sig.return_type != ret:  # type: ignore[attr-defined]
            raise ValueError(f"{name}: a cfunc torque must have signature {TORQUE_SIGNATURE}, "
                             f"got {fn._sig}")  # type: ignore[attr-defined]
        return fn
    py = fn.py_func if isinstance(fn, CPUDispatcher) else fn
    try:
        return numba.cfunc(TORQUE_SIGNATURE)(py)
    except Exception as exc:  # numba raises many error types; report its reason
        lines = str(exc).strip().splitlines()
        reason = next((ln for ln in lines if ln.strip()), type(exc).__name__)
        raise ValueError(f"{name}: numba cannot compile the torque callable "
                         f"{getattr(py, '__name__', py)!r} as tau(t) -> float: {reason}") from None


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
        object.__setattr__(self, "axis", V.axis(self.axis, "wheel.axis"))
        object.__setattr__(self, "inertia", V.scalar(self.inertia, "wheel.inertia", positive=True))
        object.__setattr__(self, "speed", V.scalar(self.speed, "wheel.speed"))
        V.choice(self.law, "wheel.law", LAWS)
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
                                   V.time_table(self.torque, "wheel.torque", what="tau [N m]"))
        elif self.torque is not None:
            raise ValueError(f"wheel.torque: a torque table needs law='torque', not {self.law!r}")

    @property
    def is_free(self) -> bool:
        """No motor torque and no friction: the axial momentum ``I_R (e . w + Omega)`` is
        constant (slide 34 with u = 0)."""
        return self.law == "free" and self.friction == 0.0

    @property
    def has_torque(self) -> bool:
        """Under a torque law with friction or a commanded torque (``u`` not identically 0)."""
        return self.law != "constant_speed" and (self.law == "torque" or bool(self.friction))

    @property
    def has_motor_power(self) -> bool:
        """The motor can do work (a held speed or a commanded torque)."""
        return self.law in ("constant_speed", "torque")

    def check_on(self, inertia, index):
        """Raise unless ``I_R`` is below the vehicle's moment about the wheel axis."""
        e = self.axis
        if not self.inertia < float(e @ inertia @ e):
            raise ValueError(f"wheels[{index}].inertia: I_R = {self.inertia:g} kg m^2 must be "
                             f"smaller than the vehicle's moment about the wheel axis "
                             f"{float(e @ inertia @ e):g} kg m^2")

    def mass_matrix_term(self):
        """``I_R e e^T`` (kg m^2) under a torque law, what the wheel takes out of the effective
        mass matrix (its acceleration follows the body's); 0 for a held speed."""
        if self.law == "constant_speed":
            return 0.0
        e = cast(np.ndarray, self.axis)             # stored as a unit ndarray
        return self.inertia * np.outer(e, e)

    def time_scales(self, imin, hub_moment, speed=None) -> TimeScales:
        """Its time scales (:mod:`polhode.models.time_scales`): the rate ``I_R |Omega| / I_min``
        (rad/s) that its momentum adds to the body's (the gyroscopic rate of slide 34; ``I_min``
        the smallest principal moment, kg m^2; ``speed`` (N,) for N runs) and, with friction
        ``c``, the decay of its relative speed ``-c / I_R (1 + I_R / I_e)`` (1/s; ``I_e =
        hub_moment`` the vehicle's moment about the wheel's axis: the hub turns back against
        the wheel)."""
        speed = self.speed if speed is None else np.asarray(speed, dtype=float)
        modes: tuple[float, ...] = ()
        if self.friction > 0:
            modes = (-self.friction / self.inertia * (1.0 + self.inertia / hub_moment),)
        return TimeScales(self.inertia * np.abs(speed) / imin, modes)

    def rotated(self, R):
        """The same wheel in other body axes, ``v' = R v``."""
        return replace(self, axis=R @ self.axis)

    def momentum_energy(self, omega, speed):
        """Its share of ``H_B`` (n, 3; N m s) and of ``T`` (n,; J) at sampled body rates
        ``omega`` (n, 3) and speeds ``speed`` (n,): ``e I_R Omega`` and ``I_R Omega (e . w +
        Omega / 2)`` (slide 33), what :func:`add_momentum_energy` adds in the kernels."""
        return (np.outer(self.inertia * speed, cast(np.ndarray, self.axis)),    # an ndarray
                self.inertia * speed * (omega @ self.axis + 0.5 * speed))


def pack(wheel, fpar, o, ipar, oi, add_table, fns, absolute=False):
    """Write wheel's block at ``fpar[o:]`` and its codes at ``ipar[oi:]``; a table goes through
    ``add_table(rows) -> (offset, length)``, a callable is appended to ``fns``; ``absolute``:
    carried by its absolute axial rate (:data:`LAW_ABSOLUTE`)."""
    fpar[o + W_AXIS:o + W_AXIS + 3] = wheel.axis
    fpar[o + W_INERTIA] = wheel.inertia
    fpar[o + W_FRICTION] = wheel.friction
    ipar[oi + WI_LAW] = LAW_SPEED if wheel.law == "constant_speed" else LAW_TORQUE
    if absolute:
        ipar[oi + WI_LAW] = LAW_ABSOLUTE
    if wheel.law == "torque":
        if callable(wheel.torque):
            ipar[oi + WI_TABLE], ipar[oi + WI_LENGTH] = len(fns), -1
            fns.append(wheel.torque)
        else:
            ipar[oi + WI_TABLE], ipar[oi + WI_LENGTH] = add_table(wheel.torque)


@kernel(inline="always")
def add_momentum_energy(y, fpar, structure, o, s, w1, w2, w3, h1, h2, h3, T):
    """``H += sum_i e_i I_R Omega_i`` (N m s) and ``T += sum_i I_R Omega_i (e_i . w + Omega_i /
    2)`` (J) for the wheels' blocks from ``fpar[o]`` and their states from ``y[s]`` (the right-hand
    side drops T, which the compiler then removes)."""
    for i in range(structure_wheels(structure)):
        e1 = fpar[o + W_SIZE * i]
        e2 = fpar[o + W_SIZE * i + 1]
        e3 = fpar[o + W_SIZE * i + 2]
        om = y[s + i]
        hr = fpar[o + W_SIZE * i + W_INERTIA] * om
        h1 += e1 * hr
        h2 += e2 * hr
        h3 += e3 * hr
        T += hr * (e1 * w1 + e2 * w2 + e3 * w3 + 0.5 * om)
    return h1, h2, h3, T


@kernel(inline="always")
def add_reaction(t, y, fpar, ipar, tab, fns, structure, o, oi, s, b1, b2, b3):
    """The body's side of ``A w' = b``: ``b -= e_i u_i`` for the torque-law wheels (without
    friction or commanded torques, a structure bit, every one is free: ``u = 0``)."""
    for i in range(structure_wheels(structure)):
        if ipar[oi + WI_SIZE * i] == LAW_TORQUE and structure_wheel_torques(structure) != 0:
            u = -fpar[o + W_SIZE * i + W_FRICTION] * y[s + i]
            tn = ipar[oi + WI_SIZE * i + WI_LENGTH]
            if tn > 0:
                u += interp(tab, ipar[oi + WI_SIZE * i + WI_TABLE], tn, t)
            elif tn < 0 and structure_callables(structure) != 0:
                u += fns[ipar[oi + WI_SIZE * i + WI_TABLE]](t)
            b1 -= fpar[o + W_SIZE * i] * u
            b2 -= fpar[o + W_SIZE * i + 1] * u
            b3 -= fpar[o + W_SIZE * i + 2] * u
    return b1, b2, b3


@kernel(inline="always")
def rates(t, y, fpar, ipar, tab, fns, structure, o, oi, s, wd1, wd2, wd3, dy, p_motor, p_diss):
    """``dy[s+i] = Omega_i'`` given the body's ``w'`` (rad/s^2); returns the motor and
    dissipated powers with the wheels' added, ``(p_motor, p_diss)`` (W)."""
    for i in range(structure_wheels(structure)):
        e1 = fpar[o + W_SIZE * i]
        e2 = fpar[o + W_SIZE * i + 1]
        e3 = fpar[o + W_SIZE * i + 2]
        IR = fpar[o + W_SIZE * i + W_INERTIA]
        om = y[s + i]
        ewd = e1 * wd1 + e2 * wd2 + e3 * wd3
        law = ipar[oi + WI_SIZE * i]
        if law == LAW_TORQUE and structure_wheel_torques(structure) == 0:
            dy[s + i] = -ewd                    # a free wheel: (0 - 0 om) / I_R - ewd, exactly
        elif law == LAW_TORQUE:
            cf = fpar[o + W_SIZE * i + W_FRICTION]
            # the commanded torque: its table, its callable or 0 (written out here: as a
            # function of its own, numba's reference counts of ``tab`` and ``ipar`` across its
            # branches survived into the loop, 25 runtime calls per right-hand side)
            tn = ipar[oi + WI_SIZE * i + WI_LENGTH]
            tau = 0.0
            if tn > 0:
                tau = interp(tab, ipar[oi + WI_SIZE * i + WI_TABLE], tn, t)
            elif tn < 0 and structure_callables(structure) != 0:
                tau = fns[ipar[oi + WI_SIZE * i + WI_TABLE]](t)
            dy[s + i] = (tau - cf * om) / IR - ewd
            p_motor += tau * om
            p_diss += cf * om * om
        elif law == LAW_SPEED:
            dy[s + i] = 0.0
            p_motor += IR * ewd * om
        else:
            dy[s + i] = 0.0                     # absolute rate of a free wheel (LAW_ABSOLUTE)
    return p_motor, p_diss
