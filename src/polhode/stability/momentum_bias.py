"""Momentum-bias satellites: gravity-gradient stability with a constant-speed pitch wheel (the
"gyrostat in orbit": Hughes, *Spacecraft Attitude Dynamics*, 1986, ch. 9; Wie, *Space Vehicle
Dynamics and Control*, 2008, 7.3).

**The model.** Principal axes along the orbit frame (a1 along the motion, a2 minus the orbit
normal, a3 nadir: slides 47-48), on a circular orbit of mean motion n. A wheel at constant speed
relative to the body carries the momentum ``h`` (N m s) along body axis 2, so that
``H = I w + h b2`` with ``I`` the whole vehicle's inertia. Positive ``h`` points along a2 (against
the orbit normal). The usual bias is ``h < 0``, along the orbit normal, the same sense as the
body's orbital rate ``-n a2``. The attitude at rest in the orbit frame is an equilibrium for any
``h``.

**Linearised equations** (roll phi about a1, pitch theta about a2, yaw psi about a3; derived as
in slides 55-57 with ``w = [phi' - n psi, theta' - n, psi' + n phi]`` and the gravity-gradient
torque ``3 n^2 c x (I c)``)::

    I1 phi'' + (n (I2 - I3 - I1) - h) psi' + (4 n^2 (I2 - I3) - n h) phi = 0
    I3 psi'' + (n (I1 + I3 - I2) + h) phi' + (n^2 (I2 - I1) - n h) psi = 0
    I2 theta'' + 3 n^2 (I1 - I3) theta = 0                  (the wheel leaves the pitch alone)

With ``k1 = (I2 - I3)/I1``, ``k3 = (I2 - I1)/I3`` (the lecture's), ``a = h/(n I1)``,
``b = h/(n I3)`` and ``x = s^2 / n^2``, the roll-yaw characteristic polynomial is

    x^2 + B x + C = 0,   B = 1 + 3 k1 + k1 k3 - a k3 - b k1 + a b,   C = (4 k1 - a)(k3 - b),

which is slide 57's at h = 0. Roll and yaw are (linearly, marginally) stable iff both roots x are
real and negative: ``B > 0``, ``C > 0`` and ``B^2 - 4 C > 0``. The pitch is stable iff I1 > I3.
A large bias of either sign stabilises roll and yaw (``B ~ C ~ a b > 0``), which is the
gyroscopic stiffness of a momentum wheel. Between the gravity-gradient regions and that limit,
the conditions fail on bands of h, whose ends are the real roots of ``C(h)``, ``B(h)`` and
``B^2 - 4C`` (polynomials in h; :func:`minimum_bias`).

Every verdict here is checked against :func:`polhode.stability.linearize` of the full model (a
spacecraft with a ``Wheel(law="constant_speed")`` and the gravity gradient):
``tests/test_momentum_bias.py`` compares the eigenvalues to 1e-9 on random bodies.
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _validate
from ..constants import R_EARTH
from . import _common as C
from .gravity_gradient_regions import MU_EARTH, _mean_motion, _proper_signed_permutations

#: A condition within this of 0 (relative to its terms' size) is marginal.
TOL = 1e-12


def _coefficients(k1, k3, a, b):
    B = 1.0 + 3.0 * k1 + k1 * k3 - a * k3 - b * k1 + a * b
    Cc = (4.0 * k1 - a) * (k3 - b)
    return B, Cc


def momentum_bias_stable(k1: npt.ArrayLike, k3: npt.ArrayLike,
                         bias: float) -> npt.NDArray[np.bool_]:
    """The stability region in the (k1, k3) plane for the bias ``bias = h / (n I2)``
    (vectorised): the pitch (k1 > k3) and the three roll-yaw conditions. ``a = bias I2/I1`` and
    ``b = bias I2/I3`` follow from ``I1/I2 = (1 - k3)/(1 - k1 k3)``,
    ``I3/I2 = (1 - k1)/(1 - k1 k3)``, for admissible moments (``k1, k3`` in (-1, 1)).
    At ``bias = 0`` it is the lecture's Fig. 6.9 (Lagrange and DeBra-Delp regions)."""
    k1 = np.asarray(k1, dtype=float)
    k3 = np.asarray(k3, dtype=float)
    beta = float(bias)
    d = 1.0 - k1 * k3
    with np.errstate(divide="ignore", invalid="ignore"):
        a = beta * d / (1.0 - k3)
        b = beta * d / (1.0 - k1)
    B, Cc = _coefficients(k1, k3, a, b)
    return (k1 > k3) & (B > 0) & (Cc > 0) & (B * B - 4.0 * Cc > 0)


