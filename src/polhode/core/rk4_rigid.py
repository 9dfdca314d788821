"""RK4 for the rigid body in principal axes: Euler's equations in their per-axis form.

For a rigid body in principal axes (no CMGs or damper; a constant body torque and the gravity
gradient allowed; wheels of constant state, see :func:`plan`, which make it a gyrostat),
Euler's equations (slide 9) and the gravity-gradient torque of slide
53, ``M = 3 n^2 c x (I c)``, reduce per axis to (cyclic i, j, k; rad/s^2)::

    w_i' = s_i w_j w_k - s_i kappa c_j c_k + M_Bi / I_i,   s_i = (I_j - I_k) / I_i,
                                                          kappa = 3 n^2

(Hughes, *Spacecraft Attitude Dynamics*, 4.2 and 8.1), where ``c`` is the unit vector to the
planet's centre in B, ``c_B = C_BN a3_N``, computed by the quaternion sandwich ``c = a + 2 (v x
(v x a) - s (v x a))`` for ``q = (s, v)`` (Shuster 1993, eq. 175, the transpose). The
quaternion rate is carried without the factor 1/2 (``g = Omega(w) q``, the stage weights
halved instead). This is the same RK4 of the same equations as
:func:`polhode.core.rk4.rk4` with the general right-hand side, with fewer operations per step
(RK4 here is throughput-bound: about 1.45x with gravity gradient), and equal to it to round-off
(tested); it is not the same arithmetic, so not bit for bit.

State and output layout as in :mod:`polhode.core.layout` (q, w, the wheels' constant states,
then the three energy-budget accumulators when ``flags`` says so, of which only the external
work can be non-zero here). With a constant internal angular momentum ``h`` (absolute free
wheels, held wheels) the ``w x h`` terms are added per axis (:func:`parameters`).
"""
from __future__ import annotations


import numpy as np

from numba import literally

from .._jit import kernel
from . import layout as L
from .rk4 import orbit_start, start_samples, step_directions, time_after, unit_scale

#: ``flags`` bits (a compile-time literal): gravity gradient, energy-budget accumulators, a
#: non-zero body torque, a constant internal angular momentum (a gyrostat)
GG = 1
ACC = 2
TORQUE = 4
MOMENTUM = 8

# parameter vector ``par``
P_S = 0         # (3) s_i = (I_j - I_k) / I_i
P_MU = 3        # (3) M_Bi / I_i, rad/s^2
P_K = 6         # (3) s_i * 3 n^2, 1/s^2
P_N = 9         # mean motion n, rad/s
P_G = 10        # (3) -3 n^2 (I_j - I_k) = the gravity-gradient torque per c_j c_k, N m
P_MB = 13       # (3) body torque M_B, N m (external work)
P_B = 16        # (3) h_j / I_i: the gyrostat terms w_i' += P_B[i] w_k - P_C[i] w_j, 1/s
P_C = 19        # (3) h_k / I_i
P_SIZE = 22


def parameters(moments, body_torque, mean_motion, momentum=(0.0, 0.0, 0.0)):
    """``par`` for principal moments ``I_i`` (kg m^2), a constant body torque (N m, principal
    axes), the orbit's mean motion (rad/s; 0 without gravity gradient) and a constant internal
    angular momentum ``h`` (N m s, principal axes; ``H = diag(I) w + h``, a gyrostat:
    ``w_i' = s_i w_j w_k - (w_j h_k - w_k h_j) / I_i``, Hughes 2.5)."""
    I1, I2, I3 = (float(m) for m in moments)
    h1, h2, h3 = (float(x) for x in momentum)
    kappa = 3.0 * mean_motion * mean_motion
    par = np.zeros(P_SIZE)
    par[P_S:P_S + 3] = ((I2 - I3) / I1, (I3 - I1) / I2, (I1 - I2) / I3)
    par[P_MU:P_MU + 3] = np.asarray(body_torque, dtype=float) / np.array([I1, I2, I3])
    par[P_K:P_K + 3] = par[P_S:P_S + 3] * kappa
    par[P_N] = mean_motion
    par[P_G:P_G + 3] = (-kappa * (I2 - I3), -kappa * (I3 - I1), -kappa * (I1 - I2))
    par[P_MB:P_MB + 3] = body_torque
    par[P_B:P_B + 3] = (h2 / I1, h3 / I2, h1 / I3)
    par[P_C:P_C + 3] = (h3 / I1, h1 / I2, h2 / I3)
    return par


