"""Structure-of-arrays (SoA) batch RK4: trajectories vectorised across SIMD lanes.

The batch engine's per-run kernel (:func:`polhode.integrators.batch.rk4_batch`) runs one trajectory
per
``prange`` iteration with scalar code. Here the states of ``W`` trajectories (the *lanes*) are laid
out row-wise, ``s[j, i]`` = state ``j`` of lane ``i``, and every RK stage is a loop over the
lanes, innermost, on contiguous rows, so that LLVM vectorises *across trajectories* (the layout of
the C reference ``benchmarks/c_reference/rk4_batch_omp.c``); threads run shares of the blocks
(:func:`polhode._jit.call_threaded`).

The step is the classical RK4 of :func:`polhode.integrators.rk4.rk4` (Hairer, Norsett & Wanner,
*Solving
ODEs I*, II.1, Table 1.2), the quaternion renormalised after every step, and the right-hand side is
the unchanged scalar :func:`polhode.models.equations.rhs` of any model structure, called once per
lane on strided column views ``s[row:row+ny, i]``: LLVM inlines it and vectorises the lane loop.
Same IEEE operations in the same order (no fastmath): final states are bit-identical to the
single-run integrator (``tests/test_batch_soa.py``).

Design notes (why it vectorises):

* all per-block state lives in **one** scratch array ``s`` (6 ny rows of ``W`` lanes: y, yt,
  k1..k4) with ``W`` a compile-time literal;
* the last, partial block is padded with copies of its first lane (finite values, no traps) and
  only its real lanes are written back, so every lane loop has the constant trip count ``W``.

Measured (``benchmarks/bench_batch_soa.py``, 2-core Xeon, 256-bit vectors): W = 64 runs at the
speed of the C SoA reference, W = 8 or 16 at a third of it (LLVM vectorises the short loops
across the state rows instead, with gathers). A hand-written rigid-body variant measured the same
as this generic one and was dropped.
"""
from __future__ import annotations

import math

import numpy as np
from numba import literally
from numba.extending import overload

from .._jit import KERNEL_OPTIONS, kernel
from ..core import layout as L
from ..models import equations as E
from ..models.equations import rhs_orbit_inlined
from . import batch as K
from .rk4 import orbit_start, step_directions, time_after, unit_scale


@kernel(inline="always")
def _rhs_generic_lanes(t, an1, an3, s, src, dst, fpar, ipar, tab, fns, structure, lanes):
    """``f`` of :func:`polhode.models.equations.rhs_orbit` for every lane, on strided column views
    of ``s``: the scalar kernel, unchanged, marked ``alwaysinline``
    (:func:`~polhode.models.equations.rhs_orbit_inlined`). LLVM's own inliner kept the call for
    the models with devices, whose lane loops then ran one call per lane and stage, at a third
    of the per-run kernel's speed."""
    ny = L.structure_size(structure)
    for i in range(lanes):
        rhs_orbit_inlined(t, an1, an3, s[src:src + ny, i], fpar, ipar, tab, fns, structure,
                          s[dst:dst + ny, i])


@kernel(forceinline=True)
def keep_settled(s, y_, ny, acc, m, done, fin, keep):
    """With ``STOP_SETTLED``: the lanes ``< m`` whose settle time is set for the first time
    are marked ``done``, their state (rows ``y_ .. y_+ny`` of ``s``) kept in ``fin`` and their
    accumulators (``acc`` (N_ACC, W)) in ``keep``; returns how many there were."""
    n = 0
    for i in range(m):
        if not done[i] and not math.isnan(acc[K._A_SETTLE, i]):
            done[i] = True
            n += 1
            for j in range(ny):
                fin[j, i] = s[y_ + j, i]
            for k in range(K.N_ACC):
                keep[k, i] = acc[k, i]
    return n


def settled_lanes(flags, s, y_, ny, acc, m, done, fin, keep):
    """:func:`keep_settled` where the literal ``flags`` ask for ``STOP_SETTLED``, else 0 and
    nothing compiled (an overload on ``flags``: numba types a branch on ``flags & STOP_SETTLED``
    even when it is never taken)."""
    return keep_settled(s, y_, ny, acc, m, done, fin, keep) if flags & K.STOP_SETTLED else 0


@overload(settled_lanes, prefer_literal=True, jit_options={**KERNEL_OPTIONS, "forceinline": True})
def _settled_lanes_overload(flags, s, y_, ny, acc, m, done, fin, keep):
    asked = getattr(flags, "literal_value", None)
    if asked is not None and not int(asked) & K.STOP_SETTLED:
        return lambda flags, s, y_, ny, acc, m, done, fin, keep: 0
    return lambda flags, s, y_, ny, acc, m, done, fin, keep: keep_settled(s, y_, ny, acc, m,
                                                                          done, fin, keep)


@kernel(forceinline=True)
def finish_lanes(s, y_, ny, acc, m, done, fin, keep, out, start):
    """At the end of a block: the lanes that did not stop keep their last state and
    accumulators (as :func:`keep_settled`), and every real lane's kept state is written to its
    column ``start + i`` of ``out``."""
    for i in range(m):
        if not done[i]:
            for j in range(ny):
                fin[j, i] = s[y_ + j, i]
            for k in range(K.N_ACC):
                keep[k, i] = acc[k, i]
        for j in range(ny):
            out[j, start + i] = fin[j, i]


