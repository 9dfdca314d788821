"""Gravity-gradient torque about a spherical planet, on a circular orbit (lecture slides 47-55)
or a Keplerian elliptic one.

Full nonlinear form (slide 53; Hughes, *Spacecraft Attitude Dynamics*, 8.1)::

    M = 3 mu / r^3  c x (I c)        (N m, B components)

``c_B = C_BN a3_N(t)`` the unit vector from the spacecraft to the planet's centre,
``a3_N(t) = [-sin u, 0, cos u]``: the orbit frame A is N at t = 0 and rotates about ``-a2`` by
``u(t)``. On a circular orbit ``u = n t`` and ``3 mu / r^3 = 3 n^2`` with the mean motion
``n = sqrt(mu / R^3)`` (rad/s), so the Earth-pointing equilibrium is ``w = [0, -n, 0]`` at A = B
(slide 55). On an elliptic orbit (:class:`polhode.models.kepler.KeplerOrbit`) ``u = v(t) - v(0)``
and ``r`` follow from Kepler's equation, solved in the kernel at each evaluation
(:func:`polhode.models.kepler.orbit_phase`). The kernels receive ``(a/r)^(3/2) a3_N`` in place of
``a3_N``, so the one torque formula ``3 n^2 c x (I c)`` gives ``3 mu / r^3 c x (I c)`` there.

With the J2 drift (:class:`~polhode.models.kepler.KeplerOrbit` with ``j2 > 0``) the orbit plane
turns, the nadir leaves the N x-z plane, and the right-hand side computes the whole
``(a/r)^(3/2) a3_N(t)`` itself from the drifting elements (:func:`j2_direction`,
:func:`add_torque_j2`).

Parameters (one block): ``MEAN_MOTION`` n, ``ECCENTRICITY`` e, ``MEAN_ANOMALY`` M0 at t = 0,
``COS_V0``, ``SIN_V0`` of the true anomaly at t = 0 (zeros on a circular orbit); with J2 also
the mean-anomaly rate, the argument of perigee and the node with their rates, the inclination's
cosine and sine, and ``N_FROM_ECI`` (3 x 3, row-major) from the equatorial frame to N.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as V
from .._jit import kernel
from ..constants import MU_EARTH, R_EARTH
from ..core.layout import block, structure_elliptic, structure_gg, structure_j2
from .kepler import (
    KeplerOrbit,
    check_clear_of_planet,
    circular_mean_motion,
    eccentric_anomaly,
    orbit_frame,
    orbit_phase,
)
from .rigid_body import mat3_times
from .time_scales import TimeScales

(MEAN_MOTION, ECCENTRICITY, MEAN_ANOMALY, COS_V0, SIN_V0, MEAN_ANOMALY_RATE, ARGP, ARGP_RATE,
 RAAN, RAAN_RATE, COS_I, SIN_I, N_FROM_ECI, SIZE) = block(
    mean_motion=1, eccentricity=1, mean_anomaly=1, cos_v0=1, sin_v0=1, mean_anomaly_rate=1,
    argp=1, argp_rate=1, raan=1, raan_rate=1, cos_i=1, sin_i=1, n_from_eci=9)


@dataclass(frozen=True)
class CircularOrbit:
    """A circular orbit of radius ``radius`` (m) about a spherical planet (slides 47-48).

    ``mu`` (m^3/s^2) defaults to Earth's, ``planet_radius`` (m) to Earth's equatorial radius; the
    orbit must clear the planet. ``mean_motion`` n = sqrt(mu / R^3) (rad/s).
    """

    radius: float
    mu: float = MU_EARTH
    planet_radius: float = R_EARTH

    def __post_init__(self):
        object.__setattr__(self, "radius", V.scalar(self.radius, "orbit.radius", positive=True))
        object.__setattr__(self, "mu", V.scalar(self.mu, "orbit.mu", positive=True))
        object.__setattr__(self, "planet_radius",
                           V.scalar(self.planet_radius, "orbit.planet_radius", nonnegative=True))
        check_clear_of_planet(self.radius, self.planet_radius, "orbit.radius")
        n = self.mean_motion
        if not (0.0 < n < math.inf and 0.0 < 3.0 * n * n < math.inf):
            raise ValueError(f"orbit.radius: {self.radius:g} m with mu = {self.mu:g} m^3/s^2 "
                             f"gives a mean motion n = {n:g} rad/s whose 3 n^2 (the "
                             "gravity-gradient scale) is not a positive finite number")

    @property
    def mean_motion(self) -> float:
        """n = sqrt(mu / R^3), rad/s."""
        return circular_mean_motion(self.mu, self.radius)

    @property
    def period(self) -> float:
        """Orbital period 2 pi / n, s."""
        return 2.0 * math.pi / self.mean_motion

    @property
    def eccentricity(self) -> float:
        """0: the circular orbit (shared with :class:`~polhode.models.kepler.KeplerOrbit`)."""
        return 0.0

    def time_scales(self) -> TimeScales:
        """Its time scale (:mod:`polhode.models.time_scales`): the orbit frame's fastest rate,
        :attr:`peak_rate` (rad/s), which the attitude follows in an Earth-pointing motion."""
        return TimeScales(self.peak_rate)

    @property
    def peak_rate(self) -> float:
        """The orbit frame's rate, n (rad/s)."""
        return self.mean_motion

    def angle(self, t) -> np.ndarray:
        """``u(t) = n t``, rad: how far the orbit frame has turned since t = 0."""
        return np.asarray(t, dtype=float) * self.mean_motion

    def frame_NA(self, t) -> np.ndarray:
        """``C_NA(t)`` (n, 3, 3): the orbit frame in N components (a rotation about -a2)."""
        return orbit_frame(self.angle(t))


