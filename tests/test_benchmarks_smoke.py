"""Smoke test of ``benchmarks/run.py --quick``: it runs, prints its table and writes its JSON.

No timing is asserted here (timings belong to the benchmark's report, never to unit tests). What
is asserted are the benchmark's own correctness checks, each against an independent witness:

* polhode's RK4 kernel and the plain C RK4 loop end within the round-off bound n eps |y| of each
  other (same equations, same operation order);
* the closed-form reference and its two numerical cross-checks agree far better than the
  integrators being compared;
* polhode and ``solve_ivp`` with the benchmark's independent Python right-hand sides agree at
  rtol 1e-13 (they integrate the same equations), and reach comparable errors at rtol 1e-10.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(ROOT, "benchmarks", "run.py")


@pytest.mark.slow
def test_quick_benchmark_runs_and_checks_pass(tmp_path):
    out = tmp_path / "bench.json"
    proc = subprocess.run(
        [sys.executable, SCRIPT, "--quick", "--json", str(out),
         "--build-dir", str(tmp_path / "build")],
        capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "| benchmark |" in proc.stdout
    res = json.loads(out.read_text())
    assert res["mode"] == "quick"
    assert set(res) >= {"machine", "rk4", "dop853", "jit", "models", "table_markdown"}

    rk = res["rk4"]
    assert rk["public_equals_kernel"]
    if "c_reference" in rk:                       # a C compiler was found
        assert rk["agree"], (rk["final_state_max_abs_diff"], rk["roundoff_bound"])
        assert rk["c_reference"]["median_s"] > 0.0
    assert rk["polhode_kernel"]["median_s"] > 0.0

    d = res["dop853"]
    assert d["reference_ok"], d["reference_cross_checks"]
    for name in ("polhode_dop853", "scipy_dop853", "polhode_rk4"):
        assert d[name]["median_s"] > 0.0
    # RK4's step was chosen to reach scipy's achieved error
    assert d["polhode_rk4"]["error"] <= d["scipy_dop853"]["error"]["error"]

    for case in res["models"].values():
        assert case["agree"], case["rhs_agreement"]
        assert case["equal_accuracy"], (case["polhode_dop853"]["error"],
                                        case["scipy_dop853"]["error"])

    assert res["jit"]["api"]["default_cache_process"]["median_s"] > 0.0

    # the C SoA loops of the models with devices integrate polhode's equations: a few hundred
    # steps from the same state end at the same rates to round-off
    for name, case in res["batch_limit"].get("devices", {}).items():
        if isinstance(case, dict):
            assert case["final_omega_rel_diff"] < 1e-10, name
            if name in ("wheel", "fuel_ball"):      # and the same model with per-run parameters
                assert case["vary"] and case["polhode_vary_median_s"] > 0.0, name
                assert case["vary_run0_equals_shared"], name

    bd = res["batch_dop853"]
    # the RK4 batch's step was searched to reach the DOP853 batch's achieved error, and
    # solve_ivp's DOP853 at the same tolerances reaches a comparable one (same equations)
    assert bd["batch_rk4"]["error"] <= bd["batch_dop853"]["error"]
    assert 0.1 < bd["scipy"]["error"] / bd["batch_dop853"]["error"] < 10.0
    assert 0.0 < bd["lock_step_share"] <= 1.0
