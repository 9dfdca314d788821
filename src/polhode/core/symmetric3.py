"""Stacks of symmetric 3x3 matrices, ``(N, 3, 3)``: eigenvalues and inverses, the diagonal
stacks without a LAPACK call per matrix.

A batch over N inertias (``vary={"inertia": ...}``, a Monte Carlo over mass properties) checks
and packs every run's tensor: the principal moments, ascending, and the inverse mass matrix.
``numpy.linalg.eigvalsh`` and ``numpy.linalg.inv`` over a stack loop over the matrices, a
LAPACK call each, about 0.1-0.2 us per matrix: for 4096 runs a millisecond apiece, several per
cent of a whole batch call of 20 000 steps. Most stacks are diagonal (the runs' principal
moments, given as ``(N, 3)``), and for a diagonal matrix both are exact:

* the inverse is ``diag(1 / d)``, each entry one correctly rounded division. A single run packs
  its inverse mass matrix so (:func:`polhode.models.rigid_body.pack`, through :func:`inv`, one
  stack of one), so a batch run and its single run start from the same parameters; within the
  range below these are LAPACK's numbers too (``dgesv`` on ``(diag(d), Id)`` divides 1 by each
  pivot);
* the eigenvalues are the diagonal, sorted: LAPACK's numbers, bit for bit (``dsyevd``'s
  tridiagonal form of a diagonal matrix is the diagonal itself), where every diagonal entry
  lies in :data:`EXACT_RANGE` (LAPACK scales a matrix whose largest entry is outside about
  ``[1.5e-146, 6.7e145]``, which moves its eigenvalues by an ulp); any other stack, including
  zero or negative entries, takes LAPACK (``tests/test_symmetric3.py``).
"""
from __future__ import annotations

import numpy as np

_I, _J = (0, 0, 1, 1, 2, 2), (1, 2, 0, 2, 0, 1)    # the off-diagonal entries
#: the diagonal entries for which LAPACK's eigenvalues are the exact ones (module docstring)
EXACT_RANGE = (1e-140, 1e140)


def diagonal(m):
    """The diagonals ``(N, 3)`` of the stack ``m`` (N, 3, 3) if every off-diagonal entry is
    zero, else ``None``."""
    m = np.asarray(m, dtype=float)
    if np.any(m[:, _I, _J]):
        return None
    return np.diagonal(m, axis1=1, axis2=2)


def eigvalsh(m):
    """``numpy.linalg.eigvalsh(m)`` of a stack of symmetric matrices (N, 3, 3): (N, 3),
    ascending (the units of ``m``); a diagonal stack within :data:`EXACT_RANGE` without
    LAPACK."""
    d = diagonal(m)
    lo, hi = EXACT_RANGE
    if d is None or not np.all((d >= lo) & (d <= hi)):
        return np.linalg.eigvalsh(m)
    return np.sort(d, axis=1)


def inv(m):
    """The inverses of a stack of invertible matrices (N, 3, 3) (the inverse units of ``m``):
    ``diag(1 / d)`` for a diagonal stack, else ``numpy.linalg.inv``."""
    d = diagonal(m)
    if d is None:
        return np.linalg.inv(m)
    out = np.zeros(np.shape(m))
    out[:, (0, 1, 2), (0, 1, 2)] = 1.0 / d
    return out
