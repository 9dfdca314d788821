"""Tests of polhode.mass: primitives, composite (lecture slide 7), principal axes (slide 6).

Every expected value is independent of the code under test: a closed form derived here, a
numerical integration of the definition I = ∫ (|ρ|² Id − ρ ρᵀ) dm (slide 5) with scipy, a Monte
Carlo estimate with its own standard error, or a conservation / invariance law.
Round-off tolerances are ``ROUNDOFF`` times the inertia scale of the case (a few thousand
float64 epsilons for sums of a few dozen terms).
"""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy import integrate
from scipy.spatial.transform import Rotation

from polhode import mass
from polhode.mass import (
    Body,
    Part,
    box,
    cylinder,
    hollow_cylinder,
    parallel_axis,
    point_mass,
    principal,
    rod,
    sphere,
    spherical_shell,
)
from polhode.mass.principal_axes import ALIGN_RTOL

ROUNDOFF = 1e-12
SETTINGS = settings(max_examples=60, deadline=None)
QUAD = dict(epsabs=1e-13, epsrel=1e-11)


# --------------------------------------------------------------------------- strategies
def _rotation(q):
    return Rotation.from_quat(np.array(q) / np.linalg.norm(q), scalar_first=True)


quats = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.2)
rotations = quats.map(_rotation)
masses = st.floats(0.1, 100.0)
dims = st.floats(0.0, 3.0)
pos_dims = st.floats(0.05, 3.0)
vectors = st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3).map(np.array)


@st.composite
def primitives(draw):
    m, c, R = draw(masses), draw(vectors), draw(rotations)
    kind = draw(st.sampled_from(["point", "box", "cyl", "tube", "sphere", "shell", "rod", "part"]))
    if kind == "point":
        return point_mass(m, c, R)
    if kind == "box":
        return box(m, draw(dims), draw(dims), draw(dims), c, R)
    if kind == "cyl":
        return cylinder(m, draw(dims), draw(dims), c, R)
    if kind == "tube":
        ri = draw(dims)
        return hollow_cylinder(m, ri, ri + draw(pos_dims), draw(dims), c, R)
    if kind == "sphere":
        return sphere(m, draw(dims), c, R)
    if kind == "shell":
        return spherical_shell(m, draw(dims), c, R)
    if kind == "rod":
        return rod(m, draw(dims), c, R)
    lo, mid = draw(pos_dims), draw(pos_dims)
    hi = draw(st.floats(max(lo, mid), lo + mid))  # triangle inequality holds
    return Part(m, c, [lo, mid, hi], R)


bodies = st.lists(primitives(), min_size=1, max_size=6).map(Body)


def scale(body):
    """Inertia scale of a body: M (max |r|^2 + 9 m^2) bounds every entry of I (dims <= 3 m)."""
    r2 = max(float(p.center @ p.center) for p in body.parts)
    return body.mass * (r2 + 9.0) + float(np.abs(body.inertia).max())


def random_tensor(moments, R):
    return R.as_matrix() @ np.diag(moments) @ R.as_matrix().T


# --------------------------------------------------------------------------- composite (slide 7)
@SETTINGS
@given(masses, masses, vectors, vectors)
def test_two_point_masses_analytic(m1, m2, r1, r2):
    d = r2 - r1
    assume(d @ d > 1e-6)
    b = Body([point_mass(m1, r1), point_mass(m2, r2)])
    mu = m1 * m2 / (m1 + m2)  # reduced mass: I = mu (|d|^2 Id - d d^T)
    tol = ROUNDOFF * (m1 + m2) * (r1 @ r1 + r2 @ r2 + 1.0)
    assert b.mass == pytest.approx(m1 + m2, rel=1e-15)
    np.testing.assert_allclose(b.center_of_mass, (m1 * r1 + m2 * r2) / (m1 + m2), atol=1e-13 * 5)
    np.testing.assert_allclose(b.inertia, mu * (d @ d * np.eye(3) - np.outer(d, d)), atol=tol)
    p = b.principal()
    np.testing.assert_allclose(sorted(p.moments), [0.0, mu * d @ d, mu * d @ d], atol=tol)
    assert (p.kind, p.shape) == ("axisymmetric", "prolate")
    axis = p.C_BP[:, p.symmetry_axis]
    assert abs(axis @ d) == pytest.approx(np.linalg.norm(d), rel=1e-9)


