"""Tests of polhode.stability.constant_torque (lecture slides 40-46).

Independent truths: scipy simulations of the nonlinear Euler equations with a constant body
torque and the exact "123" kinematics (built here from the elementary rotations, no small-angle
approximation); the slide-46 closed forms of the amplitudes; geometric properties of the
epicycloid.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from polhode.stability import constant_torque, gyroscopic_amplitudes


def r2(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def r3(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def rhs(y, moments, torque):
    """Euler with constant body torque + exact 123 kinematics, C_BN = R3(t3) R2(t2) R1(t1)."""
    w, (_t1, t2, t3) = y[:3], y[3:]
    wdot = (torque - np.cross(w, moments * w)) / moments
    e1, e2, e3 = np.eye(3)
    kin = np.column_stack([r3(t3) @ r2(t2) @ e1, r3(t3) @ e2, e3])  # w = kin @ theta_dot
    return np.concatenate([wdot, np.linalg.solve(kin, w)])


def simulate(moments, rate, torque, t):
    y0 = np.array([0.0, 0.0, rate, 0.0, 0.0, 0.0])
    sol = solve_ivp(lambda _, y: rhs(y, np.asarray(moments, float), np.asarray(torque, float)),
                    (0, t[-1]), y0, t_eval=t, method="DOP853", rtol=1e-11, atol=1e-14)
    assert sol.success
    return sol.y.T


CASES = [  # (I, I3, n, torque): oblate, prolate, negative spin, vector torques
    (10.0, 20.0, 2.0, 1e-3),
    (20.0, 8.0, 3.0, 2e-2),
    (15.0, 25.0, -1.5, -4e-3),
    (10.0, 20.0, 2.0, [6e-4, 8e-4, 0.0]),
    (20.0, 8.0, 3.0, [-1e-2, 1.5e-2, 0.0]),
]


@pytest.mark.parametrize("i, i3, n, torque", CASES)
def test_against_nonlinear_simulation(i, i3, n, torque):
    """Rates exact (to integration error), angles within the small-angle error (< 2 %)."""
    r = constant_torque([i, i, i3], n, torque)
    periods = [2 * math.pi / abs(r.precession_frequency), 2 * math.pi / abs(n),
               2 * math.pi / abs(r.lam)]
    t = np.linspace(0.0, 6 * max(periods), 3001)
    torque_b = torque if np.ndim(torque) else [torque, 0.0, 0.0]
    y = simulate([i, i, i3], n, torque_b, t)
    w_cf, th_cf = r.omega(t), r.angles(t)
    w_scale = np.abs(w_cf[:, :2]).max()
    assert np.abs(y[:, :2] - w_cf[:, :2]).max() < 1e-6 * w_scale
    np.testing.assert_allclose(y[:, 2], n, rtol=1e-12)
    th_scale = np.abs(th_cf[:, :2]).max()
    rel = np.abs(y[:, 3:5] - th_cf[:, :2]).max() / th_scale
    # the neglected terms are one order higher in the tilt: relative error below the tilt itself
    assert rel < min(0.02, r.tilt_bound)
    # the tilt bound 2 (|A_p| + |A_n|) holds, and is not loose by more than a factor 4 here
    tilt = np.hypot(y[:, 3], y[:, 4])
    assert 0.25 * r.tilt_bound < tilt.max() <= 1.02 * r.tilt_bound


def test_small_angle_error_shrinks_with_torque():
    """The closed form is first order: its relative error falls roughly with the amplitude."""
    t = np.linspace(0.0, 30.0, 3001)
    errs = []
    for m1 in (0.2, 0.02):
        r = constant_torque([10, 10, 20], 2.0, m1)
        y = simulate([10, 10, 20], 2.0, [m1, 0, 0], t)
        th = r.angles(t)
        errs.append(np.abs(y[:, 3:5] - th[:, :2]).max() / np.abs(th[:, :2]).max())
    assert errs[1] < 0.2 * errs[0]


@settings(max_examples=100, deadline=None)
@given(st.floats(1.0, 100.0), st.floats(0.05, 1.95), st.floats(-20.0, 20.0).filter(
    lambda x: abs(x) > 1e-2), st.floats(-10.0, 10.0))
def test_amplitude_forms_agree(i, ratio, n, m1):
    """A_p = mu/(lam (n - lam)) = M1 I/((I - I3) n^2 I3); A_n = mu/(lam n) = M1/((I - I3) n^2)."""
    i3 = ratio * i  # triangle inequality: I3 <= 2 I
    if abs(i3 - i) < 1e-3 * i:
        return
    r = constant_torque([i, i, i3], n, m1)
    a_p, a_n = gyroscopic_amplitudes(i, i3, n, m1)
    assert r.precession_amplitude == pytest.approx(a_p, rel=1e-12, abs=1e-300)
    assert r.nutation_amplitude == pytest.approx(a_n, rel=1e-12, abs=1e-300)
    assert r.precession_frequency == pytest.approx(i3 * n / i, rel=1e-12)
    assert r.nutation_frequency == n
    # centre of the epicycloid: A_n - A_p = -M1 / (I3 n^2)
    assert r.mean_tilt[0] == pytest.approx(-m1 / (i3 * n * n), rel=1e-9, abs=1e-300)


def test_lecture_formulas_and_initial_conditions():
    """w(0) = 0, theta(0) = 0, w' (0) = mu e1 (the torque), theta1(t) as on slide 46."""
    r = constant_torque([10, 10, 20], 2.0, 0.4)
    assert r.lam == pytest.approx((10 - 20) * 2.0 / 10)
    assert r.mu == pytest.approx(0.04)
    np.testing.assert_allclose(r.omega(0.0), [0, 0, 2.0], atol=1e-15)
    np.testing.assert_allclose(r.angles(0.0), [0, 0, 0], atol=1e-15)
    dt = 1e-6
    np.testing.assert_allclose((r.omega(dt) - r.omega(-dt))[:2] / (2 * dt), [0.04, 0.0],
                               atol=1e-9)
    t = np.array([0.3, 1.7])
    th1 = r.mu / r.lam * ((1 - np.cos((r.lam - 2.0) * t)) / (r.lam - 2.0)
                          + (1 - np.cos(2.0 * t)) / 2.0)  # slide 46, before the A_p, A_n form
    th2 = r.mu / r.lam * (np.sin((r.lam - 2.0) * t) / (r.lam - 2.0) - np.sin(2.0 * t) / 2.0)
    np.testing.assert_allclose(r.angles(t)[:, 0], th1, rtol=1e-12)
    np.testing.assert_allclose(r.angles(t)[:, 1], th2, rtol=1e-12)
    assert r.angles(np.zeros((2, 5))).shape == (2, 5, 3)


