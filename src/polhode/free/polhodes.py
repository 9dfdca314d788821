"""Energy and momentum ellipsoids, polhodes, separatrices, flips and the herpolhode (slides 20-24).

In body-rate space the two conservation laws of the torque-free body (slides 19-20) are
ellipsoids sharing the principal axes:

* energy ellipsoid ``sum J_i w_i^2 = 2T``, semi-axes ``sqrt(2T / J_i)``;
* momentum ellipsoid ``sum J_i^2 w_i^2 = H^2``, semi-axes ``H / J_i``.

``w`` lies on both, on a *polhode*. Subtracting them (slide 24) gives
``sum J_i (J_i - I*) w_i^2 = 0`` with ``I* = H^2 / 2T``, so ``J_min <= I* <= J_max``. With ``c``
the axis the polhode circulates about (major if ``I* > J_mid``, minor if ``I* < J_mid``), ``o``
the other extreme axis and ``m`` the intermediate one, the polhode in closed form is, for the
amplitude ``phi`` in [0, 2 pi) (``phi = am(u)`` of :mod:`polhode.free.elliptic`),

    w_o = a cos(phi),  w_m = b sin(phi),  w_c = +-d sqrt(1 - k^2 sin^2(phi)),
    a^2 = H^2 (J_c - I*) / (I* J_o (J_c - J_o)),   b^2 = H^2 (J_c - I*) / (I* J_m (J_c - J_m)),
    d^2 = H^2 (I* - J_o) / (I* J_c (J_c - J_o)),
    k^2 = (J_m - J_o)(J_c - I*) / ((J_c - J_m)(I* - J_o)).

Special cases (slides 21-22): ``I* = J_max`` or ``J_min``: the ellipsoids touch at the two
points ``+-(H/J) e`` of that axis; ``I* = J_mid``: they touch at ``+-(H/J_mid) e_mid`` and
intersect along the separatrices, two ellipses in the planes
``w_c = +-kappa w_o``, ``kappa^2 = J_o (J_m - J_o) / (J_c (J_c - J_m))``.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from .. import _validate as V
from . import _common as C
from .elliptic import ExactMotion, classify, exact

if TYPE_CHECKING:
    from ..spacecraft import Spacecraft
    from .axisymmetric_body import AxisymmetricMotion

__all__ = ["i_star", "ellipsoid_semi_axes", "polhode", "Polhode", "polhode_family",
           "PolhodeFamily", "separatrices", "flip_time", "herpolhode"]


def _inputs(inertia, omega0, func):
    I_B = C.rigid_inertia(inertia, func)
    w_B = V.vector3(omega0, "omega0")
    J, C_BP = C.principal_axes(I_B)
    return I_B, w_B, J, C_BP, C_BP.T @ w_B


def _invariants(J, w):
    T = 0.5 * math.fsum(J * w * w)
    H = math.sqrt(math.fsum((J * w) ** 2))
    return T, H


def i_star(inertia: npt.ArrayLike | Spacecraft, omega0: npt.ArrayLike) -> float:
    """``I* = H^2 / (2T)`` (kg m^2), slide 24; it lies in ``[J_min, J_max]``.

    >>> i_star([10.0, 20.0, 30.0], [0.0, 0.0, 1.0])
    30.0
    """
    _, w_B, J, _, w = _inputs(inertia, omega0, "i_star")
    if not np.any(w):
        raise ValueError("omega0: I* = H^2/2T is undefined at rest (omega0 = 0)")
    T, H = _invariants(J, w)
    return H * H / (2.0 * T)


def ellipsoid_semi_axes(inertia: npt.ArrayLike | Spacecraft, omega0: npt.ArrayLike
                        ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Semi-axes (rad/s) of the energy and momentum ellipsoids in body-rate space (slide 20).

    Returns ``(energy, momentum)``, each (3,), along the principal axes in the order of
    ``polhode(...).moments`` (the given order for a diagonal inertia): ``sqrt(2T/J_i)`` and
    ``H/J_i``.

    >>> e, h = ellipsoid_semi_axes([2.0, 4.0, 5.0], [1.0, 0.0, 0.0])
    >>> e.round(6).tolist(), h.tolist()
    ([1.0, 0.707107, 0.632456], [1.0, 0.5, 0.4])
    """
    _, _, J, _, w = _inputs(inertia, omega0, "ellipsoid_semi_axes")
    T, H = _invariants(J, w)
    return np.sqrt(2.0 * T / J), H / J


