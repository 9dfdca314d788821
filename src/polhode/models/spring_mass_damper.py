"""Spring-mass nutation damper: a point mass on a spring and a dashpot along a body-fixed
direction, at an offset from the centre of mass (the classic translational nutation damper;
Basilisk's ``LinearSpringMassDamper`` has the same physics).

Built on the model interface (:mod:`polhode.models.interface`) alone, in this one file: it is
also the interface's worked example (``docs/models/interface.md``). B components, SI. The mass
moves along the unit direction ``e`` through the point ``r0`` (m, from the hub's centre of mass:
:mod:`polhode.models.coupling` says what the hub is): ``rho = r0 + x e``. For a mass m on a hub
of mass M the motion about the system's centre of mass is that of the hub (inertia ``I`` about
its own centre of mass) and a particle of the reduced mass ``mu = m M / (m + M)`` at ``rho`` (the
two-body reduction; Hughes, *Spacecraft Attitude Dynamics*, 2nd ed., 2004, ch. 8), so:

* momentum ``h = mu rho x u`` with ``u = v e + w x rho`` (N m s), so ``h = J_p w + mu v n``
  with ``J_p = mu (|rho|^2 Id - rho rho^T)`` and ``n = rho x e``;
* energy ``E = 1/2 mu |u|^2 + 1/2 k x^2`` (J);
* along ``e`` (Newton): ``mu (v' + n . w' + e . (w x (w x rho))) = -k x - c v``, so
  ``v' = f - n . w'`` with ``f = (-k x - c v) / mu - e . (w x (w x rho))``;
* ``(dh/dt)_B = (J_p - mu n n^T) w' + J_p' w + mu f n`` with ``J_p' = mu (2 v (rho . e) Id -
  v (e rho^T + rho e^T))``, which gives the interface's ``A_d = -(J_p - mu n n^T)`` and
  ``b_d = -(w x h) - J_p' w - mu f n``; dissipated power ``c v^2`` (W);
* with other translating devices on the hub (:mod:`polhode.models.coupling`), a force ``phi``
  (N) on the mass adds ``e . phi / mu`` to ``v'``: its acceleration relative to the hub's centre
  of mass is ``a = c + K w' + C phi`` with ``c = f e + 2 v w x e + w x (w x rho)`` (m/s^2),
  ``K = [rho x]^T - e n^T`` (m) and ``C = e e^T / mu`` (1/kg) (its ``coupling``).

Independent checks (``tests/test_model_interface.py``): inertial H conserved and the energy
balance closed to 1e-10, a second formulation (the coupled 4x4 mass matrix, never eliminated,
integrated by scipy), the major-axis rule (slides 27-29) and the linearisation's verdicts.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as V
from .._jit import kernel
from .interface import (
    CP_STATES_D,
    Model,
    PointMass,
    block,
    check_scalars,
    coupling_coordinate,
    coupling_point,
    damping_from_ratio,
)

AXIS, POSITION, MASS, STIFFNESS, DAMPING, SIZE = block(axis=3, position=3, mass=1, stiffness=1,
                                                        damping=1)


@dataclass(frozen=True)
class SpringMassDamper(PointMass, Model):
    """A spring-mass nutation damper (module docstring for the equations).

    States: ``x`` (m) and ``v`` (m/s).

    Parameters
    ----------
    axis : (3,) array_like
        Direction e along which the mass moves, B components (normalised).
    position : (3,) array_like
        The point ``r0`` of its line at ``x = 0`` (the spring's rest), m, B components, from the
        hub's centre of mass (:mod:`polhode.models.coupling`).
    mass : float
        The moving mass m, kg, > 0.
    stiffness : float
        Spring k, N/m, >= 0.
    damping : float
        Dashpot c, N s/m, >= 0.
    damping_ratio : float, optional
        Instead of ``damping``: ``zeta = c / (2 sqrt(k mu))`` (``mu`` the reduced mass), the
        ratio to critical damping of the spring-mass oscillator
        (:func:`~polhode.models.interface.damping_from_ratio`).
    x0, v0 : float
        Initial displacement (m) and rate (m/s) along ``axis``.
    spacecraft_mass : float, optional
        The hub's mass M, kg: the spacecraft without the moving masses of all its translating
        devices (the same number on each; :mod:`polhode.models.coupling`); the dynamics use
        the reduced mass ``m M / (m + M)`` and, with other translating devices, their exact
        coupling. Default: the hub much heavier than the mass (``mu = m``).
    """

    axis: tuple
    position: tuple
    mass: float
    stiffness: float = 0.0
    damping: float = 0.0
    x0: float = 0.0
    v0: float = 0.0
    spacecraft_mass: float | None = None
    damping_ratio: float | None = None

    states = ("x", "v")
    parameter_size = SIZE
    file_table = "spring_mass_dampers"
    file_fields = {"axis": "vector", "position": "vector", "mass": "number",
                   "stiffness": "number", "damping": "number", "x0": "number", "v0": "number",
                   "spacecraft_mass": "number", "damping_ratio": "number"}

    def __post_init__(self):
        object.__setattr__(self, "axis", tuple(
            float(v) for v in V.axis(self.axis, "spring_mass_damper.axis")))
        object.__setattr__(self, "position", tuple(
            float(v) for v in V.vector3(self.position, "spring_mass_damper.position")))
        check_scalars(self, "spring_mass_damper", mass="positive", stiffness="nonnegative",
                      damping="nonnegative", x0="finite", v0="finite",
                      spacecraft_mass="positive or None")
        damping_from_ratio(self, "spring_mass_damper", self.reduced_mass)

    def parameter_values(self) -> np.ndarray:
        return np.concatenate([self.axis, self.position,
                               [self.reduced_mass, self.stiffness, self.damping]])

    def initial_state(self) -> np.ndarray:
        return np.array([self.x0, self.v0])

    def rotated(self, R) -> SpringMassDamper:
        R = np.asarray(R, dtype=float)
        return SpringMassDamper(tuple(R @ np.asarray(self.axis)),
                                tuple(R @ np.asarray(self.position)), self.mass, self.stiffness,
                                self.damping, self.x0, self.v0, self.spacecraft_mass)

    @staticmethod
    def forces(t, x, p, w, out):
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        mu, k = p[MASS], p[STIFFNESS]
        X, V = x[0], x[1]
        (r1, r2, r3, n1, n2, n3, wr1, wr2, wr3, _, _, _, f) = _kinematics(x, p, w)
        u1, u2, u3 = V * e1 + wr1, V * e2 + wr2, V * e3 + wr3
        h1, h2, h3 = mu * (r2 * u3 - r3 * u2), mu * (r3 * u1 - r1 * u3), mu * (r1 * u2 - r2 * u1)
        out[0], out[1], out[2] = h1, h2, h3
        out[3] = 0.5 * mu * (u1 * u1 + u2 * u2 + u3 * u3) + 0.5 * k * X * X
        rr = r1 * r1 + r2 * r2 + r3 * r3
        # A_d = -(J_p - mu n n^T), J_p = mu (|rho|^2 Id - rho rho^T): (xx, yy, zz, xy, xz, yz)
        out[4] = -mu * (rr - r1 * r1 - n1 * n1)
        out[5] = -mu * (rr - r2 * r2 - n2 * n2)
        out[6] = -mu * (rr - r3 * r3 - n3 * n3)
        out[7] = -mu * (-r1 * r2 - n1 * n2)
        out[8] = -mu * (-r1 * r3 - n1 * n3)
        out[9] = -mu * (-r2 * r3 - n2 * n3)
        # J_p' w = mu v (2 (rho . e) w - e (rho . w) - rho (e . w))
        re, rw, ew = r1 * e1 + r2 * e2 + r3 * e3, r1 * w[0] + r2 * w[1] + r3 * w[2], \
            e1 * w[0] + e2 * w[1] + e3 * w[2]
        g1 = mu * V * (2.0 * re * w[0] - e1 * rw - r1 * ew) + mu * f * n1
        g2 = mu * V * (2.0 * re * w[1] - e2 * rw - r2 * ew) + mu * f * n2
        g3 = mu * V * (2.0 * re * w[2] - e3 * rw - r3 * ew) + mu * f * n3
        out[10] = -(w[1] * h3 - w[2] * h2) - g1
        out[11] = -(w[2] * h1 - w[0] * h3) - g2
        out[12] = -(w[0] * h2 - w[1] * h1) - g3

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        (_, _, _, n1, n2, n3, _, _, _, _, _, _, f) = _kinematics(x, p, w)
        V = x[1]
        dx[0] = V
        dx[1] = f - (n1 * wd[0] + n2 * wd[1] + n3 * wd[2])
        power[0] = 0.0
        power[1] = 0.0
        power[2] = p[DAMPING] * V * V

    @staticmethod
    def coupling(t, x, p, w, out):
        e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        mu, V = p[MASS], x[1]
        (r1, r2, r3, n1, n2, n3, wr1, wr2, wr3, wwr1, wwr2, wwr3, f) = _kinematics(x, p, w)
        we1, we2, we3 = w[1] * e3 - w[2] * e2, w[2] * e1 - w[0] * e3, w[0] * e2 - w[1] * e1
        # u = v e + w x rho; c = f e + 2 v w x e + w x (w x rho)
        coupling_point(out, r1, r2, r3, V * e1 + wr1, V * e2 + wr2, V * e3 + wr3,
                       f * e1 + 2.0 * V * we1 + wwr1, f * e2 + 2.0 * V * we2 + wwr2,
                       f * e3 + 2.0 * V * we3 + wwr3)
        # mu v' + mu n . w' = mu f + e . phi: t = e, m = mu n, J = mu
        coupling_coordinate(out, e1, e2, e3, mu * n1, mu * n2, mu * n3, mu)
        d = CP_STATES_D          # D: x' does not change, v' by e . phi / mu
        out[d], out[d + 1], out[d + 2] = 0.0, 0.0, 0.0
        out[d + 3], out[d + 4], out[d + 5] = e1 / mu, e2 / mu, e3 / mu


@kernel
def _kinematics(x, p, w):
    """``(rho, n, w x rho, w x (w x rho), f)`` of the mass (m, m, m/s, m/s^2, m/s^2; B
    components) at the states ``x`` = (x, v) and body rate ``w`` (module docstring): ``rho = r0
    + x e``, ``n = rho x e``, ``f = (-k x - c v) / mu - e . (w x (w x rho))``."""
    e1, e2, e3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
    mu, k, c = p[MASS], p[STIFFNESS], p[DAMPING]
    X, V = x[0], x[1]
    r1, r2, r3 = p[POSITION] + X * e1, p[POSITION + 1] + X * e2, p[POSITION + 2] + X * e3
    n1, n2, n3 = r2 * e3 - r3 * e2, r3 * e1 - r1 * e3, r1 * e2 - r2 * e1      # rho x e
    wr1, wr2, wr3 = w[1] * r3 - w[2] * r2, w[2] * r1 - w[0] * r3, w[0] * r2 - w[1] * r1
    wwr1, wwr2, wwr3 = w[1] * wr3 - w[2] * wr2, w[2] * wr1 - w[0] * wr3, w[0] * wr2 - w[1] * wr1
    f = (-k * X - c * V) / mu - (e1 * wwr1 + e2 * wwr2 + e3 * wwr3)
    return r1, r2, r3, n1, n2, n3, wr1, wr2, wr3, wwr1, wwr2, wwr3, f
