"""Batch throughput: ``polhode.batch.simulate`` (RK4, final state only) vs plain C RK4 with
OpenMP, N torque-free rigid bodies, on 1 and 2 threads.

Problem: the rigid body of ``bench_rk4_c`` (full 3x3 inertia tensor, quaternion, 7 states),
N runs with different initial rates (seeded normal draws, 0.5 rad/s scale, plus the 60 rpm spin
of ``bench_rk4_c``), ``n_steps`` RK4 steps of ``dt``, only the final states kept. The C code
(``c_reference/rk4_batch_omp.c``) is compiled here and called through ctypes:

* ``c_soa``: structure of arrays y[7][N], blocks of 64 trajectories per OpenMP iteration, each
  RK stage a ``#pragma omp simd`` loop over the trajectories of the block (vectorised across
  trajectories); built ``cc -O3 -march=native -fopenmp -ffp-contract=off``;
* ``c_soa_nomatherrno``: the same plus ``-fno-math-errno`` (only effect: ``sqrt`` need not set
  ``errno``, so gcc can vectorise the quaternion renormalisation loop too; results unchanged);
* ``c_soa_512``: the same plus ``-mprefer-vector-width=512`` (gcc uses 256-bit vectors by
  default even on AVX-512 machines; on a CPU without AVX-512 this is the 256-bit build again);
* ``c_aos``: array of structures y[N][7], one trajectory per OpenMP iteration (what a numba
  ``prange`` over runs does), the scalar loop of ``rk4_rigid.c``; ``c_aos_novec``: the same
  built with ``-fno-tree-vectorize`` (the faster build of ``bench_rk4_c`` for one trajectory).

``-ffp-contract=off`` (no FMA, as numba without fastmath): every contender performs the same IEEE
operations, so the final states must agree **bit for bit** with polhode's (checked, and the max
difference reported; measured: body rates bit for bit, quaternions within 1 ulp, polhode's
reported ``final_q`` being a rounding away from its integrator state for some runs). The target
is judged against the fastest SoA build at the largest thread count. Trajectory-steps/s =
N x n_steps / median wall time; all contenders timed from Python around the whole call,
interleaved A B A B (``_harness.interleaved``); polhode's time includes its input validation
and result assembly (the public API), the C time includes ctypes call overhead only.
"""
from __future__ import annotations

import argparse
import ctypes
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

from _harness import build_shared, interleaved, machine_info, median, print_table, spread  # noqa: E402

C_SOURCE = os.path.join(HERE, "c_reference", "rk4_batch_omp.c")
BASE_FLAGS = ["-O3", "-march=native", "-fopenmp", "-ffp-contract=off"]
BUILDS = {"c_soa": BASE_FLAGS, "c_soa_nomatherrno": BASE_FLAGS + ["-fno-math-errno"],
          "c_soa_512": BASE_FLAGS + ["-fno-math-errno", "-mprefer-vector-width=512"],
          "c_novec": BASE_FLAGS + ["-fno-tree-vectorize"]}
#: which build each C contender uses
CONTENDERS = {"c_soa": ("c_soa", "rk4_batch_soa"),
              "c_soa_nomatherrno": ("c_soa_nomatherrno", "rk4_batch_soa"),
              "c_soa_512": ("c_soa_512", "rk4_batch_soa"),
              "c_aos": ("c_soa", "rk4_batch_aos"),
              "c_aos_novec": ("c_novec", "rk4_batch_aos")}
SOA = ("c_soa", "c_soa_nomatherrno", "c_soa_512")
AOS = ("c_aos", "c_aos_novec")

INERTIA = np.array([[15.0, 1.0, -0.5],
                    [1.0, 30.0, 2.0],
                    [-0.5, 2.0, 20.0]])
SPIN = np.array([0.2, 0.1, 2.0 * np.pi])
TARGET = 1.5      # polhode batch time <= 1.5 x the SoA C OpenMP time


def build(build_dir, flags):
    """Compile the C reference with ``flags``; return (.so path, command) or (None, why not)."""
    lib, note = build_shared(C_SOURCE, "rk4_batch_omp", flags, build_dir,
                             fail_hint=' (OpenMP missing?)')
    return lib, (note + '') if lib else note


