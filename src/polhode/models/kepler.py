"""Keplerian elliptic orbits about a spherical planet: Kepler's equation, the true anomaly and the
orbit frame (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., 2013, 2.2-2.3;
Battin, *An Introduction to the Mathematics and Methods of Astrodynamics*, 1999, ch. 4).

With semi-major axis ``a`` (m), eccentricity ``e`` (0 <= e < 1) and ``mu`` (m^3/s^2):

* mean motion ``n = sqrt(mu / a^3)`` (rad/s), mean anomaly ``M(t) = M0 + n t``;
* Kepler's equation ``E - e sin E = M`` for the eccentric anomaly ``E``;
* ``r / a = 1 - e cos E``, ``cos v = (cos E - e) / (1 - e cos E)``,
  ``sin v = sqrt(1 - e^2) sin E / (1 - e cos E)`` (true anomaly ``v``, 0 at perigee);
* the true-anomaly rate ``v' = n (1 + e cos v)^2 / (1 - e^2)^(3/2)``.

**Kepler's equation** (:func:`eccentric_anomaly`, compiled; no Python call per step). M is
reduced to [-pi, pi]. The iteration starts from Danby's ``E0 = M + 0.85 e sign(sin M)`` (Danby,
*Fundamentals of Celestial Mechanics*, 1988, 6.6) and uses Halley's method (cubic convergence)
until the correction is below 4 ulp of pi, at most 12 iterations. Converged in at most 6 for every
``e <= 0.999`` (``tests/test_kepler.py``: a grid of 2e5 (e, M) against bisection).
The result's residual ``|E - e sin E - M|`` is a few ulp of pi. Near perigee on a very
eccentric orbit E is ill-conditioned (``dE/dM = a / r``, 100 at e = 0.99), and its error is
that residual times ``a / r``: about 1e-13 rad at e = 0.99, the conditioning of the problem, not
of the method.

**J2 secular drift** (optional, ``j2 > 0``): the orbit plane and the perigee turn at the
secular rates of the planet's oblateness (Vallado 9.6, eqs. 9-41; Kozai 1959), with
``p = a (1 - e^2)`` and ``f = J2 (R / p)^2``::

    raan'  = -3/2 n f cos i,     argp' = 3/4 n f (4 - 5 sin^2 i),
    M'     = n (1 + 3/4 f sqrt(1 - e^2) (2 - 3 sin^2 i)),

so the orbit frame follows the drifting orbit (inclination ``i``, node ``raan`` and argument of
perigee at t = 0 in the planet's equatorial frame). The torque stays the point-mass one; its J2
part, ``O(J2 (R/r)^2)`` of it, is neglected. The kernels then compute the nadir in all three
N components from the drifting elements.

The **orbit frame** A (slides 47-48, docs/conventions.md): a1 along the local horizontal in the
direction of motion, a3 to the planet's centre (nadir), a2 = a3 x a1, minus the orbit normal.
The inertial frame N is A at t = 0, so A turns about ``-a2`` by the angle ``u(t) = v(t) - v(0)``;
on a circular orbit ``u = n t``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as V
from .._jit import kernel
from ..constants import J2_EARTH, MU_EARTH, R_EARTH
from .time_scales import TimeScales

#: Halley's method stops when its correction is below this (rad): 4 ulp of pi.
KEPLER_TOL = 4.0 * math.ulp(math.pi)
KEPLER_MAX_ITERATIONS = 12
#: The largest eccentricity accepted (the solver and its tests cover e <= 0.999).
MAX_ECCENTRICITY = 0.999


def circular_mean_motion(mu, radius):
    """Mean motion ``n = sqrt(mu / R^3)`` (rad/s) of a circular orbit of radius ``R`` (m) about
    a body of gravitational parameter ``mu`` (m^3/s^2); ``sqrt(mu / R) / R`` where ``R^3``
    leaves the float range (R > 5.6e102 m)."""
    try:
        return math.sqrt(mu / radius ** 3)
    except OverflowError:
        return math.sqrt(mu / radius) / radius


def check_clear_of_planet(radius, planet_radius, name):
    """The one orbit-radius rule of polhode (API, command line and files): a circular orbit of
    radius ``radius`` (m) must clear the planet (``radius > planet_radius``). ``name`` is the
    field or option the radius came from. The error says what the number probably meant: a
    small one (under 100 km) kilometres typed as metres, a larger one an altitude."""
    if radius > planet_radius:
        return
    if 0.0 < radius < 100e3 and radius * 1e3 > planet_radius:
        hint = (f"; lengths are in metres: {radius:g} km is {radius * 1e3:g} m (write "
                f"'{radius:g}km' in a file or on the command line)")
    elif radius > 0.0:
        hint = (f"; if {radius / 1e3:g} km is the altitude, the radius is "
                f"{planet_radius + radius:g} m (give it as the altitude)")
    else:
        hint = ""
    raise ValueError(f"{name}: the orbit radius {radius:g} m is not above the planet's surface "
                     f"(planet_radius = {planet_radius:g} m){hint}")


def check_perigee(a, e, planet_radius, name):
    """The perigee ``a (1 - e)`` (m) must clear the planet; ``name`` is the field blamed."""
    rp = a * (1.0 - e)
    if not rp > planet_radius:
        raise ValueError(f"{name}: with a = {a / 1e3:g} km and e = {e:g} the perigee "
                         f"a (1 - e) = {rp / 1e3:g} km is not above the planet's surface "
                         f"(planet_radius = {planet_radius / 1e3:g} km); lower the eccentricity "
                         "or raise the semi-major axis")


#: The keys that give an orbit's size and shape (:func:`orbit_size_and_shape`); each face names
#: them its own way (``orbit.perigee_altitude`` in a file, ``--perigee-altitude`` on the command
#: line).
ORBIT_KEYS = ("altitude", "radius", "semi_major_axis", "mean_motion", "perigee_altitude",
              "apogee_altitude", "eccentricity")


def orbit_size_and_shape(given, planet_radius=R_EARTH, mu=MU_EARTH, names=None):
    """The semi-major axis ``a`` (m) and eccentricity ``e`` of an orbit given in one of the ways
    polhode accepts: the one rule of the orbit files (:func:`polhode.spacecraft_tables.orbit`)
    and the command line (``polhode stability gravity-gradient``).

    ``given`` maps keys of :data:`ORBIT_KEYS` to values in SI (m, rad/s; None is absent);
    ``names`` maps them to the names that messages use (default: the keys), and ``"table"`` to
    the name of the whole (a file's ``orbit``), which heads the errors of a mixture of keys
    (else their names do). Accepted:

    * a circular orbit: exactly one of ``altitude`` (above ``planet_radius``), ``radius``,
      ``semi_major_axis`` (m) or ``mean_motion`` (rad/s, ``a = (mu / n^2)^(1/3)``), with no
      eccentricity or ``eccentricity = 0``;
    * an elliptic orbit: ``perigee_altitude`` with ``eccentricity``
      (``a = (planet_radius + h_p) / (1 - e)``); ``perigee_altitude`` with ``apogee_altitude``
      (``a = planet_radius + (h_p + h_a) / 2``, ``e = (h_a - h_p) / (2 a)``); or
      ``semi_major_axis`` (or ``mean_motion``) with ``eccentricity``.

    ``altitude`` and ``radius`` are a circular orbit's: with a nonzero eccentricity they are
    refused (is it the perigee's or the mean distance?), and so is every other mixture. The
    eccentricity lies in ``[0, MAX_ECCENTRICITY]`` and the perigee ``a (1 - e)`` above
    ``planet_radius`` (m). Every error is a ``ValueError`` naming the keys and the rule.

    >>> a, e = orbit_size_and_shape({"perigee_altitude": 500e3, "apogee_altitude": 2500e3})
    >>> round(a), round(e, 6)
    (7878137, 0.126934)
    >>> orbit_size_and_shape({"altitude": 700e3, "eccentricity": 0.1})
    Traceback (most recent call last):
    ...
    ValueError: altitude: the altitude of a circular orbit; with eccentricity = 0.1 give
    perigee_altitude with eccentricity, perigee_altitude and apogee_altitude, or
    semi_major_axis with eccentricity
    """
    def N(key):
        return key if names is None else names.get(key, key)

    g = {k: V.scalar(v, N(k)) for k, v in given.items() if v is not None}
    unknown = sorted(set(g) - set(ORBIT_KEYS))
    if unknown:
        raise ValueError(f"{', '.join(N(k) for k in unknown)}: not a key of an orbit's size "
                         f"and shape ({', '.join(N(k) for k in ORBIT_KEYS)})")
    R = V.scalar(planet_radius, "planet_radius", nonnegative=True)
    mu = V.scalar(mu, "mu", positive=True)
    ways = (f"{N('perigee_altitude')} with {N('eccentricity')}, {N('perigee_altitude')} and "
            f"{N('apogee_altitude')}, or {N('semi_major_axis')} with {N('eccentricity')}")
    e = g.get("eccentricity")
    if e is not None and not 0.0 <= e <= MAX_ECCENTRICITY:
        raise ValueError(f"{N('eccentricity')}: an orbit's eccentricity lies in 0 <= e <= "
                         f"{MAX_ECCENTRICITY} (polhode's limit), got {e:g}")
    sizes = [k for k in ("altitude", "radius", "semi_major_axis", "mean_motion") if k in g]
    apsides = [k for k in ("perigee_altitude", "apogee_altitude") if k in g]
    def mixed(keys, rule):
        head = N("table") if names is not None and "table" in names else ", ".join(map(N, keys))
        return ValueError(f"{head}: {rule} one of {N('altitude')}, {N('radius')}, "
                          f"{N('semi_major_axis')} or {N('mean_motion')} for a circular orbit, "
                          f"or {ways}; got {', '.join(map(N, keys)) or 'none'}")

    if sizes and apsides:
        raise mixed(sizes + apsides, "give the orbit one way:")
    if "apogee_altitude" in g:
        if "perigee_altitude" not in g or e is not None:
            raise ValueError(f"{N('apogee_altitude')}: give it with {N('perigee_altitude')} and "
                             f"without {N('eccentricity')} (accepted: {ways})")
        hp, ha = g["perigee_altitude"], g["apogee_altitude"]
        _check_perigee_altitude(hp, R, N("perigee_altitude"))
        if ha < hp:
            raise ValueError(f"{N('apogee_altitude')}: must be >= {N('perigee_altitude')}, got "
                             f"{ha / 1e3:g} km < {hp / 1e3:g} km")
        rp, ra = R + hp, R + ha
        a, e = 0.5 * (rp + ra), (ra - rp) / (ra + rp)
    elif "perigee_altitude" in g:
        if e is None:
            raise ValueError(f"{N('perigee_altitude')}: give {N('eccentricity')} or "
                             f"{N('apogee_altitude')} with it")
        hp = g["perigee_altitude"]
        _check_perigee_altitude(hp, R, N("perigee_altitude"))
        a = (R + hp) / (1.0 - e)
    else:
        if len(sizes) != 1:
            raise mixed(sizes, "give exactly")
        key = sizes[0]
        e = 0.0 if e is None else e
        if key in ("altitude", "radius") and e > 0.0:
            what = "altitude" if key == "altitude" else "radius"
            raise ValueError(f"{N(key)}: the {what} of a circular orbit; with "
                             f"{N('eccentricity')} = {e:g} give {ways}")
        x = g[key]
        if key == "altitude":
            if not x > 0.0:
                raise ValueError(f"{N(key)}: the orbit radius planet_radius + altitude = "
                                 f"{(R + x) / 1e3:g} km is not above the planet's surface "
                                 f"(altitude > 0, planet_radius = {R / 1e3:g} km), got "
                                 f"{x / 1e3:g} km")
            a = R + x
        elif key == "mean_motion":
            if not x > 0.0:
                raise ValueError(f"{N(key)}: must be > 0, got {x:g} rad/s")
            a = (mu / (x * x)) ** (1.0 / 3.0)
        else:
            a = x
        if not math.isfinite(a):
            raise ValueError(f"{N(key)}: the semi-major axis {a:g} m is not finite")
        check_clear_of_planet(a, R, N(key))
        if e > 0.0:
            check_perigee(a, e, R, N("eccentricity"))
    if not (math.isfinite(a) and a > 0.0):
        raise ValueError(f"{N('perigee_altitude')}: the semi-major axis {a:g} m is not a "
                         "positive finite number")
    return a, e


_API_NAMES = {k: f"orbit.{k}" for k in ORBIT_KEYS}


def _check_perigee_altitude(hp, planet_radius, name):
    """The perigee altitude ``hp`` (m) must be above the surface (the perigee clear of it)."""
    if not hp > 0.0:
        raise ValueError(f"{name}: the perigee must be above the planet's surface (perigee "
                         f"altitude > 0, planet_radius = {planet_radius / 1e3:g} km), got "
                         f"{hp / 1e3:g} km")


@kernel
def eccentric_anomaly(M, e):
    """The eccentric anomaly ``E`` (rad, in [-pi, pi]) with ``E - e sin E = M`` (module
    docstring: Danby's start, Halley's method), for 0 <= e < 1 and any finite M (rad)."""
    two_pi = 2.0 * math.pi
    m = M - two_pi * math.floor(M / two_pi + 0.5)          # in [-pi, pi]
    if e == 0.0:
        return m
    E = m + (0.85 * e if math.sin(m) >= 0.0 else -0.85 * e)
    for _ in range(KEPLER_MAX_ITERATIONS):
        s = e * math.sin(E)
        c = e * math.cos(E)
        f = E - s - m
        fp = 1.0 - c
        d = f / fp
        d = f / (fp - 0.5 * d * s)                           # Halley: f'' = e sin E
        E -= d
        if abs(d) < KEPLER_TOL:
            break
    return E


@kernel
def orbit_phase(e, mean_anomaly, cos_v0, sin_v0):
    """``(sin u, cos u, a / r)`` at mean anomaly ``mean_anomaly``: ``u = v - v0`` the angle the
    orbit frame has turned since t = 0 (``(cos, sin)(v0)`` given), ``a / r = 1 / (1 - e cos E)``."""
    E = eccentric_anomaly(mean_anomaly, e)
    cE = math.cos(E)
    sE = math.sin(E)
    d = 1.0 - e * cE                                         # r / a
    cv = (cE - e) / d
    sv = math.sqrt((1.0 - e) * (1.0 + e)) * sE / d
    return sv * cos_v0 - cv * sin_v0, cv * cos_v0 + sv * sin_v0, 1.0 / d


def orbit_frame(angle) -> np.ndarray:
    """``C_NA`` (..., 3, 3) of an orbit frame turned about ``-a2`` by ``angle`` (rad) from N:
    columns a1 (local horizontal, along the motion), a2 (minus the orbit normal), a3 (nadir)."""
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    C = np.zeros(a.shape + (3, 3))
    C[..., 0, 0] = c
    C[..., 0, 2] = -s
    C[..., 1, 1] = 1.0
    C[..., 2, 0] = s
    C[..., 2, 2] = c
    return C


def mean_from_true(v, e):
    """Mean anomaly (rad) of the true anomaly ``v`` (rad) on an orbit of eccentricity ``e``:
    ``E = 2 atan2(sqrt(1 - e) sin(v/2), sqrt(1 + e) cos(v/2))``, ``M = E - e sin E``; M has the
    same whole number of turns as v."""
    v = np.asarray(v, dtype=float)
    turns = np.floor(v / (2 * np.pi) + 0.5)
    w = v - 2 * np.pi * turns
    E = 2.0 * np.arctan2(np.sqrt(1.0 - e) * np.sin(0.5 * w), np.sqrt(1.0 + e) * np.cos(0.5 * w))
    return E - e * np.sin(E) + 2 * np.pi * turns


def true_from_mean(M, e):
    """True anomaly (rad) at mean anomaly ``M`` (rad), continuous: it has the same whole number of
    turns as M (numpy, through the compiled :func:`eccentric_anomaly`)."""
    M = np.asarray(M, dtype=float)
    E = np.vectorize(eccentric_anomaly, otypes=[float])(M, float(e))
    v = 2.0 * np.arctan2(np.sqrt(1.0 + e) * np.sin(0.5 * E), np.sqrt(1.0 - e) * np.cos(0.5 * E))
    return v + 2 * np.pi * np.floor(M / (2 * np.pi) + 0.5)


@dataclass(frozen=True)
class KeplerOrbit:
    """A Keplerian elliptic orbit about a spherical planet (module docstring).
    ``KeplerOrbit.from_altitudes(perigee, apogee)`` builds one from perigee and apogee altitudes.

    Parameters
    ----------
    semi_major_axis : float
        ``a``, m, > 0.
    eccentricity : float
        ``e``, 0 <= e <= 0.999 (e = 0 is the circular orbit of radius a).
    true_anomaly : float
        True anomaly at t = 0, rad (0: at perigee).
    mu : float
        Gravitational parameter, m^3/s^2 (Earth's by default).
    planet_radius : float
        m (Earth's equatorial radius by default); the perigee ``a (1 - e)`` must clear it.
    inclination, raan, argument_of_perigee : float
        rad, the orbit's orientation in the planet's equatorial frame at t = 0 (used with J2).
    j2 : float
        The planet's J2 (0: no drift; ``polhode.constants.J2_EARTH`` for the Earth).
    """

    semi_major_axis: float
    eccentricity: float
    true_anomaly: float = 0.0
    mu: float = MU_EARTH
    planet_radius: float = R_EARTH
    inclination: float = 0.0
    raan: float = 0.0
    argument_of_perigee: float = 0.0
    j2: float = 0.0

    def __post_init__(self):
        a = V.scalar(self.semi_major_axis, "orbit.semi_major_axis", positive=True)
        e = V.scalar(self.eccentricity, "orbit.eccentricity", nonnegative=True)
        if not e <= MAX_ECCENTRICITY:
            raise ValueError(f"orbit.eccentricity: an elliptic orbit needs 0 <= e <= "
                             f"{MAX_ECCENTRICITY}, got {e:g}")
        object.__setattr__(self, "semi_major_axis", a)
        object.__setattr__(self, "eccentricity", e)
        object.__setattr__(self, "true_anomaly", V.scalar(self.true_anomaly, "orbit.true_anomaly"))
        object.__setattr__(self, "mu", V.scalar(self.mu, "orbit.mu", positive=True))
        object.__setattr__(self, "planet_radius",
                           V.scalar(self.planet_radius, "orbit.planet_radius", nonnegative=True))
        inc = V.scalar(self.inclination, "orbit.inclination")
        if not 0.0 <= inc <= math.pi:
            raise ValueError(f"orbit.inclination: in [0, pi] rad (0 to 180 deg), got {inc:g}")
        object.__setattr__(self, "inclination", inc)
        object.__setattr__(self, "raan", V.scalar(self.raan, "orbit.raan"))
        object.__setattr__(self, "argument_of_perigee",
                           V.scalar(self.argument_of_perigee, "orbit.argument_of_perigee"))
        j2 = self.j2
        if j2 is True:
            j2 = J2_EARTH
        object.__setattr__(self, "j2", V.scalar(j2, "orbit.j2", nonnegative=True))
        check_clear_of_planet(a, self.planet_radius, "orbit.semi_major_axis")
        check_perigee(a, e, self.planet_radius, "orbit.eccentricity")
        n = self.mean_motion
        peak = 3.0 * self.peak_rate ** 2 / (1.0 - e)
        if not (0.0 < n < math.inf and 0.0 < peak < math.inf):
            raise ValueError(f"orbit.semi_major_axis: {a:g} m with mu = {self.mu:g} m^3/s^2 "
                             f"gives a mean motion n = {n:g} rad/s whose gravity-gradient scale "
                             "is not a positive finite number")

    @classmethod
    def from_altitudes(cls, perigee_altitude, apogee_altitude, true_anomaly=0.0, mu=MU_EARTH,
                       planet_radius=R_EARTH):
        """The orbit with perigee and apogee altitudes (m) above ``planet_radius``
        (:func:`orbit_size_and_shape`)."""
        a, e = orbit_size_and_shape({"perigee_altitude": perigee_altitude,
                                     "apogee_altitude": apogee_altitude}, planet_radius, mu,
                                    _API_NAMES)
        return cls(a, e, true_anomaly, mu, planet_radius)

    @classmethod
    def from_perigee_altitude(cls, perigee_altitude, eccentricity, true_anomaly=0.0,
                              mu=MU_EARTH, planet_radius=R_EARTH):
        """The orbit with the perigee altitude (m) above ``planet_radius`` and the eccentricity
        (:func:`orbit_size_and_shape`): ``a = (planet_radius + perigee_altitude) / (1 - e)``."""
        a, e = orbit_size_and_shape({"perigee_altitude": perigee_altitude,
                                     "eccentricity": eccentricity}, planet_radius, mu,
                                    _API_NAMES)
        return cls(a, e, true_anomaly, mu, planet_radius)

    @property
    def mean_motion(self) -> float:
        """n = sqrt(mu / a^3), rad/s."""
        return circular_mean_motion(self.mu, self.semi_major_axis)

    @property
    def period(self) -> float:
        """Orbital period 2 pi / n, s."""
        return 2.0 * math.pi / self.mean_motion

    @property
    def perigee_radius(self) -> float:
        """a (1 - e), m."""
        return self.semi_major_axis * (1.0 - self.eccentricity)

    @property
    def apogee_radius(self) -> float:
        """a (1 + e), m."""
        return self.semi_major_axis * (1.0 + self.eccentricity)

    def time_scales(self) -> TimeScales:
        """Its time scale (:mod:`polhode.models.time_scales`): the orbit frame's fastest rate,
        :attr:`peak_rate` (rad/s), which the attitude follows in an Earth-pointing motion."""
        return TimeScales(self.peak_rate)

    @property
    def peak_rate(self) -> float:
        """The true-anomaly rate at perigee, ``n (1 + e)^2 / (1 - e^2)^(3/2)``, rad/s."""
        e = self.eccentricity
        return self.mean_motion * (1.0 + e) ** 2 / ((1.0 - e) * (1.0 + e)) ** 1.5

    @property
    def mean_anomaly(self) -> float:
        """Mean anomaly at t = 0, rad."""
        return float(mean_from_true(self.true_anomaly, self.eccentricity))

    def _j2f(self):
        e = self.eccentricity
        p = self.semi_major_axis * (1.0 - e) * (1.0 + e)
        return self.j2 * (self.planet_radius / p) ** 2

    @property
    def raan_rate(self) -> float:
        """The node's secular rate, ``-3/2 n J2 (R/p)^2 cos i``, rad/s (0 without J2)."""
        return -1.5 * self.mean_motion * self._j2f() * math.cos(self.inclination)

    @property
    def perigee_rate(self) -> float:
        """The perigee's secular rate, ``3/4 n J2 (R/p)^2 (4 - 5 sin^2 i)``, rad/s."""
        s2 = math.sin(self.inclination) ** 2
        return 0.75 * self.mean_motion * self._j2f() * (4.0 - 5.0 * s2)

    @property
    def mean_anomaly_rate(self) -> float:
        """``n (1 + 3/4 J2 (R/p)^2 sqrt(1 - e^2) (2 - 3 sin^2 i))``, rad/s (n without J2)."""
        e = self.eccentricity
        s2 = math.sin(self.inclination) ** 2
        return self.mean_motion * (1.0 + 0.75 * self._j2f() * math.sqrt((1 - e) * (1 + e))
                                   * (2.0 - 3.0 * s2))

    def true_anomaly_at(self, t) -> np.ndarray:
        """True anomaly v(t), rad, continuous in t (s)."""
        return true_from_mean(self.mean_anomaly + self.mean_anomaly_rate * np.asarray(t, float),
                              self.eccentricity) + (self.true_anomaly
                                                    - float(true_from_mean(self.mean_anomaly,
                                                                           self.eccentricity)))

    def angle(self, t) -> np.ndarray:
        """``u(t) = v(t) - v(0)``, rad: how far the orbit frame has turned since t = 0 (about
        -a2; with J2 the plane drifts as well: use :meth:`frame_NA`)."""
        return self.true_anomaly_at(t) - self.true_anomaly

    def _frame_eci(self, t):
        """``[a1 a2 a3]`` (n, 3, 3) in the planet's equatorial frame at times t."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        v = self.true_anomaly_at(t)
        u = self.argument_of_perigee + self.perigee_rate * t + v
        O = self.raan + self.raan_rate * t
        ci, si = math.cos(self.inclination), math.sin(self.inclination)
        r = np.stack([np.cos(O) * np.cos(u) - np.sin(O) * np.sin(u) * ci,
                      np.sin(O) * np.cos(u) + np.cos(O) * np.sin(u) * ci,
                      np.sin(u) * si], axis=-1)
        hn = np.stack([np.sin(O) * si, -np.cos(O) * si, np.full_like(O, ci)], axis=-1)
        a3, a2 = -r, -hn
        a1 = np.cross(a2, a3)
        return np.stack([a1, a2, a3], axis=-1)

    def frame_NA(self, t) -> np.ndarray:
        """``C_NA(t)`` (n, 3, 3): the orbit frame A in N (= A at t = 0) components, columns a1,
        a2, a3. Without J2 a rotation about -a2 by :meth:`angle`; with J2 from the drifting
        elements (module docstring)."""
        if self.j2 == 0.0:
            return orbit_frame(self.angle(t))
        F = self._frame_eci(t)
        F0 = self._frame_eci(0.0)[0]
        return np.einsum("ji,njk->nik", F0, F)

    def n_from_eci(self) -> np.ndarray:
        """``C_N,ECI`` (3, 3): planet-equatorial components to N components."""
        return self._frame_eci(0.0)[0].T

    def radius_at(self, t) -> np.ndarray:
        """r(t) = a (1 - e^2) / (1 + e cos v), m."""
        e = self.eccentricity
        return self.semi_major_axis * (1 - e * e) / (1 + e * np.cos(self.true_anomaly_at(t)))

    def rate_at(self, t) -> np.ndarray:
        """The true-anomaly rate v'(t), rad/s (module docstring)."""
        e = self.eccentricity
        return (self.mean_motion * (1 + e * np.cos(self.true_anomaly_at(t))) ** 2
                / ((1.0 - e) * (1.0 + e)) ** 1.5)
