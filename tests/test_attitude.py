"""Tests for polhode.attitude and polhode.core.euler (attitude representations and kinematics).

Independent truths used here: explicit passive elementary rotation matrices and the explicit
quaternion-to-DCM formula (Schaub & Junkins eq. 3.98) written out below; scipy's Rotation (the
documented active/passive mapping); the Hamilton unit rules i j = k; Poisson's equation
dC_BN/dt = -[omega x] C_BN evaluated by central differences; the closed-form quaternion motion
under constant body rate; the lecture's explicit kinematic equations (slides 14-15, 45, 49);
and, for every sequence, the quaternion ODE integrated alongside the Euler-angle ODE.
"""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from polhode import attitude as att
from polhode.core import euler as ceuler
from polhode.core import quaternion as cquat

SEQS = att.SEQUENCES
SYMMETRIC = [s for s in SEQS if s[0] == s[2]]
ASYMMETRIC = [s for s in SEQS if s[0] != s[2]]
# Round-off of double precision on unit-sized quantities, with headroom for a few dozen
# operations (matrix products, trig): the conversions are exact up to this.
EPS = 1e-12

FAST = settings(deadline=None, max_examples=60)

angle = st.floats(-np.pi, np.pi, allow_nan=False)
angles3 = st.tuples(angle, angle, angle).map(np.array)
rate = st.floats(-2.0, 2.0, allow_nan=False)
rates3 = st.tuples(rate, rate, rate).map(np.array)
quat = (st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4)
        .map(np.array).filter(lambda q: np.linalg.norm(q) > 0.1)
        .map(lambda q: q / np.linalg.norm(q)))


# --------------------------------------------------------------------------- independent refs
def R(m, a):
    """Passive elementary rotation about axis m (1, 2, 3), written out (Schaub eq. 3.32-3.34)."""
    c, s = np.cos(a), np.sin(a)
    if m == 1:
        return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])
    if m == 2:
        return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])
    return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def C_from_euler_ref(a, seq):
    i, j, k = (int(ch) for ch in seq)
    return R(k, a[2]) @ R(j, a[1]) @ R(i, a[0])


def C_from_quat_ref(q):
    """C_BN = (q0^2 - qv.qv) Id + 2 qv qv^T - 2 q0 [qv x]  (q = q_NB, scalar first)."""
    q0, qv = q[0], q[1:]
    qx = np.array([[0, -qv[2], qv[1]], [qv[2], 0, -qv[0]], [-qv[1], qv[0], 0]])
    return (q0 * q0 - qv @ qv) * np.eye(3) + 2 * np.outer(qv, qv) - 2 * q0 * qx


def attitude_angle(p, q):
    """Rotation angle (rad) between the attitudes p and q (sign-blind)."""
    d = att.quat_multiply(att.quat_conjugate(p), q)
    return 2 * np.arctan2(np.linalg.norm(d[..., 1:], axis=-1), np.abs(d[..., 0]))


def singular_a2(seq):
    return (0.0, np.pi) if seq[0] == seq[2] else (np.pi / 2, -np.pi / 2)


# --------------------------------------------------------------------------- sequences
def test_the_twelve_sequences():
    expected = {"".join(t) for t in itertools.product("123", repeat=3) if t[0] != t[1] != t[2]}
    assert set(SEQS) == expected and len(SEQS) == 12
    assert len(SYMMETRIC) == len(ASYMMETRIC) == 6


@pytest.mark.parametrize("bad", ["311", "124", "xyz", "ZXZ", "3131", "", 313, None])
def test_unknown_sequence_raises_listing_the_twelve(bad):
    for call in (lambda: att.euler_to_quat([0, 0, 0], bad),
                 lambda: att.quat_to_euler([1, 0, 0, 0], bad),
                 lambda: att.euler_to_dcm([0, 0, 0], bad),
                 lambda: att.dcm_to_euler(np.eye(3), bad),
                 lambda: att.euler_rates([0, 1, 0], [0, 0, 0], bad),
                 lambda: att.omega_from_euler_rates([0, 1, 0], [0, 0, 0], bad),
                 lambda: att.euler_kinematics_matrix([0, 1, 0], bad)):
        with pytest.raises(ValueError, match="seq: unknown Euler sequence") as info:
            call()
        assert all(s in str(info.value) for s in SEQS)


