"""Stability of a dual spinner: a spin about a principal axis with a rotor at constant speed
along that axis (slides 31-38).

The body (platform + rotor, total principal moments ``I1, I2, I3``, the rotor's axial moment
included) spins at ``n`` about axis ``a``; a motor holds the rotor's speed relative to the body at
``w_R`` (rad/s), so its relative momentum ``h = I_R w_R`` (N m s) is constant. Euler's equations
(slide 31, here for any axis with ``(a, b, c)`` the other two axes in either order) are

``I_b dw_b/dt + (I_a - I_c) w_a w_c + h w_c = 0``,
``I_c dw_c/dt + (I_b - I_a) w_a w_b - h w_b = 0`` (for ``(a, b, c)`` cyclic),

and linearising about ``w = n e_a`` gives (slide 32)

``d2(dw_b)/dt2 + K dw_b = 0``,  ``K = (n (I_a - I_b) + h)(n (I_a - I_c) + h) / (I_b I_c)``.

* **Rigid model**: marginally stable iff ``K > 0``, i.e. ``w_R`` outside the closed interval
  between ``-n (I_a - I_b) / I_R`` and ``-n (I_a - I_c) / I_R``.
* **Energy-sink model** (slides 33-36): minimum of the body's kinetic energy at fixed total
  momentum ``Gamma = I_a n + h`` iff, for both transverse axes ``k = b, c``,
  ``((I_a - I_k) n + h) / (I_a n + h) > 0``: ``w_R`` above the largest or below the smallest of
  ``-n (I_a - I_b) / I_R``, ``-n (I_a - I_c) / I_R`` and the pole ``-I_a n / I_R``.

The energy-sink set is always inside the rigid one (each ratio positive makes both factors of
``K`` carry the sign of ``I_a n + h``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from .. import _validate
from ..units import to_rpm
from . import _common as C
from .principal import rigid_verdict

MODELS = ("rigid", "energy_sink")


def _outside(lo, hi):
    """The open set ``(-inf, lo) U (hi, inf)`` as a tuple of intervals (``lo <= hi``)."""
    return ((-math.inf, lo), (hi, math.inf))


def _in_intervals(x, intervals):
    return any(lo < x < hi for lo, hi in intervals)


@dataclass(frozen=True, repr=False)
class DualSpinPoint(C.Report):
    """Both verdicts of a dual spinner at one rotor speed (see :meth:`DualSpinResult.at`).

    All quantities in SI units.

    Attributes
    ----------
    rotor_rate : float
        ``w_R``, rad/s, relative to the body.
    wheel_momentum : float
        ``h = I_R w_R``, N m s.
    axial_momentum : float
        ``Gamma = I_a n + h``, N m s.
    stiffness : float
        ``K`` of slide 32, rad^2/s^2.
    rigid_verdict : str
        'marginally stable', 'unstable' or 'degenerate' (``K = 0``).
    nutation_frequency, growth_rate : float or None
        ``sqrt(K)`` rad/s (body-frame frequency of the transverse rates) or ``sqrt(-K)`` 1/s.
    eigenvalues : tuple of 3 complex
        Of the linearised Euler equations in ``(dw_a, dw_b, dw_c)``, 1/s.
    energy_sink_factors : tuple of 2 float or None
        ``((I_a - I_k) n + h) / (I_a n + h)`` for the two transverse axes (ascending axis
        number); None when ``Gamma = 0``.
    energy_sink_verdict : str
        'stable', 'unstable' or 'degenerate'.
    det_H3, det_H4 : float or None
        Bordered-Hessian determinants of slide 35.

    ``to_dict()`` keys: ``rotor_rate``, ``rotor_rate_rpm``, ``wheel_momentum``,
    ``axial_momentum``, ``stiffness``, ``rigid_verdict``, ``nutation_frequency``, ``growth_rate``,
    ``eigenvalues``, ``energy_sink_factors``, ``energy_sink_verdict``, ``det_H3``, ``det_H4``,
    ``notes``.
    """

    rotor_rate: float
    wheel_momentum: float
    axial_momentum: float
    stiffness: float
    rigid_verdict: str
    nutation_frequency: float | None
    growth_rate: float | None
    eigenvalues: tuple[complex, ...]
    energy_sink_factors: tuple[float, ...] | None
    energy_sink_verdict: str
    det_H3: float | None
    det_H4: float | None
    notes: tuple[str, ...] = field(default=())

    def _title(self):
        w = self.rotor_rate
        return f"DualSpinPoint: rotor at {w:g} rad/s ({to_rpm(w):g} rpm)"

    def _rows(self):
        rigid = self.rigid_verdict
        if self.nutation_frequency:
            rigid += f", nutation frequency {C.fmt(self.nutation_frequency, 'rad/s')}"
        if self.growth_rate:
            rigid += f", growth rate {C.fmt(self.growth_rate, '1/s')}"
        return [("rigid (slide 32)", rigid),
                ("energy sink (slides 33-36)", self.energy_sink_verdict),
                ("stiffness K", C.fmt(self.stiffness, "rad^2/s^2")),
                ("axial momentum", C.fmt(self.axial_momentum, "N m s"))]

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (keys listed in the class docstring)."""
        return {
            "rotor_rate": self.rotor_rate,
            "rotor_rate_rpm": float(to_rpm(self.rotor_rate)),
            "wheel_momentum": self.wheel_momentum,
            "axial_momentum": self.axial_momentum,
            "stiffness": self.stiffness,
            "rigid_verdict": self.rigid_verdict,
            "nutation_frequency": C.json_number(self.nutation_frequency),
            "growth_rate": C.json_number(self.growth_rate),
            "eigenvalues": [C.json_complex(z) for z in self.eigenvalues],
            "energy_sink_factors": (None if self.energy_sink_factors is None
                                    else [float(x) for x in self.energy_sink_factors]),
            "energy_sink_verdict": self.energy_sink_verdict,
            "det_H3": C.json_number(self.det_H3),
            "det_H4": C.json_number(self.det_H4),
            "notes": list(self.notes),
        }


