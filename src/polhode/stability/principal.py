"""Stability of a pure spin about a principal axis: rigid body and energy sink (slides 25-29).

Two models, two answers:

* **Rigid body** (slide 26). Perturbing ``w = n e_a`` in Euler's equations and dropping second-
  order terms gives, for either transverse axis ``b`` or ``c``,

  ``d2(dw_b)/dt2 + K dw_b = 0``,  ``K = n^2 (I_a - I_b)(I_a - I_c) / (I_b I_c)``  [rad^2/s^2],

  and ``d(dw_a)/dt = 0``. ``K > 0`` (major or minor axis): marginally stable, the transverse
  rates oscillate at the body-frame nutation frequency ``sqrt(K)``. ``K < 0`` (intermediate
  axis): unstable, growth rate ``sqrt(-K)``. The linear system is
  ``d/dt [dw_a, dw_b, dw_c] = A [dw_a, dw_b, dw_c]`` with eigenvalues ``0, +-sqrt(-K)``.
* **Energy sink** (slides 27-29, theorem of slides 33-35). With internal dissipation the
  angular momentum is kept and the energy decreases, so only a constrained minimum of the
  kinetic energy at fixed momentum is stable: the *major-axis rule*. The bordered Hessians at
  ``w = n e_a`` have ``det H3 = -8 I_a^4 n^2 I_b (1 - I_b/I_a)`` and
  ``det H4 = det H3 * 2 I_c (1 - I_c/I_a)``; both are negative (a minimum) only for the major
  axis.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _validate
from ..units import to_rpm
from . import _common as C


@dataclass(frozen=True, repr=False)
class PrincipalSpinResult(C.Report):
    """Verdicts for a spin about a principal axis (see :func:`principal_spin`).

    All quantities in SI units.

    Attributes
    ----------
    moments : tuple of 3 float
        Principal moments ``(I1, I2, I3)``, kg m^2.
    axis : int
        Spin axis 1, 2 or 3.
    rate : float
        Spin rate ``n``, rad/s.
    axis_kind : str
        'major', 'intermediate', 'minor', 'major (tied)', 'minor (tied)' or 'spherical'.
    stiffness : float
        ``K = n^2 (I_a - I_b)(I_a - I_c) / (I_b I_c)``, rad^2/s^2 (slide 26).
    rigid_verdict : str
        'marginally stable' (``K > 0``), 'unstable' (``K < 0``) or 'degenerate' (``K = 0``).
    nutation_frequency : float or None
        ``sqrt(K)``, rad/s, frequency of the transverse body rates; None unless ``K > 0``.
    growth_rate : float or None
        ``sqrt(-K)``, 1/s; None unless ``K < 0``.
    e_folding_time : float or None
        ``1 / growth_rate``, s.
    eigenvalues : tuple of 3 complex
        Of the linearised Euler equations in ``(dw_a, dw_b, dw_c)``: ``(0, +sqrt(-K), -sqrt(-K))``,
        1/s.
    energy_sink_verdict : str
        'stable' (constrained energy minimum), 'unstable' or 'degenerate'.
    energy_extremum : str
        'minimum', 'maximum', 'saddle' or 'degenerate' (of the kinetic energy at fixed momentum).
    lagrange_multiplier : float or None
        ``lam* = -1 / I_a``, 1/(kg m^2); None at rest.
    H3, H4 : tuple of tuples or None
        Bordered Hessians of slide 34 with the variables ordered ``(w_a, w_b, w_c)``.
    det_H3, det_H4 : float or None
        Their determinants, kg^5 m^10 s^-2 and kg^6 m^12 s^-2.
    notes : tuple of str
        What the degenerate cases mean physically.

    ``to_dict()`` keys: ``moments``, ``axis``, ``rate``, ``rate_rpm``, ``axis_kind``,
    ``stiffness``, ``rigid_verdict``, ``nutation_frequency``, ``nutation_period``,
    ``growth_rate``, ``e_folding_time``, ``eigenvalues`` (list of ``[re, im]``),
    ``energy_sink_verdict``, ``energy_extremum``, ``lagrange_multiplier``, ``H3``, ``H4``,
    ``det_H3``, ``det_H4``, ``notes``; missing values are ``None``.
    """

    moments: tuple[float, ...]
    axis: int
    rate: float
    axis_kind: str
    stiffness: float
    rigid_verdict: str
    nutation_frequency: float | None
    growth_rate: float | None
    e_folding_time: float | None
    eigenvalues: tuple[complex, ...]
    energy_sink_verdict: str
    energy_extremum: str
    lagrange_multiplier: float | None
    H3: tuple[tuple[float, ...], ...] | None
    H4: tuple[tuple[float, ...], ...] | None
    det_H3: float | None
    det_H4: float | None
    notes: tuple[str, ...] = field(default=())

    @property
    def nutation_period(self) -> float | None:
        """``2 pi / nutation_frequency``, s (None unless marginally stable with ``K > 0``)."""
        f = self.nutation_frequency
        return None if not f else 2.0 * math.pi / f

    def _title(self):
        m = ", ".join(f"{x:g}" for x in self.moments)
        return (f"PrincipalSpin: axis {self.axis} ({self.axis_kind}) of [{m}] kg m^2 at "
                f"{self.rate:g} rad/s ({to_rpm(self.rate):g} rpm)")

    def _rows(self):
        rigid = self.rigid_verdict
        if self.nutation_frequency:
            rigid += f", nutation frequency {C.fmt(self.nutation_frequency, 'rad/s')}"
        if self.growth_rate:
            rigid += (f", growth rate {C.fmt(self.growth_rate, '1/s')}, e-folding time "
                      f"{C.fmt(self.e_folding_time, 's')}")
        return [
            ("rigid body (slide 26)", rigid),
            ("stiffness K", C.fmt(self.stiffness, "rad^2/s^2")),
            ("energy sink (slides 27-29)",
             f"{self.energy_sink_verdict} (energy at fixed momentum: {self.energy_extremum})"),
            ("det H3, det H4", f"{C.fmt(self.det_H3)}, {C.fmt(self.det_H4)}"),
        ]

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (keys listed in the class docstring)."""
        return {
            "moments": [float(x) for x in self.moments],
            "axis": self.axis,
            "rate": self.rate,
            "rate_rpm": float(to_rpm(self.rate)),
            "axis_kind": self.axis_kind,
            "stiffness": self.stiffness,
            "rigid_verdict": self.rigid_verdict,
            "nutation_frequency": C.json_number(self.nutation_frequency),
            "nutation_period": C.json_number(self.nutation_period),
            "growth_rate": C.json_number(self.growth_rate),
            "e_folding_time": C.json_number(self.e_folding_time),
            "eigenvalues": [C.json_complex(z) for z in self.eigenvalues],
            "energy_sink_verdict": self.energy_sink_verdict,
            "energy_extremum": self.energy_extremum,
            "lagrange_multiplier": C.json_number(self.lagrange_multiplier),
            "H3": None if self.H3 is None else C.json_matrix(self.H3),
            "H4": None if self.H4 is None else C.json_matrix(self.H4),
            "det_H3": C.json_number(self.det_H3),
            "det_H4": C.json_number(self.det_H4),
            "notes": list(self.notes),
        }


