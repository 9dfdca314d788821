"""Checks of user input for the authors of devices (:mod:`polhode.models.interface`) and of any
code built on polhode: the same checks polhode's own models make.

Each takes the value and the *name* to give in an error (``torsion_damper.stiffness``) and
returns the clean value or raises ``ValueError`` naming it and the rule it broke. In a device's
``__post_init__``, :func:`check_fields` checks and stores several fields at once::

    from polhode.validate import check_fields

    def __post_init__(self):
        check_fields(self, "torsion_damper", axis="axis", inertia="positive",
                     stiffness="nonnegative", damping="nonnegative", angle0="finite")

========================  ===========================================================
:func:`check_fields`      the fields of a frozen dataclass, by rule (:data:`FIELD_RULES`)
:func:`scalar`            a finite float, optionally ``> 0`` or ``>= 0``
:func:`vector3`           a finite 3-vector (float64 array)
:func:`axis`              a direction, normalised (a warning if far from unit length)
:func:`unit_vector`       a nonzero direction, normalised, and its length
:func:`finite_array`      finite numbers of a given shape
:func:`inertia_tensor`    an inertia tensor (kg m^2): symmetric, positive definite,
                          triangle inequality
:func:`quaternion`        a unit quaternion, scalar first
:func:`choice`            one of a set of strings
========================  ===========================================================
"""
from ._validate import (
    FIELD_RULES,
    axis,
    check_fields,
    choice,
    finite_array,
    inertia_tensor,
    quaternion,
    scalar,
    unit_vector,
    vector3,
)

__all__ = ["FIELD_RULES", "axis", "check_fields", "choice", "finite_array", "inertia_tensor",
           "quaternion", "scalar", "unit_vector", "vector3"]
