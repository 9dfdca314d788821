"""Margins and time constants of a verdict: how far a design is from the edge of its stable
region, and how fast its motion grows or decays.

* **Margins.** With a rotor: the distance of the operating rotor speed to the nearest edge of
  the stable band of each model (rpm; negative when outside every stable band, the distance to
  the nearest one). Without a rotor: the relative gap between the spin-axis moment and the
  transverse moments that decides the verdict, ``min_k |I_a - I_k| / I_a`` (negative for an
  axis of the wrong kind). In a gravity-gradient orbit: the Euclidean distance of ``(k1, k3)``
  to the nearest boundary of the lecture's Fig. 6.9 (slides 56-58), negative outside the stable
  regions.
* **Time constants.** From the eigenvalues of a linearised model: the e-folding time
  ``1 / max Re(s)`` of a growing motion, or ``1 / |Re(s)|`` of the slowest decaying mode that
  is not a conserved quantity (eigenvalues with ``|s|`` below the linearisation's tolerance).
"""
from __future__ import annotations

import math

import numpy as np

from ..stability import (
    tune_damper,
)
from ..stability.damper_tuning import nutation_time_constant
from ..stability.gravity_gradient_regions import k_plane_boundaries

#: Confirming run of the operating point: this many time constants, at least FLOOR_PERIODS spin
#: periods, at most CAP_PERIODS (then "inconclusive" says that the cap bound).
TIME_CONSTANTS = 5.0
FLOOR_PERIODS = 40.0
CAP_PERIODS = 5000.0
#: Points per boundary curve of the k-plane for the gravity-gradient margin (spacing 1e-3).
BOUNDARY_POINTS = 2001


#: ``(kind, tau)`` of the nutation from a linearisation's eigenvalues (the stability module's)
mode_time_constant = nutation_time_constant


def band_margin_rpm(ranges_rpm, w_rpm):
    """Signed distance (rpm) of ``w_rpm`` to the nearest edge of the stable bands
    ``ranges_rpm`` (a list of ``(lo, hi)``, infinite ends allowed): positive inside a band (to
    its nearer finite edge; ``inf`` for a band without one), negative outside every band (to
    the nearest band).

    >>> band_margin_rpm([(-math.inf, -300.0), (300.0, math.inf)], 450.0)
    150.0
    >>> band_margin_rpm([(-math.inf, -300.0), (300.0, math.inf)], -200.0)
    -100.0
    """
    best_out = math.inf
    for lo, hi in ranges_rpm:
        if lo < w_rpm < hi:
            return float(min(w_rpm - lo, hi - w_rpm))
        best_out = min(best_out, abs(w_rpm - lo) if math.isfinite(lo) else math.inf,
                       abs(w_rpm - hi) if math.isfinite(hi) else math.inf)
    return -float(best_out)


def inertia_margin(moments, axis, model):
    """Signed relative moment gap deciding a pure spin's verdict (module docstring): for the
    energy sink ``(I_a - max_k I_k) / I_a`` (positive: a major axis); rigid ``min_k |I_a - I_k|
    / I_a``, positive for a major or minor axis, negative for the intermediate one."""
    i_a = float(moments[axis - 1])
    others = [float(moments[k]) for k in range(3) if k != axis - 1]
    if model == "energy_sink":
        return (i_a - max(others)) / i_a
    gap = min(abs(i_a - i) for i in others) / i_a
    intermediate = (i_a - others[0]) * (i_a - others[1]) < 0
    return -gap if intermediate else gap


def k_plane_margin(k1, k3, region):
    """Distance of ``(k1, k3)`` to the nearest boundary of Fig. 6.9 (sampled curves of
    :func:`polhode.stability.gravity_gradient_regions.k_plane_boundaries`), negative when the
    point is in the unstable region."""
    d = math.inf
    for x, y in k_plane_boundaries(BOUNDARY_POINTS).values():
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.any():
            d = min(d, float(np.min(np.hypot(x[ok] - k1, y[ok] - k3))))
    return d if region != "unstable" else -d


def _margin_text(value, unit):
    if value is None:
        return None
    if math.isinf(value):
        return "unbounded (no band edge on that side)"
    if unit == "rpm":
        return (f"{value:.4g} rpm inside the stable band" if value >= 0 else
                f"{-value:.4g} rpm outside the nearest stable band")
    if unit == "relative":
        return (f"{100 * value:.3g} % moment gap in favour" if value >= 0 else
                f"{-100 * value:.3g} % moment gap against")
    return (f"{value:.3g} from the nearest boundary (k-plane)" if value >= 0 else
            f"{-value:.3g} outside the stable regions (k-plane)")


def _device_names(devices):
    names = [type(d).__name__ for d in devices]
    return ", ".join(f"{n} x{names.count(n)}" if names.count(n) > 1 else n
                     for n in dict.fromkeys(names))


def _tuning(sc, omega, out):
    """The first device's time constant against its damping (``out["tuning"]``), or a note;
    nothing for a spacecraft without devices (a [damper] fuel ball alone)."""
    if not sc.devices:
        return
    dev = sc.devices[0]
    parameter = next((p for p in ("damping", "viscosity") if hasattr(dev, p)), None)
    if parameter is None:
        return
    try:
        t = tune_damper(sc, omega, device=0, parameter=parameter)
    except ValueError as exc:
        out["notes"].append(f"damper tuning skipped: {exc}")
        return
    out["tuning"] = dict(t.to_dict(), device_name=type(dev).__name__,
                         current_value=float(getattr(dev, parameter)))


def _gg_growth_time(g):
    """e-folding time (s) of the fastest growing gravity-gradient mode, None if none grows."""
    rate = max(g.pitch_growth_rate or 0.0, *(z.real for z in g.roll_yaw_roots))
    return 1.0 / rate if rate > 0.0 else None


