"""A device carried by the rotor of a dual spinner: any device of the model interface, mounted
on a constant-speed rotor instead of the platform (a nutation damper on the spinning part;
Iorillo 1965, Likins 1967, "Attitude stability criteria for dual-spin spacecraft", J.
Spacecraft Rockets 4(12)).

The rotor turns relative to the body (the platform B) about the unit axis ``e`` at the constant
speed ``Omega`` (rad/s) held by its motor, the spacecraft's constant-speed :class:`polhode.Wheel`
on that axis; its frame R is B turned by ``psi`` about ``e`` (``v_B = C(psi) v_R``), the rotor
angle, one more state after the device's (``psi' = Omega``), so that the device's momentum and
energy depend on the state alone, as the interface requires. The device is described in R (its
geometry, states and equations, exactly as on a platform) and sees R's angular velocity and its
R-frame derivative, B components::

    w_R = w + Omega e,     alpha_R = w' + Omega w x e                     [rad/s, rad/s^2]

(``d/dt|_N (Omega e) = Omega w x e``). Its share of the interface, back in B (:mod:`.interface`):
``h = C h_R``, ``E = E_R``, ``A_d = C A_R C^T`` and, since ``(dh/dt)_B = (dh/dt)_R + Omega e x
h`` and ``(dh/dt)_R = -A_R alpha_R + g_R``, ``b_d = C b_R + Omega A_d (w x e)`` (N m). The
motor that holds the rotor's speed also drives the device round: its extra power is ``Omega e .
(dh/dt)_N = Omega e . (-A_d w' - b_d)`` (W), the device's axial torque on the rotor times its
speed, reported as motor work so that the energy balance ``T + E - E(0) = W_motor - E_diss``
still closes (``tests/test_on_rotor.py``).

A translating device on the rotor couples to the other translating devices of the spacecraft
(:mod:`polhode.models.coupling`) with its COUPLING numbers back in B: ``rho = C rho_R``, ``u = C
u_R``, ``K = C K_R C^T``, ``C_phi = C C_R C^T``, ``D = D_R C^T`` and ``c = C c_R + Omega K (w x
e)`` (its acceleration ``C (c_R + K_R alpha_R + C_R C^T phi)`` with ``alpha_R`` above); the
force ``phi`` (N) on it changes the device's axial torque on the rotor by ``-e . K^T phi``, so the
motor's power by ``pi . phi`` with ``pi = -Omega K e`` (m/s).

The equations are periodic in time in B (the device goes round), so a spacecraft with one has
no equilibrium for :func:`polhode.stability.linearize` (it refuses); the energy-sink method
(:func:`polhode.stability.energy_sink_time_constant`) weighs the rotor's dissipation with the
nutation frequency the rotor sees, ``lam - Omega`` (Likins 1967).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit

from .. import _validate as V
from .interface import (
    CP_ACCELERATION,
    CP_COMPLIANCE,
    CP_K,
    CP_POSITION,
    CP_POWER,
    CP_STATES_D,
    CP_VELOCITY,
    N_COUPLING,
    N_FORCES,
    Model,
    block,
    momentum_derivative,
)

AXIS, SPEED, HEAD = block(axis=3, speed=1)

_CLASSES: dict = {}


@dataclass(frozen=True)
class OnRotor(Model):
    """A device of the model interface carried by a constant-speed rotor (module docstring).

    Build it with :func:`on_rotor`; its states are the device's, then ``rotor_angle`` (rad).

    Parameters
    ----------
    device : Model
        The device, described in the rotor frame R (equal to B at ``angle0 = 0``, t = 0), at
        rest there as it would be on the platform.
    axis : (3,) array_like
        The rotor axis ``e``, B components (normalised); the spacecraft must have a
        constant-speed wheel along it at ``speed``.
    speed : float
        The rotor's speed relative to the body ``Omega``, rad/s.
    angle0 : float
        The rotor angle ``psi`` at t = 0, rad.
    """

    device: Any
    axis: tuple
    speed: float
    angle0: float = 0.0

    inner: ClassVar[type] = Model
    #: The equations are periodic in time (no equilibrium for linearize).
    periodic: ClassVar[bool] = True

    def __post_init__(self):
        if not isinstance(self.device, self.inner):
            raise ValueError(f"on_rotor.device: expected a {self.inner.__name__}, got "
                             f"{self.device!r}")
        object.__setattr__(self, "axis", tuple(float(v) for v in V.axis(self.axis,
                                                                         "on_rotor.axis")))
        object.__setattr__(self, "speed", V.scalar(self.speed, "on_rotor.speed"))
        object.__setattr__(self, "angle0", V.scalar(self.angle0, "on_rotor.angle0"))

    def check_wheels(self, wheels):
        """Raise unless a constant-speed wheel turns along ``axis`` at ``speed`` (the rotor)."""
        e = np.asarray(self.axis)
        for w in wheels:
            s = float(np.asarray(w.axis) @ e)
            if (w.law == "constant_speed" and abs(abs(s) - 1.0) < 1e-9
                    and abs(w.speed * np.sign(s) - self.speed) <= 1e-12 * max(abs(self.speed), 1)):
                return
        raise ValueError(f"on_rotor: no constant-speed wheel turns along {list(self.axis)} at "
                         f"{self.speed:g} rad/s: give the rotor as a Wheel(axis, inertia, speed)")

    def translating_masses(self) -> tuple[float, float | None]:
        """The carried device's ``(m, M_hub)`` (:meth:`Model.translating_masses`)."""
        return self.device.translating_masses()

    def locked_inertia(self) -> np.ndarray:
        """Its share of the vehicle's inertia held at rest on the rotor, averaged over a turn of
        the rotor (eight equally spaced angles: exact for the inertia's harmonics in the rotor
        angle, of order 2 at most), kg m^2: what a nutation much slower than the rotor sees."""
        x = self.initial_state()
        J = np.zeros((3, 3))
        for k in range(8):
            x[-1] = self.angle0 + 2.0 * np.pi * k / 8.0
            J += momentum_derivative(self, x) / 8.0
        return J

    def parameter_values(self) -> np.ndarray:
        return np.concatenate([self.axis, [self.speed],
                               np.asarray(self.device.parameter_values(), dtype=float)])

    def initial_state(self) -> np.ndarray:
        return np.concatenate([np.asarray(self.device.initial_state(), dtype=float),
                               [self.angle0]])

    def rotated(self, R) -> OnRotor:
        R = np.asarray(R, dtype=float)
        return on_rotor(self.device.rotated(R), tuple(R @ np.asarray(self.axis)), self.speed,
                        self.angle0)