def test_vector_torque_phase():
    """(M1, M2, 0) = |M| (cos phi, sin phi, 0): the scalar solution turned by phi."""
    a = constant_torque([10, 10, 20], 2.0, [3e-3, 4e-3, 0.0])
    b = constant_torque([10, 10, 20], 2.0, 5e-3)
    assert a.torque == pytest.approx(5e-3) and a.torque_phase == pytest.approx(math.atan2(4, 3))
    t = np.linspace(0, 10, 7)
    c, s = 0.6, 0.8
    rot = np.array([[c, -s], [s, c]])
    np.testing.assert_allclose(a.omega(t)[:, :2], b.omega(t)[:, :2] @ rot.T, atol=1e-15)
    np.testing.assert_allclose(a.angles(t)[:, :2], b.angles(t)[:, :2] @ rot.T, atol=1e-15)
    neg = constant_torque([10, 10, 20], 2.0, [-5e-3, 0.0, 0.0])
    np.testing.assert_allclose(neg.angles(t), constant_torque([10, 10, 20], 2.0, -5e-3).angles(t),
                               atol=1e-15)


def test_rejects_bad_input():
    with pytest.raises(ValueError, match="polhode.simulate"):
        constant_torque([10, 12, 20], 2.0, 1e-3)
    with pytest.raises(ValueError, match="axisymmetric"):
        constant_torque([20, 10, 10], 2.0, 1e-3)  # symmetric about axis 1, not 3
    with pytest.raises(ValueError, match="M3"):
        constant_torque([10, 10, 20], 2.0, [1e-3, 0.0, 1e-4])
    with pytest.raises(ValueError, match="torque"):
        constant_torque([10, 10, 20], 2.0, [1e-3, 0.0])
    with pytest.raises(ValueError, match="rate"):
        constant_torque([10, 10, 20], 0.0, 1e-3)
    with pytest.raises(ValueError, match="spherical"):
        constant_torque([10, 10, 10], 2.0, 1e-3)
    with pytest.raises(ValueError, match="polhode.mass.principal"):
        constant_torque([[10, 1, 0], [1, 10, 0], [0, 0, 20]], 2.0, 1e-3)
    with pytest.raises(ValueError, match="t"):
        constant_torque([10, 10, 20], 2.0, 1e-3).angles([0.0, np.inf])
    with pytest.raises(ValueError, match="transverse_inertia"):
        gyroscopic_amplitudes(10.0, 10.0, 1.0, 1.0)


def test_reports():
    r = constant_torque([10, 10, 20], 2.0, [3e-3, 4e-3, 0.0])
    d = r.to_dict()
    json.dumps(d, allow_nan=False)
    assert set(d) == {"transverse_inertia", "axial_inertia", "rate", "rate_rpm", "torque",
                      "torque_phase", "lam", "mu", "precession_amplitude",
                      "precession_frequency", "nutation_amplitude", "nutation_frequency",
                      "tilt_bound", "mean_tilt"}
    assert "precession" in repr(r) and r._repr_markdown_().startswith("**ConstantTorque")
