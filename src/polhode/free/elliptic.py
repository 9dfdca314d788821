"""Torque-free motion of an asymmetric rigid body in closed form (slides 19-24).

Body rates by Jacobi elliptic functions, attitude by 3-1-3 angles relative to the invariable
frame L (axis 3 along H): the nutation and spin angles from the body components of H, the
precession angle from Legendre's integral of the third kind (Carlson form). Every time costs
O(1): the third-kind integral grows by a constant per half period of the rates.

Derivation (re-derived here; Landau & Lifshitz, *Mechanics*, sec. 37, and Wittenburg,
*Dynamics of Multibody Systems*, ch. 3, give the same results in other notation). In a principal
frame with moments ``J``, Euler's equations (slide 19) ``J_i w_i' = (J_j - J_k) w_j w_k``
(``i, j, k`` cyclic) conserve ``2T = sum J_i w_i^2`` and ``G = H^2 = sum J_i^2 w_i^2``
(slides 19-20). Let ``I* = H^2 / 2T`` (slide 24), ``m`` the intermediate axis, ``c`` the axis
the motion circulates about (the major axis when ``I* > J_m``, the minor one when ``I* < J_m``)
and ``o`` the third axis. With the cancellation-free invariants

    E_c = 2T J_c - G = sum_i J_i (J_c - J_i) w_i^2,   E_o = G - 2T J_o,   E_m = G - 2T J_m,

the solution is ``w_o = a cn(u)``, ``w_m = b sn(u)``, ``w_c = d dn(u)``, ``u = p t + u0``, with

    a^2 = E_c / (J_o (J_c - J_o)),  b^2 = E_c / (J_m (J_c - J_m)),  d^2 = E_o / (J_c (J_c - J_o)),
    p^2 = (J_c - J_m) E_o / (J_o J_m J_c),
    m = (J_m - J_o) E_c / ((J_c - J_m) E_o),   1 - m = (J_c - J_o) E_m / ((J_c - J_m) E_o),

and signs: ``a, b > 0``, ``sign d = sign w_c(0)``,
``sign p = eps sign(J_c - J_o) sign(w_c)`` (``eps = +1`` when ``(o, m, c)`` is a cyclic order
of the axes). The 3-1-3 angles from L to P (P axis 3 = c) satisfy ``H_P = H [s_theta s_psi,
s_theta c_psi, c_theta]``, so ``theta`` and ``psi`` follow from ``J w(t)``; the kinematics give
``phi' = H (J_1 w_1^2 + J_2 w_2^2) / (H_1^2 + H_2^2)``, which with the solution above becomes

    phi' = H / J_o - H (J_c - J_o)(J_m - J_o) / (J_o^2 (J_c - J_m)) * sn^2 / (1 - n sn^2),
    n = -J_c (J_m - J_o) / (J_o (J_c - J_m))   (n <= 0),

hence ``phi(t) = H t / J_o + C (Pihat(u) - Pihat(u0))`` with
``Pihat(u) = int_0^u sn^2/(1 - n sn^2) du = (Pi(n; am u | m) - u) / n`` and
``C = -H (J_c - J_o)(J_m - J_o) / (J_o^2 (J_c - J_m) p)``. Writing ``phi`` with ``Pihat``
instead of ``Pi`` keeps full accuracy in the axisymmetric limit ``J_m -> J_o`` (``n, m -> 0``).
"""
from __future__ import annotations

import math
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .. import _validate as V
from ..core import free as K
from . import _common as C

if TYPE_CHECKING:
    from ..spacecraft import Spacecraft

__all__ = ["exact", "ExactMotion", "classify"]


def _exact_sum(J, w, ref, sign=1):
    """``sign * sum_i J_i (J_i - ref) w_i^2`` in exact rational arithmetic, rounded once."""
    ref = Fraction(ref)
    s = sum(Fraction(Ji) * (Fraction(Ji) - ref) * Fraction(wi) ** 2
            for Ji, wi in zip(J, w, strict=True))
    return sign * s