@kernel
def rk4_blocks_generic(y0, fpar, ipar, tab, fns, structure, dt, n_steps, last_dt, lanes, out, e,
                       cos_tol, flags, fred, ired, first, every):
    """Integrate the blocks ``first, first + every, ...`` of ``lanes`` runs of ``y0`` (ny, N)
    into ``out`` (ny, N), one thread's share of a batch (:func:`polhode._jit.call_threaded`): the
    RK4 arithmetic of :func:`polhode.integrators.rk4.rk4`, every stage a loop over the lanes, each
    lane through the scalar :func:`polhode.models.equations.rhs`. The reductions of
    :func:`polhode.integrators.batch.rk4_run` (``e``, ``cos_tol``, ``flags``; rows ``fred`` (N,
    N_FRED), ``ired`` (N, N_IRED)) are folded in per lane after each step, with the same functions
    in the same order; with ``STOP_SETTLED`` a lane's final state is the one of its settle step
    (the lane keeps stepping, unused, until every lane of the block has settled). ``structure``,
    ``lanes`` and ``flags`` are literals: the reduction loop over the lanes then has no branch on
    ``flags`` and vectorises (86 M against 20 M trajectory-steps/s through the per-run kernel,
    4096 fuel-ball runs)."""
    literally(structure)
    literally(lanes)
    literally(flags)
    ny = L.structure_size(structure)
    n = y0.shape[1]
    s = np.empty((6 * ny, lanes))
    y_, yt, k1, k2, k3, k4 = 0, ny, 2 * ny, 3 * ny, 4 * ny, 5 * ny
    ex = (e[0], e[1], e[2])             # in registers (see batch._reduce_step)
    acc = np.empty((K.N_ACC, lanes))    # lane-contiguous accumulators: the lane loop vectorises
    fin = np.empty((ny, lanes))
    keep = np.empty((K.N_ACC, lanes))   # the accumulators of each lane at its stop
    done = np.empty(lanes, dtype=np.bool_)
    for b in range(first, (n + lanes - 1) // lanes, every):
        start = b * lanes
        m = min(lanes, n - start)
        for j in range(ny):
            for i in range(lanes):
                s[y_ + j, i] = y0[j, start + i] if i < m else y0[j, start]
        for i in range(lanes):
            done[i] = False
        n_done = 0
        for i in range(lanes):
            K._reduce_start(s[y_:y_ + ny, i], 0.0, fpar, ipar, fns, structure, ex, cos_tol,
                            flags, acc[:, i])
        t = 0.0
        nn = fpar[E.F_NORB]
        table, sa, ca = orbit_start(nn, dt, 1 if L.structure_orbit(structure) == 1 else 0)
        for step in range(n_steps):
            h = dt if step < n_steps - 1 else last_dt
            sa, ca, a1, a3, m1, m3, e1, e3 = step_directions(structure, nn, step, n_steps, t, h,
                                                             table, sa, ca, fpar)
            _rhs_generic_lanes(t, a1, a3, s, y_, k1, fpar, ipar, tab, fns, structure, lanes)
            c = 0.5 * h
            for j in range(ny):
                for i in range(lanes):
                    s[yt + j, i] = s[y_ + j, i] + c * s[k1 + j, i]
            _rhs_generic_lanes(t + 0.5 * h, m1, m3, s, yt, k2, fpar, ipar, tab, fns, structure,
                               lanes)
            for j in range(ny):
                for i in range(lanes):
                    s[yt + j, i] = s[y_ + j, i] + c * s[k2 + j, i]
            _rhs_generic_lanes(t + 0.5 * h, m1, m3, s, yt, k3, fpar, ipar, tab, fns, structure,
                               lanes)
            for j in range(ny):
                for i in range(lanes):
                    s[yt + j, i] = s[y_ + j, i] + h * s[k3 + j, i]
            _rhs_generic_lanes(t + h, e1, e3, s, yt, k4, fpar, ipar, tab, fns, structure, lanes)
            h6 = h / 6.0
            for j in range(ny):
                for i in range(lanes):
                    s[y_ + j, i] += h6 * (s[k1 + j, i] + 2.0 * (s[k2 + j, i] + s[k3 + j, i])
                                          + s[k4 + j, i])
            for i in range(lanes):
                nq = unit_scale(s[0, i] * s[0, i] + s[1, i] * s[1, i] + s[2, i] * s[2, i]
                                + s[3, i] * s[3, i])
                s[0, i] *= nq
                s[1, i] *= nq
                s[2, i] *= nq
                s[3, i] *= nq
            t = time_after(step, n_steps, dt, last_dt)
            if flags != 0:
                # every lane, stopped or not (a stopped lane's results are already kept): one
                # branch-free loop of constant trip count
                for i in range(lanes):
                    K._reduce_step(s[y_:y_ + ny, i], t, fpar, ipar, fns, structure, ex, cos_tol,
                                   flags, acc[:, i])
                n_done += settled_lanes(flags, s, y_, ny, acc, m, done, fin, keep)
                if flags & K.STOP_SETTLED and n_done == m:
                    break
        finish_lanes(s, y_, ny, acc, m, done, fin, keep, out, start)
        for i in range(m):
            K._reduce_finish(fin[:, i], fpar, ipar, fns, structure, ex, flags, keep[:, i], 0,
                             fred[start + i], ired[start + i])

