"""Benchmark 2: polhode DOP853 (and RK4) vs ``scipy.integrate.solve_ivp(method="DOP853")`` with a
Python right-hand side, at equal achieved accuracy, on a tumbling rigid body.

Accuracy is measured, not assumed: every solution is sampled at the same times and compared with
the closed-form torque-free solution (``method="exact"``), cross-checked against polhode DOP853
at rtol 1e-13 and against the splitting integrator at a small step (the spread of those three is
the reference's own uncertainty and must stay below 5 % of the errors being compared).

Speed: wall time of the public calls (``polhode.simulate`` including validation and the
``Trajectory``; ``solve_ivp`` including its dense-output evaluation at ``t_eval``), interleaved.
"""
from __future__ import annotations

import math

import scipy_rhs
from _harness import dop853_machine_code, interleaved, median, rk4_machine_code, spread, state_error
from bench_rk4_c import INERTIA, OMEGA0, Q0
from scipy.integrate import solve_ivp

import polhode

RTOL = 1e-10
ATOL = 1e-12
#: the reference's disagreement with its cross-checks must stay below this share of the errors
REFERENCE_SHARE = 0.05


def _scipy(fun, t_final, y0, t_eval, args, rtol, atol):
    sol = solve_ivp(fun, (0.0, t_final), y0, method="DOP853", t_eval=t_eval, args=args,
                    rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol


def references(sc, t_final, sample_dt):
    """The exact solution plus two independent numerical cross-checks, and their spread."""
    exact = polhode.simulate(sc, OMEGA0, t_final, q0=Q0, method="exact", sample_dt=sample_dt)
    tight = polhode.simulate(sc, OMEGA0, t_final, q0=Q0, method="dop853", rtol=1e-13,
                             atol=1e-15, sample_dt=sample_dt)
    # the splitting method's error stops falling near dt = 2.5e-4 s here: below it, round-off
    # (growing with the number of steps) dominates
    split_dt = sample_dt / max(1, int(round(sample_dt / 2.5e-4)))
    split = polhode.simulate(sc, OMEGA0, t_final, q0=Q0, method="splitting", dt=split_dt,
                             sample_dt=sample_dt)
    checks = {"dop853_rtol1e-13_vs_exact": state_error(tight.q, tight.omega, exact.q,
                                                       exact.omega)["error"],
              "splitting_dt%.1e_vs_exact" % split_dt: state_error(split.q, split.omega, exact.q,
                                                                  exact.omega)["error"]}
    return exact, checks


def _rk4_error(sc, t_final, sample_dt, m, exact):
    tr = polhode.simulate(sc, OMEGA0, t_final, q0=Q0, method="rk4", dt=sample_dt / m,
                          sample_dt=sample_dt)
    return state_error(tr.q, tr.omega, exact.q, exact.omega)["error"]


def rk4_steps_for(sc, t_final, sample_dt, target, exact, m0=1000):
    """Smallest number of RK4 steps per sample (dt = sample_dt / m) whose achieved error is at
    most ``target``: a power-law guess (RK4 error ~ dt^4), then upward in 5 % increments."""
    e0 = _rk4_error(sc, t_final, sample_dt, m0, exact)
    m = max(1, int(math.ceil(m0 * (e0 / target) ** 0.25)))
    err = _rk4_error(sc, t_final, sample_dt, m, exact)
    while err > target:
        m = int(math.ceil(m * 1.05))
        err = _rk4_error(sc, t_final, sample_dt, m, exact)
    # step back down while still within the target (the guess may overshoot)
    while m > 1:
        m_lo = int(math.floor(m / 1.05))
        e_lo = _rk4_error(sc, t_final, sample_dt, m_lo, exact)
        if e_lo > target or m_lo == m:
            break
        m, err = m_lo, e_lo
    return m, err


def run(t_final, sample_dt, repeats):
    sc = polhode.Spacecraft(INERTIA)
    y0 = sc.initial_state(Q0, OMEGA0)
    exact, checks = references(sc, t_final, sample_dt)
    t_eval = exact.t
    args = scipy_rhs.rigid_params(INERTIA)

    res = {"problem": "tumbling torque-free rigid body (full inertia tensor), 7 states",
           "t_final_s": t_final, "sample_dt_s": sample_dt, "rtol": RTOL, "atol": ATOL,
           "repeats": repeats, "reference": "closed form (method='exact')",
           "reference_cross_checks": checks,
           "timing": "public calls, wall time, interleaved; medians"}

    def p_dop():
        return polhode.simulate(sc, OMEGA0, t_final, q0=Q0, method="dop853", rtol=RTOL,
                                atol=ATOL, sample_dt=sample_dt)

    def s_dop():
        return _scipy(scipy_rhs.rigid, t_final, y0, t_eval, args, RTOL, ATOL)

    tp, ss = p_dop(), s_dop()
    err_p = state_error(tp.q, tp.omega, exact.q, exact.omega)
    err_s = state_error(ss.y[0:4].T, ss.y[4:7].T, exact.q, exact.omega)
    res["polhode_dop853"] = {"error": err_p, "steps": tp.info["steps"],
                             "rhs_evaluations": tp.info["rhs_evaluations"]}
    res["scipy_dop853"] = {"error": err_s, "rhs_evaluations": int(ss.nfev)}
    # RK4 at the accuracy scipy reached
    m, err_rk4 = rk4_steps_for(sc, t_final, sample_dt, err_s["error"], exact)
    dt_rk4 = sample_dt / m

    def p_rk4():
        return polhode.simulate(sc, OMEGA0, t_final, q0=Q0, method="rk4", dt=dt_rk4,
                                sample_dt=sample_dt)

    res["polhode_rk4"] = {"dt_s": dt_rk4, "steps": int(round(t_final / dt_rk4)),
                          "error": err_rk4}
    contenders = {"scipy_dop853": s_dop, "polhode_dop853": p_dop, "polhode_rk4": p_rk4}
    mc = dop853_machine_code(sc, OMEGA0, Q0, t_eval, RTOL, ATOL)
    if mc is not None:       # diagnostic: numba's per-call re-typing excluded
        contenders["polhode_dop853_machine_code"] = mc
        res["polhode_dop853_machine_code"] = {}
    mc_rk4 = rk4_machine_code(sc, OMEGA0, Q0, dt_rk4, res["polhode_rk4"]["steps"], m)
    if mc_rk4 is not None:
        contenders["polhode_rk4_machine_code"] = mc_rk4
        res["polhode_rk4_machine_code"] = {}
    times = interleaved(contenders, repeats)
    for name, ts in times.items():
        res[name].update(median_s=median(ts), min_max_s=spread(ts), times_s=ts)
    res["speedup_dop853"] = res["scipy_dop853"]["median_s"] / res["polhode_dop853"]["median_s"]
    if mc is not None:
        res["speedup_dop853_machine_code"] = (res["scipy_dop853"]["median_s"]
                                              / res["polhode_dop853_machine_code"]["median_s"])
    res["speedup_rk4_equal_error"] = (res["scipy_dop853"]["median_s"]
                                      / res["polhode_rk4"]["median_s"])
    if mc_rk4 is not None:
        res["speedup_rk4_machine_code"] = (res["scipy_dop853"]["median_s"]
                                           / res["polhode_rk4_machine_code"]["median_s"])
    # the errors compared below are then known to within REFERENCE_SHARE of their value
    res["reference_ok"] = bool(max(checks.values()) < REFERENCE_SHARE * min(err_p["error"],
                                                                             err_s["error"]))
    res["target"] = "polhode >= 50 x faster than solve_ivp (same rtol, equal achieved error)"
    return res
