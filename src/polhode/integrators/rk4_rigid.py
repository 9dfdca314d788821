"""RK4 for the rigid body in principal axes: Euler's equations in their per-axis form.

For a rigid body in principal axes (no CMGs; a constant body torque and the gravity gradient
allowed; wheels of constant state, see :func:`plan`, which make it a gyrostat; or the viscous
fuel ball, below),
Euler's equations (slide 9) and the gravity-gradient torque of slide
53, ``M = 3 n^2 c x (I c)``, reduce per axis to (cyclic i, j, k; rad/s^2)::

    w_i' = s_i (w_j w_k - y_i) + M_Bi / I_i,   s_i = (I_j - I_k) / I_i,   y_i = 3 n^2 c_j c_k

(Hughes, *Spacecraft Attitude Dynamics*, 4.2 and 8.1), where ``c`` is the unit vector to the
planet's centre in B, ``c_B = C_BN a3_N``. It is computed by the quaternion sandwich ``c / 2 =
a / 2 + v x (v x a) - s (v x a)`` for ``q = (s, v)``: ``C_BN = I - 2 s [v x] + 2 [v x]^2``, the
form of :mod:`polhode.models.equations` (Schaub & Junkins, ch. 3), the same function also off the
unit sphere, where RK4's stage values lie. The orbit direction is carried scaled, ``a = lambda
a3_N`` with ``lambda = 2 sqrt(3) n`` (the sandwich is linear in ``a``), so that the products of
the halves are ``y_i`` themselves. The quaternion rate is carried without the factor 1/2 (``g =
Omega(w) q``, the stage weights halved instead).

With gravity gradient, no ``s_i`` zero (not axisymmetric) and a finite ``M_Bi / (I_j - I_k)``
(``SCALED``, :func:`plan`), the stages carry ``e_i = w_i' / s_i = w_j w_k - y_i + M_Bi / (I_j -
I_k)`` and the weights of ``w`` are multiplied by ``s_i`` (:func:`_weights`): the same RK4, three
products fewer a stage. With gravity gradient the energy budget's external power is ``W_ext' =
sum_i I_i w_i w_i'`` (with ``SCALED``, ``sum_i (I_i s_i) w_i e_i``): the work-energy rate of
Euler's equations, ``T' = w . M``, whose gyroscopic term does no work (``w . (w x I w) = 0``;
Hughes 3.3), so that the power of all torques comes from the rates already computed. The
gyroscopic terms cancel only to their rounding: the power's error is below ``eps sum |I_j -
I_k| |w|^3`` (relative to the gravity-gradient power, ``eps w^2 / (3 n^2)``: about 1e-11 at 1
rad/s in low orbit), smaller than the rounding of the kinetic energy itself in a step and far
below RK4's truncation error in the energy budget. Without gravity gradient it is ``M_B . w``.

This is the same RK4 of the same equations as :func:`polhode.integrators.rk4.rk4` with the general
right-hand side, in fewer operations: equal to it to round-off (tested), not bit for bit. The
step is bound both by its floating-point operations and by their chain of dependences, so: a
product added to something is one fused multiply-add (:mod:`polhode.core.fma`: ``a * b + c``
rounded once, the same on every machine), and ``2 s + k`` two additions (:func:`_twice_plus`);
the last step (which may be shorter) is peeled off the loop, so that the weights of the others
are constants; the renormalisation of the quaternion is not waited for (:func:`_step`); the
orbit direction at the stage times comes in blocks of steps (:func:`rk4_rigid`). The C
reference ``rk4_rigid_axes`` of ``benchmarks/c_reference/rk4_rigid.c`` does the same operations
for the torque-free body and is equal to it bit for bit (the benchmarks check it).

State and output layout as in :mod:`polhode.core.layout` (q, w, the wheels' constant states or
the fuel rate ``sigma``, then the three energy-budget accumulators when ``flags`` says so: the
motor work with held wheels, the external work, the dissipated energy with the fuel ball).
With a constant internal angular momentum ``h`` (absolute free wheels, held wheels) the ``w x
h`` terms are added per axis (:func:`parameters`). A wheel held at its
relative speed ``Omega_i`` by its motor takes the motor torque ``J_i a_i . w'`` (slides 31-38:
``J_i (Omega_i' + a_i . w') = u_i`` with ``Omega_i' = 0``), whose power is ``u_i Omega_i``; so
the motor work of all held wheels is ``W_motor' = h_m . w'`` with ``h_m = sum_held J_i Omega_i
a_i`` (N m s, ``MOTOR``), the same sum as :func:`polhode.models.wheel.rates`' in another
order.

With the viscous fuel ball of Rahn & Barba (1991, eq. 2; slide 30: a spherical tank of fuel of
inertia ``J`` about its centre, rate ``sigma`` relative to the body, viscous coupling
``Delta``; ``FUEL``, no wheels, no gravity gradient), eliminating ``sigma'`` leaves per axis
(``I`` the whole body's principal moments, the fuel's included)::

    (I_i - J) w_i' = (I_j - I_k) w_j w_k + Delta sigma_i + M_Bi
    sigma_i' = -(Delta / J) sigma_i - w_i' - (w_j sigma_k - w_k sigma_j)
    E_diss' = Delta |sigma|^2

so ``s_i`` and ``M_Bi / I_i`` take ``I_i - J`` for ``I_i`` (:func:`parameter_rows`), the
same equations as :mod:`polhode.models.fuel_ball` with the diagonal effective mass matrix
``diag(I) - J Id``, whose inverse the general kernel multiplies by.
"""
from __future__ import annotations

