"""Pitch libration of a gravity-gradient satellite on an elliptic orbit: the periodic solutions,
their Floquet multipliers and the stability chart in the (e, K) plane.

**The equation** (planar pitch; Beletsky, *Motion of an Artificial Satellite about its Center of
Mass*, 1966, ch. 2; Modi & Brereton, "Periodic solutions associated with the gravity-gradient-
oriented system", AIAA J. 7(7), 1969). The body's axis 2 stays along the orbit frame's a2
(minus the orbit normal), and ``theta`` is the pitch angle about a2 from the orbit frame (the
lecture's pitch, the middle angle of ``euler("321", relative_to="orbit")``). With the true
anomaly ``v`` as the independent variable, ``' = d/dv``:

    (1 + e cos v) theta'' - 2 e sin v (theta' - 1) + 3 K sin theta cos theta = 0,
    K = (I1 - I3) / I2,

I1 about a1 (along the motion), I3 about a3 (nadir). It follows from ``I2 (theta_tt - v_tt) =
-3 mu / r^3 (I1 - I3) sin theta cos theta`` with ``v_t = sqrt(mu/p^3) (1 + e cos v)^2`` and
``mu / r^3 = v_t^2 / (1 + e cos v)``. About the orbit normal (``psi = -theta``) it is Modi &
Brereton's ``... - 2 e sin v (psi' + 1) ...``: the forcing term's sign follows the pitch axis.
At e = 0 it is the lecture's pitch equation ``theta'' + 3 K sin theta cos theta = 0`` (slide 56:
the libration frequency ``sqrt(3 K) n``, stable for I1 > I3).

**Hamiltonian form.** With ``rho = 1 + e cos v`` and ``p = rho^2 (theta' - 1)``:
``theta' = 1 + p / rho^2``, ``p' = -3 K rho sin theta cos theta``, i.e.
``H(theta, p, v) = p + p^2 / (2 rho^2) + (3 K rho / 2) sin^2 theta``. polhode integrates it by a
symplectic splitting of the extended phase space into ``p + p^2/(2 rho^2)`` (v held: theta
drifts) and ``(3 K rho / 2) sin^2 theta + p_v`` (theta held: v advances and p takes the exact
integral of ``rho``), composed to 4th order (Yoshida, Phys. Lett. A 150, 1990; Hairer, Lubich &
Wanner, *Geometric Numerical Integration*, 2006, II.4). Each substep is exact and area-
preserving, so the monodromy matrix has ``det M = 1`` to round-off (Liouville's theorem holds
for the discrete map too), the property the Floquet verdict relies on.

**Periodic solutions.** The equation is invariant under ``(v, theta) -> (-v, -theta)``, so an
odd solution with ``theta(0) = theta(pi) = 0`` is 2 pi-periodic (a libration; the tumbling
solutions with ``theta(pi) = j pi`` are not sought). polhode finds them by
shooting on the slope ``theta'(0)``. The family that is ``theta = 0`` at e = 0 is followed in e by
continuation (:func:`pitch_chart`). All odd solutions for one (e, K) are found from a scan of
slopes (:func:`pitch_periodic_solutions`), about ``theta(0) = 0`` and about ``theta(0) = pi/2``
(the equilibrium of the other axis, stable for K < 0).

**Floquet verdict.** ``M`` maps ``(dtheta, dp)`` over one period, ``det M = 1``, and the
multipliers are the roots of ``mu^2 - tr(M) mu + 1 = 0``. For ``|tr M| < 2`` they lie on the
unit circle (linearly stable, an elliptic point of the Poincare map). For ``|tr M| > 2`` one of
them has ``|mu| > 1`` (unstable). ``tr M = +2`` and ``-2`` bound the resonance tongues, which grow
from ``sqrt(3 K) = j / 2`` at e = 0 (K = 1/12, 1/3, 3/4). At ``|tr M| = 2`` the double multiplier
``s = +-1`` is stable when ``M = s I`` (semisimple: every motion comes back after one or two
periods; the circular orbit's resonances, where the tongues have zero width) and unstable when
``M != s I`` (a Jordan block, parabolic: the perturbation grows linearly, on a tongue's boundary)
(Yakubovich & Starzhinskii, *Linear Differential Equations with Periodic Coefficients*, 1975,
ch. III; Arnold, *Mathematical Methods of Classical Mechanics*, 1989, sec. 25).

:func:`monodromy_verdict` decides near ``|tr M| = 2`` with the integration error ``err`` of
``M``'s entries, estimated by repeating the computation with twice the steps (4th order, so the
error of the coarse one is ``16/15`` of their difference). With ``N = M - s I`` and the exact
monodromy ``M + E`` (``|E_ij| <= err``, ``det (M + E) = 1``), ``s tr(M + E) - 2 = -det(N + E)``
lies within ``u = 4 |N| err + 2 err^2`` of ``-det N`` (``|N| = max |N_ij|``): that sign decides
(elliptic or hyperbolic) where it exceeds u; ``|N| <= 8 err`` is ``M = s I`` within the error
(resonant: stable); otherwise the double multiplier is a Jordan block (parabolic: unstable).

**Which motion.** A :class:`PitchSolution` is about one periodic motion: its ``motion`` field
says which (centre, slope at perigee, amplitude). The attitude *released* aligned with the orbit
frame at the orbit rate is another motion (``theta(0) = 0``, ``theta'(0) = 0``), periodic only on
the circular orbit; :func:`aligned_release` follows it and says whether and when it tumbles.
Where no libration about the aligned attitude is found, :func:`pitch_libration` returns a
:class:`NoPitchLibration`: the periodic solutions that do exist, with their verdicts, and the
aligned release.
"""
from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _validate as V
from ..integrators.pitch_splitting import chart as _chart
from ..integrators.pitch_splitting import monodromy, release, shoot, steps_for
from ._common import Report, fmt

