"""Input checks shared by every public entry point.

Each function takes the user's value and the *name of the parameter* it came from, and either
returns a clean ``float64`` array / float or raises :class:`ValueError` naming that parameter and
the rule it broke. Kernels below :mod:`polhode.core` trust their inputs; this module is why they
can.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

#: Relative tolerance for the symmetry of an inertia tensor and for the triangle inequality.
INERTIA_RTOL = 1e-9
#: A quaternion whose norm is further than this from 1 is an error (closer ones are normalised).
QUAT_NORM_TOL = 1e-3


def finite_array(value, name, shape=None):
    """``value`` as a float64 array, finite, with ``shape`` (``None`` entries are free)."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected numbers, got {value!r}") from exc
    if shape is not None:
        ok = a.ndim == len(shape) and all(s is None or s == n
                                          for s, n in zip(shape, a.shape, strict=True))
        if not ok:
            want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"{name}: expected shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: values must be finite, got {value!r}")
    return a


def vector3(value, name):
    """A finite 3-vector."""
    return finite_array(value, name, (3,))


def scalar(value, name, *, positive=False, nonnegative=False, finite=True):
    """A float; optionally required ``> 0`` or ``>= 0``."""
    if isinstance(value, bool):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a number, got {value!r}") from exc
    if finite and not math.isfinite(x):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    if positive and not x > 0:
        raise ValueError(f"{name}: must be > 0, got {value!r}")
    if nonnegative and not x >= 0:
        raise ValueError(f"{name}: must be >= 0, got {value!r}")
    return x


def unit_vector(value, name, *, warn_tol=1e-6):
    """A nonzero finite 3-vector, normalised. Returns ``(unit, norm)``."""
    v = vector3(value, name)
    n = float(np.linalg.norm(v))
    if not n > 0 or not math.isfinite(n):
        raise ValueError(f"{name}: a direction must have nonzero length, got {value!r}")
    return v / n, n


def inertia_tensor(value, name="inertia"):
    """An inertia tensor (kg m^2) from three principal moments or a 3x3 matrix.

    Rules (each violation raises ``ValueError`` naming ``name``): finite numbers; a (3,) or (3, 3)
    shape; a symmetric matrix (to ``INERTIA_RTOL`` of its largest entry); positive definite; and
    the principal moments satisfy the triangle inequality ``I_i + I_j >= I_k`` (a real mass
    distribution always does; equality is a planar body).

    Returns the symmetric (3, 3) float64 tensor.

    >>> inertia_tensor([10, 30, 20]).diagonal().tolist()
    [10.0, 30.0, 20.0]
    """
    a = finite_array(value, name)
    if a.shape == (3,):
        tensor = np.diag(a)
    elif a.shape == (3, 3):
        scale = float(np.max(np.abs(a))) or 1.0
        if np.max(np.abs(a - a.T)) > INERTIA_RTOL * scale:
            raise ValueError(f"{name}: an inertia tensor must be symmetric, got {a.tolist()}")
        tensor = 0.5 * (a + a.T)
    else:
        raise ValueError(
            f"{name}: expected three principal moments (3,) or a 3x3 tensor, got shape {a.shape}")
    moments = np.linalg.eigvalsh(tensor)
    if not moments[0] > 0:
        raise ValueError(
            f"{name}: an inertia tensor must be positive definite; its principal moments are "
            f"{moments.tolist()} kg m^2")
    lo, mid, hi = moments
    if lo + mid < hi * (1.0 - INERTIA_RTOL):
        raise ValueError(
            f"{name}: principal moments {moments.tolist()} violate the triangle inequality "
            f"I_i + I_j >= I_k ({lo:g} + {mid:g} < {hi:g}); no mass distribution has them")
    return tensor


def quaternion(value, name="q0"):
    """A unit quaternion, scalar first. Norms within ``QUAT_NORM_TOL`` of 1 are normalised."""
    q = finite_array(value, name, (4,))
    n = float(np.linalg.norm(q))
    if abs(n - 1.0) > QUAT_NORM_TOL:
        raise ValueError(
            f"{name}: a quaternion must have unit norm (scalar first, [q0, q1, q2, q3]); "
            f"its norm is {n:g}")
    return q / n


