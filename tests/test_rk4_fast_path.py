"""The RK4 fast path (docs/design.md, "RK4 fast path"): principal axes, the square-root-free
renormalisation, the orbit-phase table and the diagonal shape bits.

Independent truths: the body-axes integration of the same model (RK4 commutes with a constant
linear change of variables, so the two agree to round-off), DOP853 at tight tolerance, direct
``sin``/``cos`` and ``1/sqrt``, per-run single simulations for batches, and the frame
invariants |H| and T.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polhode
from polhode import batch
from polhode._jit import call
from polhode.core import layout as L
from polhode.integrators.dop853 import dop853
from polhode.integrators.rk4 import (
    ANCHOR_STEPS,
    direct_directions,
    orbit_table,
    stage_directions,
    unit_scale,
)
from polhode.models import equations as E
from polhode.models import wheel as W
from polhode.planning import pack, principal_form

FULL = [[40.0, 0.5, -0.3], [0.5, 60.0, 0.2], [-0.3, 0.2, 50.0]]
EPS = np.finfo(float).eps
#: a 3x3 eigh (LAPACK, whose kernels OpenBLAS picks per processor: not pinned) gives axes
#: orthonormal, and diagonalising, to p(n) eps with p small (one reflection and a few plane
#: rotations, each within an eps or so of orthogonal); 5-6 eps measured
ORTH = 16 * EPS


def every_device():
    """A full tensor with every device and torque; the torque-law wheel is off the principal
    axes, so A is not diagonal in them either."""
    orbit = polhode.CircularOrbit(7.0e6)
    return polhode.Spacecraft(
        FULL,
        wheels=[polhode.Wheel([0, 0, 1], 0.8, 20.0),
                polhode.Wheel([1, 0, 0], 0.5, 5.0, law="viscous", friction=0.02),
                polhode.Wheel([0.6, 0.8, 0], 0.4, 0.0, law="torque",
                              torque=[[0, 0.0], [5, 0.2]])],
        cmgs=[polhode.CMG([1, 0, 0], [0, 1, 0], 2.0, rate=[[0, 0.0], [10, 0.1]])],
        damper=polhode.FuelBall(2.0, 1.5, rate=[0.01, -0.02, 0.03]),
        torques=[polhode.GravityGradient(orbit), polhode.InertialTorque([0.0, 0.01, 0.0]),
                 polhode.BodyTorque([0.002, 0.0, -0.001])])


def outputs(traj):
    parts = [traj.q, traj.omega]
    for a in (traj.wheel_speed, traj.gimbal_angle, traj.damper_rate, traj.work):
        if a is not None and a.size:
            parts.append(a)
    return np.column_stack(parts)


def test_principal_axes_equal_body_axes_to_roundoff_for_every_device():
    sc = every_device()
    q0 = np.array([0.9, 0.1, -0.3, 0.2])
    q0 /= np.linalg.norm(q0)
    kw = dict(q0=q0, method="rk4", dt=0.01, sample_dt=0.5)
    p = polhode.simulate(sc, [0.05, -0.2, 0.3], 10.0, **kw)
    b = polhode.simulate(sc, [0.05, -0.2, 0.3], 10.0, axes="body", **kw)
    assert p.info["axes"] == "principal" and b.info["axes"] == "body"
    np.testing.assert_array_equal(p.t, b.t)         # pinned: the same product (k + 1) dt
    yp, yb = outputs(p), outputs(b)
    assert yp.shape == yb.shape
    np.testing.assert_allclose(yp, yb, rtol=0, atol=1e-12 * np.abs(yb).max())
    assert not np.array_equal(yp, yb)          # a different arithmetic, not the same code
    ref = polhode.simulate(sc, [0.05, -0.2, 0.3], 10.0, q0=q0, rtol=1e-13, atol=1e-15,
                           sample_dt=0.5)
    np.testing.assert_allclose(p.omega, ref.omega, rtol=0, atol=1e-9)   # RK4 truncation


def test_diagonal_inertia_needs_no_rotation():
    # a wheel with friction: the general kernel in both calls (a held one takes rk4_rigid's)
    sc = polhode.Spacecraft([10.0, 30.0, 20.0], wheels=[polhode.Wheel([0, 0, 1], 0.5, 3.0,
                                                                      law="viscous",
                                                                      friction=1e-3)])
    assert sc.in_principal_axes() == (sc, None)
    a = polhode.simulate(sc, [0.1, 0.2, 0.3], 5.0, method="rk4", dt=0.01, sample_dt=0.5)
    b = polhode.simulate(sc, [0.1, 0.2, 0.3], 5.0, method="rk4", dt=0.01, sample_dt=0.5,
                         axes="body")
    np.testing.assert_array_equal(outputs(a), outputs(b))   # pinned: one kernel, one model
    assert a.info["axes"] == "body"


def test_in_principal_axes_rotates_every_body_vector():
    sc = every_device()
    sp, C = sc.in_principal_axes()
    # C from eigh: ORTH, and the products of three terms round 1.5 eps more
    np.testing.assert_allclose(C.T @ C, np.eye(3), rtol=0, atol=ORTH + 2 * EPS)
    assert np.linalg.det(C) == pytest.approx(1.0)
    assert np.count_nonzero(sp.inertia - np.diag(sp.inertia.diagonal())) == 0
    np.testing.assert_allclose(C @ sp.inertia @ C.T, sc.inertia, rtol=0,
                               atol=(ORTH + 4 * EPS) * np.abs(sc.inertia).max())
    # v -> C^T v -> C (C^T v): C C^T = Id to ORTH, two products of three terms: 3 eps of |v|
    for w, wp in zip(sc.wheels, sp.wheels, strict=True):
        np.testing.assert_allclose(C @ wp.axis, w.axis, rtol=0, atol=ORTH + 3 * EPS)
    np.testing.assert_allclose(C @ sp.cmgs[0].spin_axis, sc.cmgs[0].spin_axis, rtol=0,
                               atol=ORTH + 3 * EPS)
    np.testing.assert_allclose(C @ sp.damper.rate, sc.damper.rate, rtol=0,
                               atol=(ORTH + 3 * EPS) * np.linalg.norm(sc.damper.rate))
    bt = [t for t in sp.torques if isinstance(t, polhode.BodyTorque)][0]
    np.testing.assert_allclose(C @ bt.torque, [0.002, 0.0, -0.001], rtol=0,
                               atol=(ORTH + 3 * EPS) * np.linalg.norm([0.002, 0.0, -0.001]))
    assert sp.torques[0] is sc.torques[0] and sp.torques[1] is sc.torques[1]   # N-frame ones


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_frame_invariants_agree_for_random_bodies(seed):
    rng = np.random.default_rng(seed)
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    moments = np.sort(rng.uniform(5.0, 50.0, 3))
    moments[2] = min(moments[2], moments[0] + moments[1] - 0.1)      # triangle inequality
    I = R @ np.diag(moments) @ R.T
    sc = polhode.Spacecraft((I + I.T) / 2)
    w0 = rng.normal(scale=0.5, size=3)
    p = polhode.simulate(sc, w0, 4.0, method="rk4", dt=0.01, sample_dt=1.0)
    b = polhode.simulate(sc, w0, 4.0, method="rk4", dt=0.01, sample_dt=1.0, axes="body")
    # not pinned: per step each run rounds w once more (an ulp), T is conserved so those add
    # up, 2 eps of T a step over 400 steps; the rotation back by C_BP adds 2 ORTH
    np.testing.assert_allclose(p.energy(), b.energy(), rtol=2 * (400 * EPS + ORTH))
    np.testing.assert_allclose(p.angular_momentum("inertial"), b.angular_momentum("inertial"),
                               rtol=0, atol=1e-12 * np.abs(sc.inertia @ w0).max())


def test_bad_axes_is_named():
    with pytest.raises(ValueError, match="axes"):
        polhode.simulate([10, 20, 30], [0.1, 0, 0], 1.0, method="rk4", axes="orbit")


# ------------------------------------------------------------------ renormalisation
@settings(max_examples=300, deadline=None)
@given(d=st.floats(-0.999e-8, 0.999e-8))
def test_unit_scale_is_one_over_sqrt_to_an_ulp(d):
    s = 1.0 + d
    # 1 - d/2 (d/2 exact; 3 d^2 / 8 < 4e-17 off 1/sqrt(s), then one rounding) and 1.0 / sqrt(s)
    # (two roundings) differ by < 3.1e-16 for s < 1, both on the grid 2.2e-16 above 1, and by
    # < 2.6e-16 for s > 1, on the grid 1.1e-16 below: at most 2.2e-16 either way. Correctly
    # rounded operations only: the same bits on every machine
    assert abs(unit_scale(s) - 1.0 / math.sqrt(s)) <= 2.3e-16


@pytest.mark.parametrize("s", [0.5, 0.999, 1.0 + 2e-8, 1.3, 4.0])
def test_unit_scale_far_from_one_is_exact(s):
    assert unit_scale(s) == 1.0 / math.sqrt(s)      # pinned: unit_scale returns this expression


def test_renormalised_quaternion_stays_unit_over_long_runs():
    traj = polhode.simulate(FULL, [0.3, 1.5, -0.7], 2000.0, method="rk4", dt=0.02,
                            sample_dt=10.0)
    # the output q is q / |q| (Trajectory.from_states): within 4u of unit length (four squares,
    # a square root, a division), and this norm rounds 3u more: 7u = 3.5 eps
    assert np.max(np.abs(np.linalg.norm(traj.q, axis=1) - 1.0)) < 4 * EPS


@pytest.mark.parametrize("principal", [False, True])      # the general and the rigid kernel
def test_the_kernels_own_quaternion_stays_unit_over_long_runs(principal):
    """The kernels' raw samples, before Trajectory.from_states divides q by its norm again (so
    that a broken renormalisation in a kernel cannot hide behind the output's)."""
    from polhode import planning
    from polhode._jit import call

    sc = polhode.Spacecraft(FULL)
    plan = planning.rk4(sc, np.array([1.0, 0.0, 0.0, 0.0]), np.array([0.3, 1.5, -0.7]),
                        principal)
    assert plan.name == ("rigid" if principal else "general")
    n, stride = 100_000, 500
    out_t, out_y = np.empty(n // stride + 2), np.empty((n // stride + 2, plan.y0.size))
    rows = call(plan.kernel, plan.y0, 0.02, n, 0.02, stride, *plan.params, out_t, out_y)
    # q = nq r, nq = 1 - d/2 from a sum of four squares (1.5u), one rounding of nq and of each
    # product: 3.5u; numpy's norm 3u more: 6.5u < 4 eps, at every sample of 10^5 steps
    q = out_y[:rows, 0:4]
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1.0)) < 4 * EPS