@dataclass(frozen=True, repr=False)
class DualSpinResult(C.Report):
    """Stable rotor-speed ranges of a dual spinner (see :func:`dual_spin`).

    All quantities in SI units.

    Attributes
    ----------
    moments : tuple of 3 float
        Principal moments of the whole vehicle (rotor included), kg m^2.
    axis : int
        Spin and rotor axis, 1, 2 or 3.
    rate : float
        Body spin rate ``n``, rad/s.
    rotor_inertia : float
        ``I_R``, the rotor's moment about its axis, kg m^2.
    rigid_critical_speeds : tuple of 2 float
        ``-n (I_a - I_k) / I_R`` for the two transverse axes, ascending, rad/s: the zeros of ``K``.
    energy_sink_pole : float
        ``-I_a n / I_R``, rad/s: the rotor speed at which the axial momentum vanishes.
    rigid_ranges, energy_sink_ranges : tuple of (lo, hi)
        Open intervals of stable ``w_R``, rad/s (``+-math.inf`` for unbounded ends).
    notes : tuple of str

    ``to_dict()`` keys: ``moments``, ``axis``, ``rate``, ``rate_rpm``, ``rotor_inertia``,
    ``rigid_critical_speeds``, ``rigid_critical_speeds_rpm``, ``energy_sink_pole``,
    ``energy_sink_pole_rpm``, ``rigid_ranges``, ``rigid_ranges_rpm``, ``energy_sink_ranges``,
    ``energy_sink_ranges_rpm`` (lists of ``[lo, hi]``, ``None`` for an unbounded end), ``notes``.
    """

    moments: tuple[float, ...]
    axis: int
    rate: float
    rotor_inertia: float
    rigid_critical_speeds: tuple[float, ...]
    energy_sink_pole: float
    rigid_ranges: tuple[tuple[float, float], ...]
    energy_sink_ranges: tuple[tuple[float, float], ...]
    notes: tuple[str, ...] = field(default=())

    # ------------------------------------------------------------------ queries
    def ranges(self, model: Literal["rigid", "energy_sink"] = "rigid"
               ) -> tuple[tuple[float, float], ...]:
        """Open intervals ``(lo, hi)`` of stable rotor speed, rad/s, under ``model``."""
        _validate.choice(model, "model", MODELS)
        return self.rigid_ranges if model == "rigid" else self.energy_sink_ranges

    def ranges_rpm(self, model: Literal["rigid", "energy_sink"] = "rigid"
                   ) -> tuple[tuple[float, float], ...]:
        """:meth:`ranges` converted to rpm.

        Examples
        --------
        >>> from polhode.units import rpm
        >>> r = dual_spin([10, 30, 20], axis=3, rate=rpm(60), rotor_inertia=2.0)
        >>> [(round(lo, 9), round(hi, 9)) for lo, hi in r.ranges_rpm("energy_sink")]
        [(-inf, -600.0), (300.0, inf)]
        """
        return tuple((float(to_rpm(lo)), float(to_rpm(hi))) for lo, hi in self.ranges(model))

    def is_stable(self, rotor_rate: float,
                  model: Literal["rigid", "energy_sink"] = "rigid") -> bool:
        """Whether the spin is stable at rotor speed ``rotor_rate`` (rad/s) under ``model``.

        ``model`` is 'rigid' (marginal, slide 32) or 'energy_sink' (slides 33-36). Boundary
        speeds (``K = 0``, or the pole where the axial momentum vanishes) are not stable.
        """
        w = _validate.scalar(rotor_rate, "rotor_rate")
        return _in_intervals(w, self.ranges(model))

    def nutation_frequency(self, rotor_rate: float) -> float:
        """Body-frame nutation frequency ``sqrt(K)`` (rad/s) at rotor speed ``rotor_rate``.

        Raises ``ValueError`` where the rigid linearisation does not oscillate (``K <= 0``).
        """
        p = self.at(rotor_rate)
        if p.nutation_frequency is None:
            extra = "" if p.growth_rate is None else f" (growth rate {p.growth_rate:g} 1/s)"
            raise ValueError(
                f"rotor_rate: at {p.rotor_rate:g} rad/s the rigid dual spin is {p.rigid_verdict}"
                f"{extra}; there is no nutation frequency")
        return p.nutation_frequency

    def at(self, rotor_rate: float) -> DualSpinPoint:
        """Both verdicts, ``K``, eigenvalues and Hessians at rotor speed ``rotor_rate`` (rad/s)."""
        w = _validate.scalar(rotor_rate, "rotor_rate")
        moments = np.array(self.moments)
        n, axis = self.rate, self.axis
        h = self.rotor_inertia * w
        rigid, k, freq, growth = rigid_verdict(moments, axis, n, h)
        notes = []
        if rigid == "degenerate":
            notes.append("K = 0: a transverse stiffness vanishes (double zero eigenvalue); the "
                         "linearisation drifts linearly in time")
        hess = C.bordered_hessians(moments, axis, n, h)
        gamma = moments[axis - 1] * n + h
        if hess is None:
            factors = d3 = d4 = None
            if n == 0.0:
                sink = "degenerate"
                notes.append("nothing spins (n = 0 and w_R = 0): the vehicle is at rest")
            else:
                sink = "unstable"
                notes.append("zero total momentum (I_a n + h = 0): dissipation can remove all "
                             "of the body's spin, so this spin is not an energy minimum")
        else:
            factors, d3, d4 = hess["factors"], hess["det_H3"], hess["det_H4"]
            sink = C.energy_sink_verdict(C.extremum_kind(hess["factors"]), factors)
        return DualSpinPoint(
            rotor_rate=w, wheel_momentum=h, axial_momentum=float(gamma), stiffness=k,
            rigid_verdict=rigid, nutation_frequency=freq, growth_rate=growth,
            eigenvalues=(0j,) + C.transverse_eigenvalues(freq, growth),
            energy_sink_factors=None if factors is None else tuple(float(f) for f in factors),
            energy_sink_verdict=sink, det_H3=d3, det_H4=d4, notes=tuple(notes))

    # ------------------------------------------------------------------ reports
    def _title(self):
        m = ", ".join(f"{x:g}" for x in self.moments)
        return (f"DualSpin: axis {self.axis} of [{m}] kg m^2 at {self.rate:g} rad/s "
                f"({to_rpm(self.rate):g} rpm), rotor I_R = {self.rotor_inertia:g} kg m^2")

    def _rows(self):
        rpm_scale = float(to_rpm(1.0))
        return [
            ("rigid: stable w_R (slide 32)",
             C.fmt_intervals(self.rigid_ranges, "rpm", rpm_scale)),
            ("energy sink: stable w_R (slides 33-36)",
             C.fmt_intervals(self.energy_sink_ranges, "rpm", rpm_scale)),
            ("rigid critical speeds",
             ", ".join(C.fmt(x * rpm_scale) for x in self.rigid_critical_speeds) + " rpm"),
            ("energy-sink pole", C.fmt(self.energy_sink_pole * rpm_scale, "rpm")),
        ]

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (keys listed in the class docstring)."""
        def iv(intervals):
            return [[C.json_number(lo), C.json_number(hi)] for lo, hi in intervals]

        return {
            "moments": [float(x) for x in self.moments],
            "axis": self.axis,
            "rate": self.rate,
            "rate_rpm": float(to_rpm(self.rate)),
            "rotor_inertia": self.rotor_inertia,
            "rigid_critical_speeds": [float(x) for x in self.rigid_critical_speeds],
            "rigid_critical_speeds_rpm": [float(to_rpm(x)) for x in self.rigid_critical_speeds],
            "energy_sink_pole": self.energy_sink_pole,
            "energy_sink_pole_rpm": float(to_rpm(self.energy_sink_pole)),
            "rigid_ranges": iv(self.rigid_ranges),
            "rigid_ranges_rpm": iv(self.ranges_rpm("rigid")),
            "energy_sink_ranges": iv(self.energy_sink_ranges),
            "energy_sink_ranges_rpm": iv(self.ranges_rpm("energy_sink")),
            "notes": list(self.notes),
        }


def dual_spin(inertia: npt.ArrayLike, axis: int, rate: float,
              rotor_inertia: float) -> DualSpinResult:
    """Stable rotor speeds of a dual spinner, rigid and energy-sink models (slides 31-38).

    Parameters
    ----------
    inertia : array_like, shape (3,) or (3, 3), or a Spacecraft or Body
        Inertia of the whole vehicle, rotor included, kg m^2: principal moments or a tensor in
        body axes (diagonalised as in :func:`polhode.stability.principal_spin`).
    axis : int or array_like, shape (3,)
        Axis of both the spin and the rotor: a principal-axis number 1, 2 or 3 (principal axis k
        nearest body axis k) or a direction in body axes (the principal axis nearest it).
    rate : float
        Body spin rate ``n`` about ``axis``, rad/s (either sign; 0 is a momentum-bias vehicle at
        rest, the "pure wheel" case).
    rotor_inertia : float
        ``I_R > 0``, the rotor's moment about its axis, kg m^2; it is part of the body's moment
        ``I_axis`` and so must be smaller than it.

    Returns
    -------
    DualSpinResult
        Intervals of stable relative rotor speed ``w_R`` (rad/s; ``ranges_rpm`` in rpm), and
        ``at(w_R)``, ``is_stable(w_R, model)``, ``nutation_frequency(w_R)``.

    Notes
    -----
    Rigid criterion (slide 32): ``(n (I_a - I_b) + I_R w_R)(n (I_a - I_c) + I_R w_R) > 0``.
    Energy-sink criterion (slides 33-36): ``((I_a - I_k) n + I_R w_R) / (I_a n + I_R w_R) > 0``
    for ``k = b, c``. Both are symmetric in the transverse axes, so they hold for any spin axis.
    With ``n = 0`` the vehicle is at rest with a spinning wheel: ``K = h^2 / (I_b I_c) > 0`` and
    both energy-sink ratios are 1, so every ``w_R != 0`` is stable in both models
    (gyroscopic stiffness of a momentum wheel; transverse rates nutate at ``|h| / sqrt(I_b I_c)``).

    Examples
    --------
    The lecture's Examples I and II (slides 37-38):

    >>> from polhode.units import rpm
    >>> r = dual_spin([10, 30, 20], axis=3, rate=rpm(60), rotor_inertia=2.0)
    >>> [(round(lo, 9), round(hi, 9)) for lo, hi in r.ranges_rpm("rigid")]
    [(-inf, -300.0), (300.0, inf)]
    >>> r.is_stable(rpm(-450), "rigid"), r.is_stable(rpm(-450), "energy_sink")
    (True, False)
    """
    moments, axis, input_notes = C.spin_input(inertia, axis)
    n = _validate.scalar(rate, "rate")
    i_r = _validate.scalar(rotor_inertia, "rotor_inertia", positive=True)
    i_a = float(moments[axis - 1])
    if not i_r < i_a:
        raise ValueError(
            f"rotor_inertia: the rotor's axial moment ({i_r:g} kg m^2) is part of the vehicle's "
            f"moment about axis {axis} ({i_a:g} kg m^2) and must be smaller than it")
    scale = float(np.max(moments))
    # "+ 0.0" turns a -0.0 (n = 0) into 0.0
    crit = sorted(-n * C.snapped_difference(i_a, moments[k - 1], scale) / i_r + 0.0
                  for k in C.others(axis))
    pole = -i_a * n / i_r + 0.0
    rigid = _outside(crit[0], crit[1])
    sink = _outside(min(crit[0], pole), max(crit[1], pole))
    notes = list(input_notes)
    if n == 0.0:
        notes.append("rate = 0 (pure wheel): the body is at rest with a spinning rotor; any "
                     "w_R != 0 gives gyroscopic stiffness, transverse rates nutate at "
                     "|I_R w_R| / sqrt(I_b I_c), and dissipation keeps it (stable in both models)")
    return DualSpinResult(
        moments=tuple(float(x) for x in moments), axis=axis, rate=n, rotor_inertia=i_r,
        rigid_critical_speeds=tuple(float(x) for x in crit), energy_sink_pole=float(pole),
        rigid_ranges=rigid, energy_sink_ranges=sink, notes=tuple(notes))