@dataclass(frozen=True, repr=False)
class MomentumBiasResult(C.Report):
    """Result of :func:`momentum_bias` (SI units).

    Attributes
    ----------
    moments : tuple
        ``(I1, I2, I3)`` about a1, a2, a3, kg m^2 (the whole vehicle).
    h : float
        Wheel momentum along a2, N m s (negative: along the orbit normal).
    mean_motion : float
        n, rad/s.
    bias : float
        ``h / (n I2)``.
    k1, k3 : float
        The lecture's inertia ratios.
    B, C, discriminant : float
        Coefficients of ``x^2 + B x + C`` and ``B^2 - 4 C``.
    roll_yaw_roots : tuple of complex
        The four roll-yaw eigenvalues, 1/s.
    pitch_frequency : float or None
        ``n sqrt(3 (I1 - I3)/I2)``, rad/s (None when the pitch is unstable).
    conditions : dict
        Name -> bool of the four conditions.
    failed_conditions : tuple of str
    verdict : str
        "marginally stable" (linear: every root on the imaginary axis) or "unstable".
    """

    moments: tuple
    h: float
    mean_motion: float
    bias: float
    k1: float
    k3: float
    B: float
    C: float
    discriminant: float
    roll_yaw_roots: tuple
    pitch_frequency: float | None
    conditions: dict
    failed_conditions: tuple
    verdict: str

    def _rows(self):
        return [("moments (a1 roll, a2 pitch, a3 yaw)",
                 ", ".join(f"{m:.6g}" for m in self.moments) + " kg m²"),
                ("wheel momentum h (along a2)", f"{self.h:.6g} N m s (h / (n I2) = "
                                                f"{self.bias:.6g})"),
                ("k1, k3", f"{self.k1:.6g}, {self.k3:.6g}"),
                ("B, C, B² - 4C (dimensionless: x² + B x + C = 0, x = s²/n²)",
                 f"{self.B:.6g}, {self.C:.6g}, {self.discriminant:.6g}"),
                ("failed conditions", "; ".join(self.failed_conditions) or "none"),
                ("verdict", self.verdict)]

    def to_dict(self) -> dict[str, Any]:
        return {"moments": list(self.moments), "h": self.h, "mean_motion": self.mean_motion,
                "bias": self.bias, "k1": self.k1, "k3": self.k3, "B": self.B, "C": self.C,
                "discriminant": self.discriminant,
                "roll_yaw_roots": [[z.real, z.imag] for z in self.roll_yaw_roots],
                "pitch_frequency": self.pitch_frequency, "conditions": dict(self.conditions),
                "failed_conditions": list(self.failed_conditions), "verdict": self.verdict}


def _analyse(moments, h, n):
    i1, i2, i3 = (float(x) for x in moments)
    k1, k3 = (i2 - i3) / i1, (i2 - i1) / i3
    a, b = h / (n * i1), h / (n * i3)
    B, Cc = _coefficients(k1, k3, a, b)
    disc = B * B - 4.0 * Cc
    xs = [(-B + cmath.sqrt(disc)) / 2.0, (-B - cmath.sqrt(disc)) / 2.0]
    roots = tuple(s for x in xs for s in (n * cmath.sqrt(x), -n * cmath.sqrt(x)))
    scale = 1.0 + abs(a * b) + abs(k1) + abs(k3)
    conditions = {"pitch: I1 > I3": i1 > i3 * (1 + TOL),
                  "roll-yaw: B > 0": B > TOL * scale,
                  "roll-yaw: C > 0": Cc > TOL * scale ** 2,
                  "roll-yaw: B² - 4C > 0": disc > TOL * scale ** 2}
    failed = tuple(k for k, ok in conditions.items() if not ok)
    return MomentumBiasResult(
        (i1, i2, i3), float(h), float(n), float(h / (n * i2)), k1, k3, float(B), float(Cc),
        float(disc), roots, n * math.sqrt(3.0 * (i1 - i3) / i2) if i1 > i3 else None,
        conditions, failed, "unstable" if failed else "marginally stable")