# --------------------------------------------------------------------------- quaternion algebra
def test_hamilton_units():
    one, i, j, k = np.eye(4)
    mul = att.quat_multiply
    np.testing.assert_array_equal(mul(i, j), k)
    np.testing.assert_array_equal(mul(j, k), i)
    np.testing.assert_array_equal(mul(k, i), j)
    np.testing.assert_array_equal(mul(j, i), -k)
    for u in (i, j, k):
        np.testing.assert_array_equal(mul(u, u), -one)


@FAST
@given(quat, quat)
def test_product_matches_kernel_and_composes_like_matrices(p, q):
    pq = att.quat_multiply(p, q)
    ref = np.empty(4)
    cquat.qmul(p, q, ref)
    np.testing.assert_allclose(pq, ref, atol=EPS)
    # R(p q) = R(p) R(q) for the active matrices C_NB, so C_BN(p q) = C_BN(q) C_BN(p)
    np.testing.assert_allclose(att.quat_to_dcm(pq), att.quat_to_dcm(q) @ att.quat_to_dcm(p),
                               atol=EPS)
    np.testing.assert_allclose(Rotation.from_quat(pq, scalar_first=True).as_matrix(),
                               (Rotation.from_quat(p, scalar_first=True)
                                * Rotation.from_quat(q, scalar_first=True)).as_matrix(),
                               atol=EPS)


@FAST
@given(quat)
def test_dcm_matches_explicit_formula_and_scipy_active_sense(q):
    C = att.quat_to_dcm(q)
    np.testing.assert_allclose(C, C_from_quat_ref(q), atol=EPS)
    np.testing.assert_allclose(C.T, Rotation.from_quat(q, scalar_first=True).as_matrix(),
                               atol=EPS)
    np.testing.assert_allclose(att.quat_to_dcm(-q), C, atol=EPS)   # q and -q: same attitude


@FAST
@given(quat, st.tuples(*[st.floats(-10, 10, allow_nan=False)] * 3).map(np.array))
def test_rotate_is_sandwich_product_and_C_NB(q, v):
    v_N = att.quat_rotate(q, v)
    sandwich = att.quat_multiply(att.quat_multiply(q, np.r_[0.0, v]), att.quat_conjugate(q))
    np.testing.assert_allclose(v_N, sandwich[1:], atol=EPS * 10)
    np.testing.assert_allclose(sandwich[0], 0.0, atol=EPS * 10)
    np.testing.assert_allclose(v_N, att.quat_to_dcm(q).T @ v, atol=EPS * 10)
    ref = np.empty(3)
    cquat.body_to_inertial(q, v, ref)
    np.testing.assert_allclose(v_N, ref, atol=EPS * 10)
    np.testing.assert_allclose(att.quat_rotate(att.quat_conjugate(q), v_N), v, atol=EPS * 10)


@FAST
@given(quat)
def test_quaternion_dcm_round_trip(q):
    q2 = att.dcm_to_quat(att.quat_to_dcm(q))
    assert q2[0] >= 0
    assert min(np.abs(q2 - q).max(), np.abs(q2 + q).max()) < EPS


@FAST
@given(st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3).map(np.array)
       .filter(lambda e: np.linalg.norm(e) > 0.1), st.floats(-7, 7, allow_nan=False))
def test_axis_angle(e, phi):
    q = att.quat_from_axis_angle(e, phi)
    np.testing.assert_allclose(q[0], np.cos(phi / 2), atol=EPS)
    u = e / np.linalg.norm(e)
    np.testing.assert_allclose(att.quat_to_dcm(q).T,
                               Rotation.from_rotvec(u * phi).as_matrix(), atol=EPS)
    np.testing.assert_allclose(att.quat_rotate(q, u), u, atol=EPS)   # the axis is fixed


