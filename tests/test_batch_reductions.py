"""Batch reductions, determinism across threads and chunks, O(N) memory, early stop, progress.

Independent truths: every reduction recomputed with numpy from single trajectories
(:func:`polhode.simulate`, same step) sampled at every step; flips counted on a scipy DOP853
solution of Euler's equations written here; numba's own allocation counter and tracemalloc for
memory.
"""
from __future__ import annotations

import io
import math
import os
import subprocess
import sys
import tracemalloc

import numpy as np
import pytest
from numerics import random_inputs
from scipy.integrate import solve_ivp

import polhode
from polhode import batch
from polhode.batch.progress import Progress, wanted

I_LECTURE = [10.0, 30.0, 20.0]      # slide 37 (a flat body: I1 + I3 = I2)


# ------------------------------------------------------------------ reductions
@pytest.mark.slow
def test_reductions_equal_those_of_densely_sampled_single_runs():
    """Every reduction recomputed with numpy from a trajectory sampled at every step."""
    sc = polhode.Spacecraft(I_LECTURE, damper=polhode.FuelBall(2.0, 0.5))
    w = np.array([[1.0, 0.3, 0.2], [0.05, 0.0, 1.0], [0.2, 1.0, 0.1]])
    e = np.array([0.0, 1.0, 0.0])
    tol = math.radians(3.0)
    dt, tf = 0.05, 200.0
    res = batch.simulate(sc, w, tf, dt=dt, axis=2, settle_tol=tol)
    for r in range(3):
        # the batch's kernel (rk4_rigid's fuel ball), so the states are the same bits
        traj = polhode.simulate(sc, w[r], tf, method="rk4", dt=dt, sample_dt=dt)
        assert traj.info["kernel"] == "rigid"
        H = traj.angular_momentum("body")
        c = H @ e / np.linalg.norm(H, axis=1)
        theta = np.arccos(np.clip(c, -1, 1))
        assert res.max_nutation[r] == pytest.approx(theta.max(), abs=1e-9)
        assert res.final_nutation[r] == pytest.approx(theta[-1], abs=1e-9)
        outside = np.flatnonzero(np.abs(c) < math.cos(tol))
        if outside.size == 0:
            expect = 0.0
        elif outside[-1] == len(c) - 1:
            expect = math.nan
        else:
            expect = traj.t[outside[-1] + 1]
        assert res.settle_time[r] == pytest.approx(expect, nan_ok=True)
        s = np.sign(traj.omega @ e)
        s = s[s != 0]
        assert res.flips[r] == np.count_nonzero(s[1:] != s[:-1])
        d = traj.drift()
        assert res.energy_drift[r] == pytest.approx(d["energy_balance"], rel=1e-6, abs=1e-15)
        assert res.momentum_drift[r] == pytest.approx(d["angular_momentum_norm"], rel=1e-3,
                                                      abs=1e-15)
        k = int(np.argmax(np.abs(H[-1])))
        assert res.spin_axis[r] == k + 1
        assert res.spin_axis_sign[r] == np.sign(H[-1, k])
        assert res.spin_sense[r] == np.sign(H[-1] @ e)


def euler_free(I):
    I = np.asarray(I, float)
    return lambda t, w: -np.cross(w, I * w) / I


def test_intermediate_axis_flips_match_an_independent_solution():
    """Flips of a spin near the intermediate axis (slide 26), counted on scipy's solution."""
    w0 = np.array([[0.01, 0.0, 1.0], [0.002, 0.0, 1.0], [0.0, 0.001, 1.0], [0.0, 1.0, 0.01]])
    res = batch.simulate(I_LECTURE, w0, 100.0, dt=0.002, axis=3, reduce=("flips", "drift"))
    for r in range(4):
        sol = solve_ivp(euler_free(I_LECTURE), (0, 100.0), w0[r], method="DOP853", rtol=1e-12,
                        atol=1e-14, t_eval=np.linspace(0, 100, 200001))
        s = np.sign(sol.y[2])
        s = s[s != 0]
        assert res.flips[r] == np.count_nonzero(s[1:] != s[:-1])
    # closer to the separatrix the flips are slower (slide 26); about the major axis
    # (the last run) the intermediate-axis rate just oscillates about zero
    assert res.flips[0] > res.flips[1] > 0 and res.flips[3] > res.flips[0]
    assert np.all(res.energy_drift < 1e-10) and np.all(res.momentum_drift < 1e-10)


# ------------------------------------------------------------------ determinism and memory
def test_results_do_not_depend_on_threads_or_chunks():
    import numba

    sc = polhode.Spacecraft(I_LECTURE, damper=polhode.FuelBall(2.0, 0.5))
    w, q = random_inputs(37, 5)
    ref = batch.simulate(sc, w, 20.0, q0=q, dt=0.02, threads=1)
    for kw in (dict(threads=numba.config.NUMBA_NUM_THREADS), dict(chunk_size=5, threads=2),
               dict(chunk_size=1)):
        other = batch.simulate(sc, w, 20.0, q0=q, dt=0.02, **kw)
        assert other.data.keys() == ref.data.keys()
        for k in ref.data:      # pinned: each run is one kernel's lane, whatever thread or chunk
            assert np.array_equal(other.data[k], ref.data[k], equal_nan=True), k
    assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS  # restored


