"""Shared input handling of :mod:`polhode.free`: inertia, principal frames, reports.

Frames (docs/conventions.md): B is the user's body frame (the frame the inertia is given in),
N the user's inertial frame. P is a right-handed principal frame whose axis 3 is the axis the
solution is written about (the symmetry axis of an axisymmetric body, the circulation axis of
an asymmetric one). L is the inertial frame of the solution: axis 3 along the angular momentum
H, axes 1 and 2 chosen so that the 3-1-3 precession angle phi is zero at t = 0.
"""
from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from .. import _validate as V
from ..mass.principal_axes import numbered

#: Principal moments closer than this (relative to the largest) are made exactly equal: it is
#: the scatter ``numpy.linalg.eigh`` leaves on the equal moments of a rotated axisymmetric
#: tensor (a few ulp), far below any physical difference.
SNAP_RTOL = 64 * np.finfo(float).eps

_FORBIDDEN = ("torques", "wheels", "cmgs", "damper", "dampers")


def rigid_inertia(inertia, func, extra=None):
    """The (3, 3) inertia tensor of a torque-free rigid body, kg m^2.

    ``inertia`` is three principal moments, a 3x3 tensor or a rigid
    :class:`polhode.Spacecraft`. A spacecraft with wheels, CMGs, a damper or torques, and any
    keyword in ``extra`` (torques=, wheels=, ...), is refused with a ValueError naming it:
    the closed forms hold for the torque-free rigid body only (slide 11).
    """
    if extra:
        key = sorted(extra)[0]
        raise ValueError(
            f"{key}: polhode.free.{func} is the torque-free rigid body in closed form and takes "
            f"only an inertia; for torques, wheels or dampers use polhode.simulate(...)")
    if hasattr(inertia, "is_rigid") and hasattr(inertia, "inertia"):
        if not inertia.is_rigid:
            raise ValueError(
                f"inertia: polhode.free.{func} is the torque-free rigid body in closed form; "
                f"this spacecraft has wheels, CMGs, a damper or torques (use "
                f"polhode.simulate(..., method='dop853'))")
        inertia = inertia.inertia
    return V.inertia_tensor(inertia, "inertia")


def principal_axes(I_B):
    """Principal moments ``J`` (3,) and a right-handed ``C_BP`` (columns = principal axes in B).

    Numbered as everywhere in polhode (docs/conventions.md): principal axis k nearest body axis
    k. A diagonal tensor keeps its axes and order (``C_BP = Id``, no rounding); otherwise the
    eigenvectors of :func:`numpy.linalg.eigh`, permuted and signed as in
    :func:`polhode.mass.principal` (det +1); eigenvalues within :data:`SNAP_RTOL` are then set
    equal to their mean (diagonal input is taken exactly as given: ``[2, 2 + 1e-15, 3]`` stays
    asymmetric).
    """
    if np.count_nonzero(I_B - np.diag(np.diag(I_B))) == 0:
        return np.diag(I_B).copy(), np.eye(3)
    J, vectors = np.linalg.eigh(I_B)
    perm, C_BP = numbered(vectors)
    J = J[list(perm)]
    tol = SNAP_RTOL * float(np.max(J))
    if float(np.max(J) - np.min(J)) <= 2.0 * tol:        # both gaps within tol: spherical
        J[:] = np.mean(J)
    else:
        order = np.argsort(J)
        for a, b in ((order[0], order[1]), (order[1], order[2])):
            if abs(J[a] - J[b]) <= tol:
                J[a] = J[b] = 0.5 * (J[a] + J[b])
    return J, C_BP


def cyclic(J, C_BP, axis):
    """Relabel the principal axes cyclically so that ``axis`` (0, 1, 2) becomes axis 3.

    New axes (1, 2, 3) = old (axis+1, axis+2, axis) mod 3: a cyclic permutation, so the frame
    stays right-handed. Returns ``(J, C_BP)`` in the new order.
    """
    order = [(axis + 1) % 3, (axis + 2) % 3, axis]
    return J[order].copy(), C_BP[:, order].copy()


def quat_of_dcm(C):
    """The scalar-first quaternion of the rotation matrix ``C`` (``R(q) = C``), ``q0 >= 0``."""
    q = Rotation.from_matrix(C).as_quat(scalar_first=True)
    return q if q[0] >= 0 else -q


def times(t: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``t`` as a finite float64 array (any shape), seconds."""
    return V.finite_array(t, "t")


def fmt(x, unit=""):
    """A number for a report: 6 significant digits and the unit."""
    if isinstance(x, str):
        return x
    if x is None:
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "inf" + (f" {unit}" if unit else "")
    return f"{x:.6g}" + (f" {unit}" if unit else "")


def markdown(title, rows):
    """A two-column Markdown table of ``(quantity, value)`` rows under a bold title."""
    lines = [f"**{title}**", "", "| quantity | value |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in rows]
    return "\n".join(lines)


def text(title, rows):
    """A plain-text report of ``(quantity, value)`` rows."""
    width = max(len(k) for k, _ in rows)
    return "\n".join([title] + [f"  {k:<{width}} : {v}" for k, v in rows])