def test_axis_angle_elementary_is_passive_R_in_C_BN():
    for m in (1, 2, 3):
        e = np.eye(3)[m - 1]
        np.testing.assert_allclose(att.quat_to_dcm(att.quat_from_axis_angle(e, 0.7)), R(m, 0.7),
                                   atol=EPS)


def test_conjugate_normalize():
    q = np.array([1.0, 2.0, -3.0, 4.0])
    np.testing.assert_array_equal(att.quat_conjugate(q), [1.0, -2.0, 3.0, -4.0])
    n = att.quat_normalize(q)
    np.testing.assert_allclose(np.linalg.norm(n), 1.0, atol=EPS)
    np.testing.assert_allclose(att.quat_multiply(n, att.quat_conjugate(n)), [1, 0, 0, 0],
                               atol=EPS)


def test_stacks_broadcast():
    rng = np.random.default_rng(1)
    q = att.quat_normalize(rng.normal(size=(2, 5, 4)))
    v = rng.normal(size=(5, 3))
    a = rng.uniform(0.1, 1.2, size=(2, 5, 3))   # inside both sequences' ranges
    C = att.quat_to_dcm(q)
    assert C.shape == (2, 5, 3, 3)
    assert att.quat_rotate(q, v).shape == (2, 5, 3)
    assert att.quat_multiply(q, q[0]).shape == (2, 5, 4)
    assert att.quat_from_axis_angle([0, 0, 1], np.zeros((2, 5))).shape == (2, 5, 4)
    assert att.quat_from_axis_angle(v, 0.3).shape == (5, 4)
    assert att.quat_rates(q, v).shape == (2, 5, 4)
    for n in range(2):
        for m in range(5):
            np.testing.assert_allclose(C[n, m], C_from_quat_ref(q[n, m]), atol=EPS)
            np.testing.assert_allclose(att.quat_rotate(q, v)[n, m], C[n, m].T @ v[m], atol=EPS)
    for seq in ("313", "321"):
        np.testing.assert_allclose(att.dcm_to_euler(att.euler_to_dcm(a, seq), seq), a,
                                   atol=EPS)
        assert att.euler_to_quat(a, seq).shape == (2, 5, 4)
        assert att.quat_to_euler(q, seq).shape == (2, 5, 3)
        assert att.dcm_to_quat(C).shape == (2, 5, 4)
        w = att.omega_from_euler_rates(a, v, seq)
        assert w.shape == (2, 5, 3)
        np.testing.assert_allclose(att.euler_rates(a, w, seq), np.broadcast_to(v, a.shape),
                                   atol=EPS)
        assert att.euler_kinematics_matrix(a, seq).shape == (2, 5, 3, 3)


def test_quat_continuous_removes_flips():
    t = np.linspace(0, 20, 400)
    q = att.quat_from_axis_angle([1.0, 2.0, 2.0], 0.9 * t)    # passes q0 < 0 (smooth)
    rng = np.random.default_rng(7)
    signs = rng.choice([-1.0, 1.0], size=t.size)
    signs[0] = 1.0
    fixed = att.quat_continuous(q * signs[:, None])
    # exactly the smooth series back: sign flips are exact (rtol=0: every bit)
    np.testing.assert_allclose(fixed, q, rtol=0, atol=0)
    assert np.all(np.sum(fixed[1:] * fixed[:-1], axis=-1) >= 0)
    # several independent series on a trailing axis
    both = np.stack([q * signs[:, None], -q], axis=1)
    np.testing.assert_allclose(att.quat_continuous(both), np.stack([q, -q], axis=1), rtol=0,
                               atol=0)