# ------------------------------------------------------------------ orbit-phase table
@settings(max_examples=50, deadline=None)
@given(n=st.floats(1e-5, 2e-2), dt=st.floats(1e-3, 60.0), k=st.integers(0, 10**6))
def test_stage_directions_match_direct_trigonometry(n, dt, k):
    table = orbit_table(n, dt, 1)
    assert table.shape == (2 * ANCHOR_STEPS + 1, 2)
    anchor = (k // ANCHOR_STEPS) * ANCHOR_STEPS
    ta = anchor * dt
    i = k - anchor
    got = stage_directions(math.sin(n * ta), math.cos(n * ta), table, 2 * i)
    want = direct_directions(n, ta + i * dt, dt)
    # not pinned (other operations, libm): the arguments differ by 2u (anchor n ta), 4u (n (t +
    # h)) and 3u (the table's angle) of the phase, 4.5 eps of it; sin, cos and the rotation by
    # the table round about 3 eps more
    phase = n * (k + 1) * dt
    np.testing.assert_allclose(got, want, rtol=0, atol=EPS * (3.0 + 4.5 * phase))


def test_gravity_gradient_run_equals_direct_phase_to_roundoff():
    """The whole RK4 gravity-gradient run against DOP853 with the direct phase (rhs) at tight
    tolerance, over several anchor periods: the table changes nothing visible."""
    orbit = polhode.CircularOrbit(7.0e6)
    sc = polhode.Spacecraft([10.0, 12.0, 8.0], torques=[polhode.GravityGradient(orbit)])
    w0 = [0.001, -orbit.mean_motion, 0.0005]
    a = polhode.simulate(sc, w0, 3000.0, method="rk4", dt=1.0, sample_dt=100.0)
    b = polhode.simulate(sc, w0, 3000.0, rtol=1e-13, atol=1e-16, sample_dt=100.0)
    np.testing.assert_allclose(a.omega, b.omega, rtol=0, atol=1e-13)


# ------------------------------------------------------------------ diagonal shape bits
def test_shape_bits_follow_the_matrices():
    diag = pack(polhode.Spacecraft([10.0, 30.0, 20.0])).structure
    assert diag & L.DIAGONAL_INERTIA and diag & L.DIAGONAL_MASS
    full = pack(polhode.Spacecraft(FULL)).structure
    assert not full & (L.DIAGONAL_INERTIA | L.DIAGONAL_MASS)
    off = pack(polhode.Spacecraft([10.0, 30.0, 20.0],
                             wheels=[polhode.Wheel([0.6, 0.8, 0], 0.5, law="free")])).structure
    assert off & L.DIAGONAL_INERTIA and not off & L.DIAGONAL_MASS


def test_diagonal_bits_give_the_same_numbers():
    """Dropping the zero products is exact (a x + 0 y = a x): DOP853 with and without the bits,
    bit for bit, on a body with a fuel ball and a wheel on a principal axis."""
    sc = polhode.Spacecraft([10.0, 30.0, 20.0], wheels=[polhode.Wheel([0, 1, 0], 0.5, 2.0)],
                            damper=polhode.FuelBall(1.0, 0.4))
    m = pack(sc)
    plain = m._replace(structure=m.structure & ~(L.DIAGONAL_INERTIA | L.DIAGONAL_MASS))
    y0 = sc.initial_state(np.array([1.0, 0, 0, 0]), np.array([0.2, 0.5, -0.1]))
    t_out = np.linspace(0.0, 20.0, 11)
    outs = []
    for model in (m, plain):
        out = np.empty((11, y0.size))
        call(dop853, y0, 20.0, t_out, 1e-10, 1e-12, np.inf, 10**6, *model, out,
             np.zeros(4, dtype=np.int64), np.zeros(3), 2.0, literal=(11,))
        outs.append(out)
    np.testing.assert_array_equal(outs[0], outs[1])   # pinned: the dropped terms are exact 0


def test_batch_varying_a_diagonal_base_into_full_tensors_uses_the_full_products():
    """The diagonal bits are recomputed from every run's parameters: a diagonal base model whose
    runs get full tensors must not take the diagonal branch."""
    base = polhode.Spacecraft([40.0, 60.0, 50.0])
    rng = np.random.default_rng(5)
    tensors = np.array(FULL) + np.array([np.diag(rng.normal(0, 0.5, 3)) for _ in range(3)])
    w = rng.normal(scale=0.4, size=(3, 3))
    res = batch.simulate(base, w, 3.0, dt=0.01, vary={"inertia": tensors})
    for r in range(3):
        traj = polhode.simulate(replace(base, inertia=tensors[r]), w[r], 3.0, method="rk4",
                                dt=0.01, sample_dt=1.0, axes="body")
        # pinned: rk4_run and rk4 share one step (integrators.rk4.rk4_step)
        np.testing.assert_array_equal(res.final_omega[r], traj.omega[-1])


# ------------------------------------------------------------------ energy budget off
@pytest.mark.slow
def test_energy_budget_off_leaves_the_other_states_bit_for_bit():
    """The accumulators never feed back into the dynamics: without them RK4 gives the same
    numbers for every other state (each component's update uses its own stages only)."""
    sc = every_device()
    off = replace(sc, energy_budget=False)
    assert sc.accumulates and not off.accumulates
    assert off.state_size() == sc.state_size() - 3
    kw = dict(method="rk4", dt=0.01, sample_dt=0.5)
    a = polhode.simulate(sc, [0.05, -0.2, 0.3], 5.0, **kw)
    b = polhode.simulate(off, [0.05, -0.2, 0.3], 5.0, **kw)
    assert b.work is None
    for name in ("q", "omega", "wheel_speed", "gimbal_angle", "damper_rate"):   # pinned
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    np.testing.assert_array_equal(a.energy(), b.energy())
    with pytest.raises(ValueError, match="energy_budget=False"):
        b.motor_work()
    d = polhode.simulate(off, [0.05, -0.2, 0.3], 5.0, sample_dt=0.5)        # dop853 too
    np.testing.assert_allclose(d.omega, a.omega, rtol=0, atol=1e-8)
    rb = batch.simulate(off, [[0.05, -0.2, 0.3]], 5.0, dt=0.01)
    np.testing.assert_array_equal(rb.final_omega[0],      # pinned: rk4_run and rk4 share one step
                                  polhode.simulate(off, [0.05, -0.2, 0.3], 5.0, axes="body",
                                                   **kw).omega[-1])


def test_energy_budget_must_be_a_bool():
    with pytest.raises(ValueError, match="energy_budget"):
        polhode.Spacecraft([10, 20, 25], energy_budget="no")


# ------------------------------------------------------------------ free wheels, absolute rate
def wheels_and_damper(budget=True):
    """Two free wheels (one off every principal axis) beside a held, a viscous wheel, a fuel
    ball and both constant torques: the free wheels go absolute, the others keep Omega."""
    return polhode.Spacecraft(
        FULL, wheels=[polhode.Wheel([0, 0, 1], 0.6, 100.0, law="free"),
                      polhode.Wheel([0.6, 0.8, 0], 0.3, -40.0, law="free"),
                      polhode.Wheel([0, 1, 0], 0.5, 5.0),
                      polhode.Wheel([1, 0, 0], 0.4, 3.0, law="viscous", friction=0.02)],
        damper=polhode.FuelBall(2.0, 1.5, rate=[0.01, -0.02, 0.03]),
        torques=[polhode.BodyTorque([0.002, 0.0, -0.001]), polhode.InertialTorque([0, 0.01, 0])],
        energy_budget=budget)


@pytest.mark.parametrize("budget", [True, False])
def test_free_wheels_by_absolute_rate_equal_body_axes_to_roundoff(budget):
    sc = wheels_and_damper(budget)
    form = principal_form(sc)
    assert form.free == [0, 1] and not form.zero_budget
    laws = form.model.ipar[E.I_HEADER::W.WI_SIZE][:4].tolist()
    assert laws == [W.LAW_ABSOLUTE, W.LAW_ABSOLUTE, W.LAW_SPEED, W.LAW_TORQUE]
    assert form.model.structure & L.DIAGONAL_INERTIA          # I - sum_free I_R e e^T in P
    kw = dict(method="rk4", dt=0.01, sample_dt=0.5)
    p = polhode.simulate(sc, [0.05, -0.2, 0.3], 10.0, **kw)
    b = polhode.simulate(sc, [0.05, -0.2, 0.3], 10.0, axes="body", **kw)
    yp, yb = outputs(p), outputs(b)
    assert yp.shape == yb.shape and p.info["axes"] == "principal"
    np.testing.assert_allclose(yp, yb, rtol=0, atol=1e-12 * np.abs(yb).max())
    # the free wheels' axial momentum I_R (e.w + Omega) is a constant of the motion (u = 0)
    for i in (0, 1):
        w = sc.wheels[i]
        h = w.inertia * (p.omega @ w.axis + p.wheel_speed[:, i])
        # the absolute rate y is exactly constant; Omega = y - e.w and e.w + Omega round y and
        # e.w (|w| << |y|) a few times: a few eps of |y|
        np.testing.assert_allclose(h, h[0], rtol=1e-14)


def test_free_wheels_only_keep_an_exactly_zero_energy_budget():
    """No power flows anywhere (free wheels, no torque, no damper): the three integrals stay
    exactly 0 in RK4, so the fast path integrates without them and says 0."""
    sc = polhode.Spacecraft(FULL, wheels=[polhode.Wheel([0, 0, 1], 0.6, 100.0, law="free"),
                                          polhode.Wheel([1, 0, 0], 0.2, -30.0, law="free")])
    assert sc.accumulates and principal_form(sc).zero_budget
    kw = dict(method="rk4", dt=0.01, sample_dt=0.5)
    p = polhode.simulate(sc, [0.2, 0.1, 0.5], 20.0, **kw)
    b = polhode.simulate(sc, [0.2, 0.1, 0.5], 20.0, axes="body", **kw)
    np.testing.assert_array_equal(p.work, b.work)        # pinned: exact zeros on both paths
    assert not np.any(b.work)
    # not pinned: 2000 steps of another arithmetic, each rounding every state once more (an
    # ulp of it): 2000 eps of each column's size (the body axes integrate Omega ~ 100 rad/s)
    yp, yb = outputs(p), outputs(b)
    assert np.all(np.abs(yp - yb) <= 2000 * EPS * np.abs(yb).max(axis=0))
    off = polhode.simulate(replace(sc, energy_budget=False), [0.2, 0.1, 0.5], 20.0, **kw)
    # pinned: zero_budget integrates this same model, energy_budget=False, in the same kernel
    np.testing.assert_array_equal(off.omega, p.omega)
    np.testing.assert_array_equal(off.wheel_speed, p.wheel_speed)
    T = p.energy()
    np.testing.assert_allclose(T, T[0], rtol=1e-11)          # RK4 truncation over 2000 steps


def test_free_wheel_with_gravity_gradient_keeps_omega():
    """Gravity gradient reads the inertia itself: free wheels keep Omega there, P are the
    principal axes of I, and the two descriptions still agree."""
    sc = polhode.Spacecraft(FULL, wheels=[polhode.Wheel([0, 0, 1], 0.6, 100.0, law="free")],
                            torques=[polhode.GravityGradient(polhode.CircularOrbit(7.0e6))])
    form = principal_form(sc)
    assert form.free == [] and form.model.ipar[E.I_HEADER] == W.LAW_TORQUE
    kw = dict(method="rk4", dt=0.05, sample_dt=5.0)
    p = polhode.simulate(sc, [0.01, -0.02, 0.03], 200.0, **kw)
    b = polhode.simulate(sc, [0.01, -0.02, 0.03], 200.0, axes="body", **kw)
    np.testing.assert_allclose(outputs(p), outputs(b), rtol=0,
                               atol=1e-12 * np.abs(outputs(b)).max())
    with pytest.raises(ValueError, match="absolute_inertia"):
        pack(sc, absolute_inertia=np.eye(3))


def test_diagonal_body_with_a_free_wheel_takes_the_absolute_form():
    sc = polhode.Spacecraft([10.0, 30.0, 20.0],
                            wheels=[polhode.Wheel([0, 0.6, 0.8], 0.5, 50.0, law="free")])
    assert principal_form(sc) is not None
    kw = dict(method="rk4", dt=0.01, sample_dt=0.5)
    p = polhode.simulate(sc, [0.1, 0.2, 0.3], 5.0, **kw)
    b = polhode.simulate(sc, [0.1, 0.2, 0.3], 5.0, axes="body", **kw)
    np.testing.assert_allclose(outputs(p), outputs(b), rtol=0,
                               atol=1e-12 * np.abs(outputs(b)).max())
    ref = polhode.simulate(sc, [0.1, 0.2, 0.3], 5.0, rtol=1e-13, atol=1e-15, sample_dt=0.5)
    np.testing.assert_allclose(p.wheel_speed, ref.wheel_speed, rtol=0, atol=1e-8)


def test_rk4_runs_as_plain_python_with_the_jit_disabled():
    """NUMBA_DISABLE_JIT=1 (debugging, line coverage) runs the same kernels as Python, the
    stack scratch arrays included, and gives the compiled result to round-off."""
    import subprocess
    import sys

    code = ("import polhode\n"
            "sc = polhode.Spacecraft([[15, 1, 0], [1, 30, 0], [0, 0, 20]], wheels=[polhode.Wheel("
            "[0, 0, 1], 0.05, 100.0, law='free')], torques=[polhode.BodyTorque([0, 0.01, 0])])\n"
            "print(repr(polhode.simulate(sc, [0.2, 0.1, 0.5], 1.0, method='rk4', dt=0.1, "
            "sample_dt=0.5).omega[-1].tolist()))\n")
    env = dict(__import__("os").environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=120, check=True).stdout
    sc = polhode.Spacecraft([[15, 1, 0], [1, 30, 0], [0, 0, 20]],
                            wheels=[polhode.Wheel([0, 0, 1], 0.05, 100.0, law="free")],
                            torques=[polhode.BodyTorque([0, 0.01, 0])])
    ref = polhode.simulate(sc, [0.2, 0.1, 0.5], 1.0, method="rk4", dt=0.1, sample_dt=0.5)
    # the same source interpreted (fma by fma_python): at most 10 steps' round-off, 10 eps
    np.testing.assert_allclose(eval(out), ref.omega[-1], rtol=1e-14)


def test_dead_accumulators_are_skipped_without_changing_a_bit():
    """Motor work is identically 0 without held wheels, CMGs or commanded torques (a shape
    bit): the single-run RK4 skips its updates, the batch kernel does them; both end with the
    same bits in every state, the three integrals included."""
    sc = polhode.Spacecraft(FULL, wheels=[polhode.Wheel([1, 0, 0], 0.4, 3.0, law="viscous",
                                                        friction=0.02)],
                            torques=[polhode.BodyTorque([0.002, 0.0, -0.001])])
    assert pack(sc).structure & L.NO_MOTOR_POWER and not pack(sc).structure & L.NO_DISSIPATION
    w0 = [0.05, -0.2, 0.3]
    traj = polhode.simulate(sc, w0, 5.0, method="rk4", dt=0.01, sample_dt=0.5, axes="body")
    res = batch.simulate(sc, [w0], 5.0, dt=0.01)
    final = np.concatenate([traj.q[-1], traj.omega[-1], traj.wheel_speed[-1], traj.work[-1]])
    # pinned: the same operations in the same order, and the skipped updates add exact zeros
    np.testing.assert_array_equal(res.final_state[0], final)
    assert traj.work[-1, 0] == 0.0 and traj.work[-1, 2] > 0.0
