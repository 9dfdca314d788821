"""Tests of polhode.stability.dual_spin (lecture slides 31-38, Examples I and II).

Independent truths: the lecture's worked examples (interval ends in rpm); eigenvalues of a
complex-step Jacobian of the nonlinear dual-spin Euler equations written here; scipy simulations
of small perturbations; a simulation with the lecture's viscous fuel-ball damper (slide 30) for
the energy-sink verdict; direct membership tests of the two criteria.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numerics import complex_step_jacobian, sorted_eigs, zero_crossing_frequency
from scipy.integrate import solve_ivp

from polhode.stability import dual_spin
from polhode.units import rpm, to_rpm

LECTURE = dict(inertia=[10.0, 30.0, 20.0], axis=3, rate=rpm(60), rotor_inertia=2.0)


def dual_spin_rhs(w, moments, axis, h):
    """Body with a rotor of constant relative momentum h along `axis` (slide 31):
    I w' + w x (I w + h e_a) = 0."""
    e = np.zeros(3)
    e[axis - 1] = 1.0
    return -np.cross(w, moments * w + h * e) / moments


# ------------------------------------------------------------------ the lecture's examples


def test_example_I_rigid_ranges():
    """Example I (slide 37): rigid, axis 3 stable for w_R > 300 rpm or w_R < -300 rpm."""
    r = dual_spin(**LECTURE)
    (lo0, hi0), (lo1, hi1) = r.ranges_rpm("rigid")
    assert lo0 == -math.inf and hi1 == math.inf
    assert hi0 == pytest.approx(-300.0, abs=1e-9)
    assert lo1 == pytest.approx(300.0, abs=1e-9)
    np.testing.assert_allclose(to_rpm(np.array(r.rigid_critical_speeds)), [-300, 300], atol=1e-9)
    for w, ok in [(-301, True), (-299, False), (0, False), (299, False), (301, True)]:
        assert r.is_stable(rpm(w), "rigid") is ok


def test_example_II_energy_sink_ranges():
    """Example II (slide 38): with dissipation stable for w_R > 300 rpm or w_R < -600 rpm."""
    r = dual_spin(**LECTURE)
    (lo0, hi0), (lo1, hi1) = r.ranges_rpm("energy_sink")
    assert lo0 == -math.inf and hi1 == math.inf
    assert hi0 == pytest.approx(-600.0, abs=1e-9)
    assert lo1 == pytest.approx(300.0, abs=1e-9)
    assert to_rpm(r.energy_sink_pole) == pytest.approx(-600.0, abs=1e-9)
    for w, ok in [(-601, True), (-599, False), (-450, False), (-301, False), (299, False),
                  (301, True)]:
        assert r.is_stable(rpm(w), "energy_sink") is ok
    # slide 38: in (-600, -300) rpm the two models disagree
    assert r.is_stable(rpm(-450), "rigid") and not r.is_stable(rpm(-450), "energy_sink")


def test_at_reports_both_models_and_factors():
    r = dual_spin(**LECTURE)
    n, i_r = rpm(60), 2.0
    for w_rpm in (-700, -450, 0, 450):
        w = rpm(w_rpm)
        p = r.at(w)
        h = i_r * w
        k = (n * (20 - 10) + h) * (n * (20 - 30) + h) / (10 * 30)  # slide 32, a=3, b=1, c=2
        assert p.stiffness == pytest.approx(k, rel=1e-13)
        assert p.axial_momentum == pytest.approx(20 * n + h, rel=1e-14)
        f = [((20 - 10) * n + h) / (20 * n + h), ((20 - 30) * n + h) / (20 * n + h)]  # slide 36
        np.testing.assert_allclose(p.energy_sink_factors, f, rtol=1e-13)
        assert (p.energy_sink_verdict == "stable") == (min(f) > 0) == r.is_stable(w, "energy_sink")
        assert (p.rigid_verdict == "marginally stable") == (k > 0) == r.is_stable(w, "rigid")
        if k > 0:
            assert r.nutation_frequency(w) == pytest.approx(math.sqrt(k), rel=1e-13)
        else:
            with pytest.raises(ValueError, match="rotor_rate"):
                r.nutation_frequency(w)


# ------------------------------------------------------------------ against the nonlinear model


