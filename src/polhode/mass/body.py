"""A composite rigid body: total mass, centre of mass and inertia tensor of its parts.

Lecture slide 7: for a vehicle made of parts k of mass ``M_k``, centroidal inertia ``I_k`` and
centre of mass at ``r_ck`` from the composite centre of mass,

    I = Σ_k [ M_k (|r_ck|² Id − r_ck r_ckᵀ) + R_k I_k R_kᵀ ],

where ``R_k`` maps part k's axes to body axes (``I_k`` in the part's own axes; the lecture takes
them in body axes, ``R_k = Id``). Each bracket is the parallel-axis (Huygens-Steiner) theorem.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from .. import _validate
from .parts import Part, _fmt, _owned
from .principal_axes import DEFAULT_RTOL, PrincipalAxes, _principal


def parallel_axis(inertia: npt.ArrayLike, mass: float,
                  offset: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Inertia about a point ``O`` from the centroidal inertia (parallel-axis theorem).

    ``I_O = I_C + M (|d|² Id − d dᵀ)`` with ``d`` the vector between ``O`` and the centre of
    mass ``C`` (either sense: the term is even in ``d``). Lecture slide 7, one term of the sum;
    the derivation is the definition of slide 5 with ``ρ = ρ_C + d`` and ``∫ ρ_C dm = 0``.

    Parameters
    ----------
    inertia : array_like (3, 3)
        Centroidal inertia ``I_C``, kg m^2 (not validated: may be singular, e.g. a point mass).
    mass : float
        kg, > 0.
    offset : array_like (3,)
        ``d``, m, same axes as ``inertia``.

    Returns
    -------
    ndarray (3, 3)
        ``I_O`` in kg m^2.

    >>> parallel_axis(np.zeros((3, 3)), 2.0, [0.0, 0.0, 3.0]).diagonal().tolist()
    [18.0, 18.0, 0.0]
    """
    inertia = _validate.finite_array(inertia, "inertia", (3, 3))
    m = _validate.scalar(mass, "mass", positive=True)
    d = _validate.vector3(offset, "offset")
    return inertia + m * (d @ d * np.eye(3) - np.outer(d, d))


def _steiner_sum(masses, offsets, inertias_B):
    """``Σ_k [M_k (|d_k|² Id − d_k d_kᵀ) + I_k]`` for stacks (n,), (n, 3), (n, 3, 3)."""
    d2 = np.einsum("ki,ki->k", offsets, offsets)
    shift = np.einsum("k,ij->ij", masses * d2, np.eye(3)) - np.einsum(
        "k,ki,kj->ij", masses, offsets, offsets)
    total = shift + inertias_B.sum(axis=0)
    return 0.5 * (total + total.T)


