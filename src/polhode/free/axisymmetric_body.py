"""Torque-free motion of an axisymmetric rigid body, the lecture's closed forms (slides 12-18).

With the symmetry axis as principal axis 3 (``I1 = I2 = I``, ``I3 != I``), Euler's equations
(slide 12) give ``w3 = n`` constant and, with the *relative rate* ``lambda = (I - I3) n / I``,

    w1(t) = w1(0) cos(lambda t) + w2(0) sin(lambda t),
    w2(t) = w2(0) cos(lambda t) - w1(0) sin(lambda t)                                 (slide 12)

so ``w`` describes the body cone of half-angle ``gamma = atan(w12 / n)`` about the symmetry
axis, ``w12 = sqrt(w1^2 + w2^2)`` (slide 13). The angular momentum ``H = [I w1, I w2, I3 n]`` is
fixed in inertial space; relative to the inertial frame L whose axis 3 is along H, the 3-1-3
angles (slides 14-15) have constant nutation ``theta`` with ``cos(theta) = I3 n / H`` and
``tan(theta) = (I / I3) tan(gamma)``, spin angle ``psi`` with ``sin(psi) = w1 / w12``,
``cos(psi) = w2 / w12``, and rates (re-derived from ``w1 = phi' sin(theta) sin(psi)``,
``w3 = psi' + phi' cos(theta)`` and ``I w1 = H sin(theta) sin(psi)``)

    phi' = H / I = w12 / sin(theta) = I3 n / (I cos(theta)),    psi' = lambda.

The space cone has half-angle ``|theta - gamma|`` (slide 15). A prolate body (``I3 < I``) has
``gamma < theta`` and ``phi'``, ``psi'`` of one sign: prograde precession; an oblate body
(``I3 > I``) has ``gamma > theta`` and opposite signs: retrograde (slide 17). Negative spin
``n < 0`` gives ``theta > pi/2`` with the same formulas. The spherical body (all moments equal)
has ``lambda = 0``: the rates are constant and the body turns about H at ``|w|`` (slide 11).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .. import _validate as V
from ..core import free as K
from . import _common as C

if TYPE_CHECKING:
    from ..spacecraft import Spacecraft

__all__ = ["axisymmetric", "AxisymmetricMotion", "AXISYMMETRY_RTOL"]

#: Default relative tolerance (of the largest moment) within which two principal moments count
#: as equal for :func:`axisymmetric`.
AXISYMMETRY_RTOL = 1e-9


def _symmetry(J, rtol):
    """``(sym, I, I3, spherical)``: index of the symmetry axis, transverse and axial moments."""
    scale = float(np.max(J))
    if float(np.max(J) - np.min(J)) <= rtol * scale:
        return 2, float(np.mean(J)), float(np.mean(J)), True
    best = None
    for sym in range(3):
        i, j = (k for k in range(3) if k != sym)
        gap = abs(J[i] - J[j])
        if gap <= rtol * scale and (best is None or gap < best[0]):
            best = (gap, sym, float(0.5 * (J[i] + J[j])))
    if best is None:
        raise ValueError(
            f"inertia: principal moments {np.asarray(J).tolist()} kg m^2 have no two equal to "
            f"rtol={rtol:g} (relative to the largest): the body is not axisymmetric. Use "
            f"polhode.free.exact(inertia, omega0) for an asymmetric body")
    _, sym, I = best
    return sym, I, float(J[sym]), False


class AxisymmetricMotion:
    """The lecture's closed-form torque-free motion of an axisymmetric body.

    Build it with :func:`axisymmetric`. P is the principal frame with axis 3 along the symmetry
    axis, L the inertial frame with axis 3 along H and ``phi(0) = 0``.

    Attributes (SI units: rad, rad/s, kg m^2, J, N m s)
    -------------------------------------------------
    I, I3 : transverse and axial principal moments.
    symmetry_axis_B : (3,) unit symmetry axis (P axis 3) in B.
    n : spin rate w3 (constant).          lam : relative rate ``lambda = (I - I3) n / I``.
    w12 : transverse rate.                gamma : body-cone half-angle (angle w to axis 3).
    theta : nutation angle (H to axis 3). phi_dot : precession rate ``H / I``.
    psi_dot : relative spin rate (= lam).
    kind : ``"prograde"`` (prolate, ``I3 < I``), ``"retrograde"`` (oblate) or ``"spherical"``.
    body : ``"prolate"``, ``"oblate"`` or ``"spherical"``.
    body_cone_half_angle, space_cone_half_angle : ``gamma`` and ``|theta - gamma|``.
    T, H : kinetic energy and |H|.   H_N : (3,) H in N.   q_NL : attitude of L.
    period : ``2 pi / |lambda|``, the period of the body rates (``inf`` when ``lambda = 0``).
    C_BP : (3, 3) columns = P axes in B.
    """

    def __init__(self, I_B: npt.NDArray[np.float64], omega0: npt.NDArray[np.float64],
                 q0: npt.NDArray[np.float64], rtol: float) -> None:
        J0, C_BP0 = C.principal_axes(I_B)
        sym, I, I3, spherical = _symmetry(J0, rtol)
        _, C_BP = C.cyclic(J0, C_BP0, sym)
        w = C_BP.T @ omega0
        self.inertia, self.omega0, self.q0 = I_B, omega0, q0
        self.I, self.I3, self.C_BP = I, I3, C_BP
        self.symmetry_axis_B = C_BP[:, 2].copy()
        self._w0 = w
        self.n = float(w[2])
        self.lam = (I - I3) * self.n / I
        self.w12 = math.hypot(w[0], w[1])
        self.gamma = math.atan2(self.w12, self.n)
        self.theta = math.atan2(I * self.w12, I3 * self.n)
        self.H = math.hypot(I * self.w12, I3 * self.n)
        self.T = 0.5 * (I * self.w12 ** 2 + I3 * self.n ** 2)
        self.phi_dot = self.H / I
        self.psi_dot = self.lam
        self._psi0 = math.atan2(w[0], w[1])
        if spherical:
            self.kind = self.body = "spherical"
        else:
            self.body = "prolate" if I3 < I else "oblate"
            self.kind = "prograde" if I3 < I else "retrograde"
        self.body_cone_half_angle = self.gamma
        self.space_cone_half_angle = abs(self.theta - self.gamma)
        self.period = 2.0 * math.pi / abs(self.lam) if self.lam != 0.0 else math.inf
        q_BP = C.quat_of_dcm(C_BP)
        q_LP0 = (np.array([1.0, 0.0, 0.0, 0.0]) if self.H == 0.0
                 else K.quat_313(0.0, self.theta, self._psi0))
        self.q_NL = K.quat_mul(K.quat_mul(q0, q_BP), K.quat_conj(q_LP0))
        self._M = K.left_matrix(self.q_NL) @ K.right_matrix(K.quat_conj(q_BP))
        R_NL = K.quat_mul(K.quat_mul(self.q_NL, [0.0, 0.0, 0.0, 1.0]), K.quat_conj(self.q_NL))
        self.H_N = self.H * R_NL[1:]

    # ------------------------------------------------------------------ closed forms
    def _omega_P(self, t):
        c, s = np.cos(self.lam * t), np.sin(self.lam * t)
        w1, w2, _ = self._w0
        out = np.empty(t.shape + (3,))
        out[..., 0] = w1 * c + w2 * s
        out[..., 1] = w2 * c - w1 * s
        out[..., 2] = self.n
        return out

    def omega(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Body rates ``omega_BN_B(t)`` (rad/s) in the user's frame B, ``t.shape + (3,)``
        (slide 12)."""
        t = C.times(t)
        return self._omega_P(t) @ self.C_BP.T

    def angles(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """3-1-3 angles ``(phi, theta, psi)`` (rad) of P relative to L, ``t.shape + (3,)``:
        ``phi = phi_dot t``, ``theta`` constant, ``psi = psi(0) + lambda t`` (slides 14-15);
        zero at rest."""
        t = C.times(t)
        if self.H == 0.0:
            return np.zeros(t.shape + (3,))
        phi = self.phi_dot * t
        return np.stack(np.broadcast_arrays(phi, self.theta, self._psi0 + self.lam * t), axis=-1)

    def attitude(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Attitude ``q_NB(t)`` (scalar first), ``t.shape + (4,)``, from any initial ``q0``:
        ``q_NB = q_NL ⊗ q_313(phi, theta, psi) ⊗ q_PB``, continuous in t."""
        a = self.angles(t)
        return K.quat_313(a[..., 0], a[..., 1], a[..., 2]) @ self._M.T

    def state(self, t: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``(q_NB, omega_BN_B)`` at ``t``."""
        return self.attitude(t), self.omega(t)

    # ------------------------------------------------------------------ reports
    def _rows(self):
        deg = 180.0 / math.pi
        return [("precession", self.kind), ("body", self.body),
                ("moments I, I3", f"{C.fmt(self.I)}, {C.fmt(self.I3)} kg m^2"),
                ("spin rate n", C.fmt(self.n, "rad/s")),
                ("relative rate lambda", C.fmt(self.lam, "rad/s")),
                ("transverse rate w12", C.fmt(self.w12, "rad/s")),
                ("body-cone half-angle gamma", C.fmt(self.gamma * deg, "deg")),
                ("nutation angle theta", C.fmt(self.theta * deg, "deg")),
                ("space-cone half-angle", C.fmt(self.space_cone_half_angle * deg, "deg")),
                ("precession rate phi_dot", C.fmt(self.phi_dot, "rad/s")),
                ("relative spin rate psi_dot", C.fmt(self.psi_dot, "rad/s")),
                ("angular momentum H", C.fmt(self.H, "N m s")), ("T", C.fmt(self.T, "J"))]

    def __repr__(self) -> str:
        return C.text("AxisymmetricMotion (torque-free, closed form)", self._rows())

    def _repr_markdown_(self):
        return C.markdown("Axisymmetric torque-free motion", self._rows())


def axisymmetric(inertia: npt.ArrayLike | Spacecraft, omega0: npt.ArrayLike, *,
                 q0: npt.ArrayLike = (1.0, 0.0, 0.0, 0.0), rtol: float = AXISYMMETRY_RTOL,
                 **unsupported: object) -> AxisymmetricMotion:
    """Closed-form torque-free motion of an axisymmetric body (slides 12-18).

    Parameters
    ----------
    inertia : (3,) or (3, 3) array_like, or a rigid :class:`polhode.Spacecraft`
        Principal moments or inertia tensor in B, kg m^2, with two principal moments equal to
        ``rtol`` (relative to the largest). The symmetry axis is the third, distinct one, along
        any body axis (or any direction, for a full tensor); all three equal is the spherical
        body, whose "symmetry axis" is taken as B axis 3.
    omega0 : (3,) array_like
        Initial omega_BN_B (rad/s).
    q0 : (4,) array_like
        Initial attitude q_NB (scalar first).
    rtol : float
        Relative tolerance for equal moments (default 1e-9). Within it, the two moments are
        replaced by their mean: the rates then drift from the true ones by about
        ``rtol * |w| * t``.

    Returns
    -------
    AxisymmetricMotion

    Raises
    ------
    ValueError
        If no two moments agree to ``rtol`` (use :func:`polhode.free.exact`), or for torques,
        wheels or dampers.

    Examples
    --------
    >>> import math
    >>> m = axisymmetric([20.0, 20.0, 10.0], [0.1, 0.0, 1.0])   # prolate, spin about axis 3
    >>> m.kind, round(m.lam, 6), round(m.phi_dot, 6)
    ('prograde', 0.5, 0.509902)
    >>> round(math.tan(m.theta) / math.tan(m.gamma), 12)         # tan(theta) = I/I3 tan(gamma)
    2.0
    """
    I_B = C.rigid_inertia(inertia, "axisymmetric", unsupported)
    w0 = V.vector3(omega0, "omega0")
    q = V.quaternion(q0, "q0")
    rtol = V.scalar(rtol, "rtol", nonnegative=True)
    if rtol >= 1.0:
        raise ValueError(f"rtol: must be < 1, got {rtol!r}")
    return AxisymmetricMotion(I_B, w0, q, rtol)