def _ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


class _CBatch:
    """One C entry point on one layout; inputs copied before each call (not timed apart: a
    copy of 7 N doubles, negligible against N x n_steps RK4 steps)."""

    def __init__(self, lib_path, symbol, y0, n_steps, dt):
        P = ctypes.POINTER(ctypes.c_double)
        fn = getattr(ctypes.CDLL(lib_path), symbol)
        fn.restype = None
        fn.argtypes = [P, ctypes.c_long, ctypes.c_long, ctypes.c_double, P, P, ctypes.c_int, P]
        self.fn, self.n_steps, self.dt = fn, n_steps, dt
        self.soa = symbol.endswith("soa")
        self.y0 = np.ascontiguousarray(y0.T if self.soa else y0)      # (7, N) or (N, 7)
        self.y = self.y0.copy()
        self.I = np.ascontiguousarray(INERTIA.ravel())
        self.Ai = np.ascontiguousarray(np.linalg.inv(INERTIA).ravel())
        self.loop = ctypes.c_double()
        self.n = y0.shape[0]

    def __call__(self, threads):
        np.copyto(self.y, self.y0)
        self.fn(_ptr(self.y), self.n, self.n_steps, self.dt, _ptr(self.I), _ptr(self.Ai),
                threads, ctypes.byref(self.loop))

    def final(self):
        """(N, 7) final states [q0..q3, w1..w3]."""
        return self.y.T if self.soa else self.y


def run(n_runs, n_steps, dt, repeats, build_dir):
    """Time N x n_steps RK4 trajectory-steps in polhode's batch engine and in C, threads 1, 2."""
    import numba

    import polhode
    from polhode import batch

    sc = polhode.Spacecraft(INERTIA)
    rng = np.random.default_rng(0)
    omega0 = SPIN + rng.normal(scale=0.5, size=(n_runs, 3))
    y0 = np.zeros((n_runs, 7))
    y0[:, 0] = 1.0
    y0[:, 4:] = omega0
    t_final = n_steps * dt
    max_threads = min(2, numba.config.NUMBA_NUM_THREADS, os.cpu_count() or 1)
    thread_counts = list(range(1, max_threads + 1))
    res = {"problem": "N torque-free rigid bodies, full 3x3 inertia tensor, quaternion, 7 states, "
                      "RK4, final state only",
           "inertia_kg_m2": INERTIA.tolist(), "n_runs": n_runs, "n_steps": n_steps, "dt_s": dt,
           "t_final_s": t_final, "repeats": repeats, "threads": thread_counts,
           "traj_steps": n_runs * n_steps,
           "timing": "whole call from Python (perf_counter), interleaved A B A B; medians",
           "c_builds": {}, "contenders": {}}

    def polhode_call(threads):
        return batch.simulate(sc, omega0, t_final, method="rk4", dt=dt, reduce=("final",),
                              threads=threads)

    calls = {}
    for th in thread_counts:
        calls[f"polhode_batch/{th}"] = (lambda th=th: polhode_call(th))
    c_runs = {}
    libs = {}
    for name, flags in BUILDS.items():
        libs[name] = build(build_dir, flags)
        res["c_builds"][name] = libs[name][1]
    for name, (bname, symbol) in CONTENDERS.items():
        lib_path = libs[bname][0]
        if lib_path is not None:
            c_runs[name] = _CBatch(lib_path, symbol, y0, n_steps, dt)
            for th in thread_counts:
                calls[f"{name}/{th}"] = (lambda c=c_runs[name], th=th: c(th))
    times = interleaved(calls, repeats)
    for key, ts in times.items():
        name, th = key.split("/")
        entry = res["contenders"].setdefault(name, {})
        entry[th] = {"median_s": median(ts), "min_max_s": spread(ts), "times_s": ts,
                     "traj_steps_per_s": n_runs * n_steps / median(ts)}
    for entry in res["contenders"].values():
        if "1" in entry and "2" in entry:
            entry["speedup_1_to_2"] = entry["1"]["median_s"] / entry["2"]["median_s"]

    # agreement of the final states (the C arrays hold the last timed call)
    out = polhode_call(thread_counts[-1])
    p_final = np.hstack([np.asarray(out.final_q), np.asarray(out.final_omega)])
    res["roundoff_bound"] = n_steps * np.finfo(float).eps * float(np.max(np.abs(y0)))
    res["agree"] = True
    for name, c in c_runs.items():
        diff = float(np.max(np.abs(p_final - c.final())))
        res["contenders"][name]["final_state_max_abs_diff"] = diff
        res["contenders"][name]["bitwise_equal"] = bool(np.array_equal(p_final, c.final()))
        res["contenders"][name]["omega_bitwise_equal"] = bool(
            np.array_equal(p_final[:, 4:], c.final()[:, 4:]))
        res["contenders"][name]["agree"] = bool(diff <= res["roundoff_bound"])
        res["agree"] = res["agree"] and res["contenders"][name]["agree"]
    soa = [k for k in SOA if k in c_runs]
    aos = [k for k in AOS if k in c_runs]
    if soa:
        th = str(thread_counts[-1])
        best = min(soa, key=lambda k: res["contenders"][k][th]["median_s"])
        res["fastest_soa"] = best
        pol = res["contenders"]["polhode_batch"]
        res["ratio_polhode_over_soa"] = {t: pol[t]["median_s"]
                                         / res["contenders"][best][t]["median_s"]
                                         for t in map(str, thread_counts)}
        if aos:
            best_aos = min(aos, key=lambda k: res["contenders"][k][th]["median_s"])
            res["fastest_aos"] = best_aos
            res["ratio_aos_over_soa"] = {t: res["contenders"][best_aos][t]["median_s"]
                                         / res["contenders"][best][t]["median_s"]
                                         for t in map(str, thread_counts)}
            res["ratio_polhode_over_aos"] = {t: pol[t]["median_s"]
                                             / res["contenders"][best_aos][t]["median_s"]
                                             for t in map(str, thread_counts)}
        res["target_met"] = bool(res["ratio_polhode_over_soa"][th] <= TARGET)
    res["target"] = f"polhode batch time <= {TARGET} x the SoA C OpenMP time (most threads)"
    if soa:
        res["scaling_n"] = scaling_with_n(sc, n_steps, dt, repeats, thread_counts[-1],
                                          c_lib=libs[CONTENDERS[res["fastest_soa"]][0]][0],
                                          c_symbol=CONTENDERS[res["fastest_soa"]][1],
                                          sizes=SCALING_SIZES if n_runs >= 4096 else (64, n_runs))
    return res


