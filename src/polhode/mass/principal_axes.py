"""Principal axes of an inertia tensor and their classification (lecture slide 6).

The symmetric tensor ``I`` (kg m^2, body axes B) has an orthonormal eigenbasis: the principal
axes. With ``C_BP`` the matrix whose columns are those axes in B components,
``C_BPᵀ I C_BP = diag(I_1, I_2, I_3)``; ``C_BP`` maps principal components to body components,
``v_B = C_BP v_P`` (docs/conventions.md). The largest moment's axis is the *major* axis, the
smallest the *minor*, the other the *intermediate* (slide 6). Two equal moments make the body
axisymmetric (slides 10-11): *prolate* if the symmetry axis has the smaller moment
(``I_3 < I``, an elongated body), *oblate* if the larger (``I_3 > I``, a flattened body, slide 16);
three equal, spherical.

Numbering (one for all of polhode, docs/conventions.md): **principal axis k is the one nearest
body axis k**, the lecture's numbering. A diagonal tensor ``diag(10, 30, 20)`` keeps its moments in
that order and ``C_BP = Id``, so axis 3 is its intermediate axis, as on the lecture's slides; for a
tensor with products of inertia ``C_BP`` is the right-handed frame of eigenvectors, permuted and
signed to be nearest the identity (the permutation maximising ``sum_k |C_BP[k, k]|``, the
diagonal non-negative where ``det C_BP = +1`` allows). The role of each axis (major,
intermediate, minor) is an attribute, not a position. Where two moments are equal, the pair's
axes (any basis of their plane is principal) are the projections of body axes onto that plane.
"""
from __future__ import annotations

import html
import itertools
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from .. import _validate

#: Default relative tolerance for calling two principal moments equal: ``|I_i − I_j| <= rtol
#: max(I)``. Far above the round-off of an eigen-decomposition (~1e-15) and below any difference
#: that matters for the dynamics of a real vehicle.
DEFAULT_RTOL = 1e-6

KINDS = ("asymmetric", "axisymmetric", "spherical")
#: Moments equal to this relative round-off (the scatter of ``numpy.linalg.eigh`` on equal
#: moments) have their principal axes aligned with the body axes.
ALIGN_RTOL = 64 * np.finfo(float).eps


def eigenframe(inertia):
    """Principal moments (ascending) and a right-handed ``C_BP`` (columns the principal axes in
    B) as the symmetric eigensolver returns them (``numpy.linalg.eigh``), the third column
    negated if needed for det +1; no other sign convention (unlike :func:`principal`). The frame
    of the integrators' principal-axes variables (:func:`polhode.simulate`); ``inertia`` (3, 3)
    kg m^2, not validated."""
    moments, C_BP = np.linalg.eigh(inertia)
    if np.linalg.det(C_BP) < 0:
        C_BP[:, 2] *= -1.0
    return moments, C_BP


def _fmt(values):
    return "[" + ", ".join(f"{v:.6g}" for v in np.ravel(values)) + "]"


