"""Batch throughput (trajectory-steps per second) at 1 and 2 threads, and the basin-map time.

    python benchmarks/batch_bench.py                  # ~1-2 minutes
    python benchmarks/batch_bench.py --basin 512      # also time a 512 x 512 basin (minutes)
    python benchmarks/batch_bench.py --json out.json

Throughput: ``polhode.batch.simulate`` with RK4 on N runs of (a) a rigid body (7 states),
(b) the fuel-ball satellite of the basin map (13 states), with the default reductions (evaluated
after every step) and with the final state only; threads 1 and 2 interleaved (A B A B ...),
median of the repeats (see ``_harness.interleaved``). Trajectory-steps = runs x RK4 steps.

Basin: :func:`polhode.maps.basin_map` with its default parameters (no zoom) at the given grid;
the time is measured, and for a grid smaller than 512 x 512 also extrapolated to 512 x 512 by
the number of runs (the per-run cost does not depend on the grid size, the centre of the window
excluded; it is labelled as an extrapolation).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _harness import interleaved, median  # noqa: E402


def throughput(repeats, n_runs, steps):
    import numba

    import polhode
    from polhode import batch

    rng = np.random.default_rng(0)
    models = {"rigid (7 states)": polhode.Spacecraft([10.0, 30.0, 20.0]),
              "fuel ball (13 states)": polhode.Spacecraft([10.0, 30.0, 20.0],
                                                          damper=polhode.FuelBall(2.0, 0.5))}
    w = rng.normal(scale=0.5, size=(n_runs, 3))
    rows = []
    for name, sc in models.items():
        for reduce in (batch.DEFAULT_REDUCE, ("final",)):
            calls = {}
            for threads in (1, 2):
                if threads > numba.config.NUMBA_NUM_THREADS:
                    continue
                calls[threads] = (lambda th=threads, sc=sc, reduce=reduce:
                                  batch.simulate(sc, w, steps * 0.01, dt=0.01, threads=th,
                                                 reduce=reduce))
            times = interleaved(calls, repeats)
            for threads, t in times.items():
                rows.append({"model": name, "reduce": "default" if len(reduce) > 1 else "final",
                             "threads": threads, "runs": n_runs, "steps": steps,
                             "median_s": median(t), "times_s": t,
                             "traj_steps_per_s": n_runs * steps / median(t)})
    return rows


def basin(n):
    from polhode.maps import basin_map

    basin_map(resolution=4, zoom=None)                      # compile / load
    t0 = time.perf_counter()
    m = basin_map(resolution=n, zoom=None)
    wall = time.perf_counter() - t0
    s = m["sense"]
    return {"grid": n, "wall_s": wall, "extrapolated_512_s": wall * (512 * 512) / (n * n),
            "extrapolated": n != 512, "plus": float((s > 0).mean()),
            "captured": float((s != 0).mean()), "params": m.params}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--runs", type=int, default=4000)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--basin", type=int, default=128, help="basin grid side (default 128)")
    p.add_argument("--json", help="write the results here")
    args = p.parse_args(argv)
    out = {"throughput": throughput(args.repeats, args.runs, args.steps),
           "basin": basin(args.basin), "load_average": os.getloadavg()}
    print(f"{'model':24s} {'reduce':8s} {'threads':>7s} {'M traj-steps/s':>15s}")
    for r in out["throughput"]:
        print(f"{r['model']:24s} {r['reduce']:8s} {r['threads']:7d} "
              f"{r['traj_steps_per_s'] / 1e6:15.2f}")
    b = out["basin"]
    label = " (extrapolated from %dx%d)" % (b["grid"], b["grid"]) if b["extrapolated"] else ""
    print(f"basin {b['grid']}x{b['grid']}: {b['wall_s']:.1f} s; 512x512: "
          f"{b['extrapolated_512_s']:.0f} s{label}; captured {100 * b['captured']:.1f}%")
    print(f"load average during the run: {out['load_average']}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
