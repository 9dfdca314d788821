"""Tests of polhode.stability.principal_spin (lecture slides 25-29, 33-35).

Independent truths: eigenvalues of a complex-step Jacobian of the nonlinear Euler equations
written here with numpy; short scipy simulations of a small perturbation (frequency from zero
crossings, growth from the log slope); a direct sampling of the kinetic energy on the
fixed-momentum surface; a simulation with the lecture's viscous fuel-ball damper (slide 30).
"""
from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numerics import complex_step_jacobian, sorted_eigs, zero_crossing_frequency
from scipy.integrate import solve_ivp

from polhode.stability import principal_spin
from polhode.units import rpm

# ------------------------------------------------------------------ independent models


def euler_rhs(w, moments):
    """Torque-free Euler equations I w' = -w x (I w), any dtype (complex-step friendly)."""
    return -np.cross(w, moments * w) / moments


valid_moments = st.tuples(*[st.floats(1.0, 100.0) for _ in range(3)]).filter(
    lambda m: m[0] + m[1] > m[2] * 1.001 and m[1] + m[2] > m[0] * 1.001
    and m[0] + m[2] > m[1] * 1.001)


# ------------------------------------------------------------------ slide 26 verdicts


@pytest.mark.parametrize("perm", list(itertools.permutations([10.0, 20.0, 30.0])))
@pytest.mark.parametrize("axis", [1, 2, 3])
def test_major_minor_intermediate_verdicts(perm, axis):
    """Slide 26: major and minor axes marginally stable, intermediate unstable; major-axis rule."""
    r = principal_spin(perm, axis, rpm(60))
    moment = perm[axis - 1]
    kind = {30.0: "major", 20.0: "intermediate", 10.0: "minor"}[moment]
    assert r.axis_kind == kind
    assert r.rigid_verdict == ("unstable" if kind == "intermediate" else "marginally stable")
    assert r.energy_sink_verdict == ("stable" if kind == "major" else "unstable")
    assert r.energy_extremum == {"major": "minimum", "minor": "maximum",
                                 "intermediate": "saddle"}[kind]


def test_lecture_body_closed_form():
    """I = diag(10, 30, 20), n = 60 rpm about axis 3 (intermediate): K = -n^2/3 (slide 26)."""
    n = rpm(60)
    r = principal_spin([10, 30, 20], 3, n)
    assert r.stiffness == pytest.approx(n**2 * (20 - 10) * (20 - 30) / (10 * 30), rel=1e-15)
    assert r.growth_rate == pytest.approx(n / math.sqrt(3.0), rel=1e-15)
    assert r.e_folding_time == pytest.approx(math.sqrt(3.0) / n, rel=1e-15)
    assert r.nutation_frequency is None
    major = principal_spin([10, 30, 20], 2, n)  # sqrt(n^2 (30-10)(30-20)/(10*20)) = n
    assert major.nutation_frequency == pytest.approx(n, rel=1e-15)
    assert major.nutation_period == pytest.approx(2 * math.pi / n, rel=1e-15)


@settings(max_examples=60, deadline=None)
@given(valid_moments, st.sampled_from([1, 2, 3]),
       st.floats(-20.0, 20.0).filter(lambda x: abs(x) > 0.05))
def test_eigenvalues_match_complex_step_jacobian(moments, axis, rate):
    """Eigenvalues of the reported linearisation = eigenvalues of d(Euler RHS)/dw at n e_a."""
    m = np.array(moments)
    assume(min(abs(m[axis - 1] - m[k]) for k in range(3) if k != axis - 1) > 1e-3 * m.max())
    r = principal_spin(m, axis, rate)
    w0 = np.zeros(3)
    w0[axis - 1] = rate
    jac = complex_step_jacobian(lambda w: euler_rhs(w, m), w0)
    expected = sorted_eigs(np.linalg.eigvals(jac))
    got = sorted_eigs(r.eigenvalues)
    scale = max(1.0, abs(rate))
    np.testing.assert_allclose(got, expected, atol=1e-9 * scale, rtol=1e-9)
    # the slide-26 stiffness: d2(dw_b)/dt2 = (J^2)_bb dw_b with (J^2)_bb = -K
    b = [k for k in range(3) if k != axis - 1][0]
    assert (jac @ jac)[b, b] == pytest.approx(-r.stiffness, rel=1e-10, abs=1e-12 * scale**2)