def _roles(J, c):
    """Indices ``(o, m)`` of the other extreme and intermediate axes, given the axis ``c``."""
    others = [i for i in range(3) if i != c]
    if J[others[0]] == J[others[1]]:
        return others[0], others[1]
    mid = others[0] if abs(J[others[0]] - J[c]) < abs(J[others[1]] - J[c]) else others[1]
    return (others[1] if mid == others[0] else others[0]), mid


def _curve(J, c, H, Is, phi, sign_c):
    """Closed-form polhode (module docstring) in principal axes, shape ``phi.shape + (3,)``."""
    o, m = _roles(J, c)
    Jc, Jo, Jm = J[c], J[o], J[m]
    a = H * math.sqrt(max((Jc - Is) / (Is * Jo * (Jc - Jo)), 0.0))
    b = H * math.sqrt(max((Jc - Is) / (Is * Jm * (Jc - Jm)), 0.0)) if Jc != Jm else 0.0
    d = H * math.sqrt(max((Is - Jo) / (Is * Jc * (Jc - Jo)), 0.0))
    k2 = (Jm - Jo) * (Jc - Is) / ((Jc - Jm) * (Is - Jo)) if Jm != Jo else 0.0
    s = np.sin(phi)
    out = np.empty(np.shape(phi) + (3,))
    out[..., o] = a * np.cos(phi)
    out[..., m] = b * s
    out[..., c] = sign_c * d * np.sqrt(np.maximum(1.0 - k2 * s * s, 0.0))
    return out, (a, b, d, k2)