valid_moments = st.tuples(*[st.floats(2.0, 100.0) for _ in range(3)]).filter(
    lambda m: m[0] + m[1] > m[2] * 1.001 and m[1] + m[2] > m[0] * 1.001
    and m[0] + m[2] > m[1] * 1.001)


@settings(max_examples=60, deadline=None)
@given(valid_moments, st.sampled_from([1, 2, 3]), st.floats(-10.0, 10.0),
       st.floats(0.05, 0.9), st.floats(-300.0, 300.0))
def test_eigenvalues_match_complex_step_jacobian(moments, axis, rate, rotor_frac, rotor_rate):
    """Reported eigenvalues = eigenvalues of d(RHS)/dw of the nonlinear dual-spin equations."""
    m = np.array(moments)
    i_r = rotor_frac * m[axis - 1]
    r = dual_spin(m, axis, rate, i_r)
    p = r.at(rotor_rate)
    w0 = np.zeros(3)
    w0[axis - 1] = rate
    jac = complex_step_jacobian(lambda w: dual_spin_rhs(w, m, axis, i_r * rotor_rate), w0)
    scale = max(1.0, abs(rate), abs(i_r * rotor_rate) / m.min())
    # det(s Id - J) = s (s^2 + K): well conditioned even where K = 0 (a Jordan block)
    np.testing.assert_allclose(np.poly(jac) / scale ** np.arange(4.0),
                               np.array([1.0, 0.0, p.stiffness, 0.0]) / scale ** np.arange(4.0),
                               atol=1e-10)
    np.testing.assert_allclose(np.real_if_close(np.poly(p.eigenvalues)), np.poly(jac),
                               atol=1e-9 * scale**2)
    if abs(p.stiffness) > 1e-6 * scale**2:  # simple roots: compare the eigenvalues themselves
        np.testing.assert_allclose(sorted_eigs(p.eigenvalues),
                                   sorted_eigs(np.linalg.eigvals(jac)), atol=1e-8 * scale,
                                   rtol=1e-9)


@pytest.mark.parametrize("w_rpm", [-700.0, -450.0, 350.0, 900.0])
def test_nutation_frequency_against_simulation(w_rpm):
    """Zero-crossing frequency of a small perturbation of the lecture's vehicle = sqrt(K)."""
    r = dual_spin(**LECTURE)
    m, n, w = np.array(LECTURE["inertia"]), LECTURE["rate"], rpm(w_rpm)
    h = LECTURE["rotor_inertia"] * w
    f_expected = r.nutation_frequency(w)
    y0 = np.array([1e-6 * n, 0.0, n])
    t = np.linspace(0.0, 20 * 2 * math.pi / f_expected, 8001)
    sol = solve_ivp(lambda _, y: dual_spin_rhs(y, m, 3, h), (0, t[-1]), y0, t_eval=t,
                    method="DOP853", rtol=1e-11, atol=1e-16)
    assert zero_crossing_frequency(t, sol.y[1]) == pytest.approx(f_expected, rel=1e-6)


@pytest.mark.parametrize("w_rpm", [-200.0, 0.0, 250.0])
def test_growth_rate_against_simulation(w_rpm):
    """Log slope of the transverse rate inside (-300, 300) rpm = sqrt(-K)."""
    r = dual_spin(**LECTURE)
    m, n, w = np.array(LECTURE["inertia"]), LECTURE["rate"], rpm(w_rpm)
    p = r.at(w)
    assert p.rigid_verdict == "unstable"
    tau = 1.0 / p.growth_rate
    y0 = np.array([1e-10 * n, 0.0, n])
    t = np.linspace(0.0, 12 * tau, 2001)
    sol = solve_ivp(lambda _, y: dual_spin_rhs(y, m, 3, LECTURE["rotor_inertia"] * w),
                    (0, t[-1]), y0, t_eval=t, method="DOP853", rtol=1e-12, atol=1e-22)
    amp = np.hypot(sol.y[0], sol.y[1])
    window = (t > 3 * tau) & (amp < 1e-5 * n)
    assert window.sum() > 100
    assert np.polyfit(t[window], np.log(amp[window]), 1)[0] == pytest.approx(p.growth_rate,
                                                                              rel=5e-4)


