"""RK4 for the rigid body in principal axes (core/rk4_rigid.py): Euler's equations per axis,
the gravity-gradient direction by the quaternion sandwich, half-rate quaternion stages, the
rates divided by s_i with gravity gradient, the external power from w . I w'.

Independent truths: the general right-hand side of core/dynamics.py integrated by the general
RK4 kernel (the same method, other arithmetic: agreement to round-off), numpy's Euler
equations with the torque ``3 n^2 c x (I c)`` and the DCM of the quaternion, DOP853, and the
conserved |H| and T of the torque-free body.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polhode
from polhode._jit import call
from polhode.attitude import quat_to_dcm
from polhode.integrators import rk4_rigid as R
from polhode.integrators.rk4 import rk4
from polhode.planning import pack, principal_form

ORBIT = polhode.CircularOrbit(7.0e6)
FULL = [[15.0, 1.0, -0.5], [1.0, 30.0, 2.0], [-0.5, 2.0, 20.0]]
EPS = np.finfo(float).eps


def roundoff(steps, scale):
    """Bound on two RK4 runs of the same equations in other arithmetic (not pinned: the two
    kernels round other operations): each step ends in the rounding of ``y + h k`` on each side,
    an ulp of ``|y| <= scale``, the increments themselves a few roundings of ``|h k| << |y|``;
    away from a separatrix these add up without growth: ``steps eps scale``."""
    return steps * EPS * scale


def general(sc, omega0, t_final, dt, sample_dt, q0=(1.0, 0.0, 0.0, 0.0)):
    """The general kernel on the same principal-axes model (samples in P)."""
    form = principal_form(sc)
    model = form.model if form is not None else pack(sc)
    from polhode.planning import rotate_state as _rotate_state
    from polhode.simulation import fixed_step_schedule
    y0 = sc.initial_state(np.asarray(q0, float), np.asarray(omega0, float))
    if form is not None:
        y0 = _rotate_state(sc, y0, form.Q, form.C_BP)
    dt, n, last, stride = fixed_step_schedule(t_final, dt, sample_dt, True)
    rows_max = (n - 1) // stride + 2
    out_t, out_y = np.empty(rows_max), np.empty((rows_max, y0.size))
    rows = call(rk4, y0, dt, n, last, stride, *model, out_t, out_y, literal=(9,))
    if form is not None:
        out_y = _rotate_state(sc, out_y[:rows], form.Qt, form.C_BP.T)
    return out_t[:rows], out_y[:rows]


@pytest.mark.parametrize("torques", [
    (), (polhode.GravityGradient(ORBIT),), (polhode.BodyTorque([1e-4, 0.0, -2e-4]),),
    (polhode.GravityGradient(ORBIT), polhode.BodyTorque([1e-4, 0.0, -2e-4]))])
@pytest.mark.parametrize("budget", [True, False])
def test_rigid_kernel_equals_the_general_kernel_to_roundoff(torques, budget):
    sc = polhode.Spacecraft(FULL, torques=torques, energy_budget=budget)
    w0 = [0.02, -0.011, 0.03]
    # t_final not a multiple of dt: the shorter last step too
    p = polhode.simulate(sc, w0, 1000.05, method="rk4", dt=0.1, sample_dt=10.0)
    assert p.info["kernel"] == "rigid" and p.info["axes"] == "principal"
    t, y = general(sc, w0, 1000.05, 0.1, 10.0)
    # pinned: both kernels take a sample's time as the product (k + 1) dt (core/rk4.time_after)
    np.testing.assert_array_equal(p.t, t)
    n = p.info["steps"]
    np.testing.assert_allclose(p.q, y[:, 0:4], rtol=0, atol=roundoff(n, 1.0))
    np.testing.assert_allclose(p.omega, y[:, 4:7], rtol=0,
                               atol=roundoff(n, np.abs(y[:, 4:7]).max()))
    assert not np.array_equal(p.omega, y[:, 4:7])       # another arithmetic, not the same code
    if sc.accumulates:
        np.testing.assert_allclose(p.work, y[:, 7:10], rtol=0, atol=1e-15 + 1e-12 * np.abs(
            y[:, 7:10]).max())
        assert not np.any(p.work[:, [0, 2]])   # pinned: no motor, no dissipation, never updated
    else:
        assert p.work is None


@pytest.mark.parametrize("body_torque", [True, False])
@pytest.mark.parametrize("budget", [True, False])
def test_axisymmetric_body_in_gravity_gradient_equals_the_general_kernel(budget, body_torque):
    """``s_3 = 0``: the stages carry the rates themselves (not ``w_i' / s_i``), and the power is
    ``sum I_i w_i w_i'``; an asymmetric body takes the scaled form."""
    from polhode.integrators.rk4_rigid import SCALED, plan
    torques = (polhode.GravityGradient(ORBIT),) + (
        (polhode.BodyTorque([1e-4, 3e-5, -2e-4]),) if body_torque else ())
    sym = polhode.Spacecraft([20.0, 20.0, 12.0], torques=torques, energy_budget=budget)
    asym = polhode.Spacecraft(FULL, torques=torques, energy_budget=budget)
    w0 = [0.02, -0.011, 0.03]
    for sc, scaled in ((sym, False), (asym, True)):
        form = principal_form(sc)
        model = form.model if form is not None else pack(sc)
        assert bool(plan(model, sc.initial_state(np.array([1.0, 0, 0, 0]), w0))[1] & SCALED) \
            == scaled
    p = polhode.simulate(sym, w0, 1000.05, method="rk4", dt=0.1, sample_dt=10.0)
    assert p.info["kernel"] == "rigid"
    t, y = general(sym, w0, 1000.05, 0.1, 10.0)
    n = p.info["steps"]
    np.testing.assert_allclose(p.q, y[:, 0:4], rtol=0, atol=roundoff(n, 1.0))
    np.testing.assert_allclose(p.omega, y[:, 4:7], rtol=0,
                               atol=roundoff(n, np.abs(y[:, 4:7]).max()))
    if budget:
        np.testing.assert_allclose(p.work, y[:, 7:10], rtol=0, atol=1e-15 + 1e-12 * np.abs(
            y[:, 7:10]).max())


def test_a_single_short_step_equals_the_general_kernel():
    """``t_final = dt``: only the peeled last step, with its own weights and direct directions
    (gravity gradient, body torque, energy budget; the scaled form)."""
    sc = polhode.Spacecraft(FULL, torques=[polhode.GravityGradient(ORBIT),
                                           polhode.BodyTorque([1e-4, 0.0, -2e-4])])
    w0 = [0.02, -0.011, 0.03]
    p = polhode.simulate(sc, w0, 7.0, method="rk4", dt=7.0, sample_dt=7.0)
    assert p.info["kernel"] == "rigid" and p.info["steps"] == 1
    t, y = general(sc, w0, 7.0, 7.0, 7.0)
    np.testing.assert_array_equal(p.t, t)
    eps = np.finfo(float).eps                            # one step: a few roundings apart
    np.testing.assert_allclose(p.q, y[:, 0:4], rtol=0, atol=4 * eps)
    np.testing.assert_allclose(p.omega, y[:, 4:7], rtol=0, atol=8 * eps * np.abs(y[:, 4:7]).max())
    # The work is not a few roundings of itself: the rigid kernel's power sum_i I_i w_i w_i'
    # holds the gyroscopic terms (I_j - I_k) w_1 w_2 w_3, which cancel only to their rounding
    # (module docstring of core/rk4_rigid), and the general kernel's w . M rounds otherwise.
    # Per stage each power is within a few eps of S = sum of |terms| <= 3 (I_max - I_min) |w|
    # (|w|^2 + 3 n^2) + |w| |M_B| (|c| = 1, |y_i| <= 3 n^2), and the step's work weighs the
    # four stages by h in all: |difference| <= 16 eps h S + 4 eps |work|. (An earlier bound of
    # 8 eps |work| held on an Intel machine and failed on an AMD one, 9 eps: the rounding of a
    # cancelling sum follows the last bits of its inputs, and those can be the CPU's, e.g. the
    # principal axes from LAPACK, whose kernels OpenBLAS picks per processor.)
    moments = np.linalg.eigvalsh(np.asarray(FULL))
    wmax = np.linalg.norm(p.omega, axis=1).max()
    S = (3 * (moments[-1] - moments[0]) * wmax * (wmax**2 + 3 * ORBIT.mean_motion**2)
         + wmax * np.linalg.norm([1e-4, 0.0, -2e-4]))
    np.testing.assert_allclose(p.work, y[:, 7:10], rtol=0,
                               atol=16 * eps * 7.0 * S + 4 * eps * np.abs(y[:, 7:10]).max())
    assert p.work[-1, 1] != 0.0


def test_scaled_form_needs_a_finite_torque_per_inertia_difference():
    """``M_Bi / (I_j - I_k)`` overflowing (moments equal but for the last bits) keeps the
    unscaled form."""
    from polhode.integrators.rk4_rigid import P_ES, SCALED, plan
    I1 = 20.0
    I2 = np.nextafter(I1, 30.0)
    sc = polhode.Spacecraft([I1, I2, 12.0], torques=[polhode.GravityGradient(ORBIT),
                                                      polhode.BodyTorque([0.0, 0.0, 1e300])])
    form = principal_form(sc)
    model = form.model if form is not None else pack(sc)
    par, flags = plan(model, sc.initial_state(np.array([1.0, 0, 0, 0]), [0.0, 0.0, 0.0]))
    assert not np.all(np.isfinite(par[P_ES:P_ES + 3])) and not flags & SCALED
    ok = polhode.Spacecraft([I1, 25.0, 12.0], torques=[polhode.GravityGradient(ORBIT)])
    form = principal_form(ok)
    par, flags = plan(form.model if form is not None else pack(ok),
                      ok.initial_state(np.array([1.0, 0, 0, 0]), [0.0, 0.0, 0.0]))
    assert flags & SCALED


def test_gravity_gradient_at_a_coarse_step_equals_the_general_kernel_to_roundoff():
    """400 steps per orbit: RK4's stage quaternions are off the unit sphere by ~1e-6, where the
    two kernels must still evaluate the same function (``C_BN`` in its unit-quaternion form; a
    form homogeneous in ``q`` drifted by 4e-10 rad per orbit from it)."""
    sc = polhode.Spacecraft(FULL, torques=[polhode.GravityGradient(ORBIT)])
    w0 = [0.001, -ORBIT.mean_motion, 0.002]
    t_final = 3 * ORBIT.period + 7.0
    p = polhode.simulate(sc, w0, t_final, method="rk4", dt=15.0, sample_dt=150.0)
    assert p.info["kernel"] == "rigid"
    t, y = general(sc, w0, t_final, 15.0, 150.0)
    n = p.info["steps"]                  # 1167 steps: 2.6e-13, far below the 4e-10 rad drift
    np.testing.assert_allclose(p.q, y[:, 0:4], rtol=0, atol=roundoff(n, 1.0))
    np.testing.assert_allclose(p.omega, y[:, 4:7], rtol=0,
                               atol=roundoff(n, np.abs(y[:, 4:7]).max()))


def test_torque_free_body_keeps_momentum_and_energy():
    sc = polhode.Spacecraft(FULL)
    p = polhode.simulate(sc, [0.2, 0.1, 0.5], 200.0, method="rk4", dt=0.01, sample_dt=1.0)
    assert p.info["kernel"] == "rigid"
    T = p.energy()
    H = np.linalg.norm(p.angular_momentum("inertial"), axis=1)
    np.testing.assert_allclose(T, T[0], rtol=1e-11)            # RK4 truncation, dt = 0.01 s
    np.testing.assert_allclose(H, H[0], rtol=1e-11)
    # the output q is q / |q| (Trajectory.from_states): within 4u of unit length (a sum of four
    # squares, a square root, a division), and this norm rounds 3u more: 7u = 3.5 eps
    np.testing.assert_allclose(np.linalg.norm(p.q, axis=1), 1.0, rtol=0, atol=4 * EPS)
    ref = polhode.simulate(sc, [0.2, 0.1, 0.5], 200.0, rtol=1e-13, atol=1e-15, sample_dt=1.0)
    np.testing.assert_allclose(p.omega, ref.omega, rtol=0, atol=1e-8)


def test_other_models_take_the_general_kernel():
    for sc in (polhode.Spacecraft(FULL, torques=[polhode.InertialTorque([0, 0.01, 0])]),
               polhode.Spacecraft(FULL, wheels=[polhode.Wheel([0, 0, 1], 0.1, 10.0,
                                                              law="viscous", friction=1e-3)]),
               polhode.Spacecraft(FULL, damper=polhode.FuelBall(1.0, 0.5),
                                  torques=[polhode.GravityGradient(ORBIT)])):
        p = polhode.simulate(sc, [0.1, 0.2, 0.3], 5.0, method="rk4", dt=0.01, sample_dt=1.0)
        assert p.info["kernel"] == "general"
    b = polhode.simulate(polhode.Spacecraft(FULL), [0.1, 0.2, 0.3], 5.0, method="rk4", dt=0.01,
                         sample_dt=1.0, axes="body")
    assert b.info["kernel"] == "general"


def test_the_rigid_kernel_takes_only_the_structures_on_its_allow_list():
    """A model bit the rigid kernel does not know (a model added later) sends the model to the
    general kernel, whatever else it has: the gate is an allow list, not a reject list."""
    from polhode.core import layout as L

    model = pack(polhode.Spacecraft([1.0, 2.0, 3.0]))
    y0 = polhode.Spacecraft([1.0, 2.0, 3.0]).initial_state([1, 0, 0, 0], [0.1, 0.2, 0.3])
    assert R.plan(model, y0) is not None
    known = {getattr(L, n) for n in dir(L) if n.startswith("BIT_")}
    for bit in sorted(set(range(16, 32)) - known) + [L.CMG_SHIFT, L.BIT_DEVICES,
                                                    L.BIT_INERTIAL_TORQUE, L.BIT_ELLIPTIC]:
        assert R.plan(model._replace(structure=model.structure | (1 << bit)), y0) is None, bit
    assert R.plan(model._replace(structure=model.structure & ~L.DIAGONAL_MASS), y0) is None


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scaled=st.booleans(),
       symmetric=st.sampled_from([None, 0, 1, 2]))
