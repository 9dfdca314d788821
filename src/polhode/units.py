"""Unit helpers. polhode works in SI throughout: rad, rad/s, s, kg, m, N m, kg m^2.

These helpers convert the two non-SI units engineers use every day (revolutions per minute and
degrees) at the edge of the program. They accept scalars or array-likes and return floats or
``numpy`` arrays of the same shape.

>>> from polhode import units
>>> round(units.rpm(60), 9)          # 60 rpm in rad/s
6.283185307
>>> round(units.to_rpm(2 * 3.141592653589793), 12)
60.0
>>> units.deg(180) == 3.141592653589793
True
"""
from __future__ import annotations

import math
import re
from typing import overload

import numpy as np
import numpy.typing as npt

RPM = 2.0 * math.pi / 60.0
"""One revolution per minute in rad/s."""
DEG = math.pi / 180.0
"""One degree in rad."""


def _scale(x, factor):
    a = np.asarray(x, dtype=float) * factor
    return float(a) if a.ndim == 0 else a


@overload
def rpm(x: float) -> float: ...
@overload
def rpm(x: npt.ArrayLike) -> float | npt.NDArray[np.float64]: ...
def rpm(x: npt.ArrayLike) -> float | npt.NDArray[np.float64]:
    """Revolutions per minute -> rad/s."""
    return _scale(x, RPM)


@overload
def to_rpm(x: float) -> float: ...
@overload
def to_rpm(x: npt.ArrayLike) -> float | npt.NDArray[np.float64]: ...
def to_rpm(x: npt.ArrayLike) -> float | npt.NDArray[np.float64]:
    """rad/s -> revolutions per minute."""
    return _scale(x, 1.0 / RPM)


@overload
def deg(x: float) -> float: ...
@overload
def deg(x: npt.ArrayLike) -> float | npt.NDArray[np.float64]: ...
def deg(x: npt.ArrayLike) -> float | npt.NDArray[np.float64]:
    """Degrees -> radians."""
    return _scale(x, DEG)


@overload
def to_deg(x: float) -> float: ...
@overload
def to_deg(x: npt.ArrayLike) -> float | npt.NDArray[np.float64]: ...
def to_deg(x: npt.ArrayLike) -> float | npt.NDArray[np.float64]:
    """Radians -> degrees."""
    return _scale(x, 1.0 / DEG)


_RATE_UNITS = {"rad/s": 1.0, "rads": 1.0, "": 1.0, "rpm": RPM, "deg/s": DEG, "degs": DEG,
               "hz": 2.0 * math.pi}
_ANGLE_UNITS = {"rad": 1.0, "": 1.0, "deg": DEG}
_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([a-zA-Z/]*)\s*$")


def _parse(text, table, what, name):
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        value = float(text)
    else:
        m = _QUANTITY.match(str(text))
        unit = m.group(2).lower() if m else None
        if m is None or unit not in table:
            raise ValueError(
                f"{name}: cannot read {text!r} as {what}; write a number with an optional unit, "
                f"one of {sorted(u for u in table if u)} (e.g. '60rpm')")
        value = float(m.group(1)) * table[unit]
    if not math.isfinite(value):
        raise ValueError(f"{name}: {text!r} is not finite")
    return value


def parse_rate(text: str | float, name: str = "rate") -> float:
    """Read an angular rate such as ``"60rpm"``, ``"6.28 rad/s"``, ``"30deg/s"`` or ``1.5``.

    A bare number is rad/s. Returns rad/s.

    >>> round(parse_rate("60rpm"), 6)
    6.283185
    """
    return _parse(text, _RATE_UNITS, "an angular rate", name)


def parse_angle(text: str | float, name: str = "angle") -> float:
    """Read an angle such as ``"30deg"`` or ``0.5`` (rad). Returns rad."""
    return _parse(text, _ANGLE_UNITS, "an angle", name)