import math

import numpy as np
from numba import literally

from .._jit import kernel
from ..core import layout as L
from ..core.fma import fma
from ..models import equations as E
from ..models import wheel as W
from .rk4 import ANCHOR_STEPS, orbit_table, start_samples, time_after, unit_scale

#: ``flags`` bits (a compile-time literal): gravity gradient, energy-budget accumulators, a
#: non-zero body torque, a constant internal angular momentum (a gyrostat), and the stages
#: carrying ``e_i = w_i' / s_i`` (gravity gradient, no ``s_i`` zero: module docstring), and
#: the motor work of held wheels (with ``ACC``), the viscous fuel ball
GG = 1
ACC = 2
TORQUE = 4
MOMENTUM = 8
SCALED = 16
MOTOR = 32
FUEL = 64

# parameter vector ``par``
P_S = 0         # (3) s_i = (I_j - I_k) / I_i (/ (I_i - J) with the fuel ball: A_i below)
P_MU = 3        # (3) M_Bi / A_i, rad/s^2
P_L = 6         # lambda = 2 sqrt(3) n, 1/s: the scale of the orbit direction (rad/s)
P_N = 7         # mean motion n, rad/s
P_I = 8         # (3) I_i, kg m^2 (the external power with gravity gradient, not SCALED)
P_MB = 11       # (3) body torque M_B, N m (its power without gravity gradient)
P_B = 14        # (3) h_j / I_i: the gyrostat terms w_i' += P_B[i] w_k - P_C[i] w_j, 1/s
P_C = 17        # (3) h_k / I_i
P_ES = 20       # (3) M_Bi / (I_i s_i) = M_Bi / (I_j - I_k), rad/s^2 (0 where s_i = 0)
P_JS = 23       # (3) I_i s_i = I_j - I_k, kg m^2 (to round-off; the power with SCALED,
#                 never with the fuel ball)
P_HM = 26       # (3) h_m: the held wheels' momentum, N m s (their motor power h_m . w')
P_FD = 29       # (3) Delta / (I_i - J): the fuel's reaction per rate, 1/s
P_FK = 32       # Delta / J, 1/s
P_FV = 33       # Delta, N m s (the dissipated power)
P_SIZE = 34     # the length of parameter_tuple


def parameters(moments, body_torque, mean_motion, momentum=(0.0, 0.0, 0.0),
               motor_momentum=(0.0, 0.0, 0.0), fuel=None):
    """``par`` for principal moments ``I_i`` (kg m^2), a constant body torque (N m, principal
    axes), the orbit's mean motion (rad/s; 0 without gravity gradient), a constant internal
    angular momentum ``h`` (N m s, principal axes; ``H = diag(I) w + h``, a gyrostat:
    ``w_i' = s_i w_j w_k - (w_j h_k - w_k h_j) / I_i``, Hughes 2.5) and the part ``h_m`` of
    ``h`` that wheels held by their motors carry (N m s; motor power ``h_m . w'``, W); ``fuel``
    the fuel ball's ``(J, Delta)`` (kg m^2, N m s) or ``None``."""
    return parameter_rows(np.reshape(np.asarray(moments, float), (1, 3)),
                          np.reshape(np.asarray(body_torque, float), (1, 3)), mean_motion,
                          np.reshape(np.asarray(momentum, float), (1, 3)),
                          np.reshape(np.asarray(motor_momentum, float), (1, 3)),
                          None if fuel is None else np.reshape(np.asarray(fuel, float), (1, 2)))[0]


