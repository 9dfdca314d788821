"""Structure-of-arrays (SoA) batch RK4: trajectories vectorised across SIMD lanes.

The batch engine's per-run kernel (:func:`polhode.integrators.batch.rk4_batch`) runs one
trajectory per ``prange`` iteration with scalar code. Here the states of ``W`` trajectories (the
*lanes*) are laid out row-wise, ``s[j, i]`` = state ``j`` of lane ``i``, and each step is one loop
over the lanes whose body is the single-run step :func:`polhode.integrators.rk4.rk4_step` on the
lane's state (its stage vectors on the stack, the right-hand side inlined four times), so that
LLVM vectorises *across trajectories*, as a C compiler does the SoA loop of
``../shared/bench/limit/``; threads run shares of the blocks (:func:`polhode._jit.call_threaded`).

The step is the classical RK4 of :func:`polhode.integrators.rk4.rk4` (Hairer, Norsett & Wanner,
*Solving ODEs I*, II.1, Table 1.2), the quaternion renormalised after every step, with the
unchanged scalar :func:`polhode.models.equations.rhs` of any model structure. Same IEEE
operations in the same order (no fastmath): final states are bit-identical to the single-run
integrator (``tests/test_batch_soa.py``).

Design notes (why it vectorises):

* the block's states live in one scratch array ``s`` (ny rows of ``W`` lanes) with ``W`` a
  compile-time literal, and the per-lane stage vectors are stack arrays of compile-time length
  (:func:`polhode.core.layout.state_alloca`), which LLVM turns into registers;
* the last, partial block is padded with copies of its first lane (finite values, no traps) and
  only its real lanes are written back, so every lane loop has the constant trip count ``W``.

Measured (``docs/batch.md``): the whole step per lane ran 1.3-1.6x the earlier form, every RK
stage a loop over the lanes through arrays of stage values (a held wheel 3.8e7 -> 5.9e7, the fuel
ball 3.7e7 -> 4.7e7 trajectory-steps/s, one thread). W = 64 is the best of 16, 32, 64.
"""
from __future__ import annotations

import math

import numpy as np
from numba import carray, literally
from numba.extending import overload

from .._jit import KERNEL_OPTIONS, kernel
from ..core import layout as L
from ..models import equations as E
from . import batch as K
from .rk4 import orbit_start, rk4_step, step_directions, time_after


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
    RK4 step of :func:`polhode.integrators.rk4.rk4` lane by lane (module docstring). The
    reductions of
    :func:`polhode.integrators.batch.rk4_run` (``e``, ``cos_tol``, ``flags``; rows ``fred`` (N,
    N_FRED), ``ired`` (N, N_IRED)) are folded in per lane after each step, with the same functions
    in the same order; with ``STOP_SETTLED`` a lane's final state is the one of its settle step
    (the lane keeps stepping, unused, until every lane of the block has settled). ``structure``,
    ``lanes`` and ``flags`` are literals: the reduction loop over the lanes then has no branch on
    ``flags`` and vectorises."""
    literally(structure)
    literally(lanes)
    literally(flags)
    ny = L.structure_size(structure)
    n = y0.shape[1]
    s = np.empty((ny, lanes))
    y_ = 0
    y = carray(L.state_alloca(structure), (ny,))
    k1 = carray(L.state_alloca(structure), (ny,))
    k2 = carray(L.state_alloca(structure), (ny,))
    k3 = carray(L.state_alloca(structure), (ny,))
    k4 = carray(L.state_alloca(structure), (ny,))
    yt = carray(L.state_alloca(structure), (ny,))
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
            # each lane's whole step, rk4's own (right-hand side inlined four times): the stage
            # vectors are on the stack, which LLVM keeps in registers across the lane loop
            for i in range(lanes):
                for j in range(ny):
                    y[j] = s[y_ + j, i]
                rk4_step(t, h, y, k1, k2, k3, k4, yt, a1, a3, m1, m3, e1, e3, fpar, ipar, tab,
                         fns, structure)
                for j in range(ny):
                    s[y_ + j, i] = y[j]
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