#: ``| |tr M| - 2 |`` above this decides by the trace alone (the trace's integration error is
#: below 1e-8 relative, ``tests/test_elliptic_pitch.py``); within it, :func:`monodromy_verdict`.
TRACE_TOL = 1e-6
#: ``max |M - s I| <= RESONANCE_FACTOR * err`` is ``M = s I`` within the integration error.
RESONANCE_FACTOR = 8.0
#: The smallest integration error assumed for a monodromy's entries (round-off over a period).
ROUND_OFF = 1e-13
#: The cases of :func:`monodromy_verdict` and the verdict of each.
CASES = {"elliptic": "stable", "resonant": "stable", "hyperbolic": "unstable",
         "parabolic": "unstable"}


def _multipliers(trace):
    """The roots of ``mu^2 - trace mu + 1``."""
    d = np.sqrt(complex(trace * trace - 4.0))
    return np.array([(trace + d) / 2, (trace - d) / 2])


def monodromy_verdict(M, err) -> tuple[str, str]:
    """``(verdict, case)`` of a 2 x 2 monodromy with ``det M = 1`` whose entries are known to
    ``err`` (module docstring, "Floquet verdict"). ``case``: "elliptic" (``|tr M| < 2``,
    distinct multipliers on the unit circle), "resonant" (``M = +-I`` within the error: a
    semisimple double multiplier), "hyperbolic" (``|tr M| > 2``) or "parabolic" (a double
    multiplier +-1 with ``M != +-I``: a Jordan block, linear growth); ``verdict``: "stable" for
    the first two, "unstable" for the others.

    >>> monodromy_verdict(np.eye(2), 1e-9), monodromy_verdict([[1.0, 0.5], [0.0, 1.0]], 1e-9)
    (('stable', 'resonant'), ('unstable', 'parabolic'))
    >>> c, s = math.cos(1e-4), math.sin(1e-4)              # a rotation by 1e-4 rad: tr = 2 - 1e-8
    >>> monodromy_verdict([[c, s], [-s, c]], 1e-9)
    ('stable', 'elliptic')
    """
    M = np.asarray(M, dtype=float)
    tr = float(M[0, 0] + M[1, 1])
    if not (np.all(np.isfinite(M)) and math.isfinite(err)):
        raise ValueError(f"M: a finite monodromy and error are needed, got tr M = {tr!r}, "
                         f"err = {err!r}")
    s = 1.0 if tr >= 0.0 else -1.0
    tau = s * tr - 2.0
    if tau < -TRACE_TOL:
        return "stable", "elliptic"
    if tau > TRACE_TOL:
        return "unstable", "hyperbolic"
    E = max(float(err), ROUND_OFF * max(1.0, float(np.max(np.abs(M)))))
    N = M - s * np.eye(2)
    nu = float(np.max(np.abs(N)))
    if nu <= RESONANCE_FACTOR * E:
        return "stable", "resonant"
    d = float(N[0, 0] * N[1, 1] - N[0, 1] * N[1, 0])   # s tr(M) - 2 = -det N (det M = 1)
    u = 4.0 * nu * E + 2.0 * E * E
    if d > u:
        return "stable", "elliptic"
    if d < -u:
        return "unstable", "hyperbolic"
    return "unstable", "parabolic"


