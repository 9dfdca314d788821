"""Tests for polhode.free.axisymmetric: the lecture's closed forms (slides 12-18).

Independent truths used here: the tight DOP853 integration of Euler's equations and the
quaternion kinematics written in tests/test_free_exact.py (rtol 1e-13), from which the
geometric statements of the lecture are measured directly: the nutation angle between H and
the symmetry axis, the rotation of w about the symmetry axis at lambda, H fixed in inertial
space, the precession of the symmetry axis about H at phi_dot, the space-cone angle between w
and H; the lecture's own alternative formulas (slide 15: phi_dot = w12 / sin(theta) =
I3 n / (I cos(theta)) = I3 psi_dot / ((I - I3) cos(theta)), tan(theta) = (I/I3) tan(gamma));
and polhode.free.exact, an elliptic-function solution by other formulas.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from test_free_exact import IDENTITY, integrate, random_quat, rotation_angle

from polhode.free import axisymmetric, exact
from polhode.plotting.free import cones_figure

RATE_TOL = 1e-10
ANGLE_TOL = 1e-9

moment = st.floats(1.0, 10.0)
rate = st.floats(-2.0, 2.0).filter(lambda x: abs(x) > 1e-3)


def body(I, I3, axis):
    """Principal moments with the symmetry axis along B axis ``axis``."""
    J = np.full(3, float(I))
    J[axis] = I3
    return J


@settings(deadline=None, max_examples=80)
@given(I=moment, ratio=st.floats(0.2, 1.9), w1=rate, w2=rate, n=rate)
def test_lecture_relations(I, ratio, w1, w2, n):
    """Slides 12-17: the named quantities and the lecture's alternative expressions."""
    I3 = ratio * I
    assume(abs(I3 - I) > 1e-6 * I and 2 * I >= I3)
    m = axisymmetric([I, I, I3], [w1, w2, n])
    # ==, and the abs=1e-15 and rel=1e-15 below where they compare an attribute with the
    # expression that defines it (pinned: the same correctly rounded operations); the others are
    # floored by approx's abs=1e-12 at these sizes
    assert m.n == n
    assert m.lam == pytest.approx((I - I3) * n / I, rel=1e-15)
    assert m.w12 == pytest.approx(math.hypot(w1, w2), rel=1e-15)
    assert m.psi_dot == m.lam
    assert math.tan(m.theta) == pytest.approx(I / I3 * math.tan(m.gamma), rel=1e-12)
    assert m.phi_dot == pytest.approx(m.w12 / math.sin(m.theta), rel=1e-12)
    assert m.phi_dot == pytest.approx(I3 * n / (I * math.cos(m.theta)), rel=1e-12)
    assert m.phi_dot == pytest.approx(I3 * m.psi_dot / ((I - I3) * math.cos(m.theta)), rel=1e-12)
    assert m.psi_dot == pytest.approx(n - m.phi_dot * math.cos(m.theta), rel=1e-9, abs=1e-14)
    assert m.body_cone_half_angle == m.gamma
    assert m.space_cone_half_angle == pytest.approx(abs(m.theta - m.gamma), abs=1e-15)
    H = math.hypot(I * m.w12, I3 * n)
    assert m.H == pytest.approx(H, rel=1e-15)
    assert math.cos(m.theta) == pytest.approx(I3 * n / H, rel=1e-12)
    if I3 < I:        # prolate: gamma < theta, cones roll outside, same sense (slide 17)
        assert (m.kind, m.body) == ("prograde", "prolate")
        assert (m.gamma < m.theta) == (n > 0)
        assert np.sign(m.phi_dot) == np.sign(m.psi_dot) * np.sign(n)
    else:
        assert (m.kind, m.body) == ("retrograde", "oblate")
        assert (m.gamma > m.theta) == (n > 0)
        assert np.sign(m.phi_dot) == -np.sign(m.psi_dot) * np.sign(n)
    assert m.period == pytest.approx(2 * math.pi / abs(m.lam), rel=1e-15)