def transverse_factors(moments, axis, rate, wheel_momentum=0.0):
    """``(n (I_a - I_b) + h, n (I_a - I_c) + h)``, N m s (slides 26, 32).

    The two factors of the transverse stiffness, ``b < c`` the other axes; equal moments (to
    :data:`EQUAL_RTOL`) give exact zeros. ``h = I_R w_R`` is the momentum of a rotor along
    ``axis`` (0 for the rigid body).
    """
    a = axis - 1
    b, c = (k - 1 for k in C.others(axis))
    scale = float(np.max(moments))
    f_b = rate * C.snapped_difference(moments[a], moments[b], scale) + wheel_momentum
    f_c = rate * C.snapped_difference(moments[a], moments[c], scale) + wheel_momentum
    return f_b, f_c


def transverse_stiffness(moments: Sequence[float] | npt.NDArray[np.float64], axis: int,
                         rate: float, wheel_momentum: float = 0.0) -> float:
    """``K = (n (I_a - I_b) + h)(n (I_a - I_c) + h) / (I_b I_c)``, rad^2/s^2 (slides 26, 32)."""
    b, c = (k - 1 for k in C.others(axis))
    f_b, f_c = transverse_factors(moments, axis, rate, wheel_momentum)
    return f_b * f_c / (float(moments[b]) * float(moments[c])) + 0.0  # no -0.0


def rigid_verdict(moments, axis, rate, wheel_momentum=0.0):
    """(verdict, K, nutation frequency or None, growth rate or None) from the signs of the factors.

    The verdict uses the signs of the two factors, not ``K``, and ``sqrt(|K|)`` is formed as
    ``sqrt(|f_b| / I_b) sqrt(|f_c| / I_c)``, so neither underflows for tiny rates.
    """
    b, c = (k - 1 for k in C.others(axis))
    f_b, f_c = transverse_factors(moments, axis, rate, wheel_momentum)
    k = transverse_stiffness(moments, axis, rate, wheel_momentum)
    root = math.sqrt(abs(f_b) / moments[b]) * math.sqrt(abs(f_c) / moments[c])
    if f_b == 0.0 or f_c == 0.0:
        return "degenerate", k, None, None
    if (f_b > 0) == (f_c > 0):
        return "marginally stable", k, root, None
    return "unstable", k, None, root