def plan(model, y0):
    """``(par, flags)`` when :func:`rk4_rigid` integrates the packed ``model`` (plain Python):
    diagonal inertia and effective mass matrix, no CMGs, fuel ball or inertial torque, and every
    wheel with a constant state (``LAW_ABSOLUTE``, or a held speed when no energy budget is
    integrated, whose motor power this kernel does not compute), gravity gradient only without
    wheels; else ``None``."""
    fpar, ipar, _, _, shape = model
    nw = L.shape_wheels(shape)
    acc = L.shape_acc(shape)
    gg = L.shape_gg(shape)
    if (L.shape_cmgs(shape) or L.shape_fuel(shape) or L.shape_inertial(shape)
            or not L.shape_diagonal_inertia(shape) or not L.shape_diagonal_mass(shape)
            or (gg and nw)):
        return None
    h = np.zeros(3)
    for i in range(nw):
        law = ipar[L.I_HEADER + L.WI_SIZE * i]
        if not (law == L.LAW_ABSOLUTE or (law == L.LAW_SPEED and not acc)):
            return None
        o = L.F_HEADER + L.W_SIZE * i
        h += fpar[o:o + 3] * (fpar[o + 3] * y0[L.WHEELS + i])
    moments = fpar[[L.F_I, L.F_I + 4, L.F_I + 8]]
    body = fpar[L.F_MB:L.F_MB + 3]
    par = parameters(moments, body, fpar[L.F_NORB] if gg else 0.0, h)
    flags = ((GG if gg else 0) | (ACC if acc else 0) | (TORQUE if np.any(body) else 0)
             | (MOMENTUM if np.any(h) else 0))
    return par, flags


@kernel(forceinline=True)
def _rates(q0, q1, q2, q3, w1, w2, w3, c, an1, an3, flags):
    """``(g0, g1, g2, g3, w1', w2', w3', W_ext')``: ``g = Omega(w) q = 2 q'`` and Euler's
    equations, for the parameters ``c`` (the tuple of ``par``: scalars, which LLVM keeps in
    registers across the loop, where array loads could not be hoisted past the output stores);
    ``a3_N = [an1, 0, an3]`` (read with gravity gradient only)."""
    (s1, s2, s3, mu1, mu2, mu3, K1, K2, K3, _, G1, G2, G3, MB1, MB2, MB3,
     B1, B2, B3, C1, C2, C3) = c
    d1 = s1 * (w2 * w3)
    d2 = s2 * (w3 * w1)
    d3 = s3 * (w1 * w2)
    if flags & MOMENTUM:
        d1 += B1 * w3 - C1 * w2
        d2 += B2 * w1 - C2 * w3
        d3 += B3 * w2 - C3 * w1
    if flags & TORQUE:
        d1 += mu1
        d2 += mu2
        d3 += mu3
    p = 0.0
    if flags & GG:
        # v x a with a = (an1, 0, an3), then c = a + 2 (v x (v x a) - s (v x a))
        u1 = q2 * an3
        u2 = q3 * an1 - q1 * an3
        u3 = -(q2 * an1)
        e1 = (q2 * u3 - q3 * u2) - q0 * u1
        e2 = (q3 * u1 - q1 * u3) - q0 * u2
        e3 = (q1 * u2 - q2 * u1) - q0 * u3
        c1 = an1 + (e1 + e1)
        c2 = e2 + e2
        c3 = an3 + (e3 + e3)
        c23 = c2 * c3
        c31 = c3 * c1
        c12 = c1 * c2
        d1 -= K1 * c23
        d2 -= K2 * c31
        d3 -= K3 * c12
        if flags & ACC:
            p = (G1 * c23 * w1 + G2 * c31 * w2) + G3 * c12 * w3
    if flags & ACC and flags & TORQUE:
        p += (MB1 * w1 + MB2 * w2) + MB3 * w3
    return ((-q1 * w1 - q2 * w2) - q3 * w3, (q0 * w1 + q2 * w3) - q3 * w2,
            (q0 * w2 - q1 * w3) + q3 * w1, (q0 * w3 + q1 * w2) - q2 * w1, d1, d2, d3, p)