CASES = [
    # (name, I, I3, symmetry axis in B, omega0)
    ("prolate, axis 3", 20.0, 10.0, 2, [0.1, -0.05, 1.0]),
    ("oblate, axis 3", 10.0, 18.0, 2, [0.3, 0.2, -0.8]),
    ("prolate, axis 1", 6.0, 2.0, 0, [-1.2, 0.4, 0.3]),
    ("oblate, axis 2", 4.0, 7.0, 1, [0.2, 0.9, -0.1]),
    ("oblate, transverse-heavy", 4.0, 7.0, 2, [1.5, -0.5, 0.05]),
]


def _geometry(m, q, w):
    """Measured on the integrated motion: H_N, symmetry axis in N and w in N."""
    rot = Rotation.from_quat(q, scalar_first=True)
    H_N = rot.apply(w @ np.asarray(m.inertia).T)
    axis_N = rot.apply(np.tile(m.symmetry_axis_B, (len(w), 1)))
    w_N = rot.apply(w)
    return H_N, axis_N, w_N


def _angle(a, b):
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("ij,ij->i", a, b))


@pytest.mark.parametrize("name, I, I3, axis, w0", CASES, ids=[c[0] for c in CASES])
def test_closed_forms_against_integration(name, I, I3, axis, w0):
    """Rates (slide 12) and attitude against the integration; then, measured on the
    integrated motion: theta stays the nutation angle, w turns about the symmetry axis at
    lambda, H is fixed in N, the symmetry axis precesses about H at phi_dot, and the angle
    between w and H is the space-cone half-angle."""
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    q0 = random_quat(rng)
    J = body(I, I3, axis)
    m = axisymmetric(J, w0, q0=q0)
    # sampled finely enough to unwrap both psi (rate lambda) and phi (rate phi_dot)
    n = int(3.0 * m.period * max(abs(m.lam), m.phi_dot)) + 241
    t = np.linspace(0.0, 3.0 * m.period, n)
    q_ref, w_ref = integrate(J, w0, q0, t)
    assert np.max(np.linalg.norm(m.omega(t) - w_ref, axis=1)) < RATE_TOL * np.linalg.norm(w0)
    assert np.max(rotation_angle(m.attitude(t), q_ref)) < ANGLE_TOL

    H_N, axis_N, w_N = _geometry(m, q_ref, w_ref)
    assert np.max(np.abs(H_N - m.H_N)) < 1e-11 * m.H                     # H fixed in N
    assert np.max(np.abs(_angle(H_N, axis_N) - m.theta)) < 1e-10          # nutation angle
    assert np.max(np.abs(_angle(w_N, H_N) - m.space_cone_half_angle)) < 1e-10
    # w about the symmetry axis: psi = atan2(w1, w2) in P advances at lambda
    w_P = w_ref @ m.C_BP
    psi = np.unwrap(np.arctan2(w_P[:, 0], w_P[:, 1]))
    np.testing.assert_allclose(psi - psi[0], m.lam * t, rtol=0, atol=1e-9)
    assert np.max(np.abs(_angle(w_ref, np.broadcast_to(m.symmetry_axis_B, w_ref.shape))
                         - m.gamma)) < 1e-10                              # body cone
    # symmetry axis precesses about H at phi_dot: azimuth in L = phi - pi/2
    C_LN = Rotation.from_quat(m.q_NL, scalar_first=True).inv()
    a_L = C_LN.apply(axis_N)
    azimuth = np.unwrap(np.arctan2(a_L[:, 1], a_L[:, 0]))
    np.testing.assert_allclose(azimuth - azimuth[0], m.phi_dot * t, rtol=0, atol=1e-9)


