"""Shared pieces of the stability criteria: input checks, the bordered Hessian, result reports.

Nothing here is public API; :mod:`polhode.stability` re-exports what users need.
"""
from __future__ import annotations

import math

import numpy as np

from .. import _validate

#: Two principal moments closer than this (relative to the largest moment) are treated as equal.
#: Exact equality is the degenerate case of the lecture (slides 25-26); this only absorbs the
#: round-off of an inertia that was computed, e.g. by a diagonalisation.
EQUAL_RTOL = 1e-12

AXES = (1, 2, 3)


def _tensor(value, name):
    """The validated (3, 3) tensor of three moments, a tensor, or an object with an
    ``inertia`` attribute (:class:`polhode.Spacecraft`, :class:`polhode.mass.Body`)."""
    if hasattr(value, "locked_inertia"):       # a Spacecraft: its devices held in place
        value = value.locked_inertia
    elif hasattr(value, "inertia") and not isinstance(value, np.ndarray):
        value = value.inertia
    return _validate.inertia_tensor(value, name)


def _is_diagonal(tensor):
    off = tensor - np.diag(tensor.diagonal())
    return np.max(np.abs(off)) <= _validate.INERTIA_RTOL * float(np.max(tensor.diagonal()))


def principal_moments(value, name="inertia"):
    """Principal moments ``(3,)`` (kg m^2) from three moments or a diagonal 3x3 tensor.

    For the criteria whose body axes must themselves be principal (gravity gradient with the
    body axes along the orbit frame, the constant-torque spinner about body axis 3): a tensor
    with products of inertia is refused with a pointer to the diagonalisation. The spin
    criteria take any tensor through :func:`spin_input`.
    """
    tensor = _tensor(value, name)
    if not _is_diagonal(tensor):
        raise ValueError(
            f"{name}: these criteria need the body axes to be principal, but this tensor has "
            f"products of inertia ({tensor.tolist()}); diagonalise it first with "
            "polhode.mass.principal and pass the three principal moments")
    return tensor.diagonal().copy()


def spin_input(inertia, axis, name="inertia"):
    """``(moments, axis, notes)`` for a spin criterion, in polhode's one numbering (principal
    axis k nearest body axis k, :func:`polhode.mass.principal`; docs/conventions.md).

    ``inertia`` is three moments, any 3x3 tensor in body axes (one with products of inertia is
    diagonalised) or an object with an ``inertia`` attribute (a Spacecraft, a Body). ``axis`` is
    a principal-axis number 1, 2 or 3, or a direction in body axes (3,): the principal axis
    nearest it, with a note of the angle between them when they differ.
    """
    from ..mass import principal

    tensor = _tensor(inertia, name)
    notes = []
    if _is_diagonal(tensor):
        moments, C_BP = tensor.diagonal().copy(), np.eye(3)
    else:
        p = principal(tensor)
        moments, C_BP = p.moments, p.C_BP
        tilt = [math.degrees(math.acos(min(1.0, abs(float(C_BP[k, k]))))) for k in range(3)]
        notes.append(f"{name}: diagonalised (polhode.mass.principal); principal axes 1, 2, 3 are "
                     f"{tilt[0]:.3g}, {tilt[1]:.3g}, {tilt[2]:.3g} deg from body axes x, y, z")
    if np.ndim(axis) == 1:
        d, _ = _validate.unit_vector(axis, "axis")
        c = np.abs(C_BP.T @ d)
        k = int(np.argmax(c))
        angle = math.degrees(math.acos(min(1.0, float(c[k]))))
        if angle > 1e-6:
            notes.append(f"axis: the direction {np.round(d, 6).tolist()} (body axes) is "
                         f"{angle:.3g} deg from principal axis {k + 1}, the one analysed")
        return moments, k + 1, notes
    return moments, axis_number(axis), notes


