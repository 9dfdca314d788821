"""The right-hand side of polhode's rotational dynamics, one kernel for every model.

Equations (B components, rates relative to N), whole-vehicle inertia ``I`` as in the lecture:

* Angular momentum (slides 3-6, 33, 35; Rahn & Barba 1991 for the fuel ball)::

      H_B = I w + sum_i e_i I_Ri Omega_i + sum_c h_c s_c(delta_c) + J sigma

* Euler's law ``(dH/dt)_N = M`` in body axes (slide 9)::

      I w' + sum_i e_i I_Ri Omega_i' + sum_c h_c delta_c' (g_c x s_c) + J sigma' + w x H = M

* Wheel i with motor torque u_i (slide 34): ``I_Ri (e_i . w' + Omega_i') = u_i``. Speed held:
  ``Omega_i' = 0``. Torque law: ``u_i = tau_i(t) - c_i Omega_i``. A free wheel (u = 0) may
  instead carry its absolute axial rate ``e_i . w + Omega_i``, constant (``layout.LAW_ABSOLUTE``).
* Fuel ball (slide 30): ``J (w' + sigma') + J w x sigma = -Delta sigma``.
* CMG c: ``s_c = s0_c cos delta_c + (g_c x s0_c) sin delta_c``, ``delta_c' = rate_c(t)``; gimbal
  inertia and rotor transverse inertia neglected.

Eliminating the wheel and fuel accelerations leaves the constant matrix
``A = I - J Id - sum_{torque law} I_Ri e_i e_i^T`` (inverted once, in :mod:`polhode.spacecraft`)::

      A w' = M - w x (H - J sigma) + Delta sigma - sum_{torque law} e_i u_i
             - sum_c h_c delta_c' (g_c x s_c)

Torques: constant body-fixed ``M_B``; constant inertial ``C_BN M_N``; gravity gradient on a
circular orbit (slide 53) ``M = 3 n^2 c x (I c)``, ``c_B = C_BN a3_N(t)`` the unit vector to the
planet's centre, ``a3_N(t) = [-sin nt, 0, cos nt]`` (orbit frame A = N at t = 0, A rotating about
``-a2`` at the mean motion n, so the equilibrium is w = [0, -n, 0] at A = B, slide 55).

Total angular momentum and kinetic energy of a state (:func:`momentum_energy`, for the reductions
and stopping rules computed on the fly) repeat the numpy formulas of
:class:`polhode.trajectory.Trajectory` (tested to agree).

Accumulators (when present): ``W_motor' = sum_i (u_i + c_i Omega_i) Omega_i + sum_c h_c s_c . w'``,
``W_ext' = M . w``, ``E_diss' = sum_i c_i Omega_i^2 + Delta |sigma|^2``, so that
``T(t) - T(0) = W_motor + W_ext - E_diss`` for the kinetic energy of
:func:`polhode.trajectory.Trajectory.energy`.
"""
from __future__ import annotations

import math

import numpy as np
from numba import cfunc

from .._jit import kernel
from . import layout as L

# the block offsets by name, imported as plain globals: numba folds these into the index
# arithmetic, where ``L.W_SIZE`` (a module attribute) made the wheel + fuel-ball RK4 1.4x slower
# (measured: 11.1 vs 8.0 ms for 10^5 steps, final states bit for bit the same)
from .layout import (
    C_MOMENTUM,
    C_RATE,
    C_SPIN,
    CI_LENGTH,
    CI_SIZE,
    CI_TABLE,
    W_FRICTION,
    W_INERTIA,
    W_SIZE,
    WI_LENGTH,
    WI_SIZE,
    WI_TABLE,
)

#: Signature of a commanded-torque callable: tau [N m] = f(t [s]).
TORQUE_SIGNATURE = "float64(float64)"


@cfunc(TORQUE_SIGNATURE, cache=True)
def no_torque(t):
    """Placeholder in the tuple of torque callables of a model that has none."""
    return 0.0