def fuel_ball_dual_spin_rhs(y, moments, h, slug_inertia, viscosity):
    """Dual spinner (rotor momentum h on axis 3) with the viscous fuel slug of slide 30."""
    w, s = y[:3], y[3:]
    big_h = moments * w + np.array([0.0, 0.0, h])
    wd = (-np.cross(w, big_h) + viscosity * s) / (moments - slug_inertia)
    sd = -wd - np.cross(w, s) - viscosity / slug_inertia * s
    return np.concatenate([wd, sd])


@pytest.mark.parametrize("w_rpm", [450.0, -450.0, -750.0])
def test_energy_sink_verdict_with_fuel_slug_damper(w_rpm):
    """A dissipative vehicle (slide 30's fuel slug) nutates down in the energy-sink stable set and
    up in (-600, -300) rpm, where the rigid model wrongly says stable (slide 38)."""
    r = dual_spin(**LECTURE)
    m, n, w = np.array(LECTURE["inertia"]), LECTURE["rate"], rpm(w_rpm)
    y0 = np.array([1e-3, 0.0, n, 0.0, 0.0, 0.0])
    sol = solve_ivp(lambda _, y: fuel_ball_dual_spin_rhs(y, m, 2.0 * w, 1.0, 0.5), (0, 50.0), y0,
                    t_eval=np.linspace(0, 50, 1001), method="DOP853", rtol=1e-8, atol=1e-12)
    amp = np.hypot(sol.y[0], sol.y[1])
    start, end = amp[:100].max(), amp[-100:].max()
    assert r.is_stable(w, "rigid")
    if r.is_stable(w, "energy_sink"):
        assert end < 0.5 * start
    else:
        assert end > 10 * start


# ------------------------------------------------------------------ properties


@settings(max_examples=200, deadline=None)
@given(valid_moments, st.sampled_from([1, 2, 3]), st.floats(-10.0, 10.0),
       st.floats(0.01, 0.99), st.floats(-1e3, 1e3))
def test_energy_sink_set_is_subset_of_rigid_set(moments, axis, rate, rotor_frac, rotor_rate):
    """Slide 36: dissipation only shrinks the stable set; both criteria as written on the slides."""
    m = np.array(moments)
    i_r = rotor_frac * m[axis - 1]
    r = dual_spin(m, axis, rate, i_r)
    h = i_r * rotor_rate
    a = axis - 1
    b, c = [k for k in range(3) if k != a]
    rigid = (rate * (m[a] - m[b]) + h) * (rate * (m[a] - m[c]) + h) > 0
    den = m[a] * rate + h
    assume(abs(den) > 1e-9 and min(abs(rate * (m[a] - m[k]) + h) for k in (b, c)) > 1e-9)
    sink = ((m[a] - m[b]) * rate + h) / den > 0 and ((m[a] - m[c]) * rate + h) / den > 0
    assert r.is_stable(rotor_rate, "rigid") == rigid
    assert r.is_stable(rotor_rate, "energy_sink") == sink
    if sink:
        assert rigid
    for lo, hi in r.energy_sink_ranges:  # interval containment
        assert any(lo >= lo2 and hi <= hi2 for lo2, hi2 in r.rigid_ranges)


@settings(max_examples=60, deadline=None)
@given(valid_moments, st.sampled_from([1, 2, 3]), st.floats(0.1, 10.0), st.floats(0.05, 0.9))
def test_sign_symmetry(moments, axis, rate, rotor_frac):
    """(n, w_R) -> (-n, -w_R) is the same motion seen with time reversed: same verdicts."""
    m = np.array(moments)
    i_r = rotor_frac * m[axis - 1]
    pos, neg = dual_spin(m, axis, rate, i_r), dual_spin(m, axis, -rate, i_r)
    for model in ("rigid", "energy_sink"):
        mirrored = sorted((-hi, -lo) for lo, hi in pos.ranges(model))
        np.testing.assert_allclose(np.array(neg.ranges(model)), np.array(mirrored), rtol=1e-12)


