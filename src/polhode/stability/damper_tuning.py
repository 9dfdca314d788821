"""How fast a damper removes the nutation, and the setting that removes it fastest.

The nutation of a spin that a damper makes asymptotically stable (the major-axis rule, slides
27-29) decays as ``exp(-t / tau)``; ``tau`` is ``1 / |Re s|`` of the slowest decaying mode of the
linearised full model (:func:`polhode.stability.linearize`, the spacecraft's own dampers), the
conserved quantities' zero eigenvalues left out. Too little damping and the damper barely
dissipates; too much and it locks to the body and dissipates nothing either: ``tau`` has a
minimum in between, the tuned damper (Den Hartog, *Mechanical Vibrations*, 1956, ch. 3, for the
dynamic absorber; the same trade for nutation dampers in Hughes, *Spacecraft Attitude Dynamics*,
2004, ch. 5 and 8). :func:`tune_damper` draws that curve for one parameter of one device and
finds its minimum.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from ..spacecraft import Spacecraft
from ._common import Report, fmt
from .linearization import linearize


def nutation_time_constant(eigenvalues, tol):
    """``(kind, tau)`` of the nutation from the eigenvalues of a linearisation: ``("growth",
    1 / max Re)`` when some ``Re(s) > tol``; else ``("decay", 1 / |Re|)`` of the slowest decaying
    mode among those with ``|s| > tol`` (the rest are conserved quantities); else ``("none",
    None)`` (undamped). ``tau`` in s."""
    ev = np.asarray(eigenvalues, dtype=complex)
    if ev.size and float(np.max(ev.real)) > tol:
        return "growth", 1.0 / float(np.max(ev.real))
    moving = ev[np.abs(ev) > tol]
    decaying = moving[moving.real < -tol]
    if decaying.size:
        return "decay", 1.0 / float(np.min(np.abs(decaying.real)))
    return "none", None


@dataclass(frozen=True)
class DamperTuning(Report):
    """Result of :func:`tune_damper`.

    ``values`` (n,) of the parameter and the decay time constants ``time_constants`` (n,) in s
    (``inf`` where a value gives no decay: undamped or unstable, see ``kinds``); ``best_value``
    and ``best_time_constant`` (s) at the minimum, refined between the grid points.
    """

    device: int
    parameter: str
    values: np.ndarray
    time_constants: np.ndarray
    kinds: tuple
    best_value: float
    best_time_constant: float
    notes: tuple = ()

    def _title(self):
        return f"Damper tuning: devices[{self.device}].{self.parameter}"

    def _rows(self):
        return [("best value", fmt(self.best_value)),
                ("nutation time constant there", f"{fmt(self.best_time_constant)} s"),
                ("values scanned", f"{len(self.values)}, {fmt(self.values[0])} .. "
                                   f"{fmt(self.values[-1])}")]

    def to_dict(self):
        return {"device": self.device, "parameter": self.parameter,
                "values": self.values.tolist(),
                "time_constants_s": [None if not math.isfinite(t) else float(t)
                                     for t in self.time_constants],
                "kinds": list(self.kinds), "best_value": self.best_value,
                "best_time_constant_s": self.best_time_constant, "notes": list(self.notes)}


def _with(spacecraft, device, parameter, value):
    devices = list(spacecraft.devices)
    devices[device] = dataclasses.replace(devices[device], **{parameter: float(value)})
    return dataclasses.replace(spacecraft, devices=tuple(devices))


def _tau(spacecraft, omega, device, parameter, value):
    lin = linearize(_with(spacecraft, device, parameter, value), omega)
    kind, tau = nutation_time_constant(lin.eigenvalues, lin.tol)
    return kind, (tau if kind == "decay" else math.inf)


def tune_damper(spacecraft: Spacecraft, omega: ArrayLike, *, device: int = 0,
                parameter: str = "damping", bounds: tuple[float, float] | None = None,
                num: int = 25) -> DamperTuning:
    """The nutation time constant of the spin ``omega`` (rad/s, body axes: an equilibrium with
    the devices at their initial states) against one parameter of ``spacecraft.devices[device]``,
    and the value that makes it shortest.

    Parameters
    ----------
    spacecraft : Spacecraft
        With at least one device (:mod:`polhode.models.interface`), e.g. a
        :class:`polhode.PendulumDamper`.
    omega : (3,) array_like
        The spin, rad/s, body axes.
    device : int
        Index into ``spacecraft.devices``.
    parameter : str
        A float field of that device (``"damping"``, ``"stiffness"``, ``"mass"``, ...).
    bounds : (lo, hi), optional
        The range scanned (log-spaced, > 0); default 1/100 to 100 times the current value.
    num : int
        Grid points (>= 5); the minimum is then refined by a bounded scalar search in log scale.

    Raises
    ------
    ValueError
        Naming the argument, for a bad device index or parameter, and when no value in the
        range makes the nutation decay (the spin is then unstable or undamped with this device:
        see ``kinds`` of a scan with another range, or the major-axis rule).
    """
    if not isinstance(spacecraft, Spacecraft) or not spacecraft.devices:
        raise ValueError("spacecraft: a polhode.Spacecraft with devices (e.g. a PendulumDamper)")
    if not 0 <= device < len(spacecraft.devices):
        raise ValueError(f"device: index {device} out of range; the spacecraft has "
                         f"{len(spacecraft.devices)} devices")
    dev = spacecraft.devices[device]
    names = {f.name for f in dataclasses.fields(dev)}
    current = getattr(dev, parameter, None) if parameter in names else None
    if not isinstance(current, (int, float)) or isinstance(current, bool):
        floats = sorted(n for n in names if isinstance(getattr(dev, n), float))
        raise ValueError(f"parameter: {type(dev).__name__} has no float field {parameter!r}; "
                         f"one of {floats}")
    if num < 5:
        raise ValueError(f"num: at least 5 grid points, got {num}")
    if bounds is None:
        if not current > 0:
            raise ValueError(f"bounds: {parameter} is {current} now; give the range to scan")
        bounds = (current / 100.0, current * 100.0)
    lo, hi = (float(b) for b in bounds)
    if not (0.0 < lo < hi and math.isfinite(hi)):
        raise ValueError(f"bounds: need 0 < lo < hi, finite, got {bounds}")
    values = np.geomspace(lo, hi, num)
    scanned = [_tau(spacecraft, omega, device, parameter, v) for v in values]
    kinds = tuple(k for k, _ in scanned)
    taus = np.array([t for _, t in scanned])
    if not np.any(np.isfinite(taus)):
        raise ValueError(f"bounds: no {parameter} in {lo:g} .. {hi:g} makes the nutation decay "
                         f"(linearised: {sorted(set(kinds))}); is the spin about the major "
                         "axis, and the device at an equilibrium?")
    i = int(np.argmin(taus))
    notes = []
    if i in (0, num - 1):
        notes.append(f"the shortest time constant is at the end of the range ({values[i]:g}): "
                     "widen bounds to find the minimum")
        best_v, best_t = float(values[i]), float(taus[i])
    else:
        res = minimize_scalar(lambda s: _tau(spacecraft, omega, device, parameter,
                                             math.exp(s))[1],
                              bounds=(math.log(values[i - 1]), math.log(values[i + 1])),
                              method="bounded", options={"xatol": 1e-4})
        best_v, best_t = float(math.exp(res.x)), float(res.fun)
        if not best_t <= taus[i]:
            best_v, best_t = float(values[i]), float(taus[i])
    return DamperTuning(device, parameter, values, taus, kinds, best_v, best_t, tuple(notes))