@dataclass(frozen=True)
class GravityGradient:
    """Gravity-gradient torque, full nonlinear form (slide 53): ``M = 3 mu / r^3 c x (I c)``,
    ``c`` the unit vector from the spacecraft to the planet's centre in body axes, on a
    :class:`CircularOrbit` (``3 mu / r^3 = 3 n^2``) or a
    :class:`~polhode.models.kepler.KeplerOrbit`. The inertial frame N is the orbit frame A at
    t = 0 (see docs/conventions.md)."""

    orbit: CircularOrbit | KeplerOrbit

    def __post_init__(self):
        if not isinstance(self.orbit, (CircularOrbit, KeplerOrbit)):
            raise ValueError("gravity_gradient.orbit: expected a polhode.CircularOrbit or a "
                             "polhode.KeplerOrbit")

    @property
    def elliptic(self) -> bool:
        """True on an elliptic orbit (e > 0): the model's structure then says so."""
        return self.orbit.eccentricity > 0.0

    def rotated(self, R):
        """Unchanged by a change of body axes (the orbit is given in N)."""
        return self


def pack(gravity_gradient, fpar, o):
    """Write the block at ``o`` (zeros without gravity gradient; e, M0 and v0 zeros on a
    circular orbit)."""
    fpar[o:o + SIZE] = 0.0
    if gravity_gradient is None:
        return
    orbit = gravity_gradient.orbit
    fpar[o + MEAN_MOTION] = orbit.mean_motion
    if isinstance(orbit, KeplerOrbit):
        fpar[o + ECCENTRICITY] = orbit.eccentricity
        fpar[o + MEAN_ANOMALY] = orbit.mean_anomaly
        fpar[o + COS_V0] = math.cos(orbit.true_anomaly)
        fpar[o + SIN_V0] = math.sin(orbit.true_anomaly)
        if orbit.j2 > 0.0:
            fpar[o + MEAN_ANOMALY_RATE] = orbit.mean_anomaly_rate
            fpar[o + ARGP] = orbit.argument_of_perigee
            fpar[o + ARGP_RATE] = orbit.perigee_rate
            fpar[o + RAAN] = orbit.raan
            fpar[o + RAAN_RATE] = orbit.raan_rate
            fpar[o + COS_I] = math.cos(orbit.inclination)
            fpar[o + SIN_I] = math.sin(orbit.inclination)
            fpar[o + N_FROM_ECI:o + N_FROM_ECI + 9] = orbit.n_from_eci().ravel()


@kernel(inline="always")
def elliptic_phase(fpar, o, t):
    """``(sin u, cos u, a / r)`` at time t on the elliptic orbit of the block at ``o``
    (:func:`polhode.models.kepler.orbit_phase`)."""
    return orbit_phase(fpar[o + ECCENTRICITY], fpar[o + MEAN_ANOMALY] + fpar[o + MEAN_MOTION] * t,
                       fpar[o + COS_V0], fpar[o + SIN_V0])


@kernel(inline="always")
def elliptic_direction(fpar, o, t):
    """``(a/r)^(3/2) a3_N(t)``, components 1 and 3: the scaled direction to the planet's centre
    on an elliptic orbit (module docstring)."""
    su, cu, ar = elliptic_phase(fpar, o, t)
    s = ar * math.sqrt(ar)
    return -s * su, s * cu