def test_rates_match_euler_equations_and_the_dcm(seed, scaled, symmetric):
    """One evaluation of the per-axis right-hand side against numpy: ``I w' = M - w x I w``
    with ``M = M_B + 3 n^2 c x (I c)``, ``c = C_BN a3_N``; ``g = 2 q'``; ``W_ext' = M . w``
    (``_rates`` forms it as ``sum I_i w_i w_i'``); with ``SCALED``, ``w_i' / s_i``. Also for an
    axisymmetric body (``s_i = 0`` about its axis, so never ``SCALED``)."""
    rng = np.random.default_rng(seed)
    moments = rng.uniform(5.0, 50.0, 3)
    if symmetric is not None:
        moments[(symmetric + 1) % 3] = moments[(symmetric + 2) % 3]
        scaled = False
    mb = rng.normal(scale=1e-3, size=3)
    n = rng.uniform(1e-4, 2e-3)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w = rng.normal(scale=0.1, size=3)
    phi = rng.uniform(0, 2 * np.pi)
    par = R.parameters(moments, mb, n)
    # 2 sqrt(3 n n) against 2 sqrt(3) n: 2u a side, correctly rounded operations only
    assert par[R.P_L] == pytest.approx(2 * np.sqrt(3) * n, rel=4 * EPS, abs=0)
    an1, an3 = -np.sin(phi) * par[R.P_L], np.cos(phi) * par[R.P_L]      # lambda a3_N
    flags = R.GG | R.ACC | R.TORQUE | (R.SCALED if scaled else 0)
    out = R._rates(*q, *w, 0.0, 0.0, 0.0, tuple(par), an1, an3, flags, *q, 1.0, False)
    I = np.diag(moments)
    c = quat_to_dcm(q) @ np.array([-np.sin(phi), 0.0, np.cos(phi)])      # C_BN a3_N
    M = mb + 3 * n * n * np.cross(c, I @ c)
    wdot = np.linalg.solve(I, M - np.cross(w, I @ w))
    qdot = 0.5 * np.array([-q[1:] @ w, *(q[0] * w + np.cross(q[1:], w))])
    s = par[R.P_S:R.P_S + 3]
    if symmetric is not None:
        assert s[symmetric] == 0.0
    gyro = np.abs(s * np.roll(w, -1) * np.roll(w, -2))
    # numpy's cross products round I_j w_j w_k and I_k w_j w_k apart, also where s_i = 0
    scale = (np.abs(wdot).max() + np.abs(M / moments).max()
             + moments.max() / moments.min() * (np.abs(w).max() ** 2 + 3 * n * n))
    # (numpy's DCM, matmul and solve round per processor: a dozen roundings of terms <= scale)
    rates = np.array(out[4:7]) * (s if scaled else 1.0)
    np.testing.assert_allclose(rates, wdot, rtol=0, atol=1e-14 * scale)
    # each component sums three products q_j w_k, |q| = 1: 3u of |w| on each side, halved
    np.testing.assert_allclose(np.array(out[0:4]) / 2, qdot, rtol=0,
                               atol=2 * EPS * np.linalg.norm(w))
    # the power: exact but for the rounding of the terms that cancel (the gyroscopic ones)
    bound = 1e-14 * (np.abs(M @ w) + np.sum(moments * np.abs(w) * (gyro + np.abs(wdot))))
    np.testing.assert_allclose(out[7], M @ w, rtol=0, atol=bound)
    free = R._rates(*q, *w, 0.0, 0.0, 0.0, tuple(par), an1, an3, 0, *q, 1.0, False)
    # s_i w_j w_k (3u of |s_i| w^2) against (I_j w_j w_k - I_k w_k w_j) / I_i (about 6u of
    # (I_j + I_k) / I_i w^2): 9u of I_max / I_min |w|^2
    np.testing.assert_allclose(free[4:7], np.linalg.solve(I, -np.cross(w, I @ w)), rtol=0,
                               atol=5 * EPS * moments.max() / moments.min() * np.abs(w).max() ** 2)
    assert free[7] == 0.0                          # pinned: without ACC the power is the literal 0


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), d=st.floats(-1e-8, 1e-8), axisymmetric=st.booleans())
def test_first_stage_rate_from_the_raw_quaternion(seed, d, axisymmetric):
    """The deferred renormalisation of ``_step``: the quaternion rate and the direction to the
    planet from the raw ``r`` (``|r|^2 = 1 + d``) scaled by ``nq`` equal those at ``q = nq r``
    to round-off."""
    from polhode.integrators.rk4 import unit_scale
    rng = np.random.default_rng(seed)
    moments = rng.uniform(5.0, 50.0, 3)
    if axisymmetric:                    # s_1 = 0: the unscaled rates and the power sum I w w'
        moments[2] = moments[1]
    par = tuple(R.parameters(moments, rng.normal(scale=1e-3, size=3), rng.uniform(1e-4, 2e-3)))
    r = rng.normal(size=4)
    r *= np.sqrt(1.0 + d) / np.linalg.norm(r)
    nq = unit_scale((r[0] * r[0] + r[1] * r[1]) + (r[2] * r[2] + r[3] * r[3]))
    q = nq * r
    w = rng.normal(scale=0.1, size=3)
    phi = rng.uniform(0, 2 * np.pi)
    flags = R.GG | R.ACC | R.TORQUE | (0 if axisymmetric else R.SCALED)
    a = (-np.sin(phi) * par[R.P_L], np.cos(phi) * par[R.P_L])
    deferred = np.array(R._rates(*q, *w, 0.0, 0.0, 0.0, par, *a, flags, *r, nq, True))
    direct = np.array(R._rates(*q, *w, 0.0, 0.0, 0.0, par, *a, flags, *q, 1.0, False))
    # not pinned (other operations): nq (Omega(w) r), 4u of |r| |w| = |w|, against Omega(w) q with
    # q = nq r rounded, 4u of |w|
    np.testing.assert_allclose(deferred[:4], direct[:4], rtol=0, atol=4 * EPS * np.linalg.norm(w))
    # the direction from r too: c(nq r) = a + nq^2 (c(r) - a), equal to round-off: c (|c| <=
    # lambda / 2) a few roundings of lambda apart, then each rate rounded two or three times
    # (magnitude <= scale), times |s_i| in the unscaled form: 4 max(1, |s|) eps scale
    sig = max(1.0, np.abs(par[R.P_S:R.P_S + 3]).max()) if axisymmetric else 1.0
    scale = (np.abs(w).max() ** 2 + par[R.P_L] ** 2 + np.abs(par[R.P_MU:R.P_MU + 3]).max()
             + np.abs(par[R.P_ES:R.P_ES + 3]).max())
    tol = 4 * sig * EPS * scale
    np.testing.assert_allclose(deferred[4:7], direct[4:7], rtol=0, atol=tol)
    # the power sum_i K_i w_i d_i (K_i = I_i, or I_j - I_k when scaled): those rates' bound, and
    # two roundings of each term
    weights = np.abs(par[R.P_JS:R.P_JS + 3] if not axisymmetric else moments) * np.abs(w)
    np.testing.assert_allclose(deferred[7], direct[7], rtol=0, atol=weights.sum() * (
        tol + 2 * EPS * np.abs(direct[4:7]).max()))



