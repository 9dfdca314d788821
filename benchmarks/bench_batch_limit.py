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
    if "jax_vmap" in finals:
        out["jax_vs_polhode_max_abs"] = float(np.max(np.abs(finals["jax_vmap"]
                                                            - finals["polhode_final"])))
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
    return out
