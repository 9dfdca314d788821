"""The rigid body's structure-of-arrays batch (polhode.integrators.batch_rigid) against single runs.

Every RK4 batch of a rigid body in principal axes runs rk4_rigid's step lane by lane, so each run
must equal polhode.simulate's RK4 run (which takes rk4_rigid for such a body) bit for bit: the
same IEEE operations, fma correctly rounded on every machine, no fastmath.
"""
from __future__ import annotations

import numpy as np
import pytest

import polhode
from polhode import batch
from polhode.batch.spec import build
from polhode.integrators import rk4_rigid as R

MOMENTS = [10.0, 30.0, 20.0]


def _rates(n, seed):
    rng = np.random.default_rng(seed)
    return rng.normal(scale=0.6, size=(n, 3)) + np.array([0.0, 0.0, 1.0])


@pytest.mark.parametrize("kind", ["free", "torque", "gravity_gradient", "held_wheel",
                                  "fuel_ball"])
def test_every_run_equals_its_single_rk4_run_bit_for_bit(kind):
    torques = {"free": [], "torque": [polhode.BodyTorque([1e-3, -2e-3, 5e-4])],
               "gravity_gradient": [polhode.GravityGradient(polhode.CircularOrbit(6.9e6))],
               "held_wheel": [], "fuel_ball": [polhode.BodyTorque([1e-3, 0.0, 0.0])]}[kind]
    wheels = [polhode.Wheel([0.0, 0.6, 0.8], 0.5, 80.0)] if kind == "held_wheel" else []
    damper = polhode.FuelBall(2.0, 0.8, rate=[0.01, 0.0, -0.02]) if kind == "fuel_ball" else None
    sc = polhode.Spacecraft(MOMENTS, torques=torques, wheels=wheels, damper=damper)
    w = _rates(70, 1) * (1e-2 if kind == "gravity_gradient" else 1.0)     # two blocks of 64
    q = polhode.attitude.quat_normalize(np.random.default_rng(2).normal(size=(70, 4)))
    spec = build(sc, w, 3.0, q0=q, dt=0.01)
    assert spec.rigid >= 0                        # the rigid-body kernel takes it
    if kind == "gravity_gradient":
        assert spec.rigid & R.GG and spec.rigid & R.SCALED
    res = batch.simulate(sc, w, 3.0, q0=q, dt=0.01, sample_dt=1.0)
    for r in (0, 37, 63, 64, 69):
        traj = polhode.simulate(sc, w[r], 3.0, q0=q[r], method="rk4", dt=0.01, sample_dt=1.0)
        assert np.array_equal(res.final_q[r], traj.q[-1])
        assert np.array_equal(res.final_omega[r], traj.omega[-1])
        q_rows = res.samples[r, :, :4]            # Trajectory normalises q with numpy: so here
        assert np.array_equal(q_rows / np.linalg.norm(q_rows, axis=1, keepdims=True), traj.q)
        assert np.array_equal(res.samples[r, :, 4:7], traj.omega)
        if kind == "held_wheel":                  # the motor work too (rk4_rigid's MOTOR)
            assert spec.rigid & R.MOTOR
            assert np.array_equal(res.final_state[r, -3:], traj.work[-1])
        if kind == "fuel_ball":                   # the fuel rate and the budget (FUEL)
            assert spec.rigid & R.FUEL
            assert np.array_equal(res.final_state[r, 7:10], traj.damper_rate[-1])
            assert np.array_equal(res.final_state[r, -3:], traj.work[-1])


def test_the_orbit_angle_reads_the_renormalised_quaternion_of_every_step():
    """With ``orbit_angle`` the reductions read q, so the step writes it (the other reductions
    read only w and run inside the step's lane loop): the largest angle between B and the
    orbit frame against numpy's from the single run sampled at every step, the final state bit
    for bit."""
    orbit = polhode.CircularOrbit(6.9e6)
    sc = polhode.Spacecraft(MOMENTS, torques=[polhode.GravityGradient(orbit)])
    w = _rates(70, 13) * 1e-2
    q = polhode.attitude.quat_normalize(np.random.default_rng(14).normal(size=(70, 4)))
    assert build(sc, w, 5.0, q0=q, dt=0.01).rigid & R.GG
    res = batch.simulate(sc, w, 5.0, q0=q, dt=0.01, reduce=("final", "orbit_angle", "drift"))
    for r in (0, 63, 69):
        traj = polhode.simulate(sc, w[r], 5.0, q0=q[r], method="rk4", dt=0.01, sample_dt=0.01)
        assert np.array_equal(res.final_q[r], traj.q[-1])
        assert np.array_equal(res.final_omega[r], traj.omega[-1])
        C = traj.dcm("orbit")
        angle = np.arccos(np.clip(0.5 * (np.trace(C, axis1=1, axis2=2) - 1.0), -1.0, 1.0))
        assert angle.max() > 0.1                  # the runs turn away from the orbit frame
        # acos near its maximum angle: the trace's round-off (1e-15) over sin(angle)
        assert res.max_orbit_angle[r] == pytest.approx(angle.max(), abs=1e-12)