def classify(J: npt.ArrayLike, w_P: npt.ArrayLike) -> tuple[str, str | None, int]:
    """Classify the torque-free motion with principal moments ``J`` and rates ``w_P`` (rad/s).

    Returns ``(kind, axis, c)``: ``kind`` in ``{"rest", "steady", "circulation",
    "separatrix"}``; ``axis`` in ``{"major", "intermediate", "minor", "symmetry", "transverse",
    "any", None}`` names the axis of a steady spin or of the circulation; ``c`` is the index
    (0, 1, 2) of the
    principal axis the solution is written about (P axis 3). The test of the sign of
    ``E_m = G - 2T J_m`` (slide 24: circulation about the major axis iff ``I* > J_m``) is done in
    exact arithmetic on the floats given, so no rounding can put a motion on the wrong side of
    the separatrix.
    """
    J = np.asarray(J, dtype=float)
    w = np.asarray(w_P, dtype=float)
    if not np.any(w):
        return "rest", None, 2
    nz = np.flatnonzero(w)
    if J[0] == J[1] == J[2]:
        return "steady", "any", 2
    order = np.argsort(J, kind="stable")
    lo, mid, hi = (int(i) for i in order)
    if J[lo] == J[mid] or J[mid] == J[hi]:
        sym = hi if J[lo] == J[mid] else lo
        pair = [i for i in range(3) if i != sym]
        if w[sym] == 0.0 or (w[pair[0]] == 0.0 and w[pair[1]] == 0.0):
            return "steady", "symmetry" if w[sym] != 0.0 else "transverse", sym
        return "circulation", "symmetry", sym
    if nz.size == 1:
        i = int(nz[0])
        return "steady", {lo: "minor", mid: "intermediate", hi: "major"}[i], i
    e_m = _exact_sum(J, w, J[mid])
    if e_m > 0:
        return "circulation", "major", hi
    if e_m < 0:
        return "circulation", "minor", lo
    return "separatrix", None, hi


