"""Attitude representations and kinematics: quaternions, direction cosine matrices, Euler angles.

Conventions (``docs/conventions.md``, binding):

* ``q = q_NB = [q0, q1, q2, q3]``, scalar first, Hamilton product (``i j = k``); it maps body
  components to inertial ones, ``v_N = q ⊗ v_B ⊗ q*``. Its rotation matrix ``R(q) = C_NB`` is
  the *active* rotation carrying the inertial triad onto the body triad, the same matrix as
  ``scipy.spatial.transform.Rotation.from_quat(q, scalar_first=True).as_matrix()``.
* ``C_BN`` maps inertial components to body ones, ``v_B = C_BN @ v_N`` (the lecture's
  ``C_N^B``); it is the *passive* matrix of the same attitude, ``C_BN = R(q).T``.
* Euler sequence ``"ijk"`` (intrinsic axis order, one of :data:`SEQUENCES`), angles
  ``(a1, a2, a3)`` in rad: ``C_BN = R_k(a3) R_j(a2) R_i(a1)`` with ``R_m`` the passive elementary
  rotation, i.e. ``C_NB = Rotation.from_euler("IJK", [a1, a2, a3])`` (scipy's upper case letters
  are intrinsic rotations).
* Arrays carry components on the last axis and may be stacked: quaternions ``(..., 4)``,
  vectors and angle triples ``(..., 3)``, matrices ``(..., 3, 3)``; time first in trajectories.

Conversions reuse :class:`scipy.spatial.transform.Rotation`; the kinematic equations of every
Euler sequence come from one generic kernel in :mod:`polhode.core.euler`.

>>> import numpy as np
>>> q = euler_to_quat([0.3, 0.2, 0.1], "321")
>>> bool(np.allclose(quat_to_euler(q, "321"), [0.3, 0.2, 0.1]))
True
"""
from __future__ import annotations

import warnings

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from ._validate import QUAT_NORM_TOL, finite_array
from .core import euler as _euler
from .core.euler import GIMBAL_LOCK_TOL

__all__ = [
    "SEQUENCES", "GIMBAL_LOCK_TOL", "DCM_ORTHO_TOL", "LOCK_REFINE_TOL",
    "quat_multiply", "quat_conjugate", "quat_normalize", "quat_rotate", "quat_from_axis_angle",
    "quat_to_dcm", "dcm_to_quat", "quat_continuous", "quat_rates",
    "euler_to_quat", "quat_to_euler", "euler_to_dcm", "dcm_to_euler",
    "euler_kinematics_matrix", "euler_rates", "omega_from_euler_rates",
]

#: The twelve Euler sequences, by intrinsic axis order: six symmetric ``"iji"``, six asymmetric.
SEQUENCES = ("121", "123", "131", "132", "212", "213", "231", "232", "312", "313", "321", "323")
#: A matrix ``C`` is accepted as a direction cosine matrix when ``max|C C^T - Id| <= DCM_ORTHO_TOL``
#: and ``det C > 0``.
DCM_ORTHO_TOL = 1e-6
#: Within ``|sin a2|`` (symmetric) or ``|cos a2|`` (asymmetric) ``< LOCK_REFINE_TOL`` of gimbal
#: lock, :func:`quat_to_euler` and :func:`dcm_to_euler` split ``a1``/``a3`` themselves (scipy's
#: ``as_euler`` forces ``a3 = 0`` within 1e-7 rad of lock, an attitude error up to ~2e-7 rad).
LOCK_REFINE_TOL = 1e-6

_LETTERS = "XYZ"


# --------------------------------------------------------------------------- validation helpers
def _stack(value: npt.ArrayLike, name: str, last: int) -> npt.NDArray[np.float64]:
    """A finite float64 array of shape ``(..., last)``."""
    a = finite_array(value, name)
    if a.ndim == 0 or a.shape[-1] != last:
        raise ValueError(f"{name}: expected shape (..., {last}) with components on the last axis, "
                         f"got shape {a.shape}")
    return a


