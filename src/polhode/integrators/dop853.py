"""Adaptive Dormand-Prince 8(5,3) with 7th-order dense output, compiled.

The method of Hairer, Norsett & Wanner, *Solving ODEs I*, II.10 (code DOP853), with the same
coefficients, error norm (the combined 5th/3rd-order estimate), step-size control (safety 0.9,
factors in [0.2, 10], exponent -1/8) and starting-step heuristic as
``scipy.integrate.solve_ivp(method="DOP853")``, so that both take the same steps on the same
problem (tested). Output is written only at the requested sample times, from the dense output,
so memory is O(samples), never O(steps).
"""
from __future__ import annotations

import math

import numpy as np
from numba import literally
from scipy.integrate._ivp import dop853_coefficients as _coef

from .._jit import kernel
from ..core.layout import structure_size
from ..core.nutation import projection_and_norm_sq, within_cone
from ..models.equations import momentum_energy, orbit_direction, rhs_orbit

N_STAGES = _coef.N_STAGES                      # 12
N_EXT = _coef.N_STAGES_EXTENDED                # 16
A = np.ascontiguousarray(_coef.A, dtype=np.float64)
B = np.ascontiguousarray(_coef.B, dtype=np.float64)
C = np.ascontiguousarray(_coef.C, dtype=np.float64)
D = np.ascontiguousarray(_coef.D, dtype=np.float64)
E3 = np.ascontiguousarray(_coef.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_coef.E5, dtype=np.float64)

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
EXPONENT = -1.0 / 8.0

#: status codes returned by :func:`dop853`
OK = 0
TOO_SMALL_STEP = 1
MAX_STEPS = 2


@kernel
def _rms(x, scale):
    s = 0.0
    for j in range(x.shape[0]):
        v = x[j] / scale[j]
        s += v * v
    return math.sqrt(s / x.shape[0])


@kernel
def _initial_step(y0, f0, t_bound, max_step, rtol, atol, fpar, ipar, tab, fns, structure, work, f1):
    """Hairer's starting step (II.4), as scipy's ``select_initial_step``."""
    ny = y0.shape[0]
    scale = np.empty(ny)
    for j in range(ny):
        scale[j] = atol + abs(y0[j]) * rtol
    d0 = _rms(y0, scale)
    d1 = _rms(f0, scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, t_bound)
    for j in range(ny):
        work[j] = y0[j] + h0 * f0[j]
    a1, a3 = orbit_direction(fpar, structure, h0)
    rhs_orbit(h0, a1, a3, work, fpar, ipar, tab, fns, structure, f1)
    for j in range(ny):
        work[j] = f1[j] - f0[j]
    d2 = _rms(work, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, t_bound, max_step)


@kernel
def _settled(y, fpar, ipar, fns, structure, e, cos_tol, H):
    """True when ``H_B`` of state ``y`` is within ``arccos(cos_tol)`` of the line of ``e``."""
    momentum_energy(y, fpar, ipar, fns, structure, H)
    # the reductions' test (polhode.core.nutation), so that a run stops where its settle time
    # is set
    d, h_sq = projection_and_norm_sq(H[0], H[1], H[2], e)
    return within_cone(d, h_sq, cos_tol)


#: ``(stop_axis, stop_cos)`` of :func:`dop853` for a run without the stopping rule
NO_STOP = (np.zeros(3), 2.0)