def principal_spin(inertia: npt.ArrayLike, axis: int, rate: float) -> PrincipalSpinResult:
    """Stability of a torque-free spin at ``rate`` about principal axis ``axis``.

    Rigid-body verdict from the linearised Euler equations (slide 26),
    ``d2(dw_i)/dt2 + n^2 (I_a - I_b)(I_a - I_c) / (I_b I_c) dw_i = 0``, and energy-sink verdict
    (major-axis rule, slides 27-29) from the bordered Hessians of the kinetic energy at fixed
    angular momentum (theorem of slides 33-35).

    Parameters
    ----------
    inertia : array_like, shape (3,) or (3, 3), or a Spacecraft or Body
        Principal moments ``(I1, I2, I3)`` or an inertia tensor in body axes, kg m^2. A tensor
        with products of inertia is diagonalised by :func:`polhode.mass.principal`, whose
        numbering holds everywhere in polhode: principal axis k is the one nearest body axis k
        (docs/conventions.md).
    axis : int or array_like, shape (3,)
        Spin axis: a principal-axis number 1, 2 or 3 (that numbering), or a direction in body
        axes, e.g. ``[0, 0, 1]`` for "spin about body z" (the principal axis nearest it; a note
        gives the angle when they differ).
    rate : float
        Spin rate ``n`` about ``axis``, rad/s (either sign; 0 is the body at rest).

    Returns
    -------
    PrincipalSpinResult

    Notes
    -----
    Degenerate cases (``K = 0``): at rest (``n = 0``) small rates stay small but nothing restores
    the attitude; with ``I_a`` equal to one transverse moment the spin axis can drift in the plane
    of equal moments (double zero eigenvalue, secular growth of the linearisation); for a
    spherical body every axis is principal and a perturbed spin is simply another steady spin.

    Examples
    --------
    >>> from polhode.units import rpm
    >>> r = principal_spin([10, 30, 20], axis=3, rate=rpm(60))
    >>> r.axis_kind, r.rigid_verdict, r.energy_sink_verdict
    ('intermediate', 'unstable', 'unstable')
    >>> round(r.growth_rate, 6)       # 2 pi sqrt(1/3) 1/s
    3.627599
    >>> principal_spin([10, 30, 20], axis=2, rate=1.0).energy_sink_verdict
    'stable'
    >>> principal_spin([10, 30, 20], axis=[0, 0, 1], rate=1.0).axis_kind    # body z
    'intermediate'
    """
    moments, axis, notes = C.spin_input(inertia, axis)
    n = _validate.scalar(rate, "rate")
    kind = C.axis_kind(moments, axis)
    rigid, k, freq, growth = rigid_verdict(moments, axis, n)
    if rigid == "degenerate":
        if n == 0.0:
            notes.append("rate = 0: the body is at rest; a small rate perturbation stays small "
                         "(it is a slow torque-free motion) but nothing restores the attitude")
        elif kind == "spherical":
            notes.append("spherical body: every axis is principal, a perturbed spin is another "
                         "steady spin (perturbations neither grow nor decay)")
        else:
            notes.append(f"I_{axis} equals a transverse moment: the spin axis can drift within "
                         "the plane of equal moments (double zero eigenvalue, linear-in-time "
                         "growth of the linearisation; |w| stays bounded)")
    eig = (0j,) + C.transverse_eigenvalues(freq, growth)

    hess = C.bordered_hessians(moments, axis, n)
    if hess is None:
        lam = h3 = h4 = d3 = d4 = None
        extremum = "degenerate"
        sink = "degenerate"
        notes.append("rate = 0: the momentum is zero and the bordered-Hessian test does not "
                     "apply; with dissipation the energy only decreases, so a small perturbation "
                     "ends as a slow spin about the major axis")
    else:
        lam = hess["lam"]
        h3 = tuple(map(tuple, hess["H3"].tolist()))
        h4 = tuple(map(tuple, hess["H4"].tolist()))
        d3, d4 = hess["det_H3"], hess["det_H4"]
        extremum = C.extremum_kind(hess["factors"])
        sink = C.energy_sink_verdict(extremum, hess["factors"])
        if sink == "degenerate":
            notes.append("energy sink: the minimum energy at fixed momentum is not isolated "
                         "(equal major moments); dissipation drives the body to *some* spin in "
                         "the plane of equal moments, not necessarily about this axis")
    return PrincipalSpinResult(
        moments=tuple(float(x) for x in moments), axis=axis, rate=n, axis_kind=kind,
        stiffness=k, rigid_verdict=rigid, nutation_frequency=freq, growth_rate=growth,
        e_folding_time=None if growth is None else 1.0 / growth, eigenvalues=eig,
        energy_sink_verdict=sink, energy_extremum=extremum, lagrange_multiplier=lam,
        H3=h3, H4=h4, det_H3=d3, det_H4=d4, notes=tuple(notes))
