"""Pitch libration on an elliptic orbit: periodic solutions, Floquet multipliers and the (e, K)
chart, each against something independent (the circular closed form and today's circular
analysis, a second integrator of the second-order equation, the linear forced response, and
long simulations of the full nonlinear 3-D model)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import polhode
from polhode import GravityGradient, KeplerOrbit, Spacecraft
from polhode.integrators.pitch_splitting import monodromy, steps_for
from polhode.stability import gravity_gradient
from polhode.stability.elliptic_pitch import (
    pitch_chart,
    pitch_libration,
    pitch_periodic_solutions,
)


def _second_order(e, K):
    def f(v, y):
        return [y[1], (2 * e * math.sin(v) * (y[1] - 1) - 3 * K * math.sin(y[0]) * math.cos(y[0]))
                / (1 + e * math.cos(v))]
    return f


def _scipy_flow(e, K, y0, v_end=2 * math.pi):
    return solve_ivp(_second_order(e, K), (0.0, v_end), y0, method="DOP853", rtol=1e-13,
                     atol=1e-14).y[:, -1]


@pytest.mark.parametrize("K", [-0.7, -0.1, 0.05, 0.3, 0.5, 0.9])
def test_circular_orbit_is_the_lecture_pitch_oscillator(K):
    """e = 0: theta = 0 with tr M = 2 cos(2 pi sqrt(3K)) (2 cosh for K < 0), the libration
    frequency sqrt(3K) n of today's circular analysis."""
    s = pitch_libration(0.0, K)
    assert s.slope == 0.0 and s.amplitude == 0.0
    w = math.sqrt(3 * abs(K))
    exact = 2 * math.cos(2 * math.pi * w) if K > 0 else 2 * math.cosh(2 * math.pi * w)
    assert s.trace == pytest.approx(exact, rel=1e-7, abs=1e-7)
    assert s.verdict == ("stable" if K > 0 else "unstable")
    if K > 0:                             # body with I1 - I3 = K I2, axes along the orbit frame
        gg = gravity_gradient([0.75 + K / 2, 1.0, 0.75 - K / 2], orbit_radius=7.0e6)
        assert gg.pitch_frequency / gg.mean_motion == pytest.approx(w, rel=1e-12)
    chart = pitch_chart([0.0], [K])
    assert chart.trace[0, 0] == pytest.approx(s.trace, rel=1e-12, abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(e=st.floats(0.0, 0.9), K=st.floats(-1.0, 1.0), slope=st.floats(-2.0, 2.0),
       theta0=st.floats(-1.5, 1.5))
def test_monodromy_is_area_preserving_to_round_off(e, K, slope, theta0):
    """The splitting's tangent map has det = 1 along any motion (Liouville's theorem holds for
    the discrete symplectic map), to round-off of its entries."""
    m = np.empty((2, 2))
    monodromy(theta0, slope, e, K, steps_for(e), m)
    assert abs(np.linalg.det(m) - 1.0) < 1e-13 * max(1.0, float(np.max(np.abs(m))) ** 2)


@pytest.mark.parametrize("e, K", [(0.05, 0.8), (0.3, 0.2), (0.6, 0.1), (0.9, 0.05), (0.4, -0.5)])
def test_periodic_solution_and_multipliers_by_a_second_integrator(e, K):
    """scipy's DOP853 on the second-order equation: the solution comes back after 2 pi, and the
    monodromy by central differences of that flow (in (theta, theta')) has the same trace and
    determinant (the trace is invariant under the change of variables to (theta, p))."""
    s = pitch_libration(e, K)
    growth = max(1.0, abs(s.trace))              # an unstable solution amplifies every error
    assert s.residual < 1e-10 * growth           # two discretisations: shooting, monodromy
    y0 = np.array([0.0, s.slope])
    np.testing.assert_allclose(_scipy_flow(e, K, y0), y0, atol=1e-9 * growth)
    h = 1e-6
    cols = [(_scipy_flow(e, K, y0 + h * d) - _scipy_flow(e, K, y0 - h * d)) / (2 * h)
            for d in np.eye(2)]
    M = np.column_stack(cols)
    assert np.trace(M) == pytest.approx(s.trace, rel=1e-6, abs=1e-6)
    assert np.linalg.det(M) == pytest.approx(1.0, abs=1e-6 * growth ** 2)
    assert abs(s.determinant - 1.0) < 1e-12 * max(1.0, s.trace ** 2)
    assert np.prod(np.abs(s.multipliers)) == pytest.approx(1.0, rel=1e-9)


def test_small_eccentricity_is_the_linear_forced_response():
    """theta'' + 3 K theta = -2 e sin v to first order in e: theta = -2 e sin v / (3K - 1)."""
    for K in (0.05, 0.2, 0.6, 0.9):
        s = pitch_libration(1e-4, K)
        assert s.slope == pytest.approx(-2e-4 / (3 * K - 1), rel=2e-3)
        assert s.amplitude == pytest.approx(2e-4 / abs(3 * K - 1), rel=3e-3)


def test_step_refinement():
    """Twice the steps moves the slope by < 1e-10 and tr M by < 1e-8 relative (steps_for)."""
    from polhode.integrators.pitch_splitting import shoot
    m = np.empty((2, 2))
    for e, K in [(0.0, 0.5), (0.3, 0.2), (0.6, 0.1), (0.9, 0.05), (0.9, -0.5)]:
        n = steps_for(e)
        out = []
        for steps in (n, 2 * n):
            s = shoot(0.0, 0.5 * (e > 0), e, K, steps, m)
            monodromy(0.0, s, e, K, steps, m)
            out.append((s, m[0, 0] + m[1, 1]))
        assert abs(out[0][0] - out[1][0]) < 1e-10
        assert abs(out[0][1] - out[1][1]) < 1e-8 * max(1.0, abs(out[1][1]))


def test_all_periodic_solutions_of_the_circular_orbit():
    found = pitch_periodic_solutions(0.0, 0.5, slopes=np.linspace(-0.5, 0.5, 5))
    by_center = {round(s.center, 6): s for s in found}
    assert set(by_center) == {0.0, round(math.pi / 2, 6)}
    assert by_center[0.0].verdict == "stable"            # the equilibria of slide 56
    assert by_center[round(math.pi / 2, 6)].verdict == "unstable"


def test_chart_continuation_agrees_with_direct_shooting():
    e = np.linspace(0.0, 0.5, 11)
    K = np.array([-0.5, 0.1, 0.25, 0.6, 0.9])
    chart = pitch_chart(e, K)
    assert chart.verdict.shape == (11, 5)
    checked = 0
    for i in range(11):
        for j in range(5):
            if chart.verdict[i, j] == -2:
                continue
            s = pitch_libration(e[i], K[j], slope=chart.slope[i, j])
            assert s.slope == pytest.approx(chart.slope[i, j], abs=1e-10)
            assert s.trace == pytest.approx(chart.trace[i, j], rel=1e-9, abs=1e-9)
            checked += 1
    assert checked > 30
    d = chart.to_dict()
    assert len(d["verdict"]) == 11 and d["e"][0] == 0.0


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="K:"):
        pitch_libration(0.1, 1.5)
    with pytest.raises(ValueError, match="e:"):
        pitch_libration(1.0, 0.5)
    with pytest.raises(ValueError, match="e_values"):
        pitch_chart([0.3, 0.1], [0.5])
    with pytest.raises(ValueError, match="K_values"):
        pitch_chart([0.0, 0.1], [2.0])