def test_first_stage_direction_scale_is_nq_squared():
    """The test above can tell ``nq^2`` from ``nq``: 1e-6 off the unit sphere, a direction scaled
    by ``nq`` (``gs = sqrt(nq)``) misses the rates by far more than the round-off allowed."""
    from polhode.integrators.rk4 import unit_scale
    par = tuple(R.parameters([10.0, 20.0, 30.0], [0.0, 0.0, 0.0], 1.0e-3))
    r = np.array([0.7, 0.1, -0.5, 0.5])
    r *= np.sqrt(1.0 + 1e-6) / np.linalg.norm(r)
    nq = unit_scale((r[0] * r[0] + r[1] * r[1]) + (r[2] * r[2] + r[3] * r[3]))
    q, w = nq * r, np.array([0.001, -0.002, 0.0015])
    a = (-0.6 * par[R.P_L], 0.8 * par[R.P_L])
    flags = R.GG | R.SCALED
    direct = np.array(R._rates(*q, *w, 0.0, 0.0, 0.0, par, *a, flags, *q, 1.0, False))
    right = np.array(R._rates(*q, *w, 0.0, 0.0, 0.0, par, *a, flags, *r, nq, True))
    wrong = np.array(R._rates(*q, *w, 0.0, 0.0, 0.0, par, *a, flags, *r, np.sqrt(nq), True))
    tol = 4 * EPS * (np.abs(w).max() ** 2 + par[R.P_L] ** 2)     # the bound of the test above
    assert np.abs(right[4:7] - direct[4:7]).max() < tol
    assert np.abs(wrong[4:7] - direct[4:7]).max() > 100 * tol