def parameter_rows(moments, body_torque, mean_motion, momentum, motor_momentum=None, fuel=None):
    """:func:`parameters` of N runs at once: ``(N, P_SIZE)`` from (N, 3) moments, body torques,
    internal momenta, held wheels' momenta (default 0) and fuel balls' ``(J, Delta)`` (N, 2)
    (default none; the same IEEE operations, element by element)."""
    I = np.asarray(moments, dtype=float)
    Ij, Ik = np.roll(I, -1, axis=1), np.roll(I, -2, axis=1)        # cyclic (i, j, k)
    h = np.asarray(momentum, dtype=float)
    if fuel is not None and np.any(h):
        raise ValueError("parameter_rows: a fuel ball with an internal momentum (wheels) is not "
                         "a model of this kernel (plan_rows rejects it)")
    par = np.zeros((I.shape[0], P_SIZE))
    # the divisor of Euler's equations: I_i, or I_i - J with the fuel ball (the effective mass)
    A = I if fuel is None else I - np.asarray(fuel, dtype=float)[:, :1]
    s = (Ij - Ik) / A
    mu = np.asarray(body_torque, dtype=float) / A
    par[:, P_S:P_S + 3] = s
    par[:, P_MU:P_MU + 3] = mu
    par[:, P_L] = 2.0 * math.sqrt(3.0 * mean_motion * mean_motion)  # lambda^2 / 4 = 3 n^2
    par[:, P_N] = mean_motion
    par[:, P_I:P_I + 3] = I
    par[:, P_MB:P_MB + 3] = body_torque
    par[:, P_B:P_B + 3] = np.roll(h, -1, axis=1) / I       # (h2 / I1, h3 / I2, h1 / I3)
    par[:, P_C:P_C + 3] = np.roll(h, -2, axis=1) / I       # (h3 / I1, h1 / I2, h2 / I3)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        par[:, P_ES:P_ES + 3] = np.where(s != 0.0, mu / np.where(s != 0.0, s, 1.0), 0.0)
    par[:, P_JS:P_JS + 3] = I * s                           # inf above where it overflows
    if motor_momentum is not None:
        par[:, P_HM:P_HM + 3] = motor_momentum
    if fuel is not None:
        J, D = np.asarray(fuel, dtype=float)[:, 0], np.asarray(fuel, dtype=float)[:, 1]
        par[:, P_FD:P_FD + 3] = D[:, None] / A
        par[:, P_FK] = D / J
        par[:, P_FV] = D
    return par


#: layout's structure accessors as plain Python (a compiled kernel called from Python costs a
#: few us)
_STRUCTURE_FIELDS = tuple(getattr(f, "py_func", f) for f in (
    L.structure_wheels, L.structure_acc, L.structure_gg, L.structure_cmgs, L.structure_fuel,
    L.structure_inertial, L.structure_diagonal_inertia, L.structure_diagonal_mass,
    L.structure_devices))


#: The structure of the models this kernel integrates, as an allow list: the wheel count and
#: these bits of :func:`polhode.core.layout.structure_code`. A model with any other bit set (CMGs,
#: devices, an inertial torque, an elliptic or J2 orbit, or a model added later, whose bit is not
#: here) takes the general kernel, whose right-hand side is the models' own.
_ALLOWED = L.WHEEL_COUNT_MASK | sum(1 << b for b in (
    L.BIT_FUEL, L.BIT_GRAVITY_GRADIENT, L.BIT_ACCUMULATORS, L.BIT_DIAGONAL_INERTIA,
    L.BIT_DIAGONAL_MASS, L.BIT_WHEEL_TORQUES, L.BIT_NO_MOTOR_POWER, L.BIT_NO_DISSIPATION))
#: bits every model of this kernel has: the per-axis equations need diagonal I and A^-1
_REQUIRED = L.DIAGONAL_INERTIA | L.DIAGONAL_MASS


def plan(model, y0):
    """``(par, flags)`` when :func:`rk4_rigid` integrates the packed ``model`` (plain Python):
    diagonal inertia and effective mass matrix, no CMGs or inertial torque, and every wheel with
    a constant state (``LAW_ABSOLUTE``, or a speed held by its motor, whose motor work is
    integrated with the energy budget, ``MOTOR``), gravity gradient only without wheels and on
    a circular orbit, the fuel ball (``FUEL``) only without wheels or gravity gradient; else
    ``None``. ``SCALED`` where the module docstring says."""
    found = plan_rows(model, model[0][None, :], np.asarray(y0)[None, :])
    return None if found is None else (found[0][0], found[1])


