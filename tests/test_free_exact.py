"""Tests for polhode.free.exact: the closed-form torque-free asymmetric body (slides 19-24).

Independent truths used here:
* a tight numerical integration of Euler's equations (full tensor, ``I w' = -w x I w``) with the
  quaternion kinematics ``q' = 1/2 q ⊗ [0, w]``, written below and run by scipy's DOP853 at
  rtol = 1e-13 (the reference of the issue); and, for 100-period spans, the compiled DOP853 of
  :func:`polhode.simulate` when present;
* the conserved quantities: H in inertial axes, kinetic energy (slides 19-20);
* a high-precision (60-80 digit) mpmath evaluation of the Jacobi solution, with signs fixed by
  Euler's equation itself, to check the float64 algorithm (Landen transformation, argument
  reduction) near the separatrix and at t = 1e9 s;
* Carlson/Legendre identities checked against mpmath quadrature-free functions.

Tolerances: the issue asks 1e-10 relative on the rates and 1e-9 rad on the attitude. Measured
(this machine, 2026): generic motions over 100 periods 6e-13 .. 5e-11 (rates), 2e-12 .. 3.3e-10
rad (attitude), the integrator being the limit (its error drops with rtol while ours does not
change). Near the separatrix the reference degrades: for 1 - m = 1.5e-4 the compiled DOP853 at
rtol 1e-15 reaches only 2e-10 after 10 periods and 1e-8 after 100 (round-off amplified by the
saddle), so those motions are tested over the span where the reference holds, over short
windows started from the exact state anywhere in 1000 periods, and against mpmath.
"""
from __future__ import annotations

import math
import time
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

import polhode
from polhode.core import free as K
from polhode.free import axisymmetric, exact

EPS = np.finfo(float).eps
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
RATE_TOL = 1e-10       # relative to |w0|, the bound
ANGLE_TOL = 1e-9       # rad, the bound


# ----------------------------------------------------------------------------- reference
def _rhs(_, y, inertia, inertia_inv):
    q0, q1, q2, q3 = y[:4]
    w = y[4:]
    w_dot = inertia_inv @ (-np.cross(w, inertia @ w))
    q_dot = 0.5 * np.array([-q1 * w[0] - q2 * w[1] - q3 * w[2],
                            q0 * w[0] + q2 * w[2] - q3 * w[1],
                            q0 * w[1] - q1 * w[2] + q3 * w[0],
                            q0 * w[2] + q1 * w[1] - q2 * w[0]])
    return np.concatenate([q_dot, w_dot])


def integrate(inertia, omega0, q0, t, rtol=1e-13, events=None):
    """Euler's equations + quaternion kinematics by DOP853; returns ``(q (n,4), w (n,3))``."""
    inertia = np.asarray(inertia, dtype=float)
    if inertia.ndim == 1:
        inertia = np.diag(inertia)
    omega0 = np.asarray(omega0, dtype=float)
    scale = max(float(np.linalg.norm(omega0)), 1e-300)
    y0 = np.concatenate([q0, omega0])
    sol = solve_ivp(_rhs, (t[0], t[-1]), y0, method="DOP853", t_eval=t, rtol=rtol,
                    atol=1e-15 * scale, args=(inertia, np.linalg.inv(inertia)), events=events)
    assert sol.success
    if events is not None:
        return sol
    return sol.y[:4].T, sol.y[4:].T


def rotation_angle(q1, q2):
    """Angle (rad) of the rotation between two attitude quaternions (sign-insensitive)."""
    d = K.quat_mul(K.quat_conj(q1), q2)
    return 2.0 * np.arctan2(np.linalg.norm(d[..., 1:], axis=-1), np.abs(d[..., 0]))


