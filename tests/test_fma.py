"""polhode.core.fma: the compiled fused multiply-add and its pure-Python twin are the correctly
rounded ``a * b + c`` (checked exactly in rationals)."""
from __future__ import annotations

import math
import os
import subprocess
import sys
from fractions import Fraction

from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from polhode.core.fma import fma, fma_python


@njit(cache=False)
def _compiled(a, b, c):
    return fma(a, b, c)


def _exact(a, b, c):
    return float(Fraction(a) * Fraction(b) + Fraction(c))


finite = st.floats(allow_nan=False, allow_infinity=False, width=64, min_value=-1e150,
                   max_value=1e150)


@settings(max_examples=300, deadline=None)
@given(a=finite, b=finite, c=finite)
def test_fma_is_the_exact_product_sum_rounded_once(a, b, c):
    ref = _exact(a, b, c)
    # pinned: llvm.fma.f64 and the twin are correctly rounded on every machine (IEEE 754)
    assert _compiled(a, b, c) == ref
    assert fma_python(a, b, c) == ref


def test_fma_differs_from_the_two_roundings():
    """``(1 + 2^-30)(1 - 2^-30) - 1 = -2^-60`` exactly; a * b + c rounds the product to 1."""
    a, b = 1.0 + 2.0 ** -30, 1.0 - 2.0 ** -30
    assert a * b - 1.0 == 0.0
    assert _compiled(a, b, -1.0) == -2.0 ** -60
    assert fma_python(a, b, -1.0) == -2.0 ** -60


def test_fma_special_values():
    big = 1e300
    assert _compiled(big, big, 0.0) == math.inf == fma_python(big, big, 0.0)
    assert _compiled(-big, big, 0.0) == -math.inf == fma_python(-big, big, 0.0)
    assert math.isnan(_compiled(math.inf, 0.0, 1.0)) and math.isnan(fma_python(math.inf, 0.0, 1.0))
    assert math.isnan(_compiled(math.nan, 1.0, 1.0)) and math.isnan(fma_python(math.nan, 1.0, 1.0))
    assert _compiled(2, 3, 1) == 7.0                 # integers are converted


def test_fma_without_the_jit():
    """With ``NUMBA_DISABLE_JIT=1`` the kernels' ``fma`` is the pure-Python twin."""
    code = ("from polhode.core.fma import fma, fma_python; "
            "assert fma is fma_python; print(fma(1 + 2.0**-30, 1 - 2.0**-30, -1.0))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "NUMBA_DISABLE_JIT": "1"}, check=True)
    assert float(out.stdout) == -2.0 ** -60
