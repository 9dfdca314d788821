"""Gravity-gradient torque on a circular orbit about a spherical planet (lecture slides 47-55).

Full nonlinear form (slide 53; Hughes, *Spacecraft Attitude Dynamics*, 8.1)::

    M = 3 n^2 c x (I c)        (N m, B components)

``c_B = C_BN a3_N(t)`` the unit vector from the spacecraft to the planet's centre,
``a3_N(t) = [-sin nt, 0, cos nt]``: the orbit frame A is N at t = 0 and rotates about ``-a2``
at the mean motion ``n = sqrt(mu / R^3)`` (rad/s), so the Earth-pointing equilibrium is
``w = [0, -n, 0]`` at A = B (slide 55). Parameters (one block): ``MEAN_MOTION`` n.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as V
from .._jit import kernel
from ..constants import MU_EARTH, R_EARTH
from ..core.layout import block, structure_gg
from .rigid_body import mat3_times

MEAN_MOTION, SIZE = block(mean_motion=1)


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


@dataclass(frozen=True)
class GravityGradient:
    """Gravity-gradient torque on a circular orbit, full nonlinear form (slide 53):
    ``M = 3 n^2 c x (I c)``, ``c`` the unit vector from the spacecraft to the planet's centre in
    body axes. The inertial frame N is the orbit frame A at t = 0 (see docs/conventions.md)."""

    orbit: CircularOrbit

    def __post_init__(self):
        if not isinstance(self.orbit, CircularOrbit):
            raise ValueError("gravity_gradient.orbit: expected a polhode.CircularOrbit")

    def rotated(self, R):
        """Unchanged by a change of body axes (the orbit is given in N)."""
        return self


def pack(gravity_gradient, fpar, o):
    """Write the block at ``o`` (the mean motion; 0 without gravity gradient)."""
    fpar[o + MEAN_MOTION] = 0.0 if gravity_gradient is None else gravity_gradient.orbit.mean_motion


@kernel(inline="always")
def orbit_direction(fpar, o, structure, t):
    """``(an1, an3)``: the N components 1 and 3 of ``a3_N(t) = [-sin nt, 0, cos nt]``, the unit
    vector to the planet's centre (zeros without gravity gradient)."""
    if structure_gg(structure) != 0:
        n = fpar[o + MEAN_MOTION]
        return -np.sin(n * t), np.cos(n * t)
    return 0.0, 0.0


@kernel(inline="always")
def add_torque(fpar, o, inertia, diagonal, r00, r01, r02, r20, r21, r22, an1, an3, m1, m2, m3):
    """``m + 3 n^2 c x (I c)`` with ``c = C_BN a3_N``, ``a3_N = [an1, 0, an3]``, ``C_BN = R^T``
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