@kernel
def dop853(y0, t_bound, t_out, rtol, atol, max_step, max_steps, fpar, ipar, tab, fns, structure,
           out_y, stats, stop_axis, stop_cos):
    """Integrate from t = 0 to ``t_bound``; write the state at each time of ``t_out`` (sorted,
    within [0, t_bound]) into ``out_y``. ``stats`` (4,) receives steps accepted, steps rejected,
    right-hand-side evaluations, status (see module constants). ``structure`` is compiled as a
    literal (one specialisation per model structure). Returns the number of samples written.

    Stopping rule: with ``stop_cos <= 1`` the run ends at the first output time t > 0 where the
    total angular momentum ``H_B`` (:func:`polhode.models.equations.momentum_energy`) is within
    ``arccos(stop_cos)`` of the line of the unit body axis ``stop_axis`` (3,), that sample
    included; ``stop_cos = 2`` never stops. Samples before the stop are those of the full run."""
    literally(structure)
    ny = structure_size(structure)     # compile-time constant: loops over the state unroll
    K = np.empty((N_EXT, ny))
    F = np.empty((7, ny))
    y = y0.copy()
    y_new = np.empty(ny)
    y_old = np.empty(ny)
    f = np.empty(ny)
    work = np.empty(ny)
    f1 = np.empty(ny)
    err5 = np.empty(ny)
    err3 = np.empty(ny)
    a1, a3 = orbit_direction(fpar, structure, 0.0)
    rhs_orbit(0.0, a1, a3, y, fpar, ipar, tab, fns, structure, f)
    nfev = 1
    n_out = t_out.shape[0]
    k = 0
    while k < n_out and t_out[k] <= 0.0:
        out_y[k, :] = y
        k += 1
    h_abs = _initial_step(y, f, t_bound, max_step, rtol, atol, fpar, ipar, tab, fns, structure,
                          work, f1)
    nfev += 1
    t = 0.0
    n_acc = 0
    n_rej = 0
    status = OK
    stopped = False
    H = np.empty(3)
    while t < t_bound:
        if n_acc >= max_steps:
            status = MAX_STEPS
            break
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        h = 0.0
        t_new = t
        while not accepted:
            if h_abs < min_step:
                status = TOO_SMALL_STEP
                break
            t_new = t + h_abs
            if t_new - t_bound > 0.0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            # stages 0..11
            for j in range(ny):
                K[0, j] = f[j]
            # stage sums run over the state in the inner loop (contiguous rows of K: SIMD)
            for s in range(1, N_STAGES):
                for j in range(ny):
                    work[j] = K[0, j] * A[s, 0]
                for r in range(1, s):
                    a = A[s, r]
                    for j in range(ny):
                        work[j] += K[r, j] * a
                for j in range(ny):
                    work[j] = y[j] + work[j] * h
                a1, a3 = orbit_direction(fpar, structure, t + C[s] * h)
                rhs_orbit(t + C[s] * h, a1, a3, work, fpar, ipar, tab, fns, structure, K[s])
            for j in range(ny):
                y_new[j] = K[0, j] * B[0]
            for r in range(1, N_STAGES):
                b = B[r]
                for j in range(ny):
                    y_new[j] += K[r, j] * b
            for j in range(ny):
                y_new[j] = y[j] + h * y_new[j]
            a1, a3 = orbit_direction(fpar, structure, t + h)
            rhs_orbit(t + h, a1, a3, y_new, fpar, ipar, tab, fns, structure, K[N_STAGES])
            nfev += N_STAGES
            # error norm
            for j in range(ny):
                err5[j] = K[0, j] * E5[0]
                err3[j] = K[0, j] * E3[0]
            for r in range(1, N_STAGES + 1):
                c5 = E5[r]
                c3 = E3[r]
                for j in range(ny):
                    err5[j] += K[r, j] * c5
                    err3[j] += K[r, j] * c3
            e5 = 0.0
            e3 = 0.0
            for j in range(ny):
                sc = atol + max(abs(y[j]), abs(y_new[j])) * rtol
                a5 = err5[j] / sc
                a3 = err3[j] / sc
                e5 += a5 * a5
                e3 += a3 * a3
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = h_abs * e5 / math.sqrt((e5 + 0.01 * e3) * ny)
            if err < 1.0:
                if err == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * err ** EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                h_abs *= max(MIN_FACTOR, SAFETY * err ** EXPONENT)
                rejected = True
                n_rej += 1
        if status != OK:
            break
        n_acc += 1
        for j in range(ny):
            y_old[j] = y[j]
            y[j] = y_new[j]
        t_old = t
        t = t_new
        # f_new is K[N_STAGES]
        if k < n_out and t_out[k] <= t:
            # dense output (extra stages 13..15)
            for s in range(N_STAGES + 1, N_EXT):
                for j in range(ny):
                    acc = 0.0
                    for r in range(s):
                        acc += K[r, j] * A[s, r]
                    work[j] = y_old[j] + acc * h
                a1, a3 = orbit_direction(fpar, structure, t_old + C[s] * h)
                rhs_orbit(t_old + C[s] * h, a1, a3, work, fpar, ipar, tab, fns, structure, K[s])
            nfev += N_EXT - N_STAGES - 1
            for j in range(ny):
                dlt = y[j] - y_old[j]
                F[0, j] = dlt
                F[1, j] = h * K[0, j] - dlt
                F[2, j] = 2.0 * dlt - h * (K[N_STAGES, j] + K[0, j])
                for i in range(4):
                    acc = 0.0
                    for r in range(N_EXT):
                        acc += D[i, r] * K[r, j]
                    F[3 + i, j] = h * acc
            while k < n_out and t_out[k] <= t:
                x = (t_out[k] - t_old) / h
                for j in range(ny):
                    v = 0.0
                    for i in range(7):
                        v += F[6 - i, j]
                        if i % 2 == 0:
                            v *= x
                        else:
                            v *= 1.0 - x
                    out_y[k, j] = v + y_old[j]
                k += 1
                if stop_cos <= 1.0 and _settled(out_y[k - 1], fpar, ipar, fns, structure, stop_axis,
                                                stop_cos, H):
                    stopped = True
                    break
        if stopped:
            break
        for j in range(ny):
            f[j] = K[N_STAGES, j]
    stats[0] = n_acc
    stats[1] = n_rej
    stats[2] = nfev
    stats[3] = status
    return k