def test_gravity_gradient_equilibrium_is_kept():
    """The orbit frame is an equilibrium (slide 55): w = [0, -n, 0] at A = B, principal axes;
    the rigid kernel holds it to round-off over an orbit."""
    sc = polhode.Spacecraft([10.0, 20.0, 30.0], torques=[polhode.GravityGradient(ORBIT)],
                            energy_budget=False)
    n = ORBIT.mean_motion
    p = polhode.simulate(sc, [0.0, -n, 0.0], ORBIT.period, method="rk4", dt=1.0, sample_dt=60.0)
    assert p.info["kernel"] == "rigid"
    # an equilibrium of the equations, kept by RK4 to its truncation error (h n)^4 ~ 1e-12
    np.testing.assert_allclose(p.omega, np.tile([0.0, -n, 0.0], (len(p.t), 1)), rtol=0,
                               atol=1e-9 * n)
    t, y = general(sc, [0.0, -n, 0.0], ORBIT.period, 1.0, 60.0)
    np.testing.assert_allclose(p.omega, y[:, 4:7], rtol=0, atol=1e-12 * n)   # same RK4


def test_energy_budget_off_is_the_same_motion():
    sc = polhode.Spacecraft(FULL, torques=[polhode.GravityGradient(ORBIT),
                                           polhode.BodyTorque([1e-4, 0, 0])])
    kw = dict(method="rk4", dt=0.1, sample_dt=10.0)
    a = polhode.simulate(sc, [0.02, -0.011, 0.03], 500.0, **kw)
    b = polhode.simulate(replace(sc, energy_budget=False), [0.02, -0.011, 0.03], 500.0, **kw)
    # pinned: the accumulator never feeds the rates, so q and w take the same operations
    np.testing.assert_array_equal(a.omega, b.omega)
    np.testing.assert_array_equal(a.q, b.q)


