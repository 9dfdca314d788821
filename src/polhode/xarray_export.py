"""Results as ``xarray.Dataset``: named dimensions, SI units and conventions as attributes.

xarray is optional (``pip install 'polhode[xarray]'``); :func:`require` names it when it is
missing. NetCDF then comes from xarray (``ds.to_netcdf(path)``, which needs netCDF4, h5netcdf or
scipy for NetCDF-3); polhode's own ``to_netcdf`` methods need scipy only.

Conventions written into every dataset (``docs/conventions.md``): SI units; the attitude
quaternion ``q`` is ``q_NB``, scalar first, Hamilton, rotating body axes to inertial axes
(``v_N = q v_B q*``); body rates ``omega`` are of B relative to N in B components.
"""
from __future__ import annotations

import json
from typing import Any

import numpy as np

from . import _json
from ._version import __version__

CONVENTIONS = ("SI units; q = q_NB, scalar first, Hamilton, v_N = q v_B q* (C_NB = R(q)); "
               "omega = omega_BN_B (rad/s, B components); see polhode docs/conventions.md")


def require(feature: str):
    """The ``xarray`` module, or an ImportError that names the optional dependency."""
    try:
        import xarray
    except ImportError as exc:
        raise ImportError(f"{feature} needs the optional package 'xarray' "
                          "(pip install 'polhode[xarray]'); to_npz and to_netcdf need "
                          "nothing more") from exc
    return xarray



def trajectory_dataset(traj):
    """:meth:`polhode.trajectory.Trajectory.to_xarray`."""
    xr = require("Trajectory.to_xarray")
    sc = traj.spacecraft
    t = ("time", traj.t, {"units": "s", "long_name": "time since the start of the run"})
    coords: dict[str, Any] = {"time": t, "quaternion_component": ["q0", "q1", "q2", "q3"],
                              "axis": [1, 2, 3]}
    v: dict[str, Any] = {
        "q": (("time", "quaternion_component"), traj.q,
              {"units": "1", "long_name": "attitude quaternion q_NB",
               "convention": "scalar first, Hamilton, v_N = q v_B q*"}),
        "omega": (("time", "axis"), traj.omega,
                  {"units": "rad/s", "long_name": "body rate omega_BN_B", "frame": "B"}),
        "angular_momentum": (("time", "axis"), traj.angular_momentum("inertial"),
                             {"units": "N m s", "long_name": "total angular momentum H_N",
                              "frame": "N"}),
        "energy": (("time",), traj.energy(),
                   {"units": "J", "long_name": "kinetic energy of the whole vehicle"}),
    }
    if traj.wheel_speed.shape[1]:
        coords["wheel"] = np.arange(1, traj.wheel_speed.shape[1] + 1)
        v["wheel_speed"] = (("time", "wheel"), traj.wheel_speed,
                            {"units": "rad/s", "long_name": "wheel speed relative to the body"})
    if traj.gimbal_angle.shape[1]:
        coords["cmg"] = np.arange(1, traj.gimbal_angle.shape[1] + 1)
        v["gimbal_angle"] = (("time", "cmg"), traj.gimbal_angle,
                             {"units": "rad", "long_name": "CMG gimbal angle"})
    if traj.damper_rate is not None:
        v["damper_rate"] = (("time", "axis"), traj.damper_rate,
                            {"units": "rad/s", "frame": "B",
                             "long_name": "fuel-ball rate relative to the body, sigma"})
    if traj.device_states is not None:
        names = [f"device{d + 1}_{name}" for d, dev in enumerate(sc.devices)
                 for name in type(dev).states]
        coords["device_state"] = names
        v["device_states"] = (("time", "device_state"), traj.device_states,
                              {"long_name": "states of the devices, in spacecraft order"})
    if traj.work is not None:
        for name, series, meaning in (("motor_work", traj.motor_work(), "work of the motors"),
                                      ("external_work", traj.external_work(),
                                       "work of the external torques"),
                                      ("dissipated", traj.dissipated(), "energy dissipated")):
            v[name] = (("time",), series, {"units": "J", "long_name": meaning})
    attrs = {"title": f"polhode trajectory of {sc.name}", "spacecraft": str(sc.name),
             "inertia_kg_m2": json.dumps(np.asarray(sc.inertia).tolist()),
             "method": str(traj.info.get("method")), "conventions": CONVENTIONS,
             "info_json": json.dumps(traj.info, default=_json.default),
             "polhode_version": __version__}
    return xr.Dataset(v, coords=coords, attrs=attrs)


def _unit_of(name: str) -> tuple[str, str]:
    """``(long name, unit)`` of a coordinate named with its unit (``omega2_rad_s``,
    ``rotor_speed_rpm``, ``k1``)."""
    for suffix, unit in (("_rad_s", "rad/s"), ("_rpm", "rpm"), ("_deg", "deg"), ("_rad", "rad"),
                         ("_s", "s")):
        if name.endswith(suffix):
            return name[: -len(suffix)], unit
    return name, "1"


def map_dataset(result):
    """:meth:`polhode.maps.MapResult.to_xarray`."""
    xr = require("MapResult.to_xarray")
    coords = {}
    for name, c in result.coords.items():
        long_name, unit = _unit_of(name)
        coords[name] = (name, np.asarray(c), {"units": unit, "long_name": long_name})
    v = {name: (result.dims[name], a) for name, a in result.data.items()}
    attrs = {"title": f"polhode {result.kind} map", "kind": result.kind,
             "params_json": json.dumps(result.params, default=_json.default),
             "info_json": json.dumps(result.info, default=_json.default),
             "conventions": CONVENTIONS, "polhode_version": __version__}
    return xr.Dataset(v, coords=coords, attrs=attrs)
