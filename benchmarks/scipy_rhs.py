"""Plain-Python right-hand sides for ``scipy.integrate.solve_ivp``: the competitors of polhode.

Written from the equations documented in :mod:`polhode.models.equations` (not from its code), with
the same state vector, so both integrators solve the same ODE and take comparable steps:

``y = [q_NB (4, scalar first), omega_BN_B (3), wheel speeds Omega_i (nw), sigma_B (3 if fuel),
W_motor, W_ext, E_diss (3 if the model is not a plain rigid body)]``.

Equations (B components; lecture slides 9, 30, 33-36, 53; Rahn & Barba 1991 for the fuel ball):

* ``dq/dt = 1/2 q (x) [0, w]``;
* ``H' = I w + sum_i e_i I_Ri Omega_i`` (momentum without the fuel);
* ``A w' = M - w x H' + Delta sigma - sum_{torque-law wheels} e_i u_i``, with
  ``A = I - J Id - sum_{torque-law wheels} I_Ri e_i e_i^T``;
* wheel held at constant speed: ``Omega_i' = 0``; torque-law wheel (free or viscous):
  ``u_i = -c_i Omega_i``, ``Omega_i' = u_i / I_Ri - e_i . w'``;
* fuel ball: ``sigma' = -Delta sigma / J - w' - w x sigma``;
* gravity gradient on a circular orbit: ``M = 3 n^2 c x (I c)``, ``c = C_BN a3_N(t)``,
  ``a3_N = [-sin nt, 0, cos nt]``, ``C_BN = R(q)^T``;
* accumulators: ``W_motor' = sum_speed I_Ri (e_i . w') Omega_i`` (+ commanded torque power, none
  here), ``W_ext' = M . w``, ``E_diss' = sum_i c_i Omega_i^2 + Delta |sigma|^2``.

Style: the state is unpacked to Python floats (``y.tolist()``) and the result returned as a list;
for 7 to 14 states this is the fastest way to write a Python right-hand side (small numpy
operations cost about a microsecond each), so the comparison is with a well-written competitor.
"""
from __future__ import annotations

import math

import numpy as np


def _flat(m):
    return tuple(float(x) for x in np.asarray(m, dtype=float).ravel())


def rigid_params(inertia):
    """``(I, I^-1)`` as flat row-major tuples for :func:`rigid`."""
    inertia = np.asarray(inertia, dtype=float)
    return _flat(inertia), _flat(np.linalg.inv(inertia))


def rigid(t, y, I, Ai):
    """Torque-free rigid body, full inertia tensor: ``I w' = -w x (I w)``; 7 states."""
    q0, q1, q2, q3, w1, w2, w3 = y.tolist()
    h1 = I[0] * w1 + I[1] * w2 + I[2] * w3
    h2 = I[3] * w1 + I[4] * w2 + I[5] * w3
    h3 = I[6] * w1 + I[7] * w2 + I[8] * w3
    b1 = -(w2 * h3 - w3 * h2)
    b2 = -(w3 * h1 - w1 * h3)
    b3 = -(w1 * h2 - w2 * h1)
    return [0.5 * (-q1 * w1 - q2 * w2 - q3 * w3),
            0.5 * (q0 * w1 + q2 * w3 - q3 * w2),
            0.5 * (q0 * w2 - q1 * w3 + q3 * w1),
            0.5 * (q0 * w3 + q1 * w2 - q2 * w1),
            Ai[0] * b1 + Ai[1] * b2 + Ai[2] * b3,
            Ai[3] * b1 + Ai[4] * b2 + Ai[5] * b3,
            Ai[6] * b1 + Ai[7] * b2 + Ai[8] * b3]


def dual_spin_fuel_params(inertia, axis, rotor_inertia, fuel_inertia, viscosity):
    """Parameters of :func:`dual_spin_fuel`: ``A = I - J Id`` (the rotor is speed-held)."""
    inertia = np.asarray(inertia, dtype=float)
    A = inertia - fuel_inertia * np.eye(3)
    return (_flat(inertia), _flat(np.linalg.inv(A)), _flat(axis), float(rotor_inertia),
            float(fuel_inertia), float(viscosity))