def axis_number(value, name="axis"):
    """A principal-axis number 1, 2 or 3 (the lecture's numbering). Returns the int."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected a principal-axis number 1, 2 or 3 or a direction in "
                         f"body axes, got {value!r}")
    if int(value) not in AXES:
        raise ValueError(f"{name}: expected a principal-axis number 1, 2 or 3 or a direction in "
                         f"body axes, got {value!r}")
    return int(value)


def others(axis):
    """The two other principal axes of ``axis`` (1-based), in increasing order.

    The criteria below are symmetric in these two axes, so their order does not matter; the
    increasing order reproduces the lecture's ``x = w3, y = w1, z = w2`` for ``axis = 3``.
    """
    return tuple(k for k in AXES if k != axis)


def snapped_difference(a, b, scale):
    """``a - b``, set to exactly 0 when ``|a - b| <= EQUAL_RTOL * scale`` (equal moments)."""
    d = float(a) - float(b)
    return 0.0 if abs(d) <= EQUAL_RTOL * scale else d


def axis_kind(moments, axis):
    """'major', 'intermediate', 'minor', 'major (tied)', 'minor (tied)' or 'spherical'."""
    scale = float(np.max(moments))
    i = axis - 1
    d = [snapped_difference(moments[i], moments[k - 1], scale) for k in others(axis)]
    if d[0] == 0.0 and d[1] == 0.0:
        return "spherical"
    if d[0] > 0 and d[1] > 0:
        return "major"
    if d[0] < 0 and d[1] < 0:
        return "minor"
    if d[0] * d[1] < 0:
        return "intermediate"
    # exactly one tie
    return "major (tied)" if max(d) > 0 else "minor (tied)"


def bordered_hessians(moments, axis, rate, wheel_momentum=0.0):
    """Bordered Hessians ``H3``, ``H4`` of slides 33-35 at the spin ``w = rate * e_axis``.

    Minimise ``F = sum I_i w_i^2`` subject to
    ``G = sum_{i != a} I_i^2 w_i^2 + (I_a w_a + h)^2 - Gamma^2 = 0`` with the Lagrangian
    ``L = F + lam G``, variables ordered ``x = w_a, y = w_b, z = w_c`` (``b < c`` the other axes).
    At the critical point ``w_a = n``, ``w_b = w_c = 0``: ``lam = -n / (I_a n + h)``,
    ``dG/dx = 2 I_a (I_a n + h)``, ``d2L/dx2 = 2 I_a (1 + lam I_a)``,
    ``d2L/dy2 = 2 I_b (1 + lam I_b)``, ``d2L/dz2 = 2 I_c (1 + lam I_c)`` and every other entry
    vanishes.

    Parameters
    ----------
    moments : ndarray, shape (3,)
        Principal moments, kg m^2 (validated).
    axis : int
        Spin axis 1, 2 or 3.
    rate : float
        Spin rate ``n`` about ``axis``, rad/s.
    wheel_momentum : float
        ``h = I_R w_R`` of a rotor along ``axis``, N m s (0 for a rigid body, slides 27-29).

    Returns
    -------
    dict or None
        ``None`` when the axial momentum ``I_a n + h`` is zero (the multiplier does not exist);
        otherwise ``lam`` (1/(kg m^2)), ``H3`` (3, 3), ``H4`` (4, 4), ``det_H3``, ``det_H4``
        (closed form ``det H3 = -(dG/dx)^2 d2L/dy2``, ``det H4 = det H3 d2L/dz2``, slide 35) and
        ``factors`` ``(1 + lam I_b, 1 + lam I_c)`` (dimensionless).
    """
    a = axis - 1
    b, c = (k - 1 for k in others(axis))
    i_a, i_b, i_c = (float(moments[k]) for k in (a, b, c))
    gamma_a = i_a * rate + wheel_momentum
    if gamma_a == 0.0:
        return None
    lam = -rate / gamma_a
    g = 2.0 * i_a * gamma_a
    # 1 + lam I_k = ((I_a - I_k) n + h) / (I_a n + h): the difference form keeps exact zeros
    scale = float(np.max(moments))
    f_a = wheel_momentum / gamma_a
    f_b = (snapped_difference(i_a, i_b, scale) * rate + wheel_momentum) / gamma_a
    f_c = (snapped_difference(i_a, i_c, scale) * rate + wheel_momentum) / gamma_a
    d_a, d_b, d_c = 2.0 * i_a * f_a, 2.0 * i_b * f_b, 2.0 * i_c * f_c
    h4 = np.array([[0.0, g, 0.0, 0.0],
                   [g, d_a, 0.0, 0.0],
                   [0.0, 0.0, d_b, 0.0],
                   [0.0, 0.0, 0.0, d_c]])
    det_h3 = -g * g * d_b + 0.0  # "+ 0.0": no -0.0
    return {"lam": lam, "H3": h4[:3, :3].copy(), "H4": h4, "det_H3": det_h3,
            "det_H4": det_h3 * d_c + 0.0, "factors": (f_b, f_c)}


def extremum_kind(factors):
    """Classify the constrained critical point from ``(1 + lam I_b, 1 + lam I_c)``.

    With ``det H3 = -(dG/dx)^2 2 I_b f_b`` and ``det H4 = det H3 2 I_c f_c`` (slide 35) the
    theorem of slide 34 (minimum iff ``det H3 < 0`` and ``det H4 < 0``; maximum iff
    ``det H3 > 0`` and ``det H4 < 0``, the signs alternating from ``(-1)^(m+1)`` for m = 1
    constraint) reads: minimum iff both factors are positive, maximum iff both are negative,
    saddle for opposite signs, 'degenerate' when one vanishes. The factors are used rather than
    the determinants, whose ``(dG/dx)^2`` may underflow for tiny rates.
    """
    f_b, f_c = factors
    if f_b == 0.0 or f_c == 0.0:
        return "degenerate"
    if f_b > 0 and f_c > 0:
        return "minimum"
    if f_b < 0 and f_c < 0:
        return "maximum"
    return "saddle"


def energy_sink_verdict(extremum, factors):
    """'stable' for a constrained minimum, 'unstable' when some direction lowers the energy,
    'degenerate' for a flat (non-isolated) minimum.

    ``factors`` are ``1 + lam I_b`` and ``1 + lam I_c``: on the tangent plane of the momentum
    constraint the Hessian of the Lagrangian is ``diag(2 I_b f_b, 2 I_c f_c)``, so a negative
    factor is a direction of lower energy even when a zero determinant makes the theorem of
    slide 34 silent.
    """
    if extremum == "minimum":
        return "stable"
    if extremum != "degenerate" or min(factors) < 0:
        return "unstable"
    return "degenerate"


def transverse_eigenvalues(frequency, growth):
    """Roots ``+-sqrt(-K)`` of ``s^2 + K = 0``: ``+-i frequency``, ``+-growth`` or ``0, 0``."""
    if frequency is not None:
        return (complex(0.0, frequency), complex(0.0, -frequency))
    if growth is not None:
        return (complex(growth, 0.0), complex(-growth, 0.0))
    return (0j, 0j)


# ---------------------------------------------------------------------------- reports


def json_number(x):
    """A float for JSON: ``None`` for +-inf / nan / None."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def json_complex(z):
    """``[re, im]`` for a complex number."""
    z = complex(z)
    return [float(z.real), float(z.imag)]


