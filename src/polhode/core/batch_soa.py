"""Experimental structure-of-arrays (SoA) batch RK4 for the torque-free rigid body.

The batch engine (:func:`polhode.core.batch.rk4_batch`) runs one trajectory per ``prange``
iteration with scalar code. Here the states of ``W`` trajectories (the *lanes*) are laid out
row-wise, ``s[j, i]`` = state ``j`` of lane ``i``, and every RK stage is a loop over the lanes,
innermost, on contiguous rows, so that LLVM vectorises *across trajectories* (the layout of the C
reference ``benchmarks/c_reference/rk4_batch_omp.c``); ``prange`` runs over blocks of lanes.

Model (torque-free rigid body, full 3x3 inertia, lecture slides 9 and 21-22; the arithmetic of
:func:`polhode.core.dynamics.rhs` with no devices and zero torque, operation for operation)::

    h = I w,   b = 0 - (w x h),   w' = A_inv b,   q' = 1/2 q (x) [0, w]

with ``I`` (kg m^2) at ``fpar[9:18]`` and ``A_inv`` (1/(kg m^2)) at ``fpar[0:9]`` (the layout of
:mod:`polhode.core.layout`), and the classical RK4 step of :func:`polhode.core.rk4.rk4`
(Hairer, Norsett & Wanner, *Solving ODEs I*, II.1, Table 1.2), the quaternion renormalised after
every step. Same IEEE operations in the same order (no fastmath): final states are bit-identical
to the single-run integrator.

Design notes (why it vectorises):

* all per-block state lives in **one** scratch array ``s`` (6 x 7 rows of ``W`` lanes: y, yt,
  k1..k4) with ``W`` a compile-time literal: every access is ``base + (row * W + i)`` with a
  constant row, so LLVM proves the rows disjoint without runtime alias checks;
* the last, partial block is padded with copies of its first lane (finite values, no traps) and
  only its real lanes are written back, so every lane loop has the constant trip count ``W``.

:func:`rk4_batch_generic` is the same layout for *any* model shape: the unchanged scalar
:func:`polhode.core.dynamics.rhs` is called once per lane on strided column views
``s[row:row+ny, i]``; LLVM inlines it and vectorises the lane loop (runtime alias checks).
Measured (``benchmarks/bench_batch_soa.py``, 2-core Xeon, AVX-512 machine, 256-bit vectors):
W = 64 runs at the speed of the C SoA reference, W = 8 or 16 at a third of it (LLVM vectorises
the short loops across the state rows instead, with gathers).
"""
from __future__ import annotations

import math

import numpy as np

from numba import literally, prange

from .._jit import kernel, parallel_kernel
from . import layout as L
from .dynamics import rhs

NY = 7
# rows of the scratch array, in units of NY rows
_Y = 0
_YT = 7
_K1 = 14
_K2 = 21
_K3 = 28
_K4 = 35
N_ROWS = 42


@kernel(inline="always")
def _rhs_lanes(s, src, dst, fpar, lanes):
    """``s[dst:dst+7, :] = f(s[src:src+7, :])`` for every lane (torque-free rigid body, the
    operation order of :func:`polhode.core.dynamics.rhs`)."""
    fi = L.F_I
    fa = L.F_AINV
    i0, i1, i2 = fpar[fi + 0], fpar[fi + 1], fpar[fi + 2]
    i3, i4, i5 = fpar[fi + 3], fpar[fi + 4], fpar[fi + 5]
    i6, i7, i8 = fpar[fi + 6], fpar[fi + 7], fpar[fi + 8]
    a0, a1, a2 = fpar[fa + 0], fpar[fa + 1], fpar[fa + 2]
    a3, a4, a5 = fpar[fa + 3], fpar[fa + 4], fpar[fa + 5]
    a6, a7, a8 = fpar[fa + 6], fpar[fa + 7], fpar[fa + 8]
    m1 = fpar[L.F_MB]
    m2 = fpar[L.F_MB + 1]
    m3 = fpar[L.F_MB + 2]
    for i in range(lanes):
        q0 = s[src, i]
        q1 = s[src + 1, i]
        q2 = s[src + 2, i]
        q3 = s[src + 3, i]
        w1 = s[src + 4, i]
        w2 = s[src + 5, i]
        w3 = s[src + 6, i]
        h1 = i0 * w1 + i1 * w2 + i2 * w3
        h2 = i3 * w1 + i4 * w2 + i5 * w3
        h3 = i6 * w1 + i7 * w2 + i8 * w3
        b1 = m1 - (w2 * h3 - w3 * h2)
        b2 = m2 - (w3 * h1 - w1 * h3)
        b3 = m3 - (w1 * h2 - w2 * h1)
        s[dst, i] = 0.5 * (-q1 * w1 - q2 * w2 - q3 * w3)
        s[dst + 1, i] = 0.5 * (q0 * w1 + q2 * w3 - q3 * w2)
        s[dst + 2, i] = 0.5 * (q0 * w2 - q1 * w3 + q3 * w1)
        s[dst + 3, i] = 0.5 * (q0 * w3 + q1 * w2 - q2 * w1)
        s[dst + 4, i] = a0 * b1 + a1 * b2 + a2 * b3
        s[dst + 5, i] = a3 * b1 + a4 * b2 + a5 * b3
        s[dst + 6, i] = a6 * b1 + a7 * b2 + a8 * b3