def plan_rows(model, fpar, y0, want_par=True):
    """:func:`plan` for N runs of one model structure with parameter rows ``fpar`` (N, nf) or
    (1, nf) and initial states ``y0`` (N, ny): ``(par (N or 1, P_SIZE), flags)``, one set of
    flags for all runs (``MOMENTUM`` if any run has an internal momentum, ``SCALED`` only if
    every run qualifies), or ``None``. ``model``'s structure must carry the diagonal bits of
    these rows (:func:`polhode.models.equations.with_diagonal_bits`). With ``want_par=False`` only
    the flags are wanted: ``par`` is ``None`` where the flags do not need it (no gravity
    gradient)."""
    _, ipar, _, _, structure = model
    if structure & ~_ALLOWED or (structure & _REQUIRED) != _REQUIRED:
        return None
    nw, acc, gg, cmgs, fuel, inertial, diag_i, diag_m, devices = (
        f(structure) for f in _STRUCTURE_FIELDS)
    if (gg and nw) or (fuel and (nw or gg)):
        return None
    rows = max(fpar.shape[0], y0.shape[0]) if nw else fpar.shape[0]
    h = np.zeros((rows, 3))
    hm = np.zeros((rows, 3))            # the held wheels' part of h (their motor power)
    for i in range(nw):
        law = ipar[E.wheel_codes(nw, i)]
        if law not in (W.LAW_ABSOLUTE, W.LAW_SPEED):
            return None
        o = E.wheel_params(nw, i)
        hw = fpar[:, o:o + 3] * (fpar[:, o + W.W_INERTIA] * y0[:, L.WHEELS + i])[:, None]
        h += hw
        if law == W.LAW_SPEED:
            hm += hw
    moments = fpar[:, [E.F_I, E.F_I + 4, E.F_I + 8]]
    body = fpar[:, E.F_MB:E.F_MB + 3]
    norb = fpar[:, E.F_NORB]
    if gg and np.any(norb != norb[0]):
        return None                     # one orbit for every run (the directions are shared)
    flags = ((GG if gg else 0) | (ACC if acc else 0) | (TORQUE if np.any(body) else 0)
             | (MOMENTUM if np.any(h) else 0) | (MOTOR if acc and np.any(hm) else 0)
             | (FUEL if fuel else 0))
    if not (want_par or gg):
        return None, flags
    par = parameter_rows(np.broadcast_to(moments, (rows, 3)), np.broadcast_to(body, (rows, 3)),
                         float(norb[0]) if gg else 0.0, h, hm,
                         fpar[:, [E.F_FUEL_J, E.F_FUEL_D]] if fuel else None)
    if (gg and not flags & MOMENTUM and np.all(par[:, P_S:P_S + 3] != 0.0)
            and np.all(np.isfinite(par[:, P_ES:P_ES + 3]))):
        flags |= SCALED
    return par, flags


@kernel(forceinline=True)
def parameter_tuple(p):
    """The tuple of ``par`` (``P_SIZE`` values; any 1-D view, such as a lane's column of
    :mod:`polhode.integrators.batch_rigid`'s block) that :func:`_rates` reads: scalars, which
    LLVM keeps in registers across a loop (loads that are not used are removed)."""
    return (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12],
            p[13], p[14], p[15], p[16], p[17], p[18], p[19], p[20], p[21], p[22], p[23], p[24],
            p[25], p[26], p[27], p[28], p[29], p[30], p[31], p[32], p[33])