def test_per_run_inertia_is_a_lane_of_the_block():
    rng = np.random.default_rng(5)
    moments = np.array([14.0, 30.0, 20.0]) * (1.0 + rng.uniform(-0.05, 0.05, size=(40, 3)))
    w = _rates(40, 6)
    res = batch.simulate(MOMENTS, w, 2.0, dt=0.01, vary={"inertia": moments},
                         reduce=("final", "drift", "max_nutation"))
    for r in (0, 17, 39):
        traj = polhode.simulate(moments[r], w[r], 2.0, method="rk4", dt=0.01, sample_dt=1.0)
        assert np.array_equal(res.final_omega[r], traj.omega[-1])
        assert np.array_equal(res.final_q[r], traj.q[-1])
        H = traj.angular_momentum()
        drift = np.max(np.abs(np.linalg.norm(H, axis=1) / np.linalg.norm(H[0]) - 1.0))
        assert res.momentum_drift[r] >= drift * (1 - 1e-6)     # the batch sees every step
        assert res.momentum_drift[r] < 1e-9


def test_per_run_damper_parameters_are_lanes_of_the_block():
    """A Monte Carlo over the fuel ball (J, Delta, initial sigma) and the inertia: rows of the
    rigid-body block (rk4_rigid's FUEL), each run equal to its single run bit for bit."""
    rng = np.random.default_rng(11)
    n = 70
    moments = np.array([14.0, 30.0, 20.0]) * (1.0 + rng.uniform(-0.05, 0.05, size=(n, 3)))
    J = rng.uniform(1.0, 3.0, n)
    D = rng.uniform(0.2, 2.0, n)
    sigma = rng.normal(scale=0.02, size=(n, 3))
    sc = polhode.Spacecraft(MOMENTS, damper=polhode.FuelBall(2.0, 0.8))
    w = _rates(n, 12)
    vary = {"inertia": moments, "damper_inertia": J, "damper_viscosity": D,
            "damper_rate": sigma}
    spec = build(sc, w, 3.0, dt=0.01, vary=vary)
    assert spec.rigid & R.FUEL
    res = batch.simulate(sc, w, 3.0, dt=0.01, vary=vary,
                         reduce=("final", "drift", "max_nutation"))
    for r in (0, 41, 69):
        one = polhode.Spacecraft(moments[r], damper=polhode.FuelBall(J[r], D[r], rate=sigma[r]))
        traj = polhode.simulate(one, w[r], 3.0, method="rk4", dt=0.01, sample_dt=1.0)
        assert np.array_equal(res.final_state[r, :10], np.r_[traj.q[-1], traj.omega[-1],
                                                             traj.damper_rate[-1]])
        assert np.array_equal(res.final_state[r, 10:], traj.work[-1])
        assert res.energy_drift[r] < 1e-9               # the budget closes with dissipation


def test_the_exact_renormalisation_pass_matches_unit_scale():
    # steps so long that |1 - |r|^2| > 1e-8: unit_scale's exact 1/sqrt, which the lanes take in
    # their scalar pass
    w = _rates(9, 8) * 3.0
    res = batch.simulate(MOMENTS, w, 4.0, dt=0.2, reduce=("final",))
    for r in range(9):
        traj = polhode.simulate(MOMENTS, w[r], 4.0, method="rk4", dt=0.2, sample_dt=0.2)
        assert np.array_equal(res.final_q[r], traj.q[-1])
        assert np.array_equal(res.final_omega[r], traj.omega[-1])


def test_results_do_not_depend_on_chunks_threads_or_batch_size():
    w = _rates(150, 9)
    full = batch.simulate(MOMENTS, w, 1.0, dt=0.01)
    parts = batch.simulate(MOMENTS, w, 1.0, dt=0.01, chunk_size=40, threads=1)
    alone = batch.simulate(MOMENTS, w[100:103], 1.0, dt=0.01)
    for k in full.data:
        assert np.array_equal(full.data[k], parts.data[k], equal_nan=True), k
        assert np.array_equal(full.data[k][100:103], alone.data[k], equal_nan=True), k


def test_bodies_the_rigid_kernel_cannot_take_go_to_the_general_kernels():
    tensor = np.array([[15.0, 1.0, 0.0], [1.0, 30.0, 0.0], [0.0, 0.0, 20.0]])
    assert build(tensor, _rates(3, 1), 1.0, dt=0.01).rigid == -1          # not principal
    fuel = polhode.Spacecraft(MOMENTS, damper=polhode.FuelBall(1.0, 0.5),
                              wheels=[polhode.Wheel([0, 0, 1], 0.1, 10.0)])
    assert build(fuel, _rates(3, 1), 1.0, dt=0.01).rigid == -1            # fuel with wheels
    assert build(polhode.Spacecraft(MOMENTS, damper=polhode.FuelBall(1.0, 0.5)), _rates(3, 1),
                 1.0, dt=0.01).rigid & R.FUEL                              # fuel alone: taken
    assert build(MOMENTS, _rates(3, 1), 1.0, method="dop853").rigid == -1


