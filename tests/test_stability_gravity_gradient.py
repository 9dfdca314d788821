"""Tests of polhode.stability.gravity_gradient and the (k1, k3)-plane helpers (slides 47-59).

Independent truths: a complex-step Jacobian of the full nonlinear gravity-gradient Euler
equations with "321" kinematics relative to the orbit frame, written here from first principles
(torque ``3 n^2 c x I c``, ``w_BA = w_BN - C_BA w_AN``, the kinematic matrix built from the
elementary rotations, not copied from the slides); numpy eigenvalues and polynomial algebra;
the Kelvin-Tait-Chetaev picture (damped linear system) for the energy-sink remark; the triangle
inequality for the admissible square.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numerics import complex_step_jacobian, sorted_eigs

from polhode import _validate
from polhode.stability import (
    MU_EARTH,
    REGION_DEBRA_DELP,
    REGION_LAGRANGE,
    REGION_UNSTABLE,
    gravity_gradient,
    gravity_gradient_orientations,
    k_plane_admissible,
    k_plane_boundaries,
    k_plane_conditions,
    k_plane_region,
    moments_from_k,
    roll_yaw_matrix,
    roll_yaw_roots,
)

# ------------------------------------------------------------------ nonlinear model (independent)


def r1(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])


def r2(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def r3(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def gg_rhs(x, moments, n):
    """x = (w_BN_B, theta1, theta2, theta3); C_BA = R1(th1) R2(th2) R3(th3) (passive)."""
    w, (t1, t2, t3) = x[:3], x[3:]
    c_ba = r1(t1) @ r2(t2) @ r3(t3)
    nadir_b = c_ba @ np.array([0.0, 0.0, 1.0])
    torque = 3.0 * n**2 * np.cross(nadir_b, moments * nadir_b)
    wdot = (torque - np.cross(w, moments * w)) / moments
    w_ba = w - c_ba @ np.array([0.0, -n, 0.0])  # orbit frame turns at -n a2
    e1, e2, e3 = np.eye(3)
    kin = np.column_stack([e1, r1(t1) @ e2, r1(t1) @ r2(t2) @ e3])  # w_BA = kin @ theta_dot
    return np.concatenate([wdot, np.linalg.solve(kin, w_ba)])


valid_moments = st.tuples(*[st.floats(1.0, 100.0) for _ in range(3)]).filter(
    lambda m: m[0] + m[1] > m[2] * 1.01 and m[1] + m[2] > m[0] * 1.01
    and m[0] + m[2] > m[1] * 1.01)


@settings(max_examples=40, deadline=None)
@given(valid_moments, st.floats(1e-4, 2.0))
def test_roll_yaw_matrix_against_nonlinear_jacobian(moments, n):
    """The slide-57 matrix and the pitch equation are the exact linearisation of the full model."""
    m = np.array(moments)
    x0 = np.array([0.0, -n, 0.0, 0.0, 0.0, 0.0])
    # it is an equilibrium: exact zeros (identity rotations, parallel cross products)
    assert np.allclose(gg_rhs(x0, m, n), 0.0, atol=1e-15 * n * n)
    jac = complex_step_jacobian(lambda x: gg_rhs(x, m, n), x0)
    # new coordinates y = (th1, th3, th1', th3', th2, th2'), th' = jac[3:] @ dx
    t = np.array([np.eye(6)[3], np.eye(6)[5], jac[3], jac[5], np.eye(6)[4], jac[4]])
    a = t @ jac @ np.linalg.inv(t)
    r = gravity_gradient(m, mean_motion=n)
    tol = 1e-9 * n * n
    np.testing.assert_allclose(a[:4, :4], np.array(r.roll_yaw_matrix), atol=tol)
    np.testing.assert_allclose(a[:4, 4:], 0.0, atol=tol)
    np.testing.assert_allclose(a[4:, :4], 0.0, atol=tol)
    np.testing.assert_allclose(a[4:, 4:], [[0, 1], [-3 * n * n * (m[0] - m[2]) / m[1], 0]],
                               atol=tol)
    # and slide 57 written with the inertias, before the k substitution
    i1, i2, i3 = m
    slide = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                      [4 * n**2 * (i3 - i2) / i1, 0, 0, n * (i3 - i2 + i1) / i1],
                      [0, n**2 * (i1 - i2) / i3, n * (i2 - i1 - i3) / i3, 0]])
    np.testing.assert_allclose(np.array(r.roll_yaw_matrix), slide, atol=tol)
    # characteristic polynomial of the whole 6x6 = pitch quadratic x reported quartic
    pitch_poly = [1.0, 0.0, 3 * n * n * (i1 - i3) / i2]
    scale = n ** np.arange(7.0)  # coefficient of s^(6-k) has units of n^k
    np.testing.assert_allclose(np.poly(jac) / scale,
                               np.polymul(pitch_poly, r.characteristic_polynomial) / scale,
                               atol=1e-9)
    # and, where the roots are simple, the eigenvalues themselves
    pitch = np.sqrt(complex(-3 * n * n * (i1 - i3) / i2))
    got = sorted_eigs(list(r.roll_yaw_roots) + [pitch, -pitch], decimals=7)
    gaps = np.abs(got[:, None] - got[None, :]) + np.eye(6) * n
    if gaps.min() > 1e-3 * n:
        np.testing.assert_allclose(got, sorted_eigs(np.linalg.eigvals(jac), decimals=7),
                                   atol=1e-7 * n)


@settings(max_examples=100, deadline=None)
@given(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(1e-4, 10.0))
def test_characteristic_polynomial_and_roots(k1, k3, n):
    """s^4 + s^2 n^2 (1 + 3 k1 + k1 k3) + 4 n^4 k1 k3 is det(sI - A); its roots are eig(A)."""
    a = roll_yaw_matrix(k1, k3, n)
    scale = n ** np.arange(5.0)  # coefficient of s^(4-k) has units of n^k
    np.testing.assert_allclose(np.poly(a) / scale, [1, 0, 1 + 3 * k1 + k1 * k3, 0, 4 * k1 * k3],
                               atol=1e-12)
    roots = np.array(roll_yaw_roots(k1, k3, n))
    # each root satisfies the polynomial (relative to the size of its terms)
    for s in roots:
        terms = [s**4, s**2 * n**2 * (1 + 3 * k1 + k1 * k3), 4 * n**4 * k1 * k3]
        assert abs(sum(terms)) <= 1e-12 * max(1e-300, max(abs(x) for x in terms))
    # and match the eigenvalues as a set (away from double roots, where both are ill-conditioned)
    b, c = 1 + 3 * k1 + k1 * k3, 4 * k1 * k3
    assume(abs(b * b - 4 * c) > 1e-3 and abs(c) > 1e-6)
    np.testing.assert_allclose(sorted_eigs(roots, decimals=7),
                               sorted_eigs(np.linalg.eigvals(a), decimals=7), atol=1e-7 * n)


def test_roots_accurate_for_tiny_k1k3():
    """The cancellation-free quadratic keeps the small root: x2 ~ -4 k1 k3 / b."""
    k1, k3 = 0.5, 1e-12
    roots = roll_yaw_roots(k1, k3, 1.0)
    small = min(abs(z) for z in roots)
    b = 1 + 3 * k1 + k1 * k3
    assert small == pytest.approx(math.sqrt(4 * k1 * k3 / b), rel=1e-6)


# ------------------------------------------------------------------ regions


@pytest.mark.parametrize("k1, k3, region, failed", [
    (0.5, 0.2, "Lagrange", ()),
    (0.9, 0.1, "Lagrange", ()),
    (-0.1, -0.2, "DeBra-Delp", ()),
    (0.2, 0.5, "unstable", ("pitch",)),
    (-0.1, -0.9, "unstable", ("roll_yaw_discriminant",)),
    (0.5, -0.5, "unstable", ("roll_yaw_c",)),
    (-0.5, -0.6, "unstable", ("roll_yaw_b", "roll_yaw_discriminant")),
])
def test_regions_at_known_points(k1, k3, region, failed):
    code = {"Lagrange": REGION_LAGRANGE, "DeBra-Delp": REGION_DEBRA_DELP,
            "unstable": REGION_UNSTABLE}[region]
    assert int(k_plane_region(k1, k3)) == code
    cond = k_plane_conditions(k1, k3)
    assert sorted(k for k in ("pitch", "roll_yaw_b", "roll_yaw_c", "roll_yaw_discriminant")
                  if not cond[k]) == sorted(failed)
    r = gravity_gradient(moments_from_k(k1, k3, 7.0), mean_motion=1e-3)
    assert r.k1 == pytest.approx(k1, rel=1e-12) and r.k3 == pytest.approx(k3, rel=1e-12)
    assert r.region == region
    assert len(r.failed_conditions) == len(failed)


def test_region_grid_against_numerical_eigenvalues():
    """Vectorised classification over a grid = marginal stability of the numeric eigenvalues."""
    k1, k3 = np.meshgrid(np.linspace(-0.99, 0.99, 45), np.linspace(-0.985, 0.985, 45))
    region = k_plane_region(k1, k3)
    assert region.shape == k1.shape
    cond = k_plane_conditions(k1, k3)
    for a, b, reg, stable in zip(k1.ravel(), k3.ravel(), region.ravel(), cond["stable"].ravel(),
                                 strict=True):
        bb, cc = 1 + 3 * a + a * b, a * b
        margins = [abs(a - b), abs(bb), abs(cc), abs(bb * bb - 16 * cc)]
        if min(margins) < 1e-3:
            continue  # too close to a boundary for a numerical verdict
        eig = np.linalg.eigvals(roll_yaw_matrix(a, b, 1.0))
        numeric = np.max(np.abs(eig.real)) < 1e-6 and a > b  # pitch: I1 > I3 <=> k1 > k3
        assert bool(stable) == numeric
        assert (reg != REGION_UNSTABLE) == numeric
        if numeric:
            assert reg == (REGION_LAGRANGE if a > 0 else REGION_DEBRA_DELP)
    # Lagrange on the square is exactly k1 > k3 > 0 (slide 58)
    inside = (k1 > k3) & (k3 > 0)
    assert np.array_equal(region == REGION_LAGRANGE, inside)
    assert (region == REGION_DEBRA_DELP).sum() > 0


def test_energy_sink_remark_kelvin_tait_chetaev():
    """With damping of the relative rates, Lagrange points decay and DeBra-Delp points grow."""
    for k1, k3 in [(0.5, 0.2), (0.8, 0.7), (-0.1, -0.2), (-0.05, -0.3)]:
        r = gravity_gradient(moments_from_k(k1, k3), mean_motion=1.0)
        a = np.array(r.roll_yaw_matrix)
        a[2, 2] = a[3, 3] = -0.01  # th'' += -eps th'
        max_re = np.linalg.eigvals(a).real.max()
        if r.region == "Lagrange":
            assert r.energy_sink_verdict == "stable" and max_re < 0
        else:
            assert r.region == "DeBra-Delp"
            assert r.energy_sink_verdict == "unstable" and max_re > 0


# ------------------------------------------------------------------ pitch, frequencies, orbit


def test_pitch_and_orbit():
    r = gravity_gradient([20, 25, 10], orbit_radius=7.0e6)
    n = math.sqrt(MU_EARTH / 7.0e6**3)
    assert r.mean_motion == pytest.approx(n, rel=1e-15)
    assert r.orbit_period == pytest.approx(2 * math.pi * math.sqrt(7.0e6**3 / MU_EARTH), rel=1e-14)
    assert r.pitch_frequency == pytest.approx(n * math.sqrt(3 * 10 / 25), rel=1e-14)
    roots = np.array(r.roll_yaw_roots)
    np.testing.assert_allclose(sorted(np.abs(roots.imag))[::2], r.roll_yaw_frequencies,
                               rtol=1e-12)
    assert np.allclose(roots.real, 0)
    back = gravity_gradient([20, 25, 10], mean_motion=n)
    assert back.orbit_radius == pytest.approx(7.0e6, rel=1e-12)
    flipped = gravity_gradient([10, 25, 20], mean_motion=n)  # I1 < I3
    assert flipped.pitch_verdict == "unstable"
    assert flipped.pitch_growth_rate == pytest.approx(n * math.sqrt(3 * 10 / 25), rel=1e-14)
    equal = gravity_gradient([15, 25, 15], mean_motion=n)
    assert equal.pitch_verdict == "degenerate" and equal.region == "unstable"


# ------------------------------------------------------------------ the k plane


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.999, 0.999), st.floats(-0.999, 0.999), st.floats(0.1, 100.0))
def test_every_point_of_the_square_is_a_body(k1, k3, i1):
    """moments_from_k inverts (k1, k3) and its moments pass the triangle inequality."""
    m = moments_from_k(k1, k3, i1)
    _validate.inertia_tensor(m)  # raises if not a rigid body
    assert (m[1] - m[2]) / m[0] == pytest.approx(k1, abs=1e-12)
    assert (m[1] - m[0]) / m[2] == pytest.approx(k3, abs=1e-12)
    assert bool(k_plane_admissible(k1, k3))


@settings(max_examples=200, deadline=None)
@given(valid_moments)
def test_every_body_is_in_the_square(moments):
    r = gravity_gradient(moments, mean_motion=1.0)
    assert bool(k_plane_admissible(r.k1, r.k3))
    assert int(k_plane_region(r.k1, r.k3)) == {"unstable": 0, "Lagrange": 1,
                                               "DeBra-Delp": 2}[r.region]


def test_boundaries():
    curves = k_plane_boundaries(801)
    assert set(curves) == {"k1 = k3", "k1 = 0", "k3 = 0", "1 + 3 k1 + k1 k3 = 0",
                           "(1 + 3 k1 + k1 k3)^2 = 16 k1 k3"}
    for name, (a, b) in curves.items():
        ok = np.isfinite(a) & np.isfinite(b)
        assert ok.sum() > 20, name
        a, b = a[ok], b[ok]
        assert np.all(np.abs(a) <= 1) and np.all(np.abs(b) <= 1)
        residual = {"k1 = k3": a - b, "k1 = 0": a, "k3 = 0": b,
                    "1 + 3 k1 + k1 k3 = 0": 1 + 3 * a + a * b,
                    "(1 + 3 k1 + k1 k3)^2 = 16 k1 k3": (1 + 3 * a + a * b) ** 2 - 16 * a * b}[name]
        np.testing.assert_allclose(residual, 0.0, atol=1e-12)
    # the discriminant curve bounds the DeBra-Delp region: stable just above it, not just below
    a, b = curves["(1 + 3 k1 + k1 k3)^2 = 16 k1 k3"]
    sel = np.isfinite(b) & (a < 0) & (b < a - 0.02) & (1 + 3 * a + a * b > 0.05)
    assert sel.sum() > 5
    assert np.all(k_plane_region(a[sel], b[sel] + 1e-4) == REGION_DEBRA_DELP)
    assert np.all(k_plane_region(a[sel], b[sel] - 1e-4) == REGION_UNSTABLE)
    # the curve touches the top edge k3 = 1 at k1 = 1/4
    assert (1 + 0.75 + 0.25) ** 2 == pytest.approx(16 * 0.25)


# ------------------------------------------------------------------ orientations


def test_orientations_enumerate_all_proper_alignments():
    moments = np.array([12.0, 25.0, 20.0])
    ranked = gravity_gradient_orientations(moments, mean_motion=1e-3)
    assert len(ranked) == 24
    mats = [np.array(e.C_BA) for e in ranked]
    assert len({m.tobytes() for m in mats}) == 24
    for e, m in zip(ranked, mats, strict=True):
        assert np.allclose(m @ m.T, np.eye(3)) and round(np.linalg.det(m)) == 1
        i_a = m.T @ np.diag(moments) @ m  # inertia in orbit-frame components
        assert np.allclose(i_a, np.diag(np.diag(i_a)))
        # exact: C_BA has entries 0 and +-1, so both sides are the moments themselves
        np.testing.assert_allclose(e.result.moments, np.diag(i_a), rtol=1e-15)
    ranks = [{"Lagrange": 0, "DeBra-Delp": 1, "unstable": 2}[e.result.region] for e in ranked]
    assert ranks == sorted(ranks)
    # slide 59: major axis on the orbit normal, minor to nadir, intermediate along the velocity
    lagrange = [e for e in ranked if e.result.region == "Lagrange"]
    assert len(lagrange) == 4
    for e in lagrange:
        m = np.abs(np.array(e.C_BA))
        assert m[1, 1] == 1 and m[2, 0] == 1 and m[0, 2] == 1  # a2 = +-b2, a1 = +-b3, a3 = +-b1
    assert ranked.best.label in {e.label for e in lagrange}


def test_orientations_show_debra_delp():
    moments = moments_from_k(-0.1, -0.2, 10.0)  # this body flown as given is DeBra-Delp
    ranked = gravity_gradient_orientations(moments, orbit_radius=7.0e6)
    regions = [e.result.region for e in ranked]
    assert regions[:4] == ["Lagrange"] * 4
    assert "DeBra-Delp" in regions
    identity = next(e for e in ranked if e.label == "a1:+b1 a2:+b2 a3:+b3")
    assert identity.result.region == "DeBra-Delp"


# ------------------------------------------------------------------ inputs and reports


def test_rejects_bad_input():
    with pytest.raises(ValueError, match="orbit_radius, mean_motion"):
        gravity_gradient([10, 20, 25])
    with pytest.raises(ValueError, match="orbit_radius, mean_motion"):
        gravity_gradient([10, 20, 25], orbit_radius=7e6, mean_motion=1e-3)
    with pytest.raises(ValueError, match="orbit_radius"):
        gravity_gradient([10, 20, 25], orbit_radius=-7e6)
    with pytest.raises(ValueError, match="mean_motion"):
        gravity_gradient([10, 20, 25], mean_motion=0.0)
    with pytest.raises(ValueError, match="mu"):
        gravity_gradient([10, 20, 25], orbit_radius=7e6, mu=0.0)
    with pytest.raises(ValueError, match="polhode.mass.principal"):
        gravity_gradient([[10, 0, 0], [0, 20, 2], [0, 2, 25]], mean_motion=1e-3)
    with pytest.raises(ValueError, match="k1"):
        k_plane_region([0.1, np.nan], [0.1, 0.2])
    with pytest.raises(ValueError, match="k1, k3"):
        k_plane_region([0.1, 0.2], [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="k3"):
        moments_from_k(0.1, 1.0)
    with pytest.raises(ValueError, match="orbit_radius, mean_motion"):
        gravity_gradient_orientations([10, 20, 25])


def test_reports():
    r = gravity_gradient([20, 25, 10], orbit_radius=7.0e6)
    d = r.to_dict()
    json.dumps(d, allow_nan=False)
    assert set(d) == {"moments", "mean_motion", "orbit_radius", "orbit_period", "mu", "k1", "k3",
                      "pitch_verdict", "pitch_frequency", "pitch_frequency_ratio",
                      "pitch_growth_rate", "roll_yaw_matrix", "characteristic_polynomial",
                      "roll_yaw_roots", "roll_yaw_verdict", "roll_yaw_frequencies",
                      "roll_yaw_frequency_ratios", "region", "verdict", "failed_conditions",
                      "potential_stiffness", "energy_sink_verdict", "notes"}
    assert "Lagrange" in repr(r) and r._repr_markdown_().startswith("**GravityGradient")
    bad = gravity_gradient([10, 25, 20], mean_motion=1e-3)
    json.dumps(bad.to_dict(), allow_nan=False)
    assert "pitch: k1 > k3" in repr(bad)
    ranked = gravity_gradient_orientations([12, 25, 20], mean_motion=1e-3)
    dd = ranked.to_dict()
    json.dumps(dd, allow_nan=False)
    assert len(dd["entries"]) == 24 and set(dd["entries"][0]) == {"C_BA", "label", "result"}
    assert "Lagrange" in repr(ranked) and "| quantity | value |" in ranked._repr_markdown_()
    assert "Lagrange" in repr(ranked.best)
