"""polhode.core.nutation: the nutation's tests without a square root, against exact arithmetic."""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from polhode.core.nutation import cos_signed_square, projection_and_norm_sq, within_cone

EPS = np.finfo(float).eps
#: two roundings below the normal range: at most half the smallest subnormal each
TINY = Fraction(2) ** -1074
#: the smallest normal number: below it |H|^2 is rounded in gradual underflow
NORMAL = np.finfo(float).tiny


@njit(cache=False)
def _tests(h1, h2, h3, e, cos_tol):
    d, h_sq = projection_and_norm_sq(h1, h2, h3, e)
    return d, h_sq, cos_signed_square(d, h_sq), within_cone(d, h_sq, cos_tol)


comp = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, width=64)


@settings(max_examples=300, deadline=None)
@given(comp, comp, comp, st.floats(min_value=0.0, max_value=2 * math.pi),
       st.floats(min_value=0.0, max_value=math.pi), st.floats(min_value=1e-3, max_value=1.5))
def test_projection_and_norm_square_are_rounded_within_two_ulps(h1, h2, h3, lon, lat, tol):
    e = (math.sin(lat) * math.cos(lon), math.sin(lat) * math.sin(lon), math.cos(lat))
    cos_tol = math.cos(tol)
    d, h_sq, c2, inside = _tests(h1, h2, h3, e, cos_tol)
    H = [Fraction(x) for x in (h1, h2, h3)]
    E = [Fraction(x) for x in e]
    exact_d = sum(a * b for a, b in zip(H, E, strict=True))
    exact_h = sum(a * a for a in H)
    # two roundings of sums of products: relative 2 eps of the sum of magnitudes (and the
    # absolute error of gradual underflow)
    mags = sum(abs(a * b) for a, b in zip(H, E, strict=True))
    assert abs(Fraction(d) - exact_d) <= 2 * EPS * mags + TINY
    assert abs(Fraction(h_sq) - exact_h) <= 2 * EPS * exact_h + TINY
    if h_sq >= NORMAL:
        # the signed square of cos theta and the cone test, against the angle itself
        cos_theta = float(exact_d) / math.sqrt(float(exact_h))
        assert abs(c2 - cos_theta * abs(cos_theta)) <= 1e-14
        margin = abs(abs(cos_theta) - cos_tol)
        if margin > 1e-12:
            assert inside == (abs(cos_theta) >= cos_tol)
    elif h_sq > 0.0:
        # |H| < 1.5e-154 N m s: the squares are subnormal and keep only a few bits (the module
        # docstring says so); the angle is still one of [0, pi] once clipped, never a NaN
        assert math.isfinite(c2)
    else:
        assert c2 == 1.0 and inside         # |H| = 0 counts as theta = 0
