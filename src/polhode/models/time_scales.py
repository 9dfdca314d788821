"""How fast a model moves and how fast it decays: what a fixed step must resolve, from the models.

Every model contributes its own time scales (a method ``time_scales`` beside its equations, in
its module); :func:`polhode.planning.step_rules` collects them for a spacecraft, and the one step
chooser (:func:`polhode.planning.default_step`) and the one stiffness check
(:func:`polhode.planning.check_step`) serve :func:`polhode.simulate`, :func:`polhode.batch.simulate`
and the maps built on it.

A model's time scales are

* ``rate`` (rad/s): how fast its part of the state turns, the rate that the default step
  ``dt = STEP_FRACTION / rate`` resolves (0.02 rad per step: RK4's local error is then about
  (0.02)^5 / 120 ~ 3e-11 of the motion per step);
* ``modes`` (1/s, complex): the eigenvalues of its own linear motion (a damper's decay, a
  spring's oscillation), each of which a fixed RK4 step must keep inside RK4's region of
  absolute stability, ``|R(h lambda)| <= 1`` with ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``
  (Hairer & Wanner, *Solving ODEs II*, 1996, sec. IV.2). On the negative real axis the region
  ends at ``h lambda = -2.785``, on the imaginary axis at ``|h lambda| = 2 sqrt 2``.

A device of the model interface (:class:`polhode.models.interface.Model`) gets its modes from its
own compiled ``rates`` (:func:`device_modes`): the Jacobian of its state derivatives at its
initial state with the body rate held, so that a new device needs no second statement of its
physics for the step rules; a device may override ``time_scales`` with a closed form.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: the default fixed step turns the fastest motion by this angle (rad) per step
STEP_FRACTION = 0.02


class TimeScales(NamedTuple):
    """A model's time scales: ``rate`` (rad/s; a float, or an (N,) array over the runs of a
    batch) and ``modes`` (1/s; complex eigenvalues of its own linear motion, possibly none)."""

    rate: float | np.ndarray = 0.0
    modes: tuple = ()


def rk4_amplification(z):
    """RK4's stability function ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24`` (dimensionless, ``z =
    h lambda``): a linear mode ``y' = lambda y`` is multiplied by ``R`` per step (Hairer &
    Wanner, *Solving ODEs II*, IV.2)."""
    z = np.asarray(z, dtype=complex)
    return 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))


def rk4_unstable_modes(h, modes):
    """The ``modes`` (1/s) that decay (Re lambda <= 0) but that a fixed RK4 step ``h`` (s) makes
    grow: ``|R(h lambda)| > 1``. A mode that grows by itself is the model's physics, not the
    step's, and is not listed."""
    lam = np.asarray(list(modes), dtype=complex)
    if lam.size == 0:
        return lam
    lam = lam[lam.real <= 0.0]
    return lam[np.abs(rk4_amplification(h * lam)) > 1.0 + 1e-12]


def largest_stable_step(modes):
    """The largest fixed RK4 step (s) that keeps every decaying mode of ``modes`` stable (inf
    without any): a bisection on ``|R(h lambda)| <= 1`` between 0 and ``2.9 / |lambda|`` (the
    region lies within ``|z| < 2.9``). Steps are tested as a whole: the region is not star
    shaped in general, but it is along the rays where modes lie in practice (|arg z| > pi/2)."""
    lam = np.asarray(list(modes), dtype=complex)
    lam = lam[(lam.real <= 0.0) & (np.abs(lam) > 0.0)]
    if lam.size == 0:
        return float("inf")
    hi = 2.9 / float(np.max(np.abs(lam)))
    lo = 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if rk4_unstable_modes(mid, lam).size:
            hi = mid
        else:
            lo = mid
    return lo


def device_modes(device, omega, hub_inertia):
    """The modes (1/s) of a device of the model interface from its own ``rates``: eigenvalues of
    the Jacobian ``d x' / d x`` at its initial state with the body rate ``omega`` (rad/s, B
    components) held (central differences, step ``1e-6 (1 + |x|)``), scaled by the hub's
    coupling ``1 / (1 - a / I_min)`` where ``a`` is the largest eigenvalue of the device's share
    ``A_d`` of the mass matrix and ``I_min`` the smallest of ``hub_inertia`` (3x3 kg m^2): a
    device that moves the hub moves faster than on a hub held still (for a fuel ball, the
    factor ``1 + J / I`` of Rahn & Barba 1991 to first order)."""
    x0 = np.asarray(device.initial_state(), dtype=float)
    n = len(x0)
    if n == 0:
        return ()
    w = np.asarray(omega, dtype=float)
    wd = np.zeros(3)
    jac = np.empty((n, n))
    for j in range(n):
        d = 1e-6 * (1.0 + abs(x0[j]))
        xp, xm = x0.copy(), x0.copy()
        xp[j] += d
        xm[j] -= d
        jac[:, j] = (device.evaluate_rates(xp, w, wd)[0] - device.evaluate_rates(xm, w, wd)[0]) \
            / (2.0 * d)
    if not np.all(np.isfinite(jac)):
        raise ValueError(f"{type(device).__name__}: its rates are not finite at its initial "
                         "state; check its parameters")
    m = device.evaluate(x0, w)[4:10]          # A_d as (xx, yy, zz, xy, xz, yz)
    A = np.array([[m[0], m[3], m[4]], [m[3], m[1], m[5]], [m[4], m[5], m[2]]])
    a = float(np.linalg.eigvalsh(A)[-1])
    imin = float(np.linalg.eigvalsh(hub_inertia)[0])
    factor = 1.0 / (1.0 - a / imin) if 0.0 < a < imin else 1.0
    return tuple(complex(v) * factor for v in np.linalg.eigvals(jac))