def test_quaternion_ode_constant_rate_closed_form():
    """dq/dt = ½ q ⊗ [0, w], w constant: q(t) = q(0) ⊗ [cos(|w|t/2), sin(|w|t/2) w/|w|]."""
    w = np.array([0.3, -0.5, 0.8])
    q0 = att.quat_normalize([0.9, 0.1, -0.3, 0.2])
    sol = solve_ivp(lambda t, y: att.quat_rates(y, w), (0, 10), q0, method="DOP853",
                    rtol=1e-12, atol=1e-13, t_eval=np.linspace(0, 10, 11))
    exact = att.quat_multiply(q0, att.quat_from_axis_angle(w, np.linalg.norm(w) * sol.t))
    np.testing.assert_allclose(sol.y.T, exact, atol=1e-10)
    out = np.empty(4)
    cquat.qdot(q0, w, out)
    np.testing.assert_allclose(att.quat_rates(q0, w), out, atol=EPS)


# --------------------------------------------------------------------------- Euler conversions
@pytest.mark.parametrize("seq", SEQS)
@FAST
@given(a=angles3)
def test_euler_dcm_is_passive_product_and_scipy_intrinsic(seq, a):
    C = att.euler_to_dcm(a, seq)
    np.testing.assert_allclose(C, C_from_euler_ref(a, seq), atol=EPS)
    upper = "".join("XYZ"[int(ch) - 1] for ch in seq)
    np.testing.assert_allclose(C.T, Rotation.from_euler(upper, a).as_matrix(), atol=EPS)
    q = att.euler_to_quat(a, seq)
    assert q[0] >= 0
    np.testing.assert_allclose(att.quat_to_dcm(q), C, atol=EPS)


@pytest.mark.parametrize("seq", SEQS)
@FAST
@given(q=quat)
def test_quat_euler_dcm_round_trips(seq, q):
    C = att.quat_to_dcm(q)
    a = att.quat_to_euler(q, seq)
    np.testing.assert_allclose(att.euler_to_dcm(a, seq), C, atol=EPS)
    np.testing.assert_allclose(att.euler_to_dcm(att.dcm_to_euler(C, seq), seq), C, atol=EPS)
    assert attitude_angle(att.euler_to_quat(a, seq), q) < 1e-7   # sqrt(EPS): angle from a
    lo, hi = (0, np.pi) if seq[0] == seq[2] else (-np.pi / 2, np.pi / 2)   # cosine near 1
    assert lo - EPS <= a[1] <= hi + EPS


@pytest.mark.parametrize("seq", SEQS)
@pytest.mark.parametrize("delta", [0.0, 1e-14, -1e-14, 1e-10, -1e-9, 5e-8, -1e-7, 3e-7, 2e-6])
def test_round_trip_at_and_near_gimbal_lock(seq, delta):
    """Matrices agree to round-off at lock and on both sides of scipy's 1e-7 rad lock band and
    of polhode's LOCK_REFINE_TOL band."""
    for s in singular_a2(seq):
        for a1, a3 in [(0.7, -1.9), (3.0, 0.2), (0.0, 2.5), (np.pi, np.pi), (0.0, 0.0)]:
            a = np.array([a1, s + delta, a3])
            C = att.euler_to_dcm(a, seq)
            for back in (att.quat_to_euler(att.euler_to_quat(a, seq), seq),
                         att.dcm_to_euler(C, seq)):
                np.testing.assert_allclose(att.euler_to_dcm(back, seq), C, atol=EPS)


@pytest.mark.parametrize("seq", SEQS)
@FAST
@given(a1=angle, a3=angle, delta=st.floats(-1e-5, 1e-5), pole=st.integers(0, 1))
def test_near_gimbal_lock_property(seq, a1, a3, delta, pole):
    a = np.array([a1, singular_a2(seq)[pole] + delta, a3])
    C = att.euler_to_dcm(a, seq)
    back = att.quat_to_euler(att.euler_to_quat(a, seq), seq)
    np.testing.assert_allclose(att.euler_to_dcm(back, seq), C, atol=EPS)
    np.testing.assert_allclose(att.euler_to_dcm(att.dcm_to_euler(C, seq), seq), C, atol=EPS)


