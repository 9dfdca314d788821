"""Parts of a spacecraft: uniform primitives and a generic part with a given inertia.

Every part has a mass (kg), the position of its own centre of mass ``center`` (= ``r_B``, m, body
frame B components), its centroidal inertia tensor in its *own* axes (kg m^2) and an
``orientation``: the direction cosine matrix that maps the part's own axes to body axes,
``v_B = orientation @ v_part``. Its centroidal inertia in body axes is therefore
``inertia_B = R I R^T`` with ``R = orientation`` (lecture slide 7, change of basis of a tensor).

The orientation may be given as a :class:`scipy.spatial.transform.Rotation` (its matrix is used),
a (3, 3) DCM (orthonormal, det +1, to ``DCM_ORTHO_TOL``), or a unit quaternion ``[q0, q1, q2, q3]``
(scalar first; the same active rotation as
``Rotation.from_quat(q, scalar_first=True)``, see docs/conventions.md). Default: identity.

Centroidal inertia formulas of the uniform solids are the standard table of Beer, Johnston,
Cornwell & Self, *Vector Mechanics for Engineers: Dynamics*, 12th ed., McGraw-Hill (2019),
"Mass moments of inertia of common geometric shapes" (inside back cover), each re-derived from the
definition ``I = ∫ (|ρ|² Id − ρ ρᵀ) dm`` of lecture slide 5 and checked in ``tests/test_mass.py``
against an independent numerical integration. Dimensions may be zero (the thin limits: a plate, a
disk, a rod), never negative.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from .. import _validate

#: A (3, 3) orientation whose ``max|Rᵀ R − Id|`` exceeds this is rejected (not a rotation);
#: within it, it is re-orthonormalised to the nearest rotation matrix.
DCM_ORTHO_TOL = 1e-6

def as_dcm(orientation: Rotation | npt.ArrayLike | None,
           name: str = "orientation") -> npt.NDArray[np.float64]:
    """A (3, 3) rotation matrix from a Rotation, a DCM or a scalar-first unit quaternion.

    Parameters
    ----------
    orientation : Rotation, array_like (3, 3) or (4,), or None
        ``None`` is the identity. A DCM must be orthonormal to ``DCM_ORTHO_TOL`` with det +1
        (a reflection is not an orientation); a quaternion must have unit norm to
        ``polhode._validate.QUAT_NORM_TOL``.
    name : str
        Parameter name used in error messages.

    Returns
    -------
    ndarray (3, 3)
        The proper rotation matrix ``R`` (``v_B = R @ v_part``).

    Examples
    --------
    >>> as_dcm([np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]).round(12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    if orientation is None:
        return np.eye(3)
    if isinstance(orientation, Rotation):
        if not orientation.single:
            raise ValueError(f"{name}: expected a single rotation, got a stack of "
                             f"{len(orientation)}")
        dcm = orientation.as_matrix()
    else:
        a = _validate.finite_array(orientation, name)
        if a.shape == (4,):
            q = _validate.quaternion(a, name)
            dcm = Rotation.from_quat(q, scalar_first=True).as_matrix()
        elif a.shape == (3, 3):
            err = float(np.max(np.abs(a.T @ a - np.eye(3))))
            if err > DCM_ORTHO_TOL:
                raise ValueError(f"{name}: a direction cosine matrix must be orthonormal; "
                                 f"max|R^T R - Id| = {err:.3g} > {DCM_ORTHO_TOL:g}")
            if np.linalg.det(a) < 0:
                raise ValueError(f"{name}: a direction cosine matrix must have det +1; this one "
                                 "is a reflection (det -1)")
            dcm = Rotation.from_matrix(a).as_matrix()
        else:
            raise ValueError(f"{name}: expected a Rotation, a 3x3 DCM or a unit quaternion "
                             f"[q0, q1, q2, q3], got shape {a.shape}")
    return np.array(dcm, dtype=float)


def _owned(a):
    """A float64 copy owned by the result object.

    Not marked read-only: several scipy routines (``Rotation.apply``, ``from_rotvec``) reject
    read-only buffers. Treat the arrays of frozen results as read-only all the same.
    """
    return np.array(a, dtype=float)


def _fmt(values):
    return "[" + ", ".join(f"{v:.6g}" for v in np.ravel(values)) + "]"


@dataclass(frozen=True, eq=False, repr=False)
class Part:
    """A rigid part: mass, centre of mass position and centroidal inertia tensor.

    Parameters
    ----------
    mass : float
        Mass ``M_k`` in kg, > 0.
    center : array_like (3,)
        Position ``r_B`` of the part's centre of mass in body components, m.
    inertia : array_like (3,) or (3, 3)
        Centroidal inertia tensor ``I_k`` of the part in its own axes, kg m^2: three principal
        moments or a symmetric tensor (products of inertia carry the minus sign, slide 6). It is
        checked by :func:`polhode._validate.inertia_tensor` (positive definite, triangle
        inequality). With the default orientation the part's axes *are* the body axes.
    orientation : Rotation, array_like (3, 3) or (4,), optional
        Maps the part's own axes to body axes (see :func:`as_dcm`). Default identity.
    name : str, optional
        A label for reports.

    Attributes
    ----------
    mass, center, inertia, orientation, name
        As given, validated: ``center`` (3,) m, ``inertia`` (3, 3) kg m^2 in the part's own
        axes, ``orientation`` the (3, 3) DCM ``R`` (own axes to body axes).
    inertia_B : ndarray (3, 3)
        Centroidal inertia in body axes, ``R I_k R^T`` (kg m^2).
    kind : str
        ``"part"`` for a generic part, else the primitive's name (``"box"``, ...).
    dimensions : tuple of (str, float)
        The primitive's dimensions in m, for reports.

    The primitives (:func:`point_mass`, :func:`box`, ...) build ``Part`` objects from their
    formulas; a thin rod or a point mass has a singular inertia, which only they may produce.

    Examples
    --------
    >>> p = Part(2.0, [1.0, 0.0, 0.0], [0.1, 0.2, 0.25])
    >>> p.inertia_B.diagonal().tolist()
    [0.1, 0.2, 0.25]
    """

    mass: float
    center: np.ndarray
    inertia: np.ndarray
    orientation: Any = None  # given: Rotation, DCM, quaternion or None; stored: (3, 3) DCM
    name: str = ""
    inertia_B: np.ndarray = field(init=False)
    kind: str = field(init=False, default="part")
    dimensions: tuple[tuple[str, float], ...] = field(init=False, default=())

    def __post_init__(self):
        inertia = _validate.inertia_tensor(self.inertia, "inertia")
        self._fill(self.mass, self.center, inertia, self.orientation, self.name, "part", ())

    def _fill(self, mass, center, inertia, orientation, name, kind, dimensions):
        set_ = object.__setattr__
        set_(self, "mass", _validate.scalar(mass, "mass", positive=True))
        set_(self, "center", _owned(_validate.vector3(center, "center")))
        R = as_dcm(orientation, "orientation")
        inertia = _owned(inertia)
        set_(self, "inertia", inertia)
        set_(self, "orientation", R)
        set_(self, "name", str(name))
        inertia_B = R @ inertia @ R.T
        set_(self, "inertia_B", _owned(0.5 * (inertia_B + inertia_B.T)))
        set_(self, "kind", kind)
        set_(self, "dimensions", tuple(dimensions))

    @classmethod
    def _from_formula(cls, mass, center, inertia, orientation, name, kind, dimensions):
        """Build a part whose inertia comes from a trusted formula (may be singular)."""
        self = object.__new__(cls)
        self._fill(mass, center, inertia, orientation, name, kind, dimensions)
        return self

    def transformed(self, rotation: Rotation | npt.ArrayLike | None = None,
                    translation: npt.ArrayLike | None = None) -> Part:
        """The same part after a rigid motion of the body frame.

        ``center' = Q center + t`` and ``orientation' = Q orientation``, so that
        ``inertia_B' = Q inertia_B Q^T``. ``Q`` (``rotation``, any form accepted by
        :func:`as_dcm`) maps old body components to new ones; ``t`` (``translation``, m) is added
        after the rotation.
        """
        Q = as_dcm(rotation, "rotation")
        t = np.zeros(3) if translation is None else _validate.vector3(translation, "translation")
        return Part._from_formula(self.mass, Q @ self.center + t, self.inertia,
                                  Q @ self.orientation, self.name, self.kind, self.dimensions)

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        dims = "".join(f", {k}={v:.6g} m" for k, v in self.dimensions)
        if not np.any(self.inertia_B - np.diag(self.inertia_B.diagonal())):
            inertia = f"diag{_fmt(self.inertia_B.diagonal())}"
        else:
            inertia = "[" + ", ".join(_fmt(row) for row in self.inertia_B) + "]"
        return (f"Part({label}{self.kind}, mass={self.mass:.6g} kg{dims}, "
                f"center={_fmt(self.center)} m, inertia_B={inertia} kg m^2)")


def _part(kind, mass, center, orientation, name, moments, **dims):
    for key, value in dims.items():
        dims[key] = _validate.scalar(value, key, nonnegative=True)
    m = _validate.scalar(mass, "mass", positive=True)
    return Part._from_formula(m, center, np.diag(moments(m, **dims)), orientation, name, kind,
                              tuple(dims.items()))


def point_mass(mass: float, center: npt.ArrayLike = (0.0, 0.0, 0.0),
               orientation: Rotation | npt.ArrayLike | None = None, *, name: str = "") -> Part:
    """A point mass: all mass at ``center``; zero centroidal inertia.

    Parameters
    ----------
    mass : float
        kg, > 0.
    center : array_like (3,)
        Position ``r_B`` in m.
    orientation : optional
        Accepted for a uniform signature (see :func:`as_dcm`); it changes nothing.
    name : str, optional

    Returns
    -------
    Part
        With ``inertia = 0`` (kg m^2). Its inertia about the composite centre of mass is the
        ``M_k (|r_ck|² Id − r_ck r_ckᵀ)`` term of lecture slide 7 alone.
    """
    return _part("point mass", mass, center, orientation, name, lambda m: np.zeros(3))


def box(mass: float, a: float, b: float, c: float, center: npt.ArrayLike = (0.0, 0.0, 0.0),
        orientation: Rotation | npt.ArrayLike | None = None, *, name: str = "") -> Part:
    """A uniform solid rectangular box with edges ``a, b, c`` along its own x, y, z.

    ``I_x = M (b² + c²)/12``, ``I_y = M (a² + c²)/12``, ``I_z = M (a² + b²)/12`` (kg m^2) about
    its centre, products zero (Beer & Johnston, table of mass moments of inertia: rectangular
    prism; from ``∫ x² dm = M a²/12`` for a uniform segment).

    Parameters
    ----------
    mass : float
        kg, > 0.
    a, b, c : float
        Edge lengths in m, >= 0 (a zero edge is a flat plate).
    center : array_like (3,)
        Position of the box's centre ``r_B``, m.
    orientation : Rotation, array_like (3, 3) or (4,), optional
        Box axes to body axes (see :func:`as_dcm`).
    name : str, optional

    Examples
    --------
    >>> box(12.0, 1.0, 2.0, 3.0).inertia.diagonal().tolist()
    [13.0, 10.0, 5.0]
    """
    return _part("box", mass, center, orientation, name,
                 lambda m, a, b, c: m / 12.0 * np.array([b * b + c * c, a * a + c * c,
                                                         a * a + b * b]),
                 a=a, b=b, c=c)


def _tube_moments(m, inner, outer, length):
    """Principal moments (x, y, z) of a uniform tube, axis z (kg m^2)."""
    s = inner * inner + outer * outer
    transverse = m * (3.0 * s + length * length) / 12.0
    return np.array([transverse, transverse, 0.5 * m * s])


def cylinder(mass: float, radius: float, length: float, center: npt.ArrayLike = (0.0, 0.0, 0.0),
             orientation: Rotation | npt.ArrayLike | None = None, *, name: str = "") -> Part:
    """A uniform solid circular cylinder, axis along its own z.

    ``I_z = M r²/2`` (axial), ``I_x = I_y = M (3 r² + L²)/12`` (transverse), kg m^2, about its
    centre (Beer & Johnston, table of mass moments of inertia: circular cylinder).

    Parameters
    ----------
    mass : float
        kg, > 0.
    radius, length : float
        m, >= 0 (``length = 0`` is a thin disk, ``radius = 0`` a thin rod).
    center, orientation, name
        As for :func:`box`.

    Examples
    --------
    >>> cylinder(2.0, 1.0, 3.0).inertia.diagonal().tolist()
    [2.0, 2.0, 1.0]
    """
    return _part("cylinder", mass, center, orientation, name,
                 lambda m, radius, length: _tube_moments(m, 0.0, radius, length),
                 radius=radius, length=length)


def hollow_cylinder(mass: float, inner_radius: float, outer_radius: float, length: float,
                    center: npt.ArrayLike = (0.0, 0.0, 0.0),
                    orientation: Rotation | npt.ArrayLike | None = None, *,
                    name: str = "") -> Part:
    """A uniform thick-walled circular tube, axis along its own z.

    With ``s = r_i² + r_o²``: ``I_z = M s/2`` (axial), ``I_x = I_y = M (3 s + L²)/12``
    (transverse), kg m^2, about its centre (Beer & Johnston, table of mass moments of inertia;
    the difference of two solid cylinders of equal density and length).

    Parameters
    ----------
    mass : float
        kg, > 0.
    inner_radius : float
        m, >= 0 and < ``outer_radius`` (0 is a solid cylinder).
    outer_radius, length : float
        m, >= 0.
    center, orientation, name
        As for :func:`box`.

    Examples
    --------
    >>> hollow_cylinder(4.0, 1.0, 2.0, 0.0).inertia.diagonal().tolist()
    [5.0, 5.0, 10.0]
    """
    inner = _validate.scalar(inner_radius, "inner_radius", nonnegative=True)
    outer = _validate.scalar(outer_radius, "outer_radius", nonnegative=True)
    if not inner < outer:
        raise ValueError(f"inner_radius: must be < outer_radius, got inner_radius={inner:g} m "
                         f">= outer_radius={outer:g} m")
    return _part("hollow cylinder", mass, center, orientation, name,
                 lambda m, inner_radius, outer_radius, length: _tube_moments(
                     m, inner_radius, outer_radius, length),
                 inner_radius=inner, outer_radius=outer, length=length)


def sphere(mass: float, radius: float, center: npt.ArrayLike = (0.0, 0.0, 0.0),
           orientation: Rotation | npt.ArrayLike | None = None, *, name: str = "") -> Part:
    """A uniform solid sphere: ``I = (2/5) M r²`` about every axis through its centre (kg m^2).

    Source: Beer & Johnston, table of mass moments of inertia: sphere. ``radius`` in m, >= 0.
    ``orientation`` is accepted for a uniform signature and changes nothing (isotropic).

    Examples
    --------
    >>> sphere(5.0, 1.0).inertia.diagonal().tolist()
    [2.0, 2.0, 2.0]
    """
    return _part("sphere", mass, center, orientation, name,
                 lambda m, radius: np.full(3, 0.4 * m * radius * radius), radius=radius)


def spherical_shell(mass: float, radius: float, center: npt.ArrayLike = (0.0, 0.0, 0.0),
                    orientation: Rotation | npt.ArrayLike | None = None, *, name: str = "") -> Part:
    """A thin uniform spherical shell: ``I = (2/3) M r²`` about every axis through its centre.

    Source: Beer & Johnston, table of mass moments of inertia: thin spherical shell (the
    ``r``-derivative of the solid sphere's ``(8/15) π ρ r⁵``). ``radius`` in m, >= 0; kg m^2.
    ``orientation`` is accepted for a uniform signature and changes nothing (isotropic).

    Examples
    --------
    >>> spherical_shell(3.0, 1.0).inertia.diagonal().tolist()
    [2.0, 2.0, 2.0]
    """
    return _part("spherical shell", mass, center, orientation, name,
                 lambda m, radius: np.full(3, 2.0 / 3.0 * m * radius * radius), radius=radius)


def rod(mass: float, length: float, center: npt.ArrayLike = (0.0, 0.0, 0.0),
        orientation: Rotation | npt.ArrayLike | None = None, *, name: str = "") -> Part:
    """A thin uniform rod along its own z: ``I_x = I_y = M L²/12``, ``I_z = 0`` (kg m^2).

    Source: Beer & Johnston, table of mass moments of inertia: slender rod. ``length`` in m, >= 0.
    ``center``, ``orientation`` and ``name`` as for :func:`box`.

    Examples
    --------
    >>> rod(12.0, 2.0).inertia.diagonal().tolist()
    [4.0, 4.0, 0.0]
    """
    return _part("rod", mass, center, orientation, name,
                 lambda m, length: np.array([1.0, 1.0, 0.0]) * m * length * length / 12.0,
                 length=length)
