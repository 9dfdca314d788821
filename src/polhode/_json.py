"""The one ``json.dumps`` fallback of polhode's files (NPZ metadata, NetCDF and xarray
attributes): numpy arrays and scalars as lists and numbers, anything else by its ``str``."""
from __future__ import annotations

from typing import Any

import numpy as np


def default(x: Any) -> Any:
    """``json.dumps(..., default=default)``: ``ndarray`` / numpy scalar -> ``tolist()``,
    else ``str(x)``."""
    if isinstance(x, (np.ndarray, np.generic)):
        return x.tolist()
    return str(x)
