"""Structure-of-arrays batch RK4 for the rigid body in principal axes: the step of
:func:`polhode.integrators.rk4_rigid.rk4_rigid`, lane by lane.

The batch engine sends every RK4 batch of a rigid body that :func:`polhode.integrators.rk4_rigid
.plan_rows` accepts here (diagonal inertia, no CMGs or devices; wheels of constant state or
the fuel ball; a constant body torque; gravity gradient on a circular orbit). The ``W`` runs
of a block (the *lanes*) are rows of one scratch array, ``s[j, i]`` = state ``j`` of lane
``i``, and each
step is one loop over the lanes whose body is :func:`polhode.integrators.rk4_rigid.advance` on
the lane's scalars: LLVM vectorises it across the runs, as a C compiler does the plain SoA loop of
``../shared/bench/limit/rk4.c``. Per-run parameters (a Monte Carlo over the inertia, the fuel
ball, wheel speeds) are rows of the block too (``s[PB + k, i]``), read in the same loop: no slower
path.

Same IEEE operations as the single-run kernel (``fma`` is correctly rounded, no fastmath), so each
run's final state equals :func:`polhode.simulate`'s RK4 run bit for bit where that run is made
by :func:`~polhode.integrators.rk4_rigid.rk4_rigid` in the same axes (a body already in principal
axes, ``tests/test_batch_rigid.py``). The renormalisation of :func:`polhode.integrators.rk4.
unit_scale` is split in two: every lane takes the one-operation Newton form, and where a lane's
``|1 - |r|^2|`` is not below its bound (never, for a step that RK4 resolves) a second pass
applies ``unit_scale`` itself to every lane, so the lane loop has no branch.

The block is aligned to 64 bytes (a cache line): every vector access of a lane loop then stays
within one line. It was allocated with the alignment of a float64 (8 bytes), so its alignment
to a line was chance, set per process by where the thread's stack began, and the same batch
ran up to 1.8 times slower in one process than in another (``docs/performance-notes.md``).

A step reads ``r`` and ``nq`` and writes them back, not ``q = nq r``: a lane loop of its own
writes ``q`` after each step where something reads it then (the orbit angle, or the state kept
at a lane's settle step), and the samples and the end of a block get it written first
(:func:`_quaternions`). The reductions
of :mod:`polhode.integrators.batch` are folded in lane by lane after each step (``flags``), as
in :mod:`polhode.integrators.batch_soa`, inside the step's lane loop (``batch.reduce_rates``),
but the orbit angle, which reads ``q``: after the renormalisation pass, in a lane loop of its
own, with the orbit's ``sin`` and ``cos`` computed once a step for all lanes. ``samples``
receives the states every ``stride`` steps. The last, partial block is padded with copies of
its first run.
"""
from __future__ import annotations

import collections
import ctypes
import math

import numpy as np
from numba import carray, config, literally, types
from numba.core import cgutils
from numba.extending import overload

from .._jit import KERNEL_OPTIONS, intrinsic, kernel
from ..core import layout as L
from ..core.fma import fma
from ..models import equations as E
from . import batch as K
from . import rk4_rigid as R
from .batch_soa import finish_lanes, settled_lanes
from .rk4 import ANCHOR_STEPS, orbit_table, time_after, unit_scale


def block_rows(structure):
    """Rows of a block's scratch array (:func:`rk4_blocks_rigid`) for a model structure: the
    state, ``r``, ``nq``, ``par``, the reductions, then ``fpar`` (no CMGs or devices here, so
    its length follows from the number of wheels)."""
    return L.size_of_structure(structure) + 5 + R.P_SIZE + K.N_ACC + fpar_rows(structure)


def fpar_rows(structure):
    """The length of ``fpar`` that :func:`block_rows` makes room for."""
    return E.params_size(getattr(L.structure_wheels, "py_func", L.structure_wheels)(structure),
                         0)[0]


