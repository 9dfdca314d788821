"""Experiment: numba SoA lane-vectorised batch RK4 (``polhode.integrators.batch_soa``) vs the batch
engine (``polhode.batch.simulate``) vs the C SoA OpenMP reference, 1 and 2 threads.

Problem of ``bench_batch_c`` (N torque-free rigid bodies, full 3x3 inertia tensor, 7 states,
RK4, final state only). Contenders, interleaved A B A B in one process (``_harness.interleaved``),
medians of the repeats, trajectory-steps/s = N x n_steps / median wall time:

* ``numba_soa_W{8,16,64}``: :func:`polhode.integrators.batch_soa.rk4_blocks_generic` with W lanes
per block
  (kernel call only; the (7, N) input is prepared once; the unchanged scalar
  :func:`polhode.models.equations.rhs` per lane);
* ``polhode_batch``: the public ``polhode.batch.simulate(..., reduce=("final",))``;
* ``c_soa`` (``-fno-math-errno`` build, the fastest SoA C build of ``bench_batch_c``).

The final states of every contender are compared with the SoA kernel's (bitwise expected).
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

from _harness import interleaved, machine_info, median  # noqa: E402
from bench_batch_c import BUILDS, INERTIA, SPIN, _CBatch, build  # noqa: E402

from polhode.planning import pack  # noqa: E402

LANES = (8, 16, 64)


def run(n_runs, n_steps, dt, repeats, lanes=LANES):
    import numba

    import polhode
    from polhode import batch
    from polhode._jit import call_threaded
    from polhode.integrators.batch import N_FRED, N_IRED
    from polhode.integrators.batch_soa import rk4_blocks_generic

    sc = polhode.Spacecraft(INERTIA)
    model = pack(sc)
    fpar = model.fpar
    rng = np.random.default_rng(0)
    omega0 = SPIN + rng.normal(scale=0.5, size=(n_runs, 3))
    y0 = np.zeros((n_runs, 7))
    y0[:, 0] = 1.0
    y0[:, 4:] = omega0
    y0_soa = np.ascontiguousarray(y0.T)
    outs = {w: np.empty_like(y0_soa) for w in lanes}
    fred = np.empty((y0_soa.shape[1], N_FRED))                # reductions unused (flags 0)
    ired = np.empty((y0_soa.shape[1], N_IRED), dtype=np.int64)
    threads = list(range(1, min(2, numba.config.NUMBA_NUM_THREADS) + 1))

    def soa(w, th):
        call_threaded(rk4_blocks_generic, y0_soa, fpar, model.ipar, model.tab, model.fns,
                      model.structure, dt, n_steps, dt, w, outs[w], np.array([0.0, 0.0, 1.0]),
                      2.0, 0, fred, ired, shares=th)

    def pol(th):
        return batch.simulate(sc, omega0, n_steps * dt, method="rk4", dt=dt,
                              reduce=("final",), threads=th)

    calls = {}
    lib, note = build(os.path.join(HERE, "_build"), BUILDS["c_soa_nomatherrno"])
    c = _CBatch(lib, "rk4_batch_soa", y0, n_steps, dt) if lib else None
    for th in threads:
        for w in lanes:
            calls[f"numba_soa_W{w}/{th}"] = (lambda w=w, th=th: soa(w, th))
        calls[f"polhode_batch/{th}"] = (lambda th=th: pol(th))
        if c is not None:
            calls[f"c_soa/{th}"] = (lambda th=th: c(th))
    times = interleaved(calls, repeats)
    numba.set_num_threads(threads[-1])
    res = {"n_runs": n_runs, "n_steps": n_steps, "dt": dt, "repeats": repeats, "c_build": note,
           "rates": {k: n_runs * n_steps / median(v) for k, v in times.items()},
           "medians_s": {k: median(v) for k, v in times.items()}}
    ref = outs[lanes[0]].T
    out = pol(threads[-1])
    p = np.hstack([np.asarray(out.final_q), np.asarray(out.final_omega)])
    res["max_diff_vs_polhode_batch"] = float(np.max(np.abs(p - ref)))
    res["omega_bitwise_vs_polhode_batch"] = bool(np.array_equal(p[:, 4:], ref[:, 4:]))
    for w in lanes[1:]:
        res[f"bitwise_W{w}_vs_W{lanes[0]}"] = bool(np.array_equal(outs[w].T, ref))
    if c is not None:
        res["bitwise_vs_c_soa"] = bool(np.array_equal(c.final(), ref))
    return res


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--runs", type=int, default=None)
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--repeats", type=int, default=None)
    a = p.parse_args(argv)
    r = run(a.runs or (256 if a.quick else 8192), a.steps or (100 if a.quick else 1000), 1e-3,
            a.repeats or (3 if a.quick else 5))
    info = machine_info()
    print(f"{info['cpu']}, {info['usable_cores']} cores, load {info['load_average_start']}")
    print(f"N = {r['n_runs']}, steps = {r['n_steps']}, repeats = {r['repeats']}, C: {r['c_build']}")
    for k in sorted(r["rates"]):
        print(f"  {k:22s} {r['rates'][k] / 1e6:8.1f} M traj-steps/s  ({r['medians_s'][k]:.4f} s)")
    for k, v in r.items():
        if k.startswith(("max_diff", "omega_bit", "bitwise")):
            print(f"  {k}: {v}")


if __name__ == "__main__":
    main()