def test_memory_is_linear_in_runs_not_in_steps():
    sc = polhode.Spacecraft(I_LECTURE)
    w = np.tile([0.0, 0.01, 1.0], (256, 1))
    for t_final in (1.0, 100.0):       # compile / load, and any one-off allocation, first
        batch.simulate(sc, w, t_final, dt=0.01)
    peaks, sizes = [], []
    # One thread: each block of lanes allocates its scratch arrays (about 40 kB here) inside the
    # kernel, so with T threads the peak holds 1 to T of them at once, as the threads' timing
    # falls (a 100-step run can end its first block before the second thread starts; on a
    # 2-core AMD EPYC the peaks were 125 kB and 163 kB by that alone). With one thread the peak
    # is a property of the code, not of the machine's timing.
    for t_final in (1.0, 100.0):                                   # 100 and 10 000 steps
        tracemalloc.start()
        res = batch.simulate(sc, w, t_final, dt=0.01, threads=1)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        sizes.append(sum(v.nbytes for v in res.data.values()))
        assert res.info["steps"] == round(t_final / 0.01)
    assert sizes[0] == sizes[1]
    per_run = sizes[0] / 256
    assert per_run < 200                                           # 13 floats + a few numbers
    assert peaks[1] < 1.1 * peaks[0] + 4096


def test_compiled_loop_allocates_per_run_not_per_step():
    """numba's own allocation counter (NUMBA_NRT_STATS) in a fresh process."""
    code = ("import numpy as np, polhode\nfrom polhode import batch\n"
            "from numba.core.runtime import rtsys\n"
            "sc = polhode.Spacecraft([10.0, 30.0, 20.0])\n"
            "w = np.tile([0.0, 0.01, 1.0], (64, 1))\n"
            "batch.simulate(sc, w[:2], 1.0, dt=0.01)\n"
            "for tf in (1.0, 100.0):\n"
            "    a = rtsys.get_allocation_stats()\n"
            "    batch.simulate(sc, w, tf, dt=0.01)\n"
            "    b = rtsys.get_allocation_stats()\n"
            "    print(b.alloc - a.alloc, b.free - a.free)\n")
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         timeout=120, check=True).stdout.split()
    a100, f100, a10k, f10k = (int(x) for x in out)
    assert a100 == a10k and f100 == f10k == a100
    assert a100 < 20 * 64


# ------------------------------------------------------------------ early stop
def test_until_settled_stops_at_the_settle_step():
    sc = polhode.Spacecraft(I_LECTURE, damper=polhode.FuelBall(2.0, 0.5))
    w = np.array([[1.0, 0.3, 0.2], [1.0, -0.2, 0.1]])
    tol = math.radians(2.0)
    stop = batch.simulate(sc, w, 600.0, dt=0.05, axis=2, settle_tol=tol, until_settled=True)
    full = batch.simulate(sc, w, 600.0, dt=0.05, axis=2, settle_tol=tol)
    # the nutation angle still oscillates as it decays, so it first dips inside the tolerance
    # before it stays there; the sense is already locked (its energy is far below the separatrix)
    assert np.all(stop.settle_time <= full.settle_time)
    assert np.array_equal(stop.spin_sense, full.spin_sense)
    for r in range(2):
        # the batch's kernel: rk4_rigid's per-axis fuel ball, as simulate's in principal axes
        traj = polhode.simulate(sc, w[r], 600.0, method="rk4", dt=0.05, sample_dt=0.05)
        assert traj.info["kernel"] == "rigid"
        k = int(np.argmin(np.abs(traj.t - stop.settle_time[r])))
        assert np.array_equal(stop.final_omega[r], traj.omega[k])   # pinned: one shared step
        q = stop.final_q[r]                 # the settle step's q, which the batch writes then
        assert np.array_equal(q / np.linalg.norm(q), traj.q[k])     # (Trajectory normalises)


@pytest.mark.slow
def test_dop853_until_settled_stops_at_the_first_settled_output_time():
    """DOP853 stops at the first output time within the tolerance: the samples up to there are
    the full run's (same steps, same dense output), so settle time and final state equal the
    full run's output at that time, bit for bit."""
    sc = polhode.Spacecraft(I_LECTURE, damper=polhode.FuelBall(2.0, 0.5))
    w = np.array([[1.0, 0.3, 0.2], [1.0, -0.2, 0.1]])
    tol = math.radians(2.0)
    kw = dict(method="dop853", rtol=1e-8, atol=1e-10, reduce_dt=0.5, axis=2, settle_tol=tol)
    stop = batch.simulate(sc, w, 600.0, until_settled=True, **kw)
    full = batch.simulate(sc, w, 600.0, sample_dt=0.5, **kw)
    assert np.all(stop.status == 0)
    assert np.all(np.isfinite(stop.settle_time)) and np.all(stop.settle_time < 550.0)
    assert np.array_equal(stop.spin_sense, full.spin_sense)
    for r in range(2):
        H = full.samples[r, :, 4:7] * np.array(I_LECTURE) + 2.0 * full.samples[r, :, 7:10]
        c = np.abs(H[:, 1]) / np.linalg.norm(H, axis=1)
        first = int(np.argmax((c >= math.cos(tol)) & (full.t > 0)))   # independent of the kernel
        assert stop.settle_time[r] == full.t[first]          # pinned: one kernel, same steps
        assert np.array_equal(stop.final_state[r], full.samples[r, first])


# ------------------------------------------------------------------ progress
def test_progress_line_only_when_asked_or_interactive(capsys):
    buf = io.StringIO()
    p = Progress(100, enabled=True, stream=buf, desc="runs")
    p.update(40)
    p.update(60)
    p.close()
    text = buf.getvalue()
    import importlib.util

    if importlib.util.find_spec("tqdm") is None:        # the plain stderr line
        assert "40/100 runs" in text and "runs/s" in text and "left" in text
        assert "100/100 runs in" in text
    assert text
    assert not wanted(None, io.StringIO()) and not wanted(False) and wanted(True)
    batch.simulate(I_LECTURE, [[0.1, 0.2, 1.0]] * 40, 1.0, dt=0.01, chunk_size=4)
    assert capsys.readouterr().err == ""                  # not a terminal: silent