def _check(e, K):
    e = V.scalar(e, "e", nonnegative=True)
    if not e < 1.0:
        raise ValueError(f"e: the eccentricity must be in [0, 1), got {e:g}")
    K = V.scalar(K, "K")
    if not -1.0 <= K <= 1.0:
        raise ValueError(f"K: (I1 - I3) / I2 lies in [-1, 1] for any rigid body (the triangle "
                         f"inequality), got {K:g}")
    return e, K


def _centre_text(center):
    if center == 0.0:
        return "about the aligned attitude (theta = 0, principal axes along the orbit frame)"
    if abs(center - 0.5 * math.pi) < 1e-12:
        return "about theta = 90 deg (axis 1 towards nadir)"
    return f"about theta = {math.degrees(center):.4g} deg"


def _motion_text(center, slope, amplitude):
    if amplitude == 0.0 and slope == 0.0:
        return (f"the pitch equilibrium {_centre_text(center)}, at rest in the orbit frame (the "
                "circular orbit's periodic motion)")
    return (f"the 2 pi-periodic pitch libration {_centre_text(center)} with theta'(0) = "
            f"{slope:.6g} at perigee (d theta / d v), amplitude {math.degrees(amplitude):.4g} deg")


@dataclass(frozen=True, repr=False)
class PitchSolution(Report):
    """A 2 pi-periodic pitch libration (module docstring), SI units and radians.

    Attributes
    ----------
    e, K : float
        Eccentricity and ``(I1 - I3) / I2``.
    center : float
        ``theta(0)``: 0 (about the orbit frame) or pi/2 (axis 1 towards nadir).
    slope : float
        ``theta'(0) = d theta / d v`` at perigee.
    amplitude : float
        ``max |theta - center|`` over the period, rad.
    monodromy : ndarray (2, 2)
        The linearised map of ``(theta, p)`` over one period (``p = rho^2 (theta' - 1)``).
    trace, determinant : float
        ``tr M`` and ``det M`` (1 to round-off).
    multipliers : ndarray (2,) complex
        Floquet multipliers.
    residual : float
        ``|theta(2 pi) - theta(0)| + |theta'(2 pi) - theta'(0)|``.
    verdict : str
        "stable" or "unstable" (:func:`monodromy_verdict`).
    case : str
        "elliptic", "resonant" (``M = +-I``, stable), "hyperbolic" or "parabolic" (a Jordan
        block, unstable).
    monodromy_error : float
        The integration error of ``M``'s entries (twice the steps, module docstring).
    motion : str
        Which motion this is about: the periodic libration with its centre, slope at perigee and
        amplitude (not the attitude released aligned with the orbit frame: see
        :func:`aligned_release`).
    note : str
        How it was found, where that is not shooting from the slope asked for ("" otherwise).
    found : bool
        True (a :class:`NoPitchLibration` has False).
    """

    e: float
    K: float
    center: float
    slope: float
    amplitude: float
    monodromy: np.ndarray
    trace: float
    determinant: float
    multipliers: np.ndarray
    residual: float
    verdict: str
    case: str = ""
    monodromy_error: float = 0.0
    motion: str = ""
    note: str = ""

    found = True

    def _rows(self):
        rows = [("motion", self.motion),
                ("e, K", f"{fmt(self.e)}, {fmt(self.K)}"),
                ("theta(0), theta'(0)", f"{fmt(self.center)}, {fmt(self.slope)}"),
                ("amplitude", f"{math.degrees(self.amplitude):.4g} deg"),
                ("tr M, det M", f"{fmt(self.trace)}, {fmt(self.determinant)}"),
                ("|multipliers|", ", ".join(fmt(abs(m)) for m in self.multipliers)),
                ("verdict", f"{self.verdict} ({_CASE_TEXT.get(self.case, self.case)})")]
        if self.note:
            rows.append(("note", self.note))
        return rows

    def to_dict(self):
        return {"found": True, "e": self.e, "K": self.K, "center": self.center,
                "slope": self.slope, "amplitude": self.amplitude,
                "monodromy": self.monodromy.tolist(), "trace": self.trace,
                "determinant": self.determinant,
                "multipliers": [[float(z.real), float(z.imag)] for z in self.multipliers],
                "residual": self.residual, "verdict": self.verdict, "case": self.case,
                "monodromy_error": self.monodromy_error, "motion": self.motion,
                "note": self.note}