def dual_spin_fuel(t, y, I, Ai, e, IR, J, D):
    """Dual-spin body (one rotor held at constant speed) with a viscous fuel ball; 14 states.

    ``y = [q (4), w (3), Omega, sigma (3), W_motor, W_ext, E_diss]``.
    """
    q0, q1, q2, q3, w1, w2, w3, om, s1, s2, s3, _, _, _ = y.tolist()
    hr = IR * om
    h1 = I[0] * w1 + I[1] * w2 + I[2] * w3 + e[0] * hr
    h2 = I[3] * w1 + I[4] * w2 + I[5] * w3 + e[1] * hr
    h3 = I[6] * w1 + I[7] * w2 + I[8] * w3 + e[2] * hr
    b1 = -(w2 * h3 - w3 * h2) + D * s1
    b2 = -(w3 * h1 - w1 * h3) + D * s2
    b3 = -(w1 * h2 - w2 * h1) + D * s3
    a1 = Ai[0] * b1 + Ai[1] * b2 + Ai[2] * b3
    a2 = Ai[3] * b1 + Ai[4] * b2 + Ai[5] * b3
    a3 = Ai[6] * b1 + Ai[7] * b2 + Ai[8] * b3
    return [0.5 * (-q1 * w1 - q2 * w2 - q3 * w3),
            0.5 * (q0 * w1 + q2 * w3 - q3 * w2),
            0.5 * (q0 * w2 - q1 * w3 + q3 * w1),
            0.5 * (q0 * w3 + q1 * w2 - q2 * w1),
            a1, a2, a3,
            0.0,
            -D * s1 / J - a1 - (w2 * s3 - w3 * s2),
            -D * s2 / J - a2 - (w3 * s1 - w1 * s3),
            -D * s3 / J - a3 - (w1 * s2 - w2 * s1),
            IR * (e[0] * a1 + e[1] * a2 + e[2] * a3) * om,
            0.0,
            D * (s1 * s1 + s2 * s2 + s3 * s3)]


def wheels_gg_params(inertia, wheels, mean_motion):
    """Parameters of :func:`wheels_gg`. ``wheels``: sequence of ``(axis, I_R, speed_held, c)``;
    ``A = I - sum_{not speed-held} I_R e e^T``."""
    inertia = np.asarray(inertia, dtype=float)
    A = inertia.copy()
    packed = []
    for axis, IR, held, c in wheels:
        e = np.asarray(axis, dtype=float)
        if not held:
            A -= IR * np.outer(e, e)
        packed.append((_flat(e), float(IR), bool(held), float(c)))
    return _flat(inertia), _flat(np.linalg.inv(A)), tuple(packed), float(mean_motion)


def wheels_gg(t, y, I, Ai, wheels, n):
    """Rigid hub with wheels (speed-held or viscous/free) and the gravity-gradient torque;
    ``y = [q (4), w (3), Omega_1..nw, W_motor, W_ext, E_diss]``."""
    v = y.tolist()
    q0, q1, q2, q3, w1, w2, w3 = v[:7]
    nw = len(wheels)
    oms = v[7:7 + nw]
    # C_NB = R(q); c_B = R^T a3_N with a3_N = [-sin nt, 0, cos nt]
    r00 = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
    r01 = 2.0 * (q1 * q2 - q0 * q3)
    r02 = 2.0 * (q1 * q3 + q0 * q2)
    r20 = 2.0 * (q1 * q3 - q0 * q2)
    r21 = 2.0 * (q2 * q3 + q0 * q1)
    r22 = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
    an1 = -math.sin(n * t)
    an3 = math.cos(n * t)
    c1 = r00 * an1 + r20 * an3
    c2 = r01 * an1 + r21 * an3
    c3 = r02 * an1 + r22 * an3
    ic1 = I[0] * c1 + I[1] * c2 + I[2] * c3
    ic2 = I[3] * c1 + I[4] * c2 + I[5] * c3
    ic3 = I[6] * c1 + I[7] * c2 + I[8] * c3
    k = 3.0 * n * n
    m1 = k * (c2 * ic3 - c3 * ic2)
    m2 = k * (c3 * ic1 - c1 * ic3)
    m3 = k * (c1 * ic2 - c2 * ic1)
    h1 = I[0] * w1 + I[1] * w2 + I[2] * w3
    h2 = I[3] * w1 + I[4] * w2 + I[5] * w3
    h3 = I[6] * w1 + I[7] * w2 + I[8] * w3
    for (e, IR, _, _), om in zip(wheels, oms, strict=True):
        h1 += e[0] * IR * om
        h2 += e[1] * IR * om
        h3 += e[2] * IR * om
    b1 = m1 - (w2 * h3 - w3 * h2)
    b2 = m2 - (w3 * h1 - w1 * h3)
    b3 = m3 - (w1 * h2 - w2 * h1)
    for (e, _, held, c), om in zip(wheels, oms, strict=True):
        if not held:
            u = -c * om
            b1 -= e[0] * u
            b2 -= e[1] * u
            b3 -= e[2] * u
    a1 = Ai[0] * b1 + Ai[1] * b2 + Ai[2] * b3
    a2 = Ai[3] * b1 + Ai[4] * b2 + Ai[5] * b3
    a3 = Ai[6] * b1 + Ai[7] * b2 + Ai[8] * b3
    dy = [0.5 * (-q1 * w1 - q2 * w2 - q3 * w3),
          0.5 * (q0 * w1 + q2 * w3 - q3 * w2),
          0.5 * (q0 * w2 - q1 * w3 + q3 * w1),
          0.5 * (q0 * w3 + q1 * w2 - q2 * w1),
          a1, a2, a3]
    p_motor = 0.0
    p_diss = 0.0
    for (e, IR, held, c), om in zip(wheels, oms, strict=True):
        ea = e[0] * a1 + e[1] * a2 + e[2] * a3
        if held:
            dy.append(0.0)
            p_motor += IR * ea * om
        else:
            dy.append(-c * om / IR - ea)
            p_diss += c * om * om
    dy.extend((p_motor, m1 * w1 + m2 * w2 + m3 * w3, p_diss))
    return dy