@kernel(forceinline=True)
def _rates(q0, q1, q2, q3, w1, w2, w3, sg1, sg2, sg3, c, an1, an3, flags, z0, z1, z2, z3,
           gs, first):
    """``(g0, g1, g2, g3, d1, d2, d3, W_ext', W_motor', v1, v2, v3, E_diss')``: Euler's
    equations at ``(q, w)``, ``d_i = w_i'`` (``e_i = w_i' / s_i`` with ``SCALED``), and ``g = gs
    Omega(w) z = 2 gs z'``, the quaternion rate at ``gs z``, with ``FUEL`` the fuel's ``v =
    sigma'`` at ``sigma = sg`` and its dissipated power, for the parameters ``c`` (the tuple of
    ``par``: scalars, which LLVM keeps in registers across the loop, where array loads could not
    be hoisted past the output stores); ``a = lambda a3_N = [an1, 0, an3]`` (read with gravity
    gradient only).

    ``z = q`` and ``gs = 1.0`` (which LLVM folds away) but for the first stage of a step
    (``first``, :func:`_step`), where ``z`` is the step's raw result and ``q = gs z``: there the
    direction is computed from ``z`` too, ``c(gs z) / 2 = a / 2 + gs^2 (c(z) - a) / 2`` (the
    sandwich's quadratic part is homogeneous)."""
    (s1, s2, s3, mu1, mu2, mu3, _, _, I1, I2, I3, MB1, MB2, MB3,
     B1, B2, B3, C1, C2, C3, es1, es2, es3, J1, J2, J3, HM1, HM2, HM3, FD1, FD2, FD3, FK,
     FV) = c
    if flags & GG:
        x0, x1, x2, x3 = (z0, z1, z2, z3) if first else (q0, q1, q2, q3)
        # u = v x a with a = (an1, 0, an3), then c / 2 = a / 2 + v x u - s u
        u1 = x2 * an3
        u2 = fma(x3, an1, -(x1 * an3))
        u3 = -(x2 * an1)
        if first:
            xs = gs * gs
            c1 = fma(xs, fma(x2, u3, fma(-x3, u2, -(x0 * u1))), 0.5 * an1)
            c2 = xs * fma(-x0, u2, fma(x3, u1, -(x1 * u3)))
            c3 = fma(xs, fma(x1, u2, fma(-x2, u1, -(x0 * u3))), 0.5 * an3)
        else:
            c1 = fma(x2, u3, fma(-x3, u2, fma(-x0, u1, 0.5 * an1)))
            c2 = fma(-x0, u2, fma(x3, u1, -(x1 * u3)))       # u2 is the last one ready
            c3 = fma(x1, u2, fma(-x2, u1, fma(-x0, u3, 0.5 * an3)))
        # a carries lambda: c_j c_k here is y_i = 3 n^2 c_j c_k of the unit c
        d1 = fma(-c2, c3, w2 * w3)
        d2 = fma(-c3, c1, w3 * w1)
        d3 = fma(-c1, c2, w1 * w2)
    else:
        d1 = w2 * w3
        d2 = w3 * w1
        d3 = w1 * w2
    if not flags & SCALED:
        d1 *= s1
        d2 *= s2
        d3 *= s3
    if flags & MOMENTUM:        # never with SCALED (plan): these terms are not divided by s_i
        d1 = fma(B1, w3, fma(-C1, w2, d1))
        d2 = fma(B2, w1, fma(-C2, w3, d2))
        d3 = fma(B3, w2, fma(-C3, w1, d3))
    if flags & TORQUE:
        d1 += es1 if flags & SCALED else mu1
        d2 += es2 if flags & SCALED else mu2
        d3 += es3 if flags & SCALED else mu3
    v1 = v2 = v3 = pd = 0.0
    if flags & FUEL:            # the fuel's reaction Delta sigma / (I_i - J), never SCALED
        d1 = fma(FD1, sg1, d1)
        d2 = fma(FD2, sg2, d2)
        d3 = fma(FD3, sg3, d3)
        # sigma' = -(Delta / J) sigma - w' - w x sigma
        v1 = fma(-FK, sg1, -d1) - fma(w2, sg3, -(w3 * sg2))
        v2 = fma(-FK, sg2, -d2) - fma(w3, sg1, -(w1 * sg3))
        v3 = fma(-FK, sg3, -d3) - fma(w1, sg2, -(w2 * sg1))
        if flags & ACC:
            pd = FV * fma(sg1, sg1, fma(sg2, sg2, sg3 * sg3))
    p = 0.0
    if flags & ACC:             # the power of the external torques, W_ext' = w . M
        if flags & SCALED:      # = sum I_i w_i w_i' (module docstring)
            p = fma(J1 * w1, d1, fma(J2 * w2, d2, J3 * w3 * d3))
        elif flags & GG:
            p = fma(I1 * w1, d1, fma(I2 * w2, d2, I3 * w3 * d3))
        elif flags & TORQUE:
            p = fma(MB1, w1, fma(MB2, w2, MB3 * w3))
    pm = 0.0
    if flags & MOTOR:           # the held wheels' motor power h_m . w' (never with SCALED: no
        pm = fma(HM1, d1, fma(HM2, d2, HM3 * d3))       # wheels with gravity gradient)
    return (gs * fma(-z1, w1, fma(-z2, w2, -(z3 * w3))), gs * fma(z0, w1, fma(z2, w3, -(z3 * w2))),
            gs * fma(z0, w2, fma(-z1, w3, z3 * w1)), gs * fma(z0, w3, fma(z1, w2, -(z2 * w1))),
            d1, d2, d3, p, pm, v1, v2, v3, pd)