_CASE_TEXT = {"elliptic": "|tr M| < 2: multipliers on the unit circle",
              "resonant": "|tr M| = 2 with M = +-I: a semisimple double multiplier",
              "hyperbolic": "|tr M| > 2: a multiplier outside the unit circle",
              "parabolic": "|tr M| = 2 with M != +-I: a Jordan block, linear growth"}


def _monodromy_at(center, slope, e, K, n_half):
    m = np.empty((2, 2))
    r_th, r_slope, amp = monodromy(center, slope, e, K, n_half, m)
    return m, float(abs(r_th) + abs(r_slope)), float(amp)


def _error(center, slope, e, K, n_half, m):
    """The error of ``m`` (the monodromy with ``n_half`` steps about the periodic solution
    through ``slope``): 16/15 of its largest difference from the one with twice the steps about
    that step count's periodic solution."""
    fine = shoot(center, slope, e, K, 2 * n_half, np.empty((2, 2)))
    if not math.isfinite(fine):
        fine = slope
    m2, _, _ = _monodromy_at(center, fine, e, K, 2 * n_half)
    return 16.0 / 15.0 * float(np.max(np.abs(m - m2)))


def _solution(center, slope, e, K, n_half, note=""):
    m, residual, amp = _monodromy_at(center, slope, e, K, n_half)
    tr = float(m[0, 0] + m[1, 1])
    err = _error(center, slope, e, K, n_half, m)
    if not (math.isfinite(tr) and math.isfinite(err)):
        raise ValueError(f"slope: the monodromy about theta'(0) = {slope:g} at e = {e:g}, "
                         f"K = {K:g} is not finite (tr M = {tr!r})")
    verdict, case = monodromy_verdict(m, err)
    return PitchSolution(e, K, center, float(slope), amp, m, tr, float(np.linalg.det(m)),
                         _multipliers(tr), residual, verdict, case, err,
                         _motion_text(center, float(slope), amp), note)


def pitch_libration(e, K, slope=0.0, center=0.0) -> PitchSolution | NoPitchLibration:
    """The odd 2 pi-periodic pitch solution about ``center`` (0 or pi/2) nearest the starting
    ``slope`` (``theta'(0)``), with its Floquet multipliers and verdict (module docstring).

    Where shooting from ``slope`` does not converge, the solutions found by
    :func:`pitch_periodic_solutions` decide: the libration about ``center`` of amplitude under
    90 deg nearest ``slope`` (with a ``note`` saying so), or, where there is none, a
    :class:`NoPitchLibration` (``found`` False): no libration about that attitude, the periodic
    solutions that exist with their verdicts, and the motion released there at the orbit rate
    (:func:`aligned_release`).

    >>> s = pitch_libration(0.0, 0.5)                 # circular: theta = 0, frequency sqrt(1.5)
    >>> s.slope, abs(s.trace - 2 * math.cos(2 * math.pi * 1.5 ** 0.5)) < 1e-7
    (0.0, True)
    >>> pitch_libration(0.0, 1 / 3).verdict, pitch_libration(0.0, 1 / 3).case  # M = I: stable
    ('stable', 'resonant')
    >>> r = pitch_libration(0.6, 0.871875)           # a 3U CubeSat (module docstring): none
    >>> r.found, r.verdict, r.aligned_release.tumbles
    (False, 'no libration', True)
    """
    e, K = _check(e, K)
    center = V.scalar(center, "center")
    slope = V.scalar(slope, "slope")
    n_half = steps_for(e)
    found = shoot(center, slope, e, K, n_half, np.empty((2, 2)))
    if math.isfinite(found):
        return _solution(center, found, e, K, n_half)
    others = pitch_periodic_solutions(e, K)
    near = [s for s in others if s.center == center and s.amplitude < 0.5 * math.pi]
    if near:
        best = min(near, key=lambda s: abs(s.slope - slope))
        return _solution(center, best.slope, e, K, n_half,
                         note=f"shooting from theta'(0) = {slope:g} did not converge; this is "
                              f"the libration about theta(0) = {center:g} nearest it among "
                              f"those found from {len(SCAN_SLOPES)} starting slopes")
    return _no_libration(e, K, center, slope, others)


SCAN_SLOPES = np.linspace(-3.0, 3.0, 121)