@kernel(inline="always")
def _axpy_lanes(s, k, c, lanes):
    """``yt = y + c * k`` on the rows of ``s`` (``c`` = 0.5 h or h, computed once by the caller
    exactly as :func:`polhode.core.rk4.rk4` does: ``(0.5 * h) * k``)."""
    for j in range(NY):
        for i in range(lanes):
            s[_YT + j, i] = s[_Y + j, i] + c * s[k + j, i]


@kernel(inline="always")
def _step_lanes(s, fpar, h, lanes):
    """One classical RK4 step of every lane of ``s``, then the quaternion renormalisation."""
    _rhs_lanes(s, _Y, _K1, fpar, lanes)
    _axpy_lanes(s, _K1, 0.5 * h, lanes)
    _rhs_lanes(s, _YT, _K2, fpar, lanes)
    _axpy_lanes(s, _K2, 0.5 * h, lanes)
    _rhs_lanes(s, _YT, _K3, fpar, lanes)
    _axpy_lanes(s, _K3, h, lanes)
    _rhs_lanes(s, _YT, _K4, fpar, lanes)
    h6 = h / 6.0
    for j in range(NY):
        for i in range(lanes):
            s[_Y + j, i] += h6 * (s[_K1 + j, i] + 2.0 * (s[_K2 + j, i] + s[_K3 + j, i])
                                  + s[_K4 + j, i])
    for i in range(lanes):
        nq = 1.0 / math.sqrt(s[0, i] * s[0, i] + s[1, i] * s[1, i] + s[2, i] * s[2, i]
                             + s[3, i] * s[3, i])
        s[0, i] *= nq
        s[1, i] *= nq
        s[2, i] *= nq
        s[3, i] *= nq


@kernel
def rk4_block_soa(y0, fpar, dt, n_steps, last_dt, lanes, start, out):
    """Integrate the lanes ``start : start + lanes`` of ``y0`` (7, N) into ``out`` (7, N).

    ``lanes`` (the block width W) is compiled as a literal. Lanes past N are padded with a copy
    of lane ``start`` and not written back.
    """
    literally(lanes)
    n = y0.shape[1]
    m = min(lanes, n - start)
    s = np.empty((N_ROWS, lanes))
    for j in range(NY):
        for i in range(lanes):
            s[_Y + j, i] = y0[j, start + i] if i < m else y0[j, start]
    for step in range(n_steps - 1):
        _step_lanes(s, fpar, dt, lanes)
    if n_steps > 0:
        _step_lanes(s, fpar, last_dt, lanes)
    for j in range(NY):
        for i in range(m):
            out[j, start + i] = s[_Y + j, i]


@parallel_kernel
def rk4_batch_soa(y0, fpar, dt, n_steps, last_dt, lanes, out):
    """RK4 for N torque-free rigid bodies in SoA layout, blocks of ``lanes`` in parallel.

    Parameters
    ----------
    y0 : (7, N) float64, C-contiguous
        Initial states, row ``j`` = state ``j`` of every run: ``q_NB`` (scalar first) in rows
        0-3, ``omega_BN_B`` (rad/s) in rows 4-6.
    fpar : (nf,) float64
        The packed model shared by all runs (:mod:`polhode.core.layout`); reads ``A_inv``
        (``fpar[0:9]``), ``I`` (``fpar[9:18]``, kg m^2) and the body torque ``fpar[18:21]``
        (N m, zero for a torque-free body).
    dt, last_dt : float
        Step and last step, s (the schedule of :func:`polhode.simulate`).
    n_steps : int
        Number of steps.
    lanes : int
        Block width W (literal: one specialisation per W).
    out : (7, N) float64
        Final states.

    Results do not depend on the thread count or on N modulo W: every lane is an independent
    trajectory with the arithmetic of :func:`polhode.core.rk4.rk4`.
    """
    literally(lanes)
    n = y0.shape[1]
    n_blocks = (n + lanes - 1) // lanes
    for b in prange(n_blocks):
        rk4_block_soa(y0, fpar, dt, n_steps, last_dt, lanes, np.int64(b) * lanes, out)


