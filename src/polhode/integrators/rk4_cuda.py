"""RK4 batches of the torque-free rigid body on a CUDA device (numba.cuda), one thread per run.

Each thread integrates Euler's equations in principal axes, ``w_i' = (I_j - I_k) w_j w_k / I_i``
(slide 9, cyclic i, j, k), and the kinematics ``q' = q (x) [0, w] / 2`` (scalar-first Hamilton
``q_NB``) by classical RK4 (Hairer, Norsett & Wanner, *Solving ODEs I*, II.1), renormalising the
quaternion after every step like the CPU integrators. Per-run moments are read from an (N, 3)
array, so a Monte Carlo over inertia is the same kernel. It is the same method as
:func:`polhode.simulate`'s RK4 in fewer and differently ordered operations: equal to it to
round-off, not bit for bit (``tests/test_batch_gpu.py``, under numba's CUDA simulator when no
device is present).

This module (and so ``numba.cuda``) is imported only by :mod:`polhode.batch.gpu` when a GPU
batch runs, so ``import polhode`` never touches the CUDA toolkit; ``NUMBA_ENABLE_CUDASIM=1``
(set before numba is imported) runs the kernel on numba's simulator, which needs ``cuda`` as a
module global of the kernels.
"""
from __future__ import annotations

import functools

from numba import cuda


@functools.lru_cache(maxsize=None)
def build():
    """The compiled ``(kernel, threads_per_block)``: ``kernel[blocks, threads](moments, q, w,
    dt, n_steps, last_dt)`` advances every run's ``q`` (N, 4) and ``w`` (N, 3) in place."""

    @cuda.jit(device=True, inline=True)
    def rates(i1, i2, i3, q0, q1, q2, q3, w1, w2, w3):
        dw1 = (i2 - i3) * w2 * w3 / i1
        dw2 = (i3 - i1) * w3 * w1 / i2
        dw3 = (i1 - i2) * w1 * w2 / i3
        dq0 = 0.5 * (-q1 * w1 - q2 * w2 - q3 * w3)
        dq1 = 0.5 * (q0 * w1 + q2 * w3 - q3 * w2)
        dq2 = 0.5 * (q0 * w2 + q3 * w1 - q1 * w3)
        dq3 = 0.5 * (q0 * w3 + q1 * w2 - q2 * w1)
        return dq0, dq1, dq2, dq3, dw1, dw2, dw3

    @cuda.jit(device=True, inline=True)
    def step(i1, i2, i3, q0, q1, q2, q3, w1, w2, w3, h):
        a0, a1, a2, a3, a4, a5, a6 = rates(i1, i2, i3, q0, q1, q2, q3, w1, w2, w3)
        b0, b1, b2, b3, b4, b5, b6 = rates(i1, i2, i3, q0 + 0.5 * h * a0, q1 + 0.5 * h * a1,
                                           q2 + 0.5 * h * a2, q3 + 0.5 * h * a3,
                                           w1 + 0.5 * h * a4, w2 + 0.5 * h * a5,
                                           w3 + 0.5 * h * a6)
        c0, c1, c2, c3, c4, c5, c6 = rates(i1, i2, i3, q0 + 0.5 * h * b0, q1 + 0.5 * h * b1,
                                           q2 + 0.5 * h * b2, q3 + 0.5 * h * b3,
                                           w1 + 0.5 * h * b4, w2 + 0.5 * h * b5,
                                           w3 + 0.5 * h * b6)
        d0, d1, d2, d3, d4, d5, d6 = rates(i1, i2, i3, q0 + h * c0, q1 + h * c1, q2 + h * c2,
                                           q3 + h * c3, w1 + h * c4, w2 + h * c5, w3 + h * c6)
        k = h / 6.0
        q0 += k * (a0 + 2.0 * (b0 + c0) + d0)
        q1 += k * (a1 + 2.0 * (b1 + c1) + d1)
        q2 += k * (a2 + 2.0 * (b2 + c2) + d2)
        q3 += k * (a3 + 2.0 * (b3 + c3) + d3)
        w1 += k * (a4 + 2.0 * (b4 + c4) + d4)
        w2 += k * (a5 + 2.0 * (b5 + c5) + d5)
        w3 += k * (a6 + 2.0 * (b6 + c6) + d6)
        s = 1.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3) ** 0.5
        return q0 * s, q1 * s, q2 * s, q3 * s, w1, w2, w3

    @cuda.jit
    def kernel(moments, q, w, dt, n_steps, last_dt):
        # (ignore: numba's stub types a call of the intrinsic cuda.grid as a Python call of its
        # definition, the typing context first and never returning)
        r = cuda.grid(1)  # type: ignore[call-arg, var-annotated]
        if r >= q.shape[0]:
            return
        i1, i2, i3 = moments[r, 0], moments[r, 1], moments[r, 2]
        q0, q1, q2, q3 = q[r, 0], q[r, 1], q[r, 2], q[r, 3]
        w1, w2, w3 = w[r, 0], w[r, 1], w[r, 2]
        for s in range(n_steps):
            h = dt if s < n_steps - 1 else last_dt
            q0, q1, q2, q3, w1, w2, w3 = step(i1, i2, i3, q0, q1, q2, q3, w1, w2, w3, h)
        q[r, 0], q[r, 1], q[r, 2], q[r, 3] = q0, q1, q2, q3
        w[r, 0], w[r, 1], w[r, 2] = w1, w2, w3

    return kernel, 128