@kernel
def interp(tab, off, n, t):
    """Linear interpolation in the table ``tab[off : off+2n]`` = (t_0, v_0, t_1, v_1, ...).

    Constant extrapolation outside [t_0, t_{n-1}]. Times are sorted (checked at the edge).
    """
    if n == 1 or t <= tab[off]:
        return tab[off + 1]
    last = off + 2 * (n - 1)
    if t >= tab[last]:
        return tab[last + 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tab[off + 2 * mid] <= t:
            lo = mid
        else:
            hi = mid
    t0 = tab[off + 2 * lo]
    t1 = tab[off + 2 * hi]
    v0 = tab[off + 2 * lo + 1]
    v1 = tab[off + 2 * hi + 1]
    return v0 + (v1 - v0) * (t - t0) / (t1 - t0)


@kernel
def mat3_times(fpar, off, diagonal, x1, x2, x3):
    """``M x`` for the row-major 3x3 matrix ``M = fpar[off : off+9]``; with ``diagonal`` (a
    structure bit, constant in the compiled code) only the diagonal is read, the same numbers
    without the six zero products."""
    if diagonal != 0:
        return fpar[off] * x1, fpar[off + 4] * x2, fpar[off + 8] * x3
    return (fpar[off] * x1 + fpar[off + 1] * x2 + fpar[off + 2] * x3,
            fpar[off + 3] * x1 + fpar[off + 4] * x2 + fpar[off + 5] * x3,
            fpar[off + 6] * x1 + fpar[off + 7] * x2 + fpar[off + 8] * x3)


@kernel
def orbit_direction(fpar, structure, t):
    """``(an1, an3)``: the N components 1 and 3 of ``a3_N(t) = [-sin nt, 0, cos nt]``, the unit
    vector to the planet's centre on the circular orbit (zeros without gravity gradient)."""
    if L.structure_gg(structure) != 0:
        n = fpar[L.F_NORB]
        return -np.sin(n * t), np.cos(n * t)
    return 0.0, 0.0


@kernel
def rhs(t, y, fpar, ipar, tab, fns, structure, dy):
    """``dy = f(t, y)`` for the model ``(fpar, ipar, tab, fns)``: :func:`rhs_orbit` with the
    orbit direction of :func:`orbit_direction`. A convenience for callers off the hot path; the
    integrators call :func:`rhs_orbit` directly (through a second call level LLVM stopped
    inlining the right-hand side of the larger models, which then ran 2-3x slower)."""
    an1, an3 = orbit_direction(fpar, structure, t)
    rhs_orbit(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy)


@kernel
def rhs_orbit(t, an1, an3, y, fpar, ipar, tab, fns, structure, dy):
    """``dy = f(t, y)`` given the unit vector from the spacecraft to the planet's centre at time
    t, ``a3_N(t) = [an1, 0, an3] = [-sin nt, 0, cos nt]`` (N components; read only with gravity
    gradient). A fixed-step integrator that knows its stage times can supply it by the angle
    addition formulas, with two trigonometric calls per step instead of six.

    ``fns`` is a tuple of compiled torque callables ``tau(t)`` (numba first-class functions), used
    by torque-law wheels whose table length is -1 (the offset is then the index into ``fns``).
    ``structure`` is the model's structure code (:func:`polhode.core.layout.structure_code`); the
    integrators make it a compile-time literal, so the code for devices a model does not have is
    removed by the compiler and each model structure runs its own specialised machine code.

    Allocation-free: every temporary is a scalar.
    """
    nw = L.structure_wheels(structure)
    nc = L.structure_cmgs(structure)
    fuel = L.structure_fuel(structure)
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    w1, w2, w3 = y[4], y[5], y[6]
    fi = L.F_I

    # angular momentum without the fuel (B components)
    h1, h2, h3 = mat3_times(fpar, fi, L.structure_diagonal_inertia(structure), w1, w2, w3)
    iw = L.WHEELS
    wb = L.F_HEADER
    for i in range(nw):
        hr = fpar[wb + W_SIZE * i + W_INERTIA] * y[iw + i]
        h1 += fpar[wb + W_SIZE * i] * hr
        h2 += fpar[wb + W_SIZE * i + 1] * hr
        h3 += fpar[wb + W_SIZE * i + 2] * hr
    ic = iw + nw
    cb = wb + W_SIZE * nw
    for c in range(nc):
        o = cb + L.C_SIZE * c
        cd = np.cos(y[ic + c])
        sd = np.sin(y[ic + c])
        g1, g2, g3 = fpar[o], fpar[o + 1], fpar[o + 2]
        s1, s2, s3 = fpar[o + C_SPIN], fpar[o + C_SPIN + 1], fpar[o + C_SPIN + 2]
        hc = fpar[o + C_MOMENTUM]
        h1 += hc * (s1 * cd + (g2 * s3 - g3 * s2) * sd)
        h2 += hc * (s2 * cd + (g3 * s1 - g1 * s3) * sd)
        h3 += hc * (s3 * cd + (g1 * s2 - g2 * s1) * sd)

    # external torque, B components
    m1 = fpar[L.F_MB]
    m2 = fpar[L.F_MB + 1]
    m3 = fpar[L.F_MB + 2]
    if L.structure_rotating(structure) != 0:
        # C_BN = R(q)^T
        r00 = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
        r01 = 2.0 * (q1 * q2 - q0 * q3)
        r02 = 2.0 * (q1 * q3 + q0 * q2)
        r10 = 2.0 * (q1 * q2 + q0 * q3)
        r11 = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
        r12 = 2.0 * (q2 * q3 - q0 * q1)
        r20 = 2.0 * (q1 * q3 - q0 * q2)
        r21 = 2.0 * (q2 * q3 + q0 * q1)
        r22 = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
        mn1 = fpar[L.F_MN]
        mn2 = fpar[L.F_MN + 1]
        mn3 = fpar[L.F_MN + 2]
        if L.structure_inertial(structure) != 0:
            m1 += r00 * mn1 + r10 * mn2 + r20 * mn3
            m2 += r01 * mn1 + r11 * mn2 + r21 * mn3
            m3 += r02 * mn1 + r12 * mn2 + r22 * mn3
        if L.structure_gg(structure) != 0:
            n = fpar[L.F_NORB]
            c1 = r00 * an1 + r20 * an3
            c2 = r01 * an1 + r21 * an3
            c3 = r02 * an1 + r22 * an3
            ic1, ic2, ic3 = mat3_times(fpar, fi, L.structure_diagonal_inertia(structure),
                                       c1, c2, c3)
            k = 3.0 * n * n
            m1 += k * (c2 * ic3 - c3 * ic2)
            m2 += k * (c3 * ic1 - c1 * ic3)
            m3 += k * (c1 * ic2 - c2 * ic1)

    # right-hand side of A w' = b
    b1 = m1 - (w2 * h3 - w3 * h2)
    b2 = m2 - (w3 * h1 - w1 * h3)
    b3 = m3 - (w1 * h2 - w2 * h1)
    wi = L.I_HEADER
    for i in range(nw):
        # without friction or commanded torques (a structure bit) every torque-law wheel is
        # free: u = 0
        if ipar[wi + WI_SIZE * i] == L.LAW_TORQUE and L.structure_wheel_torques(structure) != 0:
            tn = ipar[wi + WI_SIZE * i + WI_LENGTH]
            u = -fpar[wb + W_SIZE * i + W_FRICTION] * y[iw + i]
            if tn > 0:
                u += interp(tab, ipar[wi + WI_SIZE * i + WI_TABLE], tn, t)
            elif tn < 0 and L.structure_callables(structure) != 0:
                u += fns[ipar[wi + WI_SIZE * i + WI_TABLE]](t)
            b1 -= fpar[wb + W_SIZE * i] * u
            b2 -= fpar[wb + W_SIZE * i + 1] * u
            b3 -= fpar[wb + W_SIZE * i + 2] * u
    ci = wi + WI_SIZE * nw
    for c in range(nc):
        o = cb + L.C_SIZE * c
        rate = fpar[o + C_RATE]
        if ipar[ci + CI_SIZE * c] == 1:
            rate = interp(tab, ipar[ci + CI_SIZE * c + CI_TABLE],
                          ipar[ci + CI_SIZE * c + CI_LENGTH], t)
        dy[ic + c] = rate
        cd = np.cos(y[ic + c])
        sd = np.sin(y[ic + c])
        g1, g2, g3 = fpar[o], fpar[o + 1], fpar[o + 2]
        s1, s2, s3 = fpar[o + C_SPIN], fpar[o + C_SPIN + 1], fpar[o + C_SPIN + 2]
        # s = s0 cos + (g x s0) sin ;  g x s = g x s0 cos - s0_perp sin  (g unit, g . s0 = 0)
        x1 = g2 * s3 - g3 * s2
        x2 = g3 * s1 - g1 * s3
        x3 = g1 * s2 - g2 * s1
        k = fpar[o + C_MOMENTUM] * rate
        b1 -= k * (x1 * cd - s1 * sd)
        b2 -= k * (x2 * cd - s2 * sd)
        b3 -= k * (x3 * cd - s3 * sd)
    isg = ic + nc
    if fuel != 0:
        J = fpar[L.F_FUEL_J]
        D = fpar[L.F_FUEL_D]
        sg1, sg2, sg3 = y[isg], y[isg + 1], y[isg + 2]
        b1 += D * sg1
        b2 += D * sg2
        b3 += D * sg3
    fa = L.F_AINV
    wd1, wd2, wd3 = mat3_times(fpar, fa, L.structure_diagonal_mass(structure), b1, b2, b3)

    dy[0] = 0.5 * (-q1 * w1 - q2 * w2 - q3 * w3)
    dy[1] = 0.5 * (q0 * w1 + q2 * w3 - q3 * w2)
    dy[2] = 0.5 * (q0 * w2 - q1 * w3 + q3 * w1)
    dy[3] = 0.5 * (q0 * w3 + q1 * w2 - q2 * w1)
    dy[4] = wd1
    dy[5] = wd2
    dy[6] = wd3

    p_motor = 0.0
    p_diss = 0.0
    for i in range(nw):
        e1 = fpar[wb + W_SIZE * i]
        e2 = fpar[wb + W_SIZE * i + 1]
        e3 = fpar[wb + W_SIZE * i + 2]
        IR = fpar[wb + W_SIZE * i + W_INERTIA]
        om = y[iw + i]
        ewd = e1 * wd1 + e2 * wd2 + e3 * wd3
        if ipar[wi + WI_SIZE * i] == L.LAW_TORQUE and L.structure_wheel_torques(structure) == 0:
            dy[iw + i] = -ewd                   # a free wheel: (0 - 0 om) / I_R - ewd, exactly
        elif ipar[wi + WI_SIZE * i] == L.LAW_TORQUE:
            cf = fpar[wb + W_SIZE * i + W_FRICTION]
            tn = ipar[wi + WI_SIZE * i + WI_LENGTH]
            tau = 0.0
            if tn > 0:
                tau = interp(tab, ipar[wi + WI_SIZE * i + WI_TABLE], tn, t)
            elif tn < 0 and L.structure_callables(structure) != 0:
                tau = fns[ipar[wi + WI_SIZE * i + WI_TABLE]](t)
            dy[iw + i] = (tau - cf * om) / IR - ewd
            p_motor += tau * om
            p_diss += cf * om * om
        elif ipar[wi + WI_SIZE * i] == L.LAW_SPEED:
            dy[iw + i] = 0.0
            p_motor += IR * ewd * om
        else:
            dy[iw + i] = 0.0                    # absolute rate of a free wheel (LAW_ABSOLUTE)
    for c in range(nc):
        o = cb + L.C_SIZE * c
        cd = np.cos(y[ic + c])
        sd = np.sin(y[ic + c])
        g1, g2, g3 = fpar[o], fpar[o + 1], fpar[o + 2]
        s1, s2, s3 = fpar[o + C_SPIN], fpar[o + C_SPIN + 1], fpar[o + C_SPIN + 2]
        sc1 = s1 * cd + (g2 * s3 - g3 * s2) * sd
        sc2 = s2 * cd + (g3 * s1 - g1 * s3) * sd
        sc3 = s3 * cd + (g1 * s2 - g2 * s1) * sd
        p_motor += fpar[o + C_MOMENTUM] * (sc1 * wd1 + sc2 * wd2 + sc3 * wd3)
    if fuel != 0:
        J = fpar[L.F_FUEL_J]
        D = fpar[L.F_FUEL_D]
        sg1, sg2, sg3 = y[isg], y[isg + 1], y[isg + 2]
        dy[isg] = -D * sg1 / J - wd1 - (w2 * sg3 - w3 * sg2)
        dy[isg + 1] = -D * sg2 / J - wd2 - (w3 * sg1 - w1 * sg3)
        dy[isg + 2] = -D * sg3 / J - wd3 - (w1 * sg2 - w2 * sg1)
        p_diss += D * (sg1 * sg1 + sg2 * sg2 + sg3 * sg3)
    if L.structure_acc(structure) != 0:
        ia = isg + 3 * fuel
        dy[ia] = p_motor
        dy[ia + 1] = m1 * w1 + m2 * w2 + m3 * w3
        dy[ia + 2] = p_diss


#: :func:`rhs_orbit` marked ``alwaysinline`` for LLVM (numba's ``forceinline``), for the RK4
#: loops (four calls each). LLVM's own inliner declined it for the larger model structures: with the
#: energy-budget accumulators the call stayed in the loop and RK4 ran 1.3-1.4x slower. numba's
#: own inlining (``inline="always"``) did the same at 3x the compile time. DOP853 (twelve
#: calls) keeps the call.
rhs_orbit_inlined = kernel(getattr(rhs_orbit, "py_func", rhs_orbit), forceinline=True)


@kernel(inline="always")
def momentum(y, fpar, structure):
    """Total angular momentum ``H_B`` (N m s) and kinetic energy ``T`` (J): ``(h1, h2, h3, T)``.

    ``H_B = I w + sum_i e_i I_Ri Omega_i + sum_c h_c s_c + J sigma`` (slides 3-6, 33; Rahn &
    Barba 1991) and ``T = 1/2 w.I w + sum_i I_Ri Omega_i (e_i.w + Omega_i / 2) + sum_c h_c s_c.w
    + J w.sigma + J |sigma|^2 / 2``, the same quantities as
    :meth:`polhode.trajectory.Trajectory.angular_momentum` and ``energy``. For models packed
    without ``LAW_ABSOLUTE`` wheels (every model the batch engine and DOP853 integrate).
    """
    nw = L.structure_wheels(structure)
    nc = L.structure_cmgs(structure)
    fuel = L.structure_fuel(structure)
    w1, w2, w3 = y[4], y[5], y[6]
    fi = L.F_I
    h1 = fpar[fi + 0] * w1 + fpar[fi + 1] * w2 + fpar[fi + 2] * w3
    h2 = fpar[fi + 3] * w1 + fpar[fi + 4] * w2 + fpar[fi + 5] * w3
    h3 = fpar[fi + 6] * w1 + fpar[fi + 7] * w2 + fpar[fi + 8] * w3
    T = 0.5 * (w1 * h1 + w2 * h2 + w3 * h3)
    wb = L.F_HEADER
    iw = L.WHEELS
    for i in range(nw):
        e1 = fpar[wb + W_SIZE * i]
        e2 = fpar[wb + W_SIZE * i + 1]
        e3 = fpar[wb + W_SIZE * i + 2]
        om = y[iw + i]
        hr = fpar[wb + W_SIZE * i + 3] * om
        h1 += e1 * hr
        h2 += e2 * hr
        h3 += e3 * hr
        T += hr * (e1 * w1 + e2 * w2 + e3 * w3 + 0.5 * om)
    ic = iw + nw
    cb = wb + W_SIZE * nw
    for c in range(nc):
        o = cb + L.C_SIZE * c
        cd = math.cos(y[ic + c])
        sd = math.sin(y[ic + c])
        g1, g2, g3 = fpar[o], fpar[o + 1], fpar[o + 2]
        s1, s2, s3 = fpar[o + C_SPIN], fpar[o + C_SPIN + 1], fpar[o + C_SPIN + 2]
        hc = fpar[o + C_MOMENTUM]
        sc1 = s1 * cd + (g2 * s3 - g3 * s2) * sd
        sc2 = s2 * cd + (g3 * s1 - g1 * s3) * sd
        sc3 = s3 * cd + (g1 * s2 - g2 * s1) * sd
        h1 += hc * sc1
        h2 += hc * sc2
        h3 += hc * sc3
        T += hc * (sc1 * w1 + sc2 * w2 + sc3 * w3)
    if fuel != 0:
        isg = ic + nc
        J = fpar[L.F_FUEL_J]
        sg1, sg2, sg3 = y[isg], y[isg + 1], y[isg + 2]
        h1 += J * sg1
        h2 += J * sg2
        h3 += J * sg3
        T += J * (w1 * sg1 + w2 * sg2 + w3 * sg3) + 0.5 * J * (sg1 * sg1 + sg2 * sg2 + sg3 * sg3)
    return h1, h2, h3, T


@kernel(inline="always")
def momentum_energy(y, fpar, structure, H):
    """:func:`momentum` with ``H_B`` written to ``H`` (3,); returns ``T``."""
    h1, h2, h3, T = momentum(y, fpar, structure)
    H[0] = h1
    H[1] = h2
    H[2] = h3
    return T
