"""The rigid hub: Euler's equations and the attitude kinematics, the frame every device adds to.

Parameters (a block of the parameter vector; kg m^2 and 1/(kg m^2)):

* ``INVERSE_MASS``: the inverse of the effective mass matrix ``A = I - sum_d A_d``, row-major,
  where each device ``d`` with an internal degree of freedom that takes its acceleration from
  the body rate takes out its own ``A_d`` (``I_R e e^T`` for a wheel under a torque law, ``J Id``
  for the fuel ball; slides 30, 34);
* ``INERTIA``: the whole vehicle's inertia tensor ``I`` about the centre of mass, B components,
  row-major (slide 33: "la inercia del conjunto no cambia");
* ``MASS``: ``A`` itself, from which a model with devices of :mod:`polhode.models.interface`
  (whose own shares of the mass matrix depend on the state) solves ``w'`` at every evaluation.

Equations (B components, rates relative to N; lecture slides 3-9)::

    H_B = I w + sum_d h_d,        A w' = M - w x H_B + sum_d b_d       (Euler, slide 9)
    q' = 1/2 q (x) (0, w)                                               (Hamilton, scalar first)

with the devices' momenta ``h_d`` and reaction terms ``b_d`` from their own modules
(:mod:`polhode.models.equations` adds them up).
"""
from __future__ import annotations

from .._jit import kernel
from ..core import symmetric3
from ..core.layout import block

INVERSE_MASS, INERTIA, MASS, SIZE = block(inverse_mass=9, inertia=9, mass=9)


@kernel(inline="always")
def mat3_times(fpar, off, diagonal, x1, x2, x3):
    """``M x`` for the row-major 3x3 matrix ``M = fpar[off : off+9]``; with ``diagonal`` (a
    structure bit, constant in the compiled code) only the diagonal is read, the same numbers
    without the six zero products."""
    if diagonal != 0:
        return fpar[off] * x1, fpar[off + 4] * x2, fpar[off + 8] * x3
    return (fpar[off] * x1 + fpar[off + 1] * x2 + fpar[off + 2] * x3,
            fpar[off + 3] * x1 + fpar[off + 4] * x2 + fpar[off + 5] * x3,
            fpar[off + 6] * x1 + fpar[off + 7] * x2 + fpar[off + 8] * x3)


@kernel(inline="always")
def momentum_energy(fpar, o, w1, w2, w3):
    """The hub's ``H = I w`` (N m s, all nine products) and ``T = 1/2 w . I w`` (J):
    ``(h1, h2, h3, T)`` for the block at ``o``."""
    fi = o + INERTIA
    h1 = fpar[fi + 0] * w1 + fpar[fi + 1] * w2 + fpar[fi + 2] * w3
    h2 = fpar[fi + 3] * w1 + fpar[fi + 4] * w2 + fpar[fi + 5] * w3
    h3 = fpar[fi + 6] * w1 + fpar[fi + 7] * w2 + fpar[fi + 8] * w3
    return h1, h2, h3, 0.5 * (w1 * h1 + w2 * h2 + w3 * h3)


@kernel(inline="always")
def quaternion_rate(q0, q1, q2, q3, w1, w2, w3, dy):
    """``dy[0:4] = q'`` = 1/2 q (x) (0, w) (Hamilton product, scalar first; 1/s)."""
    dy[0] = 0.5 * (-q1 * w1 - q2 * w2 - q3 * w3)
    dy[1] = 0.5 * (q0 * w1 + q2 * w3 - q3 * w2)
    dy[2] = 0.5 * (q0 * w2 - q1 * w3 + q3 * w1)
    dy[3] = 0.5 * (q0 * w3 + q1 * w2 - q2 * w1)


def pack(inertia, mass_matrix, fpar, o):
    """Write the block at ``o``: the inverse of ``mass_matrix`` (exactly ``1 / A_ii`` when it is
    diagonal, :func:`polhode.core.symmetric3.inv`, as :func:`pack_runs`), ``inertia`` and
    ``mass_matrix`` (kg m^2)."""
    import numpy as np

    A = np.asarray(mass_matrix, dtype=float)
    fpar[o + INVERSE_MASS:o + INVERSE_MASS + 9] = symmetric3.inv(A[None])[0].ravel()
    fpar[o + INERTIA:o + INERTIA + 9] = np.ravel(inertia)
    fpar[o + MASS:o + MASS + 9] = A.ravel()


def pack_runs(inertia, mass_matrix, fpar, o):
    """:func:`pack` for N runs: ``inertia`` and ``mass_matrix`` (N, 3, 3) into the rows of
    ``fpar`` (N, nf)."""
    import numpy as np

    n = len(fpar)
    fpar[:, o + INVERSE_MASS:o + INVERSE_MASS + 9] = symmetric3.inv(mass_matrix).reshape(n, 9)
    fpar[:, o + INERTIA:o + INERTIA + 9] = np.reshape(inertia, (n, 9))
    fpar[:, o + MASS:o + MASS + 9] = np.reshape(mass_matrix, (n, 9))


@kernel(inline="always")
def solve_symmetric(a00, a11, a22, a01, a02, a12, b1, b2, b3):
    """``x = A^-1 b`` for the symmetric 3x3 ``A`` (its adjugate over its determinant; for the
    well-conditioned mass matrices of a spacecraft, relative error a few eps times cond(A))."""
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    return ((c00 * b1 + c01 * b2 + c02 * b3) / det,
            (c01 * b1 + c11 * b2 + c12 * b3) / det,
            (c02 * b1 + c12 * b2 + c22 * b3) / det)
