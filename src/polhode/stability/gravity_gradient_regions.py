"""Gravity-gradient stability of a body on a circular orbit (slides 47-59).

Frames (``docs/conventions.md``): the orbit frame A has ``a1`` along the velocity, ``a2``
opposite the orbit normal and ``a3`` toward the planet's centre; it turns at the mean motion
``n = sqrt(mu / R^3)`` about ``-a2``. The body's principal axes 1, 2, 3 are aligned with
``a1, a2, a3`` at the equilibrium (``w_BN_B = [0, -n, 0]``, all angles zero), and the attitude
relative to A is the "321" sequence ``C_BA = R1(theta1) R2(theta2) R3(theta3)``
(``theta1`` roll, ``theta2`` pitch, ``theta3`` yaw).

Linearising Euler's equations with the gravity-gradient torque
``M = 3 n^2 c x (I c)`` (``c`` the nadir direction in B) and the kinematics relative to A
gives (slides 55-57, re-derived):

* pitch: ``I2 theta2'' + 3 n^2 (I1 - I3) theta2 = 0``: stable iff ``I1 > I3``, libration
  frequency ``n sqrt(3 (I1 - I3) / I2)``;
* roll-yaw, with ``k1 = (I2 - I3)/I1`` and ``k3 = (I2 - I1)/I3``::

      d/dt [th1, th3, th1', th3'] = [[0, 0, 1, 0],
                                     [0, 0, 0, 1],
                                     [-4 n^2 k1, 0, 0, n (1 - k1)],
                                     [0, -n^2 k3, n (k3 - 1), 0]] [th1, th3, th1', th3']

  with characteristic polynomial ``s^4 + s^2 n^2 (1 + 3 k1 + k1 k3) + 4 n^4 k1 k3``;
  stable iff ``1 + 3 k1 + k1 k3 > 0``, ``k1 k3 > 0`` and
  ``(1 + 3 k1 + k1 k3)^2 > 16 k1 k3``.

The stable part of the ``(k1, k3)`` plane (lecture's Fig. 6.9) has two regions: **Lagrange**
(``k1 > k3 > 0``: ``I2 > I1 > I3``, a minimum of the potential, also stable with energy
dissipation) and **DeBra-Delp** (both ``k`` negative: gyroscopic stability of a potential
maximum, which energy dissipation destroys; slide 58). Rigid bodies fill the square
``|k1|, |k3| <= 1`` exactly (triangle inequality; the edges are planar bodies).
"""
from __future__ import annotations

import cmath
import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _validate
from ..constants import MU_EARTH, R_EARTH
from ..models.gravity_gradient import check_clear_of_planet, circular_mean_motion
from . import _common as C

REGION_UNSTABLE = 0
REGION_LAGRANGE = 1
REGION_DEBRA_DELP = 2
#: Region names indexed by the codes of :func:`k_plane_region`.
REGION_NAMES = ("unstable", "Lagrange", "DeBra-Delp")

#: The conditions of :func:`k_plane_conditions`, in the order they are reported.
CONDITIONS = {
    "pitch": "pitch: k1 > k3 (I1 > I3)",
    "roll_yaw_b": "roll-yaw: 1 + 3 k1 + k1 k3 > 0",
    "roll_yaw_c": "roll-yaw: k1 k3 > 0",
    "roll_yaw_discriminant": "roll-yaw: (1 + 3 k1 + k1 k3)^2 > 16 k1 k3",
}


# ------------------------------------------------------------------------- the (k1, k3) plane


def _k_arrays(k1, k3):
    a = _validate.finite_array(k1, "k1")
    b = _validate.finite_array(k3, "k3")
    try:
        return np.broadcast_arrays(a, b)
    except ValueError as exc:
        raise ValueError(f"k1, k3: shapes {a.shape} and {b.shape} do not broadcast") from exc