#: Batch sizes of the scaling measurement (full runs).
SCALING_SIZES = (256, 1024, 4096, 16384, 65536)


def scaling_with_n(sc, n_steps, dt, repeats, threads, c_lib, c_symbol, sizes):
    """Throughput against the number of runs N at fixed ``n_steps``, polhode's batch engine and
    the fastest SoA C build, ``threads`` threads, interleaved per N; medians."""
    from polhode import batch

    out = {"threads": threads, "n_steps": n_steps, "sizes": list(sizes), "polhode": [],
           "c": [], "ratio": []}
    rng = np.random.default_rng(1)
    for n in sizes:
        omega0 = SPIN + rng.normal(scale=0.5, size=(n, 3))
        y0 = np.zeros((n, 7))
        y0[:, 0] = 1.0
        y0[:, 4:] = omega0
        c = _CBatch(c_lib, c_symbol, y0, n_steps, dt)
        calls = {"polhode": lambda omega0=omega0: batch.simulate(
                     sc, omega0, n_steps * dt, method="rk4", dt=dt, reduce=("final",),
                     threads=threads),
                 "c": lambda c=c: c(threads)}
        ts = interleaved(calls, max(3, repeats // 2))
        for k in ("polhode", "c"):
            out[k].append(n * n_steps / median(ts[k]))
        out["ratio"].append(median(ts["polhode"]) / median(ts["c"]))
    return out


def _rate(x):
    return f"{x / 1e6:.1f} M traj-steps/s"


def _tag(v):
    """How exactly a C contender's final states equal polhode's, for the table."""
    if v["bitwise_equal"]:
        return " (bitwise)"
    return " (w bitwise)" if v["omega_bitwise_equal"] else ""


def rows(r):
    """Table rows [benchmark, polhode, reference, ratio, target, met]."""
    head = f"batch RK4, {r['n_runs']} rigid bodies x {r['n_steps']} steps, final state"
    pol = r["contenders"]["polhode_batch"]
    if "fastest_soa" not in r:
        notes = "; ".join(r["c_builds"].values())
        return [[head, " / ".join(_rate(pol[str(t)]["traj_steps_per_s"]) for t in r["threads"]),
                 notes, "-", f"<= {TARGET} x SoA C", "skipped"]]
    best = r["fastest_soa"]
    out = []
    for t in map(str, r["threads"]):
        soa = r["contenders"][best][t]
        ratio = r["ratio_polhode_over_soa"][t]
        last = t == str(r["threads"][-1])
        out.append([f"{head}, {t} thread{'s' if t != '1' else ''}",
                    _rate(pol[t]["traj_steps_per_s"]),
                    f"C SoA OpenMP ({best}): {_rate(soa['traj_steps_per_s'])}",
                    f"{ratio:.2f} x the SoA C time", f"<= {TARGET} x SoA C" if last else "-",
                    ("yes" if r["target_met"] else "**no**") if last else "-"])
    if "fastest_aos" in r:
        aos = r["contenders"][r["fastest_aos"]]
        out.append([f"naive C AoS OpenMP ({r['fastest_aos']}, one trajectory per iteration), "
                    "threads " + " / ".join(map(str, r["threads"])),
                    " / ".join(f"{r['ratio_polhode_over_aos'][t]:.2f} x" for t in
                               map(str, r["threads"])) + " (polhode / AoS time)",
                    " / ".join(_rate(aos[t]["traj_steps_per_s"]) for t in map(str, r["threads"])),
                    "AoS / SoA: " + " / ".join(f"{r['ratio_aos_over_soa'][t]:.1f} x" for t in
                                               map(str, r["threads"])), "-", "-"])
    if len(r["threads"]) > 1:
        sp = ", ".join(f"{k}: {v['speedup_1_to_2']:.2f} x" for k, v in r["contenders"].items()
                       if "speedup_1_to_2" in v)
        out.append(["1 -> 2 thread speed-up", sp, "2 cores (shared machine)", "-", "-", "-"])
    if "scaling_n" in r:
        sn = r["scaling_n"]
        out.append([f"scaling with N ({sn['threads']} threads, {sn['n_steps']} steps), "
                    "N = " + " / ".join(str(n) for n in sn["sizes"]),
                    " / ".join(f"{x / 1e6:.0f}" for x in sn["polhode"]) + " M traj-steps/s",
                    "C SoA: " + " / ".join(f"{x / 1e6:.0f}" for x in sn["c"]) + " M",
                    " / ".join(f"{x:.2f}" for x in sn["ratio"]) + " x the C time", "-", "-"])
    diffs = ", ".join(f"{k}: {v['final_state_max_abs_diff']:.1e}{_tag(v)}"
                      for k, v in r["contenders"].items() if "final_state_max_abs_diff" in v)
    out.append(["final states, polhode vs C (max abs diff)", diffs,
                f"round-off bound {r['roundoff_bound']:.1e}", "-", "agree",
                "yes" if r["agree"] else "**no**"])
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="tiny problem: checks that it runs")
    p.add_argument("--runs", type=int, default=None)
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--dt", type=float, default=1e-3)
    p.add_argument("--repeats", type=int, default=None)
    p.add_argument("--json", default=None)
    a = p.parse_args(argv)
    n_runs = a.runs or (256 if a.quick else 8192)
    steps = a.steps or (100 if a.quick else 2000)
    repeats = a.repeats or (3 if a.quick else 7)
    r = run(n_runs, steps, a.dt, repeats, os.path.join(HERE, "_build"))
    info = machine_info()
    print(f"{info['cpu']}, {info['usable_cores']} usable cores, load {info['load_average_start']}")
    print_table(rows(r))
    if a.json:
        import json
        with open(a.json, "w") as f:
            json.dump({"machine": info, "batch_c": r}, f, indent=1)


if __name__ == "__main__":
    main()
