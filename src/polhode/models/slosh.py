"""Propellant slosh: the equivalent spherical pendulum of a tank's first slosh mode, with
damping at its hinge (the lecture's "movimiento de combustible en el depósito", section
"Estabilidad del movimiento libre con disipación de energía").

The mechanical analogue (Abramson (ed.), *The Dynamic Behavior of Liquids in Moving Containers*,
NASA SP-106, 1966, ch. 6; Dodge, *The New Dynamic Behavior of Liquids in Moving Containers*,
SwRI, 2000, ch. 3 and 4): the liquid of a tank is a rigid part (fixed to the tank, part of the
hub's mass properties) and a sloshing mass ``m`` on a massless arm of length ``L`` hinged at a
point of the tank. ``m``, ``L`` and the hinge depend on the tank's shape and fill level (the
tables and formulas of the two references, e.g. for an upright cylinder of radius R filled to
depth h under an acceleration along its axis: ``m / m_liquid = 2 tanh(xi h / R) / (xi (xi^2 - 1)
h / R)`` and ``L = R / (xi tanh(xi h / R))``, ``xi = 1.8412``, Abramson sec. 6.2); they are this
model's inputs. The damping ``c`` stands for the liquid's viscous loss (for a bare tank, the
damping ratio of the first mode, Abramson ch. 4: give it as ``damping_ratio`` with the spin at
which it holds, ``c = 2 zeta mu L^2 w_n``, :meth:`SloshPendulum.centrifugal_frequency`); the
damping torque at the hinge is ``-c nu``,
``nu`` the arm's angular velocity relative to the body, so the dissipated power is ``c |nu|^2``
(Basilisk's issue #1484 was this term without the moment arm).

Coordinates, B components, SI: the arm's direction ``d(theta, phi) = cos phi (cos theta u + sin
theta v) + sin phi a``, ``u`` its rest direction, ``a`` the pole (perpendicular to ``u``), ``v =
a x u``: ``theta`` turns the arm about the pole, ``phi`` tilts it towards the pole. The angles
are singular where the arm points along ``+-a`` (``cos phi = 0``): choose the pole away from the
motion the pendulum will have (by default, the body axis furthest from ``u``, made
perpendicular to it).

With ``q = (theta, phi)``, bob at ``rho = hinge + L d`` and ``T_i = d rho / d q_i`` (orthogonal:
``G = T^T T = L^2 diag(cos^2 phi, 1)``), ``rho' = T q'`` relative to B and ``kappa`` the part of
``rho''`` quadratic in ``q'``; for a bob of mass m on a hub of mass M the motion about the
system's centre of mass is that of the hub and of a particle of the reduced mass ``mu = m M / (m
+ M)`` at ``rho`` (Hughes, *Spacecraft Attitude Dynamics*, 2nd ed., 2004, ch. 8):

* with other translating devices on the hub they are coupled exactly
  (:mod:`polhode.models.coupling`): a force ``phi`` (N) on the mass adds ``T_i . phi / (mu
  G_ii)`` to ``q_i''``; its acceleration relative to the hub's centre of mass is ``a = c + K w'
  + C phi``, ``c = T f + kappa + 2 w x rho' + w x (w x rho)`` (m/s^2), ``K = [rho x]^T - sum_i
  T_i N_i^T / G_ii`` (m), ``C = sum_i T_i T_i^T / (mu G_ii)`` (1/kg) (its ``coupling``);
* momentum ``h = mu rho x (rho' + w x rho)`` (N m s), energy ``E = 1/2 mu |rho' + w x rho|^2``
  (J); the restoring force is the centrifugal one of the body's rotation (polhode's vehicles do
  not accelerate; a spinner's slosh pendulum points outwards at rest);
* Newton's law for the bob projected on the arm's two free directions ``T_i`` (the arm's tension
  does no work): ``T_i . mu (rho'' + w' x rho + 2 w x rho' + w x (w x rho)) = -(c / L^2) T_i .
  rho'``, so ``q_i'' = f_i - N_i . w' / G_ii`` with ``N_i = rho x T_i`` and
  ``f_i = -T_i . (kappa + 2 w x rho' + w x (w x rho)) / G_ii - c q_i' / (mu L^2)``;
* ``(dh/dt)_B = mu (rho' x (w x rho) + rho x (rho'' + w' x rho + w x rho'))``, which gives the
  interface's ``A_d = -(J_p - mu sum_i N_i N_i^T / G_ii)``, ``J_p = mu (|rho|^2 Id - rho
  rho^T)``, and ``b_d = -(w x h) - g``, ``g = mu (rho' x (w x rho) + rho x (T f + kappa + w x
  rho'))``; dissipated power ``c |rho'|^2 / L^2 = c (cos^2 phi theta'^2 + phi'^2)`` (W).

Independent checks (``tests/test_slosh.py``): inertial H conserved and the energy balance closed
to 1e-10; a second formulation (Lagrange's equations, the q-derivatives by complex step, the
coupled 5x5 system solved by numpy and integrated by scipy); the planar limit against the
pendulum damper (:mod:`polhode.models.pendulum_damper`) to round-off; the
spherical pendulum's two natural frequencies on a spinner (the centrifugal pendulum, Den Hartog,
*Mechanical Vibrations*, 1956, sec. 5.8); the major-axis rule (slides 27-29).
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
    damping_from_frequency,
)

HINGE, REST, POLE, LENGTH, MASS, DAMPING, SIZE = block(hinge=3, rest=3, pole=3, length=1, mass=1,
                                                       damping=1)


def default_pole(rest):
    """The unit vector perpendicular to ``rest`` nearest the body axis furthest from it."""
    rest = np.asarray(rest, dtype=float)
    e = np.eye(3)[int(np.argmin(np.abs(rest)))]
    a = e - (e @ rest) * rest
    return a / np.linalg.norm(a)


@dataclass(frozen=True)
class SloshPendulum(PointMass, Model):
    """The spherical-pendulum model of a tank's first slosh mode (module docstring).

    States: ``theta``, ``phi`` (rad) and their rates (rad/s).

    Parameters
    ----------
    hinge : (3,) array_like
        The pendulum's hinge point, m, B components, from the hub's centre of mass (the hub
        includes the tank and the liquid's rigid part).
    rest : (3,) array_like
        Direction of the arm at rest, hinge to the sloshing mass, B components (normalised):
        on a spinner, away from the spin axis.
    length : float
        Arm length L, m, > 0 (from the fill level: module docstring).
    mass : float
        Sloshing mass m, kg, > 0 (from the fill level).
    damping : float
        Viscous damping c at the hinge, N m s/rad, >= 0 (torque ``-c nu``).
    spacecraft_mass : float, optional
        The hub's mass M (with the tank and the liquid's rigid part, without the moving masses
        of all the translating devices: the same on each; :mod:`polhode.models.coupling`), kg;
        the dynamics use the reduced mass ``m M / (m + M)``. Default: a hub much heavier than
        the sloshing mass (``mu = m``).
    pole : (3,) array_like, optional
        The pole ``a`` of the angles (its part perpendicular to ``rest``, normalised), where they
        are singular. Default: :func:`default_pole`.
    theta0, phi0 : float
        Initial angles, rad.
    theta_rate0, phi_rate0 : float
        Initial angle rates, rad/s.
    damping_ratio : float, optional
        Instead of ``damping``: the ratio ``zeta`` to critical damping of the pendulum's swing in
        a steady spin at ``spin_rate`` about ``spin_axis`` (both required with it; a slosh
        pendulum has no spring, its stiffness is the spin's): ``c = 2 zeta mu L^2 w_n``,
        ``w_n`` = :meth:`centrifugal_frequency`
        (:func:`~polhode.models.interface.damping_from_frequency`).
    spin_rate : float, optional
        The spin rate Omega, rad/s (> 0), at which ``damping_ratio`` is stated.
    spin_axis : (3,) array_like, optional
        The spin axis of ``damping_ratio``, B components (normalised), through the hub's centre
        of mass.
    """

    hinge: tuple
    rest: tuple
    length: float
    mass: float
    damping: float = 0.0
    spacecraft_mass: float | None = None
    pole: tuple | None = None
    theta0: float = 0.0
    phi0: float = 0.0
    theta_rate0: float = 0.0
    phi_rate0: float = 0.0
    damping_ratio: float | None = None
    spin_rate: float | None = None
    spin_axis: tuple | None = None

    states = ("theta", "phi", "theta_rate", "phi_rate")
    parameter_size = SIZE
    file_table = "slosh_pendulums"
    file_fields = {"hinge": "vector", "rest": "vector", "length": "number", "mass": "number",
                   "damping": "number", "spacecraft_mass": "number", "pole": "vector",
                   "theta0": "angle", "phi0": "angle", "theta_rate0": "rate",
                   "phi_rate0": "rate", "damping_ratio": "number", "spin_rate": "rate",
                   "spin_axis": "vector"}

    def __post_init__(self):
        hinge = V.vector3(self.hinge, "slosh_pendulum.hinge")
        rest = V.axis(self.rest, "slosh_pendulum.rest")
        if self.pole is None:
            pole = default_pole(rest)
        else:
            given = V.axis(self.pole, "slosh_pendulum.pole")
            pole = given - (given @ rest) * rest
            if not np.linalg.norm(pole) > 1e-6:
                raise ValueError("slosh_pendulum.pole: must not be parallel to rest "
                                 f"{rest.tolist()} (the angles are singular at the pole), got "
                                 f"{np.asarray(self.pole).tolist()}")
            pole = pole / np.linalg.norm(pole)
        for name, v in (("hinge", hinge), ("rest", rest), ("pole", pole)):
            object.__setattr__(self, name, tuple(float(c) for c in v))
        check_scalars(self, "slosh_pendulum", length="positive", mass="positive",
                      damping="nonnegative", spacecraft_mass="positive or None",
                      theta0="finite", phi0="finite", theta_rate0="finite", phi_rate0="finite")
        if not abs(np.cos(self.phi0)) > 1e-6:
            raise ValueError(f"slosh_pendulum.phi0: {self.phi0:g} rad puts the arm on the pole, "
                             "where the angles are singular; choose another pole")
        if self.damping_ratio is None:
            for name in ("spin_rate", "spin_axis"):
                if getattr(self, name) is not None:
                    raise ValueError(f"slosh_pendulum.{name}: the spin at which damping_ratio "
                                     "is stated; give damping_ratio with it, or leave it out")
            return
        damping_from_frequency(self, "slosh_pendulum", self.reduced_mass * self.length ** 2,
                               self.centrifugal_frequency)
        object.__setattr__(self, "spin_rate", None)     # now in damping, as damping_ratio
        object.__setattr__(self, "spin_axis", None)

    def centrifugal_frequency(self) -> float:
        """``w_n = Omega sqrt(r_h / L)`` (rad/s): the natural frequency of the pendulum in a
        steady spin at ``spin_rate`` Omega about ``spin_axis`` (through the hub's centre of mass),
        ``r_h`` (m) the hinge's distance from that axis and the arm at rest pointing away from it.

        It is the pendulum analogue's ``w^2 = g / L`` of a tank under the steady acceleration g
        (Abramson (ed.), NASA SP-106, 1966, sec. 6.2; Dodge, SwRI 2000, ch. 3) with g the
        centrifugal acceleration ``Omega^2 r_h`` at the hinge: exactly the swing in the spin
        plane, the centrifugal pendulum ``Omega sqrt(R / L)`` (Den Hartog, *Mechanical
        Vibrations*, 4th ed., 1956, sec. 5.8), on a hub much heavier than the bob. The swing
        across the spin plane has ``Omega sqrt(1 + r_h / L)`` (the field ``Omega^2 (r_h + L)``
        at the bob), so the same ``c`` gives it the ratio ``zeta sqrt(r_h / (r_h + L))``; the
        hub's own motion shifts both by the order of ``mu r_h^2 / I``. Raises, naming the field,
        without a spin or where the rest direction is not the pendulum's equilibrium in it."""
        if self.spin_rate is None or self.spin_axis is None:
            missing = "spin_rate" if self.spin_rate is None else "spin_axis"
            raise ValueError(f"slosh_pendulum.{missing}: damping_ratio needs the steady spin at "
                             "which it is stated (spin_rate, rad/s, and spin_axis): a slosh "
                             "pendulum has no spring, its frequency is the spin's centrifugal "
                             "one; give both, or give damping instead")
        rate = V.scalar(self.spin_rate, "slosh_pendulum.spin_rate", positive=True)
        s = V.axis(self.spin_axis, "slosh_pendulum.spin_axis")
        hinge, rest = np.asarray(self.hinge), np.asarray(self.rest)
        radial = hinge - (hinge @ s) * s
        r_h = float(np.linalg.norm(radial))
        if not r_h > 1e-9 * self.length:
            raise ValueError("slosh_pendulum.hinge: on the spin axis of damping_ratio "
                             f"{s.tolist()}: no centrifugal stiffness there (w_n = 0); give "
                             "damping instead")
        if not float(rest @ radial) / r_h > 1.0 - 1e-9:
            raise ValueError(f"slosh_pendulum.rest: {rest.tolist()} is not the pendulum's rest "
                             f"in a spin about {s.tolist()} (the arm points away from the spin "
                             f"axis, along {(radial / r_h).tolist()}), so damping_ratio cannot "
                             "be stated there; give damping instead")
        return rate * float(np.sqrt(r_h / self.length))

    def parameter_values(self) -> np.ndarray:
        return np.concatenate([self.hinge, self.rest, self.pole,
                               [self.length, self.reduced_mass, self.damping]])

    def initial_state(self) -> np.ndarray:
        return np.array([self.theta0, self.phi0, self.theta_rate0, self.phi_rate0])

    def rotated(self, R) -> SloshPendulum:
        R = np.asarray(R, dtype=float)
        return SloshPendulum(tuple(R @ np.asarray(self.hinge)), tuple(R @ np.asarray(self.rest)),
                             self.length, self.mass, self.damping, self.spacecraft_mass,
                             tuple(R @ np.asarray(self.pole)), self.theta0, self.phi0,
                             self.theta_rate0, self.phi_rate0)

    @staticmethod
    def forces(t, x, p, w, out):
        mu = p[MASS]
        (r1, r2, r3, d1, d2, d3, T11, T12, T13, T21, T22, T23, G1, G2,
         k1, k2, k3, f1, f2, a1, a2, a3, b1, b2, b3,
         wr1, wr2, wr3, wd1, wd2, wd3, _, _, _) = _kinematics(x, p, w)
        s1, s2, s3 = d1 + wr1, d2 + wr2, d3 + wr3                      # bob velocity (N)
        h1, h2, h3 = mu * (r2 * s3 - r3 * s2), mu * (r3 * s1 - r1 * s3), mu * (r1 * s2 - r2 * s1)
        out[0], out[1], out[2] = h1, h2, h3
        out[3] = 0.5 * mu * (s1 * s1 + s2 * s2 + s3 * s3)
        # N_i = rho x T_i: a, b
        qa, qb = mu / G1, mu / G2
        rr = r1 * r1 + r2 * r2 + r3 * r3
        # A_d = -(J_p - mu sum_i N_i N_i^T / G_ii): (xx, yy, zz, xy, xz, yz)
        out[4] = -(mu * (rr - r1 * r1) - qa * a1 * a1 - qb * b1 * b1)
        out[5] = -(mu * (rr - r2 * r2) - qa * a2 * a2 - qb * b2 * b2)
        out[6] = -(mu * (rr - r3 * r3) - qa * a3 * a3 - qb * b3 * b3)
        out[7] = -(-mu * r1 * r2 - qa * a1 * a2 - qb * b1 * b2)
        out[8] = -(-mu * r1 * r3 - qa * a1 * a3 - qb * b1 * b3)
        out[9] = -(-mu * r2 * r3 - qa * a2 * a3 - qb * b2 * b3)
        # g = mu (rho' x (w x rho) + rho x (T f + kappa + w x rho'))
        z1 = T11 * f1 + T21 * f2 + k1 + wd1
        z2 = T12 * f1 + T22 * f2 + k2 + wd2
        z3 = T13 * f1 + T23 * f2 + k3 + wd3
        g1 = mu * ((d2 * wr3 - d3 * wr2) + (r2 * z3 - r3 * z2))
        g2 = mu * ((d3 * wr1 - d1 * wr3) + (r3 * z1 - r1 * z3))
        g3 = mu * ((d1 * wr2 - d2 * wr1) + (r1 * z2 - r2 * z1))
        out[10] = -(w[1] * h3 - w[2] * h2) - g1
        out[11] = -(w[2] * h1 - w[0] * h3) - g2
        out[12] = -(w[0] * h2 - w[1] * h1) - g3

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        (_, _, _, d1, d2, d3, _, _, _, _, _, _, G1, G2,
         _, _, _, f1, f2, a1, a2, a3, b1, b2, b3,
         _, _, _, _, _, _, _, _, _) = _kinematics(x, p, w)
        dx[0] = x[2]
        dx[1] = x[3]
        dx[2] = f1 - (a1 * wd[0] + a2 * wd[1] + a3 * wd[2]) / G1
        dx[3] = f2 - (b1 * wd[0] + b2 * wd[1] + b3 * wd[2]) / G2
        L = p[LENGTH]
        power[0] = 0.0
        power[1] = 0.0
        power[2] = p[DAMPING] * (d1 * d1 + d2 * d2 + d3 * d3) / (L * L)

    @staticmethod
    def coupling(t, x, p, w, out):
        mu = p[MASS]
        (r1, r2, r3, d1, d2, d3, T11, T12, T13, T21, T22, T23, G1, G2,
         k1, k2, k3, f1, f2, a1, a2, a3, b1, b2, b3,
         wr1, wr2, wr3, wv1, wv2, wv3, ww1, ww2, ww3) = _kinematics(x, p, w)
        # rho'' = T q'' + kappa: c = T f + kappa + 2 w x rho' + w x (w x rho)
        coupling_point(out, r1, r2, r3, d1 + wr1, d2 + wr2, d3 + wr3,
                       T11 * f1 + T21 * f2 + k1 + 2.0 * wv1 + ww1,
                       T12 * f1 + T22 * f2 + k2 + 2.0 * wv2 + ww2,
                       T13 * f1 + T23 * f2 + k3 + 2.0 * wv3 + ww3)
        # mu G_i q_i'' + mu N_i . w' = Q_i + T_i . phi, N_i = rho x T_i (T_1 . T_2 = 0)
        J1, J2 = mu * G1, mu * G2
        coupling_coordinate(out, T11, T12, T13, mu * a1, mu * a2, mu * a3, J1)
        coupling_coordinate(out, T21, T22, T23, mu * b1, mu * b2, mu * b3, J2)
        d = CP_STATES_D
        for j in range(6):
            out[d + j] = 0.0
        out[d + 6], out[d + 7], out[d + 8] = T11 / J1, T12 / J1, T13 / J1
        out[d + 9], out[d + 10], out[d + 11] = T21 / J2, T22 / J2, T23 / J2


@kernel
def _kinematics(x, p, w):
    """``(rho, rho', T_1, T_2, G_11, G_22, kappa, f, N_1, N_2, w x rho, w x rho', w x (w x
    rho))`` of the bob (m, m/s, m, m, m^2, m^2, m/s^2, rad/s^2, m^2, m^2, m/s, m/s^2, m/s^2; B
    components) at the states ``x`` = (theta, phi, theta', phi') and body rate ``w`` (module
    docstring), what ``forces``, ``rates`` and ``coupling`` share."""
    u1, u2, u3 = p[REST], p[REST + 1], p[REST + 2]
    a1, a2, a3 = p[POLE], p[POLE + 1], p[POLE + 2]
    L, mu, c = p[LENGTH], p[MASS], p[DAMPING]
    th, ph, thd, phd = x[0], x[1], x[2], x[3]
    ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
    v1, v2, v3 = a2 * u3 - a3 * u2, a3 * u1 - a1 * u3, a1 * u2 - a2 * u1
    e1, e2, e3 = ct * u1 + st * v1, ct * u2 + st * v2, ct * u3 + st * v3          # e(theta)
    q1, q2, q3 = ct * v1 - st * u1, ct * v2 - st * u2, ct * v3 - st * u3          # de/dtheta
    D1, D2, D3 = cp * e1 + sp * a1, cp * e2 + sp * a2, cp * e3 + sp * a3          # the arm, unit
    r1, r2, r3 = p[HINGE] + L * D1, p[HINGE + 1] + L * D2, p[HINGE + 2] + L * D3
    T11, T12, T13 = L * cp * q1, L * cp * q2, L * cp * q3                         # d rho / d theta
    T21, T22, T23 = L * (cp * a1 - sp * e1), L * (cp * a2 - sp * e2), L * (cp * a3 - sp * e3)
    G1, G2 = L * L * cp * cp, L * L
    d1, d2, d3 = T11 * thd + T21 * phd, T12 * thd + T22 * phd, T13 * thd + T23 * phd
    # kappa: the part of rho'' quadratic in the rates
    m1, m2 = -2.0 * L * sp * thd * phd, -L * cp * thd * thd
    k1 = m1 * q1 + m2 * e1 - L * phd * phd * D1
    k2 = m1 * q2 + m2 * e2 - L * phd * phd * D2
    k3 = m1 * q3 + m2 * e3 - L * phd * phd * D3
    wr1, wr2, wr3 = w[1] * r3 - w[2] * r2, w[2] * r1 - w[0] * r3, w[0] * r2 - w[1] * r1
    wv1, wv2, wv3 = w[1] * d3 - w[2] * d2, w[2] * d1 - w[0] * d3, w[0] * d2 - w[1] * d1
    ww1, ww2, ww3 = w[1] * wr3 - w[2] * wr2, w[2] * wr1 - w[0] * wr3, w[0] * wr2 - w[1] * wr1
    z1, z2, z3 = k1 + 2.0 * wv1 + ww1, k2 + 2.0 * wv2 + ww2, k3 + 2.0 * wv3 + ww3
    cl = c / (mu * L * L)
    f1 = -(T11 * z1 + T12 * z2 + T13 * z3) / G1 - cl * thd
    f2 = -(T21 * z1 + T22 * z2 + T23 * z3) / G2 - cl * phd
    # N_i = rho x T_i
    n11, n12, n13 = r2 * T13 - r3 * T12, r3 * T11 - r1 * T13, r1 * T12 - r2 * T11
    n21, n22, n23 = r2 * T23 - r3 * T22, r3 * T21 - r1 * T23, r1 * T22 - r2 * T21
    return (r1, r2, r3, d1, d2, d3, T11, T12, T13, T21, T22, T23, G1, G2, k1, k2, k3, f1, f2,
            n11, n12, n13, n21, n22, n23, wr1, wr2, wr3, wv1, wv2, wv3, ww1, ww2, ww3)