@SETTINGS
@given(masses, pos_dims, pos_dims, pos_dims, st.integers(0, 2), vectors, rotations)
def test_box_split_in_halves_equals_whole(m, a, b, c, k, center, R):
    whole = box(m, a, b, c, center, R)
    edges = np.array([a, b, c])
    half = edges.copy()
    half[k] /= 2.0
    shift = R.as_matrix()[:, k] * edges[k] / 4.0  # half centres at +- edge/4 along own axis k
    halves = Body([box(m / 2, *half, center + s * shift, R) for s in (-1.0, 1.0)])
    tol = ROUNDOFF * m * (center @ center + 9.0)
    assert halves.mass == pytest.approx(m, rel=1e-15)
    np.testing.assert_allclose(halves.center_of_mass, center, atol=1e-13 * 10)
    np.testing.assert_allclose(halves.inertia, whole.inertia_B, atol=tol)


def test_nested_body_equals_flat_body():
    a = box(3.0, 1.0, 2.0, 0.5, [1.0, 0.0, 0.0], Rotation.from_rotvec([0.3, 0.2, 0.1]))
    b = cylinder(2.0, 0.4, 1.2, [0.0, -1.0, 0.5], Rotation.from_rotvec([0.0, 1.0, 0.0]))
    c = point_mass(0.5, [0.2, 0.3, 2.0])
    flat, nested = Body([a, b, c]), Body([Body([a, b]), c])
    assert nested.mass == pytest.approx(flat.mass, rel=1e-15)
    np.testing.assert_allclose(nested.center_of_mass, flat.center_of_mass, atol=1e-14)
    np.testing.assert_allclose(nested.inertia, flat.inertia, atol=ROUNDOFF * 20)


@SETTINGS
@given(st.lists(st.tuples(masses, vectors), min_size=1, max_size=8), vectors)
def test_parallel_axis_against_direct_point_cloud_sum(cloud, point):
    m = np.array([c[0] for c in cloud])
    x = np.array([c[1] for c in cloud])
    b = Body([point_mass(mi, xi) for mi, xi in cloud])
    rho = x - point  # direct definition of slide 5 about `point`
    direct = sum(mi * (r @ r * np.eye(3) - np.outer(r, r)) for mi, r in zip(m, rho, strict=True))
    tol = ROUNDOFF * m.sum() * (np.max(np.sum(rho**2, axis=1)) + point @ point + 1.0)
    np.testing.assert_allclose(b.inertia_about(point), direct, atol=tol)
    # and about the centre of mass: inertia_about(com) is the centroidal inertia
    np.testing.assert_allclose(b.inertia_about(b.center_of_mass), b.inertia, atol=tol)