def choice(value, name, options):
    """``value`` must be one of ``options`` (strings)."""
    if value not in options:
        raise ValueError(f"{name}: unknown value {value!r}; expected one of {sorted(options)}")
    return value


def integrator_tolerances(rtol, atol, max_steps):
    """``(rtol, atol, max_steps)`` of an adaptive integrator, checked: ``1e-15 <= rtol < 1``
    (below 1e-15 the error estimate is round-off), ``atol > 0``, ``max_steps`` a positive
    integer."""
    rtol = scalar(rtol, "rtol")
    if not 1e-15 <= rtol < 1.0:
        raise ValueError(f"rtol: must be in [1e-15, 1), got {rtol!r}")
    atol = scalar(atol, "atol", positive=True)
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise ValueError(f"max_steps: expected a positive integer, got {max_steps!r}")
    return rtol, atol, max_steps


def axis(value, name):
    """A body-fixed direction, normalised (a warning if its length was far from 1)."""
    e, norm = unit_vector(value, name)
    if abs(norm - 1.0) > 1e-6:
        warnings.warn(f"{name}: axis of length {norm:g} was normalised to unit length",
                      UserWarning, stacklevel=4)
    return e


def time_table(value, name, *, what):
    """A (n, 2) table of (t [s], value) rows, times strictly increasing."""
    tab = finite_array(value, name)
    if tab.ndim != 2 or tab.shape[1] != 2 or tab.shape[0] < 1:
        raise ValueError(f"{name}: expected rows of (t [s], {what}), shape (n, 2), got {tab.shape}")
    if np.any(np.diff(tab[:, 0]) <= 0):
        bad = int(np.argmax(np.diff(tab[:, 0]) <= 0)) + 1
        raise ValueError(f"{name}: times must be strictly increasing; row {bad} "
                         f"(t = {tab[bad, 0]:g} s) is not after row {bad - 1}")
    return tab


#: The rules of :func:`check_fields`: what each field must be, and what is stored.
FIELD_RULES = {
    "finite": "a finite number (stored as float)",
    "positive": "a finite number > 0",
    "nonnegative": "a finite number >= 0",
    "positive or None": "None, or a finite number > 0",
    "vector": "three finite numbers (stored as a tuple of floats)",
    "axis": "a nonzero direction, three finite numbers (stored normalised, as a tuple of floats; "
            "a warning if its length was far from 1)",
    "inertia": "three principal moments or a 3x3 symmetric tensor, positive definite, satisfying "
               "the triangle inequality, kg m^2 (stored as a tuple of three rows)",
}


def check_fields(model, prefix, **rules):
    """In a frozen dataclass's ``__post_init__`` (a device of the model interface): check each
    field named in ``rules`` and store its clean value, each error naming ``prefix.field``.

    ``rules`` maps a field to one of :data:`FIELD_RULES` (``"positive"``, ``"nonnegative"``,
    ``"finite"``, ``"positive or None"``, ``"vector"``, ``"axis"``, ``"inertia"``). Name
    ``prefix`` after the device's scenario-file table without its final ``s``
    (``torsion_damper`` for ``torsion_dampers``), so that a file's error names its key path.

    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class Arm:
    ...     axis: tuple
    ...     length: float
    ...     def __post_init__(self):
    ...         check_fields(self, "arm", axis="axis", length="positive")
    >>> Arm([0, 0, 1], 2)
    Arm(axis=(0.0, 0.0, 1.0), length=2.0)
    >>> Arm([0, 0, 1], -1.0)
    Traceback (most recent call last):
    ...
    ValueError: arm.length: must be > 0, got -1.0
    """
    for field, rule in rules.items():
        name, value = f"{prefix}.{field}", getattr(model, field)
        if rule not in FIELD_RULES:
            raise ValueError(f"{name}: unknown rule {rule!r}; expected one of "
                             f"{list(FIELD_RULES)}")
        if rule == "positive or None":
            if value is None:
                continue
            rule = "positive"
        if rule == "vector":
            value = tuple(float(v) for v in vector3(value, name))
        elif rule == "axis":
            value = tuple(float(v) for v in axis(value, name))
        elif rule == "inertia":
            value = tuple(tuple(float(v) for v in row) for row in inertia_tensor(value, name))
        else:
            value = scalar(value, name, positive=rule == "positive",
                           nonnegative=rule == "nonnegative")
        object.__setattr__(model, field, value)
