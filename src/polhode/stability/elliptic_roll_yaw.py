"""Roll and yaw of a gravity-gradient satellite on an elliptic orbit: the linearised equations
about the periodic pitch libration, their Floquet multipliers and the (k1, k3) chart for a given
eccentricity, which is the lecture's Fig. 6.9 deformed by e (Kane, "Attitude stability of
Earth-pointing satellites", AIAA J. 3(4), 1965; Modi & Brereton 1969).

**The reference motion.** The principal axes start along the orbit frame (a1 along the motion,
a2 minus the orbit normal, a3 nadir). The body turns about a2 by the periodic pitch libration
``theta(v)`` of :mod:`polhode.stability.elliptic_pitch`, the family that is ``theta = 0`` at
e = 0, with ``K = (I1 - I3)/I2 = (k1 - k3)/(1 - k1 k3)``.

**The linearised roll-yaw equations.** Let ``C_BN = (1 - [delta x]) C_RN`` about the reference
R, so ``w = w_R + delta' + w_R x delta`` with ``w_R = (0, w2, 0)``, ``w2 = theta_t - v_t``. The
nadir in body axes is ``c = (-sin theta, delta1 cos theta + delta3 sin theta, cos theta)`` to
first order, and Euler's equations with ``M = 3 mu / r^3 c x (I c)`` give, for
``eps = (w1, w3)``::

    delta1_t = eps1 - w2 delta3,   eps1_t =  k1 w2 eps3 - k1 (3 mu/r^3) cos(theta) c2
    delta3_t = eps3 + w2 delta1,   eps3_t = -k3 w2 eps1 - k3 (3 mu/r^3) sin(theta) c2
    c2 = cos(theta) delta1 + sin(theta) delta3

with the lecture's ``k1 = (I2 - I3)/I1`` and ``k3 = (I2 - I1)/I3``. At e = 0 and theta = 0 this is
slide 57: ``phi'' + (k1 - 1) n psi' + 4 n^2 k1 phi = 0`` and
``psi'' + (1 - k3) n phi' + n^2 k3 psi = 0``. The coefficients are 2 pi-periodic in the true
anomaly v. polhode integrates them with the pitch by RK4 in v (time in units of 1/n, with
``v_t = (1 + e cos v)^2 / (1 - e^2)^(3/2)``). It uses no Euler angles, so there is no singularity
at a 90 degree pitch.

**Verdict.** The four multipliers (eigenvalues of the monodromy) come in reciprocal pairs
(Hamiltonian). Roll and yaw are linearly stable iff all lie on the unit circle, within
:data:`MULTIPLIER_TOL`. The satellite is stable iff that holds and the pitch libration is stable
(:func:`~polhode.stability.elliptic_pitch.monodromy_verdict`: ``|tr M_pitch| < 2``, or
``M_pitch = +-I`` at the circular orbit's resonances ``K = 1/12, 1/3, 3/4``).

**The thin plate** ``I2 = I1 + I3`` (a flat plate whose normal is the pitch axis) is the corner
``k1 = k3 = 1`` of the (k1, k3) square, where ``K = (k1 - k3)/(1 - k1 k3)`` is 0/0: every
``K = (I1 - I3)/(I1 + I3)`` in [-1, 1] meets there, and near it K depends on the direction of
approach, not on the distance. Give ``inertia=(I1, I2, I3)`` and K comes from the moments. Its
roll-yaw frequencies on the circular orbit are exactly 1 and 2 per orbit (slide 57:
``s^4 + 5 s^2 + 4 = 0``), so its monodromy is the identity there and every eccentricity excites
that resonance.

Checks (``tests/test_elliptic_roll_yaw.py``):

* at e = 0 the monodromy is ``expm(2 pi A)`` with the constant slide-57 matrix, and the
  multipliers are ``exp(2 pi s / n)`` of today's ``roll_yaw_roots``;
* the monodromy of the full nonlinear 3-D model (polhode's DOP853, central differences about the
  periodic pitch motion) agrees at e > 0;
* the chart's verdicts agree with long simulations of the full model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as V
from ..integrators.roll_yaw_elliptic import STEPS_ORBIT, roll_yaw_monodromy
from ..integrators.roll_yaw_elliptic import chart as _chart
from ._common import Report, fmt, principal_moments, snapped_difference
from .elliptic_pitch import (
    NoPitchLibration,
    family_slopes,
    family_slopes_kept,
    pitch_libration,
    trace_verdicts,
)

#: |mu| above 1 + this is unstable (RK4's error on the unit circle is ~1e-9 at these steps).
MULTIPLIER_TOL = 1e-6
#: Where ``1 - k1 k3`` is below this, K from (k1, k3) is ill-conditioned (the thin-plate corner).
PLATE_CORNER = 1e-6


def _check_e(e):
    e = V.scalar(e, "e", nonnegative=True)
    if not e < 1.0:
        raise ValueError(f"e: the eccentricity must be in [0, 1), got {e:g}")
    return e


def _ratios(k1, k3, inertia):
    """``(k1, k3, K, moments or None, notes)`` from the ratios or from the principal moments."""
    notes: list[str] = []
    if inertia is not None:
        if k1 is not None or k3 is not None:
            raise ValueError("k1, k3: give either k1 and k3 or inertia, not both")
        m = principal_moments(inertia)
        i1, i2, i3 = (float(x) for x in m)
        scale = max(i1, i2, i3)
        d23 = snapped_difference(i2, i3, scale)
        d21 = snapped_difference(i2, i1, scale)
        d13 = snapped_difference(i1, i3, scale)
        return d23 / i1, d21 / i3, d13 / i2, (i1, i2, i3), notes
    if k1 is None or k3 is None:
        raise ValueError("k1, k3: give both inertia ratios (or inertia=(I1, I2, I3))")
    k1, k3 = V.scalar(k1, "k1"), V.scalar(k3, "k3")
    if not (-1.0 <= k1 <= 1.0 and -1.0 <= k3 <= 1.0):
        raise ValueError(f"k1, k3: the inertia ratios of a rigid body lie in [-1, 1] (the "
                         f"triangle inequality), got k1 = {k1:g}, k3 = {k3:g}")
    if (k1 == 1.0) != (k3 == 1.0):
        raise ValueError(f"k1, k3: k1 = 1 and k3 = 1 both mean I2 = I1 + I3, so one is 1 only "
                         f"with the other; got k1 = {k1:g}, k3 = {k3:g}")
    if k1 == 1.0:
        raise ValueError("k1, k3: k1 = k3 = 1 is the thin plate I2 = I1 + I3 (its normal the "
                         "pitch axis), whose pitch ratio K = (I1 - I3) / I2 the ratios do not "
                         "fix; give inertia=(I1, I2, I3)")
    gap = 1.0 - k1 * k3
    K = (k1 - k3) / gap
    if gap < PLATE_CORNER:
        notes.append(f"k1, k3 near the thin-plate corner (1 - k1 k3 = {gap:.3g}): K = (k1 - k3)"
                     f" / (1 - k1 k3) = {K:.6g} moves by {1.0 / gap:.3g} times any change of "
                     "k1 or k3; give inertia=(I1, I2, I3) for the K of the body")
    return k1, k3, K, None, notes


@dataclass(frozen=True, repr=False)
class RollYawElliptic(Report):
    """Result of :func:`roll_yaw_elliptic`.

    Attributes
    ----------
    e, k1, k3, K : float
    pitch : PitchSolution or NoPitchLibration
        The periodic pitch libration that roll and yaw are linearised about, or the verdict
        that there is none about the aligned attitude (its periodic solutions and its aligned
        release).
    monodromy : ndarray (4, 4) or None
        Of ``(delta1, delta3, eps1, eps3)`` over one orbit (rates in units of n).
    multipliers : ndarray (4,) complex or None
    roll_yaw_verdict, verdict : str
        "stable" / "unstable" (the verdict includes the pitch), or "no periodic pitch solution".
    moments : tuple of 3 float or None
        ``(I1, I2, I3)`` where given as ``inertia`` (K then comes from them).
    motion : str
        Which motion the verdicts are about: roll and yaw about the periodic pitch libration
        (its slope at perigee and amplitude), or none.
    notes : tuple of str
    """

    e: float
    k1: float
    k3: float
    K: float
    pitch: Any
    monodromy: np.ndarray | None
    multipliers: np.ndarray | None
    roll_yaw_verdict: str
    verdict: str
    moments: tuple | None = None
    motion: str = ""
    notes: tuple = ()

    def _rows(self):
        mu = ("-" if self.multipliers is None
              else ", ".join(fmt(abs(m)) for m in self.multipliers))
        if self.pitch is None:
            pitch = "-"
        elif self.pitch.found:
            pitch = (f"{self.pitch.verdict} ({self.pitch.case}; theta'(0) = "
                     f"{self.pitch.slope:.6g}, amplitude "
                     f"{math.degrees(self.pitch.amplitude):.4g} deg)")
        else:
            rel = self.pitch.aligned_release
            pitch = ("no periodic libration about the aligned attitude; released aligned at the "
                     "orbit rate it " + (f"tumbles after {rel.tumble_orbit:.4g} orbits"
                                         if rel.tumbles else
                                         f"stays within {math.degrees(rel.max_amplitude):.3g} "
                                         f"deg over {rel.orbits} orbits"))
        return [("motion", self.motion),
                ("e, k1, k3 (K)", f"{fmt(self.e)}, {fmt(self.k1)}, {fmt(self.k3)} "
                                  f"({fmt(self.K)})"),
                ("pitch", pitch),
                ("|roll-yaw multipliers|", mu),
                ("roll-yaw", self.roll_yaw_verdict), ("verdict", self.verdict)]

    def to_dict(self):
        return {"e": self.e, "k1": self.k1, "k3": self.k3, "K": self.K,
                "moments": None if self.moments is None else list(self.moments),
                "pitch": None if self.pitch is None else self.pitch.to_dict(),
                "roll_yaw_multipliers": None if self.multipliers is None
                else [[float(z.real), float(z.imag)] for z in self.multipliers],
                "roll_yaw_verdict": self.roll_yaw_verdict, "verdict": self.verdict,
                "motion": self.motion, "notes": list(self.notes)}


def _roll_yaw_verdict(mult):
    return "stable" if np.max(np.abs(mult)) <= 1.0 + MULTIPLIER_TOL else "unstable"


def roll_yaw_elliptic(e, k1=None, k3=None, *, inertia=None) -> RollYawElliptic:
    """Roll-yaw Floquet analysis about the periodic pitch libration on an orbit of eccentricity
    ``e`` for the inertia ratios ``k1, k3`` (module docstring), or for the principal moments
    ``inertia = (I1, I2, I3)`` (kg m^2, about a1, a2, a3), which also fix
    ``K = (I1 - I3) / I2`` where the ratios cannot (the thin plate ``k1 = k3 = 1``).

    The pitch libration is the family that is theta = 0 on the circular orbit, followed in e;
    where it does not reach ``e``, :func:`~polhode.stability.elliptic_pitch.pitch_libration`'s
    answer: another libration about the aligned attitude (its ``note`` says so), or a
    :class:`~polhode.stability.elliptic_pitch.NoPitchLibration`, and then no roll-yaw verdict.

    >>> r = roll_yaw_elliptic(0.0, 0.8, 0.6)             # Lagrange region, circular orbit
    >>> r.verdict, bool(np.allclose(np.abs(r.multipliers), 1.0))
    ('stable', True)
    >>> plate = roll_yaw_elliptic(0.1, inertia=[15.0, 16.0, 1.0])   # I2 = I1 + I3
    >>> plate.k1, plate.k3, plate.K, plate.pitch.verdict, plate.roll_yaw_verdict
    (1.0, 1.0, 0.875, 'stable', 'unstable')
    """
    e = _check_e(e)
    k1, k3, K, moments, notes = _ratios(k1, k3, inertia)
    slope = float(family_slopes(e, [K])[0])
    if math.isfinite(slope):
        pitch = pitch_libration(e, K, slope=slope)
    else:
        pitch = pitch_libration(e, K)
    if isinstance(pitch, NoPitchLibration):
        return RollYawElliptic(e, k1, k3, K, pitch, None, None, "no periodic pitch solution",
                               "no periodic pitch solution", moments,
                               "no periodic pitch libration about the aligned attitude to "
                               "linearise roll and yaw about", tuple(notes))
    Z = np.empty((4, 4))
    roll_yaw_monodromy(e, K, k1, k3, pitch.slope, int(math.ceil(STEPS_ORBIT / math.sqrt(1 - e))),
                       Z)
    mult = np.linalg.eigvals(Z)
    ry = _roll_yaw_verdict(mult)
    verdict = "stable" if (ry == "stable" and pitch.verdict == "stable") else "unstable"
    motion = f"roll and yaw about {pitch.motion}"
    if not math.isfinite(slope):
        notes.append("the pitch family from theta = 0 on the circular orbit does not reach this "
                     "eccentricity; roll and yaw are about another libration: " + pitch.note)
    return RollYawElliptic(e, k1, k3, K, pitch, Z, mult, ry, verdict, moments, motion,
                           tuple(notes))
@dataclass(frozen=True, repr=False)
class RollYawChart(Report):
    """The (k1, k3) chart of :func:`roll_yaw_chart` for one eccentricity.

    Attributes
    ----------
    e : float
    k1, k3 : ndarray
        The grid (rows: k3, columns: k1, as Fig. 6.9 is drawn).
    max_multiplier : ndarray (len(k3), len(k1))
        ``max |mu|`` of roll-yaw (NaN without a pitch solution).
    pitch_trace : ndarray
        ``tr M`` of the pitch (judged by
        :func:`~polhode.stability.elliptic_pitch.trace_verdicts`: the circular orbit's
        resonances, ``M = +-I``, are stable).
    verdict : ndarray of int8
        1 stable (pitch and roll-yaw), -1 unstable, -2 no periodic pitch solution (every
        ``|k1|, |k3| < 1`` is a rigid body).
    """

    e: float
    k1: np.ndarray
    k3: np.ndarray
    max_multiplier: np.ndarray
    pitch_trace: np.ndarray
    verdict: np.ndarray

    def _rows(self):
        v = self.verdict
        return [("e", fmt(self.e)), ("grid", f"{len(self.k1)} k1 x {len(self.k3)} k3"),
                ("stable", f"{int(np.sum(v == 1))} points"),
                ("unstable", f"{int(np.sum(v == -1))} points"),
                ("no pitch solution", f"{int(np.sum(v == -2))} points")]

    def to_dict(self):
        return {"e": self.e, "k1": self.k1.tolist(), "k3": self.k3.tolist(),
                "verdict": self.verdict.tolist()}


def roll_yaw_chart(e, k1_values, k3_values) -> RollYawChart:
    """The (k1, k3) stability chart on an orbit of eccentricity ``e``: pitch and roll-yaw
    Floquet verdicts about the periodic pitch libration (compiled, parallel over k3). The
    pitch family is followed from e = 0 on a grid of K and polished by Newton at each point."""
    e = _check_e(e)
    k1 = np.asarray(k1_values, dtype=float)
    k3 = np.asarray(k3_values, dtype=float)
    if k1.ndim != 1 or k3.ndim != 1 or not (np.all(np.abs(k1) < 1) and np.all(np.abs(k3) < 1)):
        raise ValueError("k1_values, k3_values: 1-D grids inside (-1, 1)")
    K_grid = np.linspace(-1.0, 1.0, 801)
    slopes = family_slopes_kept(e, K_grid)          # on disk: the chart's seeds depend on e
    out_slope = np.empty((k3.size, k1.size))
    trace = np.empty((k3.size, k1.size))
    out_Z = np.empty((k3.size, k1.size, 4, 4))
    _chart(e, k1, k3, K_grid, slopes, out_slope, trace, out_Z)
    ok = np.isfinite(out_slope)
    maxmu = np.full(out_slope.shape, np.nan)
    if np.any(ok):
        maxmu[ok] = np.max(np.abs(np.linalg.eigvals(out_Z[ok])), axis=-1)
    verdict = np.full(out_slope.shape, -2, dtype=np.int8)
    K1, K3 = np.meshgrid(k1, k3)
    pitch = trace_verdicts(np.where(ok, trace, np.nan), out_slope, e, (K1 - K3) / (1 - K1 * K3))
    stable = ok & (maxmu <= 1.0 + MULTIPLIER_TOL) & (pitch == 1)
    verdict[ok] = -1
    verdict[stable] = 1
    return RollYawChart(e, k1, k3, maxmu, trace, verdict)