def test_zero_rotor_speed_is_principal_spin():
    """w_R = 0 reduces to the rigid body (slide 26): intermediate axis unstable, others not."""
    from polhode.stability import principal_spin
    for axis in (1, 2, 3):
        p = dual_spin([10, 25, 20], axis, 2.0, 1.0).at(0.0)
        q = principal_spin([10, 25, 20], axis, 2.0)
        assert p.rigid_verdict == q.rigid_verdict
        assert p.energy_sink_verdict == q.energy_sink_verdict
        assert p.stiffness == pytest.approx(q.stiffness, rel=1e-14)


def test_pure_wheel():
    """rate = 0: any wheel speed stiffens the body; frequency |h| / sqrt(I_b I_c)."""
    r = dual_spin([10, 30, 20], 3, 0.0, 2.0)
    assert r.ranges("rigid") == ((-math.inf, 0.0), (0.0, math.inf))
    assert r.ranges("energy_sink") == ((-math.inf, 0.0), (0.0, math.inf))
    assert r.nutation_frequency(50.0) == pytest.approx(100.0 / math.sqrt(300.0), rel=1e-14)
    assert not r.is_stable(0.0)
    assert r.at(0.0).energy_sink_verdict == "degenerate"
    assert any("pure wheel" in n for n in r.notes)


def test_pole_and_boundaries():
    r = dual_spin(**LECTURE)
    pole = r.at(r.energy_sink_pole)  # zero total axial momentum
    assert pole.energy_sink_verdict == "unstable" and pole.energy_sink_factors is None
    assert pole.rigid_verdict == "marginally stable"
    assert pole.nutation_frequency == pytest.approx(rpm(60), rel=1e-12)  # K = n^2 there
    edge = r.at(r.rigid_critical_speeds[1])
    assert edge.rigid_verdict == "degenerate" and not r.is_stable(r.rigid_critical_speeds[1])


# ------------------------------------------------------------------ inputs and reports


def test_rejects_bad_input():
    with pytest.raises(ValueError, match="rotor_inertia"):
        dual_spin([10, 30, 20], 3, 1.0, 20.0)  # not smaller than I_3
    with pytest.raises(ValueError, match="rotor_inertia"):
        dual_spin([10, 30, 20], 1, 1.0, 12.0)
    with pytest.raises(ValueError, match="rotor_inertia"):
        dual_spin([10, 30, 20], 3, 1.0, 0.0)
    with pytest.raises(ValueError, match="axis: expected a principal-axis number"):
        dual_spin([10, 30, 20], 3.0, 1.0, 2.0)
    with pytest.raises(ValueError, match="axis"):
        dual_spin([10, 30, 20], 0, 1.0, 2.0)
    with pytest.raises(ValueError, match="rate"):
        dual_spin([10, 30, 20], 3, float("inf"), 2.0)
    r = dual_spin(**LECTURE)
    with pytest.raises(ValueError, match="model"):
        r.is_stable(1.0, model="flexible")
    with pytest.raises(ValueError, match="rotor_rate"):
        r.is_stable("fast")


def test_reports():
    r = dual_spin(**LECTURE)
    d = r.to_dict()
    json.dumps(d, allow_nan=False)
    assert set(d) == {"moments", "axis", "rate", "rate_rpm", "rotor_inertia",
                      "rigid_critical_speeds", "rigid_critical_speeds_rpm", "energy_sink_pole",
                      "energy_sink_pole_rpm", "rigid_ranges", "rigid_ranges_rpm",
                      "energy_sink_ranges", "energy_sink_ranges_rpm", "notes"}
    assert d["energy_sink_ranges_rpm"][0][0] is None
    assert d["energy_sink_ranges_rpm"][0][1] == pytest.approx(-600.0, abs=1e-9)
    assert "-600" in repr(r) and "300" in repr(r)
    assert r._repr_markdown_().startswith("**DualSpin")
    p = r.at(rpm(-450))
    json.dumps(p.to_dict(), allow_nan=False)
    assert set(p.to_dict()) == {"rotor_rate", "rotor_rate_rpm", "wheel_momentum",
                                "axial_momentum", "stiffness", "rigid_verdict",
                                "nutation_frequency", "growth_rate", "eigenvalues",
                                "energy_sink_factors", "energy_sink_verdict", "det_H3", "det_H4",
                                "notes"}
    assert "marginally stable" in repr(p) and "| quantity | value |" in p._repr_markdown_()
