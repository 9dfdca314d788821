"""Fixed-step classical Runge-Kutta (RK4), the integrator Basilisk uses.

Hairer, Norsett & Wanner, *Solving ODEs I*, II.1, Table 1.2 (the "classical" 4th-order method).
The quaternion is renormalised after every step (a projection that removes the O(h^5) norm drift
and leaves the attitude untouched), so long runs keep |q| = 1 to round-off.
"""
from __future__ import annotations

import math

import numpy as np

from numba import literally

from .._jit import kernel
from .dynamics import rhs
from .layout import shape_size


@kernel
def rk4(y0, dt, n_steps, last_dt, stride, fpar, ipar, tab, fns, shape, out_t, out_y):
    """Integrate ``n_steps`` steps of ``dt`` (the last one ``last_dt``), sampling every ``stride``.

    ``out_y[0] = y0``; row ``k`` holds the state after step ``k * stride``; the last row holds the
    final state. Returns the number of samples written. Allocation-free inside the loop.
    ``shape`` is compiled as a literal (one specialisation per model shape).
    """
    literally(shape)
    ny = shape_size(shape)     # compile-time constant: loops over the state unroll
    y = y0.copy()
    k1 = np.empty(ny)
    k2 = np.empty(ny)
    k3 = np.empty(ny)
    k4 = np.empty(ny)
    yt = np.empty(ny)
    out_t[0] = 0.0
    out_y[0, :] = y
    row = 1
    t = 0.0
    countdown = stride
    for step in range(n_steps):
        h = dt if step < n_steps - 1 else last_dt
        rhs(t, y, fpar, ipar, tab, fns, shape, k1)
        for j in range(ny):
            yt[j] = y[j] + 0.5 * h * k1[j]
        rhs(t + 0.5 * h, yt, fpar, ipar, tab, fns, shape, k2)
        for j in range(ny):
            yt[j] = y[j] + 0.5 * h * k2[j]
        rhs(t + 0.5 * h, yt, fpar, ipar, tab, fns, shape, k3)
        for j in range(ny):
            yt[j] = y[j] + h * k3[j]
        rhs(t + h, yt, fpar, ipar, tab, fns, shape, k4)
        for j in range(ny):
            y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
        nq = 1.0 / math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
        y[0] *= nq
        y[1] *= nq
        y[2] *= nq
        y[3] *= nq
        if step < n_steps - 1:
            t = (step + 1) * dt
        else:
            t = (n_steps - 1) * dt + last_dt
        countdown -= 1
        if countdown == 0 or step == n_steps - 1:
            out_t[row] = t
            out_y[row, :] = y
            row += 1
            countdown = stride
    return row