def test_full_tensor_with_symmetry_axis_in_any_direction():
    """A rotated axisymmetric tensor: the symmetry axis is found from the distinct eigenvalue."""
    R = Rotation.from_euler("zyx", [0.7, -0.4, 1.3]).as_matrix()
    I_B = R @ np.diag([3.0, 3.0, 5.0]) @ R.T
    w0 = np.array([0.3, -0.6, 0.5])
    q0 = np.array([0.8, 0.0, -0.6, 0.0])
    m = axisymmetric(I_B, w0, q0=q0)
    assert abs(abs(float(m.symmetry_axis_B @ R[:, 2])) - 1.0) < 1e-12
    assert (m.I, m.I3) == (pytest.approx(3.0, rel=1e-14), pytest.approx(5.0, rel=1e-14))
    t = np.linspace(0.0, 2.0 * m.period, 121)
    q_ref, w_ref = integrate(I_B, w0, q0, t)
    assert np.max(np.linalg.norm(m.omega(t) - w_ref, axis=1)) < RATE_TOL * np.linalg.norm(w0)
    assert np.max(rotation_angle(m.attitude(t), q_ref)) < ANGLE_TOL


@settings(deadline=None, max_examples=40)
@given(I=moment, ratio=st.floats(0.2, 1.9), w1=rate, w2=rate, n=rate,
       axis=st.integers(0, 2), t=st.floats(0.0, 1e4))
def test_agrees_with_the_elliptic_solution(I, ratio, w1, w2, n, axis, t):
    """For an exactly axisymmetric body the elliptic solution (m = 0) is the same motion."""
    I3 = ratio * I
    assume(abs(I3 - I) > 1e-6 * I and 2 * I >= I3)
    J = body(I, I3, axis)
    q0 = np.array([0.5, 0.5, -0.5, 0.5])
    a = axisymmetric(J, [w1, w2, n], q0=q0)
    e = exact(J, [w1, w2, n], q0=q0)
    tt = np.array([0.0, t])
    scale = 1.0 + abs(a.phi_dot * t) + abs(a.lam * t)
    assert np.max(np.abs(a.omega(tt) - e.omega(tt))) < 1e-14 * scale * math.hypot(w1, w2, n)
    assert np.max(rotation_angle(a.attitude(tt), e.attitude(tt))) < 1e-14 * scale


def test_spherical_body():
    """I1 = I2 = I3: lambda = 0, constant rates, rotation about H (parallel to w) at |w|."""
    w0 = np.array([0.3, -0.4, 1.2])
    # exact: the axes are the identity, lambda = 0 (cos 0 = 1, sin 0 = 0), so w = w0 to the bit
    m = axisymmetric([5.0, 5.0, 5.0], w0, q0=IDENTITY)
    assert (m.kind, m.lam, m.period) == ("spherical", 0.0, math.inf)
    assert m.phi_dot == pytest.approx(np.linalg.norm(w0), rel=1e-15)
    t = np.linspace(0.0, 10.0, 11)
    np.testing.assert_allclose(m.omega(t), np.broadcast_to(w0, (11, 3)), rtol=0, atol=1e-16)
    r = np.linalg.norm(w0)
    q = np.column_stack([np.cos(0.5 * r * t), np.outer(np.sin(0.5 * r * t), w0 / r)])
    assert np.max(rotation_angle(m.attitude(t), q)) < 1e-14


@pytest.mark.parametrize("w0, theta", [([0.0, 0.0, 1.0], 0.0), ([0.0, 0.0, -1.0], math.pi),
                                       ([0.6, 0.8, 0.0], 0.5 * math.pi)])
def test_special_spins(w0, theta):
    """Spin about the symmetry axis (theta = 0, or pi for n < 0) and pure transverse spin
    (n = 0, theta = pi/2): formulas stay finite and the attitude matches the integration."""
    J = [4.0, 4.0, 6.0]
    m = axisymmetric(J, w0)
    # atan2(0, x) = 0 or pi and atan2(y, 0) = pi/2 are exact in every C99 libm: 1e-15 is slack
    assert m.theta == pytest.approx(theta, abs=1e-15)
    t = np.linspace(0.0, 20.0, 41)
    q_ref, w_ref = integrate(J, w0, IDENTITY, t)
    assert np.max(np.linalg.norm(m.omega(t) - w_ref, axis=1)) < RATE_TOL
    assert np.max(rotation_angle(m.attitude(t), q_ref)) < ANGLE_TOL