@dataclass(frozen=True, eq=False, repr=False)
class Body:
    """A rigid body made of parts (lecture slide 7).

    Parameters
    ----------
    parts : iterable of Part or Body
        At least one. A :class:`Body` among them counts as one part (a sub-assembly) with its
        mass, centre of mass and inertia.

    Attributes
    ----------
    parts : tuple
        The parts as given.
    mass : float
        Total mass ``M = Σ M_k``, kg.
    center_of_mass : ndarray (3,)
        ``r_B`` of the composite centre of mass, ``Σ M_k r_k / M``, m.
    inertia : ndarray (3, 3)
        Inertia tensor about the composite centre of mass in body axes, kg m^2 (slide 7). It is
        positive semi-definite and obeys the triangle inequality by construction; it is singular
        only if all the mass lies on a line (point masses, rods).

    >>> from polhode.mass import point_mass
    >>> b = Body([point_mass(1.0, [-1.0, 0, 0]), point_mass(1.0, [1.0, 0, 0])])
    >>> b.mass, b.center_of_mass.tolist(), b.inertia.diagonal().tolist()
    (2.0, [0.0, 0.0, 0.0], [0.0, 2.0, 2.0])
    """

    parts: Sequence[Part | Body]
    mass: float = field(init=False)
    center_of_mass: np.ndarray = field(init=False)
    inertia: np.ndarray = field(init=False)

    def __post_init__(self):
        if isinstance(self.parts, (Part, Body)) or isinstance(self.parts, (str, bytes)):
            raise ValueError("parts: expected an iterable of Part or Body objects, got a single "
                             f"{type(self.parts).__name__}; wrap it in a list")
        try:
            parts = tuple(self.parts)
        except TypeError as exc:
            raise ValueError(f"parts: expected an iterable of Part or Body objects, got "
                             f"{self.parts!r}") from exc
        if not parts:
            raise ValueError("parts: a body needs at least one part, got an empty list")
        for k, p in enumerate(parts):
            if not isinstance(p, (Part, Body)):
                raise ValueError(f"parts: item {k} is a {type(p).__name__}, expected a Part or "
                                 "a Body")
        flat = [p.as_part() if isinstance(p, Body) else p for p in parts]
        masses = np.array([p.mass for p in flat])
        centers = np.array([p.center for p in flat])
        mass = float(masses.sum())
        com = masses @ centers / mass
        inertia = _steiner_sum(masses, centers - com, np.array([p.inertia_B for p in flat]))
        set_ = object.__setattr__
        set_(self, "parts", parts)
        set_(self, "mass", mass)
        set_(self, "center_of_mass", _owned(com))
        set_(self, "inertia", _owned(inertia))

    def inertia_about(self, point: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Inertia tensor about ``point`` (body components, m), kg m^2 (parallel-axis theorem).

        >>> from polhode.mass import sphere
        >>> Body([sphere(5.0, 1.0)]).inertia_about([0.0, 0.0, 2.0]).diagonal().tolist()
        [22.0, 22.0, 2.0]
        """
        p = _validate.vector3(point, "point")
        return parallel_axis(self.inertia, self.mass, self.center_of_mass - p)

    def principal(self, rtol: float = DEFAULT_RTOL) -> PrincipalAxes:
        """Principal moments, a right-handed principal frame and the axes' classification.

        See :func:`polhode.mass.principal`; here the tensor is not re-validated, so a body whose
        mass lies on a line (a zero moment) is accepted.
        """
        return _principal(self.inertia, rtol)

    def as_part(self, name: str = "") -> Part:
        """This body as one :class:`Part` (mass, centre of mass, inertia in body axes)."""
        return Part._from_formula(self.mass, self.center_of_mass, self.inertia, None, name,
                                  "body", ())

    def transformed(self, rotation: Rotation | npt.ArrayLike | None = None,
                    translation: npt.ArrayLike | None = None) -> Body:
        """The body after a rigid motion: every part moved by :meth:`Part.transformed`.

        ``rotation`` maps old body components to new ones (any form of
        :func:`polhode.mass.parts.as_dcm`); ``translation`` (m) is added after it. The new inertia
        is ``Q I Qᵀ`` and the principal moments are unchanged.
        """
        return Body([p.transformed(rotation, translation) for p in self.parts])

    def __repr__(self) -> str:
        rows = ", ".join(_fmt(row) for row in self.inertia)
        return (f"Body({len(self.parts)} parts, mass={self.mass:.6g} kg, "
                f"center_of_mass={_fmt(self.center_of_mass)} m, inertia=[{rows}] kg m^2)")

    def _repr_markdown_(self):
        lines = [f"**Body**: {len(self.parts)} parts, mass {self.mass:.6g} kg, centre of mass "
                 f"{_fmt(self.center_of_mass)} m", "",
                 "| part | kind | mass (kg) | center (m) |", "| --- | --- | --- | --- |"]
        for k, p in enumerate(self.parts):
            p = p.as_part() if isinstance(p, Body) else p
            label = (p.name or str(k)).replace("|", "\\|")
            lines.append(f"| {label} | {p.kind} | {p.mass:.6g} | {_fmt(p.center)} |")
        lines += ["", "Inertia about the centre of mass (kg m²):", "",
                  "| | x | y | z |", "| --- | --- | --- | --- |"]
        for axis, row in zip("xyz", self.inertia, strict=True):
            lines.append(f"| {axis} | " + " | ".join(f"{v:.6g}" for v in row) + " |")
        return "\n".join(lines)
