"""Batch integration: many trajectories of one model structure in one compiled, parallel call.

One ``prange`` loop over runs; each run integrates with the same arithmetic as the single-run
kernels (:func:`polhode.integrators.rk4.rk4`, :func:`polhode.integrators.dop853.dop853`) and folds
its trajectory into a few numbers on the fly, so memory is O(runs), never O(runs x steps).
Each run only reads its own inputs and writes its own output rows: results do not depend on the
number of threads or on how runs are split into chunks.

Reductions (columns of the outputs, see the ``FR_*`` and ``IR_*`` constants), with ``e`` a unit
body axis chosen by the caller and ``H_B`` the total angular momentum in body axes
(:func:`polhode.models.equations.momentum`):

* nutation angle ``theta = arccos(H_B . e / |H_B|)`` in [0, pi] rad: its maximum over the run and
  its final value (lecture slides 27-30: the angle between H and the spin axis);
* settle time: the earliest evaluated time after which the angle between H and the *line* of
  ``e`` (either sense) stays within ``tol`` (NaN if it is not within ``tol`` at the end);
* flips: number of sign changes of the spin component ``omega . e`` (zeros skipped), e.g. the
  flips of a spin about the intermediate axis (slide 26);
* drift: the largest ``|T - T0 - dW_motor - dW_ext + dE_diss| / |T0|`` and ``||H| - |H0|| / |H0|``
  over the run (the energy balance of :mod:`polhode.models.equations`);
* orbit angle: the largest rotation angle between B and the orbit frame A of the gravity
  gradient, ``arccos((tr C_AB - 1) / 2)`` (slides 47-50), for models with a circular orbit;
* final spin axis: the body axis (1, 2, 3) with the largest ``|H_B|`` component and that
  component's sign; spin sense: the sign of ``H_B . e`` at the end.

RK4 evaluates the reductions at t = 0 and after every step; DOP853 at its output times.
"""
from __future__ import annotations

import math

import numpy as np
from numba import carray, literally, prange
from numba.extending import overload

from .._jit import KERNEL_OPTIONS, kernel, parallel_kernel
from ..core import layout as L
from ..core.fma import fma
from ..core.minmax import running_max, running_min
from ..core.nutation import cos_signed_square, projection_and_norm_sq, within_cone
from ..models import equations as E
from ..models.equations import momentum
from ..models.gravity_gradient import elliptic_phase, j2_direction
from .dop853 import dop853
from .rk4 import orbit_start, rk4_step, step_directions, time_after

# ---- reduction flags -------------------------------------------------------------------------
RED_NUTATION = 1    # max / final nutation, settle time
RED_FLIPS = 2
RED_DRIFT = 4
RED_ORBIT = 8
STOP_SETTLED = 16   # end a run at the first step (rk4) or output time (dop853) where H is within
#                     the tolerance of the axis line

# ---- float reduction columns ---------------------------------------------------------------
FR_MAX_NUTATION = 0
FR_FINAL_NUTATION = 1
FR_SETTLE = 2
FR_ENERGY_DRIFT = 3
FR_MOMENTUM_DRIFT = 4
FR_ORBIT_ANGLE = 5
N_FRED = 6
# ---- integer reduction columns -------------------------------------------------------------
IR_FLIPS = 0
IR_AXIS = 1
IR_AXIS_SIGN = 2
IR_SENSE = 3
IR_STATUS = 4       # 0 ok, else the status code of dop853
N_IRED = 5

# ---- accumulator slots of the running state of a reduction ---------------------------------
# The nutation theta and |H| are folded in without a square root per step
# (polhode.core.nutation: the smallest cos(theta) as its signed square); the extremes of |H| are
# those of |H|^2 (sqrt is monotonic, also after rounding).
_A_COS_SQ = 0       # the smallest cos(theta) |cos(theta)| so far
_A_SETTLE = 1       # settle time so far (NaN while unsettled)
_A_SIGN = 2         # last nonzero sign of omega . e
_A_FLIPS = 3
_A_T0 = 4           # initial energy
_A_H0 = 5           # initial |H|
_A_EMAX = 6
_A_H2MAX = 7        # largest |H|^2
_A_TRMIN = 8        # smallest trace of C_AB
_A_W0 = 9           # initial accumulators (3)
_A_H2MIN = 12       # smallest |H|^2
N_ACC = 13


