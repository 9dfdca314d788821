"""The compiled kernels of :mod:`polhode.stability.elliptic_pitch`: a symplectic splitting of the
planar pitch equation on an elliptic orbit in Hamiltonian form, with its tangent map, shooting
for the odd periodic solutions and the (e, K) chart's continuation (see that module's docstring
for the equations and their sources).

``H(theta, p, v) = p + p^2 / (2 rho^2) + (3 K rho / 2) sin^2 theta``, ``rho = 1 + e cos v``, is
split into a drift (v held) and a kick (theta held, v advancing), each solved exactly, composed to
4th order by Yoshida's triple jump (Phys. Lett. A 150, 1990). The map is area-preserving, so
the monodromy has ``det M = 1`` to round-off.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import kernel, parallel_kernel

#: The 4th-order triple-jump composition (Yoshida 1990): weights of the three Strang steps.
_W1 = 1.0 / (2.0 - 2.0 ** (1.0 / 3.0))
_W0 = 1.0 - 2.0 * _W1
#: Steps per half period at e = 0; more are taken on eccentric orbits (:func:`steps_for`).
STEPS_HALF = 400
#: Shooting: Newton's iterations and tolerance on theta(pi) (rad).
NEWTON_ITERATIONS = 40
NEWTON_TOL = 1e-12


def steps_for(e: float) -> int:
    """Steps per half period of the splitting: ``STEPS_HALF / sqrt(1 - e)``. The fastest libration
    per unit of true anomaly is ``sqrt(3 |K| / (1 - e))`` at apogee, so the step stays a fixed
    fraction of its period. Against twice the steps (``tests/test_elliptic_pitch.py``): the
    periodic solution's slope moves by < 1e-10 and ``tr M`` by < 1e-8 relative, for e up to
    0.9."""
    return int(math.ceil(STEPS_HALF / math.sqrt(1.0 - e)))


@kernel
def flow(th, p, v0, v1, n_steps, e, K, m):
    """Integrate ``(theta, p)`` from true anomaly v0 to v1 in ``n_steps`` triple-jump steps of
    the splitting (module docstring); ``m`` (2, 2), the tangent map on entry, is updated in
    place. Each Strang step of length ``tau``: the drift ``theta += tau/2 (1 + p / rho(v)^2)``
    (v held), the kick ``p -= 3 K sin theta cos theta (tau + e (sin(v + tau) - sin v))``
    (theta held, v advanced by tau: the exact integral of rho), the drift again."""
    h = (v1 - v0) / n_steps
    v = v0
    m00, m01, m10, m11 = m[0, 0], m[0, 1], m[1, 0], m[1, 1]
    for _ in range(n_steps):
        for k in range(3):
            tau = (_W0 if k == 1 else _W1) * h
            rho = 1.0 + e * math.cos(v)
            g = 0.5 * tau / (rho * rho)
            th += 0.5 * tau + g * p
            m00 += g * m10
            m01 += g * m11
            sv = math.sin(v)
            v += tau
            c3 = 3.0 * K * (tau + e * (math.sin(v) - sv))
            s = math.sin(th)
            c = math.cos(th)
            p -= c3 * s * c
            d = c3 * (c * c - s * s)
            m10 -= d * m00
            m11 -= d * m01
            rho = 1.0 + e * math.cos(v)
            g = 0.5 * tau / (rho * rho)
            th += 0.5 * tau + g * p
            m00 += g * m10
            m01 += g * m11
    m[0, 0], m[0, 1], m[1, 0], m[1, 1] = m00, m01, m10, m11
    return th, p


@kernel
def _half_period(th0, slope, e, K, n_half, m):
    """theta(pi) and d theta(pi) / d slope from theta(0) = th0, theta'(0) = slope."""
    m[0, 0], m[0, 1], m[1, 0], m[1, 1] = 1.0, 0.0, 0.0, 1.0
    rho0 = 1.0 + e
    th, _ = flow(th0, rho0 * rho0 * (slope - 1.0), 0.0, math.pi, n_half, e, K, m)
    return th, m[0, 1] * rho0 * rho0