def k_plane_conditions(k1: npt.ArrayLike, k3: npt.ArrayLike) -> dict[str, npt.NDArray[np.bool_]]:
    """The stability conditions of slides 56-58 at points of the ``(k1, k3)`` plane.

    Parameters
    ----------
    k1, k3 : array_like
        Inertia ratios ``(I2 - I3)/I1`` and ``(I2 - I1)/I3`` (dimensionless), broadcast
        together.

    Returns
    -------
    dict of bool ndarray
        ``pitch`` (``k1 > k3``, equivalent to ``I1 > I3`` for a body with thickness),
        ``roll_yaw_b`` (``1 + 3 k1 + k1 k3 > 0``), ``roll_yaw_c`` (``k1 k3 > 0``),
        ``roll_yaw_discriminant`` (``(1 + 3 k1 + k1 k3)^2 > 16 k1 k3``), ``roll_yaw`` (all three)
        and ``stable`` (pitch and roll-yaw). Strict inequalities: boundaries are not stable.
    """
    a, b = _k_arrays(k1, k3)
    bb = 1.0 + 3.0 * a + a * b
    cc = a * b
    out = {
        "pitch": a > b,
        "roll_yaw_b": bb > 0,
        "roll_yaw_c": cc > 0,
        "roll_yaw_discriminant": bb * bb > 16.0 * cc,
    }
    out["roll_yaw"] = out["roll_yaw_b"] & out["roll_yaw_c"] & out["roll_yaw_discriminant"]
    out["stable"] = out["pitch"] & out["roll_yaw"]
    return out


def k_plane_region(k1: npt.ArrayLike, k3: npt.ArrayLike) -> npt.NDArray[np.int8]:
    """Region code of each ``(k1, k3)`` point: 1 Lagrange, 2 DeBra-Delp, 0 unstable.

    Lagrange: linearly stable with ``k1, k3 > 0`` (on the admissible square this is exactly
    ``k1 > k3 > 0``); DeBra-Delp: linearly stable with ``k1, k3 < 0``. Names in
    :data:`REGION_NAMES`.

    Examples
    --------
    >>> k_plane_region([0.5, -0.1, 0.2], [0.2, -0.2, 0.5]).tolist()
    [1, 2, 0]
    """
    cond = k_plane_conditions(k1, k3)
    a, _ = _k_arrays(k1, k3)
    region = np.zeros(a.shape, dtype=np.int8)
    region[cond["stable"] & (a > 0)] = REGION_LAGRANGE
    region[cond["stable"] & (a < 0)] = REGION_DEBRA_DELP
    return region


