"""A stability or basin map: gridded arrays with named coordinates, written as npz or NetCDF."""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _json
from ..trajectory import atomic_write


@dataclass
class MapResult:
    """Arrays on one or more 2-D grids.

    Attributes
    ----------
    kind : str
        "basin", "gravity_gradient" or "dual_spin".
    coords : dict of str -> (n,) ndarray
        Coordinate axes, units in the names (``omega2_rad_s``, ``k1``, ``rotor_speed_rpm``).
    data : dict of str -> 2-D ndarray
        Gridded results, indexed ``[y, x]``.
    dims : dict of str -> (str, str)
        For each entry of ``data``, the names of its (y, x) coordinates.
    params : dict
        The parameters of the computation (JSON-able, SI units).
    info : dict
        Timing and batch information.
    """

    kind: str
    coords: dict[str, np.ndarray]
    data: dict[str, np.ndarray]
    dims: dict[str, tuple[str, str]]
    params: dict[str, Any]
    info: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def __repr__(self) -> str:
        shapes = ", ".join(f"{k} {v.shape}" for k, v in self.data.items())
        return f"MapResult({self.kind!r}: {shapes})"

    def to_npz(self, path: str | os.PathLike[str]) -> None:
        """Write coordinates, arrays and metadata (JSON) to ``path`` atomically."""
        arrays: dict[str, Any] = {f"coord_{k}": v for k, v in self.coords.items()}
        arrays.update(self.data)
        meta = {"kind": self.kind, "dims": self.dims, "params": self.params, "info": self.info}
        arrays["meta_json"] = np.array(json.dumps(meta, default=_json.default))
        atomic_write(path, lambda p: np.savez_compressed(p, **arrays))

    @classmethod
    def load_npz(cls, path: str | os.PathLike[str]) -> MapResult:
        """Read a map written by :meth:`to_npz`."""
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta_json"]))
            coords = {k[6:]: z[k] for k in z.files if k.startswith("coord_")}
            data = {k: z[k] for k in z.files if not k.startswith("coord_") and k != "meta_json"}
        return cls(meta["kind"], coords, data, {k: tuple(v) for k, v in meta["dims"].items()},
                   meta["params"], meta["info"])

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset``: one dimension per grid coordinate (units from the name:
        ``rotor_speed_rpm`` -> rpm), each array on its (y, x) dimensions, the parameters and
        timing as JSON attributes. Needs the optional package xarray
        (``pip install 'polhode[xarray]'``)."""
        from ..xarray_export import map_dataset

        return map_dataset(self)

    def to_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write a NetCDF-3 file (``scipy.io.netcdf_file``): one dimension and coordinate
        variable per coordinate, each array on its (y, x) dimensions; atomic."""
        from scipy.io import netcdf_file

        def write(p):
            with netcdf_file(p, "w") as f:
                for name, c in self.coords.items():
                    f.createDimension(name, c.shape[0])
                    v = f.createVariable(name, "d", (name,))
                    v[:] = c
                for name, a in self.data.items():
                    code = {"b": "b", "i": "i", "u": "i", "f": "d"}[a.dtype.kind]
                    arr = a.astype({"b": np.int8, "i": np.int32, "u": np.int32,
                                    "f": np.float64}[a.dtype.kind])
                    v = f.createVariable(name, code, self.dims[name])
                    v[:] = arr
                f.title = f"polhode {self.kind} map"
                f.polhode_params = json.dumps(self.params, default=_json.default)
        atomic_write(path, write)



def grid_axis(lo, hi, num, name):
    """``num`` evenly spaced points from ``lo`` to ``hi`` (inclusive); checks the inputs."""
    from .. import _validate as V

    lo = V.scalar(lo, f"{name} (low end)")
    hi = V.scalar(hi, f"{name} (high end)")
    if not hi > lo:
        raise ValueError(f"{name}: the high end must exceed the low end, got [{lo:g}, {hi:g}]")
    if isinstance(num, bool) or not isinstance(num, (int, np.integer)) or num < 2:
        raise ValueError(f"{name}: resolution must be an integer >= 2, got {num!r}")
    return np.linspace(lo, hi, int(num))


def resolution_pair(resolution, name="resolution"):
    """``(nx, ny)`` from an int or a pair; each >= 2."""
    if isinstance(resolution, (int, np.integer)) and not isinstance(resolution, bool):
        pair: tuple[int, ...] = (int(resolution), int(resolution))
    else:
        try:
            pair = tuple(int(r) for r in resolution)
        except TypeError:
            raise ValueError(f"{name}: expected an integer or a pair (nx, ny), got "
                             f"{resolution!r}") from None
        if len(pair) != 2:
            raise ValueError(f"{name}: expected an integer or a pair (nx, ny), got {resolution!r}")
    if min(pair) < 2:
        raise ValueError(f"{name}: each side needs at least 2 points, got {pair}")
    return pair
