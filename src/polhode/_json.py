"""The one ``json.dumps`` fallback of polhode's files (NPZ metadata, NetCDF and xarray
attributes): numpy arrays and scalars as lists and numbers, anything else by its ``str``; and
:func:`jsonable`, the strict-JSON form of a result (the report's and the assessment's)."""
from __future__ import annotations

import math
from typing import Any

import numpy as np


def default(x: Any) -> Any:
    """``json.dumps(..., default=default)``: ``ndarray`` / numpy scalar -> ``tolist()``,
    else ``str(x)``."""
    if isinstance(x, (np.ndarray, np.generic)):
        return x.tolist()
    return str(x)


def number(x):
    """A JSON float: None for inf, nan or None."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def jsonable(obj):
    """``obj`` with numpy scalars and arrays turned into Python numbers and lists, and
    non-finite floats into None (strict JSON)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return number(obj)
    if isinstance(obj, complex):
        return [number(obj.real), number(obj.imag)]
    return obj