@pytest.mark.parametrize("moments, axis", [([10, 30, 20], 2), ([10, 30, 20], 1),
                                           ([12, 14, 20], 3), ([5, 6, 4], 2)])
def test_nutation_frequency_against_simulation(moments, axis):
    """Zero-crossing frequency of a small perturbation in the nonlinear simulation = sqrt(K)."""
    m = np.array(moments, dtype=float)
    n = 3.0
    r = principal_spin(m, axis, n)
    assert r.rigid_verdict == "marginally stable"
    w0 = np.zeros(3)
    w0[axis - 1] = n
    b = [k for k in range(3) if k != axis - 1][0]
    w0[b] = 1e-5 * n  # the frequency shift is second order: ~1e-10 relative
    period = 2 * math.pi / r.nutation_frequency
    t = np.linspace(0.0, 20 * period, 8001)
    sol = solve_ivp(lambda _, w: euler_rhs(w, m), (0, t[-1]), w0, t_eval=t, method="DOP853",
                    rtol=1e-11, atol=1e-14)
    f = zero_crossing_frequency(t, sol.y[[k for k in range(3) if k not in (axis - 1, b)][0]])
    assert f == pytest.approx(r.nutation_frequency, rel=1e-6)


@pytest.mark.parametrize("moments, axis", [([10, 30, 20], 3), ([10, 20, 30], 2), ([7, 5, 3], 2)])
def test_growth_rate_against_simulation(moments, axis):
    """Log slope of |dw| while it grows from 1e-9 n to 1e-5 n = sqrt(-K) (intermediate axis)."""
    m = np.array(moments, dtype=float)
    n = 2.0
    r = principal_spin(m, axis, n)
    assert r.rigid_verdict == "unstable"
    w0 = np.zeros(3)
    w0[axis - 1] = n
    others = [k for k in range(3) if k != axis - 1]
    w0[others[0]] = 1e-10 * n
    t = np.linspace(0.0, 12.0 * r.e_folding_time, 2001)
    sol = solve_ivp(lambda _, w: euler_rhs(w, m), (0, t[-1]), w0, t_eval=t, method="DOP853",
                    rtol=1e-12, atol=1e-22)
    amp = np.hypot(sol.y[others[0]], sol.y[others[1]])
    # past 3 e-folds the decaying mode is gone; below 1e-5 n the motion is still linear
    window = (t > 3 * r.e_folding_time) & (amp < 1e-5 * n)
    assert window.sum() > 100
    slope = np.polyfit(t[window], np.log(amp[window]), 1)[0]
    assert slope == pytest.approx(r.growth_rate, rel=5e-4)


# ------------------------------------------------------------------ energy sink


def lagrangian_hessian_fd(moments, axis, rate):
    """Bordered Hessian of slide 34 from a complex-step differentiation of L and G."""
    m = np.asarray(moments, dtype=float)
    order = [axis - 1] + [k for k in range(3) if k != axis - 1]  # x = w_a, y, z
    lam = -1.0 / m[axis - 1]
    gamma2 = (m[axis - 1] * rate) ** 2

    def G(v):  # v in (x, y, z) order
        w = np.zeros(3, dtype=v.dtype)
        w[order] = v
        return np.sum(m**2 * w**2) - gamma2

    def gradL(v):
        def L(u):
            w = np.zeros(3, dtype=u.dtype)
            w[order] = u
            return np.sum(m * w**2) + lam * (np.sum(m**2 * w**2) - gamma2)
        return complex_step_jacobian(lambda u: np.atleast_1d(L(u)), v)[0]

    v0 = np.zeros(3)
    v0[0] = rate
    grad_g = complex_step_jacobian(lambda u: np.atleast_1d(G(u)), v0)[0]
    # Hessian by central differences of the exact complex-step gradient (L is quadratic)
    hess = np.array([(gradL(v0 + e) - gradL(v0 - e)) / 2.0 for e in np.eye(3)])
    h4 = np.zeros((4, 4))
    h4[0, 1:] = h4[1:, 0] = grad_g
    h4[1:, 1:] = hess
    return h4


@pytest.mark.parametrize("moments, axis", [([10, 30, 20], 1), ([10, 30, 20], 2),
                                           ([10, 30, 20], 3), ([3, 4, 5], 3)])