def momentum_bias(inertia: npt.ArrayLike, wheel_momentum: float,
                  orbit_radius: float | None = None, mean_motion: float | None = None,
                  mu: float = MU_EARTH, planet_radius: float = R_EARTH) -> MomentumBiasResult:
    """Linear stability of a momentum-bias satellite in the orbit frame (module docstring).

    Parameters
    ----------
    inertia : array_like, shape (3,) or (3, 3)
        Principal moments ``(I1, I2, I3)`` of the whole vehicle about a1, a2, a3, kg m^2.
    wheel_momentum : float
        ``h``, N m s, along body axis 2 = a2 (negative: along the orbit normal).
    orbit_radius, mean_motion, mu, planet_radius
        As in :func:`polhode.stability.gravity_gradient` (exactly one of the first two).

    Examples
    --------
    A body in the unstable region (I1 > I2 > I3 fails the roll-yaw conditions) held by a bias
    along the orbit normal:

    >>> n = 1e-3
    >>> momentum_bias([400, 300, 200], 0.0, mean_motion=n).verdict
    'unstable'
    >>> momentum_bias([400, 300, 200], -20 * n * 300, mean_motion=n).verdict
    'marginally stable'
    """
    moments = C.principal_moments(inertia)
    h = _validate.scalar(wheel_momentum, "wheel_momentum")
    n, _, _ = _mean_motion(orbit_radius, mean_motion, mu, planet_radius)
    return _analyse(moments, h, n)