@kernel
def rk4_rigid(y0, dt, n_steps, last_dt, stride, par, flags, out_t, out_y):
    """:func:`polhode.core.rk4.rk4` for the rigid body in principal axes (module docstring):
    ``n_steps`` steps of ``dt`` (the last ``last_dt``), a sample every ``stride`` steps, the
    quaternion renormalised after each step. ``flags`` (literal): ``GG``, ``ACC``, ``TORQUE``
    (without it the body torque in ``par`` is not read). Returns
    the number of rows written."""
    literally(flags)
    q0, q1, q2, q3 = y0[0], y0[1], y0[2], y0[3]
    w1, w2, w3 = y0[4], y0[5], y0[6]
    acc = flags & ACC
    ny = out_y.shape[1]
    ia = ny - 3                 # the accumulators, after the wheels' constant states
    wx = y0[ia + 1] if acc else 0.0
    n = par[P_N]
    c = (par[0], par[1], par[2], par[3], par[4], par[5], par[6], par[7], par[8], par[9],
         par[10], par[11], par[12], par[13], par[14], par[15], par[16], par[17], par[18],
         par[19], par[20], par[21])
    gg = flags & GG
    table, sa, ca = orbit_start(n, dt, gg)
    a1 = a3 = m1 = m3 = e1 = e3 = 0.0
    row = start_samples(y0, out_t, out_y)
    t = 0.0
    countdown = stride
    dt_2 = 0.5 * dt         # the stage weights of a full step, out of the loop
    dt_4 = 0.25 * dt
    dt_6 = dt / 6.0
    dt_12 = dt / 12.0
    for step in range(n_steps):
        h = dt
        hh = dt_2
        hq = dt_4
        h6 = dt_6
        h12 = dt_12
        if step == n_steps - 1:
            h = last_dt
            hh = 0.5 * h
            hq = 0.25 * h
            h6 = h / 6.0
            h12 = h / 12.0
        if gg:
            sa, ca, a1, a3, m1, m3, e1, e3 = step_directions(n, step, n_steps, t, h, table,
                                                             sa, ca)
        g10, g11, g12, g13, k11, k12, k13, p1 = _rates(q0, q1, q2, q3, w1, w2, w3, c,
                                                       a1, a3, flags)
        g20, g21, g22, g23, k21, k22, k23, p2 = _rates(
            q0 + hq * g10, q1 + hq * g11, q2 + hq * g12, q3 + hq * g13,
            w1 + hh * k11, w2 + hh * k12, w3 + hh * k13, c, m1, m3, flags)
        g30, g31, g32, g33, k31, k32, k33, p3 = _rates(
            q0 + hq * g20, q1 + hq * g21, q2 + hq * g22, q3 + hq * g23,
            w1 + hh * k21, w2 + hh * k22, w3 + hh * k23, c, m1, m3, flags)
        g40, g41, g42, g43, k41, k42, k43, p4 = _rates(
            q0 + hh * g30, q1 + hh * g31, q2 + hh * g32, q3 + hh * g33,
            w1 + h * k31, w2 + h * k32, w3 + h * k33, c, e1, e3, flags)
        q0 += h12 * (g10 + 2.0 * (g20 + g30) + g40)
        q1 += h12 * (g11 + 2.0 * (g21 + g31) + g41)
        q2 += h12 * (g12 + 2.0 * (g22 + g32) + g42)
        q3 += h12 * (g13 + 2.0 * (g23 + g33) + g43)
        w1 += h6 * (k11 + 2.0 * (k21 + k31) + k41)
        w2 += h6 * (k12 + 2.0 * (k22 + k32) + k42)
        w3 += h6 * (k13 + 2.0 * (k23 + k33) + k43)
        if acc:
            wx += h6 * (p1 + 2.0 * (p2 + p3) + p4)
        nq = unit_scale(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q0 *= nq
        q1 *= nq
        q2 *= nq
        q3 *= nq
        t = time_after(step, n_steps, dt, last_dt)
        countdown -= 1
        if countdown == 0 or step == n_steps - 1:
            out_t[row] = t
            out_y[row, 0] = q0
            out_y[row, 1] = q1
            out_y[row, 2] = q2
            out_y[row, 3] = q3
            out_y[row, 4] = w1
            out_y[row, 5] = w2
            out_y[row, 6] = w3
            for j in range(7, ny):
                out_y[row, j] = y0[j]           # wheels: constant; accumulators: 0
            if acc:
                out_y[row, ia + 1] = wx
            row += 1
            countdown = stride
    return row