# ------------------------------------------------------------------ gyrostat (constant h)
def body_axes(sc, w0, t_final, dt, sample_dt):
    return polhode.simulate(sc, w0, t_final, method="rk4", dt=dt, sample_dt=sample_dt,
                            axes="body")


def stacked(traj):
    parts = [traj.q, traj.omega, traj.wheel_speed]
    if traj.work is not None:
        parts.append(traj.work)
    return np.column_stack(parts)


@pytest.mark.parametrize("case", ["free", "free+torque+budget", "held, no budget", "mixed",
                                  "held+budget", "mixed+torque+budget"])
def test_gyrostat_kernel_equals_the_general_kernel_to_roundoff(case):
    free = [polhode.Wheel([0, 0, 1], 0.05, 104.7, law="free"),
            polhode.Wheel([0.6, 0.8, 0], 0.2, -30.0, law="free")]
    held = [polhode.Wheel([0, 1, 0], 0.3, 50.0)]
    sc = {"free": polhode.Spacecraft(FULL, wheels=free),
          "free+torque+budget": polhode.Spacecraft(FULL, wheels=free,
                                                   torques=[polhode.BodyTorque([1e-3, 0, 0])]),
          "held, no budget": polhode.Spacecraft([10.0, 20.0, 25.0], wheels=held,
                                                energy_budget=False),
          "mixed": polhode.Spacecraft(FULL, wheels=free + held, energy_budget=False),
          "held+budget": polhode.Spacecraft([10.0, 20.0, 25.0], wheels=held),
          "mixed+torque+budget": polhode.Spacecraft(
              FULL, wheels=free + held, torques=[polhode.BodyTorque([1e-3, 0, -2e-3])])}[case]
    w0 = [0.2, 0.1, 0.5]
    p = polhode.simulate(sc, w0, 50.0, method="rk4", dt=0.01, sample_dt=1.0)
    assert p.info["kernel"] == "rigid"
    b = body_axes(sc, w0, 50.0, 0.01, 1.0)
    assert b.info["kernel"] == "general"
    yp, yb = stacked(p), stacked(b)
    np.testing.assert_allclose(yp, yb, rtol=0, atol=1e-12 * np.abs(yb).max())
    if "torque" not in case:          # the wheels' momentum included, H_N is conserved
        H = p.angular_momentum("inertial")
        np.testing.assert_allclose(H - H[0], 0.0, rtol=0, atol=1e-9 * np.abs(H).max())
    if case in ("held+budget", "mixed+torque+budget"):
        # the held wheel's motor does work: T(t) - T(0) = W_motor + W_ext (no dissipation)
        motor = p.work[:, 0]
        assert np.abs(motor).max() > 1e-6
        np.testing.assert_allclose(motor, b.work[:, 0], rtol=0,
                                   atol=1e-12 * np.abs(b.work[:, 0]).max())
        assert p.drift()["energy_balance"] < 1e-9