def pitch_periodic_solutions(e, K, slopes=SCAN_SLOPES) -> list[PitchSolution]:
    """Every odd 2 pi-periodic solution found by shooting from each slope of ``slopes`` (default
    :data:`SCAN_SLOPES`, -3 to 3), about
    theta = 0 and about theta = pi/2, without duplicates (slopes equal to 1e-8), sorted by centre
    and slope. Solutions that shooting from none of the slopes reaches are not found."""
    e, K = _check(e, K)
    n_half = steps_for(e)
    m = np.empty((2, 2))
    out: list[PitchSolution] = []
    for center in (0.0, 0.5 * math.pi):
        found: list[float] = []
        for s0 in np.asarray(slopes, dtype=float):
            s = shoot(center, float(s0), e, K, n_half, m)
            if math.isfinite(s) and all(abs(s - f) > 1e-8 for f in found):
                found.append(s)
        out += [_solution(center, s, e, K, n_half) for s in sorted(found)]
    return out


# ------------------------------------------------------------------------- the aligned release

#: Orbits :func:`aligned_release` follows by default.
RELEASE_ORBITS = 100


@dataclass(frozen=True, repr=False)
class AlignedRelease(Report):
    """The planar pitch motion released at ``theta = center`` at the orbit rate (``theta' = 0``:
    the body turning with the orbit frame) at the true anomaly ``true_anomaly``, from
    :func:`aligned_release`. Radians; orbits are time over the orbital period.

    Attributes
    ----------
    e, K, center, true_anomaly : float
        The orbit, ``(I1 - I3) / I2``, the attitude released (0: aligned with the orbit frame)
        and where (0: perigee), rad.
    limit : float
        ``|theta - center|`` above this is a tumble, rad (default 90 deg).
    orbits : int
        The orbits followed (the motion stops at the first tumble).
    tumbles : bool
        Whether ``|theta - center|`` exceeded ``limit`` within ``orbits``.
    tumble_orbit : float or None
        When it first did, in orbital periods of time after the release (the mean anomaly
        travelled over 2 pi); None if it did not.
    tumble_true_anomaly : float or None
        The true anomaly travelled by then, rad.
    max_amplitude : float
        ``max |theta - center|`` over the motion followed (to the tumble), rad.
    max_per_orbit : ndarray
        ``max |theta - center|`` over each orbit followed (in true anomaly from the release).
    motion, verdict : str
        Which motion this is (text), and "tumbles" or "bounded" (within ``limit`` over
        ``orbits``).
    """

    e: float
    K: float
    center: float
    true_anomaly: float
    limit: float
    orbits: int
    tumbles: bool
    tumble_orbit: float | None
    tumble_true_anomaly: float | None
    max_amplitude: float
    max_per_orbit: np.ndarray
    motion: str
    verdict: str

    def _rows(self):
        if self.tumbles:
            what = (f"tumbles: |theta| exceeds {math.degrees(self.limit):.4g} deg after "
                    f"{self.tumble_orbit:.4g} orbits")
        else:
            what = (f"bounded: |theta| stays within {math.degrees(self.max_amplitude):.4g} deg "
                    f"(< {math.degrees(self.limit):.4g}) over {self.orbits} orbits")
        return [("motion", self.motion), ("e, K", f"{fmt(self.e)}, {fmt(self.K)}"),
                ("verdict", what)]

    def to_dict(self):
        return {"e": self.e, "K": self.K, "center": self.center,
                "true_anomaly": self.true_anomaly, "limit": self.limit, "orbits": self.orbits,
                "tumbles": self.tumbles, "tumble_orbit": self.tumble_orbit,
                "tumble_true_anomaly": self.tumble_true_anomaly,
                "max_amplitude": self.max_amplitude,
                "max_per_orbit": self.max_per_orbit.tolist(), "motion": self.motion,
                "verdict": self.verdict}