# --------------------------------------------------------------------------- Euler kinematics
def poisson_omega(a, r, seq, h=1e-5):
    """omega_BN_B from dC_BN/dt = -[omega x] C_BN, central differences along a(t) = a + r t.

    Truncation error h^2 |C'''| / 6 ~ 1e-10 and round-off 1e-16 / h ~ 1e-11 for |r| <= 2.
    """
    Cdot = (C_from_euler_ref(a + h * r, seq) - C_from_euler_ref(a - h * r, seq)) / (2 * h)
    W = -Cdot @ C_from_euler_ref(a, seq).T
    np.testing.assert_allclose(W, -W.T, atol=1e-8)
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


@pytest.mark.parametrize("seq", SEQS)
@FAST
@given(a=angles3, r=rates3)
def test_kinematics_matrix_from_poisson_equation(seq, a, r):
    w = att.omega_from_euler_rates(a, r, seq)
    np.testing.assert_allclose(w, poisson_omega(a, r, seq), atol=1e-8)
    np.testing.assert_allclose(att.euler_kinematics_matrix(a, seq) @ r, w, atol=EPS)


@pytest.mark.parametrize("seq", SEQS)
@FAST
@given(a=angles3, w=rates3)
def test_rates_invert_omega_and_kernel_agrees(seq, a, w):
    i, j, k = (int(ch) - 1 for ch in seq)
    dist = abs(np.sin(a[1])) if i == k else abs(np.cos(a[1]))
    B = att.euler_kinematics_matrix(a, seq)
    np.testing.assert_allclose(abs(np.linalg.det(B)), dist, atol=EPS)   # det B = ±sin/±cos a2
    if dist < 1e-3:
        return
    r = att.euler_rates(a, w, seq)
    # B^-1 has entries up to 1/dist: the round trip holds to EPS / dist
    np.testing.assert_allclose(att.omega_from_euler_rates(a, r, seq), w, atol=EPS / dist)
    np.testing.assert_allclose(r, np.linalg.solve(B, w), atol=EPS / dist)
    out = np.empty(3)
    # pinned: the public functions run these kernels (through their batched loops): every bit
    assert ceuler.euler_rates_kernel(a, w, i, j, k, out) == ceuler.OK
    np.testing.assert_allclose(out, r, rtol=0, atol=0)
    ceuler.omega_from_euler_rates_kernel(a, r, i, j, k, out)
    np.testing.assert_allclose(out, att.omega_from_euler_rates(a, r, seq), rtol=0, atol=0)


st_sym = st.floats(0.1, np.pi - 0.1)      # away from sin(theta) = 0
st_asym = st.floats(-1.4, 1.4)            # away from cos(theta) = 0


@FAST
@given(phi=angle, theta=st_sym, psi=angle, rates=rates3)
def test_lecture_slide14_313(phi, theta, psi, rates):
    """Slides 14-15, sequence (3,1,3) with (phi, theta, psi)."""
    pd, td, sd = rates
    s, c = np.sin, np.cos
    w_lecture = np.array([pd * s(theta) * s(psi) + td * c(psi),
                          pd * s(theta) * c(psi) - td * s(psi),
                          sd + pd * c(theta)])
    a = [phi, theta, psi]
    np.testing.assert_allclose(att.omega_from_euler_rates(a, rates, "313"), w_lecture, atol=EPS)
    np.testing.assert_allclose(att.euler_rates(a, w_lecture, "313"), rates,
                               atol=EPS / np.sin(theta))


@FAST
@given(t1=angle, t2=st_asym, t3=angle, w=rates3)
def test_lecture_slide45_123(t1, t2, t3, w):
    """Slide 45, sequence x, y', z'' with (theta1, theta2, theta3)."""
    w1, w2, w3 = w
    c3, s3 = np.cos(t3), np.sin(t3)
    lecture = np.array([(w1 * c3 - w2 * s3) / np.cos(t2),
                        w1 * s3 + w2 * c3,
                        w3 + (-w1 * c3 + w2 * s3) * np.tan(t2)])
    np.testing.assert_allclose(att.euler_rates([t1, t2, t3], w, "123"), lecture, atol=1e-11)