@kernel(forceinline=True)
def _step(q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, r0, r1, r2, r3, nq, c, a1, a3,
          m1, m3, e1, e3, wt, flags):
    """One RK4 step (weights ``wt`` of :func:`_weights`) from ``q, w``, the fuel rate ``x``,
    the external work ``wx``, the motor work ``wm`` and the dissipated energy ``wd``, with the
    orbit directions ``(a1, a3)``, ``(m1, m3)``, ``(e1, e3)`` at the stage times (``(an1,
    an3)`` of :func:`_rates`): ``(q, w, x, wx, wm, wd, r, nq)`` after it, ``q = nq r``
    renormalised (:func:`polhode.integrators.rk4.unit_scale`) and ``r`` as :func:`advance`
    left it."""
    r0, r1, r2, r3, w1, w2, w3, x1, x2, x3, wx, wm, wd, ssq = advance(
        q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, r0, r1, r2, r3, nq, c, a1, a3, m1,
        m3, e1, e3, wt, flags)
    nq = unit_scale(ssq)
    return (r0 * nq, r1 * nq, r2 * nq, r3 * nq, w1, w2, w3, x1, x2, x3, wx, wm, wd, r0, r1, r2,
            r3, nq)


@kernel(forceinline=True)
def advance(q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, r0, r1, r2, r3, nq, c, a1, a3,
            m1, m3, e1, e3, wt, flags):
    """The RK4 step of :func:`_step` before the renormalisation: ``(r, w, x, wx, wm, wd,
    |r|^2)``, the
    quaternion ``r`` as the step leaves it (the next step's ``q`` is ``unit_scale(|r|^2) r``).
    The structure-of-arrays batch (:mod:`polhode.integrators.batch_rigid`) calls it lane by
    lane and renormalises all lanes at once.

    The renormalisation is not waited for where it need not be: the first stage's quaternion
    rate, linear in the quaternion, is evaluated at ``r`` and scaled, ``g(nq r) = nq g(r)``
    (exact), and the direction to the planet is computed from ``r`` too, its quadratic part
    scaled by ``nq^2`` (:func:`_rates`; equal to round-off), so that both start while ``nq`` is
    computed; everything else uses ``q``."""
    hq, hh, h12, h6, b1, b2, b3, f1, f2, f3, h6s1, h6s2, h6s3 = wt
    # the fuel rate's stage weights are b1 and f1: h / 2 and h, since FUEL is never SCALED
    (g10, g11, g12, g13, k11, k12, k13, p1, o1, v11, v12, v13, d1) = _rates(
        q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, c, a1, a3, flags, r0, r1, r2, r3, nq, True)
    (g20, g21, g22, g23, k21, k22, k23, p2, o2, v21, v22, v23, d2) = _stage(
        q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, g10, g11, g12, g13, k11, k12, k13, v11, v12,
        v13, hq, b1, b2, b3, b1, c, m1, m3, flags)
    (g30, g31, g32, g33, k31, k32, k33, p3, o3, v31, v32, v33, d3) = _stage(
        q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, g20, g21, g22, g23, k21, k22, k23, v21, v22,
        v23, hq, b1, b2, b3, b1, c, m1, m3, flags)
    (g40, g41, g42, g43, k41, k42, k43, p4, o4, v41, v42, v43, d4) = _stage(
        q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, g30, g31, g32, g33, k31, k32, k33, v31, v32,
        v33, hh, f1, f2, f3, f1, c, e1, e3, flags)
    # k1 + 2 (k2 + k3) + k4
    r0 = fma(h12, _twice_plus(g20 + g30, g10) + g40, q0)
    r1 = fma(h12, _twice_plus(g21 + g31, g11) + g41, q1)
    r2 = fma(h12, _twice_plus(g22 + g32, g12) + g42, q2)
    r3 = fma(h12, _twice_plus(g23 + g33, g13) + g43, q3)
    w1 = fma(h6s1, _twice_plus(k21 + k31, k11) + k41, w1)
    w2 = fma(h6s2, _twice_plus(k22 + k32, k12) + k42, w2)
    w3 = fma(h6s3, _twice_plus(k23 + k33, k13) + k43, w3)
    if flags & ACC:
        wx = fma(h6, _twice_plus(p2 + p3, p1) + p4, wx)
    if flags & MOTOR:
        wm = fma(h6, _twice_plus(o2 + o3, o1) + o4, wm)
    if flags & FUEL:
        x1 = fma(h6, _twice_plus(v21 + v31, v11) + v41, x1)
        x2 = fma(h6, _twice_plus(v22 + v32, v12) + v42, x2)
        x3 = fma(h6, _twice_plus(v23 + v33, v13) + v43, x3)
        if flags & ACC:
            wd = fma(h6, _twice_plus(d2 + d3, d1) + d4, wd)
    return (r0, r1, r2, r3, w1, w2, w3, x1, x2, x3, wx, wm, wd, norm_sq(r0, r1, r2, r3))