def aligned_release(e, K, *, orbits=RELEASE_ORBITS, limit=0.5 * math.pi, center=0.0,
                    true_anomaly=0.0) -> AlignedRelease:
    """Follow the planar pitch motion released at ``theta = center`` (0: principal axes along
    the orbit frame) at the orbit rate (``theta' = d theta / d v = 0``: body rate
    ``omega_2 = -dv/dt``, turning with the orbit frame), at the true anomaly ``true_anomaly``
    (0: perigee), for up to ``orbits`` orbits, and say whether and when ``|theta - center|``
    first exceeds ``limit`` (rad, default 90 deg: the body has turned past the local
    horizontal, it tumbles).

    The motion is that of the pitch equation of the module docstring (the orbit plane is
    invariant: a body released in it with no roll or yaw stays in it), integrated by the same
    symplectic splitting in steps of ``pi / steps_for(e)`` of true anomaly; the crossing is
    interpolated between the step ends. ``tests/test_elliptic_verdicts.py`` checks it against
    scipy's DOP853 and against ``polhode.simulate`` of the full 3-D model.

    >>> r = aligned_release(0.3, 0.871875)      # a 3U CubeSat I = (0.30, 0.32, 0.021) kg m^2
    >>> r.tumbles, round(r.tumble_orbit, 2)
    (True, 3.19)
    >>> aligned_release(0.0, 0.5).verdict       # circular: the release is the equilibrium
    'bounded'
    """
    from ..models.kepler import mean_from_true
    e, K = _check(e, K)
    center = V.scalar(center, "center")
    v0 = V.scalar(true_anomaly, "true_anomaly")
    limit = V.scalar(limit, "limit", positive=True)
    if isinstance(orbits, bool) or not isinstance(orbits, (int, np.integer)) or orbits < 1:
        raise ValueError(f"orbits: a whole number of orbits >= 1, got {orbits!r}")
    n_half = steps_for(e)
    largest = np.zeros(int(orbits))
    dv, done = release(center, 0.0, v0, e, K, n_half, int(orbits), limit, largest)
    largest = largest[:done].copy()
    tumbles = dv >= 0.0
    t_orbit = None
    if tumbles:
        t_orbit = float((mean_from_true(v0 + dv, e) - mean_from_true(v0, e)) / (2.0 * math.pi))
    where = "perigee" if v0 == 0.0 else f"true anomaly {math.degrees(v0):.4g} deg"
    motion = (f"the pitch released {_centre_text(center)} at the orbit rate (theta' = 0) at "
              f"{where}")
    return AlignedRelease(e, K, center, v0, limit, int(orbits), bool(tumbles), t_orbit,
                          float(dv) if tumbles else None, float(np.max(largest)), largest,
                          motion, "tumbles" if tumbles else "bounded")


# ------------------------------------------------------------------------- no libration

@dataclass(frozen=True, repr=False)
class NoPitchLibration(Report):
    """The verdict where no periodic libration about an attitude exists (none found): what
    :func:`pitch_libration` returns instead of a :class:`PitchSolution`.

    Attributes
    ----------
    e, K, center : float
        The orbit, ``(I1 - I3) / I2`` and the attitude asked about (0: aligned with the orbit
        frame).
    slope : float
        The starting slope from which shooting did not converge.
    verdict : str
        "no libration".
    family_end : float or None
        For ``center = 0``: the largest eccentricity to which the family that is theta = 0 on
        the circular orbit was continued (steps of :data:`FAMILY_STEP`; it ends at a fold); None
        for another centre.
    solutions : tuple of PitchSolution
        The odd periodic solutions that do exist (:func:`pitch_periodic_solutions`, both
        centres), each with its verdict; about ``center`` only ones of amplitude >= 90 deg.
    aligned_release : AlignedRelease
        The motion released at ``center`` at the orbit rate at perigee.
    motion, summary : str
        Which motion the verdict is about, and the verdict in words.
    found : bool
        False.
    """

    e: float
    K: float
    center: float
    slope: float
    verdict: str
    family_end: float | None
    solutions: tuple
    aligned_release: AlignedRelease
    motion: str
    summary: str

    found = False

    def _rows(self):
        rows = [("motion", self.motion), ("e, K", f"{fmt(self.e)}, {fmt(self.K)}"),
                ("verdict", self.summary)]
        if self.family_end is not None:
            rows.append(("family from theta = 0 (e = 0)", f"ends near e = {self.family_end:.4g}"))
        rows.append(("released aligned", self.aligned_release._rows()[-1][1]))
        for s in self.solutions:
            rows.append(("other periodic solution",
                         f"theta(0) = {math.degrees(s.center):.4g} deg, theta'(0) = "
                         f"{s.slope:.5g}, amplitude {math.degrees(s.amplitude):.4g} deg: "
                         f"{s.verdict} (max |mu| = {fmt(max(abs(m) for m in s.multipliers))})"))
        return rows

    def to_dict(self):
        return {"found": False, "e": self.e, "K": self.K, "center": self.center,
                "slope": self.slope, "verdict": self.verdict, "family_end": self.family_end,
                "solutions": [s.to_dict() for s in self.solutions],
                "aligned_release": self.aligned_release.to_dict(), "motion": self.motion,
                "summary": self.summary}