@dataclass(frozen=True, eq=False, repr=False)
class PrincipalAxes:
    """Principal moments, principal frame and classification of an inertia tensor.

    Attributes
    ----------
    moments : ndarray (3,)
        Principal moments ``I_1, I_2, I_3``, kg m^2, axis k the one nearest body axis k (module
        docstring); not sorted.
    C_BP : ndarray (3, 3)
        Columns are the principal axes 1, 2, 3 in body components; orthonormal, det +1.
        ``C_BP.T @ inertia @ C_BP`` is ``diag(moments)`` to round-off.
    roles : tuple of str
        Per axis: ``"minor"``, ``"intermediate"`` or ``"major"``. Axes with equal moments share a
        role: the two equal moments of a prolate body are ``"major"``, of an oblate one
        ``"minor"``; in the spherical case every axis is ``"spherical"`` (none is
        distinguished).
    kind : str
        ``"asymmetric"``, ``"axisymmetric"`` or ``"spherical"``.
    symmetry_axis : int or None
        Python index (0, 1 or 2) of the axis of symmetry when axisymmetric (the one whose moment
        differs), ``None`` otherwise.
    shape : str or None
        ``"prolate"`` or ``"oblate"`` when axisymmetric, else ``None``.
    rtol : float
        The relative tolerance used to call two moments equal.
    """

    moments: np.ndarray
    C_BP: np.ndarray
    roles: tuple[str, str, str]
    kind: str
    symmetry_axis: int | None
    shape: str | None
    rtol: float

    def axis(self, role: Literal["minor", "intermediate", "major"]) -> int | None:
        """Index (0, 1, 2) of the only axis with ``role``, or ``None`` if none or several."""
        _validate.choice(role, "role", ("minor", "intermediate", "major"))
        hits = [k for k, r in enumerate(self.roles) if r == role]
        return hits[0] if len(hits) == 1 else None

    def nearest(self, direction: npt.ArrayLike, name: str = "direction") -> int:
        """Index (0, 1, 2) of the principal axis nearest the body-axes ``direction`` (3,) (any
        length > 0, either sense): the translation from "spin about body z" to the principal
        axis. Ties go to the lower index."""
        d, _ = _validate.unit_vector(direction, name)
        return int(np.argmax(np.abs(self.C_BP.T @ d)))

    def symmetry_frame(self) -> tuple[float, float, npt.NDArray[np.float64]]:
        """The lecture's axisymmetric form: ``(I, I_3, C_BP)`` with the symmetry axis third.

        ``I`` is the transverse moment (mean of the equal pair), ``I_3`` the axial one (kg m^2),
        and the columns of the returned ``C_BP`` are cyclically permuted so the symmetry axis is
        column 3 (index 2), keeping det +1. Raises ``ValueError`` unless ``kind`` is
        ``"axisymmetric"``.
        """
        if self.kind != "axisymmetric":
            raise ValueError(f"symmetry_frame: the body is {self.kind}, not axisymmetric")
        s = int(self.symmetry_axis) if self.symmetry_axis is not None else 2
        order = [(s + 1) % 3, (s + 2) % 3, s]          # cyclic, so det +1
        pair = [k for k in range(3) if k != s]
        C = self.C_BP[:, order].copy()
        return float(self.moments[pair].mean()), float(self.moments[s]), C

    def _summary(self):
        text = self.kind
        if self.shape:
            assert self.symmetry_axis is not None       # set with the shape (axisymmetric)
            text += f", {self.shape}, symmetry axis {self.symmetry_axis + 1}"
        return text

    def __repr__(self) -> str:
        rows = ",\n       ".join(_fmt(row) for row in self.C_BP)
        return (f"PrincipalAxes({self._summary()}; rtol={self.rtol:g}\n"
                f"  moments={_fmt(self.moments)} kg m^2\n"
                f"  roles={self.roles}\n"
                f"  C_BP=[{rows}])")

    def _rows(self):
        return [(str(k + 1), f"{self.moments[k]:.6g}", self.roles[k], _fmt(self.C_BP[:, k]))
                for k in range(3)]

    def _repr_markdown_(self):
        lines = [f"**Principal axes**: {self._summary()} (rtol {self.rtol:g})", "",
                 "| axis | moment (kg m²) | role | direction in B |",
                 "| --- | --- | --- | --- |"]
        lines += ["| " + " | ".join(row) + " |" for row in self._rows()]
        return "\n".join(lines)

    def _repr_html_(self):
        head = "".join(f"<th>{h}</th>" for h in
                       ("axis", "moment (kg m²)", "role", "direction in B"))
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
                       for row in self._rows())
        return (f"<p><b>Principal axes</b>: {html.escape(self._summary())} "
                f"(rtol {self.rtol:g})</p><table><thead><tr>{head}</tr></thead>"
                f"<tbody>{body}</tbody></table>")


def _classify(moments, rtol):
    """Roles, kind, symmetry-axis index and shape of ascending ``moments``."""
    lo, mid, hi = moments
    tol = rtol * hi
    gap_low, gap_high = mid - lo, hi - mid
    if hi - lo <= tol:
        return ("spherical",) * 3, "spherical", None, None
    if min(gap_low, gap_high) <= tol:
        if gap_low <= gap_high:  # I_1 = I_2 < I_3: symmetry axis has the largest moment
            return ("minor", "minor", "major"), "axisymmetric", 2, "oblate"
        return ("minor", "major", "major"), "axisymmetric", 0, "prolate"
    return ("minor", "intermediate", "major"), "asymmetric", None, None