@kernel(forceinline=True)
def norm_sq(r0, r1, r2, r3):
    """``|r|^2`` of a quaternion as :func:`advance` computes it (the batch's exact
    renormalisation computes it again, the same number)."""
    return fma(r0, r0, r1 * r1) + fma(r2, r2, r3 * r3)


@kernel(forceinline=True)
def _weights(h, par, flags):
    """The weights of a step of ``h``: ``(h/4, h/2, h/12, h/6, (h/2) S, h S, (h/6) S)`` (the
    quaternion's, halved: ``g = 2 q'``; then those of ``w``), ``S = (s_1, s_2, s_3)`` with
    ``SCALED``, else ``(1, 1, 1)``."""
    hh = 0.5 * h
    h6 = h / 6.0
    if flags & SCALED:
        s1, s2, s3 = par[P_S], par[P_S + 1], par[P_S + 2]
    else:
        s1 = s2 = s3 = 1.0
    return (0.25 * h, hh, h / 12.0, h6, hh * s1, hh * s2, hh * s3, h * s1, h * s2, h * s3,
            h6 * s1, h6 * s2, h6 * s3)


@kernel(forceinline=True)
def _twice_plus(s, k):
    """``2 s + k`` as ``(s + s) + k``: bit for bit ``fma(2.0, s, k)`` (the doubling is exact),
    in two additions, for which the processor has more ports than for products."""
    d = s + s
    return d + k


@kernel(forceinline=True)
def _stage(q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, g0, g1, g2, g3, k1, k2, k3, v1, v2, v3, bq,
           b1, b2, b3, bx, c, an1, an3, flags):
    """The rates at the stage value ``(q + bq g, w + b k, x + bx v)`` (``g = 2 q'``, so ``bq`` is
    half the stage weight; ``b`` the stage weight of each rate component, :func:`_weights`;
    ``bx`` the fuel rate's, read with ``FUEL`` only)."""
    u0, u1, u2, u3 = fma(bq, g0, q0), fma(bq, g1, q1), fma(bq, g2, q2), fma(bq, g3, q3)
    if flags & FUEL:
        x1, x2, x3 = fma(bx, v1, x1), fma(bx, v2, x2), fma(bx, v3, x3)
    return _rates(u0, u1, u2, u3, fma(b1, k1, w1), fma(b2, k2, w2), fma(b3, k3, w3), x1, x2, x3,
                  c, an1, an3, flags, u0, u1, u2, u3, 1.0, False)


@kernel(forceinline=True)
def _sample(row, t, q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, y0, out_t, out_y,
            flags):
    """Write row ``row`` of the output (the wheels' constant states from ``y0``, the external
    work ``wx`` with ``ACC``, the motor work ``wm`` with ``MOTOR``, the fuel rate ``x`` and the
    dissipated energy ``wd`` with ``FUEL``, the other accumulators as in ``y0``); returns the
    next row."""
    ny = out_y.shape[1]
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
    if flags & ACC:
        out_y[row, ny - 2] = wx
    if flags & MOTOR:
        out_y[row, ny - 3] = wm
    if flags & FUEL:                    # no wheels: sigma right after w
        out_y[row, 7] = x1
        out_y[row, 8] = x2
        out_y[row, 9] = x3
        if flags & ACC:
            out_y[row, ny - 1] = wd
    return row + 1


@kernel(forceinline=True)
def _turn(ca, sa, table, i):
    """``(cos, sin)(phi_a + theta_i)`` from the anchor ``(cos, sin)(phi_a) = (ca, sa)`` and
    ``(cos, sin)(theta_i)`` in ``table[i]`` (angle addition)."""
    c, s = table[i, 0], table[i, 1]
    return fma(ca, c, -(sa * s)), fma(sa, c, ca * s)


@kernel(forceinline=True)
def block_directions(ca, sa, table, j):
    """``(m1, m3, e1, e3)``: ``lambda a3_N`` at the middle and the end of step ``j`` of a block
    anchored at ``lambda (cos, sin)(phi_a) = (ca, sa)`` (:func:`rk4_rigid`)."""
    m3, m1 = _turn(ca, sa, table, 2 * j + 1)
    e3, e1 = _turn(ca, sa, table, 2 * j + 2)
    return -m1, m3, -e1, e3


