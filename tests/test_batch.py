"""Batch engine: agreement with single runs, dispersed parameters, results, bad input.

Independent truths: :func:`polhode.simulate` single runs with the same integrator and step
(bit-identical: the batch kernel repeats the single-run arithmetic) and per-run
:class:`polhode.Spacecraft` models for dispersed parameters. Reductions, determinism and memory:
``test_batch_reductions.py``.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numerics import random_inputs

import polhode
from polhode import batch
from polhode.planning import pack

I_LECTURE = [10.0, 30.0, 20.0]      # slide 37 (a flat body: I1 + I3 = I2)
I_BODY = [10.0, 25.0, 20.0]


def full_model():
    """Every device and torque at once: one model shape, compiled once."""
    orbit = polhode.CircularOrbit(7.0e6)
    return polhode.Spacecraft(
        [[40.0, 0.5, -0.3], [0.5, 60.0, 0.2], [-0.3, 0.2, 50.0]],
        wheels=[polhode.Wheel([0, 0, 1], 0.8, 20.0),
                polhode.Wheel([1, 0, 0], 0.5, 5.0, law="viscous", friction=0.02),
                polhode.Wheel([0, 1, 0], 0.4, 0.0, law="torque", torque=[[0, 0.0], [5, 0.2]])],
        cmgs=[polhode.CMG([1, 0, 0], [0, 1, 0], 2.0, rate=[[0, 0.0], [10, 0.1]])],
        damper=polhode.FuelBall(2.0, 1.5),
        torques=[polhode.GravityGradient(orbit), polhode.InertialTorque([0.0, 0.01, 0.0])],
        name="full")


def final_state_of(traj):
    parts = [traj.q[-1], traj.omega[-1], traj.wheel_speed[-1], traj.gimbal_angle[-1]]
    if traj.damper_rate is not None:
        parts.append(traj.damper_rate[-1])
    if traj.work is not None:
        parts.append(traj.work[-1])
    return np.concatenate(parts)


# ------------------------------------------------------------------ agreement with single runs
def test_rk4_runs_are_bit_identical_to_single_simulations():
    sc = full_model()
    w, q = random_inputs(4, 1)
    res = batch.simulate(sc, w, 10.0, q0=q, dt=0.01, sample_dt=1.0)
    assert res.samples.shape == (4, 11, sc.state_size())
    for r in range(4):
        # pinned: rk4_run and rk4 share one step (rk4_step) (the same inlined rhs, no
        # fastmath, so no contraction or reordering), and both times are k dt
        traj = polhode.simulate(sc, w[r], 10.0, q0=q[r], method="rk4", dt=0.01, sample_dt=1.0,
                                axes="body")
        assert np.array_equal(res.t, traj.t)
        assert np.array_equal(res.final_q[r], traj.q[-1])
        assert np.array_equal(res.final_state[r, 4:], final_state_of(traj)[4:])
        assert np.array_equal(res.samples[r, :, 4:7], traj.omega)


def test_dop853_runs_are_bit_identical_to_single_simulations():
    sc = polhode.Spacecraft([[40.0, 0.5, -0.3], [0.5, 60.0, 0.2], [-0.3, 0.2, 50.0]])
    w, q = random_inputs(3, 2)
    res = batch.simulate(sc, w, 5.0, q0=q, method="dop853", rtol=1e-9, atol=1e-11,
                         sample_dt=0.5)
    for r in range(3):       # pinned: both call core/dop853.dop853 on the same inputs
        traj = polhode.simulate(sc, w[r], 5.0, q0=q[r], rtol=1e-9, atol=1e-11, sample_dt=0.5)
        assert np.array_equal(res.t, traj.t)
        assert np.array_equal(res.samples[r, :, 4:7], traj.omega)
        assert np.array_equal(res.final_state[r, 4:], final_state_of(traj)[4:])
    assert np.all(res.status == 0)


@settings(max_examples=12, deadline=None)
@given(w=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
       i=st.lists(st.floats(11.0, 19.0), min_size=1, max_size=1))
def test_any_rigid_run_equals_its_single_run(w, i):
    moments = [10.0, 20.0, i[0]]
    res = batch.simulate(moments, [w], 2.0, dt=0.01, reduce=("final", "drift"))
    traj = polhode.simulate(moments, w, 2.0, method="rk4", dt=0.01, sample_dt=0.5)
    # pinned: a rigid body in principal axes takes rk4_rigid's step in both (batch_rigid runs
    # it lane by lane: the same IEEE operations, fma correctly rounded)
    assert np.array_equal(res.final_omega[0], traj.omega[-1])
    assert np.array_equal(res.final_q[0], traj.q[-1])
    assert res.energy_drift[0] < 1e-9


# ------------------------------------------------------------------ dispersed parameters
@pytest.mark.slow
def test_varied_parameters_equal_per_run_spacecraft():
    from dataclasses import replace

    base = full_model()
    rng = np.random.default_rng(3)
    n = 4
    tensors = base.inertia + np.array([np.diag(rng.normal(0, 0.5, 3)) for _ in range(n)])
    tensors[:, 0, 2] = tensors[:, 2, 0] = rng.normal(0, 0.3, n)
    speeds = rng.normal(2.0, 1.0, (n, 3))
    J = rng.uniform(0.5, 1.5, n)
    D = rng.uniform(0.2, 2.0, n)
    w, _ = random_inputs(n, 4)
    vary = {"inertia": tensors, "wheel_speed": speeds, "damper_inertia": J,
            "damper_viscosity": D}
    res = batch.simulate(base, w, 5.0, dt=0.01, vary=vary)
    from polhode.batch.spec import build
    spec = build(base, w, 5.0, dt=0.01, vary=vary)
    for r in range(n):
        sc = replace(base, inertia=tensors[r],
                     wheels=[replace(wh, speed=speeds[r, i]) for i, wh in enumerate(base.wheels)],
                     damper=polhode.FuelBall(J[r], D[r]))
        # pinned: the same numpy operations on the same numbers, in one process (A, then inv)
        assert np.array_equal(spec.fpar[r], pack(sc).fpar)
        traj = polhode.simulate(sc, w[r], 5.0, method="rk4", dt=0.01, sample_dt=0.5,
                                axes="body")
        assert np.array_equal(res.final_state[r, 4:], final_state_of(traj)[4:])   # pinned
    moments = np.array([[40.0, 60.0, 50.0], [41.0, 59.0, 52.0]])
    diag = batch.simulate(base, w[:2], 1.0, dt=0.01, vary={"inertia": moments})
    sc0 = replace(base, inertia=moments[1])
    traj = polhode.simulate(sc0, w[1], 1.0, method="rk4", dt=0.01, sample_dt=0.5)
    # pinned: a diagonal inertia stays in body axes, where rk4_run and rk4 share one step
    assert np.array_equal(diag.final_omega[1], traj.omega[-1])


# ------------------------------------------------------------------ results
def test_result_roundtrip_and_field_access(tmp_path):
    res = batch.simulate(I_LECTURE, [[0.1, 0.2, 1.0], [1.0, 0.0, 0.1]], 2.0, dt=0.01,
                         sample_dt=0.5)
    path = tmp_path / "r.npz"
    res.to_npz(path)
    back = batch.BatchResult.load_npz(path)
    assert back.info["n_runs"] == 2 and np.array_equal(back.t, res.t)
    for k in res.data:                              # a copy through the file: no arithmetic
        assert np.array_equal(back[k], res[k], equal_nan=True)
    assert res.flips is res["flips"] and "flips" in res and len(res) == 2
    with pytest.raises(AttributeError, match="no field 'nope'"):
        _ = res.nope
    narrow = batch.simulate(I_LECTURE, [0.1, 0.2, 1.0], 1.0, dt=0.01, reduce="flips")
    assert set(narrow.data) == {"flips", "status"}
    with pytest.raises(ValueError, match="final state was not kept"):
        _ = narrow.final_omega


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kwargs, match", [
    (dict(omega0=np.zeros((0, 3))), r"omega0: empty batch, shape \(0, 3\)"),
    (dict(omega0=np.zeros((5, 2))), r"omega0: expected shape \(N, 3\) or \(3,\), got \(5, 2\)"),
    (dict(omega0=np.zeros((5, 3)), vary={"inertia": np.ones((4, 3)) * 20}),
     r"omega0 has 5 runs \(shape \(5, 3\)\), vary\['inertia'\] has 4 runs \(shape \(4, 3\)\)"),
    (dict(vary={"inertia": [[10.0, 10.0, 30.0]]}), r"run 0 is not physical \(principal "
                                                  r"moments violate the triangle inequality\)"),
    (dict(vary={"inertia": [[10.0, -1.0, 30.0]]}), "not positive definite"),
    (dict(vary={"mass": [1.0]}), "vary: unknown key 'mass'"),
    (dict(vary={"wheel_speed": [1.0]}), "has no wheels"),
    (dict(vary={"damper_viscosity": [1.0]}), "has no fuel-ball damper"),
    (dict(q0=[[1.0, 0, 0, 0], [2.0, 0, 0, 0]], omega0=np.zeros((2, 3))), "run 1 has norm 2"),
    (dict(reduce=("flips", "spin")), "reduce: unknown reduction 'spin'"),
    (dict(reduce=("orbit_angle",)), "needs a spacecraft with a GravityGradient"),
    (dict(method="dop853", dt=0.1), "dt: dop853 chooses its own steps"),
    (dict(method="rk45"), "method: unknown value 'rk45'"),
    (dict(until_settled=True, sample_dt=0.1), "until_settled: runs that stop early"),
    (dict(sample_dt=0.015), "sample_dt: must be a whole multiple of dt"),
    (dict(settle_tol=2.0), "settle_tol: must be below pi/2"),
    (dict(axis=4), "axis: a body axis number must be 1, 2 or 3"),
    (dict(chunk_size=0), "chunk_size: expected a positive integer"),
    (dict(threads=0), "threads: expected an integer from 1 to"),
    (dict(t_final=-1.0), "t_final: must be > 0"),
])
def test_bad_input_is_named(kwargs, match):
    args = dict(spacecraft=polhode.Spacecraft(I_BODY), omega0=[0.1, 0.2, 1.0], t_final=1.0)
    args.update({k: kwargs.pop(k) for k in list(kwargs) if k in args})
    kwargs.setdefault("dt", 0.01) if kwargs.get("method") != "dop853" else None
    with pytest.raises(ValueError, match=match):
        batch.simulate(args["spacecraft"], args["omega0"], args["t_final"], **kwargs)


def test_check_runs_names_the_first_rule_each_run_breaks_and_returns_the_moments():
    from polhode.batch import spec as S

    rng = np.random.default_rng(7)
    a = rng.normal(size=(6, 3, 3))
    full = a @ np.transpose(a, (0, 2, 1)) + 20.0 * np.eye(3)       # physical, not diagonal
    full[1] = np.diag([1.0, 1.0, 3.0])                             # triangle inequality broken
    full[4] = np.diag([-1.0, 2.0, 2.0])                            # not positive definite (first)
    # a torque-law wheel: the effective inertia is not the inertia, and has eigenvalues of its own
    wheel = polhode.Wheel([0, 0, 1], 0.5, 10.0, law="torque", torque=[[0, 0.0], [5, 0.2]])
    sc = polhode.Spacecraft(np.diag([20.0, 21.0, 22.0]), wheels=[wheel])
    ok, reasons, moments = S.check_runs(sc, full, np.zeros(6), np.zeros(6))
    np.testing.assert_array_equal(moments, np.linalg.eigvalsh(full))
    assert list(ok) == [True, False, True, True, False, True]
    assert reasons[1] == "principal moments violate the triangle inequality"
    assert reasons[4] == "inertia not positive definite"
    assert all(r == "" for r in reasons[ok])
    # a diagonal stack: the same verdicts and moments as LAPACK's, without it
    diag = np.zeros((3, 3, 3))
    diag[:, (0, 1, 2), (0, 1, 2)] = [[20.0, 21.0, 22.0], [1.0, 1.0, 3.0], [30.0, 20.0, 25.0]]
    ok, reasons, moments = S.check_runs(polhode.Spacecraft(np.diag([20.0, 21.0, 22.0])), diag,
                                        np.zeros(3), np.zeros(3))
    np.testing.assert_array_equal(moments, np.linalg.eigvalsh(diag))
    assert list(ok) == [True, False, True]