class Polhode:
    """The polhode through a body rate: see :func:`polhode`.

    Attributes (SI units)
    ---------------------
    moments : (3,) principal moments (kg m^2) in the order of the principal frame P
        (principal axis k nearest body axis k, docs/conventions.md).
    C_BP : (3, 3) columns = principal axes in B.
    omega0 : (3,) the body rate (rad/s, B) the polhode passes through.
    T, H, I_star : energy (J), |H| (N m s), H^2/2T (kg m^2).
    kind : ``"circulation"``, ``"separatrix"``, ``"steady"`` (the polhode is one point) or
        ``"rest"``.   axis : the axis it circulates about (``"major"``, ``"minor"``,
        ``"symmetry"``), or the axis of a steady spin.
    energy_semi_axes, momentum_semi_axes : (3,) rad/s, slide 20.
    a, b, d, k2 : closed-form amplitudes (rad/s) and ``k^2`` (module docstring).
    """

    def __init__(self, I_B: npt.NDArray[np.float64], w_B: npt.NDArray[np.float64],
                 J: npt.NDArray[np.float64], C_BP: npt.NDArray[np.float64],
                 w: npt.NDArray[np.float64]) -> None:
        self.inertia, self.omega0, self.moments, self.C_BP = I_B, w_B, J, C_BP
        self._w = w
        self.kind, self.axis, self._c = classify(J, w)
        self.T, self.H = _invariants(J, w)
        self.I_star = self.H * self.H / (2.0 * self.T) if self.T > 0 else math.nan   # as i_star
        self.energy_semi_axes = np.sqrt(2.0 * self.T / J)
        self.momentum_semi_axes = self.H / J
        self.a = self.b = self.d = self.k2 = math.nan
        if self.kind == "circulation":
            sign = 1.0 if w[self._c] > 0 else -1.0
            _, (self.a, self.b, self.d, self.k2) = _curve(J, self._c, self.H, self.I_star,
                                                          np.zeros(1), sign)

    def points(self, n: int = 256, *,
               spacing: Literal["angle", "time"] = "angle") -> npt.NDArray[np.float64]:
        """``n`` body rates (rad/s, B frame) along the polhode, shape (n, 3).

        ``spacing="angle"``: uniform in the amplitude ``phi`` of the closed form (a closed curve;
        for a separatrix, the ellipse through ``omega0``); ``"time"``: the motion itself over
        one period of the rates (:func:`polhode.free.exact`; circulation only). A steady spin or
        rest is a single point: shape (1, 3).
        """
        V.choice(spacing, "spacing", ("angle", "time"))
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ValueError(f"n: expected an integer >= 2, got {n!r}")
        if self.kind in ("rest", "steady"):
            return self.omega0[None, :].copy()
        if spacing == "time":
            if self.kind != "circulation":
                raise ValueError("spacing: 'time' needs a periodic motion; a separatrix takes "
                                 "infinite time to reach the intermediate axis (use 'angle')")
            sol = exact(self.inertia, self.omega0)
            return sol.omega(np.arange(n) * (sol.period / n))
        phi = np.arange(n) * (2.0 * math.pi / n)
        if self.kind == "separatrix":
            c = self._c
            o, m = _roles(self.moments, c)
            s = 1.0 if self._w[c] * self._w[o] > 0 else -1.0
            w_P = _separatrix_ellipse(self.moments, c, o, m, self.H, phi, s)
        else:
            sign = 1.0 if self._w[self._c] > 0 else -1.0
            w_P, _ = _curve(self.moments, self._c, self.H, self.I_star, phi, sign)
        return w_P @ self.C_BP.T

    def residuals(self, omega_B: npt.ArrayLike
                  ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Relative residuals ``(w.I.w / 2T - 1, |I w|^2 / H^2 - 1)`` of body rates (n, 3) on
        the two ellipsoids, computed with the full tensor in B (independent of the closed
        form)."""
        w = V.finite_array(omega_B, "omega_B")
        Iw = w @ self.inertia.T
        return (np.einsum("...i,...i->...", w, Iw) / (2.0 * self.T) - 1.0,
                np.einsum("...i,...i->...", Iw, Iw) / self.H ** 2 - 1.0)

    def _rows(self):
        rows = [("polhode", self.kind + (f" ({self.axis} axis)" if self.axis else "")),
                ("principal moments", ", ".join(C.fmt(x) for x in self.moments) + " kg m^2"),
                ("I* = H^2/2T", C.fmt(self.I_star, "kg m^2")),
                ("energy-ellipsoid semi-axes",
                 ", ".join(C.fmt(x) for x in self.energy_semi_axes) + " rad/s"),
                ("momentum-ellipsoid semi-axes",
                 ", ".join(C.fmt(x) for x in self.momentum_semi_axes) + " rad/s")]
        if self.kind == "circulation":
            rows.append(("k^2", C.fmt(self.k2)))
        return rows

    def __repr__(self) -> str:
        return C.text("Polhode", self._rows())

    def _repr_markdown_(self):
        return C.markdown("Polhode", self._rows())


def polhode(inertia: npt.ArrayLike | Spacecraft, omega0: npt.ArrayLike) -> Polhode:
    """The polhode through the body rate ``omega0`` (rad/s, B): a :class:`Polhode`.

    Examples
    --------
    >>> p = polhode([10.0, 20.0, 30.0], [0.1, 0.0, 1.0])
    >>> p.kind, p.axis
    ('circulation', 'major')
    >>> e, h = p.residuals(p.points(64))
    >>> bool(abs(e).max() < 1e-14 and abs(h).max() < 1e-14)
    True
    """
    return Polhode(*_inputs(inertia, omega0, "polhode"))


def _separatrix_ellipse(J, c, o, m, H, phi, s):
    """The separatrix ellipse in the plane ``w_c = s kappa w_o``, shape ``phi.shape + (3,)``."""
    kappa = math.sqrt(J[o] * (J[m] - J[o]) / (J[c] * (J[c] - J[m])))
    A = H / math.hypot(J[o], J[c] * kappa)
    out = np.empty(np.shape(phi) + (3,))
    out[..., o] = A * np.cos(phi)
    out[..., m] = (H / J[m]) * np.sin(phi)
    out[..., c] = s * kappa * out[..., o]
    return out


def separatrices(inertia: npt.ArrayLike | Spacecraft, H: float = 1.0,
                 n: int = 200) -> npt.NDArray[np.float64]:
    """The two separatrix ellipses for momentum ``H`` (N m s), principal axes in B: (2, n, 3).

    Both pass through ``+-(H/J_mid) e_mid``; they exist for an asymmetric body only.
    """
    I_B = C.rigid_inertia(inertia, "separatrices")
    H = V.scalar(H, "H", positive=True)
    J, C_BP = C.principal_axes(I_B)
    order = np.argsort(J, kind="stable")
    o, m, c = (int(i) for i in order)
    if not J[o] < J[m] < J[c]:
        raise ValueError(f"inertia: principal moments {J.tolist()} kg m^2 have two equal; an "
                         "axisymmetric body has no separatrix")
    phi = np.linspace(0.0, 2.0 * math.pi, n)
    return np.stack([_separatrix_ellipse(J, c, o, m, H, phi, s) @ C_BP.T for s in (1.0, -1.0)])


class PolhodeFamily:
    """Polhodes on the momentum ellipsoid of fixed ``H`` (slide 25): see :func:`polhode_family`.

    Attributes
    ----------
    moments : (3,) principal moments (kg m^2), principal frame P; ``C_BP`` (3, 3).
    H : float, N m s.   momentum_semi_axes : (3,) ``H / J_i`` (rad/s).
    curves : list of (n, 3) closed polhodes (rad/s, B frame), ``I_stars`` and ``axes``
        (``"major"``/``"minor"``) alongside, each I* for both senses of rotation.
    separatrices : (2, n, 3) the two separatrix ellipses (empty for axisymmetric bodies).
    points : (6, 3) the permanent rotations ``+-(H/J_i) e_i``, where the intersection reduces
        to points; ``point_axes`` names each (``"major"``, ``"intermediate"``, ``"minor"``).
    """

    def __init__(self, J: npt.NDArray[np.float64], C_BP: npt.NDArray[np.float64], H: float,
                 curves: list[npt.NDArray[np.float64]], I_stars: list[float], axes: list[str],
                 seps: npt.NDArray[np.float64], points: npt.NDArray[np.float64],
                 point_axes: list[str]) -> None:
        self.moments, self.C_BP, self.H = J, C_BP, H
        self.momentum_semi_axes = H / J
        self.curves, self.I_stars, self.axes = curves, I_stars, axes
        self.separatrices, self.points, self.point_axes = seps, points, point_axes

    def __repr__(self) -> str:
        return (f"PolhodeFamily(H={self.H:g} N m s, {len(self.curves)} polhodes, "
                f"{len(self.separatrices)} separatrices, moments={self.moments.tolist()})")

    def _repr_markdown_(self):
        rows = [("H", C.fmt(self.H, "N m s")),
                ("principal moments", ", ".join(C.fmt(x) for x in self.moments) + " kg m^2"),
                ("polhodes", str(len(self.curves))),
                ("I* values", ", ".join(C.fmt(x) for x in sorted(set(self.I_stars))) + " kg m^2"),
                ("separatrices", str(len(self.separatrices)))]
        return C.markdown("Polhodes for fixed H", rows)


def polhode_family(inertia: npt.ArrayLike | Spacecraft, H: float = 1.0, *, n_curves: int = 4,
                   n_points: int = 200) -> PolhodeFamily:
    """Polhodes for fixed ``H`` and varying energy, with the separatrices (slides 22-25).

    ``n_curves`` values of ``I*`` evenly spaced strictly inside ``(J_mid, J_max)`` (circulation
    about the major axis) and as many inside ``(J_min, J_mid)`` (minor axis), each drawn for
    both senses of rotation; plus the separatrices (``I* = J_mid``) and the six permanent
    rotations. Rates in rad/s, B components.

    >>> fam = polhode_family([1.0, 2.0, 3.0], H=1.0, n_curves=2, n_points=50)
    >>> len(fam.curves), fam.separatrices.shape, fam.points.shape
    (8, (2, 50, 3), (6, 3))
    """
    I_B = C.rigid_inertia(inertia, "polhode_family")
    H = V.scalar(H, "H", positive=True)
    for name, val in (("n_curves", n_curves), ("n_points", n_points)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or val < 1:
            raise ValueError(f"{name}: expected a positive integer, got {val!r}")
    if n_points < 2:
        raise ValueError(f"n_points: expected an integer >= 2, got {n_points!r}")
    J, C_BP = C.principal_axes(I_B)
    order = np.argsort(J, kind="stable")
    lo, mid, hi = (int(i) for i in order)
    phi = np.linspace(0.0, 2.0 * math.pi, n_points)
    curves, I_stars, axes = [], [], []
    families = []
    if J[mid] < J[hi]:
        families.append(("major", hi, J[mid], J[hi]))
    if J[lo] < J[mid]:
        families.append(("minor", lo, J[lo], J[mid]))
    if J[lo] == J[mid] == J[hi]:
        families = []
    for label, c, lo_I, hi_I in families:
        for k in range(1, n_curves + 1):
            Is = lo_I + (hi_I - lo_I) * k / (n_curves + 1)
            for sign in (1.0, -1.0):
                w_P, _ = _curve(J, c, H, Is, phi, sign)
                curves.append(w_P @ C_BP.T)
                I_stars.append(Is)
                axes.append(label)
    if J[lo] < J[mid] < J[hi]:
        seps = np.stack([_separatrix_ellipse(J, hi, lo, mid, H, phi, s) @ C_BP.T
                         for s in (1.0, -1.0)])
    else:
        seps = np.empty((0, n_points, 3))
    names = {lo: "minor", mid: "intermediate", hi: "major"}
    points, point_axes = [], []
    for i in (hi, mid, lo):
        for s in (1.0, -1.0):
            points.append(s * (H / J[i]) * C_BP[:, i])
            point_axes.append(names[i])
    return PolhodeFamily(J, C_BP, H, curves, I_stars, axes, seps, np.array(points), point_axes)


def flip_time(inertia: npt.ArrayLike | Spacecraft, omega0: npt.ArrayLike) -> float:
    """Time (s) between successive flips of the intermediate-axis rate (Dzhanibekov effect).

    For a circulating motion the intermediate-axis rate ``w_m = b sn(u)`` changes sign every
    half period of the rates: the time between flips is ``2K(m) / |p|``
    (:mod:`polhode.free.elliptic`). Close to the intermediate axis (``1 - m -> 0``)
    ``K ~ ln(4 / sqrt(1 - m))`` and ``|p| -> sigma``, the growth rate of slide 18 with
    ``n = w_m``: ``T_flip ~ (2 / sigma) ln(4 / sqrt(1 - m))``, a logarithmic growth as the spin
    approaches the axis. ``inf`` for a separatrix or a steady spin (which never flip).

    >>> t = flip_time([1.0, 2.0, 3.0], [1e-3, 1.0, 1e-3])
    >>> round(t, 3)
    27.531
    """
    I_B = C.rigid_inertia(inertia, "flip_time")
    w = V.vector3(omega0, "omega0")
    sol = exact(I_B, w)
    if sol.kind != "circulation":
        return math.inf
    return 0.5 * sol.period


def herpolhode(motion: ExactMotion | AxisymmetricMotion,
               t: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The herpolhode: body rate in the invariable frame L (Poinsot), shape ``t.shape + (3,)``.

    ``w_L = C_LB w_B`` (rad/s). Its third component is ``2T/H`` at all times (the invariable
    plane at that distance from the origin); the first two trace the herpolhode.

    Parameters
    ----------
    motion : ExactMotion or AxisymmetricMotion
    t : array_like
        Times (s).
    """
    from ..core import free as K
    from .axisymmetric_body import AxisymmetricMotion

    if not isinstance(motion, (ExactMotion, AxisymmetricMotion)):
        raise ValueError(f"motion: expected the result of polhode.free.exact or axisymmetric, "
                         f"got {type(motion).__name__}")
    q_NB, w_B = motion.state(t)
    q_LB = K.quat_mul(K.quat_conj(motion.q_NL), q_NB)
    wq = np.concatenate([np.zeros(w_B.shape[:-1] + (1,)), w_B], axis=-1)
    return K.quat_mul(K.quat_mul(q_LB, wq), K.quat_conj(q_LB))[..., 1:]