# ------------------------------------------------------------------ fuel ball (Rahn & Barba)
@pytest.mark.parametrize("case", ["free", "torque", "no budget", "tensor"])
def test_fuel_ball_kernel_equals_the_general_kernel_to_roundoff(case):
    """The per-axis fuel ball (FUEL) against the general kernel's mass-matrix form, state and
    energy budget; a tensor inertia is integrated in its principal axes (sigma rotated too)."""
    ball = polhode.FuelBall(2.0, 0.8, rate=[0.01, -0.02, 0.03])
    inertia = {"tensor": [[12.0, 0.5, 0.2], [0.5, 30.0, -0.3], [0.2, -0.3, 20.0]]}.get(case, FULL)
    sc = polhode.Spacecraft(inertia, damper=ball, energy_budget=case != "no budget",
                            torques=[polhode.BodyTorque([1e-3, 0, -5e-4])] if case == "torque"
                            else [])
    w0 = [0.3, 0.05, 0.6]
    p = polhode.simulate(sc, w0, 60.05, method="rk4", dt=0.01, sample_dt=1.0)
    assert p.info["kernel"] == "rigid"
    b = body_axes(sc, w0, 60.05, 0.01, 1.0)
    assert b.info["kernel"] == "general"
    # two arithmetics of the same RK4 (fma and the divisions in the parameters, against the
    # mass-matrix form): a few ulp apart a step, summed over 6005 steps of a motion that does
    # not amplify them (no separatrix nearby): ~6005 x 4 eps = 5e-12 of the largest value
    for a, g in ((p.q, b.q), (p.omega, b.omega), (p.damper_rate, b.damper_rate)):
        np.testing.assert_allclose(a, g, rtol=0, atol=1e-11 * max(np.abs(g).max(), 1.0))
    assert not np.array_equal(p.omega, b.omega)         # another arithmetic, not the same code
    if sc.accumulates:
        np.testing.assert_allclose(p.work, b.work, rtol=0,
                                   atol=1e-12 * np.abs(b.work).max() + 1e-15)
        assert p.work[-1, 2] > 0.0                      # the fuel dissipates
        assert p.drift()["energy_balance"] < 1e-9       # T(t) - T(0) = W_ext - E_diss
    else:
        assert p.work is None
    if case != "torque":                                # torque-free: H_N is conserved
        H = p.angular_momentum("inertial")
        np.testing.assert_allclose(H - H[0], 0.0, rtol=0, atol=1e-10 * np.abs(H).max())


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_gyrostat_rates_match_euler_equations(seed):
    """``diag(I) w' = M_B - w x (diag(I) w + h)`` (Hughes 2.5) against the per-axis form."""
    rng = np.random.default_rng(seed)
    moments = rng.uniform(5.0, 50.0, 3)
    mb = rng.normal(scale=1e-2, size=3)
    h = rng.normal(scale=5.0, size=3)
    w = rng.normal(scale=0.3, size=3)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    par = R.parameters(moments, mb, 0.0, h)
    out = R._rates(*q, *w, 0.0, 0.0, 0.0, tuple(par), 0.0, 1.0, R.MOMENTUM | R.TORQUE, *q, 1.0,
                   False)
    wdot = (mb - np.cross(w, moments * w + h)) / moments
    # per axis M_B / I plus products w (I w) / I and w h / I, a few roundings each on each side:
    # 4 eps of the sum of their sizes
    S = (np.abs(mb) + np.abs(w).max() * (2 * moments.max() * np.abs(w).max()
                                         + 2 * np.abs(h).max())) / moments
    assert np.all(np.abs(np.array(out[4:7]) - wdot) <= 4 * EPS * S), (out[4:7], wdot, S)