@SETTINGS
@given(bodies, vectors, st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_parallel_axis_theorem_axis_by_axis(body, point, n):
    n = np.array(n)
    assume(np.linalg.norm(n) > 0.1)
    n /= np.linalg.norm(n)
    d = body.center_of_mass - point
    perp2 = d @ d - (d @ n) ** 2  # squared distance between the two parallel axes along n
    lhs = n @ body.inertia_about(point) @ n
    rhs = n @ body.inertia @ n + body.mass * perp2
    assert lhs == pytest.approx(rhs, abs=ROUNDOFF * (scale(body) + body.mass * d @ d))
    # the centroidal inertia has the least trace of all points
    assert np.trace(body.inertia_about(point)) >= np.trace(body.inertia) * (1 - 1e-12)


def test_parallel_axis_function_closed_form():
    # sphere of 5 kg, r = 1 m, about a point 2 m away along z: 2 + 5*4 about x, y; 2 about z
    got = parallel_axis(np.eye(3) * 2.0, 5.0, [0.0, 0.0, -2.0])
    # exact: small integers and zeros, every operation exact on any machine
    np.testing.assert_allclose(got, np.diag([22.0, 22.0, 2.0]), rtol=1e-15)


@SETTINGS
@given(masses, pos_dims, pos_dims, vectors, rotations)
def test_rotated_cylinder_and_rod_against_direct_axis_formula(m, r, length, center, R):
    u = R.as_matrix()[:, 2]  # the part's own z in body axes
    P_axial, P_perp = np.outer(u, u), np.eye(3) - np.outer(u, u)
    # I = I_axial u u^T + I_transverse (Id - u u^T), independent of the spin about u
    I_t, I_a = m * (3 * r * r + length * length) / 12, m * r * r / 2
    tol = ROUNDOFF * m * (r * r + length * length)
    np.testing.assert_allclose(cylinder(m, r, length, center, R).inertia_B,
                               I_a * P_axial + I_t * P_perp, atol=tol)
    np.testing.assert_allclose(rod(m, length, center, R).inertia_B,
                               m * length * length / 12 * P_perp, atol=tol)


@SETTINGS
@given(masses, pos_dims, pos_dims, pos_dims, rotations)
def test_rotated_box_against_sum_over_edges(m, a, b, c, R):
    # I_B = sum_i (M/12) l_i^2 (Id - e_i e_i^T): each edge direction e_i (body axes) adds
    # the inertia of a uniform segment of length l_i.
    C = R.as_matrix()
    direct = sum(m / 12 * ell**2 * (np.eye(3) - np.outer(C[:, i], C[:, i]))
                 for i, ell in enumerate((a, b, c)))
    np.testing.assert_allclose(box(m, a, b, c, orientation=R).inertia_B, direct,
                               atol=ROUNDOFF * m * 9)


def test_orientation_forms_agree_and_follow_the_convention():
    R = Rotation.from_rotvec([0.4, -0.9, 0.3])
    forms = [R, R.as_matrix(), R.as_quat(scalar_first=True), -R.as_quat(scalar_first=True)]
    ref = box(2.0, 0.3, 1.1, 2.2, orientation=R).inertia_B
    for f in forms:
        np.testing.assert_allclose(box(2.0, 0.3, 1.1, 2.2, orientation=f).inertia_B, ref,
                                   atol=1e-14)
    # q = 90 deg about x maps the part's z to body -y: a rod along own z lies along body y
    q = [math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0]
    # the zero entries are 2 q1 q3 (exactly 0) and 1 - 2 q1^2 with q1 an ulp from 1/sqrt(2)
    # (libm): a few eps
    np.testing.assert_allclose(mass.as_dcm(q) @ [0, 0, 1], [0, -1, 0], atol=1e-15)
    np.testing.assert_allclose(rod(12.0, 1.0, orientation=q).inertia_B,
                               np.diag([1.0, 0.0, 1.0]), atol=1e-15)


# --------------------------------------------------------------------------- invariance
@SETTINGS
@given(bodies, rotations, vectors)
def test_principal_moments_invariant_under_rigid_motion_of_whole_body(body, Q, t):
    moved = body.transformed(Q, t)
    tol = ROUNDOFF * scale(body) * 10
    assert moved.mass == pytest.approx(body.mass, rel=1e-15)
    np.testing.assert_allclose(moved.center_of_mass, Q.apply(body.center_of_mass) + t,
                               atol=1e-12 * 10)
    Qm = Q.as_matrix()
    np.testing.assert_allclose(moved.inertia, Qm @ body.inertia @ Qm.T, atol=tol)
    np.testing.assert_allclose(sorted(moved.principal().moments), sorted(body.principal().moments),
                               atol=tol)


@SETTINGS
@given(bodies)
def test_triangle_inequality_and_positivity_hold_for_every_composite(body):
    lo, mid, hi = np.linalg.eigvalsh(body.inertia)
    tol = ROUNDOFF * scale(body)
    assert lo >= -tol
    assert lo + mid >= hi - tol
    np.testing.assert_array_equal(body.inertia, body.inertia.T)    # exact: stored as (A + A^T)/2


# --------------------------------------------------------------------------- principal (slide 6)
def _check_frame(p, tensor):
    C = p.C_BP
    s = float(np.abs(tensor).max()) + 1e-300  # a point mass alone has I = 0 (or subnormals)
    assert np.linalg.det(C) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(C.T @ C, np.eye(3), atol=1e-13)
    np.testing.assert_allclose(C.T @ tensor @ C, np.diag(p.moments), atol=ROUNDOFF * s)
    # the one numbering: principal axis k nearest body axis k (no other permutation of the
    # columns is nearer the identity), the diagonal >= 0 but for one column det +1 may flip
    best = max(sum(abs(C[k, pm[k]]) for k in range(3)) for pm in itertools.permutations(range(3)))
    assert np.abs(np.diagonal(C)).sum() >= best - 1e-12
    assert np.sum(np.diagonal(C) < 0) <= 1
    sym = p.symmetry_axis
    pair = [k for k in range(3) if k != sym]
    if p.kind == "axisymmetric" and (abs(p.moments[pair[0]] - p.moments[pair[1]])
                                     <= ALIGN_RTOL * max(p.moments)):
        # a pair equal to round-off: its axes are projections of body axes, so one of them lies
        # in a body-axis plane (a zero component)
        assert min(abs(C[j, k]) for k in pair for j in range(3)) <= 1e-12


@SETTINGS
@given(st.floats(0.1, 10.0), st.floats(0.1, 10.0), st.floats(0.0, 1.0),
       st.sampled_from(["none", "low", "high", "all"]), rotations)
# moments equal only to rtol (1e-6), not to round-off: the eigenvectors, not the body axes
@example(1.0, 1.0, 1.192092896e-07, "none", Rotation.from_quat([0.0, 0.0, 1.0, 1.0]))
def test_principal_frame_right_handed_and_diagonalising(lo, mid, frac, tie, R):
    lo, mid = min(lo, mid), max(lo, mid)
    hi = mid + frac * lo  # lo + mid >= hi
    moments = {"none": [lo, mid, hi], "low": [lo, lo, lo * (1 + frac)], "high": [lo, hi, hi],
               "all": [mid, mid, mid]}[tie]
    tensor = random_tensor(moments, R)
    p = principal(tensor)
    _check_frame(p, tensor)
    np.testing.assert_allclose(sorted(p.moments), sorted(moments), atol=ROUNDOFF * hi)


@SETTINGS
@given(bodies)
def test_body_principal_frame_right_handed_and_diagonalising(body):
    _check_frame(body.principal(), body.inertia)


def test_principal_of_diagonal_tensor_keeps_the_body_numbering():
    p = principal([3.0, 1.0, 2.0])
    # exact on any LAPACK: a diagonal input takes no reflection (tau = 0) and no rotation in
    # eigh, only the sort, which the numbering undoes
    np.testing.assert_array_equal(p.moments, [3.0, 1.0, 2.0])
    np.testing.assert_array_equal(p.C_BP, np.eye(3))
    assert p.roles == ("major", "minor", "intermediate")
    assert (p.nearest([0.0, 0.0, 1.0]), p.nearest([0.9, -0.1, 0.2])) == (2, 0)


@SETTINGS
@given(st.floats(0.1, 10.0), st.floats(0.1, 10.0), st.floats(0.0, 1.0), st.integers(0, 5),
       st.floats(0.0, 0.5), st.floats(0.0, 2 * math.pi))
def test_principal_numbering_follows_the_body_axes(lo, mid, frac, order, tilt, azimuth):
    # a body whose principal axes are tilted from its body axes by less than 30 deg: axis k of
    # polhode.mass.principal is the one that was body axis k, whatever the order of moments
    lo, mid = min(lo, mid), max(lo, mid)
    perm = list(itertools.permutations(range(3)))[order]
    moments = np.array([lo, mid, mid + frac * lo])[list(perm)]
    assume(np.min(np.abs(np.diff(np.sort(moments)))) > 1e-3 * moments.max())
    R = Rotation.from_rotvec(tilt * np.array([math.cos(azimuth), math.sin(azimuth), 0.3]))
    Q = R.as_matrix()
    p = principal(Q @ np.diag(moments) @ Q.T)
    np.testing.assert_allclose(p.moments, moments, rtol=1e-12, atol=1e-12 * moments.max())
    np.testing.assert_allclose(np.abs(np.sum(p.C_BP * Q, axis=0)), 1.0, atol=1e-9)


# --------------------------------------------------------------------------- classification
def test_asymmetric_box_roles_follow_edges():
    # Ix = 13/12, Iy = 10/12, Iz = 5/12 (M = 1): longest edge z is minor, x major
    p = Body([box(1.0, 1.0, 2.0, 3.0)]).principal()
    assert (p.kind, p.shape, p.symmetry_axis) == ("asymmetric", None, None)
    assert p.roles == ("major", "intermediate", "minor")
    # exact: the box's tensor is diagonal (see the test above)
    np.testing.assert_array_equal(p.C_BP, np.eye(3))
    assert (p.axis("minor"), p.axis("intermediate"), p.axis("major")) == (2, 1, 0)


@pytest.mark.parametrize("part, shape", [
    (box(1.0, 1.0, 1.0, 3.0), "prolate"),           # long along z: I_z < I_x = I_y
    (cylinder(1.0, 0.2, 2.0), "prolate"),
    (rod(1.0, 2.0), "prolate"),
    (cylinder(1.0, 1.0, 0.1), "oblate"),            # a disk: I_z > I_x = I_y
    (hollow_cylinder(1.0, 0.9, 1.0, 0.2), "oblate"),
    (box(1.0, 2.0, 2.0, 0.5), "oblate"),
])
def test_axisymmetric_bodies_find_their_symmetry_axis(part, shape):
    Q = Rotation.from_rotvec([0.5, -0.2, 0.8])
    p = Body([part]).transformed(Q).principal()
    assert (p.kind, p.shape) == ("axisymmetric", shape)
    axis = p.C_BP[:, p.symmetry_axis]
    assert abs(axis @ Q.apply([0.0, 0.0, 1.0])) == pytest.approx(1.0, abs=1e-9)
    # the symmetry axis keeps the number of the body axis it is nearest (z, turned by Q)
    assert p.symmetry_axis == int(np.argmax(np.abs(Q.apply([0.0, 0.0, 1.0]))))
    pair = [k for k in range(3) if k != p.symmetry_axis]
    if shape == "prolate":
        assert p.roles[p.symmetry_axis] == "minor" and {p.roles[k] for k in pair} == {"major"}
        assert p.axis("minor") == p.symmetry_axis and p.axis("major") is None
    else:
        assert p.roles[p.symmetry_axis] == "major" and {p.roles[k] for k in pair} == {"minor"}
        assert p.axis("major") == p.symmetry_axis and p.axis("minor") is None
    I, I3, C = p.symmetry_frame()
    assert (I3 < I) if shape == "prolate" else (I3 > I)
    assert np.linalg.det(C) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(C[:, 2], axis, atol=0)      # pinned: the same column of C_BP
    np.testing.assert_allclose(C.T @ Body([part]).transformed(Q).inertia @ C,
                               np.diag([I, I, I3]), atol=ROUNDOFF * max(I, I3))


@pytest.mark.parametrize("part", [
    sphere(2.0, 0.5), spherical_shell(2.0, 0.5), box(2.0, 1.0, 1.0, 1.0),
    cylinder(2.0, 1.0, math.sqrt(3.0)),  # (3 r^2 + L^2)/12 = r^2/2 when L = sqrt(3) r
    point_mass(1.0, [1.0, 2.0, 3.0]),   # zero inertia: all moments equal (0)
])
def test_spherical_cases(part):
    p = Body([part]).transformed(Rotation.from_rotvec([0.1, 0.7, -0.4])).principal()
    assert (p.kind, p.shape, p.symmetry_axis) == ("spherical", None, None)
    assert p.roles == ("spherical",) * 3
    with pytest.raises(ValueError, match="^symmetry_frame:"):
        p.symmetry_frame()


def test_relative_tolerance_decides_equality():
    assert principal([1.0, 1.0 + 1e-7, 2.0]).shape == "oblate"
    assert principal([1.0, 1.0 + 1e-7, 2.0], rtol=1e-9).kind == "asymmetric"
    assert principal([1.0, 2.0, 2.0 + 1e-7]).shape == "prolate"
    assert principal([1.0, 2.0, 2.0 + 1e-7], rtol=0).kind == "asymmetric"
    assert principal([1.0, 1.0 + 0.5e-6, 1.0 + 1.2e-6]).shape == "oblate"  # closer pair wins
    assert principal([1.0, 1.0 + 0.7e-6, 1.0 + 1.2e-6]).shape == "prolate"
    assert principal([1.0, 1.0 + 0.5e-6, 1.0 + 0.9e-6]).kind == "spherical"


def test_reprs_are_readable():
    p = principal([1.0, 2.0, 2.0])
    text = repr(p)
    assert "axisymmetric" in text and "prolate" in text and "symmetry axis 1" in text
    assert "moments=[1, 2, 2] kg m^2" in text
    md = p._repr_markdown_()
    assert "| axis | moment (kg m²) | role | direction in B |" in md
    assert "| 1 | 1 | minor | [1, 0, 0] |" in md
    h = p._repr_html_()
    assert h.count("<tr>") == 4 and "<td>major</td>" in h
    body = Body([box(1.0, 1.0, 2.0, 3.0, name="bus|core"), point_mass(2.0, [0, 0, 1])])
    assert "Body(2 parts, mass=3 kg" in repr(body)
    assert "bus\\|core" in body._repr_markdown_()
    assert repr(body.parts[0]).startswith("Part('bus|core', box, mass=1 kg, a=1 m, b=2 m, c=3 m")


# --------------------------------------------------------------------------- numerical integration
def _quad3(f, x, y, z):
    """∫ f over x in x, y in y(x), z in z(x, y) with scipy.integrate.tplquad."""
    return integrate.tplquad(lambda zz, yy, xx: f(xx, yy, zz), *x, *y, *z, **QUAD)[0]


def _second_moments(region):
    """Volume and centroidal inertia (per unit density) by integrating slide 5 component-wise."""
    vol = region(lambda x, y, z: 1.0)
    sx, sy, sz = (region(lambda x, y, z, k=k: (x, y, z)[k] ** 2) for k in range(3))
    return vol, np.array([sy + sz, sx + sz, sx + sy])


def _sqrt(v):
    return math.sqrt(max(v, 0.0))


def test_box_cylinder_sphere_against_numerical_integration():
    a, b, c = 0.7, 1.3, 2.1
    vol, I = _second_moments(lambda f: _quad3(
        f, (-a / 2, a / 2), (lambda x: -b / 2, lambda x: b / 2),
        (lambda x, y: -c / 2, lambda x, y: c / 2)))
    np.testing.assert_allclose(box(vol, a, b, c).inertia.diagonal(), I, rtol=1e-9)

    r, L = 0.6, 1.7
    vol, I = _second_moments(lambda f: _quad3(
        f, (-r, r), (lambda x: -_sqrt(r * r - x * x), lambda x: _sqrt(r * r - x * x)),
        (lambda x, y: -L / 2, lambda x, y: L / 2)))
    np.testing.assert_allclose(vol, math.pi * r * r * L, rtol=1e-9)
    np.testing.assert_allclose(cylinder(vol, r, L).inertia.diagonal(), I, rtol=1e-9)

    R = 0.8
    vol, I = _second_moments(lambda f: _quad3(
        f, (-R, R), (lambda x: -_sqrt(R * R - x * x), lambda x: _sqrt(R * R - x * x)),
        (lambda x, y: -_sqrt(R * R - x * x - y * y), lambda x, y: _sqrt(R * R - x * x - y * y))))
    np.testing.assert_allclose(sphere(vol, R).inertia.diagonal(), I, rtol=1e-9)


def test_hollow_cylinder_against_integration_in_cylindrical_coordinates():
    ri, ro, L = 0.3, 0.8, 1.1
    # dV = s ds dphi dz; x = s cos(phi), y = s sin(phi)
    def region(f):
        return integrate.tplquad(
            lambda s, phi, z: f(s * math.cos(phi), s * math.sin(phi), z) * s,
            -L / 2, L / 2, 0.0, 2 * math.pi, ri, ro, **QUAD)[0]
    vol, I = _second_moments(region)
    np.testing.assert_allclose(vol, math.pi * (ro**2 - ri**2) * L, rtol=1e-9)
    np.testing.assert_allclose(hollow_cylinder(vol, ri, ro, L).inertia.diagonal(), I, rtol=1e-9)
    # and as the difference of two solid cylinders of the same density (1 kg/m^3)
    outer = cylinder(math.pi * ro**2 * L, ro, L).inertia
    inner = cylinder(math.pi * ri**2 * L, ri, L).inertia
    np.testing.assert_allclose(hollow_cylinder(vol, ri, ro, L).inertia, outer - inner,
                               rtol=1e-13)
    # pinned: cylinder is the same _tube_moments with r_i = 0
    np.testing.assert_allclose(hollow_cylinder(2.0, 0.0, ro, L).inertia,
                               cylinder(2.0, ro, L).inertia, rtol=1e-15)


def test_shell_and_rod_against_integration():
    R = 0.9  # surface element R^2 sin(theta) dtheta dphi, unit areal density
    def surface(f):
        return integrate.dblquad(
            lambda th, ph: f(R * math.sin(th) * math.cos(ph), R * math.sin(th) * math.sin(ph),
                             R * math.cos(th)) * R * R * math.sin(th),
            0.0, 2 * math.pi, 0.0, math.pi, **QUAD)[0]
    area, I = _second_moments(surface)
    np.testing.assert_allclose(area, 4 * math.pi * R * R, rtol=1e-9)
    np.testing.assert_allclose(spherical_shell(area, R).inertia.diagonal(), I, rtol=1e-9)

    L = 1.4
    z2 = integrate.quad(lambda z: z * z, -L / 2, L / 2, **QUAD)[0]  # unit line density
    np.testing.assert_allclose(rod(L, L).inertia.diagonal(), [z2, z2, 0.0], rtol=1e-12)


def test_composite_of_rotated_offset_primitives_against_monte_carlo():
    """An assembly integrated by Monte Carlo in body axes, from the solids' geometry alone.

    Each part is sampled uniformly in its own bounding box (own axes), kept where inside the
    solid, and carried to body axes by the scipy Rotation it was built with; the integrands of
    slide 5 about the body origin are summed over parts with density M_k / V_k. Tolerance: 5
    standard errors of each estimate, computed from the same samples.
    """
    Rb = Rotation.from_rotvec([-0.2, 0.5, 1.1])
    Rc = Rotation.from_rotvec([0.9, 0.3, -0.4])
    Rt = Rotation.from_rotvec([0.0, 1.2, 0.4])
    Rs = Rotation.identity()

    def disk(r_in, r_out, half):
        return lambda p: ((p[:, 0]**2 + p[:, 1]**2 <= r_out**2)
                          & (p[:, 0]**2 + p[:, 1]**2 >= r_in**2) & (np.abs(p[:, 2]) <= half))

    specs = [  # (part, rotation, half-extents of the own bounding box, inside test, volume)
        (box(40.0, 1.2, 0.8, 0.6, [0.3, -0.2, 0.1], Rb), Rb, [0.6, 0.4, 0.3],
         lambda p: np.all(np.abs(p) <= [0.6, 0.4, 0.3], axis=1), 1.2 * 0.8 * 0.6),
        (cylinder(15.0, 0.35, 1.4, [-0.6, 0.7, 0.2], Rc), Rc, [0.35, 0.35, 0.7],
         disk(0.0, 0.35, 0.7), math.pi * 0.35**2 * 1.4),
        (sphere(10.0, 0.4, [0.5, 0.6, -0.5]), Rs, [0.4, 0.4, 0.4],
         lambda p: np.sum(p**2, axis=1) <= 0.4**2, 4 / 3 * math.pi * 0.4**3),
        (hollow_cylinder(6.0, 0.2, 0.45, 0.3, [-0.4, -0.6, -0.4], Rt), Rt, [0.45, 0.45, 0.15],
         disk(0.2, 0.45, 0.15), math.pi * (0.45**2 - 0.2**2) * 0.3),
    ]
    body = Body([s[0] for s in specs])
    rng = np.random.default_rng(20181023)
    n = 200_000
    est, var = np.zeros(13), np.zeros(13)
    for part, rotation, half, inside, volume in specs:
        half = np.array(half)
        p = rng.uniform(-half, half, size=(n, 3))
        x = rotation.apply(p) + part.center
        w = part.mass / volume * inside(p)  # density where inside, 0 outside
        r2 = np.sum(x**2, axis=1)
        samples = np.column_stack([w, w[:, None] * x] + [
            w * (r2 * (i == j) - x[:, i] * x[:, j]) for i in range(3) for j in range(3)])
        box_volume = float(np.prod(2 * half))
        est += box_volume * samples.mean(axis=0)
        var += (box_volume * samples.std(axis=0)) ** 2 / n
    exact = np.concatenate([[body.mass], body.mass * body.center_of_mass,
                            body.inertia_about([0.0, 0.0, 0.0]).ravel()])
    err = np.sqrt(var)
    assert np.all(np.abs(est - exact) <= 5 * err + 1e-12), (est - exact) / err
    # the check is sharp: one standard error is under 0.2 % of the largest moment
    assert err[4:].max() < 2e-3 * np.abs(exact[4:]).max()


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("make, name", [
    (lambda: point_mass(0.0), "mass"),
    (lambda: box(-1.0, 1, 1, 1), "mass"),
    (lambda: Part(0.0, [0, 0, 0], [1, 1, 1]), "mass"),
    (lambda: box(1.0, -0.1, 1, 1), "a"),
    (lambda: box(1.0, 1, 1, float("nan")), "c"),
    (lambda: cylinder(1.0, -1.0, 1.0), "radius"),
    (lambda: cylinder(1.0, 1.0, -1.0), "length"),
    (lambda: hollow_cylinder(1.0, 0.5, 0.5, 1.0), "inner_radius"),
    (lambda: hollow_cylinder(1.0, 0.6, 0.5, 1.0), "inner_radius"),
    (lambda: hollow_cylinder(1.0, -0.1, 0.5, 1.0), "inner_radius"),
    (lambda: sphere(1.0, -2.0), "radius"),
    (lambda: spherical_shell(1.0, float("inf")), "radius"),
    (lambda: rod(1.0, -1.0), "length"),
    (lambda: sphere(1.0, 1.0, [0.0, float("nan"), 0.0]), "center"),
    (lambda: point_mass(1.0, [0.0, float("inf"), 0.0]), "center"),
    (lambda: point_mass(1.0, [0.0, 1.0]), "center"),
    (lambda: Part(1.0, [0, 0, 0], [1.0, 1.0, 3.0]), "inertia"),      # triangle inequality
    (lambda: Part(1.0, [0, 0, 0], [-1.0, 2.0, 2.0]), "inertia"),     # not positive definite
    (lambda: Part(1.0, [0, 0, 0], [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]), "inertia"),  # asymmetric
    (lambda: box(1.0, 1, 1, 1, orientation=2 * np.eye(3)), "orientation"),
    (lambda: box(1.0, 1, 1, 1, orientation=np.diag([1.0, 1.0, -1.0])), "orientation"),
    (lambda: box(1.0, 1, 1, 1, orientation=[2.0, 0, 0, 0]), "orientation"),
    (lambda: box(1.0, 1, 1, 1, orientation=[1.0, 0, 0]), "orientation"),
    (lambda: box(1.0, 1, 1, 1, orientation=Rotation.random(2, rng=1)), "orientation"),
    (lambda: Body([]), "parts"),
    (lambda: Body(point_mass(1.0)), "parts"),
    (lambda: Body([point_mass(1.0), 3.0]), "parts"),
    (lambda: Body(5), "parts"),
    (lambda: Body([point_mass(1.0)]).inertia_about([0, float("nan"), 0]), "point"),
    (lambda: principal([1.0, 1.0, 3.0]), "inertia"),
    (lambda: principal([1.0, 1.0, 1.0], rtol=-1e-3), "rtol"),
    (lambda: principal([1.0, 1.0, 1.0]).axis("largest"), "role"),
    (lambda: box(1.0, 1, 1, 1).transformed(translation=[0, 0, float("nan")]), "translation"),
])
def test_bad_input_raises_value_error_naming_the_parameter(make, name):
    with pytest.raises(ValueError, match=rf"^{name}:"):
        make()