def k_plane_admissible(k1: npt.ArrayLike, k3: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """Whether ``(k1, k3)`` can belong to a rigid body: ``|k1| <= 1`` and ``|k3| <= 1``.

    Every point of that square is reached (:func:`moments_from_k`) and the triangle inequality
    excludes all others; on its edges the body is planar.
    """
    a, b = _k_arrays(k1, k3)
    return (np.abs(a) <= 1.0) & (np.abs(b) <= 1.0)


def moments_from_k(k1: npt.ArrayLike, k3: npt.ArrayLike,
                   i1: float = 1.0) -> npt.NDArray[np.float64]:
    """Principal moments ``(I1, I2, I3)`` (kg m^2, shape ``(..., 3)``) with the given ``k1, k3``.

    Inverts ``k1 = (I2 - I3)/I1``, ``k3 = (I2 - I1)/I3`` for ``I1 = i1``:
    ``I3 = i1 (1 - k1)/(1 - k3)``, ``I2 = i1 (1 - k1 k3)/(1 - k3)``. Requires ``k3 != 1``.

    Examples
    --------
    >>> moments_from_k(0.5, 0.2).round(12).tolist()
    [1.0, 1.125, 0.625]
    """
    a, b = _k_arrays(k1, k3)
    s = _validate.scalar(i1, "i1", positive=True)
    if np.any(b == 1.0):
        raise ValueError("k3: k3 = 1 fixes only I2 = I1 + I3; choose the moments directly")
    i3 = s * (1.0 - a) / (1.0 - b)
    i2 = s * (1.0 - a * b) / (1.0 - b)
    return np.stack([np.full(a.shape, s), i2, i3], axis=-1)


def k_plane_boundaries(num: int = 401
                       ) -> dict[str, tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]:
    """Curves bounding the regions of the ``(k1, k3)`` plane on the square ``[-1, 1]^2``.

    For plotting the lecture's Fig. 6.9. Each entry is ``(k1, k3)`` arrays of shape ``(num,)``;
    points outside the square are ``nan`` so lines break there.

    * ``"k1 = k3"``: pitch boundary (``I1 = I3``);
    * ``"k1 = 0"`` and ``"k3 = 0"``: ``k1 k3 = 0``;
    * ``"1 + 3 k1 + k1 k3 = 0"``: ``k1 = -1 / (3 + k3)``;
    * ``"(1 + 3 k1 + k1 k3)^2 = 16 k1 k3"``: ``k3 = (7 - 3 k1 - 4 sqrt(3 (1 - k1))) / k1``
      (the other root ``+4 sqrt(...)`` lies outside the square; the curve touches ``k3 = 1`` at
      ``k1 = 1/4``).
    """
    num = int(_validate.scalar(num, "num", positive=True))
    if num < 2:
        raise ValueError(f"num: need at least 2 points, got {num}")
    s = np.linspace(-1.0, 1.0, num)

    def clip(x):
        return np.where(np.abs(x) <= 1.0, x, np.nan)

    with np.errstate(divide="ignore", invalid="ignore"):
        disc = (7.0 - 3.0 * s - 4.0 * np.sqrt(3.0 * (1.0 - s))) / s
    disc = np.where(s == 0.0, np.nan, disc)
    return {
        "k1 = k3": (s.copy(), s.copy()),
        "k1 = 0": (np.zeros(num), s.copy()),
        "k3 = 0": (s.copy(), np.zeros(num)),
        "1 + 3 k1 + k1 k3 = 0": (clip(-1.0 / (3.0 + s)), s.copy()),
        "(1 + 3 k1 + k1 k3)^2 = 16 k1 k3": (s.copy(), clip(disc)),
    }


def roll_yaw_matrix(k1: float, k3: float, mean_motion: float) -> npt.NDArray[np.float64]:
    """The 4x4 roll-yaw system matrix of slide 57 for ``[th1, th3, th1', th3']`` (1/s, 1/s^2).

    Examples
    --------
    >>> roll_yaw_matrix(0.5, 0.2, 1.0).tolist()[2:]
    [[-2.0, 0.0, 0.0, 0.5], [0.0, -0.2, -0.8, 0.0]]
    """
    n = float(mean_motion)
    return np.array([[0.0, 0.0, 1.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0],
                     [-4.0 * n * n * k1, 0.0, 0.0, n * (1.0 - k1)],
                     [0.0, -n * n * k3, n * (k3 - 1.0), 0.0]])


def roll_yaw_roots(k1: float, k3: float, mean_motion: float) -> tuple[complex, ...]:
    """Roots of ``s^4 + s^2 n^2 (1 + 3 k1 + k1 k3) + 4 n^4 k1 k3 = 0`` (1/s), 4 complex.

    Solved as a quadratic in ``x = s^2 / n^2`` with the cancellation-free form
    ``x1 = -(b + sign(b) sqrt(b^2 - 4c)) / 2``, ``x2 = c / x1``; each ``x`` gives
    ``s = +-n sqrt(x)``. Ordered ``(+sqrt(x1), -sqrt(x1), +sqrt(x2), -sqrt(x2))`` times ``n``.
    """
    n = float(mean_motion)
    b = 1.0 + 3.0 * k1 + k1 * k3
    c = 4.0 * k1 * k3
    disc = b * b - 4.0 * c
    sq: float | complex
    if disc >= 0.0:
        sq = math.sqrt(disc)
        x1 = -0.5 * (b + math.copysign(sq, b))
        x2 = c / x1 if x1 != 0.0 else -b - x1
        xs = (complex(x1), complex(x2))
    else:
        sq = cmath.sqrt(disc)
        xs = (0.5 * (-b + sq), 0.5 * (-b - sq))
    out = []
    for x in xs:
        r = n * cmath.sqrt(x)
        out += [r, -r]
    return tuple(out)


def _roll_yaw_verdict(k1, k3):
    """('marginally stable' | 'unstable' | 'degenerate', failed conditions, boundary conditions)."""
    b = 1.0 + 3.0 * k1 + k1 * k3
    c = k1 * k3
    d = b * b - 16.0 * c
    values = {"roll_yaw_b": b, "roll_yaw_c": c, "roll_yaw_discriminant": d}
    failed = [CONDITIONS[k] for k, v in values.items() if v < 0]
    boundary = [CONDITIONS[k] for k, v in values.items() if v == 0]
    if failed:
        return "unstable", failed, boundary
    return ("degenerate" if boundary else "marginally stable"), failed, boundary


# ------------------------------------------------------------------------- results


@dataclass(frozen=True, repr=False)
class GravityGradientResult(C.Report):
    """Gravity-gradient stability of the attitude aligned with the orbit frame.

    See :func:`gravity_gradient`.

    All quantities in SI units.

    Attributes
    ----------
    moments : tuple of 3 float
        ``(I1, I2, I3)`` about the axes along ``a1`` (velocity), ``a2`` (-orbit normal),
        ``a3`` (nadir), kg m^2.
    mean_motion : float
        ``n``, rad/s.
    orbit_radius : float
        ``R = (mu / n^2)^(1/3)``, m.
    mu : float
        Gravitational parameter, m^3/s^2.
    k1, k3 : float
        ``(I2 - I3)/I1``, ``(I2 - I1)/I3``.
    pitch_verdict : str
        'marginally stable' (``I1 > I3``), 'unstable' or 'degenerate' (``I1 = I3``).
    pitch_frequency, pitch_growth_rate : float or None
        ``n sqrt(3 (I1 - I3)/I2)`` rad/s, or ``n sqrt(3 (I3 - I1)/I2)`` 1/s.
    roll_yaw_matrix : tuple of tuples (4, 4)
        Slide 57, for ``[th1, th3, th1', th3']``.
    characteristic_polynomial : tuple of 5 float
        Coefficients of ``s^4 ... s^0``: ``(1, 0, n^2 (1 + 3 k1 + k1 k3), 0, 4 n^4 k1 k3)``.
    roll_yaw_roots : tuple of 4 complex
        Its roots, 1/s.
    roll_yaw_verdict : str
        'marginally stable', 'unstable' or 'degenerate'.
    roll_yaw_frequencies : tuple of 2 float or None
        Libration frequencies ``|Im s|``, ascending, rad/s, when marginally stable.
    region : str
        'Lagrange', 'DeBra-Delp' or 'unstable'.
    verdict : str
        'marginally stable' (pitch and roll-yaw), 'unstable' or 'degenerate'.
    failed_conditions : tuple of str
        The strict conditions (of :data:`CONDITIONS`) that fail, strictly or with equality.
    potential_stiffness : tuple of 3 float
        ``(4 n^2 (I2 - I3), 3 n^2 (I1 - I3), n^2 (I2 - I1))`` for roll, pitch, yaw, N m/rad:
        the diagonal of ``K`` in ``M th'' + G th' + K th = 0`` (``G`` gyroscopic).
    energy_sink_verdict : str
        'stable' iff ``K`` is positive definite (Lagrange region; Kelvin-Tait-Chetaev), else
        'unstable': dissipation destabilises the DeBra-Delp region (slide 58).
    notes : tuple of str

    ``to_dict()`` keys: ``moments``, ``mean_motion``, ``orbit_radius``, ``orbit_period``,
    ``mu``, ``k1``, ``k3``, ``pitch_verdict``, ``pitch_frequency``, ``pitch_frequency_ratio``,
    ``pitch_growth_rate``, ``roll_yaw_matrix``, ``characteristic_polynomial``,
    ``roll_yaw_roots`` (``[re, im]`` pairs), ``roll_yaw_verdict``, ``roll_yaw_frequencies``,
    ``roll_yaw_frequency_ratios``, ``region``, ``verdict``, ``failed_conditions``,
    ``potential_stiffness``, ``energy_sink_verdict``, ``notes``. Ratios are frequency / ``n``
    (oscillations per orbit).
    """

    moments: tuple[float, ...]
    mean_motion: float
    orbit_radius: float
    mu: float
    k1: float
    k3: float
    pitch_verdict: str
    pitch_frequency: float | None
    pitch_growth_rate: float | None
    roll_yaw_matrix: tuple[tuple[float, ...], ...]
    characteristic_polynomial: tuple[float, ...]
    roll_yaw_roots: tuple[complex, ...]
    roll_yaw_verdict: str
    roll_yaw_frequencies: tuple[float, ...] | None
    region: str
    verdict: str
    failed_conditions: tuple[str, ...]
    potential_stiffness: tuple[float, ...]
    energy_sink_verdict: str
    notes: tuple[str, ...] = field(default=())

    @property
    def orbit_period(self) -> float:
        """``2 pi / n``, s."""
        return 2.0 * math.pi / self.mean_motion

    @property
    def pitch_frequency_ratio(self) -> float | None:
        """Pitch libration frequency per mean motion (None unless stable)."""
        return None if self.pitch_frequency is None else self.pitch_frequency / self.mean_motion

    @property
    def roll_yaw_frequency_ratios(self) -> tuple[float, ...] | None:
        """Roll-yaw libration frequencies per mean motion (None unless stable)."""
        f = self.roll_yaw_frequencies
        return None if f is None else tuple(x / self.mean_motion for x in f)

    def _title(self):
        m = ", ".join(f"{x:g}" for x in self.moments)
        return (f"GravityGradient: [{m}] kg m^2 along (a1 roll, a2 pitch, a3 yaw), n = "
                f"{self.mean_motion:.6g} "
                f"rad/s (orbit period {self.orbit_period:.6g} s)")

    def _rows(self):
        pitch = self.pitch_verdict
        if self.pitch_frequency is not None:
            pitch += f", libration {self.pitch_frequency_ratio:.6g} n"
        if self.pitch_growth_rate is not None:
            pitch += f", growth rate {C.fmt(self.pitch_growth_rate, '1/s')}"
        ry = self.roll_yaw_verdict
        ratios = self.roll_yaw_frequency_ratios         # None with the frequencies
        if ratios is not None:
            ry += ", libration " + ", ".join(f"{x:.6g} n" for x in ratios)
        rows = [("k1, k3", f"{self.k1:.6g}, {self.k3:.6g}"),
                ("region (Fig. 6.9)", self.region),
                ("verdict (rigid, linear)", self.verdict),
                ("pitch", pitch),
                ("roll-yaw", ry),
                ("energy sink", self.energy_sink_verdict)]
        if self.failed_conditions:
            rows.append(("failed conditions", "; ".join(self.failed_conditions)))
        return rows

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (keys listed in the class docstring)."""
        f = self.roll_yaw_frequencies
        fr = self.roll_yaw_frequency_ratios
        return {
            "moments": [float(x) for x in self.moments],
            "mean_motion": self.mean_motion,
            "orbit_radius": self.orbit_radius,
            "orbit_period": self.orbit_period,
            "mu": self.mu,
            "k1": self.k1,
            "k3": self.k3,
            "pitch_verdict": self.pitch_verdict,
            "pitch_frequency": C.json_number(self.pitch_frequency),
            "pitch_frequency_ratio": C.json_number(self.pitch_frequency_ratio),
            "pitch_growth_rate": C.json_number(self.pitch_growth_rate),
            "roll_yaw_matrix": C.json_matrix(self.roll_yaw_matrix),
            "characteristic_polynomial": [float(x) for x in self.characteristic_polynomial],
            "roll_yaw_roots": [C.json_complex(z) for z in self.roll_yaw_roots],
            "roll_yaw_verdict": self.roll_yaw_verdict,
            "roll_yaw_frequencies": None if f is None else [float(x) for x in f],
            "roll_yaw_frequency_ratios": None if fr is None else [float(x) for x in fr],
            "region": self.region,
            "verdict": self.verdict,
            "failed_conditions": list(self.failed_conditions),
            "potential_stiffness": [float(x) for x in self.potential_stiffness],
            "energy_sink_verdict": self.energy_sink_verdict,
            "notes": list(self.notes),
        }


def _mean_motion(orbit_radius, mean_motion, mu, planet_radius):
    mu = _validate.scalar(mu, "mu", positive=True)
    planet_radius = _validate.scalar(planet_radius, "planet_radius", nonnegative=True)
    if (orbit_radius is None) == (mean_motion is None):
        raise ValueError("orbit_radius, mean_motion: give exactly one of orbit_radius (m) and "
                         "mean_motion (rad/s)")
    if orbit_radius is not None:
        r = _validate.scalar(orbit_radius, "orbit_radius", positive=True)
        check_clear_of_planet(r, planet_radius, "orbit_radius")
        n = circular_mean_motion(mu, r)
        name, value = "orbit_radius", f"{r:g} m"
    else:
        n = _validate.scalar(mean_motion, "mean_motion", positive=True)
        r = (mu / (n * n)) ** (1.0 / 3.0) if n * n > 0.0 else math.inf
        name, value = "mean_motion", f"{n:g} rad/s"
    if not (0.0 < 3.0 * n * n < math.inf and 0.0 < r < math.inf):
        raise ValueError(f"{name}: {value} (mu = {mu:g} m^3/s^2) is out of range: the "
                         "gravity-gradient scale 3 n^2 and the orbit radius must be positive "
                         "finite numbers")
    return n, r, mu


def _analyse(moments, n, radius, mu):
    i1, i2, i3 = (float(x) for x in moments)
    scale = max(i1, i2, i3)
    d13 = C.snapped_difference(i1, i3, scale)
    d23 = C.snapped_difference(i2, i3, scale)
    d21 = C.snapped_difference(i2, i1, scale)
    k1, k3 = d23 / i1, d21 / i3
    notes = []

    failed = []
    if d13 > 0:
        pitch, pf, pg = "marginally stable", n * math.sqrt(3.0 * d13 / i2), None
    elif d13 < 0:
        pitch, pf, pg = "unstable", None, n * math.sqrt(-3.0 * d13 / i2)
        failed.append(CONDITIONS["pitch"])
    else:
        pitch, pf, pg = "degenerate", None, None
        failed.append(CONDITIONS["pitch"])
        notes.append("I1 = I3: no pitch stiffness; a pitch rate makes the pitch angle drift")

    ry, ry_failed, ry_boundary = _roll_yaw_verdict(k1, k3)
    failed += ry_failed + ry_boundary
    roots = roll_yaw_roots(k1, k3, n)
    freqs = None
    if ry == "marginally stable":
        freqs = tuple(sorted(abs(z.imag) for z in roots[::2]))
    elif ry == "degenerate":
        notes.append("roll-yaw on a stability boundary: a double or zero root, the "
                     "linearisation grows polynomially in time")

    verdicts = (pitch, ry)
    if all(v == "marginally stable" for v in verdicts):
        verdict = "marginally stable"
        region = "Lagrange" if (k1 > 0 and k3 > 0) else "DeBra-Delp"
    else:
        verdict = "unstable" if "unstable" in verdicts else "degenerate"
        region = "unstable"

    stiff = (4.0 * n * n * d23, 3.0 * n * n * d13, n * n * d21)
    sink = "stable" if min(stiff) > 0 else "unstable"
    if region == "DeBra-Delp":
        notes.append("DeBra-Delp region: stable only gyroscopically (the roll-yaw potential is a "
                     "maximum, k1 and k3 < 0); any energy dissipation destabilises it (slide 58)")
    elif region == "Lagrange":
        notes.append("Lagrange region: the potential is a minimum (I2 > I1 > I3), so the "
                     "attitude stays stable with energy dissipation; the 180-degree-turned "
                     "attitudes are equally stable (slide 59)")
    poly = (1.0, 0.0, n * n * (1.0 + 3.0 * k1 + k1 * k3), 0.0, 4.0 * n**4 * k1 * k3)
    return GravityGradientResult(
        moments=(i1, i2, i3), mean_motion=n, orbit_radius=radius, mu=mu, k1=k1, k3=k3,
        pitch_verdict=pitch, pitch_frequency=pf, pitch_growth_rate=pg,
        roll_yaw_matrix=tuple(map(tuple, roll_yaw_matrix(k1, k3, n).tolist())),
        characteristic_polynomial=poly, roll_yaw_roots=roots, roll_yaw_verdict=ry,
        roll_yaw_frequencies=freqs, region=region, verdict=verdict,
        failed_conditions=tuple(failed), potential_stiffness=stiff, energy_sink_verdict=sink,
        notes=tuple(notes))


def gravity_gradient(inertia: npt.ArrayLike, orbit_radius: float | None = None,
                     mean_motion: float | None = None, mu: float = MU_EARTH,
                     planet_radius: float = R_EARTH) -> GravityGradientResult:
    """Linear gravity-gradient stability with principal axes along the orbit frame (slides 47-59).

    Parameters
    ----------
    inertia : array_like, shape (3,) or (3, 3)
        Principal moments ``(I1, I2, I3)`` about the body axes aligned with ``a1`` (velocity),
        ``a2`` (opposite the orbit normal), ``a3`` (nadir), kg m^2; or a diagonal tensor. For
        another alignment use :func:`gravity_gradient_orientations`.
    orbit_radius : float, optional
        Circular-orbit radius ``R``, m (``n = sqrt(mu / R^3)``).
    mean_motion : float, optional
        Orbit rate ``n``, rad/s. Give exactly one of ``orbit_radius`` and ``mean_motion``.
    mu : float
        Gravitational parameter, m^3/s^2 (default Earth, 3.986004418e14).
    planet_radius : float
        Planet radius, m (default Earth's equatorial radius): an ``orbit_radius`` must clear it
        (the rule of :class:`polhode.CircularOrbit`). A ``mean_motion`` is taken as given: the
        criteria depend on ``n`` only as a time scale.

    Returns
    -------
    GravityGradientResult

    Examples
    --------
    >>> r = gravity_gradient([20, 25, 10], orbit_radius=7.0e6)
    >>> r.region, r.k1, r.k3
    ('Lagrange', 0.75, 0.5)
    >>> round(r.pitch_frequency_ratio, 6)     # sqrt(3 (I1 - I3) / I2) libration per orbit rate
    1.095445
    >>> gravity_gradient([10, 30, 20], mean_motion=1e-3).failed_conditions
    ('pitch: k1 > k3 (I1 > I3)',)
    """
    moments = C.principal_moments(inertia)
    n, radius, mu = _mean_motion(orbit_radius, mean_motion, mu, planet_radius)
    return _analyse(moments, n, radius, mu)


# ------------------------------------------------------------------------- orientations


@dataclass(frozen=True, repr=False)
class GravityGradientOrientation(C.Report):
    """One alignment of the principal axes with the orbit frame.

    Attributes
    ----------
    C_BA : tuple of tuples (3, 3)
        Direction cosine matrix, orbit-frame components to principal-frame components
        (``v_B = C_BA @ v_A``), a signed permutation with determinant +1.
    label : str
        E.g. ``"a1:+b2 a2:-b1 a3:+b3"``: the principal axis (with sign) along each orbit axis.
    result : GravityGradientResult
        The analysis with the moments about ``a1, a2, a3``.
    """

    C_BA: tuple[tuple[float, ...], ...]
    label: str
    result: GravityGradientResult

    def _title(self):
        return f"GravityGradientOrientation {self.label}"

    def _rows(self):
        return self.result._rows()

    def to_dict(self) -> dict[str, Any]:
        """``{"C_BA", "label", "result"}`` (``result`` is the analysis' ``to_dict()``)."""
        return {"C_BA": C.json_matrix(self.C_BA), "label": self.label,
                "result": self.result.to_dict()}


@dataclass(frozen=True, repr=False)
class GravityGradientOrientations(C.Report):
    """The 24 proper alignments of the principal axes with the orbit frame, best first.

    Order: Lagrange, then DeBra-Delp, then unstable; within a region, stiffer first (largest
    lowest libration frequency), unstable ones by fewest failed conditions then slowest growth.
    The four sign variants of one axis assignment have the same dynamics and stay adjacent.

    ``to_dict()`` keys: ``entries`` (list of :meth:`GravityGradientOrientation.to_dict`).
    """

    entries: tuple[GravityGradientOrientation, ...]

    @property
    def best(self) -> GravityGradientOrientation:
        """The first entry."""
        return self.entries[0]

    def __len__(self) -> int:
        return len(self.entries)

    def __iter__(self) -> Iterator[GravityGradientOrientation]:
        return iter(self.entries)

    def __getitem__(self, i: int) -> GravityGradientOrientation:
        return self.entries[i]

    def _title(self):
        return "GravityGradientOrientations (best first)"

    def _rows(self):
        return [(f"{i + 1:2d}. {e.label}",
                 f"k1 = {e.result.k1:+.4f}, k3 = {e.result.k3:+.4f}: {e.result.region}")
                for i, e in enumerate(self.entries)]

    def to_dict(self) -> dict[str, Any]:
        """``{"entries": [...]}``."""
        return {"entries": [e.to_dict() for e in self.entries]}


def _proper_signed_permutations():
    """The 24 signed permutation matrices with determinant +1 (``C_BA``), in a fixed order."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            m = np.zeros((3, 3))
            for k, (i, s) in enumerate(zip(perm, signs, strict=True)):
                m[i, k] = s  # orbit axis a_k = s * b_i
            if round(np.linalg.det(m)) == 1:
                out.append(m)
    return out


def _rank_key(item):
    index, res = item
    rank = {"Lagrange": 0, "DeBra-Delp": 1}.get(res.region, 2)
    if res.verdict == "marginally stable":
        freqs = [res.pitch_frequency, *res.roll_yaw_frequencies]
        tie = -min(freqs) / res.mean_motion
    else:
        rates = [0.0 if res.pitch_growth_rate is None else res.pitch_growth_rate]
        rates += [z.real for z in res.roll_yaw_roots]
        tie = max(rates) / res.mean_motion
    return (rank, len(res.failed_conditions), round(tie, 12), index)


def gravity_gradient_orientations(inertia: npt.ArrayLike, orbit_radius: float | None = None,
                                  mean_motion: float | None = None, mu: float = MU_EARTH,
                                  planet_radius: float = R_EARTH) -> GravityGradientOrientations:
    """How to fly a body in gravity gradient: all 24 alignments with the orbit frame, ranked.

    Each proper way to put a principal axis (with sign) along each orbit axis ``a1, a2, a3`` is
    an equilibrium; :func:`gravity_gradient` is applied to the moments about ``a1, a2, a3``.

    Parameters
    ----------
    inertia : array_like, shape (3,) or (3, 3)
        Principal moments ``(I_b1, I_b2, I_b3)``, kg m^2, or a diagonal tensor.
    orbit_radius, mean_motion, mu, planet_radius
        As in :func:`gravity_gradient` (exactly one of the first two).

    Returns
    -------
    GravityGradientOrientations
        24 entries, best first.

    Examples
    --------
    >>> ranked = gravity_gradient_orientations([10, 30, 20], mean_motion=1e-3)
    >>> ranked.best.label, ranked.best.result.region
    ('a1:+b3 a2:+b2 a3:-b1', 'Lagrange')
    >>> sum(e.result.region == "Lagrange" for e in ranked)
    4
    """
    moments = C.principal_moments(inertia)
    n, radius, mu = _mean_motion(orbit_radius, mean_motion, mu, planet_radius)
    items: list[tuple[int, npt.NDArray[np.float64], GravityGradientResult]] = []
    for m in _proper_signed_permutations():
        along = moments[np.argmax(np.abs(m), axis=0)]  # moment about a_k
        items.append((len(items), m, _analyse(along, n, radius, mu)))
    items.sort(key=lambda it: _rank_key((it[0], it[2])))
    entries = []
    for _, m, res in items:
        parts = []
        for k in range(3):
            i = int(np.argmax(np.abs(m[:, k])))
            parts.append(f"a{k + 1}:{'+' if m[i, k] > 0 else '-'}b{i + 1}")
        entries.append(GravityGradientOrientation(
            C_BA=tuple(map(tuple, (m + 0.0).tolist())), label=" ".join(parts), result=res))
    return GravityGradientOrientations(entries=tuple(entries))
