"""Batch RK4 against the machine's limit: ``../shared/bench/limit/rk4.c`` (its README), JAX.

The problem of the shared C reference: N torque-free rigid bodies, I = diag(10, 30, 20) kg m^2,
w0 = (0.05 + 1e-4 i/N, 0.02 - 1e-4 i/N, 2 pi) rad/s, q0 = 1, dt = 1e-3 s, final state only.
Contenders, interleaved A B A B in one process, medians of the repeats, trajectory-steps/s =
N x n_steps / median time, all on the same threads (2 by default):

* ``c_limit`` / ``c_limit_vary``: the shared C SoA loop, built with its Makefile (``gcc -O3
  -march=native -fopenmp``) and run as its README says (``OMP_PROC_BIND=true``), one
  repetition per call; its own CLOCK_MONOTONIC time;
* ``polhode_final`` / ``polhode_reduce`` (every default reduction) / ``polhode_vary`` (per-run
  inertia: the C reference's ``batchvary`` inertias, ``vary={"inertia": ...}``) /
  ``polhode_vary_reduce``: ``polhode.batch.simulate``, timed as whole calls;
* ``devices``: a held wheel, the fuel ball and gravity gradient through
  ``polhode.batch.simulate`` against the C SoA loops of the same equations
  (``c_reference/rk4_devices_soa.c``, the limit's loop and flags), the wheel and the fuel ball
  also with per-run wheel speeds and per-run fuel-ball J and Delta (``vary=``, against the same
  C loop, whose parameters are shared: per-run values are lanes of polhode's block, not a slower
  path), and the rigid body with the
  default reductions against the limit's loop with the same reductions folded in after each
  step (the C loop of what polhode computes there; their maximum nutation angles and flip counts
  are compared, ``max_nutation_max_abs_diff``, ``flips_equal_fraction``); their final rates agree
  (``final_omega_rel_diff``; the spin about the intermediate axis 3 amplifies round-off
  differences exponentially, so the bound loosens with the number of steps: 5e-10 after 2000,
  2e-4 after 20 000 with gravity gradient, whose torque also sees C's unnormalised q);
* ``jax_vmap``: what a JAX user writes (``vmap`` of a ``fori_loop`` of RK4 under ``jit``, CPU,
  float64), if ``jax`` is installed (``pip install jax``; optional).

Check: JAX's and polhode's final rates agree to RK4's round-off (JAX's loop does not
renormalise the quaternion, which leaves the rates untouched; ``jax_vs_polhode_max_abs``).
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

from _harness import median  # noqa: E402

LIMIT = os.path.normpath(os.path.join(HERE, "..", "..", "shared", "bench", "limit"))
INERTIA = np.array([10.0, 30.0, 20.0])


def build(build_dir):
    """Build the shared C reference with its own Makefile; ``(path, note)``."""
    makefile = os.path.join(LIMIT, "Makefile")
    if not os.path.exists(makefile):
        return None, f"skipped: {LIMIT} not found"
    if shutil.which("make") is None or shutil.which("gcc") is None:
        return None, "skipped: make or gcc not found"
    os.makedirs(build_dir, exist_ok=True)
    out = os.path.join(build_dir, "limit_rk4")
    r = subprocess.run(["make", "-s", "-f", makefile, f"OUT={out}"], capture_output=True,
                       text=True)
    if r.returncode != 0:
        return None, f"skipped: build failed: {r.stderr.strip()[:200]}"
    return out, "gcc -O3 -march=native -fopenmp (../shared/bench/limit/Makefile)"


def _c_call(binary, mode, n_runs, n_steps, threads):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_PROC_BIND="true")
    out = subprocess.run([binary, mode, str(n_runs), str(n_steps), "1"], capture_output=True,
                         text=True, env=env, check=True).stdout
    return float(re.search(r"median: ([0-9.eE+-]+) s", out).group(1))


def inputs(n_runs):
    i = np.arange(n_runs)
    w0 = np.stack([0.05 + 1e-4 * i / n_runs, 0.02 - 1e-4 * i / n_runs,
                   np.full(n_runs, 2.0 * np.pi)], axis=1)
    f = 1e-3 * i / n_runs                  # rk4.c's batchvary inertias
    moments = np.stack([INERTIA[0] * (1 + f), INERTIA[1] * (1 - f), INERTIA[2] * (1 + 0.5 * f)],
                       axis=1)
    return w0, moments


def _jax_contender(w0, n_steps, dt):
    try:
        import jax
    except ImportError:
        return None
    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp
    c1, c2, c3 = ((INERTIA[1] - INERTIA[2]) / INERTIA[0], (INERTIA[2] - INERTIA[0]) / INERTIA[1],
                  (INERTIA[0] - INERTIA[1]) / INERTIA[2])

    def f(x):
        q0, q1, q2, q3, w1, w2, w3 = x
        a, b, c = 0.5 * w1, 0.5 * w2, 0.5 * w3
        return jnp.stack([-q1 * a - q2 * b - q3 * c, q0 * a + q2 * c - q3 * b,
                          q0 * b + q3 * a - q1 * c, q0 * c + q1 * b - q2 * a,
                          c1 * w2 * w3, c2 * w3 * w1, c3 * w1 * w2])

    def step(_, x):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        return x + dt / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)

    run = jax.jit(jax.vmap(lambda x: jax.lax.fori_loop(0, n_steps, step, x)))
    x0 = np.zeros((w0.shape[0], 7))
    x0[:, 0] = 1.0
    x0[:, 4:] = w0
    x0 = jnp.asarray(x0)
    return lambda: np.asarray(run(x0).block_until_ready())


def run(n_runs, n_steps, dt, repeats, build_dir, threads=2):
    import gc

    import numba

    import polhode
    from polhode import batch

    threads = min(threads, numba.config.NUMBA_NUM_THREADS)
    sc = polhode.Spacecraft(INERTIA)
    w0, moments = inputs(n_runs)
    t_final = n_steps * dt
    binary, note = build(build_dir)
    pol = {
        "polhode_final": dict(reduce=("final",)),
        "polhode_reduce": {},
        "polhode_vary": dict(reduce=("final",), vary={"inertia": moments}),
        "polhode_vary_reduce": dict(vary={"inertia": moments}),
    }
    calls = {}
    if binary is not None:
        calls["c_limit"] = lambda: _c_call(binary, "batch", n_runs, n_steps, threads)
        calls["c_limit_vary"] = lambda: _c_call(binary, "batchvary", n_runs, n_steps, threads)
    finals = {}
    for name, kw in pol.items():
        def call(kw=kw, name=name):
            t0 = time.perf_counter()
            res = batch.simulate(sc, w0, t_final, dt=dt, threads=threads, **kw)
            finals[name] = res.final_omega
            return time.perf_counter() - t0
        calls[name] = call
    jax_run = _jax_contender(w0, n_steps, dt)
    if jax_run is not None:
        def call_jax():
            t0 = time.perf_counter()
            finals["jax_vmap"] = jax_run()[:, 4:]
            return time.perf_counter() - t0
        calls["jax_vmap"] = call_jax
    for fn in calls.values():          # warm-up: compilation, page faults
        fn()
    times = {name: [] for name in calls}
    for _ in range(repeats):
        for name, fn in calls.items():
            gc.collect()
            times[name].append(fn())
    traj_steps = n_runs * n_steps
    out = {"n_runs": n_runs, "n_steps": n_steps, "dt": dt, "threads": threads, "c_build": note,
           "contenders": {}}
    for name, ts in times.items():
        m = median(ts)
        out["contenders"][name] = {"median_s": m, "times_s": ts,
                                   "traj_steps_per_s": traj_steps / m}
    best_c = min((out["contenders"][k]["median_s"] for k in ("c_limit", "c_limit_vary")
                  if k in out["contenders"]), default=None)
    out["best_c_s"] = best_c
    out["devices"] = devices(n_runs, n_steps, dt, repeats, build_dir, threads)
    if "jax_vmap" in finals:
        out["jax_vs_polhode_max_abs"] = float(np.max(np.abs(finals["jax_vmap"]
                                                            - finals["polhode_final"])))
    return out


DEVICES_SOURCE = os.path.join(HERE, "c_reference", "rk4_devices_soa.c")
#: the shared limit's flags (its Makefile)
DEVICES_FLAGS = ["-O3", "-march=native", "-std=gnu11", "-fopenmp"]
#: model -> (C model code, C state rows)
DEVICE_MODELS = {"wheel": (0, 8), "fuel_ball": (1, 11), "gravity_gradient": (2, 8),
                 "reductions": (3, 15)}
#: the C loop's rows of the default reductions (rk4_devices_soa.c, MODEL_REDUCE)
C_T0, C_COS_SQ, C_SETTLE, C_EMAX, C_H2MAX, C_H2MIN, C_SIGN, C_FLIPS = range(7, 15)


def _device_spacecraft(name):
    import polhode

    if name == "wheel":             # a held wheel about axis 3: h = 0.5 kg m^2 x 100 rad/s
        return polhode.Spacecraft(INERTIA, wheels=[polhode.Wheel([0.0, 0.0, 1.0], 0.5, 100.0)])
    if name == "fuel_ball":
        return polhode.Spacecraft(INERTIA, damper=polhode.FuelBall(2.0, 0.8))
    if name == "reductions":
        return polhode.Spacecraft(INERTIA)
    return polhode.Spacecraft(INERTIA, torques=[polhode.GravityGradient(
        polhode.CircularOrbit(6.9e6))])


def _device_vary(name, n_runs):
    """Per-run device parameters for ``name`` (``vary=``, a spread of 1e-3 as the limit's
    ``batchvary`` inertias), or ``None``."""
    f = 1e-3 * np.arange(n_runs) / n_runs
    if name == "wheel":
        return {"wheel_speed": 100.0 * (1.0 + f)}
    if name == "fuel_ball":
        return {"damper_inertia": 2.0 * (1.0 + f), "damper_viscosity": 0.8 * (1.0 - f)}
    return None


def devices(n_runs, n_steps, dt, repeats, build_dir, threads):
    """The models with devices against the C SoA loops of the same equations
    (``c_reference/rk4_devices_soa.c``, built with the shared limit's flags): final state only,
    interleaved, medians. Returns ``{model: {...}}``, or a note when no C compiler is found."""
    import ctypes

    from _harness import build_shared

    from polhode import batch, planning
    from polhode.models import equations as E

    lib_path, note = build_shared(DEVICES_SOURCE, "rk4_devices_soa", DEVICES_FLAGS, build_dir)
    if lib_path is None:
        return {"skipped": note}
    lib = ctypes.CDLL(lib_path)
    fn = lib.rk4_devices_soa
    fn.restype = ctypes.c_double
    fn.argtypes = [ctypes.c_int, ctypes.c_long, ctypes.c_long, ctypes.c_double,
                   ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int]
    w0, _ = inputs(n_runs)
    t_final = n_steps * dt
    out = {"c_build": note}
    for name, (code, ny) in DEVICE_MODELS.items():
        sc = _device_spacecraft(name)
        if name == "wheel":
            h = 0.5 * 100.0
            par = np.array([*INERTIA, h, h])
        elif name == "fuel_ball":
            par = np.array([*INERTIA, 2.0, 0.8])
        elif name == "reductions":      # batch.simulate's defaults: the major axis, 1 degree
            par = np.array([*INERTIA, 0.0, 1.0, 0.0, np.cos(np.radians(1.0))])
        else:
            par = np.array([*INERTIA, float(planning.pack(sc).fpar[E.F_NORB]), 0.0])
        y0 = np.zeros((ny, n_runs))
        y0[0] = 1.0
        y0[4:7] = w0.T
        if name == "reductions":        # started from the state at t = 0, as polhode's
            H = INERTIA[:, None] * w0.T
            y0[C_T0] = 0.5 * (H * w0.T).sum(axis=0)
            d, h2 = H[1], (H ** 2).sum(axis=0)              # e = (0, 1, 0)
            y0[C_COS_SQ] = d * np.abs(d) / h2
            y0[C_SETTLE] = np.where(d * d >= par[6] ** 2 * h2, 0.0, np.nan)
            y0[C_H2MAX] = y0[C_H2MIN] = h2
            y0[C_SIGN] = np.sign(w0[:, 1])
        y_c = np.empty_like(y0)
        res = {}
        kw = {} if name == "reductions" else {"reduce": ("final",)}

        def c_call(code=code, y0=y0, y_c=y_c, par=par):
            y_c[:] = y0
            return fn(code, n_runs, n_steps, dt, y_c.ctypes.data, par.ctypes.data, threads)

        def p_call(sc=sc, res=res, kw=kw):
            t0 = time.perf_counter()
            res["final"] = batch.simulate(sc, w0, t_final, dt=dt, threads=threads, **kw)
            return time.perf_counter() - t0

        calls = {"c": c_call, "polhode": p_call}
        vary = _device_vary(name, n_runs)
        if vary is not None:            # per-run device parameters: lanes of the same block

            def v_call(sc=sc, kw=kw, vary=vary, res=res):
                t0 = time.perf_counter()
                res["vary"] = batch.simulate(sc, w0, t_final, dt=dt, threads=threads, vary=vary,
                                             **kw)
                return time.perf_counter() - t0
            calls["polhode_vary"] = v_call
        for f in calls.values():
            f()
        times = {k: [] for k in calls}
        for _ in range(repeats):
            for k, f in calls.items():
                times[k].append(f())
        scale = float(np.max(np.abs(w0)))
        diff = float(np.max(np.abs(res["final"].final_omega - y_c[4:7].T))) / scale
        mc, mp = median(times["c"]), median(times["polhode"])
        out[name] = {"c_median_s": mc, "polhode_median_s": mp, "c_times_s": times["c"],
                     "polhode_times_s": times["polhode"], "ratio": mc / mp,
                     "polhode_traj_steps_per_s": n_runs * n_steps / mp,
                     "c_traj_steps_per_s": n_runs * n_steps / mc,
                     "final_omega_rel_diff": diff}
        if vary is not None:
            mv = median(times["polhode_vary"])
            # run 0 has the shared values (f = 0): the same kernel gives it the same bits
            same = np.array_equal(res["vary"].final_state[0], res["final"].final_state[0])
            out[name].update({"vary": sorted(vary), "polhode_vary_times_s": times["polhode_vary"],
                              "polhode_vary_median_s": mv, "vary_ratio": mc / mv,
                              "polhode_vary_traj_steps_per_s": n_runs * n_steps / mv,
                              "vary_run0_equals_shared": bool(same)})
        if name == "reductions":        # the same statistics, to the runs' round-off
            c2 = y_c[C_COS_SQ]
            nut = np.arccos(np.clip(np.sign(c2) * np.sqrt(np.abs(c2)), -1.0, 1.0))
            out[name]["max_nutation_max_abs_diff"] = float(np.max(np.abs(
                nut - res["final"].max_nutation)))
            out[name]["flips_equal_fraction"] = float(np.mean(y_c[C_FLIPS]
                                                              == res["final"].flips))
    return out


TARGET = 0.8        # polhode at >= 0.8 x the C reference's speed (issue #19)


def rows(r):
    c = r["contenders"]
    best = r["best_c_s"]
    label = (f"batch RK4, rigid body, {r['n_runs']} runs x {r['n_steps']} steps, "
             f"{r['threads']} threads")
    out = []
    for name, what in (("polhode_final", "final state"), ("polhode_reduce", "default reductions"),
                       ("polhode_vary", "per-run inertia, final state"),
                       ("polhode_vary_reduce", "per-run inertia, default reductions"),
                       ("jax_vmap", "JAX vmap + jit + fori_loop, float64")):
        if name not in c:
            continue
        rate = c[name]["traj_steps_per_s"]
        if best is None:
            out.append([f"{label}: {what}", f"{rate:.3g} traj-steps/s", r["c_build"], "-",
                        "-", "-"])
            continue
        ratio = best / c[name]["median_s"]
        target = name.startswith("polhode")
        out.append([f"{label}: {what}", f"{rate:.3g} traj-steps/s",
                    f"C limit (shared/bench/limit): {r['n_runs'] * r['n_steps'] / best:.3g}",
                    f"{ratio:.2f} x C", f">= {TARGET} x C" if target else "-",
                    ("yes" if ratio >= TARGET else "**no**") if target else "-"])
    dev = r.get("devices", {})
    for name in DEVICE_MODELS:
        if name not in dev:
            continue
        d = dev[name]
        out.append([f"batch RK4, {name.replace('_', ' ')}, {r['n_runs']} runs x {r['n_steps']} "
                    f"steps, {r['threads']} threads: "
                    f"{'default reductions' if name == 'reductions' else 'final state'}",
                    f"{d['polhode_traj_steps_per_s']:.3g} traj-steps/s",
                    f"C SoA loop of the same equations"
                    f"{' and reductions' if name == 'reductions' else ''} "
                    f"(c_reference/rk4_devices_soa.c): {d['c_traj_steps_per_s']:.3g}; final rates "
                    f"agree to {d['final_omega_rel_diff']:.0e}" + (
                        f", max nutation to {d['max_nutation_max_abs_diff']:.0e} rad, flips in "
                        f"{100 * d['flips_equal_fraction']:.0f} % of the runs"
                        if name == "reductions" else ""),
                    f"{d['ratio']:.2f} x C", f">= {TARGET} x C",
                    "yes" if d["ratio"] >= TARGET else "**no**"])
        if "vary_ratio" in d:
            out.append([f"batch RK4, {name.replace('_', ' ')}, {r['n_runs']} runs x "
                        f"{r['n_steps']} steps, {r['threads']} threads: per-run "
                        f"{', '.join(d['vary'])}, final state",
                        f"{d['polhode_vary_traj_steps_per_s']:.3g} traj-steps/s",
                        "the same C SoA loop (its parameters shared): "
                        f"{d['c_traj_steps_per_s']:.3g}",
                        f"{d['vary_ratio']:.2f} x C", f">= {TARGET} x C",
                        "yes" if d["vary_ratio"] >= TARGET else "**no**"])
    return out