def _full_model_growth(e, K, slope, periods):
    """Perturb the periodic solution by 1e-6 rad at perigee and simulate the full nonlinear 3-D
    model (polhode.simulate, DOP853) for ``periods`` orbits; the largest distance from the
    periodic solution at the perigee passages, in (theta, theta') over the initial 1e-6."""
    orbit = KeplerOrbit(4.0e7, e)             # perigee above the Earth up to e = 0.84
    sc = Spacecraft([0.75 + K / 2, 1.0, 0.75 - K / 2], torques=[GravityGradient(orbit)])
    d0 = 1e-6
    q0 = [math.cos(d0 / 2), 0.0, math.sin(d0 / 2), 0.0]
    traj = polhode.simulate(sc, [0.0, (slope - 1.0) * orbit.peak_rate, 0.0],
                            periods * orbit.period, q0=q0, rtol=1e-11, atol=1e-15,
                            sample_dt=orbit.period)
    C = traj.dcm(relative_to="orbit")
    theta = np.arctan2(C[:, 2, 0], C[:, 0, 0])
    rate = (traj.omega[:, 1] / orbit.peak_rate) + 1.0          # theta' = d theta / d v at perigee
    return float(np.max(np.hypot(theta, rate - slope)) / d0)


@pytest.mark.slow
def test_verdicts_agree_with_the_full_nonlinear_model():
    """200 random (e, K) points away from the stability boundaries (|tr M| < 1.8 or a multiplier
    above 1.5): a stable periodic libration keeps a 1e-6 perturbation within 50x over 20 orbits
    of the full 3-D model; an unstable one amplifies it more than 1000x."""
    rng = np.random.default_rng(7)
    stable = unstable = 0
    while stable + unstable < 200:
        e, K = float(rng.uniform(0.0, 0.7)), float(rng.uniform(-1.0, 1.0))
        s = pitch_libration(e, K)
        if not s.found or s.amplitude > 1.2:
            continue
        big = float(np.max(np.abs(s.multipliers)))
        if abs(s.trace) < 1.8:
            growth = _full_model_growth(e, K, s.slope, 20)
            assert growth < 50, (e, K, s.trace, growth)
            stable += 1
        elif big > 1.5:
            growth = _full_model_growth(e, K, s.slope, 20)
            assert growth > 1e3, (e, K, s.trace, growth)
            unstable += 1
    assert stable > 30 and unstable > 30
