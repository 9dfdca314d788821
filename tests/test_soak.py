"""Invariant soak tests (slow; CI runs them after the fast suite)."""
import tracemalloc

import numpy as np
import pytest

import polhode

I = [10.0, 30.0, 20.0]
pytestmark = pytest.mark.slow


def test_1e8_rk4_steps_keep_invariants_with_bounded_memory():
    polhode.simulate(I, [0.4, 0.9, 0.3], 1.0, method="rk4", dt=1e-3, sample_dt=0.5)   # compile
    tracemalloc.start()
    tr = polhode.simulate(I, [0.4, 0.9, 0.3], 1e5, method="rk4", dt=1e-3, sample_dt=100.0)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert tr.info["steps"] == 10**8 and len(tr) == 1001
    assert peak < 5e6                          # bytes: the 1001 samples, not 10^8 steps
    T = tr.energy()
    H = np.linalg.norm(tr.angular_momentum("inertial"), axis=1)
    # RK4 error per step ~ (omega dt)^5: 10^8 steps at omega dt ~ 1e-3 stay far below 1e-10
    assert np.max(np.abs(T / T[0] - 1)) < 1e-10
    assert np.max(np.abs(H / H[0] - 1)) < 1e-10


def test_1e6_spin_periods_with_the_geometric_integrator():
    w0 = [0.3, 0.1, 2 * np.pi]                  # spin period ~ 1 s about the intermediate axis 3
    tr = polhode.simulate(I, w0, 1e6, method="splitting", dt=0.05, sample_dt=1000.0)
    T = tr.energy()
    Hv = tr.angular_momentum("inertial")
    H = np.linalg.norm(Hv, axis=1)
    # |H| is projected back each step (an ulp), the output's rotations round a few eps more
    assert np.max(np.abs(H / H[0] - 1)) < 1e-14                    # |H| exact to round-off
    assert np.max(np.linalg.norm(Hv - Hv[0], axis=1)) / H[0] < 1e-10
    err = np.abs(T / T[0] - 1)
    assert err.max() < 2e-4                                         # bounded energy error ...
    n = len(err) // 10
    assert err[-n:].max() < 1.05 * err[:n].max()                    # ... with no secular drift
