"""Stacks of symmetric 3x3 matrices, ``(N, 3, 3)``: eigenvalues and inverses, the diagonal
stacks without a LAPACK call per matrix.

A batch over N inertias (``vary={"inertia": ...}``, a Monte Carlo over mass properties) checks
and packs every run's tensor: ``numpy.linalg.eigvalsh`` (the principal moments, ascending) and
``numpy.linalg.inv`` (the inverse mass matrix). Over a stack those loop over the matrices, a
LAPACK call each, about 0.1-0.2 us per matrix: for 4096 runs a millisecond apiece, several per
cent of a whole batch call of 20 000 steps. Most stacks are diagonal (the runs' principal
moments, given as ``(N, 3)``), and for a diagonal matrix the two are exact: the eigenvalues are
the diagonal, sorted, and the inverse is ``diag(1 / d)`` (each entry one correctly rounded
division). These are the numbers LAPACK returns for such a matrix, bit for bit (``dsyevd``'s
tridiagonal form of a diagonal matrix is the diagonal itself, with zero off-diagonals; ``dgesv``
on ``(diag(d), Id)`` divides 1 by each pivot; ``tests/test_symmetric3.py``), so a batch run and
the single run of the same spacecraft, which packs its tensor with LAPACK, start from the same
parameters. That holds where every diagonal entry lies in ``[1e-140, 1e140]`` (LAPACK scales a
matrix whose largest entry is outside about ``[1.5e-146, 6.7e145]``, which moves its
eigenvalues by an ulp, and a subnormal pivot gives NaN off-diagonals); any other stack,
including zero or negative entries, takes LAPACK.
"""
from __future__ import annotations

import numpy as np

_I, _J = (0, 0, 1, 1, 2, 2), (1, 2, 0, 2, 0, 1)    # the off-diagonal entries
#: the diagonal entries for which LAPACK's numbers are the exact ones (module docstring)
EXACT_RANGE = (1e-140, 1e140)


def diagonal(m):
    """The diagonals ``(N, 3)`` of the stack ``m`` (N, 3, 3) if every off-diagonal entry is
    zero and every diagonal entry lies in :data:`EXACT_RANGE`, else ``None``."""
    m = np.asarray(m, dtype=float)
    if np.any(m[:, _I, _J]):
        return None
    d = np.diagonal(m, axis1=1, axis2=2)
    lo, hi = EXACT_RANGE
    return d if np.all((d >= lo) & (d <= hi)) else None


def eigvalsh(m):
    """``numpy.linalg.eigvalsh(m)`` of a stack of symmetric matrices (N, 3, 3): (N, 3),
    ascending (the units of ``m``)."""
    d = diagonal(m)
    return np.linalg.eigvalsh(m) if d is None else np.sort(d, axis=1)


def inv(m):
    """``numpy.linalg.inv(m)`` of a stack of invertible matrices (N, 3, 3) (the inverse units of
    ``m``)."""
    d = diagonal(m)
    if d is None:
        return np.linalg.inv(m)
    out = np.zeros(np.shape(m))
    out[:, (0, 1, 2), (0, 1, 2)] = 1.0 / d
    return out