@kernel(inline="always")
def j2_direction(fpar, o, t):
    """``(a/r)^(3/2) a3_N(t)``, all three N components, on an orbit drifting under J2: Kepler's
    equation at the mean anomaly ``M0 + M' t``, the argument of latitude ``argp(t) + v``, the
    node ``raan(t)``, the nadir ``-r_hat`` in the equatorial frame, then ``N_FROM_ECI``."""
    e = fpar[o + ECCENTRICITY]
    E = eccentric_anomaly(fpar[o + MEAN_ANOMALY] + fpar[o + MEAN_ANOMALY_RATE] * t, e)
    cE = math.cos(E)
    sE = math.sin(E)
    d = 1.0 - e * cE
    cv = (cE - e) / d
    sv = math.sqrt((1.0 - e) * (1.0 + e)) * sE / d
    w = fpar[o + ARGP] + fpar[o + ARGP_RATE] * t
    cw = math.cos(w)
    sw = math.sin(w)
    cu = cv * cw - sv * sw
    su = sv * cw + cv * sw
    node = fpar[o + RAAN] + fpar[o + RAAN_RATE] * t
    cO = math.cos(node)
    sO = math.sin(node)
    ci = fpar[o + COS_I]
    si = fpar[o + SIN_I]
    x = -(cO * cu - sO * su * ci)
    y = -(sO * cu + cO * su * ci)
    z = -(su * si)
    k = o + N_FROM_ECI
    s = (1.0 / d) * math.sqrt(1.0 / d)
    return (s * (fpar[k] * x + fpar[k + 1] * y + fpar[k + 2] * z),
            s * (fpar[k + 3] * x + fpar[k + 4] * y + fpar[k + 5] * z),
            s * (fpar[k + 6] * x + fpar[k + 7] * y + fpar[k + 8] * z))


@kernel(inline="always")
def add_torque_j2(fpar, o, inertia, diagonal, r00, r01, r02, r10, r11, r12, r20, r21, r22, t,
                  m1, m2, m3):
    """:func:`add_torque` with the three-component nadir of :func:`j2_direction` at time t."""
    d1, d2, d3 = j2_direction(fpar, o, t)
    c1 = r00 * d1 + r10 * d2 + r20 * d3
    c2 = r01 * d1 + r11 * d2 + r21 * d3
    c3 = r02 * d1 + r12 * d2 + r22 * d3
    ic1, ic2, ic3 = mat3_times(fpar, inertia, diagonal, c1, c2, c3)
    n = fpar[o + MEAN_MOTION]
    k = 3.0 * n * n
    m1 += k * (c2 * ic3 - c3 * ic2)
    m2 += k * (c3 * ic1 - c1 * ic3)
    m3 += k * (c1 * ic2 - c2 * ic1)
    return m1, m2, m3


@kernel(inline="always")
def orbit_direction(fpar, o, structure, t):
    """``(an1, an3)``: the N components 1 and 3 of ``a3_N(t) = [-sin nt, 0, cos nt]``, the unit
    vector to the planet's centre, on a circular orbit; ``(a/r)^(3/2) a3_N(t)`` on an elliptic
    one (:func:`elliptic_direction`); zeros without gravity gradient."""
    if structure_gg(structure) != 0:
        if structure_j2(structure) != 0:
            return 0.0, 0.0                        # the right-hand side computes it
        if structure_elliptic(structure) != 0:
            return elliptic_direction(fpar, o, t)
        n = fpar[o + MEAN_MOTION]
        return -np.sin(n * t), np.cos(n * t)
    return 0.0, 0.0


@kernel(inline="always")
def add_torque(fpar, o, inertia, diagonal, r00, r01, r02, r20, r21, r22, an1, an3, m1, m2, m3):
    """``m + 3 n^2 c x (I c)`` with ``c = C_BN a3_N``, ``a3_N = [an1, 0, an3]`` (scaled by
    ``(a/r)^(3/2)`` on an elliptic orbit), ``C_BN = R^T``
    (rows 0 and 2 of R suffice since a3_N has no second component); the inertia tensor at
    ``fpar[inertia:]`` (``diagonal``: only its diagonal is read). N m, B components."""
    n = fpar[o + MEAN_MOTION]
    c1 = r00 * an1 + r20 * an3
    c2 = r01 * an1 + r21 * an3
    c3 = r02 * an1 + r22 * an3
    ic1, ic2, ic3 = mat3_times(fpar, inertia, diagonal, c1, c2, c3)
    k = 3.0 * n * n
    m1 += k * (c2 * ic3 - c3 * ic2)
    m2 += k * (c3 * ic1 - c1 * ic3)
    m3 += k * (c1 * ic2 - c2 * ic1)
    return m1, m2, m3