def _family_end(e, K):
    """The last eccentricity of the continuation grid of :func:`family_slopes` the family from
    theta = 0 reached (None if it reaches ``e``)."""
    grid = np.linspace(0.0, e, max(2, int(math.ceil(e / FAMILY_STEP)) + 1))
    path = pitch_chart(grid, [K])
    alive = np.isfinite(path.slope[:, 0])
    if alive.all():
        return None
    return float(grid[np.argmin(alive) - 1]) if alive[0] else 0.0


def _no_libration(e, K, center, slope, others=None):
    if others is None:
        others = pitch_periodic_solutions(e, K)
    rel = aligned_release(e, K, center=center)
    end = _family_end(e, K) if center == 0.0 else None
    n_unstable = sum(s.verdict == "unstable" for s in others)
    if rel.tumbles:
        fate = f"released there at the orbit rate it tumbles after {rel.tumble_orbit:.3g} orbits"
    else:
        fate = (f"released there at the orbit rate it stays within "
                f"{math.degrees(rel.max_amplitude):.3g} deg over {rel.orbits} orbits")
    summary = (f"no periodic libration {_centre_text(center)} (none of amplitude under 90 deg "
               f"found by shooting from "
               f"{len(SCAN_SLOPES)} slopes in [{SCAN_SLOPES[0]:g}, {SCAN_SLOPES[-1]:g}]"
               + ("" if end is None else f"; the family from the circular orbit ends near "
                                         f"e = {end:.3g}")
               + f"); {fate}; {len(others)} other periodic solutions found, {n_unstable} of "
               f"them unstable")
    motion = (f"the pitch {_centre_text(center)}: the periodic librations about it, and the "
              "motion released there at the orbit rate at perigee")
    return NoPitchLibration(e, K, center, float(slope), "no libration", end, tuple(others),
                            rel, motion, summary)


@dataclass(frozen=True, repr=False)
class PitchChart(Report):
    """The (e, K) chart of :func:`pitch_chart`.

    Attributes
    ----------
    e, K : ndarray
        The grid (rows: e, columns: K).
    slope, trace, amplitude : ndarray (len(e), len(K))
        The family's ``theta'(0)``, ``tr M`` and amplitude (rad); NaN where it was not
        continued (beyond a fold of the family, near a resonance).
    verdict : ndarray of int8
        1 stable (including the resonances of the circular orbit, where ``M = +-I``), -1
        unstable, 0 parabolic (``|tr M| = 2`` with ``M != +-I``: unstable, linear growth), -2 no
        solution of the family (:func:`trace_verdicts`).
    """

    e: np.ndarray
    K: np.ndarray
    slope: np.ndarray
    trace: np.ndarray
    amplitude: np.ndarray
    verdict: np.ndarray

    def _rows(self):
        v = self.verdict
        return [("grid", f"{len(self.e)} e x {len(self.K)} K"),
                ("stable", f"{int(np.sum(v == 1))} points"),
                ("unstable", f"{int(np.sum(v == -1))} points"),
                ("no solution of the family", f"{int(np.sum(v == -2))} points")]

    def to_dict(self):
        # (ignore: numpy's stub leaves None out of ArrayLike; np.where takes it, as an object
        # array, so that a non-finite trace becomes null)
        return {"e": self.e.tolist(), "K": self.K.tolist(),
                "trace": np.where(np.isfinite(self.trace), self.trace, None).tolist(),  # type: ignore[call-overload]
                "verdict": self.verdict.tolist()}


def pitch_chart(e_values, K_values) -> PitchChart:
    """The stability chart of the pitch family that is ``theta = 0`` at e = 0, over a grid of
    eccentricities (``e_values``, increasing from 0 or near it, each < 1) and inertia ratios
    ``K_values`` in [-1, 1]: the family continued in e for each K (compiled, parallel over K)."""
    e = np.asarray(e_values, dtype=float)
    K = np.asarray(K_values, dtype=float)
    if e.ndim != 1 or K.ndim != 1 or e.size == 0 or K.size == 0:
        raise ValueError("e_values, K_values: non-empty 1-D grids")
    if not (np.all(np.isfinite(e)) and e.min() >= 0.0 and e.max() < 1.0
            and np.all(np.diff(e) > 0)):
        raise ValueError("e_values: increasing eccentricities in [0, 1)")
    if not (np.all(np.isfinite(K)) and K.min() >= -1.0 and K.max() <= 1.0):
        raise ValueError("K_values: inertia ratios (I1 - I3) / I2 in [-1, 1]")
    shape = (e.size, K.size)
    slope, trace, amp = np.empty(shape), np.empty(shape), np.empty(shape)
    _chart(e, K, slope, trace, amp)
    verdict = trace_verdicts(trace, slope, e[:, None], K[None, :])
    return PitchChart(e, K, slope, trace, amp, verdict)


