"""Batch DOP853: its throughput against ``solve_ivp`` per run and against the RK4 batch at equal
error, and the bound on what a lane-vectorised DOP853 could gain (issue #19).

Problem: N tumbling torque-free rigid bodies, I = diag(10, 30, 20) kg m^2 (principal axes),
w0 = (0.3, 0.2, 1.0) + N(0, 0.05^2) rad/s per run (seeded), q0 = 1, ``t_final``. Error: the
largest over the runs of the final state's error against the closed form (``method="exact"``),
:func:`_harness.state_error` (attitude angle in rad, rates relative to max |w|).

Contenders, interleaved, medians, all on the same threads (2 by default):

* ``batch_dop853``: ``polhode.batch.simulate(method="dop853", rtol=1e-10, atol=1e-12,
  reduce=("final",))``: the per-run kernel, one run per ``prange`` iteration;
* ``batch_rk4``: ``polhode.batch.simulate(method="rk4", dt)``, ``dt`` the largest of a
  geometric search whose error is at most ``batch_dop853``'s (the lane-vectorised RK4 kernel);
* ``scipy``: ``solve_ivp(method="DOP853")`` with the Python right-hand side of
  ``scipy_rhs.rigid``, same tolerances, on ``n_scipy`` of the runs, as runs/s.

Lock step: the accepted steps of every run (``polhode.simulate(method="dop853").info``) and,
for blocks of 64 consecutive runs (the SoA kernels' block), the share ``mean / max`` of the
block's steps. A DOP853 vectorised across runs with each lane's own step size (the same
results bit for bit) steps every lane of a block until its slowest run ends: that share is its
useful work, and its gain over the per-run kernel is at most that share times the gain of the
lane loops themselves, which the RK4 batch shows (``rk4_lane_gain``: the RK4 batch's time
through the per-run kernel, forced, over its time through the lane-vectorised kernel).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy_rhs
from _harness import interleaved, median, state_error
from scipy.integrate import solve_ivp

INERTIA = np.array([10.0, 30.0, 20.0])
RTOL, ATOL = 1e-10, 1e-12
BLOCK = 64


def inputs(n_runs, seed=0):
    rng = np.random.default_rng(seed)
    return np.array([0.3, 0.2, 1.0]) + rng.normal(scale=0.05, size=(n_runs, 3))


def _errors(q, w, exact_q, exact_w):
    return state_error(q, w, exact_q, exact_w)["error"]


def run(n_runs, t_final, n_scipy, repeats, threads=2):
    import numba

    import polhode
    from polhode import batch
    from polhode.batch import engine
    from polhode.batch.spec import build

    threads = min(threads, numba.config.NUMBA_NUM_THREADS)
    sc = polhode.Spacecraft(INERTIA)
    w0 = inputs(n_runs)
    exact = [polhode.simulate(sc, w, t_final, method="exact", sample_dt=t_final) for w in w0]
    eq = np.array([e.q[-1] for e in exact])
    ew = np.array([e.omega[-1] for e in exact])

    def dop():
        return batch.simulate(sc, w0, t_final, method="dop853", rtol=RTOL, atol=ATOL,
                              reduce=("final",), threads=threads)

    res_dop = dop()
    err_dop = _errors(res_dop.final_q, res_dop.final_omega, eq, ew)

    def rk4(dt):
        return batch.simulate(sc, w0, t_final, method="rk4", dt=dt, reduce=("final",),
                              threads=threads)

    # RK4 at DOP853's error (error ~ dt^4): the largest dt of a 5 % geometric search whose
    # error is at most the DOP853 batch's
    def rk4_error(dt):
        r = rk4(dt)
        return _errors(r.final_q, r.final_omega, eq, ew)

    dt = 1e-3 * (err_dop / rk4_error(1e-3)) ** 0.25
    err_rk4 = rk4_error(dt)
    while err_rk4 > err_dop:
        dt /= 1.05
        err_rk4 = rk4_error(dt)
    while True:
        e_up = rk4_error(dt * 1.05)
        if e_up > err_dop:
            break
        dt, err_rk4 = dt * 1.05, e_up

    def rk4_per_run():
        """The same RK4 batch through the per-run kernel (one run per prange iteration, as the
        DOP853 batch): the rigid-body and SoA kernels are ruled out for this call."""
        spec = dataclasses.replace(build(sc, w0, t_final, dt=dt, reduce=("final",)), rigid=-1)
        old = engine.SOA_MIN_RUNS
        engine.SOA_MIN_RUNS = n_runs + 1
        try:
            return engine.run_part(spec, threads=threads)
        finally:
            engine.SOA_MIN_RUNS = old

    y0 = np.zeros((n_runs, 7))
    y0[:, 0] = 1.0
    y0[:, 4:] = w0
    args = scipy_rhs.rigid_params(np.diag(INERTIA))

    def scipy_runs():
        final = np.empty((n_scipy, 7))
        for k in range(n_scipy):
            sol = solve_ivp(scipy_rhs.rigid, (0.0, t_final), y0[k], method="DOP853",
                            rtol=RTOL, atol=ATOL, args=args)
            if not sol.success:
                raise RuntimeError(f"solve_ivp failed: {sol.message}")
            final[k] = sol.y[:, -1]
        return final

    final = scipy_runs()
    err_scipy = _errors(final[:, 0:4], final[:, 4:7], eq[:n_scipy], ew[:n_scipy])
    calls = {"batch_dop853": dop, "batch_rk4": lambda: rk4(dt), "rk4_per_run": rk4_per_run,
             "scipy": scipy_runs}
    times = interleaved(calls, repeats)

    steps = np.array([polhode.simulate(sc, w, t_final, method="dop853", rtol=RTOL, atol=ATOL,
                                       sample_dt=t_final).info["steps"] for w in w0])
    blocks = [steps[i:i + BLOCK] for i in range(0, n_runs, BLOCK)]
    share = float(np.sum(steps) / sum(b.max() * b.size for b in blocks))
    t_dop, t_rk4 = median(times["batch_dop853"]), median(times["batch_rk4"])
    n_rk4 = int(np.ceil(t_final / dt))
    out = {"n_runs": n_runs, "t_final_s": t_final, "threads": threads, "rtol": RTOL,
           "atol": ATOL, "n_scipy": n_scipy,
           "batch_dop853": {"median_s": t_dop, "times_s": times["batch_dop853"],
                            "runs_per_s": n_runs / t_dop, "error": err_dop},
           "batch_rk4": {"median_s": t_rk4, "times_s": times["batch_rk4"],
                         "runs_per_s": n_runs / t_rk4, "dt_s": dt, "steps": n_rk4,
                         "error": err_rk4},
           "scipy": {"median_s": median(times["scipy"]), "times_s": times["scipy"],
                     "runs_per_s": n_scipy / median(times["scipy"]), "error": err_scipy},
           "steps": {"min": int(steps.min()), "median": float(np.median(steps)),
                     "max": int(steps.max())},
           "lock_step_share": share}
    out["rk4_per_run"] = {"median_s": median(times["rk4_per_run"]),
                          "times_s": times["rk4_per_run"]}
    out["rk4_lane_gain"] = out["rk4_per_run"]["median_s"] / t_rk4
    out["vectorised_bound"] = share * out["rk4_lane_gain"]
    return out


def rows(r):
    d, k, s = r["batch_dop853"], r["batch_rk4"], r["scipy"]
    head = (f"batch of {r['n_runs']} tumbling rigid bodies, {r['t_final_s']:g} s, "
            f"{r['threads']} threads")
    st = r["steps"]
    return [
        [f"{head}: DOP853 batch rtol {r['rtol']:g} vs solve_ivp DOP853 per run",
         f"{d['runs_per_s']:.3g} runs/s, err {d['error']:.1e}",
         f"solve_ivp: {s['runs_per_s']:.3g} runs/s, err {s['error']:.1e}",
         f"{d['runs_per_s'] / s['runs_per_s']:.0f} x faster", "-", "-"],
        [f"{head}: RK4 batch at the DOP853 batch's error (dt {k['dt_s']:.2e} s)",
         f"{k['runs_per_s']:.3g} runs/s, err {k['error']:.1e}",
         f"DOP853 batch: {d['runs_per_s']:.3g} runs/s",
         f"{k['runs_per_s'] / d['runs_per_s']:.2f} x the DOP853 batch", "-", "-"],
        [f"{head}: DOP853 accepted steps per run (min / median / max); lock-step share of "
         f"blocks of {BLOCK}",
         f"{st['min']} / {st['median']:.0f} / {st['max']}; {r['lock_step_share']:.3f}",
         f"RK4 batch, lanes vs per-run kernel: {r['rk4_lane_gain']:.1f} x",
         f"vectorised DOP853 at most {r['vectorised_bound']:.1f} x", "-", "-"],
    ]
