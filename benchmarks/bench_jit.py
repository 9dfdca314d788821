"""Benchmark 3: JIT compile time, cold (empty numba cache) and cached.

Each measurement is a fresh Python subprocess. ``POLHODE_CACHE_DIR`` (polhode's kernel cache) and
``NUMBA_CACHE_DIR`` point at a new temporary directory for a *cold* run (numba compiles
everything and writes the cache there); the *cached* runs reuse that directory. Reported: the
subprocess's total wall time (interpreter start to exit, measured by the parent; this is what
the targets apply to) and, from inside, the time of
``import polhode`` and of the first ``simulate`` call of each method.

The CLI (``polhode simulate``, the lecture's default scenario, a short ``--t-final``, no plots) is
measured the same way when the ``polhode`` command exists and ``polhode --help`` works.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

from _harness import median, spread

SCRIPT = r"""
import json, time, warnings
warnings.simplefilter("ignore")
t0 = time.perf_counter()
import polhode
t1 = time.perf_counter()
sc = polhode.Spacecraft([10.0, 30.0, 20.0])
polhode.simulate(sc, [0.1, 0.0, 6.283], 10.0, sample_dt=1.0)
t2 = time.perf_counter()
polhode.simulate(sc, [0.1, 0.0, 6.283], 10.0, method="rk4", sample_dt=1.0)
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_dop853_s": t2 - t1, "first_rk4_s": t3 - t2}))
"""

CLI_ARGS = ["simulate", "--t-final", "10", "--no-plots", "--quiet"]


def _run(cmd, env, timeout):
    t0 = time.perf_counter()
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[:3])} exited {out.returncode}: "
                           f"{out.stderr.strip()[-400:]}")
    return wall, out.stdout


def _env(cache_dir):
    env = dict(os.environ)
    env.pop("NUMBA_DISABLE_JIT", None)
    if cache_dir is None:
        env.pop("NUMBA_CACHE_DIR", None)
        env.pop("POLHODE_CACHE_DIR", None)
    else:                      # polhode's kernel cache (polhode._kernel_cache) and numba's own
        env["POLHODE_CACHE_DIR"] = env["NUMBA_CACHE_DIR"] = cache_dir
    return env


def cli_status():
    """(argv prefix of the CLI or None, note)."""
    exe = shutil.which("polhode")
    if exe is None:
        return None, "no `polhode` command on PATH"
    try:
        out = subprocess.run([exe, "--help"], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.SubprocessError) as exc:
        return None, f"`polhode --help` failed to run: {exc}"
    if out.returncode != 0 or "simulate" not in out.stdout:
        return None, (f"`polhode --help` exited {out.returncode} or lists no `simulate`: "
                      f"{(out.stderr or out.stdout).strip()[-200:]}")
    return [exe], "ok"


def _summary(values):
    return {"median_s": median(values), "min_max_s": spread(values), "times_s": values}


def measure(argv_fn, cold_repeats, cached_repeats, timeout, parse):
    """Cold then cached subprocess runs; ``argv_fn(workdir)`` gives the command line."""
    cold, cached, inner_cold, inner_cached = [], [], [], []
    for _ in range(cold_repeats):
        with tempfile.TemporaryDirectory(prefix="polhode-bench-numba-") as cache_dir:
            wall, out = _run(argv_fn(cache_dir), _env(cache_dir), timeout)
            cold.append(wall)
            if parse:
                inner_cold.append(json.loads(out.strip().splitlines()[-1]))
            # cached runs share the cache of the first cold run only
            if len(cold) == 1:
                for _ in range(cached_repeats):
                    wall, out = _run(argv_fn(cache_dir), _env(cache_dir), timeout)
                    cached.append(wall)
                    if parse:
                        inner_cached.append(json.loads(out.strip().splitlines()[-1]))
    res = {"cold_process": _summary(cold), "cached_process": _summary(cached)}
    for label, inner in (("cold_inner", inner_cold), ("cached_inner", inner_cached)):
        if inner:
            res[label] = {k: median([d[k] for d in inner]) for k in inner[0]}
    return res


def measure_warm_default(argv_fn, repeats, timeout, parse):
    """``--quick``: runs against the package's existing cache (no cold compile)."""
    walls, inner = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory(prefix="polhode-bench-") as work:
            wall, out = _run(argv_fn(work), _env(None), timeout)
            walls.append(wall)
            if parse:
                inner.append(json.loads(out.strip().splitlines()[-1]))
    res = {"default_cache_process": _summary(walls)}
    if inner:
        res["default_cache_inner"] = {k: median([d[k] for d in inner]) for k in inner[0]}
    return res


def run(cold_repeats, cached_repeats, quick=False, timeout=600):
    res = {"script": SCRIPT.strip(), "targets": {"cold_s": 15.0, "cached_s": 3.0},
           "timing": "wall time of a fresh subprocess (interpreter start to exit)"}

    def api_argv(_work):
        return [sys.executable, "-c", SCRIPT]

    cli, note = cli_status()
    res["cli_note"] = note

    def cli_argv(work):
        return cli + CLI_ARGS + ["--output", os.path.join(work, "out")]

    if quick:
        res["api"] = measure_warm_default(api_argv, 1, timeout, True)
        if cli:
            res["cli"] = measure_warm_default(cli_argv, 1, timeout, False)
        res["note"] = "--quick: cold compile skipped; one run against the existing cache"
        return res
    res["api"] = measure(api_argv, cold_repeats, cached_repeats, timeout, True)
    if cli:
        res["cli"] = measure(lambda d: cli_argv(tempfile.mkdtemp(dir=d)), cold_repeats,
                             cached_repeats, timeout, False)
        res["cli"]["command"] = "polhode " + " ".join(CLI_ARGS)
    return res