def on_rotor(device: Model, axis, speed: float, angle0: float = 0.0) -> OnRotor:
    """``device`` carried by the constant-speed rotor along ``axis`` turning at ``speed`` (rad/s)
    relative to the body (:class:`OnRotor`)."""
    if not isinstance(device, Model) or isinstance(device, OnRotor):
        raise ValueError(f"on_rotor.device: expected a device of the model interface, got "
                         f"{device!r}")
    cls = _CLASSES.get(type(device))
    if cls is None:
        cls = _CLASSES[type(device)] = _make(type(device))
    return cls(device, axis, speed, angle0)


def _make(inner):
    """The :class:`OnRotor` subclass for devices of class ``inner``, its compiled functions
    calling ``inner``'s."""
    compiled = inner.compiled()
    f_in, r_in = compiled.forces, compiled.rates
    nx = len(inner.states)

    def frame(x, p, w):
        """``C(psi)`` (3x3) and ``w_R`` in R components."""
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        Om = p[SPEED]
        psi = x[nx]
        c, s = np.cos(psi), np.sin(psi)
        C = np.empty((3, 3))
        e = (e1, e2, e3)
        for i in range(3):
            for j in range(3):
                C[i, j] = (1.0 - c) * e[i] * e[j] + (c if i == j else 0.0)
        C[0, 1] -= s * e3
        C[0, 2] += s * e2
        C[1, 0] += s * e3
        C[1, 2] -= s * e1
        C[2, 0] -= s * e2
        C[2, 1] += s * e1
        wR = np.empty(3)
        for i in range(3):
            wR[i] = (C[0, i] * (w[0] + Om * e1) + C[1, i] * (w[1] + Om * e2)
                     + C[2, i] * (w[2] + Om * e3))
        return C, wR

    def to_body(t, x, p, w, out):
        """The device's FORCES numbers in B components (module docstring)."""
        C, wR = frame(x, p, w)
        inner_out = np.empty(N_FORCES)
        f_in(t, x[:nx], p[HEAD:], wR, inner_out)
        for i in range(3):
            out[i] = C[i, 0] * inner_out[0] + C[i, 1] * inner_out[1] + C[i, 2] * inner_out[2]
        out[3] = inner_out[3]
        m = inner_out[4:10]
        A = np.array([[m[0], m[3], m[4]], [m[3], m[1], m[5]], [m[4], m[5], m[2]]])
        AB = C @ A @ C.T
        out[4], out[5], out[6] = AB[0, 0], AB[1, 1], AB[2, 2]
        out[7], out[8], out[9] = AB[0, 1], AB[0, 2], AB[1, 2]
        Om = p[SPEED]
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        we1, we2, we3 = w[1] * e3 - w[2] * e2, w[2] * e1 - w[0] * e3, w[0] * e2 - w[1] * e1
        for i in range(3):
            out[10 + i] = (C[i, 0] * inner_out[10] + C[i, 1] * inner_out[11]
                           + C[i, 2] * inner_out[12]
                           + Om * (AB[i, 0] * we1 + AB[i, 1] * we2 + AB[i, 2] * we3))
        return C, wR, AB

    def forces(t, x, p, w, out):
        to_body(t, x, p, w, out)

    def rates(t, x, p, w, wd, dx, power):
        out = np.empty(N_FORCES)
        C, wR, AB = to_body(t, x, p, w, out)
        Om = p[SPEED]
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        a1 = wd[0] + Om * (w[1] * e3 - w[2] * e2)
        a2 = wd[1] + Om * (w[2] * e1 - w[0] * e3)
        a3 = wd[2] + Om * (w[0] * e2 - w[1] * e1)
        aR = np.empty(3)
        for i in range(3):
            aR[i] = C[0, i] * a1 + C[1, i] * a2 + C[2, i] * a3
        r_in(t, x[:nx], p[HEAD:], wR, aR, dx[:nx], power)
        dx[nx] = Om
        # the motor drives the device round: Omega e . (dh/dt)_N, (dh/dt)_N = -A_d w' - b_d
        dh1 = -(AB[0, 0] * wd[0] + AB[0, 1] * wd[1] + AB[0, 2] * wd[2]) - out[10]
        dh2 = -(AB[1, 0] * wd[0] + AB[1, 1] * wd[1] + AB[1, 2] * wd[2]) - out[11]
        dh3 = -(AB[2, 0] * wd[0] + AB[2, 1] * wd[1] + AB[2, 2] * wd[2]) - out[12]
        power[0] += Om * (e1 * dh1 + e2 * dh2 + e3 * dh3)

    ncp_in = N_COUPLING + 3 * nx
    c_in = compiled.coupling

    def coupling(t, x, p, w, out):
        """The device's COUPLING numbers in B components (module docstring)."""
        C, wR = frame(x, p, w)
        q = np.empty(ncp_in)
        c_in(t, x[:nx], p[HEAD:], wR, q)
        Om = p[SPEED]
        e = (p[AXIS], p[AXIS + 1], p[AXIS + 2])
        we = (w[1] * e[2] - w[2] * e[1], w[2] * e[0] - w[0] * e[2], w[0] * e[1] - w[1] * e[0])
        KR = np.empty((3, 3))
        CR = np.empty((3, 3))
        for r in range(3):
            for s in range(3):
                KR[r, s] = q[CP_K + 3 * r + s]
        o = CP_COMPLIANCE
        CR[0, 0], CR[1, 1], CR[2, 2] = q[o], q[o + 1], q[o + 2]
        CR[0, 1] = CR[1, 0] = q[o + 3]
        CR[0, 2] = CR[2, 0] = q[o + 4]
        CR[1, 2] = CR[2, 1] = q[o + 5]
        KB = C @ KR @ C.T
        CB = C @ CR @ C.T
        for i in range(3):
            out[CP_POSITION + i] = (C[i, 0] * q[CP_POSITION] + C[i, 1] * q[CP_POSITION + 1]
                                    + C[i, 2] * q[CP_POSITION + 2])
            out[CP_VELOCITY + i] = (C[i, 0] * q[CP_VELOCITY] + C[i, 1] * q[CP_VELOCITY + 1]
                                    + C[i, 2] * q[CP_VELOCITY + 2])
            # a = C (c_R + K_R alpha_R) with alpha_R = C^T (w' + Omega w x e)
            out[CP_ACCELERATION + i] = (
                C[i, 0] * q[CP_ACCELERATION] + C[i, 1] * q[CP_ACCELERATION + 1]
                + C[i, 2] * q[CP_ACCELERATION + 2]
                + Om * (KB[i, 0] * we[0] + KB[i, 1] * we[1] + KB[i, 2] * we[2]))
            for j in range(3):
                out[CP_K + 3 * i + j] = KB[i, j]
            # the motor's extra power: -Omega e . (K^T phi) = (-Omega K e) . phi
            out[CP_POWER + i] = (C[i, 0] * q[CP_POWER] + C[i, 1] * q[CP_POWER + 1]
                                 + C[i, 2] * q[CP_POWER + 2]
                                 - Om * (KB[i, 0] * e[0] + KB[i, 1] * e[1] + KB[i, 2] * e[2]))
        out[o], out[o + 1], out[o + 2] = CB[0, 0], CB[1, 1], CB[2, 2]
        out[o + 3], out[o + 4], out[o + 5] = CB[0, 1], CB[0, 2], CB[1, 2]
        d = CP_STATES_D             # D_B = D_R C^T; the rotor angle does not feel phi
        for j in range(nx):
            for s in range(3):
                out[d + 3 * j + s] = (q[d + 3 * j] * C[s, 0] + q[d + 3 * j + 1] * C[s, 1]
                                      + q[d + 3 * j + 2] * C[s, 2])
        for s in range(3):
            out[d + 3 * nx + s] = 0.0

    opts: Any = dict(fastmath=False, error_model="numpy", nogil=True)   # as the interface's
    frame = njit(**opts)(frame)
    to_body = njit(**opts)(to_body)
    name = f"OnRotor[{inner.__name__}]"
    body = {"__qualname__": name, "__module__": __name__, "inner": inner,
            "states": inner.states + ("rotor_angle",),
            "parameter_size": HEAD + inner.parameter_size,
            "forces": staticmethod(forces), "rates": staticmethod(rates),
            "translating": bool(inner.translating)}
    if inner.translating:
        body["coupling"] = staticmethod(coupling)
    cls = type(name, (OnRotor,), body)
    return dataclass(frozen=True)(cls)
