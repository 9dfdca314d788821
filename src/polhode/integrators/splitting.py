"""Geometric integrator for the torque-free rigid body: exact sub-rotations, composed to 4th order.

The free rigid body's Hamiltonian in principal axes, ``T = sum_i H_i^2 / (2 I_i)``, splits into
three pieces; the flow of ``H_i^2 / (2 I_i)`` alone is a rotation of the body about principal axis i
at the constant rate ``H_i / I_i`` (McLachlan 1993, "Explicit Lie-Poisson integration and the
Euler equations", Phys. Rev. Lett. 71; Touma & Wisdom 1994, Astron. J. 107). Each sub-flow is solved
exactly: ``H_P`` is rotated by ``-alpha`` and ``q_NP <- q_NP ⊗ exp(alpha e_i / 2)``, with
``alpha = H_i tau / I_i``. Hence ``|H|``, the inertial vector ``H_N`` and ``|q| = 1`` are kept to
round-off, and the energy error stays bounded (no secular drift: the method is a Poisson map).
After each step ``H`` is rescaled to its initial norm and ``q`` to unit norm; both are projections
onto exact invariants that stop the sqrt(N) random walk of round-off over millions of steps.
The symmetric Strang step ``S(h) = R1(h/2) R2(h/2) R3(h) R2(h/2) R1(h/2)`` is 2nd order; Yoshida's
triple jump ``S(w1 h) S(w0 h) S(w1 h)`` (Yoshida 1990, Phys. Lett. A 150) makes it 4th order.
"""
from __future__ import annotations

import math

from .._jit import kernel
from ..core.quaternion import qnormalize, rotate_body_axis

W1 = 1.0 / (2.0 - 2.0 ** (1.0 / 3.0))
W0 = -(2.0 ** (1.0 / 3.0)) * W1


@kernel
def _sub_rotation(q, H, Ip, axis, tau):
    """Exact flow of ``H_axis^2 / (2 I_axis)`` for a time ``tau``."""
    alpha = H[axis] * tau / Ip[axis]
    c = math.cos(alpha)
    s = math.sin(alpha)
    a = (axis + 1) % 3
    b = (axis + 2) % 3
    ha = H[a]
    hb = H[b]
    H[a] = c * ha + s * hb
    H[b] = -s * ha + c * hb
    rotate_body_axis(q, axis, alpha)


@kernel
def _strang(q, H, Ip, h):
    _sub_rotation(q, H, Ip, 0, 0.5 * h)
    _sub_rotation(q, H, Ip, 1, 0.5 * h)
    _sub_rotation(q, H, Ip, 2, h)
    _sub_rotation(q, H, Ip, 1, 0.5 * h)
    _sub_rotation(q, H, Ip, 0, 0.5 * h)


@kernel
def splitting4(q0, H0, Ip, dt, n_steps, last_dt, stride, out_t, out_q, out_H):
    """Integrate ``(q_NP, H_P)`` with the 4th-order composition; sampling as :func:`rk4.rk4`."""
    q = q0.copy()
    H = H0.copy()
    out_t[0] = 0.0
    out_q[0, :] = q
    out_H[0, :] = H
    row = 1
    countdown = stride
    h_norm = math.sqrt(H[0] * H[0] + H[1] * H[1] + H[2] * H[2])
    for step in range(n_steps):
        h = dt if step < n_steps - 1 else last_dt
        _strang(q, H, Ip, W1 * h)
        _strang(q, H, Ip, W0 * h)
        _strang(q, H, Ip, W1 * h)
        if h_norm > 0.0:
            f = h_norm / math.sqrt(H[0] * H[0] + H[1] * H[1] + H[2] * H[2])
            H[0] *= f
            H[1] *= f
            H[2] *= f
        qnormalize(q)
        countdown -= 1
        if countdown == 0 or step == n_steps - 1:
            countdown = stride
            if step < n_steps - 1:
                out_t[row] = (step + 1) * dt
            else:
                out_t[row] = (n_steps - 1) * dt + last_dt
            out_q[row, :] = q
            out_H[row, :] = H
            row += 1
    return row