def pendulum_damper_params(inertia, damper):
    """Parameters of :func:`pendulum_damper` for a :class:`polhode.PendulumDamper`."""
    return (np.asarray(inertia, dtype=float), np.asarray(damper.hinge, dtype=float),
            np.asarray(damper.axis, dtype=float), np.asarray(damper.arm, dtype=float),
            float(damper.length), float(damper.reduced_mass), float(damper.stiffness),
            float(damper.damping))


def pendulum_damper(t, y, I, hinge, a, u, L, mu, k, c):
    """Rigid hub with a pendulum nutation damper (docs/models/pendulum_damper.md); 12 states.

    ``y = [q (4), w (3), theta, theta', W_motor, W_ext, E_diss]``. The coupled system
    ``[[I + J_p, mu n], [mu n^T, mu L^2]] [w', theta''] = [-w x H - J_p' w - mu theta' n',
    -k theta - c theta' - mu t . (2 w x rho' + w x (w x rho))]``, theta'' eliminated by hand.
    """
    q0, q1, q2, q3 = y[0:4].tolist()
    w = y[4:7]
    th, thd = float(y[7]), float(y[8])
    v = np.cross(a, u)
    r = L * (math.cos(th) * u + math.sin(th) * v)
    tt = np.cross(a, r)
    rho = hinge + r
    drho = thd * tt
    n = np.cross(rho, tt)
    Jp = mu * (rho @ rho * np.eye(3) - np.outer(rho, rho))
    Jp_dot = mu * (2.0 * (rho @ drho) * np.eye(3) - np.outer(drho, rho) - np.outer(rho, drho))
    H = I @ w + Jp @ w + mu * thd * n
    b = -np.cross(w, H) - Jp_dot @ w + mu * thd * thd * np.cross(rho, r)   # n' = -theta' rho x r
    beta = -k * th - c * thd - mu * tt @ (2.0 * np.cross(w, drho) + np.cross(w, np.cross(w, rho)))
    wd = np.linalg.solve(I + Jp - mu * np.outer(n, n) / (L * L), b - n * beta / (L * L))
    thdd = (beta - mu * n @ wd) / (mu * L * L)
    w1, w2, w3 = w.tolist()
    return [0.5 * (-q1 * w1 - q2 * w2 - q3 * w3),
            0.5 * (q0 * w1 + q2 * w3 - q3 * w2),
            0.5 * (q0 * w2 - q1 * w3 + q3 * w1),
            0.5 * (q0 * w3 + q1 * w2 - q2 * w1),
            float(wd[0]), float(wd[1]), float(wd[2]), thd, float(thdd),
            0.0, 0.0, c * thd * thd]


def spring_mass_damper_params(inertia, damper):
    """Parameters of :func:`spring_mass_damper` for a :class:`polhode.SpringMassDamper`."""
    return (np.asarray(inertia, dtype=float), np.asarray(damper.axis, dtype=float),
            np.asarray(damper.position, dtype=float), float(damper.reduced_mass),
            float(damper.stiffness), float(damper.damping))


def spring_mass_damper(t, y, I, e, r0, mu, k, c):
    """Rigid hub with a spring-mass damper (docs/models/interface.md); 12 states.

    ``y = [q (4), w (3), x, v, W_motor, W_ext, E_diss]``. From ``H = (I + J_p) w + mu v n``
    (``n = rho x e``, ``n' = 0``) and Newton along ``e``, the coupled 4x4 system
    ``[[I + J_p, mu n], [mu n^T, mu]] [w', v'] = [-w x H - J_p' w, -k x - c v - mu e . (w x (w x
    rho))]`` solved by numpy, never eliminated by hand.
    """
    q0, q1, q2, q3 = y[0:4].tolist()
    w = y[4:7]
    x, v = float(y[7]), float(y[8])
    rho = r0 + x * e
    n = np.cross(rho, e)
    Jp = mu * (rho @ rho * np.eye(3) - np.outer(rho, rho))
    Jp_dot = mu * v * (2.0 * (rho @ e) * np.eye(3) - np.outer(e, rho) - np.outer(rho, e))
    H = I @ w + Jp @ w + mu * v * n
    M = np.empty((4, 4))
    M[:3, :3] = I + Jp
    M[:3, 3] = M[3, :3] = mu * n
    M[3, 3] = mu
    rhs = np.empty(4)
    rhs[:3] = -np.cross(w, H) - Jp_dot @ w
    rhs[3] = -k * x - c * v - mu * e @ np.cross(w, np.cross(w, rho))
    acc = np.linalg.solve(M, rhs)
    w1, w2, w3 = w.tolist()
    return [0.5 * (-q1 * w1 - q2 * w2 - q3 * w3),
            0.5 * (q0 * w1 + q2 * w3 - q3 * w2),
            0.5 * (q0 * w2 - q1 * w3 + q3 * w1),
            0.5 * (q0 * w3 + q1 * w2 - q2 * w1),
            float(acc[0]), float(acc[1]), float(acc[2]), v, float(acc[3]),
            0.0, 0.0, c * v * v]