# ---- generic variant: the scalar right-hand side of every model, called once per lane ---------
@kernel(inline="always")
def _rhs_generic_lanes(t, s, src, dst, fpar, ipar, tab, fns, shape, lanes):
    """``f`` of :func:`polhode.core.dynamics.rhs` for every lane, on strided column views of
    ``s`` (the scalar kernel, unchanged; LLVM inlines it into the lane loop)."""
    ny = L.shape_size(shape)
    for i in range(lanes):
        rhs(t, s[src:src + ny, i], fpar, ipar, tab, fns, shape, s[dst:dst + ny, i])


@kernel
def rk4_block_generic(y0, fpar, ipar, tab, fns, shape, dt, n_steps, last_dt, lanes, start, out):
    """:func:`rk4_block_soa` for any model shape, with the generic scalar right-hand side
    (``y0``, ``out`` are (ny, N); the same RK4 arithmetic as :func:`polhode.core.rk4.rk4`)."""
    literally(shape)
    literally(lanes)
    ny = L.shape_size(shape)
    n = y0.shape[1]
    m = min(lanes, n - start)
    s = np.empty((6 * ny, lanes))
    y_, yt, k1, k2, k3, k4 = 0, ny, 2 * ny, 3 * ny, 4 * ny, 5 * ny
    for j in range(ny):
        for i in range(lanes):
            s[y_ + j, i] = y0[j, start + i] if i < m else y0[j, start]
    t = 0.0
    for step in range(n_steps):
        h = dt if step < n_steps - 1 else last_dt
        _rhs_generic_lanes(t, s, y_, k1, fpar, ipar, tab, fns, shape, lanes)
        c = 0.5 * h
        for j in range(ny):
            for i in range(lanes):
                s[yt + j, i] = s[y_ + j, i] + c * s[k1 + j, i]
        _rhs_generic_lanes(t + 0.5 * h, s, yt, k2, fpar, ipar, tab, fns, shape, lanes)
        for j in range(ny):
            for i in range(lanes):
                s[yt + j, i] = s[y_ + j, i] + c * s[k2 + j, i]
        _rhs_generic_lanes(t + 0.5 * h, s, yt, k3, fpar, ipar, tab, fns, shape, lanes)
        for j in range(ny):
            for i in range(lanes):
                s[yt + j, i] = s[y_ + j, i] + h * s[k3 + j, i]
        _rhs_generic_lanes(t + h, s, yt, k4, fpar, ipar, tab, fns, shape, lanes)
        h6 = h / 6.0
        for j in range(ny):
            for i in range(lanes):
                s[y_ + j, i] += h6 * (s[k1 + j, i] + 2.0 * (s[k2 + j, i] + s[k3 + j, i])
                                      + s[k4 + j, i])
        for i in range(lanes):
            nq = 1.0 / math.sqrt(s[0, i] * s[0, i] + s[1, i] * s[1, i] + s[2, i] * s[2, i]
                                 + s[3, i] * s[3, i])
            s[0, i] *= nq
            s[1, i] *= nq
            s[2, i] *= nq
            s[3, i] *= nq
        if step < n_steps - 1:
            t = (step + 1) * dt
        else:
            t = (n_steps - 1) * dt + last_dt
    for j in range(ny):
        for i in range(m):
            out[j, start + i] = s[y_ + j, i]


@parallel_kernel
def rk4_batch_generic(y0, fpar, ipar, tab, fns, shape, dt, n_steps, last_dt, lanes, out):
    """:func:`rk4_batch_soa` for any model shape (``shape``, ``lanes`` literals), blocks of
    ``lanes`` runs in parallel, each lane through the scalar :func:`polhode.core.dynamics.rhs`."""
    literally(shape)
    literally(lanes)
    n = y0.shape[1]
    n_blocks = (n + lanes - 1) // lanes
    for b in prange(n_blocks):
        rk4_block_generic(y0, fpar, ipar, tab, fns, shape, dt, n_steps, last_dt, lanes,
                          np.int64(b) * lanes, out)
