"""Pendulum nutation damper: a point mass on a rigid arm hinged to the body, with a torsional
spring and viscous friction at the hinge (the lecture's "péndulos con fricción añadidos al
sistema", section "Regla del eje mayor. Consideraciones").

Built on the model interface (:mod:`polhode.models.interface`); equations in B components, SI.
The hinge is at ``hinge`` (m, from the hub's centre of mass), its axis is the unit vector ``a``,
the arm of length ``L`` points along ``u`` at ``theta = 0`` (``u`` perpendicular to ``a``) and
turns about ``a``:

* ``r = L (cos theta u + sin theta v)``, ``v = a x u``; bob at ``rho = hinge + r``;
  ``t = a x r`` (m), so ``rho' = theta' t`` (relative to B);
* for a bob of mass m on a hub of mass M the motion about the system's centre of mass is that
  of the hub and a particle of the reduced mass ``mu = m M / (m + M)`` at ``rho`` (the two-body
  reduction; Hughes, *Spacecraft Attitude Dynamics*, 2nd ed., 2004, ch. 8, for the same reduction
  of the translational damper); with other translating devices on the hub they are coupled
  exactly (:mod:`polhode.models.coupling`);
* momentum ``h = mu rho x (rho' + w x rho) = J_p w + mu theta' n``, ``J_p = mu (|rho|^2 Id -
  rho rho^T)``, ``n = rho x t`` (m^2); energy ``E = 1/2 mu |rho' + w x rho|^2 + 1/2 k theta^2``;
* the hinge (moments about ``a`` of the massless arm): ``mu a . (r x rho''_N) = -k theta -
  c theta'`` with ``rho''_N = rho'' + w' x rho + 2 w x rho' + w x (w x rho)``, which gives
  ``theta'' = f - n . w' / L^2``, ``f = ((-k theta - c theta') / mu - t . (2 w x rho' + w x (w x
  rho))) / L^2``;
* ``(dh/dt)_B = (J_p - mu n n^T / L^2) w' + J_p' w + mu f n - mu theta'^2 (rho x r)`` with
  ``J_p' w = mu (2 (rho . rho') w - rho' (rho . w) - rho (rho' . w))`` (``n' = -theta' rho x r``),
  so the interface's ``A_d = -(J_p - mu n n^T / L^2)`` and ``b_d = -(w x h) - g`` with ``g`` the
  terms without ``w'``; dissipated power ``c theta'^2`` (W);
* coupled (its ``coupling``): a force ``phi`` (N) on the bob adds ``t . phi / (mu L^2)`` to
  ``theta''``; the bob's acceleration relative to the hub's centre of mass is ``a = c + K w' + C
  phi``, ``c = f t - theta'^2 r + 2 w x rho' + w x (w x rho)`` (m/s^2; ``rho'' = theta'' t -
  theta'^2 r``), ``K = [rho x]^T - t n^T / L^2`` (m), ``C = t t^T / (mu L^2)`` (1/kg).

Independent checks (``tests/test_pendulum_damper.py``): inertial H conserved and the energy
balance closed to 1e-10; the centrifugal pendulum's natural frequency ``Omega sqrt(R / L)`` on a
body spinning at ``Omega`` with the hinge at ``R`` from the spin axis and parallel to it (Den
Hartog, *Mechanical Vibrations*, 4th ed., 1956, sec. 5.8), plus ``k / (mu L^2)`` with a spring;
the major-axis rule (slides 27-29).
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

HINGE, AXIS, ARM, LENGTH, MASS, STIFFNESS, DAMPING, SIZE = block(
    hinge=3, axis=3, arm=3, length=1, mass=1, stiffness=1, damping=1)


#: The file fields of a hinged device (:attr:`polhode.models.interface.Model.file_fields`): the
#: hinge, its axis, the arm at rest, the length and mass, the spring and damping, the initial
#: angle and rate.
HINGE_FILE_FIELDS = {"hinge": "vector", "axis": "vector", "arm": "vector", "length": "number",
                     "mass": "number", "stiffness": "number", "damping": "number",
                     "spacecraft_mass": "number", "theta0": "angle", "rate0": "rate"}


def check_hinge(model, prefix):
    """In ``__post_init__`` of a hinged device: check and store ``hinge`` (m), the unit
    ``axis`` and the unit ``arm`` perpendicular to it (the part of the given ``arm``
    perpendicular to ``axis``), each error naming ``prefix.field``."""
    hinge = V.vector3(model.hinge, f"{prefix}.hinge")
    axis = V.axis(model.axis, f"{prefix}.axis")
    arm = V.vector3(model.arm, f"{prefix}.arm")
    perp = arm - (arm @ axis) * axis
    if not np.linalg.norm(perp) > 1e-9 * max(float(np.linalg.norm(arm)), 1e-300):
        raise ValueError(f"{prefix}.arm: must not be parallel to the hinge axis "
                         f"{axis.tolist()} (the arm turns in the plane perpendicular to it), "
                         f"got {np.asarray(model.arm).tolist()}")
    object.__setattr__(model, "hinge", tuple(float(v) for v in hinge))
    object.__setattr__(model, "axis", tuple(float(v) for v in axis))
    object.__setattr__(model, "arm", tuple(float(v) for v in perp / np.linalg.norm(perp)))


@dataclass(frozen=True)
class PendulumDamper(PointMass, Model):
    """A pendulum nutation damper (module docstring for the equations).

    States: ``theta`` (rad) and ``rate`` (rad/s).

    Parameters
    ----------
    hinge : (3,) array_like
        Position of the hinge, m, B components, from the hub's centre of mass.
    axis : (3,) array_like
        Hinge axis, B components (normalised); the angle ``theta`` turns about it.
    arm : (3,) array_like
        Direction of the arm at ``theta = 0`` (the spring's rest position), B components; its
        part perpendicular to ``axis`` is used (normalised).
    length : float
        Arm length L, m, > 0 (hinge to the bob).
    mass : float
        Bob mass m, kg, > 0.
    stiffness : float
        Torsional spring k, N m/rad, >= 0.
    damping : float
        Viscous friction c at the hinge, N m s/rad, >= 0.
    spacecraft_mass : float, optional
        The hub's mass M, kg (the spacecraft without the moving masses of all its translating
        devices, the same on each; :mod:`polhode.models.coupling`); the dynamics use the
        reduced mass ``m M / (m + M)``. Default: the hub much heavier than the bob
        (``mu = m``).
    theta0, rate0 : float
        Initial angle (rad) and angle rate (rad/s) relative to the body.
    damping_ratio : float, optional
        Instead of ``damping``: ``zeta = c / (2 sqrt(k mu L^2))``, the ratio to critical
        damping of the bob on its torsional spring
        (:func:`~polhode.models.interface.damping_from_ratio`).
    """

    hinge: tuple
    axis: tuple
    arm: tuple
    length: float
    mass: float
    stiffness: float = 0.0
    damping: float = 0.0
    spacecraft_mass: float | None = None
    theta0: float = 0.0
    rate0: float = 0.0
    damping_ratio: float | None = None

    states = ("theta", "rate")
    parameter_size = SIZE
    file_table = "pendulum_dampers"
    file_fields = {**HINGE_FILE_FIELDS, "damping_ratio": "number"}

    def __post_init__(self):
        check_hinge(self, "pendulum_damper")
        check_scalars(self, "pendulum_damper", length="positive", mass="positive",
                      stiffness="nonnegative", damping="nonnegative",
                      spacecraft_mass="positive or None", theta0="finite", rate0="finite")
        damping_from_ratio(self, "pendulum_damper", self.reduced_mass * self.length ** 2)

    def parameter_values(self) -> np.ndarray:
        return np.concatenate([self.hinge, self.axis, self.arm,
                               [self.length, self.reduced_mass, self.stiffness, self.damping]])

    def initial_state(self) -> np.ndarray:
        return np.array([self.theta0, self.rate0])

    def rotated(self, R) -> PendulumDamper:
        R = np.asarray(R, dtype=float)
        return PendulumDamper(tuple(R @ np.asarray(self.hinge)), tuple(R @ np.asarray(self.axis)),
                              tuple(R @ np.asarray(self.arm)), self.length, self.mass,
                              self.stiffness, self.damping, self.spacecraft_mass, self.theta0,
                              self.rate0)

    @staticmethod
    def forces(t, x, p, w, out):
        mu, k = p[MASS], p[STIFFNESS]
        th, thd = x[0], x[1]
        (r1, r2, r3, x1, x2, x3, d1, d2, d3, n1, n2, n3, f, _, _, _,
         wr1, wr2, wr3, _, _, _, _, _, _) = _kinematics(x, p, w)
        s1, s2, s3 = d1 + wr1, d2 + wr2, d3 + wr3                      # bob velocity (N)
        h1, h2, h3 = mu * (r2 * s3 - r3 * s2), mu * (r3 * s1 - r1 * s3), mu * (r1 * s2 - r2 * s1)
        out[0], out[1], out[2] = h1, h2, h3
        out[3] = 0.5 * mu * (s1 * s1 + s2 * s2 + s3 * s3) + 0.5 * k * th * th
        rr = r1 * r1 + r2 * r2 + r3 * r3
        q = mu / (p[LENGTH] * p[LENGTH])
        # A_d = -(J_p - mu n n^T / L^2): (xx, yy, zz, xy, xz, yz)
        out[4] = -(mu * (rr - r1 * r1) - q * n1 * n1)
        out[5] = -(mu * (rr - r2 * r2) - q * n2 * n2)
        out[6] = -(mu * (rr - r3 * r3) - q * n3 * n3)
        out[7] = -(-mu * r1 * r2 - q * n1 * n2)
        out[8] = -(-mu * r1 * r3 - q * n1 * n3)
        out[9] = -(-mu * r2 * r3 - q * n2 * n3)
        # g = J_p' w + mu f n - mu theta'^2 (rho x r)
        rd, rw, dw = r1 * d1 + r2 * d2 + r3 * d3, r1 * w[0] + r2 * w[1] + r3 * w[2], \
            d1 * w[0] + d2 * w[1] + d3 * w[2]
        m1, m2, m3 = r2 * x3 - r3 * x2, r3 * x1 - r1 * x3, r1 * x2 - r2 * x1   # rho x r
        z = mu * thd * thd
        g1 = mu * (2.0 * rd * w[0] - d1 * rw - r1 * dw) + mu * f * n1 - z * m1
        g2 = mu * (2.0 * rd * w[1] - d2 * rw - r2 * dw) + mu * f * n2 - z * m2
        g3 = mu * (2.0 * rd * w[2] - d3 * rw - r3 * dw) + mu * f * n3 - z * m3
        out[10] = -(w[1] * h3 - w[2] * h2) - g1
        out[11] = -(w[2] * h1 - w[0] * h3) - g2
        out[12] = -(w[0] * h2 - w[1] * h1) - g3

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        (_, _, _, _, _, _, _, _, _, n1, n2, n3, f, _, _, _,
         _, _, _, _, _, _, _, _, _) = _kinematics(x, p, w)
        L = p[LENGTH]
        dx[0] = x[1]
        dx[1] = f - (n1 * wd[0] + n2 * wd[1] + n3 * wd[2]) / (L * L)
        power[0] = 0.0
        power[1] = 0.0
        power[2] = p[DAMPING] * x[1] * x[1]

    @staticmethod
    def coupling(t, x, p, w, out):
        (r1, r2, r3, x1, x2, x3, d1, d2, d3, n1, n2, n3, f, t1, t2, t3,
         wr1, wr2, wr3, wv1, wv2, wv3, ww1, ww2, ww3) = _kinematics(x, p, w)
        mu, L, thd = p[MASS], p[LENGTH], x[1]
        z = thd * thd       # rho'' = theta'' t - theta'^2 r (r is perpendicular to a)
        coupling_point(out, r1, r2, r3, d1 + wr1, d2 + wr2, d3 + wr3,
                       f * t1 - z * x1 + 2.0 * wv1 + ww1, f * t2 - z * x2 + 2.0 * wv2 + ww2,
                       f * t3 - z * x3 + 2.0 * wv3 + ww3)
        # mu L^2 theta'' + mu n . w' = Q + t . phi
        J = mu * L * L
        coupling_coordinate(out, t1, t2, t3, mu * n1, mu * n2, mu * n3, J)
        d = CP_STATES_D
        out[d], out[d + 1], out[d + 2] = 0.0, 0.0, 0.0
        out[d + 3], out[d + 4], out[d + 5] = t1 / J, t2 / J, t3 / J


@kernel
def _kinematics(x, p, w):
    """``(rho, r, rho', n, f, a x r, w x rho, w x rho', w x (w x rho))`` of the bob (m, m,
    m/s, m^2, rad/s^2, m, m/s, m/s^2, m/s^2; B components) at the states ``x`` = (theta,
    theta') and body rate ``w`` (module docstring), what ``forces``, ``rates`` and ``coupling``
    share."""
    a1, a2, a3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
    L, mu, k, c = p[LENGTH], p[MASS], p[STIFFNESS], p[DAMPING]
    th, thd = x[0], x[1]
    cs, sn = np.cos(th), np.sin(th)
    u1, u2, u3 = p[ARM], p[ARM + 1], p[ARM + 2]
    v1, v2, v3 = a2 * u3 - a3 * u2, a3 * u1 - a1 * u3, a1 * u2 - a2 * u1
    x1, x2, x3 = L * (cs * u1 + sn * v1), L * (cs * u2 + sn * v2), L * (cs * u3 + sn * v3)
    t1, t2, t3 = L * (cs * v1 - sn * u1), L * (cs * v2 - sn * u2), L * (cs * v3 - sn * u3)
    r1, r2, r3 = p[HINGE] + x1, p[HINGE + 1] + x2, p[HINGE + 2] + x3
    d1, d2, d3 = thd * t1, thd * t2, thd * t3                      # rho' (relative to B)
    n1, n2, n3 = r2 * t3 - r3 * t2, r3 * t1 - r1 * t3, r1 * t2 - r2 * t1   # rho x t
    wr1, wr2, wr3 = w[1] * r3 - w[2] * r2, w[2] * r1 - w[0] * r3, w[0] * r2 - w[1] * r1
    wv1, wv2, wv3 = w[1] * d3 - w[2] * d2, w[2] * d1 - w[0] * d3, w[0] * d2 - w[1] * d1
    ww1, ww2, ww3 = w[1] * wr3 - w[2] * wr2, w[2] * wr1 - w[0] * wr3, w[0] * wr2 - w[1] * wr1
    # the hinge equation without the body's acceleration
    f = ((-k * th - c * thd) / mu
         - (t1 * (2.0 * wv1 + ww1) + t2 * (2.0 * wv2 + ww2) + t3 * (2.0 * wv3 + ww3))) / (L * L)
    # a x r: the vector t again, as the coupling has always formed it (the same to round-off;
    # kept so that the coupling's numbers stay the same bit for bit)
    ta1, ta2, ta3 = a2 * x3 - a3 * x2, a3 * x1 - a1 * x3, a1 * x2 - a2 * x1
    return (r1, r2, r3, x1, x2, x3, d1, d2, d3, n1, n2, n3, f, ta1, ta2, ta3,
            wr1, wr2, wr3, wv1, wv2, wv3, ww1, ww2, ww3)