def _orbit_trace_circular(y, fpar, structure, t, flags):
    """``tr C_AB`` with ``C_AB = C_AN(t) C_NB(q)``, orbit frame A = N at t = 0 turning about
    ``-a2`` at the mean motion (slides 47-48, :func:`polhode.trajectory.orbit_dcm_NA`)."""
    n = fpar[E.F_NORB]
    return _trace_about_a2(y, math.sin(n * t), math.cos(n * t))


def _orbit_trace_elliptic(y, fpar, structure, t, flags):
    """``tr C_AB`` on an elliptic orbit: A turns about ``-a2`` by ``u = v(t) - v(0)``."""
    s, c, _ = elliptic_phase(fpar, E.F_ORBIT, t)
    return _trace_about_a2(y, s, c)


def _orbit_trace_drifting(y, fpar, structure, t, flags):
    return _orbit_trace_j2(y, fpar, t)


def _orbit_trace(y, fpar, structure, t, flags):
    """``tr C_AB`` of the orbit of the model structure (circular, elliptic, or drifting under
    J2); an overload on the literal structure code compiles only that orbit's code, and
    nothing (the constant 4) where literal ``flags`` do not ask for ``RED_ORBIT`` (the caller
    tests ``flags``; numba would type this call anyway)."""
    if L.structure_j2(structure) != 0:
        return _orbit_trace_j2(y, fpar, t)
    if L.structure_elliptic(structure) != 0:
        return _orbit_trace_elliptic(y, fpar, structure, t, flags)
    return _orbit_trace_circular(y, fpar, structure, t, flags)


@overload(_orbit_trace, prefer_literal=True, jit_options={**KERNEL_OPTIONS, "forceinline": True})
def _orbit_trace_overload(y, fpar, structure, t, flags):
    value = getattr(structure, "literal_value", None)
    asked = getattr(flags, "literal_value", None)
    if asked is not None and not int(asked) & RED_ORBIT:
        return _no_orbit_trace
    if value is None:
        return _orbit_trace
    v = int(value)
    if (v >> L.BIT_J2) & 1:
        return _orbit_trace_drifting
    if (v >> L.BIT_ELLIPTIC) & 1:
        return _orbit_trace_elliptic
    return _orbit_trace_circular


def _no_orbit_trace(y, fpar, structure, t, flags):
    return 4.0


@kernel(inline="always")
def _trace_about_a2(y, s, c):
    """``tr C_AB`` with A turned about ``-a2`` by the angle of sine ``s`` and cosine ``c``."""
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    r00 = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
    r02 = 2.0 * (q1 * q3 + q0 * q2)
    r11 = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
    r20 = 2.0 * (q1 * q3 - q0 * q2)
    r22 = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
    return c * r00 + s * r20 + r11 - s * r02 + c * r22


