"""Vectorised kernels of the closed-form torque-free rigid body (:mod:`polhode.free`).

Plain functions on float64 arrays, no validation (the public modules in :mod:`polhode.free`
check every input). They are built on scipy's special functions, which are compiled ufuncs:
Jacobi elliptic functions (:func:`scipy.special.ellipj`) and Carlson's symmetric integrals
(:func:`scipy.special.elliprf`, :func:`scipy.special.elliprj`, :func:`scipy.special.elliprc`).

Accuracy near the separatrix (parameter ``m -> 1``). The torque-free solution is written with
the parameter ``m`` *and its complement* ``m1 = 1 - m``, both computed from exact invariants
(:mod:`polhode.free.elliptic`), so that ``m1`` keeps its full relative precision even when it is
``1e-300``. scipy's ``ellipj(u, m)`` only sees ``m``, whose rounding erases ``m1`` (at
``m1 = 1e-12`` a float ``m`` carries ``m1`` to 1e-4 relative). :func:`sncndn` therefore applies
the descending Landen (Gauss) transformation (Abramowitz & Stegun 16.12; DLMF 22.7.i) on ``m1``
until ``m1 >= LANDEN_M1``, where ``ellipj`` is accurate to a few ulp, and maps back with a
cancellation-free form of the ``dn`` formula. ``K(m) = R_F(0, m1, 1)`` (DLMF 19.25.1) is likewise
evaluated from ``m1``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.special import ellipj, elliprc, elliprf, elliprj

from .._jit import kernel

#: Complement of the parameter above which :func:`scipy.special.ellipj` is used directly;
#: below it the descending Landen transformation is applied first (each step maps m1 to about
#: 4 sqrt(m1), so m1 = 1e-300 needs 6 steps).
LANDEN_M1 = 0.05


def complete_k(m1):
    """Complete elliptic integral of the first kind ``K(m) = R_F(0, m1, 1)`` from ``m1 = 1 - m``.

    DLMF 19.25.1. Dimensionless; ``inf`` at ``m1 = 0``.
    """
    if m1 <= 0.0:
        return np.inf
    return float(elliprf(0.0, m1, 1.0))


def sncndn(u, m, m1):
    """Jacobi ``sn, cn, dn`` of ``u`` (array) for parameter ``m`` with complement ``m1``.

    ``m`` and ``m1`` (``m + m1 = 1``, both in [0, 1]) are passed separately so that each keeps
    its relative precision: ``m`` is used while ``m1 >= LANDEN_M1`` (``ellipj`` directly),
    otherwise the descending Landen transformation (A&S 16.12.2-4) on ``m1``:
    ``sqrt(mu) = (1 - k')/(1 + k')``, ``mu1 = 4 k'/(1 + k')^2``, ``v = u/(1 + sqrt(mu))``,
    ``sn = (1 + sqrt(mu)) sn_v / D``, ``cn = cn_v dn_v / D``,
    ``dn = ((1 - sqrt(mu)) + sqrt(mu) cn_v^2) / D`` with ``D = 1 + sqrt(mu) sn_v^2``
    (the last written without the cancellation of ``1 - sqrt(mu) sn_v^2``).
    At ``m1 = 0`` the separatrix limit ``tanh, sech, sech`` is returned.
    """
    u = np.asarray(u, dtype=float)
    if m1 >= LANDEN_M1:
        sn, cn, dn, _ = ellipj(u, m)
        return sn, cn, dn
    if m1 <= 0.0:
        sech = 1.0 / np.cosh(u)
        return np.tanh(u), sech, sech.copy()
    kp = np.sqrt(m1)
    s = (1.0 - kp) / (1.0 + kp)          # sqrt(mu), the modulus of the next step
    one_minus_s = 2.0 * kp / (1.0 + kp)
    mu1 = 4.0 * kp / (1.0 + kp) ** 2
    mu = s * s
    snv, cnv, dnv = sncndn(u / (1.0 + s), mu, mu1)
    den = 1.0 + s * snv * snv
    return (1.0 + s) * snv / den, cnv * dnv / den, (one_minus_s + s * cnv * cnv) / den


def reduce_half_period(u, K):
    """Split ``u = 2 K j + r`` with ``|r| <= K``; returns ``(j, r)`` (float arrays).

    ``sn(u) = (-1)^j sn(r)``, ``cn(u) = (-1)^j cn(r)``, ``dn(u) = dn(r)`` (DLMF 22.4.iii), and
    the third-kind integral advances by a constant per half period, which is what makes every
    time cost O(1). With ``K = inf`` (separatrix) ``j = 0`` and ``r = u``.
    """
    u = np.asarray(u, dtype=float)
    if not np.isfinite(K):
        return np.zeros_like(u), u
    j = np.rint(u / (2.0 * K))
    return j, u - 2.0 * K * j


def u_from_sn_cn(sn0, cn0, m1, K):
    """The argument ``u0`` in ``(-2K, 2K]`` with ``sn(u0) = sn0``, ``cn(u0) = cn0``.

    Incomplete integral of the first kind by Carlson, ``F(phi|m) = s R_F(c^2, c^2 + m1 s^2, 1)``
    (DLMF 19.25.5) with ``s = sin(phi) = sn0``, ``c = cos(phi) = cn0``, on the branch
    ``|phi| <= pi/2``; for ``cn0 < 0``, ``F(pi - phi) = 2K - F(phi)``. Separatrix (``m1 = 0``):
    ``u0 = asinh(sn0/cn0)`` (needs ``cn0 > 0``).
    """
    if m1 <= 0.0:
        return float(np.arcsinh(sn0 / cn0))
    c2 = cn0 * cn0
    f = sn0 * float(elliprf(c2, c2 + m1 * sn0 * sn0, 1.0))
    if cn0 >= 0.0:
        return f
    return (2.0 * K if sn0 >= 0.0 else -2.0 * K) - f


#: Below this, two small first arguments of R_J get one duplication step before scipy's elliprj.
RJ_TINY = 1e-100


def carlson_rj(x, y, z, p):
    """Carlson's ``R_J(x, y, z, p)`` (DLMF 19.16.2) by :func:`scipy.special.elliprj`, guarded.

    scipy 1.17's ``elliprj`` loses three digits when both ``x`` and ``y`` are below about
    1e-160 (the separatrix within ``m1 < 1e-160``). There one duplication step is applied first
    (Carlson 1995, Numer. Algorithms 10, eq. 2.5):
    ``R_J(x,y,z,p) = 2 R_J(x+l, y+l, z+l, p+l) + 3 R_C(a^2, b^2)`` with
    ``l = sqrt(x y) + sqrt(y z) + sqrt(z x)``, ``a = p (sqrt x + sqrt y + sqrt z) + sqrt(x y z)``,
    ``b = sqrt(p) (p + l)``, which lifts the small arguments to about ``sqrt(y z)``.
    """
    x, y, z, p = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, z, p)))
    out = elliprj(x, y, z, p)
    tiny = (x < RJ_TINY) & (y < RJ_TINY)
    if np.any(tiny):
        xs, ys, zs, ps = x[tiny], y[tiny], z[tiny], p[tiny]
        sx, sy, sz = np.sqrt(xs), np.sqrt(ys), np.sqrt(zs)
        lam = sx * sy + sy * sz + sz * sx
        alpha = ps * (sx + sy + sz) + sx * sy * sz
        beta = np.sqrt(ps) * (ps + lam)
        out = np.array(out, copy=True)
        out[tiny] = (2.0 * elliprj(xs + lam, ys + lam, zs + lam, ps + lam)
                     + 3.0 * elliprc(alpha * alpha, beta * beta))
    return out


def pihat(sn, cn, dn, n):
    """``Pihat(r) = int_0^r sn^2 / (1 - n sn^2) du`` for ``|r| <= K``, from ``sn, cn, dn`` at r.

    The third-kind integral minus its first-kind part, divided by ``n``:
    ``Pi(n; am r | m) = r + n Pihat(r)``, and by DLMF 19.25.14
    ``Pihat = (1/3) sn^3 R_J(cn^2, dn^2, 1, 1 - n sn^2)``, which has no cancellation as
    ``n -> 0`` (the axisymmetric limit). Requires ``n < 1``; here ``n <= 0``.
    """
    s2 = sn * sn
    return sn * s2 * carlson_rj(cn * cn, dn * dn, 1.0, 1.0 - n * s2) / 3.0


def pihat_complete(m1, n):
    """``Pihat(K) = (1/3) R_J(0, m1, 1, 1 - n)``; ``inf`` on the separatrix (``m1 = 0``)."""
    if m1 <= 0.0:
        return np.inf
    return float(carlson_rj(0.0, m1, 1.0, 1.0 - n)) / 3.0


def pihat_separatrix(u, n):
    """``Pihat(u)`` at ``m = 1`` (``sn = tanh``):
    ``(u - tanh(u) R_C(1, 1 - n tanh^2 u)) / (1 - n)``.

    From ``sn^2/(1 - n sn^2) = [1 - sech^2 / (1 - n tanh^2)] / (1 - n)`` and
    ``int sech^2/(1 - n tanh^2) du = x R_C(1, 1 - n x^2)``, ``x = tanh u`` (DLMF 19.2.19: with
    ``n = -nu``, ``R_C(1, 1 + nu x^2) = arctan(sqrt(nu) x) / (sqrt(nu) x)``). Valid for any real u.
    """
    x = np.tanh(u)
    return (u - x * elliprc(1.0, 1.0 - n * x * x)) / (1.0 - n)


def quat_313(phi, theta, psi):
    """Quaternion ``q_LP`` (n, 4), scalar first, of the 3-1-3 angles (rad) from frame L to P.

    ``C_PL = R3(psi) R1(theta) R3(phi)`` (passive elementary rotations, docs/conventions.md), so
    ``q_LP = qz(phi) ⊗ qx(theta) ⊗ qz(psi)``:
    ``[c cos((phi+psi)/2), s cos((phi-psi)/2), s sin((phi-psi)/2), c sin((phi+psi)/2)]`` with
    ``c, s = cos(theta/2), sin(theta/2)``. ``phi`` and ``psi`` are first reduced modulo 4 pi
    (``fmod`` is exact), so that a large precession angle (1e6 rad after a long time) does not
    round away the spin angle in ``phi +- psi``: the quaternion is unchanged.
    """
    ch = np.cos(0.5 * theta)
    sh = np.sin(0.5 * theta)
    phi = np.fmod(phi, 4.0 * np.pi)
    psi = np.fmod(psi, 4.0 * np.pi)
    sp = 0.5 * (phi + psi)
    dp = 0.5 * (phi - psi)
    out = np.empty(np.broadcast(phi, theta, psi).shape + (4,))
    out[..., 0] = ch * np.cos(sp)
    out[..., 1] = sh * np.cos(dp)
    out[..., 2] = sh * np.sin(dp)
    out[..., 3] = ch * np.sin(sp)
    return out


def left_matrix(p):
    """4x4 matrix ``M`` with ``M @ q = p ⊗ q`` (Hamilton product, scalar first)."""
    p0, p1, p2, p3 = p
    return np.array([[p0, -p1, -p2, -p3],
                     [p1, p0, -p3, p2],
                     [p2, p3, p0, -p1],
                     [p3, -p2, p1, p0]])


def right_matrix(r):
    """4x4 matrix ``M`` with ``M @ q = q ⊗ r`` (Hamilton product, scalar first)."""
    r0, r1, r2, r3 = r
    return np.array([[r0, -r1, -r2, -r3],
                     [r1, r0, r3, -r2],
                     [r2, -r3, r0, r1],
                     [r3, r2, -r1, r0]])


def quat_mul(p, q):
    """Hamilton product ``p ⊗ q`` of stacks ``(..., 4)`` (scalar first)."""
    p0, p1, p2, p3 = np.moveaxis(np.asarray(p, dtype=float), -1, 0)
    q0, q1, q2, q3 = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.stack([p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
                     p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
                     p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
                     p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0], axis=-1)


def quat_conj(q):
    """Conjugate (inverse of a unit quaternion), scalar first."""
    q = np.array(q, dtype=float)
    q[..., 1:] *= -1.0
    return q


# ------------------------------------------------------------------------ compiled assembly
#: Layout of the parameter vector of :func:`assemble` (see ``ExactMotion._params``).
P_A, P_B, P_D, P_IO, P_IM, P_J0, P_J1, P_J2, P_H, P_RATE, P_COEF, P_PIK, P_PIU0, P_SHIFT, \
    P_SEPARATRIX = range(15)
N_PARAMS = 15


@kernel
def assemble(t, j, sn, cn, dn, ph, par, C_BP, M, w_out, q_out, want_q):
    """Rates ``w_out`` (n, 3, frame B) and, if ``want_q``, attitudes ``q_out`` (n, 4) of the
    elliptic torque-free solution, one pass without temporaries.

    Inputs are flat (n,) arrays: times ``t`` (s), half-period counts ``j`` (integer-valued
    floats), ``sn, cn, dn`` at the reduced argument ``|r| <= K``, and ``ph`` = Pihat(r)
    (or Pihat(u) on the separatrix). ``par`` is laid out as the ``P_*`` indices: amplitudes
    ``a, b, d`` (rad/s), the P indices ``io, im`` of the other-extreme and intermediate axes,
    moments ``J_P`` (kg m^2), ``H`` (N m s), ``H / J_o`` (rad/s), the phi coefficient ``C``
    (rad), ``Pihat(K)``, ``Pihat(u0)``, the psi shift (0 or 1) and a separatrix flag.
    ``C_BP`` (3, 3) maps P to B; ``M`` (4, 4) is ``q -> q_NL ⊗ q ⊗ q_PB``. Equations: see
    :mod:`polhode.free.elliptic`.
    """
    a, b, d = par[P_A], par[P_B], par[P_D]
    io, im = int(par[P_IO]), int(par[P_IM])
    Jp = (par[P_J0], par[P_J1], par[P_J2])
    sep = par[P_SEPARATRIX] != 0.0
    w = np.empty(3)
    for k in range(t.shape[0]):
        jk = j[k]
        sg = 1.0 - 2.0 * (jk - 2.0 * math.floor(0.5 * jk))          # (-1)^j
        w[io] = a * sg * cn[k]
        w[im] = b * sg * sn[k]
        w[2] = d * dn[k]
        for r in range(3):
            w_out[k, r] = C_BP[r, 0] * w[0] + C_BP[r, 1] * w[1] + C_BP[r, 2] * w[2]
        if not want_q:
            continue
        h0, h1, h2 = Jp[0] * w[0], Jp[1] * w[1], Jp[2] * w[2]
        theta = math.atan2(math.hypot(h0, h1), h2)
        jp = jk + par[P_SHIFT]
        jp = jp - 4.0 * math.floor(0.25 * jp)                        # psi modulo 4 pi
        sp = 1.0 - 2.0 * (jp - 2.0 * math.floor(0.5 * jp))
        hm = h0 if im == 0 else h1
        ho = h1 if im == 0 else h0
        chi = math.atan2(hm * sp, ho * sp) + math.pi * jp
        psi = chi if im == 0 else 0.5 * math.pi - chi
        if sep:
            pi_u = ph[k]
        else:
            pi_u = 2.0 * jk * par[P_PIK] + ph[k]
        phi = par[P_RATE] * t[k] + par[P_COEF] * (pi_u - par[P_PIU0])
        # reduce modulo 4 pi (the rounding of this step only turns the body about H)
        phi = phi - 4.0 * math.pi * math.floor(phi / (4.0 * math.pi))
        ch, sh = math.cos(0.5 * theta), math.sin(0.5 * theta)
        s_, d_ = 0.5 * (phi + psi), 0.5 * (phi - psi)
        q0, q1, q2, q3 = ch * math.cos(s_), sh * math.cos(d_), sh * math.sin(d_), ch * math.sin(s_)
        for r in range(4):
            q_out[k, r] = M[r, 0] * q0 + M[r, 1] * q1 + M[r, 2] * q2 + M[r, 3] * q3
