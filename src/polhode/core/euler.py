"""Euler-angle kinematics kernels: one generic implementation for all twelve sequences.

No validation here: callers pass float64 arrays and axis indices ``i, j, k`` in ``{0, 1, 2}``
(principal axes 1, 2, 3) with ``i != j`` and ``j != k``. The public, validated API is
:mod:`polhode.attitude`; see ``docs/conventions.md`` and ``docs/models/attitude.md``.

Convention (``docs/conventions.md``): the angles ``(a1, a2, a3)`` of the sequence ``"ijk"`` give
``C_BN = R_k(a3) R_j(a2) R_i(a1)`` with ``R_m`` the *passive* elementary rotation about axis ``m``
(``R_3(a) = [[c, s, 0], [-s, c, 0], [0, 0, 1]]``).

Kinematics. Rotating by ``a1`` about ``e_i`` of N, then ``a2`` about the new ``e_j``, then ``a3``
about the newest ``e_k`` adds the three angular velocities, each written in B components::

    omega_BN_B = a1' R_k(a3) R_j(a2) e_i + a2' R_k(a3) e_j + a3' e_k = B(a) [a1', a2', a3']

so the columns of ``B`` are those three unit vectors (lecture slides 14-15 for "313", 45 for
"123", 49 for "321"; Schaub & Junkins, *Analytical Mechanics of Space Systems*, sec. 3.2).
Its determinant is ``det B = (R_j(a2) e_i) . (e_j x e_k)``: ``+-cos(a2)`` for an asymmetric
sequence (``k != i``) and ``+-sin(a2)`` for a symmetric one (``k == i``). The inverse is
``B^-1 = adj(B) / det B`` with rows ``(b1 x b2, b2 x b0, b0 x b1) / det B`` (``b_m`` the columns).
Where ``|det B| < GIMBAL_LOCK_TOL`` the rates are undefined (gimbal lock): the kernels write NaN
and return a status flag instead of raising.
"""
from __future__ import annotations

import math

from .._jit import kernel

#: Gimbal-lock tolerance: the Euler rates are refused where ``|det B|`` (that is ``|sin a2|`` for
#: symmetric sequences, ``|cos a2|`` for asymmetric ones) is below this. Within it the rates
#: exceed ``1e8 |omega|`` and carry no useful digits of the attitude motion.
GIMBAL_LOCK_TOL = 1e-8

#: Status returned by :func:`euler_rates_kernel`.
OK = 0
SINGULAR = 1


@kernel
def _rot(m, angle, v0, v1, v2):
    """``R_m(angle) v``: passive elementary rotation about axis ``m`` (0, 1, 2); angle in rad."""
    c = math.cos(angle)
    s = math.sin(angle)
    if m == 0:
        return v0, c * v1 + s * v2, -s * v1 + c * v2
    elif m == 1:
        return c * v0 - s * v2, v1, s * v0 + c * v2
    return c * v0 + s * v1, -s * v0 + c * v1, v2


@kernel
def _unit(m):
    """The unit vector ``e_m`` as a 3-tuple."""
    if m == 0:
        return 1.0, 0.0, 0.0
    elif m == 1:
        return 0.0, 1.0, 0.0
    return 0.0, 0.0, 1.0


@kernel
def _columns(angles, i, j, k):
    """The columns ``(b0, b1, b2)`` of ``B(angles)`` for the sequence ``(i, j, k)``."""
    a2 = angles[1]
    a3 = angles[2]
    x, y, z = _unit(i)
    x, y, z = _rot(j, a2, x, y, z)
    b0 = _rot(k, a3, x, y, z)
    x, y, z = _unit(j)
    b1 = _rot(k, a3, x, y, z)
    b2 = _unit(k)
    return b0, b1, b2


@kernel
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@kernel
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel
def euler_matrix_kernel(angles, i, j, k, out):
    """``out = B(angles)`` (3, 3), the matrix with ``omega_BN_B = B @ angle_rates``.

    ``angles`` (3,) rad in sequence order; ``i, j, k`` the sequence's axes (0, 1, 2).
    """
    b0, b1, b2 = _columns(angles, i, j, k)
    for r in range(3):
        out[r, 0] = b0[r]
        out[r, 1] = b1[r]
        out[r, 2] = b2[r]


@kernel
def omega_from_euler_rates_kernel(angles, rates, i, j, k, out):
    """``out = omega_BN_B = B(angles) @ rates`` (rad/s); defined at every attitude."""
    b0, b1, b2 = _columns(angles, i, j, k)
    for r in range(3):
        out[r] = b0[r] * rates[0] + b1[r] * rates[1] + b2[r] * rates[2]


@kernel
def euler_rates_kernel(angles, omega, i, j, k, out):
    """``out = B(angles)^-1 @ omega`` (rad/s): the Euler-angle kinematic equations.

    ``omega`` is ``omega_BN_B`` (3,) rad/s. Returns ``OK`` (0), or ``SINGULAR`` (1) where
    ``|det B| < GIMBAL_LOCK_TOL`` (gimbal lock); ``out`` is then NaN.
    """
    b0, b1, b2 = _columns(angles, i, j, k)
    r0 = _cross(b1, b2)
    det = _dot(b0, r0)
    if abs(det) < GIMBAL_LOCK_TOL:
        out[0] = math.nan
        out[1] = math.nan
        out[2] = math.nan
        return SINGULAR
    r1 = _cross(b2, b0)
    r2 = _cross(b0, b1)
    out[0] = _dot(r0, omega) / det
    out[1] = _dot(r1, omega) / det
    out[2] = _dot(r2, omega) / det
    return OK


@kernel
def euler_matrix_many(angles, i, j, k, out):
    """Batched :func:`euler_matrix_kernel`: ``angles`` (n, 3), ``out`` (n, 3, 3)."""
    for m in range(angles.shape[0]):
        euler_matrix_kernel(angles[m], i, j, k, out[m])


@kernel
def omega_from_euler_rates_many(angles, rates, i, j, k, out):
    """Batched :func:`omega_from_euler_rates_kernel`: all arrays (n, 3)."""
    for m in range(angles.shape[0]):
        omega_from_euler_rates_kernel(angles[m], rates[m], i, j, k, out[m])


@kernel
def euler_rates_many(angles, omega, i, j, k, out):
    """Batched :func:`euler_rates_kernel`: all arrays (n, 3).

    Returns the index of the first singular row, or -1 if none; singular rows are NaN.
    """
    first = -1
    for m in range(angles.shape[0]):
        status = euler_rates_kernel(angles[m], omega[m], i, j, k, out[m])
        if status != OK and first < 0:
            first = m
    return first