@kernel(inline="always")
def _orbit_trace_j2(y, fpar, t):
    """``tr C_AB`` on an orbit drifting under J2: A's axes in N from the nadir at t and at a
    slightly later time (the direction of motion), ``C_NA = [a1 a2 a3]``."""
    d1, d2, d3 = j2_direction(fpar, E.F_ORBIT, t)
    f1, f2, f3 = j2_direction(fpar, E.F_ORBIT, t + 1e-3 / max(fpar[E.F_NORB], 1e-300))
    s = math.sqrt(d1 * d1 + d2 * d2 + d3 * d3)
    a31, a32, a33 = d1 / s, d2 / s, d3 / s
    # a3(t) x a3(t + dt) = r(t) x r(t + dt) points along the orbit normal h = -a2
    n1 = a32 * f3 - a33 * f2
    n2 = a33 * f1 - a31 * f3
    n3 = a31 * f2 - a32 * f1
    s = -math.sqrt(n1 * n1 + n2 * n2 + n3 * n3)
    a21, a22, a23 = n1 / s, n2 / s, n3 / s
    a11 = a22 * a33 - a23 * a32
    a12 = a23 * a31 - a21 * a33
    a13 = a21 * a32 - a22 * a31
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    # tr(C_AN C_NB) = sum_k a_k . (C_NB e_k)
    b1 = (1.0 - 2.0 * (q2 * q2 + q3 * q3), 2.0 * (q1 * q2 + q0 * q3), 2.0 * (q1 * q3 - q0 * q2))
    b2 = (2.0 * (q1 * q2 - q0 * q3), 1.0 - 2.0 * (q1 * q1 + q3 * q3), 2.0 * (q2 * q3 + q0 * q1))
    b3 = (2.0 * (q1 * q3 + q0 * q2), 2.0 * (q2 * q3 - q0 * q1), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
    return (a11 * b1[0] + a12 * b1[1] + a13 * b1[2] + a21 * b2[0] + a22 * b2[1] + a23 * b2[2]
            + a31 * b3[0] + a32 * b3[1] + a33 * b3[2])


@kernel
def _reduce_start(y, t, fpar, ipar, fns, structure, e, cos_tol, flags, acc):
    """Initialise the running reduction ``acc`` with the state at t = 0 and evaluate it there."""
    h1, h2, h3, T = momentum(y, fpar, ipar, fns, structure)
    acc[_A_COS_SQ] = 4.0                # above any cos(theta) |cos(theta)|
    acc[_A_SETTLE] = 0.0
    acc[_A_SIGN] = 0.0
    acc[_A_FLIPS] = 0.0
    acc[_A_T0] = T
    _, h_sq = projection_and_norm_sq(h1, h2, h3, e)
    acc[_A_H0] = math.sqrt(h_sq)
    acc[_A_EMAX] = 0.0
    acc[_A_H2MAX] = h_sq
    acc[_A_H2MIN] = h_sq
    acc[_A_TRMIN] = 4.0
    ia = L.structure_work(structure)
    for k in range(3):
        acc[_A_W0 + k] = y[ia + k] if L.structure_acc(structure) != 0 else 0.0
    _reduce_step(y, t, fpar, ipar, fns, structure, e, cos_tol, flags, acc)


@kernel(forceinline=True)
def _reduce_step(y, t, fpar, ipar, fns, structure, e, cos_tol, flags, acc):
    """Fold the state ``y`` at time ``t`` into the running reduction ``acc`` (inlined into the
    step loops: an opaque call there would keep the state out of registers). Written without
    data-dependent branches (every update a select) and without writing an array, so that a loop
    over the SoA lanes can vectorise it (:mod:`polhode.integrators.batch_soa`,
    :mod:`polhode.integrators.batch_rigid`): inlined by LLVM (``forceinline``), since numba's
    own inlining (``inline="always"``) left control flow that kept such a loop scalar, and with
    ``e`` a tuple where the caller has one (loads of an argument array in the lane loop did
    the same)."""
    reduce_rates(y, t, fpar, ipar, fns, structure, e, cos_tol, flags, acc)
    if flags & RED_ORBIT:
        acc[_A_TRMIN] = running_min(_orbit_trace(y, fpar, structure, t, flags), acc[_A_TRMIN])


@kernel(forceinline=True)
def reduce_rates(y, t, fpar, ipar, fns, structure, e, cos_tol, flags, acc):
    """The reductions of :func:`_reduce_step` but the orbit angle: those that read the rates,
    the internal states and the work, not the attitude."""
    if flags & (RED_NUTATION | RED_DRIFT):
        h1, h2, h3, T = momentum(y, fpar, ipar, fns, structure)
        d, h_sq = projection_and_norm_sq(h1, h2, h3, e)
        if flags & RED_NUTATION:
            acc[_A_COS_SQ] = running_min(cos_signed_square(d, h_sq), acc[_A_COS_SQ])
            # a settle time stays until the run leaves the tolerance: inside it, the kept
            # time (earlier than t), or t where none is kept (NaN; running_min passes it over)
            # (NaN outside as an addition, so that the kept time is used in every lane: in
            # one arm of a conditional, LLVM makes its load a masked load)
            outside = 0.0 if within_cone(d, h_sq, cos_tol) else np.nan
            acc[_A_SETTLE] = running_min(acc[_A_SETTLE], t) + outside
        if flags & RED_DRIFT:
            bal = T - acc[_A_T0]
            if L.structure_acc(structure) != 0:
                ia = L.structure_work(structure)
                bal -= (y[ia] - acc[_A_W0]) + (y[ia + 1] - acc[_A_W0 + 1])
                bal += y[ia + 2] - acc[_A_W0 + 2]
            # the largest |bal| and the extremes of |H|^2; divided by |T0| and |H0| at the end:
            # the same numbers (rounding is monotonic, so max(fl(x / t)) = fl(max(x) / t)) without
            # two divisions a step
            acc[_A_EMAX] = running_max(abs(bal), acc[_A_EMAX])
            acc[_A_H2MAX] = running_max(h_sq, acc[_A_H2MAX])
            acc[_A_H2MIN] = running_min(h_sq, acc[_A_H2MIN])
    if flags & RED_FLIPS:
        s = fma(y[4], e[0], fma(y[5], e[1], y[6] * e[2]))
        moved = 1.0 if s != 0.0 else 0.0
        sg = 1.0 if s > 0.0 else -1.0
        old = acc[_A_SIGN]
        # a flip: s of the other sign than the kept one (old is -1, 0 or 1, so s old is exact)
        acc[_A_FLIPS] += 1.0 if s * old < 0.0 else 0.0
        # sg where omega . e is not 0, else the old sign: exact in {-1, 0, 1}, and an unconditional
        # store (polhode.core.minmax)
        acc[_A_SIGN] = old + (sg - old) * moved


@kernel(forceinline=True)
def reduce_orbit_circular(y, sn, cs, acc):
    """The orbit angle's update of :func:`_reduce_step` on a circular orbit, with ``(sn, cs) =
    (sin, cos)(n t)`` computed by the caller (once for all the runs of one orbit): the same
    numbers as :func:`_orbit_trace_circular`."""
    acc[_A_TRMIN] = running_min(_trace_about_a2(y, sn, cs), acc[_A_TRMIN])


@kernel
def _clip_acos(c):
    return math.acos(min(1.0, max(-1.0, c)))


@kernel
def _reduce_finish(y, fpar, ipar, fns, structure, e, flags, acc, status, fred, ired):
    """Write the reductions of one run into its rows ``fred`` (N_FRED,) and ``ired`` (N_IRED,)."""
    for k in range(N_FRED):
        fred[k] = np.nan
    h1, h2, h3, _ = momentum(y, fpar, ipar, fns, structure)
    he, h_sq = projection_and_norm_sq(h1, h2, h3, e)
    hn = math.sqrt(h_sq)
    if flags & RED_NUTATION:
        c2 = acc[_A_COS_SQ]
        fred[FR_MAX_NUTATION] = _clip_acos(math.copysign(math.sqrt(abs(c2)), c2))
        c = he / hn if hn > 0.0 else 1.0
        fred[FR_FINAL_NUTATION] = _clip_acos(c)
        fred[FR_SETTLE] = acc[_A_SETTLE]
    if flags & RED_DRIFT:
        t0 = abs(acc[_A_T0]) if acc[_A_T0] != 0.0 else 1.0
        h0 = acc[_A_H0] if acc[_A_H0] != 0.0 else 1.0
        fred[FR_ENERGY_DRIFT] = acc[_A_EMAX] / t0
        # max ||H| - |H0|| over the run, from the extremes of |H|^2: the same number as
        # |H| step by step (sqrt and the subtraction are monotonic, also after rounding)
        h_hi = math.sqrt(acc[_A_H2MAX]) - acc[_A_H0]
        h_lo = acc[_A_H0] - math.sqrt(acc[_A_H2MIN])
        fred[FR_MOMENTUM_DRIFT] = (h_hi if h_hi > h_lo else h_lo) / h0
    if flags & RED_ORBIT:
        fred[FR_ORBIT_ANGLE] = _clip_acos(0.5 * (acc[_A_TRMIN] - 1.0))
    ired[IR_FLIPS] = int(acc[_A_FLIPS])
    best, hb = 1, h1                    # the first of the largest |H_i|
    if abs(h2) > abs(hb):
        best, hb = 2, h2
    if abs(h3) > abs(hb):
        best, hb = 3, h3
    ired[IR_AXIS] = best
    ired[IR_AXIS_SIGN] = 1 if hb > 0.0 else (-1 if hb < 0.0 else 0)
    ired[IR_SENSE] = 1 if he > 0.0 else (-1 if he < 0.0 else 0)
    ired[IR_STATUS] = status


@kernel
def rk4_run(y0, fpar, ipar, tab, fns, structure, dt, n_steps, last_dt, e, cos_tol, flags, stride,
            y_final, fred, ired, samples):
    """One fixed-step RK4 run with on-the-fly reductions (the step of
    :func:`polhode.integrators.rk4.rk4`, operation for operation). ``samples`` (M, ny) receives the
    state every
    ``stride`` steps and at the end when ``stride > 0``. With ``STOP_SETTLED`` in ``flags`` (and
    ``RED_NUTATION``) the run ends after the first step that is settled."""
    literally(structure)
    ny = L.structure_size(structure)   # compile-time constant: loops over the state unroll
    y = carray(L.state_alloca(structure), (ny,))
    k1 = carray(L.state_alloca(structure), (ny,))
    k2 = carray(L.state_alloca(structure), (ny,))
    k3 = carray(L.state_alloca(structure), (ny,))
    k4 = carray(L.state_alloca(structure), (ny,))
    yt = carray(L.state_alloca(structure), (ny,))
    for j in range(ny):
        y[j] = y0[j]
    acc = np.empty(N_ACC)
    t = 0.0
    _reduce_start(y, t, fpar, ipar, fns, structure, e, cos_tol, flags, acc)
    row = 0
    if stride > 0:
        for j in range(ny):
            samples[0, j] = y[j]
        row = 1
    countdown = stride
    n = fpar[E.F_NORB]
    table, sa, ca = orbit_start(n, dt, 1 if L.structure_orbit(structure) == 1 else 0)
    for step in range(n_steps):
        h = dt if step < n_steps - 1 else last_dt
        sa, ca, a1, a3, m1, m3, e1, e3 = step_directions(structure, n, step, n_steps, t, h,
                                                         table, sa, ca, fpar)
        rk4_step(t, h, y, k1, k2, k3, k4, yt, a1, a3, m1, m3, e1, e3, fpar, ipar, tab, fns,
                 structure)
        t = time_after(step, n_steps, dt, last_dt)
        if flags != 0:
            _reduce_step(y, t, fpar, ipar, fns, structure, e, cos_tol, flags, acc)
            if (flags & STOP_SETTLED) and not math.isnan(acc[_A_SETTLE]):
                break
        if stride > 0:
            countdown -= 1
            if countdown == 0 or step == n_steps - 1:
                for j in range(ny):
                    samples[row, j] = y[j]
                row += 1
                countdown = stride
    for j in range(ny):
        y_final[j] = y[j]
    _reduce_finish(y, fpar, ipar, fns, structure, e, flags, acc, 0, fred, ired)


@parallel_kernel
def rk4_batch(y0, fpar, ipar, tab, fns, devs, structure, dt, n_steps, last_dt, e, cos_tol, flags,
              stride,
              y_final, fred, ired, samples):
    """RK4 for every run ``r`` of ``y0`` (N, ny) in parallel (``prange``).

    ``fpar`` is (N, nf), or (1, nf) for one model shared by all runs; ``ipar``, ``tab``,
    ``fns`` are shared (same structure code). Outputs: ``y_final`` (N, ny), ``fred`` (N, N_FRED),
    ``ired`` (N, N_IRED) and, when ``stride > 0``, ``samples`` (N, M, ny). ``structure`` is compiled
    as a literal (one specialisation per model structure, cached).
    """
    literally(structure)
    n = y0.shape[0]
    shared = fpar.shape[0] == 1
    ns = samples.shape[0]
    for r in prange(n):
        ri = np.int64(r)
        fp = fpar[0] if shared else fpar[ri]
        rk4_run(y0[ri], fp, ipar, tab, (fns, devs), structure, dt, n_steps, last_dt, e, cos_tol,
                flags,
                stride, y_final[ri], fred[ri], ired[ri], samples[ri % ns])


@kernel
def dop853_run(y0, fpar, ipar, tab, fns, structure, t_bound, t_out, rtol, atol, max_steps, e,
               cos_tol, flags, y_final, fred, ired, samples):
    """One DOP853 run (:func:`polhode.integrators.dop853.dop853`) with the reductions evaluated at
    the output times ``t_out``; ``samples`` (M, ny) is the output buffer. If the integrator stops
    early (``ired[IR_STATUS]`` != 0) the reductions cover the times it reached."""
    literally(structure)
    ny = L.structure_size(structure)
    stats = np.zeros(4, dtype=np.int64)
    stop_cos = cos_tol if flags & STOP_SETTLED else 2.0
    k = dop853(y0, t_bound, t_out, rtol, atol, np.inf, max_steps, fpar, ipar, tab, fns, structure,
               samples, stats, e, stop_cos)
    acc = np.empty(N_ACC)
    y = np.empty(ny)
    for j in range(ny):
        y[j] = samples[0, j]
    _reduce_start(y, t_out[0], fpar, ipar, fns, structure, e, cos_tol, flags, acc)
    for i in range(1, k):
        nq = 1.0 / math.sqrt(samples[i, 0] ** 2 + samples[i, 1] ** 2 + samples[i, 2] ** 2
                             + samples[i, 3] ** 2)
        for j in range(ny):
            y[j] = samples[i, j]
        for j in range(4):
            y[j] *= nq
        _reduce_step(y, t_out[i], fpar, ipar, fns, structure, e, cos_tol, flags, acc)
    for j in range(ny):
        y_final[j] = samples[k - 1, j] if k > 0 else np.nan
    _reduce_finish(y, fpar, ipar, fns, structure, e, flags, acc, stats[3], fred, ired)


@parallel_kernel
def dop853_batch(y0, fpar, ipar, tab, fns, devs, structure, t_bound, t_out, rtol, atol, max_steps,
e,
                 cos_tol, flags, y_final, fred, ired, samples, keep):
    """DOP853 for every run of ``y0`` (N, ny) in parallel; see :func:`rk4_batch`. With
    ``keep``, ``samples`` is (N, M, ny) and receives the states at ``t_out``; otherwise each run
    uses a private (M, ny) buffer."""
    literally(structure)
    n = y0.shape[0]
    ny = y0.shape[1]
    m = t_out.shape[0]
    shared = fpar.shape[0] == 1
    for r in prange(n):
        fp = fpar[0] if shared else fpar[r]
        if keep:
            buf = samples[r]
        else:
            buf = np.empty((m, ny))
        dop853_run(y0[r], fp, ipar, tab, (fns, devs), structure, t_bound, t_out, rtol, atol,
        max_steps, e,
                   cos_tol, flags, y_final[r], fred[r], ired[r], buf)