@intrinsic
def _block_alloca(typingctx, structure, lanes):
    """A pointer to ``block_rows(structure) * lanes`` float64 on the kernel's stack (literals
    only), aligned to 64 bytes (module docstring). Arrays over it (``numba.carray``) carry no
    reference count, so the views that the lane loops pass to the reductions cost no
    reference-count calls, and with a compile-time shape their slices have constant bounds (no
    branches in the lane loops)."""
    literal = types.IntegerLiteral
    if not (isinstance(structure, literal) and isinstance(lanes, literal)):
        return None
    n = block_rows(structure.literal_value) * lanes.literal_value

    def codegen(context, builder, signature, args):
        ptr = cgutils.alloca_once(builder, context.get_value_type(types.float64), size=n)
        ptr.align = 64
        return ptr

    return types.CPointer(types.float64)(structure, lanes), codegen


_BLOCKS: collections.deque = collections.deque(maxlen=16)   # the twin's latest blocks, alive


def _block_buffer(structure, lanes):
    """The pure-Python twin of :func:`_block_alloca` (``NUMBA_DISABLE_JIT=1``): a numpy buffer
    kept alive for the kernel's call."""
    buf = np.empty(block_rows(structure) * lanes)
    _BLOCKS.append(buf)
    return buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


if getattr(config, "DISABLE_JIT", False):       # plain Python kernels
    _block_alloca = _block_buffer


def _rows_of(structure):
    return block_rows(structure)


@overload(_rows_of, prefer_literal=True, jit_options={**KERNEL_OPTIONS, "forceinline": True})
def _rows_of_overload(structure):
    """:func:`block_rows` as a compile-time constant of the literal ``structure``: the slices
    of the block then have constant bounds and the lane loops no branches."""
    value = getattr(structure, "literal_value", None)
    if value is None:
        return None
    rows = block_rows(int(value))
    return lambda structure: rows


@kernel(forceinline=True)
def _lane_quaternion(s, rr, nq, i):
    """Write lane ``i``'s quaternion rows ``q = nq r`` of the block ``s`` (from rows ``rr`` to
    ``rr + 3`` and ``nq``): the products the next step starts from."""
    for j in range(4):
        s[j, i] = s[rr + j, i] * s[nq, i]


@kernel(forceinline=True)
def _quaternions(s, rr, nq, written):
    """:func:`_lane_quaternion` of every lane, unless the loop after the step has ``written``
    them."""
    if not written:
        for i in range(s.shape[1]):
            _lane_quaternion(s, rr, nq, i)