class ExactMotion:
    """Closed-form torque-free motion of a rigid body: build it with :func:`exact`.

    Attributes (SI units)
    ---------------------
    inertia : (3, 3) inertia tensor in B, kg m^2.
    omega0 : (3,) initial omega_BN_B, rad/s.   q0 : (4,) initial q_NB.
    kind : ``"rest"``, ``"steady"`` (a permanent rotation about a principal axis, or any rotation
        of a spherical body), ``"circulation"`` (a closed polhode about ``axis``) or
        ``"separatrix"`` (``I* = J_intermediate``: the rates tend to the intermediate axis).
    axis : ``"major"``, ``"minor"``, ``"symmetry"`` (axisymmetric body), ``"intermediate"``,
        ``"transverse"`` (steady spin about an axis normal to the symmetry axis), ``"any"``
        (spherical body), or None.
    body : ``"asymmetric"``, ``"prolate"``, ``"oblate"`` or ``"spherical"``.
    moments_P : (3,) principal moments in the solution frame P (axis 3 = circulation axis).
    C_BP : (3, 3) columns are the P axes in B components.
    T, H : kinetic energy (J) and |angular momentum| (N m s).  H_N : (3,) angular momentum in N.
    I_star : H^2 / 2T (kg m^2), slide 24.   m : elliptic parameter k^2 (0 <= m <= 1).
    m1 : its complement 1 - m, computed directly so that it keeps its full relative precision
        near the separatrix (where ``1 - m`` in float64 would not).
    period : period of the body rates (s); ``inf`` for a separatrix, a steady spin or rest.
    q_NL : (4,) attitude of the invariable frame L (axis 3 along H_N; phi(0) = 0).

    Methods ``omega(t)``, ``attitude(t)``, ``state(t)`` (both in one pass) and ``angles(t)``
    take times of any shape (s) and cost O(1) each.
    """

    def __init__(self, I_B: npt.NDArray[np.float64], omega0: npt.NDArray[np.float64],
                 q0: npt.NDArray[np.float64]) -> None:
        self.inertia = I_B
        self.omega0 = omega0
        self.q0 = q0
        J0, C_BP0 = C.principal_axes(I_B)
        w0 = C_BP0.T @ omega0
        kind, axis, c = classify(J0, w0)
        J, C_BP = C.cyclic(J0, C_BP0, c)
        w = w0[[(c + 1) % 3, (c + 2) % 3, c]]
        self.kind, self.axis = kind, axis
        self.moments_P, self.C_BP = J, C_BP
        self._w_P0 = w
        lo, mid, hi = np.sort(J)
        if lo == hi:
            self.body = "spherical"
        elif mid == hi:
            self.body = "prolate"          # the distinct (symmetry-axis) moment is the smallest
        elif lo == mid:
            self.body = "oblate"
        else:
            self.body = "asymmetric"
        self.T = 0.5 * math.fsum(J * w * w)
        Hp = J * w
        self.H = math.sqrt(math.fsum(Hp * Hp))
        self.I_star = self.H ** 2 / (2.0 * self.T) if self.T > 0 else math.nan
        self._setup(J, w)
        q_BP = C.quat_of_dcm(C_BP)
        self._q_PB = K.quat_conj(q_BP)
        if kind == "rest":
            q_LP0 = np.array([1.0, 0.0, 0.0, 0.0])
        else:
            q_LP0 = K.quat_313(*self._angles(np.zeros(1), reduced=True)[1:])[0]
        self.q_NL = K.quat_mul(K.quat_mul(q0, q_BP), K.quat_conj(q_LP0))
        self._M = np.ascontiguousarray(K.left_matrix(self.q_NL) @ K.right_matrix(self._q_PB))
        self._par = self._params() if kind in ("circulation", "separatrix") else None
        self.H_N = (np.zeros(3) if kind == "rest"
                    else self.H * _rotate(self.q_NL, np.array([0.0, 0.0, 1.0])))

    # ------------------------------------------------------------------ setup of the solution
    def _setup(self, J, w):
        """Constants of the elliptic solution in P (axis 3 = c): see the module docstring."""
        self.m, self.m1, self.period = 0.0, 1.0, math.inf
        self._psi_shift = 0.0
        if self.kind in ("rest", "steady"):
            self._rate = math.sqrt(math.fsum(w * w))      # |w|, about H
            return
        Jc = J[2]
        # o and m among P axes 1, 2 (indices 0, 1); for an axisymmetric body both are transverse
        if J[0] == J[1]:
            io, im = 0, 1
        else:
            Jmid = np.sort(J)[1]
            im = 0 if J[0] == Jmid else 1
            io = 1 - im
        Jo, Jm = J[io], J[im]
        eps = 1.0 if io == 0 else -1.0
        E_c = _exact_sum(J, w, Jc, sign=-1)               # 2T J_c - G
        E_o = _exact_sum(J, w, Jo)                         # G - 2T J_o
        E_m = _exact_sum(J, w, Jm)                         # G - 2T J_m
        fJ = [Fraction(x) for x in (Jc, Jo, Jm)]
        den = (fJ[0] - fJ[2]) * E_o
        m = float((fJ[2] - fJ[1]) * E_c / den)
        m1 = float((fJ[0] - fJ[1]) * E_m / den)
        wo, wc = w[io], w[2]
        sgn_c = 1.0 if wc > 0 else -1.0
        a = math.sqrt(float(E_c / (fJ[1] * (fJ[0] - fJ[1]))))
        b = math.sqrt(float(E_c / (fJ[2] * (fJ[0] - fJ[2]))))
        d = sgn_c * math.sqrt(float(E_o / (fJ[0] * (fJ[0] - fJ[1]))))
        if self.kind == "separatrix":
            m, m1 = 1.0, 0.0
            if wo < 0:
                a = -a
                self._psi_shift = 1.0      # w_o keeps its sign: psi as if one half period on
        sgn_a = 1.0 if a > 0 else -1.0
        p = (eps * math.copysign(1.0, Jc - Jo) * sgn_a * sgn_c
             * math.sqrt(float((fJ[0] - fJ[2]) * E_o / (fJ[1] * fJ[2] * fJ[0]))))
        Kq = K.complete_k(m1)
        n = -Jc * (Jm - Jo) / (Jo * (Jc - Jm))
        coef = 0.0 if Jm == Jo else -self.H * (Jc - Jo) * (Jm - Jo) / (Jo * Jo * (Jc - Jm) * p)
        sn0, cn0 = w[im] / b, wo / a
        u0 = K.u_from_sn_cn(sn0, cn0, m1, Kq)
        self.m = m
        self.m1, self._K, self._p, self._u0 = m1, Kq, p, u0
        self._a, self._b, self._d = a, b, d
        self._io, self._im = io, im
        self._n, self._coef = n, coef
        self._Jo = Jo
        self._pihat_K = K.pihat_complete(m1, n) if coef != 0.0 else 0.0
        self._pihat_u0 = self._pihat(np.array([u0]))[0] if coef != 0.0 else 0.0
        if self.kind == "circulation":
            self.period = 4.0 * Kq / abs(p)

    # ------------------------------------------------------------------ evaluation helpers
    def _elliptic(self, t):
        """``(j, sn, cn, dn)`` at ``u = p t + u0``, from the reduced argument ``|r| <= K``."""
        u = self._p * t + self._u0
        j, r = K.reduce_half_period(u, self._K)
        sn, cn, dn = K.sncndn(r, self.m, self.m1)
        return j, r, sn, cn, dn

    def _pihat(self, u):
        """``Pihat(u)`` for any real ``u`` (quasi-periodic: +2 Pihat(K) per half period)."""
        if self.m1 <= 0.0:
            return K.pihat_separatrix(u, self._n)
        j, r = K.reduce_half_period(u, self._K)
        sn, cn, dn = K.sncndn(r, self.m, self.m1)
        return 2.0 * j * self._pihat_K + K.pihat(sn, cn, dn, self._n)

    def _omega_P(self, t):
        """Body rates in P, shape ``t.shape + (3,)``, and the winding data for psi."""
        out = np.empty(t.shape + (3,))
        if self.kind in ("rest", "steady"):
            out[...] = self._w_P0
            return out, None
        j, r, sn, cn, dn = self._elliptic(t)
        sgn = 1.0 - 2.0 * np.mod(j, 2.0)                   # (-1)^j
        out[..., self._io] = self._a * sgn * cn
        out[..., self._im] = self._b * sgn * sn
        out[..., 2] = self._d * dn
        return out, (j, r, sn, cn, dn)

    def _theta_psi(self, H_P, j, reduced=False):
        """Nutation ``theta`` in [0, pi] and a continuous spin angle ``psi`` from ``H_P``.

        ``reduced``: psi modulo 4 pi (j taken mod 4, exactly), which leaves the quaternion
        unchanged and keeps ``q313(phi, theta, psi) H_P = H e3`` to round-off at any t."""
        h12 = np.hypot(H_P[..., 0], H_P[..., 1])
        theta = np.arctan2(h12, H_P[..., 2])
        if self.kind in ("circulation", "separatrix"):
            # chi = atan2(H_m, H_o) taken where H_o >= 0 (cn >= 0 on the reduced argument),
            # plus pi per half period: continuous as the polhode winds about axis 3
            j = j + self._psi_shift
            if reduced:
                j = np.mod(j, 4.0)
            sgn = 1.0 - 2.0 * np.mod(j, 2.0)
            chi = np.arctan2(H_P[..., self._im] * sgn, H_P[..., self._io] * sgn) + np.pi * j
            psi = chi if self._im == 0 else 0.5 * np.pi - chi
        else:
            psi = np.arctan2(H_P[..., 0], H_P[..., 1])
        return theta, psi

    def _angles(self, t, reduced=False):
        w_P, ell = self._omega_P(t)
        if self.kind == "rest":
            return w_P, np.zeros(t.shape), np.zeros(t.shape), np.zeros(t.shape)
        H_P = w_P * self.moments_P
        j = ell[0] if ell is not None else np.zeros(t.shape)
        theta, psi = self._theta_psi(H_P, j, reduced)
        if self.kind == "steady":
            phi = self._rate * t
        else:
            phi = self.H / self._Jo * t
            if self._coef != 0.0:
                if self.m1 > 0.0:
                    jj, r, sn, cn, dn = ell
                    ph = 2.0 * jj * self._pihat_K + K.pihat(sn, cn, dn, self._n)
                else:
                    ph = K.pihat_separatrix(self._p * t + self._u0, self._n)
                phi = phi + self._coef * (ph - self._pihat_u0)
        return w_P, phi, theta, psi

    # ------------------------------------------------------------------ public evaluation
    def _params(self):
        """Parameter vector of :func:`polhode.core.free.assemble` (its ``P_*`` layout)."""
        par = np.zeros(K.N_PARAMS)
        par[K.P_A], par[K.P_B], par[K.P_D] = self._a, self._b, self._d
        par[K.P_IO], par[K.P_IM] = self._io, self._im
        par[K.P_J0:K.P_J2 + 1] = self.moments_P
        par[K.P_H], par[K.P_RATE], par[K.P_COEF] = self.H, self.H / self._Jo, self._coef
        par[K.P_PIK], par[K.P_PIU0] = self._pihat_K, self._pihat_u0
        par[K.P_SHIFT] = self._psi_shift
        par[K.P_SEPARATRIX] = 1.0 if self.m1 <= 0.0 else 0.0
        return par

    def _evaluate(self, t, want_q):
        """``(omega_B, q_NB)`` at ``t`` (any shape): scipy's special functions on the reduced
        argument, then one compiled pass (:func:`polhode.core.free.assemble`)."""
        t = C.times(t)
        tf = np.ascontiguousarray(t.ravel())
        if self.kind in ("rest", "steady"):
            w = np.empty(tf.shape + (3,))
            w[...] = self.omega0
            q = self._steady_attitude(tf) if want_q else None
        else:
            u = self._p * tf + self._u0
            j, r = K.reduce_half_period(u, self._K)
            sn, cn, dn = K.sncndn(r, self.m, self.m1)
            ph = sn
            if want_q and self._coef != 0.0:
                ph = (K.pihat(sn, cn, dn, self._n) if self.m1 > 0.0
                      else K.pihat_separatrix(u, self._n))
            w = np.empty(tf.shape + (3,))
            q = np.empty(tf.shape + (4,) if want_q else (0, 4))
            K.assemble(tf, np.ascontiguousarray(j), sn, cn, dn, np.ascontiguousarray(ph),
                       self._par, self.C_BP, self._M, w, q, want_q)
        w = w.reshape(t.shape + (3,))
        if not want_q:
            return w, None
        assert q is not None                            # computed when wanted
        return w, q.reshape(t.shape + (4,))

    def _steady_attitude(self, t):
        if self.kind == "rest":
            out = np.empty(t.shape + (4,))
            out[...] = self.q0
            return out
        _, phi, theta, psi = self._angles(t, reduced=True)
        return K.quat_313(phi, theta, psi) @ self._M.T

    def omega(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Body rates ``omega_BN_B(t)`` in the user's body frame B, rad/s.

        Parameters
        ----------
        t : array_like
            Times (s), any shape, any sign; each costs O(1).

        Returns
        -------
        ndarray, shape ``t.shape + (3,)``
        """
        return self._evaluate(t, False)[0]

    def angles(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """3-1-3 angles ``(phi, theta, psi)`` (rad) of the frame P relative to L, shape
        ``t.shape + (3,)``: precession ``phi`` (phi(0) = 0), nutation ``theta`` in [0, pi] and
        spin ``psi``, both ``phi`` and ``psi`` continuous (not wrapped). ``C_PL = R3(psi)
        R1(theta) R3(phi)``; at rest all are zero (L = P)."""
        t = C.times(t)
        _, phi, theta, psi = self._angles(t)
        return np.stack(np.broadcast_arrays(phi, theta, psi), axis=-1)

    def attitude(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Attitude quaternion ``q_NB(t)`` (scalar first) in the user's frames, shape
        ``t.shape + (4,)``, continuous in t (no sign jumps): ``q_NB = q_NL ⊗ q_LP ⊗ q_PB``."""
        return self._evaluate(t, True)[1]

    def state(self, t: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``(q_NB, omega_BN_B)`` at ``t`` in one pass: shapes ``t.shape + (4,)``, ``+ (3,)``."""
        w, q = self._evaluate(t, True)
        return q, w

    # ------------------------------------------------------------------ reports
    def _rows(self):
        rows = [("motion", self.kind + (f" ({self.axis} axis)" if self.axis else "")),
                ("body", self.body),
                ("principal moments in P", ", ".join(C.fmt(x) for x in self.moments_P) + " kg m^2"),
                ("kinetic energy T", C.fmt(self.T, "J")),
                ("angular momentum H", C.fmt(self.H, "N m s")),
                ("I* = H^2/2T", C.fmt(self.I_star, "kg m^2")),
                ("elliptic parameter m", C.fmt(self.m)),
                ("complement 1 - m", C.fmt(self.m1)),
                ("period of the rates", C.fmt(self.period, "s"))]
        return rows

    def __repr__(self) -> str:
        return C.text("ExactMotion (torque-free rigid body, closed form)", self._rows())

    def _repr_markdown_(self):
        return C.markdown("Torque-free motion, closed form", self._rows())


def _rotate(q, v):
    """``R(q) v`` for one unit quaternion (scalar first)."""
    qv = np.concatenate([[0.0], v])
    return K.quat_mul(K.quat_mul(q, qv), K.quat_conj(q))[1:]


def exact(inertia: npt.ArrayLike | Spacecraft, omega0: npt.ArrayLike, *,
          q0: npt.ArrayLike = (1.0, 0.0, 0.0, 0.0), **unsupported: object) -> ExactMotion:
    """Closed-form torque-free motion of a rigid body (slides 11, 19-24).

    Parameters
    ----------
    inertia : (3,) or (3, 3) array_like, or a rigid :class:`polhode.Spacecraft`
        Principal moments or full inertia tensor in the body frame B, kg m^2. A full tensor is
        diagonalised with :func:`numpy.linalg.eigh`; the solution is built in a right-handed
        principal frame and returned in B.
    omega0 : (3,) array_like
        Initial body rate omega_BN_B in B, rad/s (any signs; zero gives the state of rest).
    q0 : (4,) array_like
        Initial attitude q_NB, scalar first (default identity).
    **unsupported
        Any of ``torques=``, ``wheels=``, ``damper=``... is refused with a ValueError: the closed
        form holds for the torque-free rigid body only.

    Returns
    -------
    ExactMotion
        With ``.omega(t)`` (rad/s, ``t.shape + (3,)``), ``.attitude(t)`` (q_NB,
        ``t.shape + (4,)``), ``.angles(t)``, ``.period``, ``.kind``, ``.axis``.

    Notes
    -----
    The rates are Jacobi elliptic functions of ``u = p t + u0``; near the separatrix
    (``m -> 1``) they are evaluated through the descending Landen transformation on the exact
    complement ``1 - m`` (:func:`polhode.core.free.sncndn`), on the separatrix itself by
    ``tanh``/``sech``. The precession angle uses Carlson's ``R_J`` and grows by a constant per
    half period, so any ``t`` costs the same and keeps the accuracy float64 gives ``t``.

    Examples
    --------
    >>> import numpy as np
    >>> sol = exact([10.0, 20.0, 30.0], [0.1, 0.0, 1.0])
    >>> sol.kind, sol.axis
    ('circulation', 'major')
    >>> w = sol.omega([0.0, sol.period])
    >>> bool(np.allclose(w[0], w[1], rtol=0, atol=1e-12))
    True
    """
    I_B = C.rigid_inertia(inertia, "exact", unsupported)
    w0 = V.vector3(omega0, "omega0")
    q = V.quaternion(q0, "q0")
    return ExactMotion(I_B, w0, q)
