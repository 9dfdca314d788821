"""The nutation angle's tests without a square root: ``theta`` between ``H`` and a body axis ``e``.

With ``d = H . e`` and ``h2 = |H|^2`` (``|e| = 1``), ``cos theta = d / sqrt(h2)``. The batch
reductions fold ``theta`` in at every step of every run, where a square root per step costs
more than the rest of the reduction in a vectorised lane loop. So:

* the smallest ``cos theta`` over a run is kept as the smallest signed square ``cos theta
  |cos theta| = d |d| / h2`` (:func:`cos_signed_square`; the map ``c -> c |c|`` is monotonic),
  and ``cos theta`` is recovered once, at the end, as ``copysign(sqrt(|v|), v)``;
* ``|cos theta| >= cos_tol`` (``0 < cos_tol < 1``), the settle test, is ``d^2 >= cos_tol^2 h2``
  (:func:`within_cone`), used both by the reductions and by DOP853's stopping rule, so that the
  two agree at every output time.

Both ``d`` and ``h2`` come from :func:`projection_and_norm_sq`.

``|H| = 0`` (or a NaN ``|H|^2``) counts as ``theta = 0``, as the form with the square root did
(``cos theta = 1``). The rounding differs from ``d / sqrt(h2)`` by an ulp or two of
``cos theta`` while ``h2`` is a normal number; for ``|H| < 1.5e-154`` N m s the squares are
subnormal, keep only a few bits, and the angle (clipped to [0, pi] where it is recovered) is
correct only to a few per cent.
"""
from __future__ import annotations

from .._jit import kernel
from .fma import fma


@kernel(forceinline=True)
def projection_and_norm_sq(h1, h2, h3, e):
    """``(d, h_sq) = (H . e, |H|^2)`` for ``H = (h1, h2, h3)`` and the axis ``e`` (a tuple or an
    array of 3), each a product and two fused multiply-adds: the rounding of every test and
    reduction of the nutation, in every kernel (so that DOP853's stop and the settle time
    agree)."""
    return fma(h1, e[0], fma(h2, e[1], h3 * e[2])), fma(h1, h1, fma(h2, h2, h3 * h3))


@kernel(forceinline=True)
def cos_signed_square(d, h_sq):
    """``cos theta |cos theta| = d |d| / h_sq`` (1 where ``h_sq`` is not positive)."""
    return d * abs(d) / h_sq if h_sq > 0.0 else 1.0


@kernel(forceinline=True)
def within_cone(d, h_sq, cos_tol):
    """``|cos theta| >= cos_tol`` as ``d^2 >= cos_tol^2 h_sq`` (true where ``h_sq`` is not
    positive); ``0 < cos_tol < 1``."""
    return (d * d >= (cos_tol * cos_tol) * h_sq) | (not h_sq > 0.0)