@kernel
def rk4_blocks_rigid(y0, par, fpar, ipar, fns, structure, rflags, dt, n_steps, last_dt, lanes,
                     e, cos_tol, flags, stride, out, fred, ired, samples, first, every):
    """Integrate the blocks ``first, first + every, ...`` of ``lanes`` runs of ``y0`` (ny, N)
    into ``out`` (ny, N): one thread's share of a batch (:func:`polhode._jit.call_threaded`
    runs the shares side by side; no parallel loop here, whose compilation cost seconds).

    ``par`` (N, P_SIZE) or (1, P_SIZE) are the runs' :func:`~polhode.integrators.rk4_rigid.
    parameter_rows`, ``rflags`` their flags; ``fpar`` (N, nf) or (1, nf) the packed model rows that
    the reductions read (a run's row each, as the batch specification holds them: the block takes
    them in lane by lane, so no transposed copy is made). ``lanes``, ``structure``, ``rflags`` and
    ``flags`` are literals. ``RED_ORBIT`` in ``flags`` needs a circular orbit of the same mean
    motion for every run (``fpar[F_NORB]``: what :func:`~polhode.integrators.rk4_rigid.plan_rows`
    and the batch specification ensure). Reductions into ``fred`` (N, N_FRED), ``ired`` (N, N_IRED)
    as :func:`polhode.integrators.batch.rk4_run` (with ``STOP_SETTLED`` a lane's results are those
    of its settle step); with ``stride > 0``, ``samples`` (N, M, ny) receives the state every
    ``stride`` steps and at the end."""
    literally(structure)
    literally(lanes)
    literally(flags)
    literally(rflags)
    ny = L.structure_size(structure)
    n = y0.shape[1]
    nf = fpar.shape[1]
    # one scratch array for every per-lane row (state, parameters, reductions), so that LLVM
    # sees one object at known offsets and vectorises the lane loops without alias checks
    RR = ny                         # rows of r, the quaternion as the step left it
    NQ = ny + 4                     # q = nq r
    PB = ny + 5                     # the runs' par rows
    AC = PB + R.P_SIZE              # the running reductions
    FB = AC + K.N_ACC               # the runs' fpar rows, last: every other offset is a
    WX = ny - 2                     # compile-time constant; WX: the external work (with ACC),
    WM = ny - 3                     # WM the motor work (with MOTOR), WD the dissipated energy
    WD = ny - 1                     # (with FUEL and ACC); the fuel rate (FUEL) in rows 7-9
    rows = _rows_of(structure)      # FB + nf (checked by the caller), a constant
    s = carray(_block_alloca(structure, lanes), (rows, lanes))
    ex = (e[0], e[1], e[2])         # the axis in registers: loads of an argument array in a
    #                                 lane loop (which may alias the block, for LLVM) kept it scalar
    keep = np.empty((K.N_ACC, lanes))
    fin = np.empty((ny, lanes))
    done = np.empty(lanes, dtype=np.bool_)
    gg = rflags & R.GG
    # the step starts from r and nq and writes no q (q = nq r): where a reduction reads q after
    # each step (the orbit angle, the state kept at a lane's settle step), a lane loop of its
    # own writes it after the exact renormalisation of the lanes that need it (stores of q in
    # the step's loop made LLVM interleave it four times, with spills); else _quaternions
    # writes it before samples and at the end of the block
    keep_q = flags & (K.RED_ORBIT | K.STOP_SETTLED) != 0
    orbit = flags & K.RED_ORBIT     # its sin and cos once a step (one orbit for every run)
    for b in range(first, (n + lanes - 1) // lanes, every):
        start = b * lanes
        m = min(lanes, n - start)
        for i in range(lanes):
            c = start + i if i < m else start
            for j in range(ny):
                s[j, i] = y0[j, c]
            for j in range(4):
                s[RR + j, i] = y0[j, c]
            s[NQ, i] = 1.0
            cp = c if par.shape[0] > 1 else 0
            for k in range(R.P_SIZE):
                s[PB + k, i] = par[cp, k]
            cf = c if fpar.shape[0] > 1 else 0
            for k in range(nf):
                s[FB + k, i] = fpar[cf, k]
            done[i] = False
        n_done = 0
        for i in range(lanes):
            K._reduce_start(s[0:ny, i], 0.0, s[FB:rows, i], ipar, fns, structure, ex, cos_tol,
                            flags, s[AC:AC + K.N_ACC, i])
        row = 0
        if stride > 0:
            for i in range(m):
                for j in range(ny):
                    samples[start + i, 0, j] = s[j, i]
            row = 1
        countdown = stride
        lam = s[PB + R.P_L, 0]
        nn = s[PB + R.P_N, 0]
        table = orbit_table(nn, dt, gg)
        ca = sa = 0.0
        a1 = m1 = e1 = 0.0          # lambda a3_N at the stage times (rk4_rigid's schedule)
        a3 = m3 = e3 = lam
        for step in range(n_steps):
            last = step == n_steps - 1
            h = last_dt if last else dt
            if gg:
                if last:
                    a1, a3, m1, m3, e1, e3 = R.direct_directions(lam, nn, (n_steps - 1) * dt, h)
                else:
                    j = step % ANCHOR_STEPS
                    if j == 0:
                        ca = lam * math.cos(nn * (step * dt))
                        sa = lam * math.sin(nn * (step * dt))
                        e1, e3 = -sa, ca
                    a1, a3 = e1, e3
                    m1, m3, e1, e3 = R.block_directions(ca, sa, table, j)
            t = time_after(step, n_steps, dt, last_dt)
            bad = 0
            for i in range(lanes):
                wt = R._weights(h, s[PB:PB + R.P_SIZE, i], rflags)
                fuel = rflags & R.FUEL
                nq = s[NQ, i]               # q = nq r, as the last step stored it
                r0, r1, r2, r3, w1, w2, w3, x1, x2, x3, wx, wm, wd, ssq = R.advance(
                    s[RR, i] * nq, s[RR + 1, i] * nq, s[RR + 2, i] * nq, s[RR + 3, i] * nq,
                    s[4, i], s[5, i], s[6, i],
                    s[7, i] if fuel else 0.0, s[8, i] if fuel else 0.0,
                    s[9, i] if fuel else 0.0, s[WX, i] if rflags & R.ACC else 0.0,
                    s[WM, i] if rflags & R.MOTOR else 0.0,
                    s[WD, i] if fuel and rflags & R.ACC else 0.0, s[RR, i], s[RR + 1, i],
                    s[RR + 2, i], s[RR + 3, i], s[NQ, i],
                    R.parameter_tuple(s[PB:PB + R.P_SIZE, i]), a1, a3, m1, m3, e1, e3, wt,
                    rflags)
                d = ssq - 1.0
                nq = fma(-0.5, d, 1.0)          # unit_scale's Newton form; the rest below
                bad |= 0 if abs(d) < 1e-8 else 1
                s[4, i] = w1
                s[5, i] = w2
                s[6, i] = w3
                if rflags & R.ACC:
                    s[WX, i] = wx
                if rflags & R.MOTOR:
                    s[WM, i] = wm
                if fuel:
                    s[7, i] = x1
                    s[8, i] = x2
                    s[9, i] = x3
                    if rflags & R.ACC:
                        s[WD, i] = wd
                s[RR, i] = r0
                s[RR + 1, i] = r1
                s[RR + 2, i] = r2
                s[RR + 3, i] = r3
                s[NQ, i] = nq
                if flags != 0:                  # w, sigma and the work as just stored
                    K.reduce_rates(s[0:ny, i], t, s[FB:rows, i], ipar, fns, structure, ex,
                                   cos_tol, flags, s[AC:AC + K.N_ACC, i])
            if bad != 0:                        # unit_scale itself, with its exact 1/sqrt
                for i in range(lanes):          # where that applies (every lane written:
                    s[NQ, i] = unit_scale(R.norm_sq(s[RR, i], s[RR + 1, i], s[RR + 2, i],
                                                    s[RR + 3, i]))  # no masked stores)
            if keep_q:
                sn = cs = 0.0
                if orbit:
                    n_orb = s[FB + E.F_NORB, 0]
                    sn = math.sin(n_orb * t)
                    cs = math.cos(n_orb * t)
                for i in range(lanes):
                    _lane_quaternion(s, RR, NQ, i)
                    if orbit:
                        K.reduce_orbit_circular(s[0:ny, i], sn, cs, s[AC:AC + K.N_ACC, i])
            if flags != 0:
                n_done += settled_lanes(flags, s, 0, ny, s[AC:AC + K.N_ACC], m, done, fin, keep)
                if flags & K.STOP_SETTLED and n_done == m:
                    break
            if stride > 0:
                countdown -= 1
                if countdown == 0 or last:
                    _quaternions(s, RR, NQ, keep_q)
                    for i in range(m):
                        for j in range(ny):
                            samples[start + i, row, j] = s[j, i]
                    row += 1
                    countdown = stride
        _quaternions(s, RR, NQ, keep_q)
        finish_lanes(s, 0, ny, s[AC:AC + K.N_ACC], m, done, fin, keep, out, start)
        for i in range(m):
            K._reduce_finish(fin[:, i], s[FB:rows, i], ipar, fns, structure, ex, flags,
                             keep[:, i], 0, fred[start + i], ired[start + i])
