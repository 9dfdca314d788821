"""A spinning axisymmetric satellite in a circular orbit, its spin axis on the orbit normal
(Thomson, "Spin stabilization of attitude against gravity torque", J. Astronaut. Sci. 9, 1962;
Kane, Likins & Levinson, *Spacecraft Dynamics*, 1983, 3.4; Hughes, *Spacecraft Attitude
Dynamics*, 1986, 9.4).

**The reduction.** The body is axisymmetric about b2 (transverse moment ``I``, axial ``J``). It
spins at the absolute rate ``s`` about the orbit normal, and ``sigma = s / n`` (``sigma = 1``:
the body turns once per orbit and is at rest in the orbit frame). Because the inertia is the same
in every frame that follows the symmetry axis, the motion of the axis is that of a *platform*
``diag(I, J, I)`` at rest in the orbit frame carrying a wheel of momentum
``h = J n (1 - sigma)`` along a2. That is the momentum-bias satellite of
:mod:`polhode.stability.momentum_bias` with ``I1 = I3 = I``, ``I2 = J``, so ``k1 = k3 = k = J/I -
1`` and ``a = b = (J/I)(1 - sigma)``::

    x^2 + B x + C = 0,  B = 1 + 3k + k^2 - 2 a k + a^2,  C = (4k - a)(k - a),   x = s^2/n^2,

and the axis is (linearly) stable iff ``B > 0``, ``C > 0`` and ``B^2 - 4C > 0``. The spin itself
needs no condition, because the gravity-gradient torque about the symmetry axis is zero. At
``sigma = 1`` this is slide 57 with ``k1 = k3``.

Checks (``tests/test_spinning_satellite.py``):

* the reduction against :func:`polhode.stability.linearize` of the platform-and-wheel model
  (the full compiled model), which is a constant-coefficient system;
* the verdicts against the nonlinear simulation of the *spinning rigid body itself*, with no
  wheel (whose linearisation in body axes is periodic), on a grid of ``(sigma, J/I)``.
"""
from __future__ import annotations

import cmath
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _validate
from ..constants import R_EARTH
from . import _common as C
from .gravity_gradient_regions import MU_EARTH, _mean_motion
from .momentum_bias import _coefficients as momentum_bias_coefficients

TOL = 1e-12


def _coefficients(ratio, sigma):
    """B and C of the momentum-bias polynomial with k1 = k3 = J/I - 1, a = b = (J/I)(1 - sigma)
    (the reduction of the module docstring)."""
    k = ratio - 1.0
    a = ratio * (1.0 - sigma)
    return momentum_bias_coefficients(k, k, a, a)


def spinning_satellite_stable(sigma: npt.ArrayLike, ratio: npt.ArrayLike
                              ) -> npt.NDArray[np.bool_]:
    """Thomson's stability region (vectorised): ``sigma = s / n`` (spin about the orbit normal
    over the orbit rate) and ``ratio = J / I`` (axial over transverse moment, in (0, 2])."""
    sigma = np.asarray(sigma, dtype=float)
    ratio = np.asarray(ratio, dtype=float)
    B, Cc = _coefficients(ratio, sigma)
    return (B > 0) & (Cc > 0) & (B * B - 4.0 * Cc > 0)


