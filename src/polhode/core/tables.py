"""Tables of (t, value) rows read inside the kernels: a commanded wheel torque, a gimbal rate."""
from __future__ import annotations

from .._jit import kernel


@kernel
def interp(tab, off, n, t):
    """Linear interpolation in the table ``tab[off : off+2n]`` = (t_0, v_0, t_1, v_1, ...).

    Constant extrapolation outside [t_0, t_{n-1}]. Times are sorted (checked at the edge,
    :func:`polhode._validate.time_table`).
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
