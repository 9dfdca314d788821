"""Mass properties of a spacecraft built from parts (lecture slides 5-7).

* :mod:`.parts`: a generic :class:`Part` and uniform primitives (point mass, box, cylinder,
  hollow cylinder, sphere, spherical shell, rod), each with mass (kg), centre ``r_B`` (m) and an
  orientation mapping its own axes to body axes.
* :mod:`.body`: :class:`Body`, the composite: total mass, centre of mass and inertia about it
  (slide 7), inertia about any point (parallel-axis theorem).
* :mod:`.principal_axes`: principal moments (axis k the one nearest body axis k), a right-handed
  principal frame ``C_BP`` and the major / intermediate / minor, axisymmetric (prolate / oblate)
  or spherical classification.

Units SI (kg, m, kg m^2); frames as in docs/conventions.md.

>>> from polhode import mass
>>> bus = mass.box(500.0, 1.0, 1.0, 1.5, name="bus")
>>> panels = [mass.box(20.0, 0.02, 3.0, 1.0, center=[0.0, s * 2.0, 0.0]) for s in (-1, 1)]
>>> sc = mass.Body([bus, *panels])
>>> sc.principal().roles
('major', 'minor', 'intermediate')
"""
from __future__ import annotations

from .body import Body, parallel_axis
from .parts import (
    DCM_ORTHO_TOL,
    Part,
    as_dcm,
    box,
    cylinder,
    hollow_cylinder,
    point_mass,
    rod,
    sphere,
    spherical_shell,
)
from .principal_axes import DEFAULT_RTOL, PrincipalAxes, principal

__all__ = [
    "Part", "point_mass", "box", "cylinder", "hollow_cylinder", "sphere", "spherical_shell", "rod",
    "as_dcm", "DCM_ORTHO_TOL",
    "Body", "parallel_axis",
    "principal", "PrincipalAxes", "DEFAULT_RTOL",
]
