"""polhode.core.minmax: the running extremes of the reductions are ``min`` / ``max`` that pass over
a NaN candidate, and they compile to an unconditional store (no masked store) in a lane loop."""
from __future__ import annotations

import math
import platform

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from polhode.core.minmax import running_max, running_min


@njit(cache=False)
def _extremes(x, old):
    return running_min(x, old), running_max(x, old)


@njit(cache=False)
def _fold_select(xs, acc):
    # the form that LLVM turns into a masked store (the positive control)
    for i in range(acc.shape[0]):
        v = xs[i] * xs[i]
        acc[i] = v if v < acc[i] else acc[i]


@njit(cache=False)
def _fold(xs, acc):
    # the shape of a reduction's lane loop: acc[i] = extreme(candidate, acc[i])
    for i in range(acc.shape[0]):
        acc[i] = running_min(xs[i] * xs[i], acc[i])


floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
finite = st.floats(allow_nan=False, allow_infinity=True, width=64)


@settings(max_examples=300, deadline=None)
@given(x=floats, old=finite)
def test_running_extremes_are_min_and_max_that_skip_a_nan_candidate(x, old):
    lo, hi = _extremes(x, old)
    if math.isnan(x):
        assert lo == old and hi == old
    else:
        assert lo == min(x, old) and hi == max(x, old)
    # the only change to a value is the sign of a zero: -0.0 + 0.0 = +0.0
    assert not (lo == 0.0 and math.copysign(1.0, lo) < 0.0)
    assert not (hi == 0.0 and math.copysign(1.0, hi) < 0.0)


def test_a_lane_loop_of_running_extremes_has_no_masked_store():
    """A store of ``x if x < acc[i] else acc[i]`` becomes ``vmaskmovpd`` in LLVM's vectorised
    loop (tens of cycles a vector on AMD processors); the running extreme must not."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        pytest.skip("x86-64 instructions")
    xs, acc = np.linspace(-2.0, 2.0, 64), np.ones(64)
    _fold_select(xs, acc.copy())
    if "vmaskmov" not in next(iter(_fold_select.inspect_asm().values())):
        pytest.skip("this processor's LLVM target makes no masked store of the plain select")
    _fold(xs, acc)
    np.testing.assert_array_equal(acc, np.minimum(xs * xs, 1.0))
    asm = next(iter(_fold.inspect_asm().values()))
    assert "vmaskmov" not in asm