def test_a_new_batch_size_chunk_or_vary_values_compile_nothing():
    """The kernel is compiled once per model structure and set of reductions: a new N, chunk
    size, t_final or new per-run values reuse it (the issue's "no recompilation")."""
    from polhode.integrators.batch_rigid import rk4_blocks_rigid

    nominal = [14.0, 30.0, 20.0]        # not flat: every draw keeps the triangle inequality
    moments = np.array(nominal) * (1.0 + np.random.default_rng(3).uniform(-0.05, 0.05, (130, 3)))
    batch.simulate(nominal, _rates(130, 1), 1.0, dt=0.01, vary={"inertia": moments})
    compiled = len(rk4_blocks_rigid.overloads)
    for n, chunk, t_final, scale in ((3, None, 0.5, 1.01), (130, 50, 1.5, 0.99), (1, 1, 0.2, 1.0)):
        batch.simulate(nominal, _rates(n, n), t_final, dt=0.01, chunk_size=chunk,
                       vary={"inertia": moments[:n] * scale})
    batch.simulate(nominal, _rates(20, 4), 1.0, dt=0.01)       # shared inertia: same kernel
    assert len(rk4_blocks_rigid.overloads) == compiled


@pytest.mark.slow
def test_the_reductions_compile_to_unconditional_stores(tmp_path):
    """The running extremes of the default reductions are stored with plain vector stores, in a
    block aligned to a cache line:
    a store of ``x if x < acc else acc`` compiles to ``vmaskmovpd`` (tens of cycles a vector on
    AMD processors, polhode.core.minmax), which once cost a fifth of a batch with reductions.
    In a fresh process with an empty cache (numba cannot show the assembly of cached code)."""
    import os
    import platform
    import subprocess
    import sys
    if platform.machine().lower() not in ("x86_64", "amd64"):
        pytest.skip("x86-64 instructions")
    script = (
        "import numpy as np\n"
        "from polhode import batch\n"
        "from polhode.integrators import batch_rigid as BR\n"
        "w = np.tile([0.1, 0.2, 1.0], (64, 1))\n"
        "batch.simulate([10.0, 30.0, 20.0], w, 0.1, dt=0.01, progress=False)\n"
        "asm = list(BR.rk4_blocks_rigid.inspect_asm().values())\n"
        "from numba import njit\n"
        "@njit\n"
        "def control(x, acc):\n"
        "    for i in range(acc.shape[0]):\n"
        "        acc[i] = x[i] if x[i] < acc[i] else acc[i]\n"
        "control(np.zeros(64), np.ones(64))\n"
        "plain = list(control.inspect_asm().values())[0].count('vmaskmov')\n"
        "ir = list(BR.rk4_blocks_rigid.inspect_llvm().values())\n"
        "import re\n"
        "pat = r'alloca (\\[\\d+ x double\\]|double, i64 \\d+), align 64'\n"
        "aligned = sum(len(re.findall(pat, i)) for i in ir)\n"
        "print(len(asm), sum(a.count('vmaskmov') for a in asm), plain, aligned)\n")
    env = dict(os.environ, POLHODE_CACHE_DIR=str(tmp_path / "polhode"),
               NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=env, check=True).stdout.split()
    if out[2] == "0":                     # the positive control: the plain select's masked store
        pytest.skip("this processor's LLVM target makes no masked store of the plain select")
    assert out[0] == "1"                  # the one kernel of the default reductions
    assert out[3] == "1"                  # its block, on a cache line (batch_rigid's docstring)
    assert out[1] == "0"


def test_the_rigid_kernel_runs_as_plain_python():
    """``NUMBA_DISABLE_JIT=1`` (debugging, line coverage) runs the rigid-body batch kernel as
    Python, its stack block a numpy buffer: the same IEEE operations (``fma`` correctly rounded
    in both), so the same numbers to the last few ulp (libm's sin and cos are the orbit's)."""
    import json
    import os
    import subprocess
    import sys
    script = (
        "import json, numpy as np, polhode\n"
        "from polhode import batch\n"
        "sc = polhode.Spacecraft([10.0, 30.0, 20.0], torques=[polhode.GravityGradient("
        "polhode.CircularOrbit(6.9e6))])\n"
        "w = np.array([[1e-3, 2e-3, 1e-3], [2e-3, -1e-3, 3e-3], [0.0, 1e-3, -2e-3]])\n"
        "r = batch.simulate(sc, w, 0.05, dt=0.01, progress=False,\n"
        "                   reduce=('final', 'orbit_angle', 'drift', 'max_nutation'))\n"
        "print(json.dumps([r.final_state.tolist(), r.max_nutation.tolist(),\n"
        "                  r.max_orbit_angle.tolist()]))\n")
    runs = {}
    for jit in ("0", "1"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=jit)
        out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                             env=env, check=True).stdout
        runs[jit] = [np.array(a) for a in json.loads(out)]
    for compiled, plain in zip(runs["0"], runs["1"], strict=True):
        np.testing.assert_allclose(plain, compiled, rtol=1e-14, atol=1e-300)
