"""The result of a batch run: named per-run arrays, optional samples, and how they were made.

Shapes: every per-run array has the run index first, ``(N, ...)``; samples are
``(N, M, ny)`` with the sample times ``t`` (M,) shared by all runs (state layout of
:mod:`polhode.core.layout`). Angles in rad, times in s, drifts relative (dimensionless).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from .. import _json
from ..core.layout import StateLayout
from ..trajectory import atomic_write

#: What ``reduce=`` may ask for, and the per-run fields each one produces.
REDUCTIONS = {
    "final": ("final_state",),
    "spin_axis": ("spin_axis", "spin_axis_sign"),
    "spin_sense": ("spin_sense",),
    "max_nutation": ("max_nutation",),
    "nutation": ("final_nutation",),
    "settle_time": ("settle_time",),
    "flips": ("flips",),
    "drift": ("energy_drift", "momentum_drift"),
    "orbit_angle": ("max_orbit_angle",),
}
#: The default ``reduce=``: everything but the orbit angle (which needs a gravity gradient).
DEFAULT_REDUCE = ("final", "spin_axis", "spin_sense", "max_nutation", "nutation", "settle_time",
                  "flips", "drift")

#: Field name -> (unit, meaning), for reports and file attributes.
FIELDS = {
    "final_state": ("SI", "state vector at t_final (polhode.core.layout)"),
    "spin_axis": ("1", "body axis 1, 2 or 3 with the largest |H_B| component at t_final"),
    "spin_axis_sign": ("1", "sign of that component of H_B"),
    "spin_sense": ("1", "sign of H_B . axis at t_final"),
    "max_nutation": ("rad", "largest angle between H and the reference body axis"),
    "final_nutation": ("rad", "angle between H and the reference body axis at t_final"),
    "settle_time": ("s", "time after which H stays within settle_tol of the axis line "
                         "(NaN: not settled at t_final)"),
    "flips": ("1", "sign changes of omega . axis"),
    "energy_drift": ("1", "largest |T - T0 - W_motor - W_ext + E_diss| / |T0|"),
    "momentum_drift": ("1", "largest ||H| - |H0|| / |H0|"),
    "max_orbit_angle": ("rad", "largest rotation angle between B and the orbit frame A"),
    "status": ("1", "0 ok; dop853: 1 step size underflow, 2 max_steps reached"),
    "samples": ("SI", "sampled states (N, M, ny)"),
}


def fields_for(reduce):
    """The per-run field names produced by the reductions ``reduce`` (plus ``status``)."""
    out: list[str] = []
    for r in reduce:
        out.extend(REDUCTIONS[r])
    return tuple(out) + ("status",)


@dataclass
class BatchResult:
    """Per-run results of :func:`polhode.batch.simulate`.

    Attributes
    ----------
    data : dict of str -> ndarray
        Per-run arrays with the run index first (names and units in :data:`FIELDS`); also
        reachable as attributes (``result.max_nutation``) and items (``result["flips"]``).
    t : ndarray or None
        Sample times (M,) in s when samples were asked for (``data["samples"]`` (N, M, ny)).
    info : dict
        How the runs were made: method, dt, steps, axis, settle_tol, layout, chunks, timing.
    """

    data: dict
    t: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    def __len__(self):
        return int(self.info.get("n_runs", next(iter(self.data.values())).shape[0]))

    def __getitem__(self, name):
        return self.data[name]

    def __contains__(self, name):
        return name in self.data

    def __getattr__(self, name):
        data = self.__dict__.get("data")
        if data is not None and name in data:
            return data[name]
        raise AttributeError(f"BatchResult has no field {name!r}; fields: {sorted(data or ())}")

    def __repr__(self):
        names = ", ".join(self.data)
        return (f"BatchResult({len(self)} runs, method={self.info.get('method')!r}, "
                f"fields: {names})")

    # ----- views of the final state ---------------------------------------------------------
    def _final(self, block):
        if "final_state" not in self.data:
            raise ValueError("reduce: the final state was not kept (add 'final' to reduce=)")
        return self.data["final_state"][:, block]

    @property
    def layout(self):
        """The state's layout (:class:`polhode.core.layout.StateLayout`) of these runs."""
        lay = self.info["layout"]
        return StateLayout(lay["wheels"], lay["cmgs"], bool(lay["fuel"]),
                           bool(lay.get("accumulators", 0)))

    @property
    def final_q(self):
        """Final attitude q_NB (N, 4), normalised."""
        q = self._final(self.layout.q)
        return q / np.linalg.norm(q, axis=1, keepdims=True)

    @property
    def final_omega(self):
        """Final body rate omega_BN_B (N, 3), rad/s."""
        return self._final(self.layout.omega)

    @property
    def final_wheel_speed(self):
        """Final wheel speeds (N, nw), rad/s relative to the body."""
        return self._final(self.layout.wheel_speed)

    @property
    def final_damper_rate(self):
        """Final fuel-ball rate sigma_B (N, 3), rad/s, or None without a damper."""
        lay = self.layout
        return self._final(lay.fuel_rate) if lay.has_fuel else None

    # ----- export -----------------------------------------------------------------------------
    def to_npz(self, path):
        """Write all arrays, the sample times and ``info`` (as JSON) to ``path`` atomically.

        The run index is the coordinate ``run`` (0 .. N-1); read back with :meth:`load_npz`.
        """
        arrays = dict(self.data)
        arrays["run"] = np.arange(len(self))
        if self.t is not None:
            arrays["t"] = self.t
        arrays["info_json"] = np.array(json.dumps(self.info, default=_json.default))
        atomic_write(path, lambda p: np.savez_compressed(p, **arrays))

    @classmethod
    def load_npz(cls, path):
        """Read a result written by :meth:`to_npz`."""
        with np.load(path, allow_pickle=False) as z:
            info = json.loads(str(z["info_json"]))
            t = z["t"] if "t" in z else None
            data = {k: z[k] for k in z.files if k not in ("info_json", "t", "run")}
        return cls(data, t, info)

    def to_xarray(self):
        """An ``xarray.Dataset`` with dimension ``run`` (and ``time``, ``state`` for samples),
        units and meanings (:data:`FIELDS`) as attributes.

        Needs the optional package xarray (``pip install 'polhode[xarray]'``); raises
        ``ImportError`` naming it otherwise.
        """
        from ..xarray_export import CONVENTIONS, require

        xr = require("BatchResult.to_xarray")
        coords: dict[str, np.ndarray | None] = {"run": np.arange(len(self))}
        variables: dict[str, tuple[tuple[str, ...], np.ndarray]] = {}
        for k, v in self.data.items():
            if k == "samples":
                variables[k] = (("run", "time", "state"), v)
                coords["time"] = self.t
            elif v.ndim == 1:
                variables[k] = (("run",), v)
            else:
                variables[k] = (("run", "state"), v)
        ds = xr.Dataset(variables, coords=coords)
        for k in ds.data_vars:
            unit, meaning = FIELDS.get(k, ("", ""))
            ds[k].attrs.update(units=unit, long_name=meaning)
        ds.attrs["info_json"] = json.dumps(self.info, default=_json.default)
        ds.attrs["conventions"] = CONVENTIONS
        return ds
