"""Closed-form torque-free motion vs polhode's DOP853 over a long span (issue 4 targets).

What is timed: (a) ``polhode.free.exact(...)`` built once, then ``.omega(t)`` and
``.attitude(t)`` at ``n_times`` times spread uniformly over ``periods`` body-rate periods; (b)
``polhode.simulate(..., method="dop853", rtol=1e-12)`` over the same span, sampled at the same
times. Accuracy: the integrator against the closed form (the closed form is itself checked
against 40-digit mpmath in tests/test_free_exact.py), and the closed form's own invariants
(energy, inertial H) over the whole span. Also: vectorised evaluation at 10^6 times.
"""
from __future__ import annotations

import time

import _harness
import numpy as np

INERTIA = (10.0, 30.0, 20.0)
OMEGA0 = (0.3, 0.1, 1.0)       # circulates about the minor axis


def run(periods, n_times, repeats, n_vector=10**6):
    import polhode

    motion = polhode.free.exact(INERTIA, OMEGA0)
    T = motion.period
    t_final = periods * T
    t = np.linspace(0.0, t_final, n_times)
    sample_dt = t[1] - t[0]

    def closed():
        q, w = polhode.free.exact(INERTIA, OMEGA0).state(t)
        return w, q

    def integ():
        tr = polhode.simulate(INERTIA, OMEGA0, t_final, method="dop853", rtol=1e-12,
                              atol=1e-14, sample_dt=sample_dt)
        return tr.omega, tr.q

    closed()
    times = _harness.interleaved({"closed_form": closed, "dop853": integ}, repeats)
    res = {k: {"median_s": _harness.median(v), "spread_s": _harness.spread(v)}
           for k, v in times.items()}
    w_c, q_c = closed()
    w_i, q_i = integ()
    n = min(len(w_c), len(w_i))
    rate_err = float(np.max(np.linalg.norm(w_i[:n] - w_c[:n], axis=1))
                     / np.linalg.norm(OMEGA0))
    att_err = float(np.max(_harness.attitude_error(q_i[:n], q_c[:n])))
    # conserved quantities of the closed form over the whole span (independent of any reference)
    I = np.diag(INERTIA)
    H_B = w_c @ I
    T_c = 0.5 * np.einsum("ni,ij,nj->n", w_c, I, w_c)
    from scipy.spatial.transform import Rotation
    H_N = Rotation.from_quat(q_c, scalar_first=True).apply(H_B)
    inv = {"energy_rel": float(np.max(np.abs(T_c / T_c[0] - 1))),
           "H_N_rel": float(np.max(np.linalg.norm(H_N - H_N[0], axis=1))
                            / np.linalg.norm(H_N[0]))}
    tv = np.linspace(0.0, 1e4 * T, n_vector)
    m = polhode.free.exact(INERTIA, OMEGA0)
    t0 = time.perf_counter()
    m.omega(tv)
    t_omega = time.perf_counter() - t0
    t0 = time.perf_counter()
    m.state(tv)                       # rates and attitude in one pass
    t_att = time.perf_counter() - t0
    return {"periods": periods, "n_times": n_times, "period_s": T, "t_final_s": t_final,
            "closed_form": res["closed_form"], "dop853": res["dop853"],
            "speedup": res["dop853"]["median_s"] / res["closed_form"]["median_s"],
            "dop853_rate_error_vs_closed_form": rate_err,
            "dop853_attitude_error_vs_closed_form_rad": att_err,
            "closed_form_invariants": inv,
            "vector_n": n_vector, "vector_omega_s": t_omega, "vector_attitude_s": t_att}