@FAST
@given(t1=angle, t2=st_asym, t3=angle, w=rates3)
def test_lecture_slide49_321_orbit_frame(t1, t2, t3, w):
    """Slide 49: A -theta3-> S -theta2-> S' -theta1-> B, angles in sequence order (t3, t2, t1)."""
    c1, s1, c2, s2, c3, s3 = np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2), np.cos(t3), np.sin(t3)
    C_AB_lecture = np.array([
        [c2 * c3, c2 * s3, -s2],
        [-c1 * s3 + s1 * s2 * c3, c1 * c3 + s1 * s2 * s3, s1 * c2],
        [s1 * s3 + c1 * s2 * c3, -s1 * c3 + c1 * s2 * s3, c1 * c2]])
    M = np.array([[c2, s2 * s1, s2 * c1], [0, c1 * c2, -s1 * c2], [0, s1, c1]]) / c2
    a = [t3, t2, t1]
    np.testing.assert_allclose(att.euler_to_dcm(a, "321"), C_AB_lecture, atol=EPS)
    # the lecture's vector is [theta1', theta2', theta3']: sequence order reversed
    np.testing.assert_allclose(att.euler_rates(a, w, "321")[::-1], M @ w, atol=1e-11)
    B = att.euler_kinematics_matrix(a, "321")
    np.testing.assert_allclose(np.linalg.inv(B)[::-1], M, atol=1e-11)


def omega_of_t(t):
    """A time-varying body rate (rad/s) with |omega| <= 0.5: over 2 s it turns B by <= 1 rad."""
    return np.array([0.25 * np.sin(1.3 * t) + 0.1,
                     0.2 * np.cos(0.7 * t) - 0.05,
                     0.15 + 0.1 * np.sin(2.1 * t + 0.4)])


@pytest.mark.parametrize("seq", SEQS)
def test_euler_ode_agrees_with_quaternion_ode(seq):
    """Integrate both kinematic ODEs side by side; the attitudes they give must coincide.

    a2 moves no faster than |omega| (it is the angle between body axis k and inertial axis i, up
    to a constant), so starting 1.27 rad from the singularity keeps it > 0.27 rad away.
    """
    sym = seq[0] == seq[2]
    a0 = np.array([0.4, np.pi / 2 - 0.3 if sym else 0.3, -0.7])
    y0 = np.r_[a0, att.euler_to_quat(a0, seq)]

    def rhs(t, y):
        w = omega_of_t(t)
        return np.r_[att.euler_rates(y[:3], w, seq), att.quat_rates(y[3:], w)]

    t_eval = np.linspace(0.0, 2.0, 21)
    sol = solve_ivp(rhs, (0.0, 2.0), y0, method="DOP853", rtol=1e-11, atol=1e-12,
                    t_eval=t_eval)
    assert sol.success
    a, q = sol.y[:3].T, sol.y[3:].T
    dist = np.abs(np.sin(a[:, 1])) if sym else np.abs(np.cos(a[:, 1]))
    assert dist.min() > np.sin(0.27)
    assert np.ptp(a[:, 0]) + np.ptp(a[:, 2]) > 0.1                 # the attitude really moves
    err = attitude_angle(att.euler_to_quat(a, seq), att.quat_normalize(q))
    assert err.max() < 1e-8
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-9)