def test_negative_spin_rate():
    """n < 0: theta > pi/2, same closed forms, against the integration."""
    J = [2.0, 2.0, 3.0]
    w0 = [0.3, 0.1, -0.9]
    m = axisymmetric(J, w0, q0=[0.0, 0.0, 0.0, 1.0])
    assert m.theta > 0.5 * math.pi and m.gamma > 0.5 * math.pi
    t = np.linspace(0.0, 2.0 * m.period, 101)
    q_ref, w_ref = integrate(J, w0, [0.0, 0.0, 0.0, 1.0], t)
    assert np.max(np.linalg.norm(m.omega(t) - w_ref, axis=1)) < RATE_TOL
    assert np.max(rotation_angle(m.attitude(t), q_ref)) < ANGLE_TOL


def test_rest():
    m = axisymmetric([2.0, 2.0, 3.0], [0.0, 0.0, 0.0], q0=[0.0, 1.0, 0.0, 0.0])
    assert m.H == 0.0 and m.phi_dot == 0.0 and m.period == math.inf   # zeros, no rounding
    np.testing.assert_array_equal(m.attitude([0.0, 1e6]), [[0.0, 1.0, 0.0, 0.0]] * 2)
    np.testing.assert_array_equal(m.omega([0.0, 1e6]), np.zeros((2, 3)))


def test_not_axisymmetric_points_to_exact():
    with pytest.raises(ValueError, match=r"not axisymmetric.*polhode\.free\.exact"):
        axisymmetric([1.0, 2.0, 2.5], [0.0, 0.0, 1.0])
    # within the stated tolerance the two close moments are averaged ...
    m = axisymmetric([2.0, 2.0 * (1 + 1e-10), 3.0], [0.1, 0.0, 1.0])
    assert m.I == pytest.approx(2.0 * (1 + 5e-11), rel=1e-15)
    # ... and a looser tolerance is the user's choice
    with pytest.raises(ValueError, match="rtol=1e-09"):
        axisymmetric([2.0, 2.001, 3.0], [0.1, 0.0, 1.0])
    assert axisymmetric([2.0, 2.001, 3.0], [0.1, 0.0, 1.0], rtol=1e-3).body == "oblate"


@pytest.mark.parametrize("kwargs, match", [
    (dict(rtol=-1.0), "rtol"), (dict(rtol=1.0), "rtol"), (dict(rtol="x"), "rtol"),
    (dict(q0=[1.0, 1.0, 0.0, 0.0]), "q0"), (dict(torques=[1]), "torques"),
    (dict(damper=object()), "damper")])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        axisymmetric([2.0, 2.0, 3.0], [0.1, 0.0, 1.0], **kwargs)


def test_repr_and_markdown():
    m = axisymmetric([20.0, 20.0, 10.0], [0.1, 0.0, 1.0])
    for text in (repr(m), m._repr_markdown_()):
        for word in ("prograde", "prolate", "lambda", "nutation", "phi_dot", "0.509902"):
            assert word in text


def test_cones_figure_content():
    """The cones figure draws, for each body, cones whose half-angles are gamma and
    |theta - gamma| about the symmetry axis and H, with w along their line of contact."""
    pro = axisymmetric([2.0, 2.0, 1.0], [0.4, 0.0, 1.0])
    obl = axisymmetric([1.0, 1.0, 2.0], [0.4, 0.0, 1.0])
    fig = cones_figure(pro, obl)
    assert [ax.get_title() for ax in fig.axes] == ["Prolate: prograde precession",
                                                  "Oblate: retrograde precession"]
    for ax, m in zip(fig.axes, (pro, obl), strict=True):
        lines = {ln.get_label(): np.array(ln.get_data_3d()).T[-1] for ln in ax.lines}
        H, axis, w = lines["H"], lines["symmetry axis"], lines[r"$\omega$"]
        def ang(a, b):
            return math.acos(float(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b)))
        assert ang(H, axis) == pytest.approx(m.theta, abs=1e-12)
        assert ang(w, axis) == pytest.approx(m.gamma, abs=1e-12)
        assert ang(w, H) == pytest.approx(m.space_cone_half_angle, abs=1e-12)
        assert len(ax.collections) == 2          # the two cones
    with pytest.raises(ValueError, match="prolate"):
        cones_figure(prolate="not a motion")
