"""Constant external torques: body-fixed (a misaligned thruster, slide 40) and inertially fixed.

Parameters (one block, N m): ``BODY`` the sum of the body-fixed torques ``M_B`` (B components),
``INERTIAL`` the sum of the inertially fixed ones ``M_N`` (N components). Their torque on the
body, in B components, is ``M = M_B + C_BN M_N`` and their power ``M . w`` (W), accumulated as
the external work.
"""
from __future__ import annotations

from dataclasses import dataclass

from numpy.typing import ArrayLike

from .. import _validate as V
from .._jit import kernel
from ..core.layout import block

BODY, INERTIAL, SIZE = block(body=3, inertial=3)


@dataclass(frozen=True)
class BodyTorque:
    """A constant body-fixed torque ``M_B`` (N m), e.g. a misaligned thruster (slide 40)."""

    torque: ArrayLike                   # stored as a (3,) ndarray

    def __post_init__(self):
        object.__setattr__(self, "torque", V.vector3(self.torque, "body_torque.torque"))

    def rotated(self, R):
        """The same torque in other body axes, ``v' = R v``."""
        return BodyTorque(R @ self.torque)


@dataclass(frozen=True)
class InertialTorque:
    """A constant inertially fixed torque ``M_N`` (N m, N components)."""

    torque: ArrayLike                   # stored as a (3,) ndarray

    def __post_init__(self):
        object.__setattr__(self, "torque", V.vector3(self.torque, "inertial_torque.torque"))

    def rotated(self, R):
        """Unchanged by a change of body axes (its components are in N)."""
        return self


def pack(torques, fpar, o):
    """Add up the body-fixed and the inertially fixed torques of ``torques`` into the block at
    ``o``; returns True when the inertial sum is non-zero (the structure's inertial bit)."""
    for tq in torques:
        if isinstance(tq, BodyTorque):
            fpar[o + BODY:o + BODY + 3] += tq.torque
        elif isinstance(tq, InertialTorque):
            fpar[o + INERTIAL:o + INERTIAL + 3] += tq.torque
    return bool(any(fpar[o + INERTIAL:o + INERTIAL + 3] != 0.0))


@kernel(inline="always")
def body_torque(fpar, o):
    """``M_B`` (N m, B components)."""
    return fpar[o + BODY], fpar[o + BODY + 1], fpar[o + BODY + 2]


@kernel(inline="always")
def add_inertial(fpar, o, r00, r01, r02, r10, r11, r12, r20, r21, r22, m1, m2, m3):
    """``m + C_BN M_N`` for ``C_BN = R^T``, ``R = [[r00, r01, r02], ...]`` the rotation matrix
    of the attitude quaternion q_NB (N m, B components)."""
    mn1 = fpar[o + INERTIAL]
    mn2 = fpar[o + INERTIAL + 1]
    mn3 = fpar[o + INERTIAL + 2]
    m1 += r00 * mn1 + r10 * mn2 + r20 * mn3
    m2 += r01 * mn1 + r11 * mn2 + r21 * mn3
    m3 += r02 * mn1 + r12 * mn2 + r22 * mn3
    return m1, m2, m3