def test_bordered_hessian_matches_differentiation(moments, axis):
    """H3, H4 entries (slide 35) against differentiating L and G; determinants vs numpy."""
    r = principal_spin(moments, axis, 1.7)
    h4 = lagrangian_hessian_fd(moments, axis, 1.7)
    np.testing.assert_allclose(np.array(r.H4), h4, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(np.array(r.H3), h4[:3, :3], rtol=1e-12, atol=1e-9)
    assert r.det_H3 == pytest.approx(np.linalg.det(h4[:3, :3]), rel=1e-9)
    assert r.det_H4 == pytest.approx(np.linalg.det(h4), rel=1e-9)
    assert r.lagrange_multiplier == pytest.approx(-1.0 / moments[axis - 1], rel=1e-15)


def energy_is_constrained_minimum(moments, axis, rate, eps=1e-4, samples=64):
    """Sample T on the fixed-|Gamma| surface around n e_a; True iff T rises in every direction."""
    m = np.asarray(moments, dtype=float)
    a = axis - 1
    b, c = [k for k in range(3) if k != a]
    gamma = abs(m[a] * rate)
    t0 = 0.5 * m[a] * rate**2
    rises = []
    for phi in np.linspace(0, 2 * np.pi, samples, endpoint=False):
        w = np.zeros(3)
        w[b], w[c] = eps * rate * np.cos(phi), eps * rate * np.sin(phi)
        rest = gamma**2 - m[b] ** 2 * w[b] ** 2 - m[c] ** 2 * w[c] ** 2
        w[a] = math.copysign(math.sqrt(rest), rate) / m[a]
        rises.append(0.5 * np.sum(m * w**2) - t0 > 0)
    return all(rises)


@settings(max_examples=80, deadline=None)
@given(valid_moments, st.sampled_from([1, 2, 3]), st.floats(0.1, 10.0))
def test_energy_sink_verdict_is_constrained_minimum(moments, axis, rate):
    """'stable' iff the energy at fixed momentum has a local minimum there (direct sampling)."""
    m = np.array(moments)
    assume(min(abs(m[axis - 1] - m[k]) for k in range(3) if k != axis - 1) > 1e-2 * m.max())
    r = principal_spin(m, axis, rate)
    assert (r.energy_sink_verdict == "stable") == energy_is_constrained_minimum(m, axis, rate)


@settings(max_examples=80, deadline=None)
@given(valid_moments, st.floats(-50.0, 50.0).filter(lambda x: abs(x) > 1e-3))
def test_major_axis_always_energy_sink_stable(moments, rate):
    """Major-axis rule (slide 29): the major axis is stable, the others are not."""
    m = np.array(moments)
    assume(np.sort(m)[2] - np.sort(m)[1] > 1e-9 * m.max())
    assume(np.sort(m)[1] - np.sort(m)[0] > 1e-9 * m.max())
    major = int(np.argmax(m)) + 1
    for axis in (1, 2, 3):
        r = principal_spin(m, axis, rate)
        assert (r.energy_sink_verdict == "stable") == (axis == major)
        if axis == major:
            assert r.det_H3 < 0 and r.det_H4 < 0
        # energy-sink stable is a subset of rigid (marginally) stable
        if r.energy_sink_verdict == "stable":
            assert r.rigid_verdict == "marginally stable"


def fuel_ball_rhs(y, moments, slug_inertia, viscosity):
    """Rahn & Barba viscous spherical fuel slug (slide 30): state (w, sigma)."""
    w, s = y[:3], y[3:]
    wd = (-np.cross(w, moments * w) + viscosity * s) / (moments - slug_inertia)
    sd = -wd - np.cross(w, s) - viscosity / slug_inertia * s
    return np.concatenate([wd, sd])


@pytest.mark.parametrize("axis", [1, 2])
def test_major_axis_rule_with_fuel_slug_damper(axis):
    """With the lecture's dissipative model a minor-axis spin tumbles, a major-axis spin settles."""
    m = np.array([10.0, 25.0, 20.0])
    r = principal_spin(m, axis, 2.0)
    y0 = np.zeros(6)
    y0[axis - 1] = 2.0
    y0[2 if axis == 1 else 0] = 2e-3
    # slug inertia 2 kg m^2, viscosity 5 N m s: the minor-axis tumble e-folds in about 30 s
    sol = solve_ivp(lambda _, y: fuel_ball_rhs(y, m, 2.0, 5.0), (0, 150.0), y0,
                    t_eval=np.linspace(0, 150, 1501), method="DOP853", rtol=1e-8, atol=1e-11)
    transverse = np.delete(sol.y[:3], axis - 1, axis=0)
    amp = np.linalg.norm(transverse, axis=0)
    start, end = amp[:50].max(), amp[-50:].max()
    if r.energy_sink_verdict == "stable":
        assert end < 0.1 * start
    else:
        assert end > 10 * start


# ------------------------------------------------------------------ degenerate cases


def test_degenerate_cases_are_stated():
    tied = principal_spin([20, 20, 10], 1, 1.0)  # I_a = I_b major: flat energy minimum
    assert tied.rigid_verdict == "degenerate" and tied.stiffness == 0.0   # exact: I_a - I_b = 0
    assert tied.energy_sink_verdict == "degenerate" and tied.axis_kind == "major (tied)"
    assert any("plane of equal moments" in n for n in tied.notes)
    tied_minor = principal_spin([10, 10, 20], 1, 1.0)  # axis 3 has more energy room
    assert tied_minor.energy_sink_verdict == "unstable"
    sym = principal_spin([10, 10, 20], 3, 1.0)  # spin about the symmetry axis: fine
    assert sym.rigid_verdict == "marginally stable"
    assert sym.nutation_frequency == pytest.approx(1.0, rel=1e-15)  # (20-10)/10 * n
    sphere = principal_spin([5, 5, 5], 2, 3.0)
    assert sphere.axis_kind == "spherical" and sphere.rigid_verdict == "degenerate"
    assert np.allclose(sphere.eigenvalues, 0)
    rest = principal_spin([10, 30, 20], 3, 0.0)
    assert rest.rigid_verdict == "degenerate" and rest.det_H3 is None
    assert any("rest" in n for n in rest.notes)


# ------------------------------------------------------------------ inputs and reports


def test_rejects_bad_input():
    # a tensor with products of inertia is diagonalised (one numbering: axis 3 nearest body z)
    r = principal_spin([[10, 1, 0], [1, 20, 0], [0, 0, 25]], 3, 1.0)
    assert r.moments[2] == 25.0 and "diagonalised" in r.notes[0]
    with pytest.raises(ValueError, match="axis: a direction must have nonzero length"):
        principal_spin([10, 20, 25], [0.0, 0.0, 0.0], 1.0)
    for bad in (0, 4, 1.5, True, "3", None):
        with pytest.raises(ValueError, match="axis"):
            principal_spin([10, 20, 25], bad, 1.0)
    with pytest.raises(ValueError, match="rate"):
        principal_spin([10, 20, 25], 1, float("nan"))
    with pytest.raises(ValueError, match="inertia"):
        principal_spin([1, 1, 5], 1, 1.0)  # triangle inequality
    with pytest.raises(ValueError, match="inertia"):
        principal_spin([1, -1, 1], 1, 1.0)


def test_accepts_diagonal_tensor():
    a = principal_spin(np.diag([10.0, 30.0, 20.0]), 2, 1.0)
    b = principal_spin([10.0, 30.0, 20.0], 2, 1.0)
    assert a.to_dict() == b.to_dict()


def test_reports():
    r = principal_spin([10, 30, 20], 3, rpm(60))
    d = r.to_dict()
    json.dumps(d, allow_nan=False)
    assert set(d) == {"moments", "axis", "rate", "rate_rpm", "axis_kind", "stiffness",
                      "rigid_verdict", "nutation_frequency", "nutation_period", "growth_rate",
                      "e_folding_time", "eigenvalues", "energy_sink_verdict", "energy_extremum",
                      "lagrange_multiplier", "H3", "H4", "det_H3", "det_H4", "notes"}
    assert d["rate_rpm"] == pytest.approx(60.0, rel=1e-15)
    assert "unstable" in repr(r) and "intermediate" in repr(r)
    md = r._repr_markdown_()
    assert md.startswith("**PrincipalSpin") and "| quantity | value |" in md
    json.dumps(principal_spin([10, 30, 20], 3, 0.0).to_dict(), allow_nan=False)
    with pytest.raises(AttributeError):
        r.rate = 2.0  # frozen
