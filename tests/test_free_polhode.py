"""Tests for polhode.free.polhodes and the figures of polhode.plotting.free (slides 20-25).

Independent truths used here: the ellipsoid equations themselves, evaluated with the full
inertia tensor in body axes (w.I.w = 2T, |I w|^2 = H^2); the bound J_min <= I* <= J_max of
slide 24 (a property of all inputs, checked with hypothesis); the tight DOP853 integration of
tests/test_free_exact.py, with its event location, for the time between intermediate-axis flips;
the linearised growth rate of slide 18 for the logarithmic law near the intermediate axis; and
Poinsot's construction (w . H / |H| = 2T / |H| for the herpolhode).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from test_free_exact import IDENTITY, integrate, random_inertia

from polhode.free import (
    axisymmetric,
    ellipsoid_semi_axes,
    exact,
    flip_time,
    herpolhode,
    i_star,
    polhode,
    polhode_family,
    separatrices,
)
from polhode.plotting.free import ellipsoids_figure, polhodes_figure, rates_figure

#: relative residual of a point computed from the closed form: a few roundings per component,
#: for a full tensor the principal axes of eigh (LAPACK, per processor) orthonormal to ~16 eps,
#: and the residual's own products and sums: 45 eps (measured 15)
ROUND_OFF = 1e-14
EPS = np.finfo(float).eps


def tensor(draw_rng, J):
    R = Rotation.random(random_state=draw_rng).as_matrix()
    return R @ np.diag(J) @ R.T


@settings(deadline=None, max_examples=60)
@given(seed=st.integers(0, 2**32 - 1), full=st.booleans())
def test_polhode_points_lie_on_both_ellipsoids(seed, full):
    """Sampled polhode points satisfy both ellipsoid equations to round-off (slide 20) and
    I* = H^2/2T lies in [J_min, J_max] (slide 24), for random bodies and rates."""
    rng = np.random.default_rng(seed)
    J = random_inertia(rng, margin=0.01)
    inertia = tensor(rng, J) if full else J
    w0 = rng.normal(size=3) * 10.0 ** rng.uniform(-2, 2)
    p = polhode(inertia, w0)
    # H^2 / 2T of sums of positive terms: within ~8u of the exact I*, which is in the interval
    assert J.min() * (1 - 1e-14) <= i_star(inertia, w0) <= J.max() * (1 + 1e-14)
    assert p.I_star == i_star(inertia, w0)        # pinned: the same expression, same inputs
    e, h = p.residuals(p.points(128))
    assert np.max(np.abs(e)) < ROUND_OFF and np.max(np.abs(h)) < ROUND_OFF
    if p.kind == "circulation":
        timed = p.points(32, spacing="time")
        e, h = p.residuals(timed)
        assert np.max(np.abs(e)) < 1e-13 and np.max(np.abs(h)) < 1e-13
        # w0 back through the amplitude and phase (a few ulp each) and the axes: 45 eps of |w0|
        np.testing.assert_allclose(timed[0], w0, rtol=0, atol=1e-14 * np.linalg.norm(w0))
        # the closed form (uniform in amplitude) passes through w0: its nearest sample is
        # within the sample spacing (perimeter / 4096 < 2 pi max(a, b, d) / 4096)
        pts = p.points(4096)
        spacing = 2 * math.pi * max(p.a, p.b, abs(p.d)) / 4096
        assert np.min(np.linalg.norm(pts - w0, axis=1)) < spacing


def test_semi_axes():
    """Energy ellipsoid sqrt(2T/J_i), momentum ellipsoid H/J_i (slide 20)."""
    J = np.array([2.0, 4.0, 5.0])
    w = np.array([0.3, -0.2, 0.7])
    e, h = ellipsoid_semi_axes(J, w)
    two_T = float(np.sum(J * w * w))
    H = float(np.linalg.norm(J * w))
    # not the same operations (fsum there; a plain sum and BLAS's dot here): sqrt(2T / J) is
    # within 3u (fsum) and 3.5u (two additions) of exact, together 3.25 eps; H / J within 4u
    # and 4.5u, 4.25 eps
    np.testing.assert_allclose(e, np.sqrt(two_T / J), rtol=4 * EPS)
    np.testing.assert_allclose(h, H / J, rtol=5 * EPS)
    # a point on an axis of each ellipsoid satisfies its equation
    for k in range(3):
        assert J[k] * e[k] ** 2 == pytest.approx(two_T, rel=1e-15)
        assert (J[k] * h[k]) ** 2 == pytest.approx(H * H, rel=1e-15)


def test_circulation_axis_from_polhode_and_motion():
    """The polhode circulates about the axis whose rate never changes sign in the motion."""
    J = np.array([2.0, 3.0, 4.0])
    for w0, axis in (([0.1, 0.2, 1.0], "major"), ([1.0, 0.2, 0.1], "minor")):
        p = polhode(J, w0)
        assert p.axis == axis and p.axis == exact(J, w0).axis
        pts = p.points(400)
        k = 2 if axis == "major" else 0
        assert np.all(np.sign(pts[:, k]) == np.sign(w0[k]))
        for i in {0, 1, 2} - {k}:
            assert np.any(pts[:, i] > 0) and np.any(pts[:, i] < 0)


def test_special_cases_reduce_to_points():
    """I* = J_max or J_min: the polhode is the point of a permanent rotation (slide 22)."""
    J = [2.0, 3.0, 4.0]
    for w0 in ([0.0, 0.0, 1.3], [-0.5, 0.0, 0.0], [0.0, 2.0, 0.0]):
        p = polhode(J, w0)
        assert p.kind == "steady" and p.points(10).shape == (1, 3)
    assert polhode(J, [0.0, 0.0, 1.3]).I_star == 4.0
    assert polhode(J, [-0.5, 0.0, 0.0]).I_star == 2.0


def test_family_for_fixed_momentum():
    """Polhodes for fixed H (slide 25): every curve on the momentum ellipsoid of that H,
    with its own I* (the energy varies), the major family above J_mid, the minor below; the
    separatrices on both ellipsoids with I* = J_mid; six permanent rotations."""
    J = np.array([1.0, 2.0, 3.0])
    H = 2.5
    fam = polhode_family(J, H=H, n_curves=3, n_points=100)
    assert len(fam.curves) == 12
    for cv, Is, axis in zip(fam.curves, fam.I_stars, fam.axes, strict=True):
        Iw = cv * J
        np.testing.assert_allclose(np.sum(Iw * Iw, axis=1), H * H, rtol=ROUND_OFF)
        np.testing.assert_allclose(np.sum(J * cv * cv, axis=1), H * H / Is, rtol=ROUND_OFF)
        assert (Is > 2.0) == (axis == "major") and 1.0 < Is < 3.0
    for sep in fam.separatrices:
        np.testing.assert_allclose(np.sum((sep * J) ** 2, axis=1), H * H, rtol=ROUND_OFF)
        np.testing.assert_allclose(np.sum(J * sep * sep, axis=1), H * H / 2.0, rtol=ROUND_OFF)
        # through +-(H / J_mid) e_2 (within the sample spacing)
        step = 2.0 * math.pi * H / 1.0 / 99
        assert np.min(np.linalg.norm(sep - [0.0, H / 2.0, 0.0], axis=1)) < step
        assert np.min(np.linalg.norm(sep - [0.0, -H / 2.0, 0.0], axis=1)) < step
    np.testing.assert_allclose(np.abs(fam.points).max(axis=1), H / np.array([3, 3, 2, 2, 1, 1]))
    assert fam.point_axes == ["major", "major", "intermediate", "intermediate", "minor", "minor"]
    assert "PolhodeFamily" in repr(fam) and "| polhodes | 12 |" in fam._repr_markdown_()


def test_separatrix_polhode_is_the_motion():
    """On the separatrix the motion (sech/tanh) stays on the separatrix ellipse through w0."""
    J = [3.0, 4.0, 6.0]
    w0 = [1.0, 0.3, 0.5]
    p = polhode(J, w0)
    assert p.kind == "separatrix"
    seps = separatrices(J, H=p.H, n=2000)
    w = exact(J, w0).omega(np.linspace(-30.0, 30.0, 50))
    d = [np.min(np.linalg.norm(seps[k][None, :, :] - w[:, None, :], axis=2), axis=1).max()
         for k in range(2)]
    assert min(d) < 2e-3
    e, h = p.residuals(p.points(64))
    assert np.max(np.abs(e)) < ROUND_OFF and np.max(np.abs(h)) < ROUND_OFF
    with pytest.raises(ValueError, match="spacing"):
        p.points(64, spacing="time")
    with pytest.raises(ValueError, match="axisymmetric"):
        separatrices([2.0, 2.0, 3.0])


def _flip_events(J, w0, t_final):
    """Times at which the integrated intermediate-axis rate w_2 changes sign."""
    def crossing(t, y, *args):
        return y[5]
    sol = integrate(J, w0, IDENTITY, np.array([0.0, t_final]), events=crossing)
    return sol.t_events[0]


@pytest.mark.parametrize("eps, rtol", [(1e-2, 1e-11), (-1e-2, 1e-11), (1e-3, 1e-9),
                                       (-1e-3, 1e-9), (1e-4, 3e-8)])
def test_flip_time_against_integration(eps, rtol):
    """Dzhanibekov flips: for a spin close to the intermediate axis, w_2 changes sign every
    flip_time seconds; the integration locates the sign changes by event detection. The
    interval depends on 1 - m (1.3e-4, 1.3e-6, 1.3e-8 here) like ln(1/(1 - m)), so the
    reference's energy error of ~1e-13 shifts it by ~1e-13/(1 - m): the tolerance follows
    (measured 9e-13, 1.3e-10, 6.5e-9)."""
    J = np.array([2.0, 3.0, 4.0])
    w0 = np.array([abs(eps), 1.0, eps])
    T = flip_time(J, w0)
    events = _flip_events(J, w0, 3.2 * T)
    assert len(events) == 3
    np.testing.assert_allclose(np.diff(events), T, rtol=rtol)


def test_flip_time_logarithmic_law():
    """Near the intermediate axis T_flip ~ (2 / sigma) ln(4 / k') with the linearised growth
    rate sigma of slide 18, sigma^2 = n^2 (J3 - J2)(J2 - J1) / (J1 J3), n = w_2: the exact
    value approaches the law as the perturbation shrinks."""
    J = np.array([2.0, 3.0, 4.0])
    previous = math.inf
    for eps in (1e-3, 1e-5, 1e-7):
        w0 = np.array([eps, 1.0, eps])
        sol = exact(J, w0)
        sigma = abs(sol.omega(0.0)[1]) * math.sqrt((4.0 - 3.0) * (3.0 - 2.0) / (2.0 * 4.0))
        law = 2.0 / sigma * math.log(4.0 / math.sqrt(sol.m1))
        gap = abs(flip_time(J, w0) / law - 1.0)
        assert gap < previous
        previous = gap
    assert previous < 1e-5
    assert flip_time(J, [0.0, 1.0, 0.0]) == math.inf          # permanent rotation
    assert flip_time([3.0, 4.0, 6.0], [1.0, 0.3, 0.5]) == math.inf   # separatrix


def test_herpolhode_on_the_invariable_plane():
    """Poinsot: w . H/|H| = 2T/|H| at all times (the invariable plane), for an asymmetric and
    an axisymmetric body; for the latter the herpolhode is a circle of radius
    |w| sin(space-cone half-angle)."""
    J = np.array([2.0, 3.0, 4.0])
    w0 = np.array([0.3, 0.4, 1.0])
    sol = exact(J, w0, q0=[0.6, 0.0, 0.8, 0.0])
    t = np.linspace(0.0, 200.0, 500)
    w_L = herpolhode(sol, t)
    np.testing.assert_allclose(w_L[:, 2], 2.0 * sol.T / sol.H, rtol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(w_L, axis=1),
                               np.linalg.norm(sol.omega(t), axis=1), rtol=1e-13)
    m = axisymmetric([2.0, 2.0, 3.0], w0)
    w_L = herpolhode(m, t)
    r = np.linalg.norm(w0) * math.sin(m.space_cone_half_angle)
    np.testing.assert_allclose(np.hypot(w_L[:, 0], w_L[:, 1]), r, rtol=1e-12)
    with pytest.raises(ValueError, match="motion"):
        herpolhode("not a motion", t)


@pytest.mark.parametrize("call, match", [
    (lambda: polhode([1.0, 2.0], [0, 0, 1]), "inertia"),
    (lambda: polhode([1.0, 2.0, 2.5], [0, 0]), "omega0"),
    (lambda: polhode([1.0, 2.0, 2.5], [0, 0, 1]).points(1), "n"),
    (lambda: polhode([1.0, 2.0, 2.5], [0, 0.1, 1]).points(8, spacing="arc"), "spacing"),
    (lambda: i_star([1.0, 2.0, 2.5], [0, 0, 0]), "omega0"),
    (lambda: polhode_family([1.0, 2.0, 2.5], H=-1.0), "H"),
    (lambda: polhode_family([1.0, 2.0, 2.5], n_curves=0), "n_curves"),
    (lambda: polhode_family([1.0, 2.0, 2.5], n_points=1), "n_points"),
    (lambda: flip_time([1.0, 2.0, 2.5], [0, np.inf, 1]), "omega0"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_reports():
    p = polhode([2.0, 3.0, 4.0], [0.1, 0.2, 1.0])
    for text in (repr(p), p._repr_markdown_()):
        assert "circulation (major axis)" in text and "I* = H^2/2T" in text


# ----------------------------------------------------------------------------- figures
def test_polhodes_figure_content():
    """The drawn curves are the family's: on the momentum ellipsoid, separatrices included."""
    J = np.array([1.0, 2.0, 3.0])
    fig = polhodes_figure(J, H=1.0, n_curves=2, n_points=60)
    ax = fig.axes[0]
    curves = [np.array(ln.get_data_3d()).T for ln in ax.lines]
    assert len(curves) == 8 + 2 + 1
    for cv in curves[:-1]:
        np.testing.assert_allclose(np.sum((cv * J) ** 2, axis=1), 1.0, rtol=1e-13)
    assert curves[-1].shape == (6, 3)
    labels = [ln.get_label() for ln in ax.lines]
    assert "separatrices ($I^* = I_{mid}$)" in labels
    assert "[rad/s]" in ax.get_xlabel()


def test_ellipsoids_figure_content():
    J = [1.0, 2.0, 3.0]
    w0 = np.array([0.2, 0.1, 1.0])
    fig = ellipsoids_figure(J, w0, n_points=100)
    ax = fig.axes[0]
    pol = np.array(ax.lines[0].get_data_3d()).T
    e, h = polhode(J, w0).residuals(pol)
    assert np.max(np.abs(e)) < ROUND_OFF and np.max(np.abs(h)) < ROUND_OFF
    np.testing.assert_allclose(pol[0], pol[-1])          # closed
    assert len(ax.collections) == 2                      # the two ellipsoids


def test_rates_figure_content():
    """Top panel: exact rates and the numerical ones; bottom: their difference, small."""
    J = [1.0, 2.0, 3.0]
    w0 = [0.2, 0.1, 1.0]
    fig = rates_figure(J, w0, 30.0, n=120)
    top, bottom = fig.axes
    t, w1 = top.lines[0].get_data()
    # pinned: the figure plots exact(J, w0).omega(t) itself
    np.testing.assert_allclose(w1, exact(J, w0).omega(t)[:, 0], rtol=0, atol=1e-15)
    _, err = bottom.lines[0].get_data()
    assert np.max(err) < 1e-9 and bottom.get_yscale() == "log"

    class Traj:   # any object with .t and .omega, e.g. a polhode.simulate trajectory
        t = np.linspace(0.0, 5.0, 20)
        omega = exact(J, w0).omega(t)
    fig = rates_figure(J, w0, None, trajectory=Traj())
    assert np.max(fig.axes[1].lines[0].get_data()[1]) <= 1e-300
    with pytest.raises(ValueError, match="t_final"):
        rates_figure(J, w0, -1.0)