def _unit_quats(value: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    """Unit quaternions ``(..., 4)``; norms within ``QUAT_NORM_TOL`` of 1 are normalised."""
    q = _stack(value, name, 4)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    bad = np.abs(n - 1.0) > QUAT_NORM_TOL
    if np.any(bad):
        worst = float(n.ravel()[np.argmax(np.abs(n - 1.0).ravel())])
        raise ValueError(f"{name}: a quaternion must have unit norm (scalar first, "
                         f"[q0, q1, q2, q3]); found norm {worst:g} (tolerance {QUAT_NORM_TOL:g})")
    return q / n


def _dcm(value: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    """Direction cosine matrices ``(..., 3, 3)``: orthonormal, right-handed."""
    c = finite_array(value, name)
    if c.ndim < 2 or c.shape[-2:] != (3, 3):
        raise ValueError(f"{name}: expected shape (..., 3, 3), got {c.shape}")
    err = np.abs(c @ np.swapaxes(c, -1, -2) - np.eye(3)).max(axis=(-2, -1))
    if np.any(err > DCM_ORTHO_TOL):
        raise ValueError(f"{name}: a direction cosine matrix must be orthonormal; "
                         f"max|C C^T - Id| = {float(err.max()):.3g} > {DCM_ORTHO_TOL:g}")
    if np.any(np.linalg.det(c) <= 0):
        raise ValueError(f"{name}: a direction cosine matrix must be a proper rotation "
                         f"(det = +1); found a reflection (det = -1)")
    return c


def _sequence(seq):
    """Axis indices ``(i, j, k)`` (0, 1, 2) of a valid sequence string."""
    if not isinstance(seq, str) or seq not in SEQUENCES:
        raise ValueError(
            f"seq: unknown Euler sequence {seq!r}; expected one of the twelve intrinsic axis "
            f"orders {', '.join(SEQUENCES)} (a string of axes 1, 2, 3, consecutive axes distinct)")
    return int(seq[0]) - 1, int(seq[1]) - 1, int(seq[2]) - 1


def _scipy_seq(seq):
    """scipy's intrinsic (upper case) spelling of ``seq``, e.g. ``"313" -> "ZXZ"``."""
    i, j, k = _sequence(seq)
    return _LETTERS[i] + _LETTERS[j] + _LETTERS[k]


def _as_rows(a, last):
    """``a`` reshaped to a C-contiguous float64 ``(n, last)`` block, and the leading shape."""
    lead = a.shape[:-1]
    return np.ascontiguousarray(a.reshape(-1, last), dtype=np.float64), lead


def _join(w, v):
    """Concatenate scalar parts ``(..., 1)`` and vector parts ``(..., 3)`` after broadcasting."""
    lead = np.broadcast_shapes(w.shape[:-1], v.shape[:-1])
    return np.concatenate([np.broadcast_to(w, lead + (1,)), np.broadcast_to(v, lead + (3,))],
                          axis=-1)


def _check_broadcast(a, b, names):
    """Raise a ValueError naming both parameters if their leading shapes do not broadcast."""
    try:
        np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    except ValueError as exc:
        raise ValueError(f"{names[0]} and {names[1]}: stacks of shapes {a.shape} and {b.shape} "
                         f"do not broadcast") from exc


def _canonical(q):
    """``q`` with the sign chosen so that ``q0 >= 0``."""
    return np.where(q[..., :1] < 0, -q, q)


# --------------------------------------------------------------------------- quaternion algebra
def quat_multiply(p: npt.ArrayLike, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Hamilton product ``p ⊗ q`` of quaternions (scalar first), broadcast over stacks.

    It composes like matrices: ``R(p ⊗ q) = R(p) R(q)`` with ``R`` the active rotation matrix
    (``R(q) = C_NB``), so ``quat_to_dcm(p ⊗ q) = quat_to_dcm(q) @ quat_to_dcm(p)`` in the passive
    ``C_BN`` form. With ``q_NB = q_NA ⊗ q_AB`` frames chain like ``C_NB = C_NA C_AB``.
    Unit norm is not required (this is the algebra).

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions ``[w, x, y, z]`` (dimensionless), broadcast against each other.

    Returns
    -------
    ndarray, shape (..., 4)

    Notes
    -----
    ``p ⊗ q = [p0 q0 - p·q, p0 q + q0 p + p x q]`` (Hamilton, ``i j = k``; Schaub & Junkins
    eq. 3.100 with scalar first).

    >>> quat_multiply([0, 1, 0, 0], [0, 0, 1, 0]).tolist()   # i j = k
    [0.0, 0.0, 0.0, 1.0]
    """
    p = _stack(p, "p", 4)
    q = _stack(q, "q", 4)
    _check_broadcast(p, q, ("p", "q"))
    p0, pv = p[..., :1], p[..., 1:]
    q0, qv = q[..., :1], q[..., 1:]
    w = p0 * q0 - np.sum(pv * qv, axis=-1, keepdims=True)
    v = p0 * qv + q0 * pv + np.cross(pv, qv)
    return _join(w, v)


def quat_conjugate(q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Conjugate ``q* = [q0, -q1, -q2, -q3]`` (the inverse of a unit quaternion), shape (..., 4).

    For ``q = q_NB``, ``q*`` is ``q_BN``: it maps inertial components to body ones.

    >>> quat_conjugate([1.0, 2.0, 3.0, 4.0]).tolist()
    [1.0, -2.0, -3.0, -4.0]
    """
    q = _stack(q, "q", 4)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``q / |q|`` over stacks (..., 4); a zero quaternion raises ValueError.

    >>> quat_normalize([2.0, 0.0, 0.0, 0.0]).tolist()
    [1.0, 0.0, 0.0, 0.0]
    """
    q = _stack(q, "q", 4)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n == 0):
        raise ValueError("q: cannot normalise a zero quaternion (norm 0)")
    return q / n


def quat_rotate(q: npt.ArrayLike, v_B: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Body components to inertial ones: ``v_N = q ⊗ [0, v_B] ⊗ q* = C_NB v_B``.

    Active sense for the vector (``R(q) v``), equivalently the passive change of components from
    B to N for ``q = q_NB``. Same as ``Rotation.from_quat(q, scalar_first=True).apply(v_B)``.
    For the opposite map use ``quat_rotate(quat_conjugate(q), v_N)``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit attitude quaternions ``q_NB`` (norm within ``QUAT_NORM_TOL`` of 1; normalised).
    v_B : array_like, shape (..., 3)
        Vectors in body components (any unit), broadcast against ``q``.

    Returns
    -------
    v_N : ndarray, shape (..., 3)
        The same vectors in inertial components (same unit).

    Notes
    -----
    ``v_N = v + 2 q0 (q_v x v) + 2 q_v x (q_v x v)`` (Schaub & Junkins sec. 3.5).

    >>> import numpy as np
    >>> q = quat_from_axis_angle([0, 0, 1], np.pi / 2)   # B is N turned 90 deg about 3
    >>> np.round(quat_rotate(q, [1.0, 0.0, 0.0]), 12).tolist()   # body 1 axis along inertial 2
    [0.0, 1.0, 0.0]
    """
    q = _unit_quats(q, "q")
    v = _stack(v_B, "v_B", 3)
    _check_broadcast(q, v, ("q", "v_B"))
    q0, qv = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(qv, v)
    return v + q0 * t + np.cross(qv, t)


def quat_from_axis_angle(axis: npt.ArrayLike, angle: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The quaternion ``[cos(angle/2), sin(angle/2) e]`` of a rotation by ``angle`` about ``e``.

    Active sense: rotating N by ``angle`` (rad, right-handed) about the unit axis ``e`` gives B,
    so ``q_NB`` maps B components to N and ``e`` has the same components in N and B. ``q0`` is
    negative for ``|angle| > pi`` (no sign canonicalisation).

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axis (nonzero, normalised here).
    angle : array_like, shape (...)
        Rotation angle in rad, broadcast against ``axis[..., 0]``.

    Returns
    -------
    q : ndarray, shape (..., 4)

    >>> import numpy as np
    >>> np.round(quat_from_axis_angle([0, 0, 2.0], np.pi), 12).tolist()
    [0.0, 0.0, 0.0, 1.0]
    """
    e = _stack(axis, "axis", 3)
    n = np.linalg.norm(e, axis=-1, keepdims=True)
    if np.any(n == 0):
        raise ValueError("axis: a rotation axis must have nonzero length")
    a = finite_array(angle, "angle")[..., None]
    _check_broadcast(e, a, ("axis", "angle"))
    half = 0.5 * a
    w = np.cos(half)
    v = np.sin(half) * (e / n)
    return _join(w, v)


def quat_to_dcm(q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Direction cosine matrix ``C_BN`` (passive, N to B components) of ``q = q_NB``.

    ``C_BN = R(q).T`` with ``R(q) = Rotation.from_quat(q, scalar_first=True).as_matrix()`` the
    active matrix ``C_NB``; ``q`` and ``-q`` give the same matrix.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions (norm within ``QUAT_NORM_TOL`` of 1; normalised).

    Returns
    -------
    C_BN : ndarray, shape (..., 3, 3)

    >>> import numpy as np
    >>> C = quat_to_dcm(quat_from_axis_angle([0, 0, 1], 0.5))
    >>> bool(np.allclose(C, [[np.cos(.5), np.sin(.5), 0], [-np.sin(.5), np.cos(.5), 0], [0, 0, 1]]))
    True
    """
    q = _unit_quats(q, "q")
    rows, lead = _as_rows(q, 4)
    c_nb = Rotation.from_quat(rows, scalar_first=True).as_matrix()
    return np.swapaxes(c_nb, -1, -2).reshape(lead + (3, 3))


def dcm_to_quat(C_BN: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The quaternion ``q = q_NB`` (scalar first, ``q0 >= 0``) of a direction cosine matrix.

    Inverse of :func:`quat_to_dcm`: ``C_BN`` is passive (N to B components); scipy's
    ``Rotation.from_matrix`` receives the active ``C_NB = C_BN.T``.

    Parameters
    ----------
    C_BN : array_like, shape (..., 3, 3)
        Proper orthonormal matrices (within ``DCM_ORTHO_TOL``).

    Returns
    -------
    q : ndarray, shape (..., 4)
        Unit quaternions with ``q0 >= 0``.

    >>> import numpy as np
    >>> q = dcm_to_quat(np.diag([1.0, -1.0, -1.0]))    # half turn about axis 1
    >>> np.round(np.abs(q), 12).tolist()
    [0.0, 1.0, 0.0, 0.0]
    """
    c = _dcm(C_BN, "C_BN")
    lead = c.shape[:-2]
    c_nb = np.swapaxes(c.reshape(-1, 3, 3), -1, -2)
    q = Rotation.from_matrix(c_nb).as_quat(scalar_first=True)
    return _canonical(q).reshape(lead + (4,))


def quat_continuous(q_series: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Remove sign flips along time: flip ``q[n]`` where it points away from ``q[n-1]``.

    ``q`` and ``-q`` are the same attitude; after this the series has
    ``q[n] · q[n-1] >= 0`` for every ``n`` (the first sample keeps its sign), so it is continuous
    wherever the attitude is. Only signs change; each sample's attitude is untouched.

    Parameters
    ----------
    q_series : array_like, shape (n, ..., 4)
        Quaternions, time on the first axis (further axes are independent series).

    Returns
    -------
    ndarray, shape (n, ..., 4)

    >>> quat_continuous([[1, 0, 0, 0], [-1, 0, 0, 0], [-1, 0, 0, 0]])[:, 0].tolist()
    [1.0, 1.0, 1.0]
    """
    q = _stack(q_series, "q_series", 4)
    if q.ndim < 2:
        raise ValueError(f"q_series: expected shape (n, ..., 4) with time first, got {q.shape}")
    d = np.sum(q[1:] * q[:-1], axis=-1)
    flip = np.where(d < 0, -1.0, 1.0)
    sign = np.concatenate([np.ones_like(flip[:1]), np.cumprod(flip, axis=0)], axis=0)
    return q * sign[..., None]


def quat_rates(q: npt.ArrayLike, omega_BN_B: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Quaternion kinematic equation ``dq/dt = ½ q ⊗ [0, omega_BN_B]`` (1/s).

    ``q = q_NB``, ``omega_BN_B`` the angular velocity of B relative to N in body components
    (rad/s). The equation is linear in ``q`` and never singular; ``q`` is not normalised here
    (an integrator's small norm drift is passed through unchanged). Same law as the kernel
    :func:`polhode.core.quaternion.qdot`.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    omega_BN_B : array_like, shape (..., 3)
        rad/s, broadcast against ``q``.

    Returns
    -------
    dq/dt : ndarray, shape (..., 4), in 1/s

    >>> quat_rates([1.0, 0, 0, 0], [0.0, 0.0, 2.0]).tolist()
    [0.0, 0.0, 0.0, 1.0]
    """
    q = _stack(q, "q", 4)
    w = _stack(omega_BN_B, "omega_BN_B", 3)
    _check_broadcast(q, w, ("q", "omega_BN_B"))
    pure = _join(np.zeros_like(w[..., :1]), w)
    return 0.5 * quat_multiply(q, pure)


# --------------------------------------------------------------------------- Euler angles
def euler_to_quat(angles: npt.ArrayLike, seq: str) -> npt.NDArray[np.float64]:
    """Quaternion ``q_NB`` (``q0 >= 0``) of the Euler angles ``(a1, a2, a3)`` of ``seq``.

    ``C_BN = R_k(a3) R_j(a2) R_i(a1)`` (passive elementary rotations), i.e. the active
    ``C_NB = Rotation.from_euler("IJK", angles)`` (scipy intrinsic, upper case).

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        rad, in sequence order.
    seq : str
        One of :data:`SEQUENCES`, e.g. ``"313"``.

    Returns
    -------
    q : ndarray, shape (..., 4), with ``q0 >= 0``

    >>> import numpy as np
    >>> np.round(euler_to_quat([np.pi / 2, 0, 0], "313"), 12).tolist()
    [0.707106781187, 0.0, 0.0, 0.707106781187]
    """
    letters = _scipy_seq(seq)
    a = _stack(angles, "angles", 3)
    rows, lead = _as_rows(a, 3)
    q = Rotation.from_euler(letters, rows).as_quat(scalar_first=True)
    return _canonical(q).reshape(lead + (4,))


def _levi_civita(a, b, c):
    """``epsilon_abc`` for distinct axis indices: +1 cyclic (0, 1, 2), -1 anticyclic."""
    return 1.0 if (b - a) % 3 == 1 else -1.0


def _elementary(m, angle):
    """Passive elementary rotations ``R_m(angle)``, shape ``angle.shape + (3, 3)``."""
    return quat_to_dcm(quat_from_axis_angle(np.eye(3)[m], angle))


def _split_near_lock(C, a2, i, j, k):
    """Angles ``(a1, a2, a3)`` from ``C_BN`` (n, 3, 3) and an accurate ``a2`` near gimbal lock.

    Row ``i`` (symmetric) or ``k`` (asymmetric) of ``C_BN = R_k(a3) R_j(a2) R_i(a1)`` does not
    depend on ``a3``: it is ``c2 e_i + s2 s1 e_j - eps s2 c1 e_m`` (``k == i``, ``m`` the third
    axis, ``eps = epsilon_ijm``, ``s2 >= 0``) or ``eps s2 e_i - eps c2 s1 e_j + c2 c1 e_k``
    (``eps = epsilon_ijk``, ``c2 >= 0``), which gives ``a1`` by ``atan2``. Then
    ``R_k(a3) = C_BN R_i(a1)^T R_j(a2)^T`` gives ``a3`` consistently with that ``a1``, so the
    three angles reproduce ``C_BN`` to round-off even where ``a1`` alone is ill-defined.
    """
    if i == k:
        m = 3 - i - j
        a1 = np.arctan2(C[:, i, j], -_levi_civita(i, j, m) * C[:, i, m])
    else:
        a1 = np.arctan2(-_levi_civita(i, j, k) * C[:, k, j], C[:, k, k])
    M = C @ np.swapaxes(_elementary(i, a1), -1, -2) @ np.swapaxes(_elementary(j, a2), -1, -2)
    n1, n2 = (k + 1) % 3, (k + 2) % 3
    a3 = np.arctan2(M[:, n1, n2], M[:, n1, n1])
    return np.stack([a1, a2, a3], axis=-1)


def _euler_angles(rotation, seq):
    """Euler angles of a (1-D) scipy ``Rotation`` for ``seq``, exact near gimbal lock too.

    scipy's ``as_euler`` (1.17) sets ``a3 = 0`` whenever ``a2`` is within 1e-7 rad of the
    singularity, which misplaces the attitude by up to about ``2 |a2 - singular|``; there (we use
    the wider band ``|sin a2|`` or ``|cos a2| < LOCK_REFINE_TOL``) ``a1`` and ``a3`` are
    recomputed from the matrix by :func:`_split_near_lock`, keeping scipy's accurate ``a2``.
    """
    i, j, k = _sequence(seq)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Gimbal lock detected", category=UserWarning)
        angles = rotation.as_euler(_scipy_seq(seq))
    dist = np.abs(np.sin(angles[:, 1])) if i == k else np.abs(np.cos(angles[:, 1]))
    near = dist < LOCK_REFINE_TOL
    if np.any(near):
        C = np.swapaxes(rotation[near].as_matrix(), -1, -2)
        angles[near] = _split_near_lock(C, angles[near, 1], i, j, k)
    return angles


def quat_to_euler(q: npt.ArrayLike, seq: str) -> npt.NDArray[np.float64]:
    """Euler angles ``(a1, a2, a3)`` (rad) of ``seq`` for the attitude ``q = q_NB``.

    Inverse of :func:`euler_to_quat` (passive ``C_BN = R_k(a3) R_j(a2) R_i(a1)``), computed by
    ``Rotation.as_euler("IJK")``. Ranges: ``a1, a3`` in ``[-pi, pi]``; ``a2`` in ``[0, pi]`` for
    symmetric sequences and ``[-pi/2, pi/2]`` for asymmetric ones. At gimbal lock (``a2 = 0, pi``
    or ``±pi/2``) only ``a1 ± a3`` is defined and the split is arbitrary; near it (``|sin a2|``
    or ``|cos a2| < LOCK_REFINE_TOL``) ``a1`` and ``a3`` are recomputed from the matrix, because
    scipy forces ``a3 = 0`` within 1e-7 rad of lock at a cost of up to ~2e-7 rad of attitude.
    The returned triple reproduces the attitude to round-off everywhere (compare matrices, not
    angles, near lock).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions.
    seq : str
        One of :data:`SEQUENCES`.

    Returns
    -------
    angles : ndarray, shape (..., 3), rad

    >>> import numpy as np
    >>> q = quat_from_axis_angle([1, 0, 0], 0.25)
    >>> np.round(quat_to_euler(q, "123"), 12).tolist()
    [0.25, 0.0, 0.0]
    """
    _sequence(seq)
    q = _unit_quats(q, "q")
    rows, lead = _as_rows(q, 4)
    angles = _euler_angles(Rotation.from_quat(rows, scalar_first=True), seq)
    return angles.reshape(lead + (3,))


def euler_to_dcm(angles: npt.ArrayLike, seq: str) -> npt.NDArray[np.float64]:
    """Direction cosine matrix ``C_BN = R_k(a3) R_j(a2) R_i(a1)`` of the Euler angles of ``seq``.

    Passive elementary rotations ``R_m`` (N to B components). For ``"321"`` relative to the
    orbit frame A, ``euler_to_dcm([theta3, theta2, theta1], "321")`` is the lecture's ``C_A^B``
    (slide 49).

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        rad, in sequence order.
    seq : str
        One of :data:`SEQUENCES`.

    Returns
    -------
    C_BN : ndarray, shape (..., 3, 3)

    >>> import numpy as np
    >>> C = euler_to_dcm([0.0, 0.0, 0.3], "123")       # R_3(0.3)
    >>> bool(np.allclose(C[0], [np.cos(.3), np.sin(.3), 0.0]))
    True
    """
    letters = _scipy_seq(seq)
    a = _stack(angles, "angles", 3)
    rows, lead = _as_rows(a, 3)
    c_nb = Rotation.from_euler(letters, rows).as_matrix()
    return np.swapaxes(c_nb, -1, -2).reshape(lead + (3, 3))


def dcm_to_euler(C_BN: npt.ArrayLike, seq: str) -> npt.NDArray[np.float64]:
    """Euler angles ``(a1, a2, a3)`` (rad) of ``seq`` with ``C_BN = R_k(a3) R_j(a2) R_i(a1)``.

    Passive ``C_BN`` (N to B components); ranges and gimbal-lock behaviour as in
    :func:`quat_to_euler`.

    Parameters
    ----------
    C_BN : array_like, shape (..., 3, 3)
        Proper orthonormal matrices (within ``DCM_ORTHO_TOL``).
    seq : str
        One of :data:`SEQUENCES`.

    Returns
    -------
    angles : ndarray, shape (..., 3), rad

    >>> import numpy as np
    >>> np.round(dcm_to_euler(euler_to_dcm([0.1, 0.2, 0.3], "232"), "232"), 12).tolist()
    [0.1, 0.2, 0.3]
    """
    _sequence(seq)
    c = _dcm(C_BN, "C_BN")
    lead = c.shape[:-2]
    c_nb = np.swapaxes(c.reshape(-1, 3, 3), -1, -2)
    angles = _euler_angles(Rotation.from_matrix(c_nb), seq)
    return angles.reshape(lead + (3,))


# --------------------------------------------------------------------------- Euler kinematics
def _pair(angles, other, other_name):
    """Broadcast ``angles`` and ``other`` (both (..., 3)) to one (n, 3) block each."""
    a = _stack(angles, "angles", 3)
    b = _stack(other, other_name, 3)
    try:
        a, b = np.broadcast_arrays(a, b)
    except ValueError as exc:
        raise ValueError(f"angles and {other_name}: shapes {a.shape} and {b.shape} do not "
                         f"broadcast") from exc
    lead = a.shape[:-1]
    return (np.ascontiguousarray(a.reshape(-1, 3)), np.ascontiguousarray(b.reshape(-1, 3)),
            lead)


def euler_kinematics_matrix(angles: npt.ArrayLike, seq: str) -> npt.NDArray[np.float64]:
    """The matrix ``B(angles)`` with ``omega_BN_B = B @ [a1', a2', a3']`` for ``seq``.

    Columns: ``R_k(a3) R_j(a2) e_i``, ``R_k(a3) e_j``, ``e_k`` (the three rotation axes in body
    components; passive ``R_m``). ``det B = ±sin(a2)`` (symmetric) or ``±cos(a2)``
    (asymmetric). Lecture slides 14-15 ("313"), 45 ("123"), 49 ("321").

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        rad, in sequence order.
    seq : str
        One of :data:`SEQUENCES`.

    Returns
    -------
    B : ndarray, shape (..., 3, 3), dimensionless

    >>> euler_kinematics_matrix([0.0, 0.0, 0.0], "123").tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    i, j, k = _sequence(seq)
    a = _stack(angles, "angles", 3)
    rows, lead = _as_rows(a, 3)
    out = np.empty((rows.shape[0], 3, 3))
    _euler.euler_matrix_many(rows, i, j, k, out)
    return out.reshape(lead + (3, 3))


def omega_from_euler_rates(angles: npt.ArrayLike, rates: npt.ArrayLike,
                           seq: str) -> npt.NDArray[np.float64]:
    """Angular velocity ``omega_BN_B = B(angles) @ rates`` (rad/s) from Euler-angle rates.

    Defined at every attitude, gimbal lock included. Kernel:
    :func:`polhode.core.euler.omega_from_euler_rates_kernel`.

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        rad, in sequence order.
    rates : array_like, shape (..., 3)
        ``[a1', a2', a3']`` in rad/s, broadcast against ``angles``.
    seq : str
        One of :data:`SEQUENCES`.

    Returns
    -------
    omega_BN_B : ndarray, shape (..., 3), rad/s

    >>> import numpy as np
    >>> # slide 14: omega_3 = psi' + phi' cos(theta) for "313" (phi, theta, psi)
    >>> w = omega_from_euler_rates([0.0, np.pi / 3, 0.0], [2.0, 0.0, 1.0], "313")
    >>> round(float(w[2]), 12)
    2.0
    """
    i, j, k = _sequence(seq)
    a, r, lead = _pair(angles, rates, "rates")
    out = np.empty_like(a)
    _euler.omega_from_euler_rates_many(a, r, i, j, k, out)
    return out.reshape(lead + (3,))


def euler_rates(angles: npt.ArrayLike, omega_BN_B: npt.ArrayLike,
                seq: str) -> npt.NDArray[np.float64]:
    """Euler-angle kinematic equations: ``[a1', a2', a3'] = B(angles)^-1 @ omega_BN_B`` (rad/s).

    One generic law for all twelve sequences (:mod:`polhode.core.euler`); it reproduces the
    lecture's explicit forms (slides 14-15 "313", 45 "123", 49 "321"). For angles relative to a
    rotating frame A (e.g. the orbit frame) pass ``omega_BA_B`` instead.

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        rad, in sequence order.
    omega_BN_B : array_like, shape (..., 3)
        rad/s, body components, broadcast against ``angles``.
    seq : str
        One of :data:`SEQUENCES`.

    Returns
    -------
    rates : ndarray, shape (..., 3), rad/s

    Raises
    ------
    ValueError
        At gimbal lock: ``|sin a2| < GIMBAL_LOCK_TOL`` for a symmetric sequence (``a2`` near 0 or
        pi), ``|cos a2| < GIMBAL_LOCK_TOL`` for an asymmetric one (``a2`` near ``±pi/2``). The
        message names the sequence and the angle. Use :func:`quat_rates` there.

    >>> import numpy as np
    >>> # slide 45, "123": theta2' = w1 sin(theta3) + w2 cos(theta3)
    >>> r = euler_rates([0.1, 0.2, np.pi / 2], [1.0, 0.0, 0.0], "123")
    >>> round(float(r[1]), 12)
    1.0
    """
    i, j, k = _sequence(seq)
    a, w, lead = _pair(angles, omega_BN_B, "omega_BN_B")
    out = np.empty_like(a)
    first = _euler.euler_rates_many(a, w, i, j, k, out)
    if first >= 0:
        a2 = float(a[first, 1])
        if i == k:
            fn, where, val = "sin", "a2 = 0 or pi", abs(np.sin(a2))
        else:
            fn, where, val = "cos", "a2 = ±pi/2", abs(np.cos(a2))
        raise ValueError(
            f"angles: Euler sequence {seq!r} is singular (gimbal lock) at a2 = {a2!r} rad: "
            f"|{fn}(a2)| = {val:.3g} < GIMBAL_LOCK_TOL = {GIMBAL_LOCK_TOL:g} ({where}); the "
            f"angle rates are undefined there. Use the quaternion kinematics (quat_rates) or "
            f"another sequence")
    return out.reshape(lead + (3,))