@dataclass(frozen=True, repr=False)
class SpinningSatelliteResult(C.Report):
    """Result of :func:`spinning_satellite` (SI units).

    Attributes
    ----------
    transverse, axial : float
        ``I`` and ``J``, kg m^2.
    spin_rate, mean_motion : float
        ``s`` (about the orbit normal) and ``n``, rad/s.
    sigma, ratio : float
        ``s / n`` and ``J / I``.
    equivalent_wheel_momentum : float
        ``h = J n (1 - sigma)`` along a2, N m s (the reduction of the module docstring).
    B, C, discriminant : float
    roots : tuple of complex
        The four eigenvalues of the axis' motion, 1/s.
    failed_conditions : tuple of str
    verdict : str
        "marginally stable" or "unstable".
    """

    transverse: float
    axial: float
    spin_rate: float
    mean_motion: float
    sigma: float
    ratio: float
    equivalent_wheel_momentum: float
    B: float
    C: float
    discriminant: float
    roots: tuple
    failed_conditions: tuple
    verdict: str

    def _rows(self):
        return [("I (transverse), J (axial)", f"{self.transverse:.6g}, {self.axial:.6g} kg m²"),
                ("sigma = s/n, J/I", f"{self.sigma:.6g}, {self.ratio:.6g}"),
                ("B, C, B² - 4C (dimensionless: x² + B x + C = 0, x = s²/n²)",
                 f"{self.B:.6g}, {self.C:.6g}, {self.discriminant:.6g}"),
                ("failed conditions", "; ".join(self.failed_conditions) or "none"),
                ("verdict", self.verdict)]

    def to_dict(self) -> dict[str, Any]:
        d = {k: getattr(self, k) for k in ("transverse", "axial", "spin_rate", "mean_motion",
                                           "sigma", "ratio", "equivalent_wheel_momentum", "B",
                                           "C", "discriminant", "verdict")}
        d["roots"] = [[z.real, z.imag] for z in self.roots]
        d["failed_conditions"] = list(self.failed_conditions)
        return d


def spinning_satellite(transverse: float, axial: float, spin_rate: float,
                       orbit_radius: float | None = None, mean_motion: float | None = None,
                       mu: float = MU_EARTH, planet_radius: float = R_EARTH
                       ) -> SpinningSatelliteResult:
    """Stability of an axisymmetric satellite spinning about the orbit normal (module
    docstring).

    Parameters
    ----------
    transverse, axial : float
        ``I`` and ``J``, kg m^2 (``J <= 2 I``: the triangle inequality).
    spin_rate : float
        Absolute spin rate about the orbit normal, rad/s (negative: against it).
    orbit_radius, mean_motion, mu, planet_radius
        As in :func:`polhode.stability.gravity_gradient` (exactly one of the first two).

    Examples
    --------
    >>> n = 1e-3
    >>> spinning_satellite(100.0, 150.0, 10 * n, mean_motion=n).verdict    # oblate, fast
    'marginally stable'
    >>> spinning_satellite(100.0, 50.0, 0.5 * n, mean_motion=n).verdict     # prolate, slow
    'unstable'
    """
    I = _validate.scalar(transverse, "transverse", positive=True)
    J = _validate.scalar(axial, "axial", positive=True)
    if J > 2.0 * I * (1 + 1e-12):
        raise ValueError(f"axial: J = {J:g} > 2 I = {2 * I:g} violates the triangle inequality "
                         "(no mass distribution has it)")
    s = _validate.scalar(spin_rate, "spin_rate")
    n, _, _ = _mean_motion(orbit_radius, mean_motion, mu, planet_radius)
    ratio, sigma = J / I, s / n
    B, Cc = _coefficients(ratio, sigma)
    disc = B * B - 4.0 * Cc
    xs = [(-B + cmath.sqrt(disc)) / 2.0, (-B - cmath.sqrt(disc)) / 2.0]
    roots = tuple(r for x in xs for r in (n * cmath.sqrt(x), -n * cmath.sqrt(x)))
    k, a = ratio - 1.0, ratio * (1.0 - sigma)
    scale = 1.0 + abs(k) + abs(a)
    conds = {"B > 0": B > TOL * scale ** 2, "C > 0": Cc > TOL * scale ** 2,
             "B² - 4C > 0": disc > TOL * scale ** 4}
    failed = tuple(c for c, ok in conds.items() if not ok)
    return SpinningSatelliteResult(I, J, s, n, sigma, ratio, J * n * (1.0 - sigma), float(B),
                                   float(Cc), float(disc), roots, failed,
                                   "unstable" if failed else "marginally stable")