#: The chart code of each case of :func:`monodromy_verdict`.
_CODES = {"elliptic": 1, "resonant": 1, "hyperbolic": -1, "parabolic": 0}


def trace_verdicts(trace, slope, e, K) -> np.ndarray:
    """Chart codes (int8) from the pitch family's ``tr M`` and slope (arrays of one shape; ``e``
    and ``K`` broadcast to it): 1 stable, -1 unstable, 0 parabolic (a Jordan block: unstable,
    linear growth), -2 no solution (NaN trace). Within :data:`TRACE_TOL` of ``|tr M| = 2`` the
    monodromy is recomputed there and judged by :func:`monodromy_verdict` (at e = 0 these are
    the resonances ``sqrt(3 K) = j / 2``, where ``M = +-I``: stable)."""
    trace = np.asarray(trace, dtype=float)
    e, K = np.broadcast_arrays(np.asarray(e, float), np.asarray(K, float), trace)[:2]
    verdict = np.full(trace.shape, -2, dtype=np.int8)
    ok = np.isfinite(trace)
    verdict[ok & (np.abs(trace) < 2.0 - TRACE_TOL)] = 1
    verdict[ok & (np.abs(trace) > 2.0 + TRACE_TOL)] = -1
    for idx in zip(*np.nonzero(ok & (np.abs(np.abs(trace) - 2.0) <= TRACE_TOL)), strict=True):
        ee, kk = float(e[idx]), float(K[idx])
        n_half = steps_for(ee)
        m, _, _ = _monodromy_at(0.0, float(slope[idx]), ee, kk, n_half)
        err = _error(0.0, float(slope[idx]), ee, kk, n_half, m)
        verdict[idx] = _CODES[monodromy_verdict(m, err)[1]]
    return verdict


#: Eccentricity step of the continuation that follows the family from e = 0 (:func:`family_slopes`).
FAMILY_STEP = 0.005


def family_slopes(e, K_values) -> np.ndarray:
    """``theta'(0)`` of the family that is theta = 0 at e = 0, followed in steps of
    :data:`FAMILY_STEP` from the circular orbit to ``e`` for each K of ``K_values`` (NaN where
    it ends before e; zeros at e = 0)."""
    K = np.atleast_1d(np.asarray(K_values, dtype=float))
    if e == 0.0:
        return np.zeros(K.shape)
    path = pitch_chart(np.linspace(0.0, e, max(2, int(math.ceil(e / FAMILY_STEP)) + 1)), K)
    return np.ascontiguousarray(path.slope[-1])


def family_slopes_kept(e, K_values) -> np.ndarray:
    """:func:`family_slopes`, kept on disk beside the compiled kernels (one ``.npy`` file per
    ``(e, K_values)`` under :func:`polhode._kernel_cache.cache_dir`, keyed also on this module's
    source, so that a change of the continuation recomputes it): the (k1, k3) chart of an
    elliptic orbit depends on ``e`` alone, and its continuation is most of an elliptic
    report's time (9 s for the chart's 801 values at e = 0.3 on two cores); iterating on a
    design's inertia on the same orbit reads it back. The same numbers bit for bit; an
    unwritable or damaged file is recomputed."""
    from .._kernel_cache import cache_dir
    K = np.ascontiguousarray(np.atleast_1d(np.asarray(K_values, dtype=float)))
    h = hashlib.sha256(Path(__file__).read_bytes())
    h.update(np.float64(e).tobytes() + K.tobytes())
    path = None
    try:
        path = cache_dir() / "results" / f"family-slopes-{h.hexdigest()[:24]}.npy"
        out = np.load(path)
        if out.shape == K.shape and out.dtype == np.float64:
            return out
    except (OSError, ValueError, RuntimeError):
        pass
    out = family_slopes(e, K)
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            with open(tmp, "wb") as f:
                np.save(f, out)
            os.replace(tmp, path)
        except OSError:
            pass
    return out