@dataclass(frozen=True, repr=False)
class MinimumBias(C.Report):
    """Result of :func:`minimum_bias`.

    Attributes
    ----------
    stable_intervals : tuple of (float, float)
        The intervals of ``h`` (N m s, along a2; ``+-inf`` at the ends) on which roll and yaw
        are stable.
    along_orbit_normal, against_orbit_normal : float or None
        The smallest ``|h|`` such that every larger bias in that sense is stable (0 when the
        body needs none; None when the pitch is unstable, which no pitch wheel can fix).
    """

    stable_intervals: tuple
    along_orbit_normal: float | None
    against_orbit_normal: float | None
    pitch_stable: bool

    def _rows(self):
        def f(x):
            return "none possible (pitch unstable)" if x is None else f"|h| >= {x:.6g} N m s"
        iv = ", ".join(f"({a:.6g}, {b:.6g})" for a, b in self.stable_intervals)
        return [("stable h intervals (along a2)", iv or "none"),
                ("bias along the orbit normal", f(self.along_orbit_normal)),
                ("bias against the orbit normal", f(self.against_orbit_normal))]

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe: an infinite end of an interval is ``None``."""
        return {"stable_intervals": [[None if math.isinf(x) else x for x in p]
                                     for p in self.stable_intervals],
                "along_orbit_normal": self.along_orbit_normal,
                "against_orbit_normal": self.against_orbit_normal,
                "pitch_stable": self.pitch_stable}


def minimum_bias(inertia: npt.ArrayLike, orbit_radius: float | None = None,
                 mean_motion: float | None = None, mu: float = MU_EARTH,
                 planet_radius: float = R_EARTH) -> MinimumBias:
    """The pitch-wheel momenta that stabilise a body, and the minimum bias in each sense.

    ``C(h)``, ``B(h)`` and ``B(h)^2 - 4 C(h)`` are polynomials of degree 2, 2 and 4 in h; the
    stable set is bounded by their real roots, each interval tested at its midpoint
    (module docstring).

    >>> mb = minimum_bias([400, 300, 200], mean_motion=1e-3)
    >>> mb.stable_intervals                  # h in N m s: C(h) = 0 at h = k3 n I3 and 4 k1 n I1
    ((-inf, -0.1), (0.4, inf))
    >>> round(mb.along_orbit_normal / (1e-3 * 300), 6)   # in units of n I2
    0.333333
    """
    moments = C.principal_moments(inertia)
    n, _, _ = _mean_motion(orbit_radius, mean_motion, mu, planet_radius)
    i1, i2, i3 = (float(x) for x in moments)
    k1, k3 = (i2 - i3) / i1, (i2 - i1) / i3
    al, be = 1.0 / (n * i1), 1.0 / (n * i3)
    P = np.polynomial.Polynomial
    Bp = P([1.0 + 3.0 * k1 + k1 * k3, -(al * k3 + be * k1), al * be])
    Cp = P([4.0 * k1, -al]) * P([k3, -be])
    Dp = Bp * Bp - 4.0 * Cp
    cuts = sorted({r.real for p in (Bp, Cp, Dp) for r in map(complex, p.roots())
                   if abs(r.imag) <= 1e-9 * max(1.0, abs(r))})
    edges = [-math.inf, *cuts, math.inf]

    def stable(h):
        return bool(Bp(h) > 0 and Cp(h) > 0 and Dp(h) > 0)

    intervals: list[tuple[float, float]] = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        if math.isinf(lo) and math.isinf(hi):
            mid = 0.0
        elif math.isinf(lo):
            mid = hi - 1.0 - abs(hi)
        elif math.isinf(hi):
            mid = lo + 1.0 + abs(lo)
        else:
            mid = 0.5 * (lo + hi)
        if stable(mid):
            if intervals and intervals[-1][1] == lo:
                intervals[-1] = (intervals[-1][0], hi)
            else:
                intervals.append((lo, hi))
    pitch = i1 > i3
    along = against = None
    if pitch:
        last, first = intervals[-1], intervals[0]        # large |h| is always stable
        against = max(0.0, float(last[0]))
        along = max(0.0, -float(first[1]))
    return MinimumBias(tuple(intervals), along, against, pitch)


def tilted_equilibrium(moments, wheel_axis_B, h, n, C0=None):
    """The attitude ``C_BA`` at rest in the orbit frame near the alignment ``C0`` for a body
    with principal moments ``moments`` (about its own axes) and a wheel of momentum ``h``
    (N m s) along ``wheel_axis_B``: the root of Euler's equations
    ``w x (I w + h e) = 3 n^2 c x (I c)`` with ``w = -n C_BA a2``, ``c = C_BA a3``, found by
    scipy's ``least_squares`` over ``C_BA = exp(-[alpha x]) C0`` (default: the identity).
    Returns ``(C_BA, residual)`` or ``None`` when no root is found within 60 degrees (the
    gravity-gradient torque, at most ``1.5 n^2 |Ii - Ij|``, cannot hold the gyroscopic torque
    ``n |h|``)."""
    from scipy.optimize import least_squares
    from scipy.spatial.transform import Rotation
    C0 = np.eye(3) if C0 is None else np.asarray(C0, dtype=float)
    Imat = np.diag(moments)
    e = np.asarray(wheel_axis_B, dtype=float)
    scale = n * n * float(np.max(moments))

    def residual(alpha):
        Cm = Rotation.from_rotvec(alpha).as_matrix().T @ C0      # exp(-[alpha x]) C0
        w = -n * Cm[:, 1]
        c = Cm[:, 2]
        return (np.cross(w, Imat @ w + h * e) - 3.0 * n * n * np.cross(c, Imat @ c)) / scale

    best = None
    for start in ([0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.0, 0.3], [-0.3, 0.0, 0.0],
                  [0.0, 0.0, -0.3]):
        sol = least_squares(residual, start, xtol=1e-15, ftol=1e-15, gtol=1e-15)
        r = float(np.max(np.abs(sol.fun)))
        if r < 1e-12 and np.linalg.norm(sol.x) < math.radians(60.0):
            if best is None or np.linalg.norm(sol.x) < np.linalg.norm(best[0]):
                best = (sol.x, r)
    if best is None:
        return None
    return Rotation.from_rotvec(best[0]).as_matrix().T @ C0, best[1]


@dataclass(frozen=True, repr=False)
class MomentumBiasOrientation(C.Report):
    """One of the 24 alignments of the principal axes with the orbit frame, with the wheel on
    principal axis ``wheel_axis``.

    ``result``: the closed form, when the wheel ends on the pitch axis (±a2, an equilibrium).
    Otherwise the wheel lies in the orbit plane, its gyroscopic torque tilts the body, and
    ``equilibrium_C_BA`` is the tilted equilibrium near the alignment (principal to orbit axes,
    :func:`tilted_equilibrium`; None if there is none), ``tilt_deg`` its angle from the
    alignment and ``linearization`` the full model's :func:`~polhode.stability.linearize` there.
    ``verdict`` is the one that applies; ``note`` says how it was found."""

    C_BA: tuple
    label: str
    result: MomentumBiasResult | None
    note: str
    equilibrium_C_BA: tuple | None = None
    tilt_deg: float | None = None
    linearization: Any = None

    @property
    def verdict(self) -> str:
        if self.result is not None:
            return self.result.verdict
        if self.linearization is not None:
            return self.linearization.verdict
        return "no equilibrium near this alignment"

    def _rows(self):
        return [("alignment", self.label), ("verdict", self.verdict), ("how", self.note)]


def momentum_bias_orientations(inertia: npt.ArrayLike, wheel_axis: int, wheel_momentum: float,
                               orbit_radius: float | None = None,
                               mean_motion: float | None = None, mu: float = MU_EARTH,
                               planet_radius: float = R_EARTH
                               ) -> tuple[MomentumBiasOrientation, ...]:
    """The 24 alignments of :func:`polhode.stability.gravity_gradient_orientations` with a
    wheel of momentum ``wheel_momentum`` (N m s) along principal axis ``wheel_axis`` (1, 2, 3).

    The 8 alignments that put the wheel on ±a2 are equilibria and get :func:`momentum_bias`
    (the wheel's momentum along a2 is ``±wheel_momentum``). In the other 16 the wheel's momentum
    lies in the orbit plane, and the gyroscopic torque ``(-n a2) x h`` tilts the body: the
    tilted equilibrium near the alignment is found (:func:`tilted_equilibrium`) and judged by
    :func:`~polhode.stability.linearize` of the full model (a constant-speed wheel and the
    gravity gradient); where the gravity gradient cannot hold the wheel there is none. Stable
    ones come first."""
    moments = C.principal_moments(inertia)
    if wheel_axis not in (1, 2, 3):
        raise ValueError(f"wheel_axis: 1, 2 or 3 (a principal axis), got {wheel_axis!r}")
    h = _validate.scalar(wheel_momentum, "wheel_momentum")
    n, _, _ = _mean_motion(orbit_radius, mean_motion, mu, planet_radius)
    out = []
    for m in _proper_signed_permutations():
        along = moments[np.argmax(np.abs(m), axis=0)]
        parts = []
        for k in range(3):
            i = int(np.argmax(np.abs(m[:, k])))
            parts.append(f"a{k + 1}:{'+' if m[i, k] > 0 else '-'}b{i + 1}")
        sign = m[wheel_axis - 1, 1]           # b_w . a2
        if sign != 0.0:
            res = _analyse(along, sign * h, n)
            out.append(MomentumBiasOrientation(tuple(map(tuple, (m + 0.0).tolist())),
                                               " ".join(parts), res, ""))
        else:
            out.append(_tilted(moments, m, wheel_axis, h, n, " ".join(parts)))
    rank = {"marginally stable": 0, "asymptotically stable": 0, "unstable": 1}
    out.sort(key=lambda o: (rank.get(o.verdict, 2), o.result is None))
    return tuple(out)


def _tilted(moments, m, wheel_axis, h, n, label):
    """The alignment ``m`` (C_BA, principal to orbit axes) with the wheel in the orbit plane."""
    from ..models.gravity_gradient import CircularOrbit, GravityGradient
    from ..models.wheel import Wheel
    from ..spacecraft import Spacecraft
    from .linearization import linearize
    e_w = np.eye(3)[wheel_axis - 1]
    found = tilted_equilibrium(moments, e_w, h, n, m) if h != 0.0 else None
    Cm = m + 0.0
    if h != 0.0:
        if found is None:
            return MomentumBiasOrientation(
                tuple(map(tuple, Cm.tolist())), label, None,
                "the wheel lies in the orbit plane and the gravity gradient cannot hold its "
                "gyroscopic torque n |h| within 60 deg of this alignment: no equilibrium")
        Cm = found[0]
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(Cm @ m.T) - 1.0) / 2.0))))
    from scipy.spatial.transform import Rotation
    radius = (MU_EARTH / (n * n)) ** (1.0 / 3.0)
    I_R = 1.0
    sc = Spacecraft(np.diag(moments), wheels=[Wheel(e_w, I_R, h / I_R, law="constant_speed")],
                    torques=[GravityGradient(CircularOrbit(radius, MU_EARTH, 0.0))])
    assert sc.orbit is not None                     # the gravity gradient's
    n_exact = sc.orbit.mean_motion
    q = Rotation.from_matrix(Cm.T).as_quat(scalar_first=True)    # q_NB, N = A(0)
    lin = linearize(sc, Cm @ np.array([0.0, -n_exact, 0.0]), q)
    return MomentumBiasOrientation(
        tuple(map(tuple, m.tolist())), label, None,
        f"the wheel lies in the orbit plane: the equilibrium is tilted by {tilt:.4g} deg; "
        "verdict of the full model's linearisation there", tuple(map(tuple, Cm.tolist())),
        tilt, lin)