def random_quat(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def random_inertia(rng, margin=0.05):
    """Three distinct moments in [1, 10] kg m^2 with a margin on the triangle inequality."""
    while True:
        J = rng.uniform(1.0, 10.0, 3)
        s = np.sort(J)
        if s[0] + s[1] > (1 + margin) * s[2] and np.min(np.diff(s)) > 0.05 * s[2]:
            return J


def separatrix_rates(J, delta, rng):
    """Rates with ``I*`` just off ``J_mid``: the separatrix value of ``w_c`` times (1 + delta)."""
    o, m, c = np.argsort(J)
    w = np.zeros(3)
    w[o] = rng.uniform(0.3, 1.0) * rng.choice([-1.0, 1.0])
    w[m] = rng.uniform(0.3, 1.0) * rng.choice([-1.0, 1.0])
    kappa = math.sqrt(J[o] * (J[m] - J[o]) / (J[c] * (J[c] - J[m])))
    w[c] = kappa * abs(w[o]) * (1.0 + delta) * rng.choice([-1.0, 1.0])
    return w


def rel_rate_error(w, w_ref, omega0):
    return float(np.max(np.linalg.norm(w - w_ref, axis=-1)) / np.linalg.norm(omega0))


def _case(seed, kind):
    rng = np.random.default_rng(seed)
    J = random_inertia(rng)
    if kind == "random":
        w = rng.normal(size=3)
    elif kind.startswith("separatrix"):
        w = separatrix_rates(J, float(kind.split(":")[1]), rng)
    return J, w, random_quat(rng)


CASES = [_case(s, "random") for s in (1, 2, 3, 4, 5, 6)] + [
    _case(7, "separatrix:0.02"), _case(8, "separatrix:-0.02")]


# ----------------------------------------------------------------------------- rates, attitude
@pytest.mark.parametrize("J, w0, q0", CASES)
def test_rates_and_attitude_match_integration(J, w0, q0):
    """Three periods of rates and attitude against the tight DOP853 reference (scipy)."""
    sol = exact(J, w0, q0=q0)
    assert sol.kind == "circulation"
    t = np.linspace(0.0, 3.0 * sol.period, 301)
    q_ref, w_ref = integrate(J, w0, q0, t)
    q, w = sol.state(t)
    assert rel_rate_error(w, w_ref, w0) < RATE_TOL
    assert np.max(rotation_angle(q, q_ref)) < ANGLE_TOL
    # the two evaluation paths agree exactly (pinned: both run _evaluate's kernels on the same t)
    np.testing.assert_array_equal(sol.omega(t), w)
    np.testing.assert_array_equal(sol.attitude(t), q)


def test_both_families_and_sign_patterns():
    """Every ordering of the moments and every sign of w0, both circulation families."""
    rng = np.random.default_rng(11)
    base = np.array([2.0, 3.0, 4.0])
    for perm in ([0, 1, 2], [2, 0, 1], [1, 2, 0], [1, 0, 2], [0, 2, 1], [2, 1, 0]):
        J = base[perm]
        for w_P, family in (([0.2, 0.1, 1.0], "major"), ([1.0, 0.15, 0.1], "minor")):
            signs = rng.choice([-1.0, 1.0], 3)
            w0 = np.array(w_P)[perm] * signs   # the rate about moment base[i] goes with it
            sol = exact(J, w0)
            assert (sol.kind, sol.axis) == ("circulation", family)
            t = np.linspace(0.0, 1.5 * sol.period, 61)
            q_ref, w_ref = integrate(J, w0, IDENTITY, t)
            q, w = sol.state(t)
            assert rel_rate_error(w, w_ref, w0) < RATE_TOL
            assert np.max(rotation_angle(q, q_ref)) < ANGLE_TOL


def test_full_tensor_is_rotated_to_principal_axes_and_back():
    """A non-diagonal inertia (random rotation of principal moments): rates and attitude in
    the user's body frame match the integration of the full-tensor Euler equations."""
    rng = np.random.default_rng(21)
    for _ in range(3):
        R = Rotation.random(random_state=rng).as_matrix()
        I_B = R @ np.diag(random_inertia(rng)) @ R.T
        w0 = rng.normal(size=3)
        q0 = random_quat(rng)
        sol = exact(I_B, w0, q0=q0)
        assert np.linalg.det(sol.C_BP) == pytest.approx(1.0, abs=1e-12)
        t = np.linspace(0.0, 2.0 * sol.period, 101)
        q_ref, w_ref = integrate(I_B, w0, q0, t)
        q, w = sol.state(t)
        assert rel_rate_error(w, w_ref, w0) < RATE_TOL
        assert np.max(rotation_angle(q, q_ref)) < ANGLE_TOL


def _simulate(J, w0, q0, t_final, rtol, n_samples):
    """The compiled DOP853 of polhode.simulate (the lead's integrator)."""
    return polhode.simulate(polhode.Spacecraft(J), w0, t_final, q0=q0, method="dop853",
                            rtol=rtol, atol=1e-2 * rtol * float(np.linalg.norm(w0)),
                            sample_dt=t_final / n_samples)


@pytest.mark.parametrize("J, w0, q0", CASES[:6])
def test_hundred_periods_against_compiled_integrator(J, w0, q0):
    """100 periods against polhode.simulate's DOP853: below 1e-10 / 1e-9 rad.

    The reference needs rtol = 1e-14 here: at the issue's 1e-13 it drifts to 1.5e-10 and
    1.9e-10 after 100 periods for seeds 2 and 5 (measured; 6e-11 and 9e-12 at 1e-14), while the
    closed form agrees with a 40-digit mpmath evaluation to 2e-13 over the same span."""
    if not hasattr(polhode, "simulate"):
        pytest.skip("polhode.simulate not available")
    sol = exact(J, w0, q0=q0)
    traj = _simulate(J, w0, q0, 100.0 * sol.period, 1e-14, 4000)
    q, w = sol.state(traj.t)
    assert rel_rate_error(w, traj.omega, w0) < RATE_TOL
    assert np.max(rotation_angle(q, traj.q)) < ANGLE_TOL
    t_mp = traj.t[::500]
    ref, p = mp_rates(J, w0, t_mp, dps=40)
    assert rel_rate_error(sol.omega(t_mp), ref, w0) < 8.0 * EPS * (1.0 + p * t_mp[-1])


@pytest.mark.parametrize("delta", [1e-2, -1e-2])
def test_near_separatrix_hundred_periods(delta):
    """1 - m ~ 1e-2 on both sides of the separatrix: 100 periods against the compiled DOP853
    at its tightest tolerance (rtol 1e-15; measured 1.3e-11 there, 3.5e-10 at rtol 1e-13)."""
    if not hasattr(polhode, "simulate"):
        pytest.skip("polhode.simulate not available")
    J = np.array([3.0, 5.0, 7.0])
    w0 = np.array([0.6, -0.4, 0.0])
    kappa = math.sqrt(3.0 * 2.0 / (7.0 * 2.0))
    w0[2] = kappa * 0.6 * (1.0 + delta)
    sol = exact(J, w0)
    assert sol.axis == ("major" if delta > 0 else "minor")
    assert 1e-3 < sol.m1 < 3e-2
    traj = _simulate(J, w0, IDENTITY, 100.0 * sol.period, 1e-15, 4000)
    q, w = sol.state(traj.t)
    assert rel_rate_error(w, traj.omega, w0) < RATE_TOL
    assert np.max(rotation_angle(q, traj.q)) < ANGLE_TOL


@pytest.mark.parametrize("delta, periods", [(1e-3, 3.0), (-1e-3, 3.0), (1e-4, 0.5),
                                            (-1e-4, 0.5)])
def test_near_separatrix_over_the_span_the_reference_holds(delta, periods):
    """1 - m ~ 1.3e-3 and 1.3e-4 (Landen path). The scipy DOP853 reference holds to 1e-10
    over 3 periods and over the first half period respectively (measured 4e-11 .. 5e-11 at the
    end of those spans; the saddle at the intermediate axis amplifies its round-off and at
    1 - m = 1.3e-6 it is off by 4e-9 within half a period, while mpmath agrees with the closed
    form to 5e-15: see test_near_separatrix_against_mpmath)."""
    rng = np.random.default_rng(31)
    J = random_inertia(rng)
    w0 = separatrix_rates(J, delta, rng)
    q0 = random_quat(rng)
    sol = exact(J, w0, q0=q0)
    assert sol.m1 < 0.05            # the Landen branch of polhode.core.free.sncndn
    t = np.linspace(0.0, periods * sol.period, 101)
    q_ref, w_ref = integrate(J, w0, q0, t)
    q, w = sol.state(t)
    assert rel_rate_error(w, w_ref, w0) < RATE_TOL
    assert np.max(rotation_angle(q, q_ref)) < ANGLE_TOL


@pytest.mark.parametrize("k, sign", [(10, 1), (10, -1), (40, 1), (40, -1), (53, 1), (53, -1)])
def test_windows_started_anywhere_in_a_thousand_periods(k, sign):
    """Close to the separatrix (1 - m down to 4e-16: I = (3, 4, 6), w_c = 1/2 +- 2^-k is the
    separatrix shifted by one ulp at k = 53), start the reference from the exact state at
    random times within 1000 periods and integrate a tenth of a period: the exact solution is
    an integral curve of Euler's equations everywhere (a wrong period, phase or amplitude
    would show up in these windows)."""
    rng = np.random.default_rng(k + (sign > 0))
    J = np.array([3.0, 4.0, 6.0])
    w0 = np.array([1.0, 0.3, 0.5 + sign * 2.0 ** -k])
    sol = exact(J, w0, q0=random_quat(rng))
    assert sol.axis == ("major" if sign > 0 else "minor")
    for tk in rng.uniform(0.0, 1000.0 * sol.period, 3):
        t = tk + np.linspace(0.0, 0.1 * sol.period, 11)
        q, w = sol.state(t)
        q_ref, w_ref = integrate(J, w[0], q[0], t - tk)
        assert rel_rate_error(w, w_ref, w0) < RATE_TOL
        assert np.max(rotation_angle(q, q_ref)) < ANGLE_TOL


@pytest.mark.slow
def test_hundred_periods_scipy_reference():
    """The issue's reference itself (scipy DOP853) over 100 periods (slow, ~20 s): the
    discrepancy is the reference's, shrinking as its tolerance tightens until the reference's
    round-off (measured for seed 2 on an Intel machine: rates 1.6e-9, 1.3e-10, 6.5e-11 and
    attitude 9.8e-9, 7.8e-10, 2.2e-10 rad at rtol 1e-12, 1e-13, 3e-14), below the issue's bounds
    at the two tightest."""
    J, w0, q0 = CASES[1]
    sol = exact(J, w0, q0=q0)
    t = np.linspace(0.0, 100.0 * sol.period, 2001)
    q, w = sol.state(t)
    errors = []
    for rtol in (1e-12, 1e-13, 3e-14):
        q_ref, w_ref = integrate(J, w0, q0, t, rtol=rtol)
        errors.append((rel_rate_error(w, w_ref, w0), np.max(rotation_angle(q, q_ref))))
    # rtol 1e-12 -> 1e-13: the reference's truncation error, which falls with its tolerance
    # (DOP853's error ~ rtol^(8/9): about 7x; at least 3x asserted)
    assert errors[0][0] > 3 * errors[1][0] and errors[0][1] > 3 * errors[1][1]
    # at 1e-13 and 3e-14 the reference nears its round-off floor (~1e6 steps: a few 1e-11),
    # whose last digits are the processor's (rates 6.5e-11 at 3e-14 on an Intel machine; on a
    # 2-core AMD EPYC 4.1e-11 at 1e-13 and 6.7e-11 at 3e-14), so no order between the two;
    # both are below the bounds
    for err in errors[1:]:
        assert err[0] < RATE_TOL and err[1] < ANGLE_TOL


# ----------------------------------------------------------------------------- high precision


def mp_rates(J, w0, times, dps):
    """Jacobi solution in mpmath at ``dps`` digits; the sign of p from Euler's equation
    ``J_m w_m' = s (J_c - J_o) w_c w_o`` (``s = +1`` for cyclic ``(m, c, o)``)."""
    mpmath = pytest.importorskip("mpmath")
    with mpmath.workdps(dps):
        Jm_ = [mpmath.mpf(float(x)) for x in J]
        w = [mpmath.mpf(float(x)) for x in w0]
        two_t = sum(a * b * b for a, b in zip(Jm_, w, strict=True))
        g = sum((a * b) ** 2 for a, b in zip(Jm_, w, strict=True))
        lo, mid, hi = sorted(range(3), key=lambda i: Jm_[i])
        c, o = (hi, lo) if g - two_t * Jm_[mid] > 0 else (lo, hi)
        m_ = mid
        Jc, Jo, Jm = Jm_[c], Jm_[o], Jm_[m_]
        Ec, Eo = two_t * Jc - g, g - two_t * Jo
        a = mpmath.sqrt(Ec / (Jo * (Jc - Jo)))
        b = mpmath.sqrt(Ec / (Jm * (Jc - Jm)))
        d = mpmath.sign(w[c]) * mpmath.sqrt(Eo / (Jc * (Jc - Jo)))
        m = (Jm - Jo) * Ec / ((Jc - Jm) * Eo)
        s = 1 if (m_, c, o) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1
        p = s * (Jc - Jo) * a * d / (Jm * b)
        u0 = mpmath.ellipf(mpmath.atan2(w[m_] / b, w[o] / a), m)
        out = []
        for t in times:
            u = p * mpmath.mpf(float(t)) + u0
            r = [None] * 3
            r[o] = a * mpmath.ellipfun("cn", u, m=m)
            r[m_] = b * mpmath.ellipfun("sn", u, m=m)
            r[c] = d * mpmath.ellipfun("dn", u, m=m)
            out.append([float(x) for x in r])
        return np.array(out), float(abs(p))


@pytest.mark.parametrize("k", [10, 20, 40, 53])
@pytest.mark.parametrize("sign", [1, -1])
def test_near_separatrix_against_mpmath(k, sign):
    """1 - m from 4e-3 down to 4e-16 (the closest float inputs get to the separatrix): the
    float64 rates match an 80-digit evaluation within a few ulp of the phase p t over 1000
    periods (measured 3e-13 at most); a float ``m`` would have lost ``1 - m`` entirely at
    k = 53."""
    J = np.array([3.0, 4.0, 6.0])
    w0 = np.array([1.0, 0.3, 0.5 + sign * 2.0 ** -k])
    sol = exact(J, w0)
    times = np.array([0.0, 0.3, 0.5, 0.77, 10.1, 1000.3]) * sol.period
    ref, p = mp_rates(J, w0, times, dps=80)
    err = np.linalg.norm(sol.omega(times) - ref, axis=1) / np.linalg.norm(w0)
    assert np.all(err <= 8.0 * EPS * (1.0 + p * times))


@pytest.mark.parametrize("delta", [1e-6, -1e-6, 1e-9, -1e-9])
def test_near_separatrix_random_body_against_mpmath(delta):
    """Random moments, 1 - m ~ 1e-6 and 1e-9, where no integrator reference holds beyond a
    fraction of a period: mpmath at 60 digits, over 20 periods."""
    rng = np.random.default_rng(31)
    J = random_inertia(rng)
    w0 = separatrix_rates(J, delta, rng)
    sol = exact(J, w0)
    times = np.linspace(0.0, 20.0 * sol.period, 13)
    ref, p = mp_rates(J, w0, times, dps=60)
    err = np.linalg.norm(sol.omega(times) - ref, axis=1) / np.linalg.norm(w0)
    assert np.all(err <= 8.0 * EPS * (1.0 + p * times))


def test_large_times_keep_the_accuracy_of_t():
    """t up to 1e9 s: the error stays at the float64 limit set by t itself, a few ulp of the
    phase ``p t`` (t = 1e9 s is only known to 1.2e-7 s), with no growth from the number of
    periods. Reference: mpmath at 60 digits."""
    for J, w0 in (([10.0, 20.0, 30.0], [0.1, 0.2, 1.0]), ([3.0, 5.0, 7.0], [0.6, -0.4, 0.3]),
                  ([30.0, 10.0, 20.0], [-0.3, 0.5, -0.2])):
        sol = exact(J, w0)
        times = np.array([1.0, 123.456, 1e5, 1e7, 1e9])
        ref, p = mp_rates(J, w0, times, dps=60)
        err = np.linalg.norm(sol.omega(times) - ref, axis=1) / np.linalg.norm(w0)
        assert np.all(err <= 8.0 * EPS * (1.0 + p * times))


def test_cost_does_not_depend_on_t():
    """Evaluation is O(1) in t: 1e5 times near 1e9 s cost about what 1e5 times near 1 s do."""
    sol = exact([10.0, 20.0, 30.0], [0.1, 0.2, 1.0])
    near, far = np.linspace(0.0, 1.0, 100_000), 1e9 + np.linspace(0.0, 1.0, 100_000)

    def cost(t):
        best = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            sol.state(t)
            best = min(best, time.perf_counter() - t0)
        return best

    cost(near)
    assert cost(far) < 3.0 * cost(near) + 0.01


# ----------------------------------------------------------------------------- invariants
def _H_N(sol, t):
    q, w = sol.state(t)
    H_B = w @ sol.inertia.T
    return np.array([Rotation.from_quat(qq, scalar_first=True).apply(h)
                     for qq, h in zip(q, H_B, strict=True)]), w


@settings(deadline=None, max_examples=40)
@given(seed=st.integers(0, 2**32 - 1), t_exp=st.floats(-2.0, 6.0))
def test_invariants_hold_at_any_time(seed, t_exp):
    """H in inertial axes and 2T are constant to round-off (slides 19-20) at t up to 1e6 s,
    for random (possibly full-tensor) inertias and rates; the period is a period of w."""
    rng = np.random.default_rng(seed)
    J = random_inertia(rng, margin=0.01)
    I_B = J
    if rng.uniform() < 0.5:
        R = Rotation.random(random_state=rng).as_matrix()
        I_B = R @ np.diag(J) @ R.T
    w0 = rng.normal(size=3) * 10.0 ** rng.uniform(-3, 2)
    sol = exact(I_B, w0, q0=random_quat(rng))
    t = np.array([0.0, 10.0 ** t_exp, 2.0 * 10.0 ** t_exp])
    H_N, w = _H_N(sol, t)
    H0 = np.asarray(sol.inertia) @ w0
    scale = float(np.linalg.norm(H0))
    # phase error ~ eps * (rate * t) only moves w along the polhode: invariants stay exact
    assert np.max(np.abs(H_N - sol.H_N)) < 1e-12 * scale
    two_T = np.einsum("ij,jk,ik->i", w, np.asarray(sol.inertia), w)
    assert np.max(np.abs(two_T - 2.0 * sol.T)) < 1e-12 * 2.0 * sol.T
    if sol.kind == "circulation":
        tt = 10.0 ** t_exp + np.array([0.0, sol.period])
        w2 = sol.omega(tt)
        assert np.max(np.abs(w2[1] - w2[0])) < 1e-12 * (1.0 + np.max(tt) / sol.period) \
            * np.linalg.norm(w0)


def test_classification_matches_I_star_and_the_integrated_motion():
    """Major-axis circulation iff I* > J_mid (slide 24), and in the integrated motion the
    circulation-axis rate never changes sign while the other two do."""
    rng = np.random.default_rng(41)
    for _ in range(6):
        J = random_inertia(rng)
        w0 = rng.normal(size=3)
        sol = exact(J, w0)
        I_star = float(np.sum((J * w0) ** 2) / np.sum(J * w0 ** 2))
        mid = float(np.sort(J)[1])
        assert sol.axis == ("major" if I_star > mid else "minor")
        assert sol.I_star == pytest.approx(I_star, rel=1e-14)
        axis = int(np.argmax(J) if sol.axis == "major" else np.argmin(J))
        t = np.linspace(0.0, sol.period, 400)
        _, w_ref = integrate(J, w0, IDENTITY, t)
        signs = np.sign(w_ref)
        for i in range(3):
            assert (np.all(signs[:, i] == signs[0, i])) == (i == axis)
        # exact: a diagonal inertia keeps its axes (a permutation, no eigh, no rounding)
        np.testing.assert_allclose(sol.C_BP[:, 2], np.eye(3)[axis], atol=0)


def test_classification_is_exact_on_the_separatrix():
    """I = (3, 4, 6), w = (1, 0.3, 1/2): I* = J_mid exactly (E_m = -3 + 6 * 2 / 4 = 0 in
    rationals); one ulp either side is a circulation about the major or the minor axis."""
    J = [3.0, 4.0, 6.0]
    assert exact(J, [1.0, 0.3, 0.5]).kind == "separatrix"
    assert exact(J, [1.0, 0.3, np.nextafter(0.5, 1.0)]).axis == "major"
    assert exact(J, [1.0, 0.3, np.nextafter(0.5, 0.0)]).axis == "minor"


# ----------------------------------------------------------------------------- limits
@pytest.mark.parametrize("w0, q0", [([1.0, 0.3, 0.5], IDENTITY),
                                    ([-1.0, -0.7, 0.5], [0.5, 0.5, -0.5, 0.5])])
def test_separatrix_hyperbolic_solution(w0, q0):
    """On the separatrix the rates are sech/tanh: match the integration while the reference
    holds (the saddle amplifies its round-off by exp(sigma t); sigma t <= 12 here), and tend to
    the intermediate axis, w -> +-(H/J_mid) e_2, as t -> +-inf."""
    J = np.array([3.0, 4.0, 6.0])
    sol = exact(J, w0, q0=q0)
    assert sol.kind == "separatrix" and sol.period == math.inf and sol.m == 1.0
    sigma = math.sqrt((6.0 - 4.0) * (4.0 - 3.0) / (6.0 * 3.0)) * sol.H / 4.0
    t = np.linspace(0.0, 12.0 / sigma, 201)
    q_ref, w_ref = integrate(J, w0, q0, t)
    q, w = sol.state(t)
    assert rel_rate_error(w, w_ref, w0) < RATE_TOL
    assert np.max(rotation_angle(q, q_ref)) < ANGLE_TOL
    w_far = sol.omega(np.array([-200.0, 200.0]) / sigma)
    assert np.max(np.abs(np.abs(w_far[:, 1]) - sol.H / 4.0)) < 1e-13 * sol.H
    assert np.max(np.abs(w_far[:, [0, 2]])) < 1e-13 * sol.H
    assert np.sign(w_far[0, 1]) == -np.sign(w_far[1, 1])
    H_N, _ = _H_N(sol, np.array([0.0, 50.0 / sigma, 500.0 / sigma]))
    assert np.max(np.abs(H_N - sol.H_N)) < 1e-12 * sol.H


@pytest.mark.parametrize("delta", [0.0, 1e-14, 1e-9, 1e-5])
@pytest.mark.parametrize("w0", [[0.3, -0.2, 1.0], [1.0, 0.2, 1e-6]])
def test_axisymmetric_limit(delta, w0):
    """Moments (2, 2 (1 + delta), 3): as delta -> 0 the solution stays accurate against the
    integration (``n, m -> 0``; phi is written with Pihat = (Pi - u)/n to avoid cancelling),
    and at delta = 0 it equals the lecture's axisymmetric closed form."""
    J = np.array([2.0, 2.0 * (1.0 + delta), 3.0])
    q0 = np.array([0.9, 0.1, -0.3, 0.3]) / np.linalg.norm([0.9, 0.1, -0.3, 0.3])
    sol = exact(J, w0, q0=q0)
    span = sol.period if math.isfinite(sol.period) and sol.period < 1e3 else 200.0
    t = np.linspace(0.0, 3.0 * span, 151)
    q_ref, w_ref = integrate(J, w0, q0, t)
    q, w = sol.state(t)
    assert rel_rate_error(w, w_ref, w0) < RATE_TOL
    assert np.max(rotation_angle(q, q_ref)) < ANGLE_TOL
    if delta == 0.0:
        ax = axisymmetric(J, w0, q0=q0)
        # two closed forms (elliptic at m = 0, trigonometric): each a few ulp of the phase, <= 20
        # rad over three periods, so ~1e-14; not pinned (other operations, libm)
        np.testing.assert_allclose(q, ax.attitude(t), rtol=0, atol=1e-12)
        np.testing.assert_allclose(w, ax.omega(t), rtol=0, atol=1e-13)


def test_rotated_axisymmetric_tensor():
    """eigh scatters the equal moments of a rotated axisymmetric tensor by a few ulp; they
    are snapped together and the motion matches the integration."""
    R = Rotation.from_euler("zxz", [0.3, 1.1, -0.4]).as_matrix()
    I_B = R @ np.diag([2.0, 2.0, 3.0]) @ R.T
    w0 = np.array([0.4, -0.1, 0.8])
    sol = exact(I_B, w0)
    assert sol.body == "oblate" and sol.axis == "symmetry"
    t = np.linspace(0.0, 3.0 * sol.period, 101)
    q_ref, w_ref = integrate(I_B, w0, IDENTITY, t)
    q, w = sol.state(t)
    assert rel_rate_error(w, w_ref, w0) < RATE_TOL
    assert np.max(rotation_angle(q, q_ref)) < ANGLE_TOL


def _steady_attitude(w0, q0, t):
    """Rotation at the constant body rate w0: q0 ⊗ [cos(|w| t/2), sin(|w| t/2) w/|w|]."""
    r = np.linalg.norm(w0)
    half = 0.5 * r * t
    qr = np.column_stack([np.cos(half), np.outer(np.sin(half), np.asarray(w0) / r)])
    return K.quat_mul(np.broadcast_to(q0, qr.shape), qr)


@pytest.mark.parametrize("J, w0, axis", [
    ([2.0, 3.0, 4.0], [0.0, 0.0, -1.5], "major"),
    ([2.0, 3.0, 4.0], [0.7, 0.0, 0.0], "minor"),
    ([2.0, 3.0, 4.0], [0.0, 2.0, 0.0], "intermediate"),
    ([2.0, 2.0, 3.0], [0.3, -0.4, 0.0], "transverse"),
    ([2.0, 2.0, 3.0], [0.0, 0.0, 0.5], "symmetry"),
    ([5.0, 5.0, 5.0], [0.3, -0.4, 1.2], "any")])
def test_steady_spins(J, w0, axis):
    """Rotations about a principal axis (and any rotation of a spherical body) are permanent
    (slide 11): constant rates, attitude the rotation at constant rate about w0."""
    q0 = np.array([0.6, 0.0, 0.8, 0.0])
    sol = exact(J, w0, q0=q0)
    assert (sol.kind, sol.axis) == ("steady", axis)
    t = np.linspace(0.0, 50.0, 11)
    np.testing.assert_array_equal(sol.omega(t), np.broadcast_to(w0, (11, 3)))   # a copy of w0
    assert np.max(rotation_angle(sol.attitude(t), _steady_attitude(w0, q0, t))) < 1e-13 * 50


def test_rotated_spherical_tensor_is_spherical():
    """eigh of R (5 Id) R^T scatters the moments by a few ulp: still a spherical body."""
    R = Rotation.from_euler("zyx", [0.3, 0.2, 0.1]).as_matrix()
    sol = exact(R @ np.diag([5.0, 5.0, 5.0]) @ R.T, [0.1, 0.2, 0.3])
    assert (sol.kind, sol.axis, sol.body) == ("steady", "any", "spherical")


def test_rest_is_trivial():
    """w0 = 0: no division by zero; rates zero, attitude q0 forever."""
    q0 = np.array([0.5, 0.5, 0.5, 0.5])
    sol = exact([1.0, 2.0, 2.5], [0.0, 0.0, 0.0], q0=q0)
    assert sol.kind == "rest" and sol.H == 0.0 and sol.T == 0.0
    t = np.array([0.0, 1.0, 1e9])              # copies and zeros, no arithmetic
    np.testing.assert_array_equal(sol.omega(t), np.zeros((3, 3)))
    np.testing.assert_array_equal(sol.attitude(t), np.broadcast_to(q0, (3, 4)))
    np.testing.assert_array_equal(sol.angles(t), np.zeros((3, 3)))


# ----------------------------------------------------------------------------- angles
def test_angles_are_the_313_angles_of_P_relative_to_L():
    """q_NB = q_NL ⊗ q313(phi, theta, psi) ⊗ q_PB with scipy's intrinsic ZXZ; theta and psi
    follow from H_P = H [s_theta s_psi, s_theta c_psi, c_theta]; phi(0) = 0; phi and psi
    continuous."""
    J, w0, q0 = CASES[0]
    sol = exact(J, w0, q0=q0)
    t = np.linspace(0.0, 4.0 * sol.period, 801)
    ang = sol.angles(t)
    assert ang[0, 0] == 0.0      # pinned: at t = 0, u = u0 and Pihat(u0) minus itself
    r = (Rotation.from_quat(sol.q_NL, scalar_first=True) * Rotation.from_euler("ZXZ", ang)
         * Rotation.from_matrix(sol.C_BP).inv())
    assert np.max(rotation_angle(r.as_quat(scalar_first=True), sol.attitude(t))) < 1e-12
    w_P = sol.omega(t) @ sol.C_BP
    H_P = w_P * sol.moments_P
    phi, theta, psi = ang.T
    # angles a few ulp of pi, numpy's sin and cos a few ulp (SVML or libm: per processor), the
    # rates and H a few roundings: ~10 eps of 1, under 1e-14
    np.testing.assert_allclose(H_P / sol.H, np.column_stack(
        [np.sin(theta) * np.sin(psi), np.sin(theta) * np.cos(psi), np.cos(theta)]), atol=1e-14)
    assert np.max(np.abs(np.diff(phi))) < 0.5 and np.max(np.abs(np.diff(psi))) < 0.5
    # q continuous in time (no sign jumps)
    q = sol.attitude(t)
    assert np.min(np.einsum("ij,ij->i", q[1:], q[:-1])) > 0.9
    # L is inertial with axis 3 along H
    e3 = Rotation.from_quat(sol.q_NL, scalar_first=True).apply([0.0, 0.0, 1.0])
    np.testing.assert_allclose(e3 * sol.H, sol.H_N, atol=1e-14 * sol.H)


def test_precession_rate_formula():
    """phi' = H (J1 w1^2 + J2 w2^2) / (H1^2 + H2^2) (3-1-3 kinematics, axis 3 = circulation
    axis): fourth-order central differences of phi(t) against the formula on w(t); truncation
    (h / T)^4-like, measured 7e-12 relative at h = 1e-4 T (and 5e-8 at h = 1e-3 T)."""
    J, w0, _ = CASES[2]
    sol = exact(J, w0)
    t = np.linspace(1.0, 1.0 + sol.period, 50)
    h = 1e-4 * sol.period

    def phi(tt):
        return sol.angles(tt)[:, 0]

    dphi = (-phi(t + 2 * h) + 8 * phi(t + h) - 8 * phi(t - h) + phi(t - 2 * h)) / (12 * h)
    w_P = sol.omega(t) @ sol.C_BP
    Jp = sol.moments_P
    expected = sol.H * (Jp[0] * w_P[:, 0] ** 2 + Jp[1] * w_P[:, 1] ** 2) / (
        (Jp[0] * w_P[:, 0]) ** 2 + (Jp[1] * w_P[:, 1]) ** 2)
    np.testing.assert_allclose(dphi, expected, rtol=1e-10)


# ----------------------------------------------------------------------------- kernels
def test_landen_jacobi_functions_against_mpmath():
    """sn, cn, dn from the complement m1 (Landen path below 0.05) match mpmath to 4 ulp of
    1 (cn, sn) and to 1e-13 relative for dn, whose minimum is sqrt(m1), down to m1 = 1e-300."""
    mpmath = pytest.importorskip("mpmath")
    for m1 in (0.5, 0.04, 1e-6, 1e-16, 1e-40, 1e-300):
        kk = K.complete_k(m1)
        u = np.linspace(-kk, kk, 9)
        sn, cn, dn = K.sncndn(u, 1.0 - m1, m1)
        with mpmath.workdps(330):
            m = 1 - mpmath.mpf(m1)
            assert abs(kk - float(mpmath.ellipk(m))) < 4 * EPS * kk
            for i, ui in enumerate(u):
                assert abs(sn[i] - float(mpmath.ellipfun("sn", ui, m=m))) < 4 * EPS
                assert abs(cn[i] - float(mpmath.ellipfun("cn", ui, m=m))) < 4 * EPS
                d = float(mpmath.ellipfun("dn", ui, m=m))
                assert abs(dn[i] - d) < 1e-13 * d


def test_third_kind_integral_against_mpmath():
    """Pihat(r) = (Pi(n; am r | m) - r)/n (DLMF 19.25.14 via R_J), including the R_J guard for
    two tiny arguments (m1 = 1e-200) and its complete value."""
    mpmath = pytest.importorskip("mpmath")
    for m1, n in ((0.3, -0.4), (1e-3, -2.0), (1e-200, -0.7)):
        kk = K.complete_k(m1)
        u = np.array([0.3, 0.9, 0.999]) * kk
        sn, cn, dn = K.sncndn(u, 1.0 - m1, m1)
        ph = K.pihat(sn, cn, dn, n)
        with mpmath.workdps(260):
            m = 1 - mpmath.mpf(m1)
            for i, ui in enumerate(u):
                am = mpmath.asin(mpmath.ellipfun("sn", ui, m=m))
                ref = (mpmath.ellippi(n, am, m) - mpmath.ellipf(am, m)) / n
                assert abs(ph[i] - float(ref)) < 1e-14 * abs(float(ref))
            ref_k = (mpmath.ellippi(n, m) - mpmath.ellipk(m)) / n
            assert abs(K.pihat_complete(m1, n) - float(ref_k)) < 1e-14 * float(ref_k)


def test_exact_invariants_are_rational():
    """The classification uses E_m = sum J_i (J_i - J_mid) w_i^2 in exact arithmetic."""
    from polhode.free.elliptic import _exact_sum
    J, w = [3.0, 4.0, 6.0], [1.0, 0.3, 0.5]
    assert _exact_sum(J, w, 4.0) == Fraction(0)
    assert _exact_sum(J, w, 3.0) == Fraction(4) * Fraction(0.3) ** 2 + Fraction(9, 2)


# ----------------------------------------------------------------------------- interfaces
def test_shapes_and_simulate_contract():
    """Vectorised over t of any shape; scalar t gives (3,) and (4,); and
    polhode.simulate(..., method="exact") returns these in the user's frames."""
    sol = exact([2.0, 3.0, 4.0], [0.2, 0.1, 1.0], q0=[0.0, 1.0, 0.0, 0.0])
    assert sol.omega(1.0).shape == (3,) and sol.attitude(1.0).shape == (4,)
    assert sol.omega(np.zeros((2, 5))).shape == (2, 5, 3)
    assert sol.attitude(np.zeros((2, 5))).shape == (2, 5, 4)
    assert sol.angles(np.zeros(7)).shape == (7, 3)
    if hasattr(polhode, "simulate"):
        traj = polhode.simulate(polhode.Spacecraft([2.0, 3.0, 4.0]), [0.2, 0.1, 1.0], 10.0,
                                q0=[0.0, 1.0, 0.0, 0.0], method="exact", sample_dt=1.0)
        np.testing.assert_allclose(traj.omega, sol.omega(traj.t), atol=1e-15)
        assert np.max(rotation_angle(traj.q, sol.attitude(traj.t))) < 1e-14


def test_repr_and_markdown():
    sol = exact([2.0, 3.0, 4.0], [0.2, 0.1, 1.0])
    for text in (repr(sol), sol._repr_markdown_()):
        assert "circulation (major axis)" in text
        assert f"{sol.period:.6g} s" in text
    assert sol._repr_markdown_().count("|") > 20


@pytest.mark.parametrize("kwargs, match", [
    (dict(inertia=[1.0, 2.0], omega0=[0, 0, 1]), "inertia"),
    (dict(inertia=[1.0, 2.0, 5.0], omega0=[0, 0, 1]), "triangle"),
    (dict(inertia=[-1.0, 2.0, 2.0], omega0=[0, 0, 1]), "positive definite"),
    (dict(inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]], omega0=[0, 0, 1]), "symmetric"),
    (dict(inertia=[1.0, 2.0, 2.5], omega0=[0, 1]), "omega0"),
    (dict(inertia=[1.0, 2.0, 2.5], omega0=[0, np.nan, 1]), "omega0"),
    (dict(inertia=[1.0, 2.0, 2.5], omega0=[0, 0, 1], q0=[2, 0, 0, 0]), "q0"),
    (dict(inertia=[1.0, 2.0, 2.5], omega0=[0, 0, 1], torques=[object()]), "torques"),
    (dict(inertia=[1.0, 2.0, 2.5], omega0=[0, 0, 1], wheels=[object()]), "wheels"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        exact(**kwargs)


def test_refuses_spacecraft_with_wheels():
    sc = polhode.Spacecraft([2.0, 3.0, 4.0], wheels=[polhode.Wheel([0, 0, 1], 0.1, 10.0)]) \
        if hasattr(polhode, "Wheel") else None
    if sc is None:
        pytest.skip("polhode.Wheel not available")
    with pytest.raises(ValueError, match="torque-free rigid body"):
        exact(sc, [0.0, 0.0, 1.0])
    assert exact(polhode.Spacecraft([2.0, 3.0, 4.0]), [0.1, 0.0, 1.0]).axis == "major"


def test_bad_times():
    sol = exact([2.0, 3.0, 4.0], [0.2, 0.1, 1.0])
    with pytest.raises(ValueError, match="t"):
        sol.omega([0.0, np.inf])
    with pytest.raises(ValueError, match="t"):
        sol.attitude("soon")