def _aligned_pair(vectors, axis):
    """``vectors`` (ascending eigenbasis, columns) with the plane perpendicular to column
    ``axis`` (the symmetry axis of an axisymmetric body) spanned by the projections of body axes
    instead of the eigensolver's arbitrary basis: the body axis least aligned with the symmetry
    axis, projected, then the cross product. Still an orthonormal eigenbasis."""
    a = vectors[:, axis]
    i = int(np.argmin(np.abs(a)))
    u = np.eye(3)[i] - a[i] * a
    u /= np.linalg.norm(u)
    pair = [k for k in range(3) if k != axis]
    out = vectors.copy()
    out[:, pair[0]] = u
    out[:, pair[1]] = np.cross(a, u)
    return out


def numbered(vectors):
    """The columns of an orthonormal basis permuted, signed and made right-handed so that column
    k is nearest body axis k: ``(permutation, C_BP)``."""
    perm = max(itertools.permutations(range(3)),
               key=lambda pm: sum(abs(vectors[k, pm[k]]) for k in range(3)))
    C = vectors[:, list(perm)].copy()
    C *= np.where(np.diagonal(C) < 0.0, -1.0, 1.0)
    if np.linalg.det(C) < 0.0:
        k = int(np.argmin(np.abs(np.diagonal(C))))
        C[:, k] = -C[:, k]
    return perm, C


def _principal(tensor, rtol):
    """Principal axes of a symmetric positive semi-definite tensor (trusted input), in the
    numbering of the module docstring."""
    rtol = _validate.scalar(rtol, "rtol", nonnegative=True)
    moments, vectors = np.linalg.eigh(tensor)
    moments = np.maximum(moments, 0.0)  # a singular body's zero moment may come out as -1e-17
    roles, kind, axis, shape = _classify(moments, rtol)
    # equal moments leave the basis of their eigenspace free: it is aligned with the body axes,
    # but only where they are equal to round-off (a basis turned within a pair that differs by
    # up to rtol would no longer diagonalise the tensor to round-off)
    tight = ALIGN_RTOL * float(moments.max())
    if kind == "spherical" and float(moments.max() - moments.min()) <= tight:
        vectors = np.eye(3)
    elif kind == "axisymmetric":
        pair = [k for k in range(3) if k != axis]
        if abs(float(moments[pair[0]] - moments[pair[1]])) <= tight:
            vectors = _aligned_pair(vectors, axis)
    perm, C = numbered(vectors)
    where = {old: new for new, old in enumerate(perm)}
    return PrincipalAxes(moments[list(perm)].copy(), C, tuple(roles[k] for k in perm), kind,
                         None if axis is None else where[axis], shape, rtol)


def principal(inertia: npt.ArrayLike, rtol: float = DEFAULT_RTOL) -> PrincipalAxes:
    """Principal moments and a right-handed principal frame of an inertia tensor (slide 6).

    Parameters
    ----------
    inertia : array_like (3,) or (3, 3)
        Inertia tensor in body axes, kg m^2; validated by
        :func:`polhode._validate.inertia_tensor` (symmetric, positive definite, triangle
        inequality).
    rtol : float, optional
        Two moments are equal when ``|I_i − I_j| <= rtol * max(I)`` (default ``DEFAULT_RTOL``).

    Returns
    -------
    PrincipalAxes
        Moments, ``C_BP`` (columns = principal axes in B, det +1), roles and kind, principal
        axis k the one nearest body axis k (the module docstring; docs/conventions.md). The
        eigenvectors come from the symmetric eigensolver (``numpy.linalg.eigh``).

    >>> p = principal([30.0, 10.0, 20.0])
    >>> p.moments.tolist(), p.roles, p.C_BP.tolist() == np.eye(3).tolist()
    ([30.0, 10.0, 20.0], ('major', 'minor', 'intermediate'), True)
    >>> p.axis("major"), p.nearest([0.1, 0.0, 1.0])
    (0, 2)
    >>> principal([2.0, 2.0, 3.0]).shape
    'oblate'
    """
    return _principal(_validate.inertia_tensor(inertia, "inertia"), rtol)
