"""The experimental SoA lane-vectorised batch RK4 (polhode.integrators.batch_soa).

Checked against the single-run integrator (polhode.integrators.rk4.rk4 and polhode.simulate, the
same IEEE operations in the same order: bitwise expected), against the physics (kinetic energy and
|H| conserved by the torque-free body up to RK4's truncation error), and for independence of
the thread count, of the block width W and of N modulo W.
"""
from __future__ import annotations

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polhode
from polhode._jit import call, call_threaded
from polhode.integrators.batch import N_FRED, N_IRED
from polhode.integrators.batch_soa import rk4_blocks_generic
from polhode.integrators.rk4 import rk4
from polhode.planning import pack

INERTIA = np.array([[15.0, 1.0, -0.5], [1.0, 30.0, 2.0], [-0.5, 2.0, 20.0]])   # kg m^2
DT = 1e-3       # s
EPS = np.finfo(float).eps


def rigid():
    return pack(polhode.Spacecraft(INERTIA))


def states(n, seed=0):
    """(7, N) initial states: random unit quaternions, rates ~ 0.5 rad/s about a 1 Hz spin."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w = np.array([0.2, 0.1, 2.0 * np.pi]) + rng.normal(scale=0.5, size=(n, 3))
    return np.ascontiguousarray(np.hstack([q, w]).T)


def final_only(n):
    """The reduction arguments of a final-states-only call: axis, cos_tol, flags, fred, ired."""
    return (np.array([0.0, 0.0, 1.0]), 2.0, 0, np.empty((n, N_FRED)),
            np.empty((n, N_IRED), dtype=np.int64))


def soa(y0, n_steps, last_dt, lanes, model=None):
    m = rigid() if model is None else model
    out = np.full_like(y0, np.nan)
    call_threaded(rk4_blocks_generic, y0, m.fpar, m.ipar, m.tab, m.fns, m.structure, DT, n_steps,
                  last_dt, lanes, out, *final_only(y0.shape[1]), shares=2)
    return out


def single(y0, n_steps, last_dt, m):
    """Final state of the single-run kernel polhode.integrators.rk4.rk4."""
    out_t = np.empty(2)
    out_y = np.empty((2, y0.shape[0]))
    call(rk4, np.ascontiguousarray(y0), DT, n_steps, last_dt, n_steps, m.fpar, m.ipar, m.tab,
         m.fns, m.structure, out_t, out_y, literal=(9,))
    return out_y[-1]


@pytest.mark.parametrize("lanes", [8, 64])
def test_bitwise_equal_to_single_run_kernel(lanes):
    # pinned: same operations in the same order -> identical bits, also for a short last step
    y0 = states(11)
    m = rigid()
    out = soa(y0, 200, 3.7e-4, lanes)
    for k in (0, 5, 10):
        np.testing.assert_array_equal(out[:, k], single(y0[:, k], 200, 3.7e-4, m))


def test_equal_to_polhode_simulate():
    # polhode.simulate divides q once more by its norm for its output (Trajectory.from_states):
    # not pinned, q moves by |q| - 1 (3.5u after the kernel's renormalisation) plus the norm's
    # 3u and the division's u, under 4 eps; the rates are the integrator's state, pinned
    y0 = states(5, seed=1)
    out = soa(y0, 300, DT, 64)
    sc = polhode.Spacecraft(INERTIA)
    for k in range(5):
        tr = polhode.simulate(sc, y0[4:, k], 0.3, q0=y0[:4, k], method="rk4", dt=DT,
                              sample_dt=0.3, axes="body")
        np.testing.assert_array_equal(tr.omega[-1], out[4:, k])
        np.testing.assert_allclose(tr.q[-1], out[:4, k], rtol=0, atol=4 * EPS)


def test_conserves_energy_and_momentum():
    # torque-free: T and |H_N| = |I w| constant (slides 21-22). RK4 global error
    # ~ t |w| (|w| dt)^4 ~ 1 s * 7 rad/s * (7e-3)^4 ~ 2e-8 (relative), bound taken as 1e-7
    y0 = states(40, seed=2)
    out = soa(y0, 1000, DT, 64)
    w0, w1 = y0[4:].T, out[4:].T
    h0, h1 = w0 @ INERTIA, w1 @ INERTIA
    t0 = 0.5 * np.einsum("ij,ij->i", w0, h0)
    t1 = 0.5 * np.einsum("ij,ij->i", w1, h1)
    assert np.max(np.abs(t1 / t0 - 1.0)) < 1e-7
    hn0, hn1 = np.linalg.norm(h0, axis=1), np.linalg.norm(h1, axis=1)
    assert np.max(np.abs(hn1 / hn0 - 1.0)) < 1e-7
    # q = nq r: nq = 1 - d/2 from a sum of four squares (1.5u), one rounding of nq and of each
    # product, 3.5u; numpy's norm 3u more: 6.5u < 4 eps
    assert np.max(np.abs(np.linalg.norm(out[:4], axis=0) - 1.0)) < 4 * EPS


def test_independent_of_thread_count():
    y0 = states(300, seed=3)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = soa(y0, 50, DT, 64)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = soa(y0, 50, DT, 64)
    finally:
        numba.set_num_threads(old)
    np.testing.assert_array_equal(one, two)     # pinned: each lane's operations, any thread


@settings(max_examples=15, deadline=None)
@given(n=st.integers(1, 140), lanes=st.sampled_from([8, 64]))
def test_independent_of_remainder_and_width(n, lanes):
    # the first n runs of a 140-run batch: any N mod W, any W, the same bits (pinned: a lane's
    # operations do not depend on its block)
    y0 = states(140, seed=4)
    full = soa(y0, 20, DT, 8)
    part = soa(np.ascontiguousarray(y0[:, :n]), 20, DT, lanes)
    np.testing.assert_array_equal(part, full[:, :n])


@pytest.mark.slow
def test_generic_rhs_per_lane_matches_single_run_for_another_shape():
    # the generic lane kernel calls polhode.models.equations.rhs per lane: any model shape
    m = pack(polhode.Spacecraft(
        INERTIA, wheels=[polhode.Wheel([0, 0, 1], 0.8, 20.0),
                         polhode.Wheel([1, 0, 0], 0.5, 5.0, law="viscous", friction=0.02)],
        damper=polhode.FuelBall(2.0, 1.5)))
    ny = 7 + 2 + 3 + 3        # wheels, fuel-ball sigma, and the three work accumulators
    assert ny == polhode.core.layout.structure_size(m.structure)
    rng = np.random.default_rng(5)
    y0 = np.zeros((ny, 9))
    y0[:7] = states(9, seed=5)
    y0[7:12] = rng.normal(size=(5, 9))      # accumulators start at zero
    out = np.full_like(y0, np.nan)
    call_threaded(rk4_blocks_generic, y0, m.fpar, m.ipar, m.tab, m.fns, m.structure, DT, 100,
                  5e-4, 64, out, *final_only(9), shares=1)
    for k in (0, 8):         # pinned: the same rhs and RK4 operations per lane
        np.testing.assert_array_equal(out[:, k], single(y0[:, k], 100, 5e-4, m))


@pytest.mark.slow
def test_batch_simulate_takes_the_soa_path_bit_identically(monkeypatch):
    """Every reduction, with and without until_settled, through the SoA path equals the per-run
    kernel's (forced by disabling the fast path), bit for bit, on 1 and 2 threads."""
    import polhode
    from polhode import batch
    from polhode.batch import engine

    sc = polhode.Spacecraft([10.0, 30.0, 20.0],
                            wheels=[polhode.Wheel([0, 0, 1], 0.5, speed=20.0, law="free")],
                            damper=polhode.FuelBall(2.0, 0.8))
    w = np.random.default_rng(3).normal(scale=0.5, size=(engine.SOA_MIN_RUNS + 44, 3))
    w[:, 0] += 1.0
    every = ("final", "max_nutation", "nutation", "settle_time", "flips", "spin_sense", "drift")
    cases = [dict(reduce=("final",)), dict(reduce=every),
             dict(reduce=("spin_sense", "settle_time"), until_settled=True, axis=2,
                  settle_tol=0.05)]
    for kw in cases:
        spec = batch.spec.build(sc, w, 40.0, method="rk4", dt=1e-2, **kw)
        assert engine._soa_eligible(spec)
        fast = batch.simulate(sc, w, 40.0, method="rk4", dt=1e-2, threads=1, **kw)
        fast2 = batch.simulate(sc, w, 40.0, method="rk4", dt=1e-2, threads=2, **kw)
        with monkeypatch.context() as mp:
            mp.setattr(engine, "_soa_eligible", lambda spec: False)
            slow = batch.simulate(sc, w, 40.0, method="rk4", dt=1e-2, **kw)
        for k in slow.data:          # pinned: both paths repeat rk4's operations per run
            assert np.array_equal(fast.data[k], slow.data[k], equal_nan=True), (kw, k)
            assert np.array_equal(fast.data[k], fast2.data[k], equal_nan=True), (kw, k)
        assert np.all(fast.status == 0)
    stopped = batch.simulate(sc, w, 40.0, method="rk4", dt=1e-2, **cases[2])
    assert np.isfinite(stopped.settle_time).sum() > 10           # the stop rule was exercised
    assert not engine._soa_eligible(batch.spec.build(sc, w, 1.0, method="rk4", dt=1e-2,
                                                     sample_dt=0.5))
    assert not engine._soa_eligible(batch.spec.build(sc, w[:100], 1.0, method="rk4", dt=1e-2))
