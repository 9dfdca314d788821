"""polhode benchmarks: one command, one table, ratios measured in the same run.

Usage::

    python benchmarks/run.py                 # full run (minutes); writes results/latest.json
    python benchmarks/run.py --quick --json /tmp/b.json     # seconds: checks that it all runs
    python benchmarks/run.py --only rk4,dop853 --repeats 9
    python benchmarks/run.py --update-docs   # also paste the table into the docs

Sections (see each ``bench_*.py`` module docstring for what is timed and how):

1. ``rk4``    fixed-step RK4, 7-state rigid body: polhode kernel vs a plain C loop (ctypes);
2. ``dop853`` tumbling rigid body: polhode DOP853 and RK4 vs ``scipy.integrate.solve_ivp``
   (DOP853, Python right-hand side) at equal achieved error against the closed form;
3. ``jit``    cold (empty ``NUMBA_CACHE_DIR``) and cached start-up of ``import polhode;
   polhode.simulate(...)`` and of the ``polhode simulate`` command;
4. ``models`` dual-spin + fuel ball, three wheels + gravity gradient, a pendulum damper:
   polhode DOP853 vs solve_ivp at equal accuracy;
5. ``free``   closed-form torque-free motion vs DOP853 over 10^5 periods;
6. ``batch_c`` the batch engine vs plain C RK4 batched with OpenMP (SoA and AoS layouts);
7. ``basilisk`` the same RK4 scenarios in Basilisk (optional dependency ``bsk``);
8. ``orbits`` the (e, K) pitch-libration chart vs scipy shooting, and Kepler's equation in the
   kernels (elliptic vs circular gravity gradient).

Every comparison runs its contenders interleaved (A B A B ...) and reports medians of the
repeats; on a shared, noisy machine read the ratios, not the absolute times.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

try:   # polhode's commanded-torque callables use numba's first-class functions
    from numba.core.errors import NumbaExperimentalFeatureWarning
    warnings.filterwarnings("ignore", category=NumbaExperimentalFeatureWarning)
except ImportError:   # pragma: no cover
    pass

import _harness  # noqa: E402

SECTIONS = ("rk4", "dop853", "jit", "models", "free", "batch_c", "batch_limit", "batch_dop853",
            "basilisk", "orbits")

FULL = {"rk4": {"n_steps": 10**6, "dt": 1e-4},
        "dop853": {"t_final": 300.0, "sample_dt": 1.0},
        "models": {"dual_spin_fuel_ball": (200.0, 0.5),
                   "three_wheels_gravity_gradient": (5800.0, 10.0),
                   "pendulum_damper": (400.0, 5.0),
                   "spring_mass_damper": (400.0, 5.0)},
        "jit": {"cold": 5, "cached": 5},
        "free": {"periods": 10**5, "n_times": 1000},
        "batch_c": {"n_runs": 8192, "n_steps": 2000, "dt": 1e-3},
        "batch_limit": {"n_runs": 4096, "n_steps": 20000, "dt": 1e-3},
        "batch_dop853": {"n_runs": 1024, "t_final": 300.0, "n_scipy": 8},
        "basilisk": {"n_steps": 100000},
        "orbits": {"n_e": 200, "n_K": 200, "n_scipy": 20},
        "repeats": 7}
QUICK = {"rk4": {"n_steps": 5000, "dt": 1e-3},
         "dop853": {"t_final": 5.0, "sample_dt": 0.5},
         "models": {"dual_spin_fuel_ball": (5.0, 0.5),
                    "three_wheels_gravity_gradient": (200.0, 10.0),
                    "pendulum_damper": (20.0, 5.0),
                    "spring_mass_damper": (20.0, 5.0)},
         "jit": {"cold": 0, "cached": 0},
         "free": {"periods": 100, "n_times": 100},
         "batch_c": {"n_runs": 256, "n_steps": 100, "dt": 1e-3},
         "batch_limit": {"n_runs": 256, "n_steps": 200, "dt": 1e-3},
         "batch_dop853": {"n_runs": 128, "t_final": 10.0, "n_scipy": 2},
         "basilisk": {"n_steps": 1000},
         "orbits": {"n_e": 20, "n_K": 20, "n_scipy": 2},
         "repeats": 3}


def _t(s):
    """A duration for the table."""
    if s is None:
        return "-"
    if s >= 1.0:
        return f"{s:.2f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.1f} ms"
    return f"{s * 1e6:.0f} us"


def _speed(ratio):
    """``ratio`` = reference time / polhode time, in words."""
    if ratio >= 10.0:
        return f"{ratio:.0f} x faster"
    if ratio >= 1.0:
        return f"{ratio:.1f} x faster"
    return f"{1.0 / ratio:.1f} x slower"


def _yn(ok):
    return "yes" if ok else "**no**"


def rows_rk4(r):
    rows = []
    k, s = r["polhode_kernel"], r["polhode_simulate"]
    n = r["n_steps"]
    head = f"RK4 kernel, rigid body 7 states, {n:.0e} steps"
    pol = f"{_t(k['median_s'])} ({k['steps_per_s'] / 1e6:.2f} M steps/s)"
    if "fastest_c" not in r:
        notes = "; ".join(r["c_builds"].values())
        return [[head, pol, notes, "-", "<= 2 x C", "skipped"]]
    ratio = r["ratio_polhode_over_c"]
    c_cells = []
    for name in ("c_reference", "c_reference_novec"):
        if name in r:
            c = r[name]
            c_cells.append(f"{r['c_builds'][name].replace(' -shared -fPIC', '')}: "
                           f"{_t(c['median_s'])} ({c['steps_per_s'] / 1e6:.2f} M steps/s)")
    rows.append([head, pol, "; ".join(c_cells), f"{ratio:.2f} x the faster C", "<= 2 x C",
                 _yn(ratio <= 2.0)])
    if "polhode_kernel_principal" in r and "fastest_c_principal" in r:
        kp, cp = r["polhode_kernel_principal"], r[r["fastest_c_principal"]]
        rows.append(["RK4 kernel, same body in principal axes (diagonal tensor)",
                     f"{_t(kp['median_s'])} ({kp['steps_per_s'] / 1e6:.2f} M steps/s)",
                     f"C principal axes: {_t(cp['median_s'])} "
                     f"({cp['steps_per_s'] / 1e6:.2f} M steps/s)",
                     f"{r['ratio_principal_over_c_principal']:.2f} x", "<= 2 x C",
                     _yn(r["ratio_principal_over_c_principal"] <= 2.0)])
        if "fastest_c_axes" in r:
            ka, ca = r["polhode_kernel_axes"], r[r["fastest_c_axes"]]
            rows.append(["RK4 rigid-body kernel (principal axes, per-axis Euler equations)",
                         f"{_t(ka['median_s'])} ({ka['steps_per_s'] / 1e6:.2f} M steps/s)",
                         f"C per-axis form: {_t(ca['median_s'])} "
                         f"({ca['steps_per_s'] / 1e6:.2f} M steps/s)",
                         f"{r['ratio_axes_over_c_axes']:.2f} x", "<= 2 x C",
                         _yn(r["ratio_axes_over_c_axes"] <= 2.0)])
            rows.append(["RK4 via polhode.simulate (public API: the rigid-body kernel, results "
                         "in B)", f"{_t(s['median_s'])} ({s['steps_per_s'] / 1e6:.2f} M steps/s)",
                         "faster C per-axis form", f"{r['ratio_simulate_over_c_axes']:.2f} x",
                         "<= 2 x C", _yn(r["ratio_simulate_over_c_axes"] <= 2.0)])
        else:
            rows.append(["RK4 via polhode.simulate (public API: principal axes, results in B)",
                         f"{_t(s['median_s'])} ({s['steps_per_s'] / 1e6:.2f} M steps/s)",
                         "faster C principal axes",
                         f"{r['ratio_simulate_over_c_principal']:.2f} x", "-", "-"])
    else:
        rows.append(["RK4 via polhode.simulate (public API), same run", _t(s["median_s"]),
                     "faster C", f"{r['ratio_simulate_over_c']:.2f} x", "-", "-"])
    if "polhode_machine_code" in r:
        mc = r["polhode_machine_code"]
        rows.append(["diagnostic: same RK4 kernel, numba dispatch bypassed (entry point)",
                     f"{_t(mc['median_s'])} ({mc['steps_per_s'] / 1e6:.2f} M steps/s)",
                     "faster C", f"{r['ratio_machine_code_over_c']:.2f} x", "-", "-"])
    one = [k["one_step_call_s"], s["one_step_call_s"]]
    label = "RK4 fixed cost of one call (1 step): kernel / simulate"
    if "polhode_machine_code" in r:
        one.append(r["polhode_machine_code"]["one_step_call_s"])
        label += " / entry point"
    rows.append([label, " / ".join(_t(x) for x in one),
                 f"C via ctypes: {_t(r[r['fastest_c']]['one_step_call_s'])}", "-", "-", "-"])
    if "principal_axes_max_abs_diff" in r:
        rows.append(["RK4 final state, simulate (rigid-body kernel) vs kernel (body axes)",
                     f"{r['principal_axes_max_abs_diff']:.1e}",
                     f"round-off bound {r['roundoff_bound']:.1e}", "-", "~ round-off",
                     _yn(r["principal_axes_agree"])])
    for name in ("c_reference", "c_reference_novec", "c_reference_principal",
                 "c_reference_novec_principal", "c_reference_axes", "c_reference_novec_axes"):
        if name in r:
            c = r[name]
            rows.append([f"RK4 final state, polhode vs {name}: max abs difference",
                         f"{c['final_state_max_abs_diff']:.1e}"
                         + (" (bit for bit equal)" if c["bitwise_equal"] else ""),
                         f"round-off bound n eps max abs y0 = {r['roundoff_bound']:.1e}", "-",
                         "~ round-off", _yn(c["agree"])])
    return rows


def rows_dop853(r):
    p, s, k = r["polhode_dop853"], r["scipy_dop853"], r["polhode_rk4"]
    sp = r["speedup_dop853"]
    sk = r["speedup_rk4_equal_error"]
    head = f"tumbling rigid body, {r['t_final_s']:g} s"
    scipy_cell = (f"solve_ivp DOP853: {_t(s['median_s'])}, err {s['error']['error']:.1e}, "
                  f"{s['rhs_evaluations']} f-evals")
    rows = [[f"DOP853 rtol {r['rtol']:g}, {head}",
             f"{_t(p['median_s'])}, err {p['error']['error']:.1e}, "
             f"{p['rhs_evaluations']} f-evals",
             scipy_cell, _speed(sp), ">= 50 x", _yn(sp >= 50.0)]]
    if "speedup_dop853_machine_code" in r:
        rows.append(["diagnostic: same DOP853 kernel, numba dispatch bypassed",
                     _t(r["polhode_dop853_machine_code"]["median_s"]), "same solve_ivp",
                     _speed(r["speedup_dop853_machine_code"]), "-", "-"])
    rows.append([f"RK4 dt {k['dt_s']:.2e} s at scipy's error, {head}",
                 f"{_t(k['median_s'])}, err {k['error']:.1e}, {k['steps']} steps",
                 f"solve_ivp DOP853: {_t(s['median_s'])}, err {s['error']['error']:.1e}",
                 _speed(sk), ">= 50 x", _yn(sk >= 50.0)])
    if "speedup_rk4_machine_code" in r:
        rows.append(["diagnostic: same RK4 kernel, numba dispatch bypassed",
                     _t(r["polhode_rk4_machine_code"]["median_s"]), "same solve_ivp",
                     _speed(r["speedup_rk4_machine_code"]), "-", "-"])
    rows.append(["reference (closed form) cross-checks",
                 ", ".join(f"{k_}: {v:.1e}" for k_, v in r["reference_cross_checks"].items()),
                 "must be << the errors above", "-", "< 5 % of them", _yn(r["reference_ok"])])
    return rows


def rows_models(res):
    rows = []
    for r in res.values():
        p, s = r["polhode_dop853"], r["scipy_dop853"]
        rows.append([f"{r['model']} ({r['states']} states), DOP853 rtol {r['rtol']:g}, "
                     f"{r['t_final_s']:g} s",
                     f"{_t(p['median_s'])}, err {p['error']['error']:.1e}, "
                     f"{p['rhs_evaluations']} f-evals",
                     f"solve_ivp DOP853: {_t(s['median_s'])}, err {s['error']['error']:.1e}, "
                     f"{s['rhs_evaluations']} f-evals",
                     _speed(r["speedup"]), ">= 50 x", _yn(r["speedup"] >= 50.0)])
        if "speedup_machine_code" in r:
            rows.append([f"diagnostic: {r['model']}, DOP853 kernel, numba dispatch bypassed",
                         _t(r["polhode_dop853_machine_code"]["median_s"]), "same solve_ivp",
                         _speed(r["speedup_machine_code"]), "-", "-"])
        rows.append([f"{r['model']}: polhode vs Python RHS at rtol 1e-13",
                     f"{r['rhs_agreement']:.1e}", "must be << the errors above", "-",
                     "agree; equal accuracy",
                     _yn(r["agree"] and r["equal_accuracy"])])
    return rows


def rows_jit(r):
    rows = []
    targets = r["targets"]
    for key, label in (("api", "import polhode + simulate (dop853, rk4)"),
                       ("cli", "CLI `polhode simulate --t-final 10 --no-plots`")):
        if key not in r:
            if key == "cli":
                rows.append([f"JIT: {label}", r["cli_note"], "-", "-", "-", "skipped"])
            continue
        m = r[key]
        if "cold_process" in m:
            inner = m.get("cold_inner")
            detail = (f" (import {_t(inner['import_s'])}, dop853 {_t(inner['first_dop853_s'])}, "
                      f"rk4 {_t(inner['first_rk4_s'])})") if inner else ""
            cold = m["cold_process"]["median_s"]
            rows.append([f"JIT cold (empty cache): {label}", _t(cold) + detail, "-", "-",
                         f"< {targets['cold_s']:g} s", _yn(cold < targets["cold_s"])])
            inner = m.get("cached_inner")
            detail = (f" (import {_t(inner['import_s'])}, dop853 {_t(inner['first_dop853_s'])}, "
                      f"rk4 {_t(inner['first_rk4_s'])})") if inner else ""
            cached = m["cached_process"]["median_s"]
            rows.append([f"JIT cached: {label}", _t(cached) + detail, "-", "-",
                         f"< {targets['cached_s']:g} s", _yn(cached < targets["cached_s"])])
        else:
            w = m["default_cache_process"]["median_s"]
            rows.append([f"start-up, existing cache: {label}", _t(w), "-", "-",
                         f"< {targets['cached_s']:g} s", "(quick)"])
    return rows


def rows_free(r):
    c, d = r["closed_form"], r["dop853"]
    head = f"{r['n_times']} times over {r['periods']:.0e} periods ({r['t_final_s']:.3g} s)"
    return [
        [f"closed-form torque-free motion (rates + attitude), {head}", _t(c["median_s"]),
         f"polhode DOP853 rtol 1e-12: {_t(d['median_s'])}", _speed(r["speedup"]), ">= 100 x",
         _yn(r["speedup"] >= 100.0)],
        ["DOP853 error against the closed form over that span",
         f"rates {r['dop853_rate_error_vs_closed_form']:.1e} (rel), attitude "
         f"{r['dop853_attitude_error_vs_closed_form_rad']:.1e} rad",
         "closed form: energy {energy_rel:.0e}, H_N {H_N_rel:.0e} (rel) over the span".format(
             **r["closed_form_invariants"]), "-", "closed form more accurate", "-"],
        [f"closed form, vectorised at {r['vector_n']:.0e} times",
         f"rates alone {_t(r['vector_omega_s'])}; rates + attitude {_t(r['vector_attitude_s'])}",
         "-", "-", "well under 1 s", _yn(r["vector_attitude_s"] < 1.0)],
    ]


def table(results, quick=False):
    rows = []
    for key, fn in (("rk4", rows_rk4), ("dop853", rows_dop853), ("jit", rows_jit),
                    ("models", rows_models), ("free", rows_free),
                    ("batch_c", lambda r: __import__("bench_batch_c").rows(r)),
                    ("batch_limit", lambda r: __import__("bench_batch_limit").rows(r)),
                    ("batch_dop853", lambda r: __import__("bench_batch_dop853").rows(r)),
                    ("basilisk", lambda r: __import__("bench_basilisk").rows(r)),
                    ("orbits", lambda r: __import__("bench_orbits").rows(r))):
        if key in results:
            rows.extend(fn(results[key]))
    head = ["benchmark", "polhode", "reference", "ratio", "target", "met"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for row in rows:
        if quick and row[-1] in ("yes", "**no**") and row[3] != "-":
            row = row[:-1] + ["(quick)"]        # tiny sizes: speed targets not judged
        lines.append("| " + " | ".join(str(c).replace("|", "/") for c in row) + " |")
    return "\n".join(lines)


def machine_lines(m):
    return [f"- CPU: {m['cpu']} ({', '.join(m['cpu_flags'])}); {m['logical_cores']} logical "
            f"cores, {m['usable_cores']} usable; load average at start "
            f"{', '.join(f'{x:.2f}' for x in m['load_average_start'] or [])}",
            f"- Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, "
            f"numba {m['numba']}, polhode {m['polhode']}",
            f"- C compiler: {m['cc'] or 'none'}; {m['platform']}; {m['date_utc']}"]


BEGIN, END = "<!-- benchmark-results:begin -->", "<!-- benchmark-results:end -->"
DOCS = (os.path.join(HERE, "README.md"),
        os.path.join(os.path.dirname(HERE), "docs", "benchmarks.md"))


def results_block(results):
    """The machine lines and the table, as pasted between the markers of the docs."""
    m = results["machine"]
    load = ", ".join(f"{x:.2f}" for x in m.get("load_average_end") or [])
    return "\n".join([f"Run of {m['date_utc']} ({results['mode']}, {results['repeats']} repeats, "
                      f"{results['total_wall_s']:.0f} s; load average at end {load}):", "",
                      *machine_lines(m), "", results["table_markdown"]])


def update_docs(results, paths=DOCS):
    """Replace the text between the result markers of each file in ``paths``."""
    block = results_block(results)
    for path in paths:
        with open(path) as f:
            text = f.read()
        if BEGIN not in text or END not in text:
            print(f"{path}: no result markers, not updated")
            continue
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        with open(path, "w") as f:
            f.write(head + BEGIN + "\n" + block + "\n" + END + tail)
        print(f"updated {path}")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true",
                   help="tiny sizes (a few thousand steps): checks that everything runs")
    p.add_argument("--json", metavar="PATH",
                   help="write the results here (default for a full run: "
                        "benchmarks/results/latest.json; --quick writes only if given)")
    p.add_argument("--repeats", type=int, help="timed repeats per contender (default 7; "
                                               "quick 3)")
    p.add_argument("--only", help=f"comma-separated sections among {', '.join(SECTIONS)}")
    p.add_argument("--update-docs", action="store_true",
                   help="paste the table into benchmarks/README.md and docs/benchmarks.md "
                        "(between their result markers)")
    p.add_argument("--from-json", metavar="PATH",
                   help="do not run: print (and with --update-docs paste) a saved result")
    p.add_argument("--build-dir", default=os.path.join(HERE, "_build"),
                   help="where the C reference is compiled (default benchmarks/_build)")
    args = p.parse_args(argv)
    if args.repeats is not None and args.repeats < 1:
        p.error("--repeats: must be >= 1")
    only = SECTIONS if not args.only else tuple(s.strip() for s in args.only.split(","))
    bad = [s for s in only if s not in SECTIONS]
    if bad:
        p.error(f"--only: unknown section(s) {bad}; choose among {list(SECTIONS)}")
    args.sections = only
    return args


def main(argv=None):
    args = parse_args(argv)
    if args.from_json:
        with open(args.from_json) as f:
            results = json.load(f)
        print(results_block(results))
        if args.update_docs:
            update_docs(results)
        return 0
    cfg = QUICK if args.quick else FULL
    repeats = args.repeats or cfg["repeats"]
    t_start = time.perf_counter()
    results = {"mode": "quick" if args.quick else "full", "repeats": repeats,
               "machine": _harness.machine_info()}
    print("polhode benchmarks (" + results["mode"] + ")", flush=True)
    for line in machine_lines(results["machine"]):
        print(line, flush=True)
    if "rk4" in args.sections:
        import bench_rk4_c
        print("... rk4 vs C", flush=True)
        results["rk4"] = bench_rk4_c.run(cfg["rk4"]["n_steps"], cfg["rk4"]["dt"], repeats,
                                         args.build_dir)
    if "dop853" in args.sections:
        import bench_dop853
        print("... dop853 / rk4 vs solve_ivp", flush=True)
        results["dop853"] = bench_dop853.run(cfg["dop853"]["t_final"],
                                             cfg["dop853"]["sample_dt"], repeats)
    if "jit" in args.sections:
        import bench_jit
        print("... JIT start-up (subprocesses)", flush=True)
        results["jit"] = bench_jit.run(cfg["jit"]["cold"], cfg["jit"]["cached"],
                                       quick=args.quick)
    if "models" in args.sections:
        import bench_models
        print("... models vs solve_ivp", flush=True)
        results["models"] = bench_models.run(cfg["models"], repeats)
    if "free" in args.sections:
        import bench_free
        print("... closed-form torque-free motion vs dop853", flush=True)
        results["free"] = bench_free.run(cfg["free"]["periods"], cfg["free"]["n_times"], repeats)
    if "batch_c" in args.sections:
        import bench_batch_c
        print("... batch: polhode vs C OpenMP (SoA, AoS)", flush=True)
        c = cfg["batch_c"]
        results["batch_c"] = bench_batch_c.run(c["n_runs"], c["n_steps"], c["dt"], repeats,
                                               args.build_dir)
    if "batch_limit" in args.sections:
        import bench_batch_limit
        print("... batch: polhode vs the shared C limit (SoA) and JAX vmap", flush=True)
        c = cfg["batch_limit"]
        results["batch_limit"] = bench_batch_limit.run(c["n_runs"], c["n_steps"], c["dt"],
                                                       repeats, args.build_dir)
    if "batch_dop853" in args.sections:
        import bench_batch_dop853
        print("... batch: DOP853 vs solve_ivp per run and the RK4 batch at equal error",
              flush=True)
        c = cfg["batch_dop853"]
        results["batch_dop853"] = bench_batch_dop853.run(c["n_runs"], c["t_final"], c["n_scipy"],
                                                         repeats)
    if "basilisk" in args.sections:
        import bench_basilisk
        print("... Basilisk (optional: pip install bsk)", flush=True)
        results["basilisk"] = bench_basilisk.run(cfg["basilisk"]["n_steps"],
                                                 min(repeats, 7 if not args.quick else 2))
    if "orbits" in args.sections:
        import bench_orbits
        print("... elliptic orbits: pitch chart vs scipy, Kepler in the kernel", flush=True)
        o = cfg["orbits"]
        results["orbits"] = bench_orbits.run(o["n_e"], o["n_K"], o["n_scipy"],
                                             min(repeats, 5 if not args.quick else 1))
    results["machine"]["load_average_end"] = (list(os.getloadavg())
                                              if hasattr(os, "getloadavg") else None)
    results["total_wall_s"] = time.perf_counter() - t_start
    results["table_markdown"] = table(results, quick=args.quick)
    print()
    print(results["table_markdown"])
    print(f"\n(total {results['total_wall_s']:.0f} s; load average at end "
          f"{', '.join(f'{x:.2f}' for x in results['machine']['load_average_end'] or [])})")
    path = args.json
    if path is None and not args.quick and set(args.sections) == set(SECTIONS):
        path = os.path.join(HERE, "results", "latest.json")
    if path:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(results, f, indent=1)
            f.write("\n")
        os.replace(tmp, path)
        print(f"wrote {path}")
    if args.update_docs:
        update_docs(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