@kernel
def shoot(th0, slope, e, K, n_half, m):
    """Newton on the slope for the odd solution about ``th0`` (0 or pi/2) that librates:
    ``theta(pi) = th0``. Returns the slope, or NaN when Newton does not converge (each step
    at most 0.25 in slope, so it stays with the solution nearest its start)."""
    for _ in range(NEWTON_ITERATIONS):
        th, d = _half_period(th0, slope, e, K, n_half, m)
        r = th - th0
        if not (math.isfinite(r) and math.isfinite(d)) or d == 0.0:
            return math.nan
        step = r / d
        if abs(step) > 0.25:
            step = 0.25 if step > 0 else -0.25
        slope -= step
        if abs(r) < NEWTON_TOL:
            return slope
    return math.nan


@kernel
def monodromy(th0, slope, e, K, n_half, m):
    """The monodromy matrix over 0..2 pi in ``(theta, p)`` into ``m``; returns
    ``(theta(2 pi) - th0, theta'(2 pi) - slope, max |theta - th0|)``: the periodicity
    residuals and the amplitude (sampled at the step ends)."""
    m[0, 0], m[0, 1], m[1, 0], m[1, 1] = 1.0, 0.0, 0.0, 1.0
    rho0 = 1.0 + e
    th, p = th0, rho0 * rho0 * (slope - 1.0)
    amp = 0.0
    chunks = 16
    for k in range(chunks):
        th, p = flow(th, p, 2.0 * math.pi * k / chunks, 2.0 * math.pi * (k + 1) / chunks,
                     2 * n_half // chunks + 1, e, K, m)
        amp = max(amp, abs(th - th0))
    return th - th0, 1.0 + p / (rho0 * rho0) - slope, amp


@parallel_kernel
def chart(e_values, K_values, out_slope, out_trace, out_amp):
    ne = e_values.shape[0]
    for j in prange(K_values.shape[0]):
        m = np.empty((2, 2))
        K = K_values[j]
        slope = 0.0
        alive = True
        for i in range(ne):
            e = e_values[i]
            n_half = int(math.ceil(STEPS_HALF / math.sqrt(1.0 - e)))
            if alive:
                slope = shoot(0.0, slope, e, K, n_half, m)
                alive = math.isfinite(slope)
            if not alive:
                out_slope[i, j] = math.nan
                out_trace[i, j] = math.nan
                out_amp[i, j] = math.nan
                continue
            _, _, amp = monodromy(0.0, slope, e, K, n_half, m)
            out_slope[i, j] = slope
            out_trace[i, j] = m[0, 0] + m[1, 1]
            out_amp[i, j] = amp




@kernel
def release(th0, slope, v0, e, K, n_half, n_orbits, limit, out_max):
    """The motion from ``theta(v0) = th0``, ``theta'(v0) = slope`` (true anomaly ``v0``) for up
    to ``n_orbits`` orbits in steps of ``pi / n_half`` of the splitting (:func:`flow`), until
    ``|theta - th0|`` first exceeds ``limit`` (rad). ``out_max[k]`` becomes ``max |theta - th0|``
    over orbit k (at the step ends). Returns ``(dv, orbits)``: the true anomaly travelled when
    the limit is first exceeded (``v - v0``, rad, linearly interpolated between the two step ends
    about the crossing; ``out_max`` is then ``limit`` for that orbit, the motion up to the
    crossing), or -1 if it never is, and the number of orbits (complete or begun) written into
    ``out_max``."""
    m = np.empty((2, 2))
    m[0, 0], m[0, 1], m[1, 0], m[1, 1] = 1.0, 0.0, 0.0, 1.0
    rho0 = 1.0 + e * math.cos(v0)
    th, p = th0, rho0 * rho0 * (slope - 1.0)
    per_orbit = 2 * n_half
    h = math.pi / n_half
    for k in range(n_orbits):
        largest = 0.0
        for i in range(per_orbit):
            j = k * per_orbit + i
            before = abs(th - th0)
            th, p = flow(th, p, v0 + j * h, v0 + (j + 1) * h, 1, e, K, m)
            now = abs(th - th0)
            if now > limit:
                out_max[k] = max(largest, limit)
                frac = (limit - before) / (now - before)
                return (j + frac) * h, k + 1
            if now > largest:
                largest = now
        out_max[k] = largest
    return -1.0, n_orbits