def json_matrix(m):
    """Nested lists of floats."""
    return np.asarray(m, dtype=float).tolist()


def fmt(x, unit="", digits=6):
    """Readable number with unit; 'n/a' for None."""
    if x is None:
        return "n/a"
    if isinstance(x, complex):
        return f"{x.real:.{digits}g}{x.imag:+.{digits}g}j"
    x = float(x)
    if math.isinf(x):
        return "+inf" if x > 0 else "-inf"
    text = f"{x:.{digits}g}"
    return f"{text} {unit}".rstrip()


def signed_time_constant(tau, digits=6):
    """A time constant ``tau`` (s) with its sense in words: positive decays, negative grows
    (``exp(-t / tau)``), ``inf`` or None neither."""
    if tau is None or not math.isfinite(tau):
        return "none (no dissipation)"
    return f"{fmt(abs(tau), digits=digits)} s ({'decays' if tau > 0 else 'grows'})"


def fmt_intervals(intervals, unit="", scale=1.0, digits=6):
    """``(-inf, -31.4) U (31.4, +inf) rad/s``."""
    if not intervals:
        return "none"
    parts = [f"({fmt(lo * scale, digits=digits)}, {fmt(hi * scale, digits=digits)})"
             for lo, hi in intervals]
    return " U ".join(parts) + (f" {unit}" if unit else "")


class Report:
    """Mixin for result dataclasses: ``__repr__`` and ``_repr_markdown_`` from ``_rows()``."""

    def _title(self):  # pragma: no cover - overridden
        return type(self).__name__

    def _rows(self):  # pragma: no cover - overridden
        return []

    def _notes(self):
        return tuple(getattr(self, "notes", ()))

    def __repr__(self) -> str:
        rows = self._rows()
        width = max((len(k) for k, _ in rows), default=0)
        lines = [self._title()]
        lines += [f"  {k.ljust(width)} : {v}" for k, v in rows]
        lines += [f"  note: {n}" for n in self._notes()]
        return "\n".join(lines)

    def _repr_markdown_(self):
        lines = [f"**{self._title()}**", "", "| quantity | value |", "|---|---|"]
        lines += [f"| {k} | {v.replace('|', '&#124;')} |" for k, v in self._rows()]
        notes = self._notes()
        if notes:
            lines.append("")
            lines += [f"- {n}" for n in notes]
        return "\n".join(lines) + "\n"


def linear_verdict(real_parts, tol):
    """'unstable' if some real part exceeds ``tol`` (1/s), 'asymptotically stable' if all are
    below ``-tol``, else 'marginally stable' (the linear test is then inconclusive)."""
    real_parts = np.asarray(real_parts, dtype=float)
    if float(np.max(real_parts)) > tol:
        return "unstable"
    if np.all(real_parts < -tol):
        return "asymptotically stable"
    return "marginally stable"


def rate_state_names(sc):
    """Names of the full model's states after the attitude: body rates, wheel speeds, gimbal
    angles, fuel rates, device states (the order of :class:`polhode.core.layout.StateLayout`)."""
    lay = sc.layout
    return (["omega1", "omega2", "omega3"]
            + [f"wheel{k + 1}_speed" for k in range(lay.n_wheels)]
            + [f"cmg{k + 1}_angle" for k in range(lay.n_cmgs)]
            + (["sigma1", "sigma2", "sigma3"] if sc.damper is not None else [])
            + [f"device{d + 1}_{name}" for d, dev in enumerate(sc.devices)
               for name in type(dev).states])