@kernel(forceinline=True)
def direct_directions(lam, n, t, h):
    """``lambda a3_N = lambda [-sin, 0, cos](n tau)`` at ``tau = t, t + h/2, t + h`` by direct
    ``sin``/``cos`` (the last step of :func:`rk4_rigid`)."""
    return (-lam * math.sin(n * t), lam * math.cos(n * t),
            -lam * math.sin(n * (t + 0.5 * h)), lam * math.cos(n * (t + 0.5 * h)),
            -lam * math.sin(n * (t + h)), lam * math.cos(n * (t + h)))


@kernel
def rk4_rigid(y0, dt, n_steps, last_dt, stride, par, flags, out_t, out_y):
    """:func:`polhode.integrators.rk4.rk4` for the rigid body in principal axes (module docstring):
    ``n_steps`` steps of ``dt`` (the last ``last_dt``), a sample every ``stride`` steps, the
    quaternion renormalised after each step. ``flags`` (literal, :func:`plan`): ``GG``, ``ACC``,
    ``TORQUE``, ``MOMENTUM``, ``SCALED``, ``MOTOR``, ``FUEL`` (without one, its terms in ``par``
    are not read).
    Returns the number of rows written.

    The orbit direction ``lambda a3_N = lambda [-sin nt, 0, cos nt]`` at the stage times: in
    blocks of ``ANCHOR_STEPS`` steps, from ``sin``/``cos`` at the block's start and a table of
    the phase advances (:func:`polhode.integrators.rk4.orbit_table`), each value a few ulp from the
    direct one (anchor, table entry, one rotation: no accumulation), as
    :func:`polhode.integrators.rk4.rk4` computes them; a step starts where the step before ended.
    The last step, which may be shorter, by direct ``sin``/``cos``."""
    literally(flags)
    q0, q1, q2, q3 = y0[0], y0[1], y0[2], y0[3]
    w1, w2, w3 = y0[4], y0[5], y0[6]
    acc = flags & ACC
    ny = out_y.shape[1]
    wx = y0[ny - 2] if acc else 0.0
    wm = y0[ny - 3] if flags & MOTOR else 0.0
    fuel = flags & FUEL
    x1, x2, x3 = (y0[7], y0[8], y0[9]) if fuel else (0.0, 0.0, 0.0)
    wd = y0[ny - 1] if fuel and acc else 0.0
    c = parameter_tuple(par)
    gg = flags & GG
    n = par[P_N]
    lam = par[P_L]
    table = orbit_table(n, dt, gg)              # (cos, sin) of the phase advances
    a1 = m1 = e1 = 0.0                          # lambda a3_N at the stage times
    a3 = m3 = e3 = lam
    row = start_samples(y0, out_t, out_y)
    if n_steps < 1:
        return row
    r0, r1, r2, r3, nq = q0, q1, q2, q3, 1.0    # q = nq r
    countdown = stride
    wt = _weights(dt, par, flags)               # the weights of a full step: loop constants
    start = 0
    while start < n_steps - 1:                  # the full steps, in blocks of ANCHOR_STEPS
        block = min(ANCHOR_STEPS, n_steps - 1 - start)
        if gg:
            t = start * dt
            ca = lam * math.cos(n * t)
            sa = lam * math.sin(n * t)
            e1, e3 = -sa, ca
        for j in range(block):
            if gg:
                a1, a3 = e1, e3
                m1, m3, e1, e3 = block_directions(ca, sa, table, j)
            q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, r0, r1, r2, r3, nq = _step(
                q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, r0, r1, r2, r3, nq, c, a1,
                a3, m1, m3, e1, e3, wt, flags)
            countdown -= 1
            if countdown == 0:
                t = (start + j + 1) * dt
                row = _sample(row, t, q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, y0,
                              out_t, out_y, flags)
                countdown = stride
        start += block
    t = (n_steps - 1) * dt
    h = last_dt                                 # the last step
    if gg:
        a1, a3, m1, m3, e1, e3 = direct_directions(lam, n, t, h)
    q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, r0, r1, r2, r3, nq = _step(
        q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, r0, r1, r2, r3, nq, c, a1, a3, m1,
        m3, e1, e3, _weights(h, par, flags), flags)
    t = time_after(n_steps - 1, n_steps, dt, last_dt)
    return _sample(row, t, q0, q1, q2, q3, w1, w2, w3, x1, x2, x3, wx, wm, wd, y0, out_t, out_y,
                   flags)