# --------------------------------------------------------------------------- singularity
@pytest.mark.parametrize("seq", SEQS)
def test_singularity_raises_and_kernel_flags(seq):
    i, j, k = (int(ch) - 1 for ch in seq)
    tol = att.GIMBAL_LOCK_TOL
    fn = "sin" if seq[0] == seq[2] else "cos"
    for s in singular_a2(seq):
        for delta in (0.0, 0.5 * tol, -0.5 * tol):
            a = np.array([0.3, s + delta, -0.2])
            with pytest.raises(ValueError, match=rf"'{seq}'.*a2 = .*\|{fn}\(a2\)\|"):
                att.euler_rates(a, [0.1, 0.2, 0.3], seq)
            # a stack raises too when one row is singular
            with pytest.raises(ValueError, match="gimbal lock"):
                att.euler_rates(np.stack([a + [0, 0.5, 0], a]), [0.1, 0.2, 0.3], seq)
            out = np.zeros(3)
            assert ceuler.euler_rates_kernel(a, np.array([0.1, 0.2, 0.3]), i, j, k, out) \
                == ceuler.SINGULAR
            assert np.all(np.isnan(out))
            # the forward map and the conversions stay defined there
            assert np.all(np.isfinite(att.omega_from_euler_rates(a, [1.0, 2.0, 3.0], seq)))
        a = np.array([0.3, s + 10 * tol, -0.2])
        assert np.all(np.isfinite(att.euler_rates(a, [0.1, 0.2, 0.3], seq)))


def test_batched_kernel_reports_first_singular_row():
    a = np.array([[0.1, 1.0, 0.2], [0.1, 0.0, 0.2], [0.1, np.pi, 0.2]])
    out = np.empty((3, 3))
    first = ceuler.euler_rates_many(a, np.ones((3, 3)), 2, 0, 2, out)
    assert first == 1
    assert np.all(np.isfinite(out[0])) and np.all(np.isnan(out[1:]))


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("call, match", [
    (lambda: att.quat_multiply([1, 0, 0], [1, 0, 0, 0]), r"p: expected shape \(\.\.\., 4\)"),
    (lambda: att.quat_multiply([1, 0, 0, np.nan], [1, 0, 0, 0]), "p: values must be finite"),
    (lambda: att.quat_conjugate(1.0), r"q: expected shape \(\.\.\., 4\)"),
    (lambda: att.quat_normalize([0, 0, 0, 0]), "q: cannot normalise a zero quaternion"),
    (lambda: att.quat_rotate([1, 0, 0, 0.1], [1, 0, 0]), "q: a quaternion must have unit norm"),
    (lambda: att.quat_rotate([1, 0, 0, 0], [1, 0]), r"v_B: expected shape \(\.\.\., 3\)"),
    (lambda: att.quat_to_dcm([2, 0, 0, 0]), "q: a quaternion must have unit norm"),
    (lambda: att.quat_from_axis_angle([0, 0, 0], 1.0), "axis: .*nonzero length"),
    (lambda: att.quat_from_axis_angle([0, 0, 1], np.inf), "angle: values must be finite"),
    (lambda: att.dcm_to_quat(np.eye(3) * 1.1), "C_BN: .*orthonormal"),
    (lambda: att.dcm_to_quat(np.diag([1.0, 1.0, -1.0])), "C_BN: .*proper rotation"),
    (lambda: att.dcm_to_euler(np.eye(2), "313"), r"C_BN: expected shape \(\.\.\., 3, 3\)"),
    (lambda: att.quat_continuous([1, 0, 0, 0]), "q_series: expected shape"),
    (lambda: att.quat_rates([1, 0, 0, 0], [1, 2]), r"omega_BN_B: expected shape"),
    (lambda: att.euler_rates(np.zeros((2, 3)) + 1, np.zeros((3, 3)), "313"),
     "angles and omega_BN_B: shapes"),
    (lambda: att.omega_from_euler_rates([0, 1, 0], "abc", "313"), "rates: expected numbers"),
    (lambda: att.euler_to_quat([0, 1], "313"), r"angles: expected shape \(\.\.\., 3\)"),
    (lambda: att.quat_multiply(np.ones((2, 4)), np.ones((3, 4))), "p and q: .*do not broadcast"),
    (lambda: att.quat_rotate(np.eye(4)[:2], np.ones((3, 3))), "q and v_B: .*do not broadcast"),
    (lambda: att.quat_rates(np.eye(4)[:2], np.ones((3, 3))), "q and omega_BN_B: .*broadcast"),
    (lambda: att.quat_from_axis_angle(np.ones((2, 3)), [1.0, 2.0, 3.0]),
     "axis and angle: .*do not broadcast"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()
