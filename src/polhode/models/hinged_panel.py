"""Flexible appendage, first mode: a rigid panel on a hinge with a torsional spring and damping
(a solar array or a whip antenna bending at its root; the lecture's "efectos de flexibilidad").

Built on the model interface (:mod:`polhode.models.interface`); B components, SI. The hinge is at
``hinge`` (m, from the hub's centre of mass; :mod:`polhode.models.coupling`), its axis is the
unit vector ``a``; the panel's centre of mass lies at the distance ``L`` from the hinge along
``u`` at ``theta = 0`` (``u`` perpendicular to ``a``), and the panel (mass m, inertia ``J0``
about its own centre of mass, B components at ``theta = 0``) turns about ``a``. With
``R(theta)`` the rotation by ``theta`` about ``a`` and ``A`` the cross-product matrix of ``a``:

* ``r = R u L``, centre of mass at ``rho = hinge + r``, ``t = a x r``, ``rho' = theta' t``;
  ``J = R J0 R^T`` (so ``J' = theta' (A J - J A)``); the panel's rate ``w_p = w + theta' a``;
  reduced mass ``mu = m M / (m + M)`` for the translation (as :mod:`.pendulum_damper`);
* momentum ``h = mu rho x (rho' + w x rho) + J w_p = (J_p + J) w + theta' m_v`` with
  ``J_p = mu (|rho|^2 Id - rho rho^T)``, ``n = rho x t`` and ``m_v = mu n + J a``;
  energy ``E = 1/2 mu |rho' + w x rho|^2 + 1/2 w_p . J w_p + 1/2 k theta^2``;
* the hinge, by Lagrange's equation for the true coordinate ``theta`` (the hub's rates are
  quasi-velocities that do not depend on it; Meirovitch, *Methods of Analytical Dynamics*,
  1970, ch. 4): ``J_theta theta'' + m_v . w' = Q`` with ``J_theta = mu L^2 + a . J0 a`` and
  ``Q = -k theta - c theta' - m_v' . w + mu u . (w x t - theta' r) + a . (J w_p x w_p)``,
  ``m_v' = -mu theta' rho x r + theta' a x (J a)``; so ``theta'' = f - m_v . w' / J_theta``,
  ``f = Q / J_theta``;
* ``(dh/dt)_B = (J_p + J - m_v m_v^T / J_theta) w' + (J_p' + J') w + f m_v + theta' m_v'``,
  ``J_p' w = mu (2 (rho . rho') w - rho' (rho . w) - rho (rho' . w))``: the interface's
  ``A_d = -(J_p + J - m_v m_v^T / J_theta)`` and ``b_d = -(w x h)`` minus the rest;
  dissipated power ``c theta'^2`` (W);
* with other translating devices on the hub (:mod:`polhode.models.coupling`), a force ``phi``
  (N) at the panel's centre of mass adds ``t . phi / J_theta`` to ``theta''``; the centre of
  mass's acceleration relative to the hub's is ``a = c + K w' + C phi``, ``c = f t - theta'^2 r
  + 2 w x rho' + w x (w x rho)`` (m/s^2), ``K = [rho x]^T - t m_v^T / J_theta`` (m), ``C = t t^T
  / J_theta`` (1/kg) (its ``coupling``).

With ``J0 = 0`` this is :class:`~polhode.models.pendulum_damper.PendulumDamper` (the point
bob), a check in ``tests/test_hinged_panel.py``, with the energy balance, inertial H, a
complex-step Lagrange formulation integrated by scipy and the torsional pendulum's frequency
``sqrt(k / J_theta)`` on a heavy, still hub.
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
from .pendulum_damper import HINGE_FILE_FIELDS, check_hinge

HINGE, AXIS, ARM, LENGTH, MASS, STIFFNESS, DAMPING, INERTIA, SIZE = block(
    hinge=3, axis=3, arm=3, length=1, mass=1, stiffness=1, damping=1, inertia=6)


@dataclass(frozen=True)
class HingedPanel(PointMass, Model):
    """A rigid panel on a hinge with a torsional spring and damping (module docstring).

    States: ``theta`` (rad), ``rate`` (rad/s).

    Parameters
    ----------
    hinge : (3,) array_like
        Hinge point, m, B components, from the hub's centre of mass (the panel is not part of
        the hub: :mod:`polhode.models.coupling`).
    axis : (3,) array_like
        Hinge axis, B components (normalised); ``theta`` turns about it.
    arm : (3,) array_like
        Direction from the hinge to the panel's centre of mass at ``theta = 0`` (the spring's
        rest); its part perpendicular to ``axis`` is used.
    length : float
        Hinge to the panel's centre of mass, m, >= 0.
    mass : float
        Panel mass, kg, > 0.
    inertia : (3,) or (3, 3) array_like
        The panel's inertia about its own centre of mass, kg m^2, B components at
        ``theta = 0`` (three moments for a diagonal tensor); positive definite.
    stiffness, damping : float
        Torsional spring k (N m/rad) and damping c (N m s/rad) at the hinge, >= 0.
    spacecraft_mass : float, optional
        The hub's mass, kg (the reduced mass of the translation; the same on every translating
        device of the spacecraft: :mod:`polhode.models.coupling`).
    theta0, rate0 : float
        Initial angle (rad) and rate (rad/s) relative to the body.
    damping_ratio : float, optional
        Instead of ``damping``: ``zeta = c / (2 sqrt(k J_theta))``, the ratio to critical
        damping of the panel on its torsional spring with the hub held still (its cantilevered
        first mode, the one a modal test on a fixed base measures), ``J_theta`` =
        :attr:`hinge_inertia` from the hinge equation (module docstring; with the reduced mass)
        (:func:`~polhode.models.interface.damping_from_ratio`). On a free hub the mode's
        frequency and ratio grow by the hub's reaction, of the order of ``|m_v|^2 / (J_theta
        I)``.
    """

    hinge: tuple
    axis: tuple
    arm: tuple
    length: float
    mass: float
    inertia: tuple
    stiffness: float = 0.0
    damping: float = 0.0
    spacecraft_mass: float | None = None
    theta0: float = 0.0
    rate0: float = 0.0
    damping_ratio: float | None = None

    states = ("theta", "rate")
    parameter_size = SIZE
    file_table = "hinged_panels"
    file_fields = {**HINGE_FILE_FIELDS, "inertia": "inertia", "damping_ratio": "number"}

    def __post_init__(self):
        check_hinge(self, "hinged_panel")
        J = V.inertia_tensor(self.inertia, "hinged_panel.inertia")
        object.__setattr__(self, "inertia", tuple(map(tuple, J.tolist())))
        check_scalars(self, "hinged_panel", length="nonnegative", mass="positive",
                      stiffness="nonnegative", damping="nonnegative",
                      spacecraft_mass="positive or None", theta0="finite", rate0="finite")
        damping_from_ratio(self, "hinged_panel", self.hinge_inertia)

    @property
    def hinge_inertia(self) -> float:
        """``J_theta = mu L^2 + a . J0 a`` (kg m^2), the inertia about the hinge axis."""
        a = np.asarray(self.axis)
        return self.reduced_mass * self.length ** 2 + float(a @ np.asarray(self.inertia) @ a)

    def parameter_values(self) -> np.ndarray:
        J = np.asarray(self.inertia)
        return np.concatenate([self.hinge, self.axis, self.arm,
                               [self.length, self.reduced_mass, self.stiffness, self.damping],
                               [J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]]])

    def initial_state(self) -> np.ndarray:
        return np.array([self.theta0, self.rate0])

    def rotated(self, R) -> HingedPanel:
        R = np.asarray(R, dtype=float)
        return HingedPanel(tuple(R @ np.asarray(self.hinge)), tuple(R @ np.asarray(self.axis)),
                           tuple(R @ np.asarray(self.arm)), self.length, self.mass,
                           R @ np.asarray(self.inertia) @ R.T, self.stiffness, self.damping,
                           self.spacecraft_mass, self.theta0, self.rate0)

    @staticmethod
    def forces(t, x, p, w, out):
        (r1, r2, r3, x1, x2, x3, d1, d2, d3, m1, m2, m3, f, jt,
         j00, j11, j22, j01, j02, j12, _, _, _,
         wr1, wr2, wr3, _, _, _, _, _, _) = _kinematics(x, p, w)
        mu, k, thd = p[MASS], p[STIFFNESS], x[1]
        a1, a2, a3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        s1, s2, s3 = d1 + wr1, d2 + wr2, d3 + wr3                   # centre-of-mass velocity
        p1, p2, p3 = w[0] + thd * a1, w[1] + thd * a2, w[2] + thd * a3    # panel rate w_p
        jp1 = j00 * p1 + j01 * p2 + j02 * p3
        jp2 = j01 * p1 + j11 * p2 + j12 * p3
        jp3 = j02 * p1 + j12 * p2 + j22 * p3
        h1 = mu * (r2 * s3 - r3 * s2) + jp1
        h2 = mu * (r3 * s1 - r1 * s3) + jp2
        h3 = mu * (r1 * s2 - r2 * s1) + jp3
        out[0], out[1], out[2] = h1, h2, h3
        out[3] = (0.5 * mu * (s1 * s1 + s2 * s2 + s3 * s3)
                  + 0.5 * (p1 * jp1 + p2 * jp2 + p3 * jp3) + 0.5 * k * x[0] * x[0])
        rr = r1 * r1 + r2 * r2 + r3 * r3
        q = 1.0 / jt
        # A_d = -(J_p + J - m_v m_v^T / J_theta): (xx, yy, zz, xy, xz, yz)
        out[4] = -(mu * (rr - r1 * r1) + j00 - q * m1 * m1)
        out[5] = -(mu * (rr - r2 * r2) + j11 - q * m2 * m2)
        out[6] = -(mu * (rr - r3 * r3) + j22 - q * m3 * m3)
        out[7] = -(-mu * r1 * r2 + j01 - q * m1 * m2)
        out[8] = -(-mu * r1 * r3 + j02 - q * m1 * m3)
        out[9] = -(-mu * r2 * r3 + j12 - q * m2 * m3)
        # g = J_p' w + J' w + f m_v + theta' m_v'
        rd, rw, dw = r1 * d1 + r2 * d2 + r3 * d3, r1 * w[0] + r2 * w[1] + r3 * w[2], \
            d1 * w[0] + d2 * w[1] + d3 * w[2]
        jw1 = j00 * w[0] + j01 * w[1] + j02 * w[2]
        jw2 = j01 * w[0] + j11 * w[1] + j12 * w[2]
        jw3 = j02 * w[0] + j12 * w[1] + j22 * w[2]
        aw1, aw2, aw3 = a2 * w[2] - a3 * w[1], a3 * w[0] - a1 * w[2], a1 * w[1] - a2 * w[0]
        # J' w = theta' (a x (J w) - J (a x w))
        jaw1 = j00 * aw1 + j01 * aw2 + j02 * aw3
        jaw2 = j01 * aw1 + j11 * aw2 + j12 * aw3
        jaw3 = j02 * aw1 + j12 * aw2 + j22 * aw3
        jd1 = thd * ((a2 * jw3 - a3 * jw2) - jaw1)
        jd2 = thd * ((a3 * jw1 - a1 * jw3) - jaw2)
        jd3 = thd * ((a1 * jw2 - a2 * jw1) - jaw3)
        md1, md2, md3 = _mv_rate(x, p, r1, r2, r3, x1, x2, x3, j00, j11, j22, j01, j02, j12)
        z = thd * thd                                   # theta' m_v' = theta'^2 (m_v' / theta')
        g1 = mu * (2.0 * rd * w[0] - d1 * rw - r1 * dw) + jd1 + f * m1 + z * md1
        g2 = mu * (2.0 * rd * w[1] - d2 * rw - r2 * dw) + jd2 + f * m2 + z * md2
        g3 = mu * (2.0 * rd * w[2] - d3 * rw - r3 * dw) + jd3 + f * m3 + z * md3
        out[10] = -(w[1] * h3 - w[2] * h2) - g1
        out[11] = -(w[2] * h1 - w[0] * h3) - g2
        out[12] = -(w[0] * h2 - w[1] * h1) - g3

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        (_, _, _, _, _, _, _, _, _, m1, m2, m3, f, jt,
         _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _) = _kinematics(x, p, w)
        dx[0] = x[1]
        dx[1] = f - (m1 * wd[0] + m2 * wd[1] + m3 * wd[2]) / jt
        power[0] = 0.0
        power[1] = 0.0
        power[2] = p[DAMPING] * x[1] * x[1]

    @staticmethod
    def coupling(t, x, p, w, out):
        (r1, r2, r3, x1, x2, x3, d1, d2, d3, m1, m2, m3, f, jt,
         _, _, _, _, _, _, t1, t2, t3,
         wr1, wr2, wr3, wv1, wv2, wv3, ww1, ww2, ww3) = _kinematics(x, p, w)
        thd = x[1]
        z = thd * thd       # the centre of mass: rho'' = theta'' t - theta'^2 r
        coupling_point(out, r1, r2, r3, d1 + wr1, d2 + wr2, d3 + wr3,
                       f * t1 - z * x1 + 2.0 * wv1 + ww1, f * t2 - z * x2 + 2.0 * wv2 + ww2,
                       f * t3 - z * x3 + 2.0 * wv3 + ww3)
        # J_theta theta'' + m_v . w' = Q + t . phi (a force at the centre of mass)
        coupling_coordinate(out, t1, t2, t3, m1, m2, m3, jt)
        d = CP_STATES_D
        out[d], out[d + 1], out[d + 2] = 0.0, 0.0, 0.0
        out[d + 3], out[d + 4], out[d + 5] = t1 / jt, t2 / jt, t3 / jt


@kernel
def _mv_rate(x, p, r1, r2, r3, x1, x2, x3, j00, j11, j22, j01, j02, j12):
    """``m_v' / theta' = -mu rho x r + a x (J a)`` (kg m^2 / rad)."""
    mu = p[MASS]
    a1, a2, a3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
    ja1 = j00 * a1 + j01 * a2 + j02 * a3
    ja2 = j01 * a1 + j11 * a2 + j12 * a3
    ja3 = j02 * a1 + j12 * a2 + j22 * a3
    return (-mu * (r2 * x3 - r3 * x2) + (a2 * ja3 - a3 * ja2),
            -mu * (r3 * x1 - r1 * x3) + (a3 * ja1 - a1 * ja3),
            -mu * (r1 * x2 - r2 * x1) + (a1 * ja2 - a2 * ja1))


@kernel
def _kinematics(x, p, w):
    """``(rho, r, rho', m_v, f, J_theta, J, t, w x rho, w x rho', w x (w x rho))`` of the panel
    (m, m, m/s, kg m^2, rad/s^2, kg m^2, kg m^2, m, m/s, m/s^2, m/s^2; J as xx, yy, zz, xy,
    xz, yz) at the states ``x`` = (theta, theta') and body rate ``w`` (module docstring), what
    ``forces``, ``rates`` and ``coupling`` share."""
    a1, a2, a3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
    L, mu, k, c = p[LENGTH], p[MASS], p[STIFFNESS], p[DAMPING]
    th, thd = x[0], x[1]
    cs, sn = np.cos(th), np.sin(th)
    # R = cos Id + sin A + (1 - cos) a a^T (Rodrigues)
    oc = 1.0 - cs
    R00, R01, R02 = cs + oc * a1 * a1, -sn * a3 + oc * a1 * a2, sn * a2 + oc * a1 * a3
    R10, R11, R12 = sn * a3 + oc * a2 * a1, cs + oc * a2 * a2, -sn * a1 + oc * a2 * a3
    R20, R21, R22 = -sn * a2 + oc * a3 * a1, sn * a1 + oc * a3 * a2, cs + oc * a3 * a3
    u1, u2, u3 = p[ARM], p[ARM + 1], p[ARM + 2]
    x1 = L * (R00 * u1 + R01 * u2 + R02 * u3)
    x2 = L * (R10 * u1 + R11 * u2 + R12 * u3)
    x3 = L * (R20 * u1 + R21 * u2 + R22 * u3)
    t1, t2, t3 = a2 * x3 - a3 * x2, a3 * x1 - a1 * x3, a1 * x2 - a2 * x1
    r1, r2, r3 = p[HINGE] + x1, p[HINGE + 1] + x2, p[HINGE + 2] + x3
    d1, d2, d3 = thd * t1, thd * t2, thd * t3
    # J = R J0 R^T
    o = INERTIA
    k00, k11, k22, k01, k02, k12 = p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4], p[o + 5]
    b00 = R00 * k00 + R01 * k01 + R02 * k02             # B = R J0
    b01 = R00 * k01 + R01 * k11 + R02 * k12
    b02 = R00 * k02 + R01 * k12 + R02 * k22
    b10 = R10 * k00 + R11 * k01 + R12 * k02
    b11 = R10 * k01 + R11 * k11 + R12 * k12
    b12 = R10 * k02 + R11 * k12 + R12 * k22
    b20 = R20 * k00 + R21 * k01 + R22 * k02
    b21 = R20 * k01 + R21 * k11 + R22 * k12
    b22 = R20 * k02 + R21 * k12 + R22 * k22
    j00 = b00 * R00 + b01 * R01 + b02 * R02
    j11 = b10 * R10 + b11 * R11 + b12 * R12
    j22 = b20 * R20 + b21 * R21 + b22 * R22
    j01 = b00 * R10 + b01 * R11 + b02 * R12
    j02 = b00 * R20 + b01 * R21 + b02 * R22
    j12 = b10 * R20 + b11 * R21 + b12 * R22
    ja1 = j00 * a1 + j01 * a2 + j02 * a3
    ja2 = j01 * a1 + j11 * a2 + j12 * a3
    ja3 = j02 * a1 + j12 * a2 + j22 * a3
    n1, n2, n3 = r2 * t3 - r3 * t2, r3 * t1 - r1 * t3, r1 * t2 - r2 * t1
    m1, m2, m3 = mu * n1 + ja1, mu * n2 + ja2, mu * n3 + ja3
    jt = mu * L * L + (a1 * ja1 + a2 * ja2 + a3 * ja3)
    # Q = -k th - c th' - m_v'.w + mu u.(w x t - th' r) + a.(J w_p x w_p)
    md1, md2, md3 = _mv_rate(x, p, r1, r2, r3, x1, x2, x3, j00, j11, j22, j01, j02, j12)
    wr1, wr2, wr3 = w[1] * r3 - w[2] * r2, w[2] * r1 - w[0] * r3, w[0] * r2 - w[1] * r1
    s1, s2, s3 = d1 + wr1, d2 + wr2, d3 + wr3
    wt1, wt2, wt3 = w[1] * t3 - w[2] * t2, w[2] * t1 - w[0] * t3, w[0] * t2 - w[1] * t1
    p1, p2, p3 = w[0] + thd * a1, w[1] + thd * a2, w[2] + thd * a3
    jp1 = j00 * p1 + j01 * p2 + j02 * p3
    jp2 = j01 * p1 + j11 * p2 + j12 * p3
    jp3 = j02 * p1 + j12 * p2 + j22 * p3
    gyro = (a1 * (jp2 * p3 - jp3 * p2) + a2 * (jp3 * p1 - jp1 * p3)
            + a3 * (jp1 * p2 - jp2 * p1))
    Q = (-k * th - c * thd - thd * (md1 * w[0] + md2 * w[1] + md3 * w[2])
         + mu * (s1 * (wt1 - thd * x1) + s2 * (wt2 - thd * x2) + s3 * (wt3 - thd * x3)) + gyro)
    wv1, wv2, wv3 = w[1] * d3 - w[2] * d2, w[2] * d1 - w[0] * d3, w[0] * d2 - w[1] * d1
    ww1, ww2, ww3 = w[1] * wr3 - w[2] * wr2, w[2] * wr1 - w[0] * wr3, w[0] * wr2 - w[1] * wr1
    return (r1, r2, r3, x1, x2, x3, d1, d2, d3, m1, m2, m3, Q / jt, jt,
            j00, j11, j22, j01, j02, j12, t1, t2, t3,
            wr1, wr2, wr3, wv1, wv2, wv3, ww1, ww2, ww3)
