"""Torque-free rigid-body motion in closed form (lecture slides 10-25).

* :func:`axisymmetric`: the lecture's trigonometric solution for ``I1 = I2`` (any symmetry
  axis, spherical body included): spin rate, relative rate, cones, nutation, precession,
  3-1-3 angles and the attitude quaternion.
* :func:`exact`: any rigid body, rates by Jacobi elliptic functions and attitude by Legendre's
  third-kind integral (Carlson form); any time in O(1).
* :mod:`polhode.free.polhodes`: energy and momentum ellipsoids, ``I*``, polhodes, their families
  and separatrices, the intermediate-axis flip time, the herpolhode.
* :mod:`polhode.plotting.free`: the lecture's figures of these motions.

Conventions (docs/conventions.md): SI units, ``omega_BN_B`` in the user's body frame B,
``q_NB`` scalar first. See docs/models/free.md for the equations and their validation.

>>> import polhode.free as free
>>> sol = free.exact([10.0, 20.0, 30.0], [0.1, 0.0, 1.0])
>>> sol.kind, sol.axis, round(sol.period, 4)
('circulation', 'major', 6.2884)
"""
from __future__ import annotations

from .axisymmetric_body import AXISYMMETRY_RTOL, AxisymmetricMotion, axisymmetric
from .elliptic import ExactMotion, classify, exact
from .polhodes import (
    Polhode,
    PolhodeFamily,
    ellipsoid_semi_axes,
    flip_time,
    herpolhode,
    i_star,
    polhode,
    polhode_family,
    separatrices,
)

__all__ = ["axisymmetric", "AxisymmetricMotion", "AXISYMMETRY_RTOL", "exact", "ExactMotion",
           "classify", "i_star", "ellipsoid_semi_axes", "polhode", "Polhode", "polhode_family",
           "PolhodeFamily", "separatrices", "flip_time", "herpolhode"]
