"""Basin map of the final spin sense of a satellite with a viscous fuel-ball damper.

Model (lecture slide 30; C.D. Rahn & P.M. Barba, "Reorientation maneuver for spinning
spacecraft", J. Guidance 14, 1991): a rigid body with principal moments ``I1, I2, I3`` (fuel
included) and a full spherical tank of viscous fuel of inertia ``J`` and viscosity coefficient
``Delta`` (N m s), whose rate relative to the body is ``sigma``::

    (I_i - J) w_i' + (I_k - I_j) w_j w_k = Delta sigma_i,
    sigma_i' + w_i' + w_j sigma_k - w_k sigma_j = -Delta sigma_i / J     ((i, j, k) cyclic)

The damper dissipates energy at fixed angular momentum, so every motion ends as a spin about the
major axis (the major-axis rule, slides 27-29) but in either sense, and which one depends on
the initial condition so sensitively that the picture of the two senses is a fractal (slides
30-32).

Grid: the body starts spinning at ``spin_rate`` about the **minor** axis (an energy maximum, the
most unstable spin once energy is dissipated) with transverse rates ``(w_major, w_intermediate)``
on the grid, fuel at rest relative to the body, ``q = identity``. Each point is integrated with
RK4 until H lies within ``settle_tol`` of the major axis (then the sense is locked: the energy is
already far below that of the separatrix through the intermediate axis, and dissipation only
lowers it), and coloured by the sign of ``H . e_major``.

Why the picture is self-similar: the minor-axis spin is an unstable focus of the damped
system, so a perturbation grows like ``exp((a + i b) t)``. A starting point ``s`` times closer to
the axis escapes ``ln(s) / a`` later with its phase turned by ``b ln(s) / a``; the sense depends
on that phase, so each zoom into the centre repeats the rings of the whole picture, without end.
The default parameters (the lecture's satellite ``diag(10, 30, 20)`` kg m^2, ``J = 2`` kg m^2,
``Delta = 0.5`` N m s, 1 rad/s, transverse rates up to +-0.5 rad/s, zoom +-0.1 rad/s) put a
dozen rings in view with a capture in a few hundred seconds; the fuel time constant ``J/Delta =
4 s`` is comparable to the nutation period, where the damper is most effective.
"""
from __future__ import annotations

import math
import os
import time
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _validate as V
from ..spacecraft import FuelBall, Spacecraft
from ._common import MapResult, grid_axis, resolution_pair

DEFAULTS: dict[str, Any] = dict(inertia=(10.0, 30.0, 20.0), damper_inertia=2.0,
                                damper_viscosity=0.5, spin_rate=1.0, extent=0.5, zoom=0.1,
                                t_final=1200.0, dt=0.05, settle_tol=math.radians(2.0))


def _window(value, name):
    """A window ``(x0, x1, y0, y1)`` in rad/s from a half-width or four numbers."""
    a = V.finite_array(value, name)
    if a.ndim == 0:
        h = V.scalar(float(a), name, positive=True)
        return (-h, h, -h, h)
    if a.shape != (4,):
        raise ValueError(f"{name}: expected a half-width or (x0, x1, y0, y1) in rad/s, got "
                         f"shape {a.shape}")
    x0, x1, y0, y1 = (float(v) for v in a)
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"{name}: need x1 > x0 and y1 > y0, got {a.tolist()}")
    return (x0, x1, y0, y1)


def basin_map(inertia: npt.ArrayLike = DEFAULTS["inertia"], *,
              damper_inertia: float = DEFAULTS["damper_inertia"],
              damper_viscosity: float = DEFAULTS["damper_viscosity"],
              spin_rate: float = DEFAULTS["spin_rate"],
              extent: npt.ArrayLike = DEFAULTS["extent"],
              zoom: npt.ArrayLike | None = DEFAULTS["zoom"],
              resolution: int | tuple[int, int] = 128, t_final: float = DEFAULTS["t_final"],
              dt: float = DEFAULTS["dt"], settle_tol: float = DEFAULTS["settle_tol"],
              client: Any = None, scheduler: str | None = None,
              store: str | os.PathLike[str] | None = None, progress: bool | None = None,
              chunk_size: int | None = None, threads: int | None = None) -> MapResult:
    """Final spin sense about the major axis over a grid of initial transverse rates.

    Parameters
    ----------
    inertia : (3,) array_like
        Principal moments ``I1, I2, I3`` (kg m^2, body axes principal), fuel included.
    damper_inertia, damper_viscosity : float
        Fuel inertia ``J`` (kg m^2, below the smallest moment) and viscosity ``Delta`` (N m s).
    spin_rate : float
        Initial spin about the minor axis, rad/s (nonzero).
    extent : float or (4,) array_like
        Window of initial (major-axis rate, intermediate-axis rate), rad/s: a half-width or
        ``(x0, x1, y0, y1)``.
    zoom : float or (4,) array_like or None
        A second window at the same resolution showing the fine structure (None: none).
    resolution : int or (int, int)
        Grid points along (x, y).
    t_final, dt : float
        Longest run and RK4 step, s. A run stops once captured (see the module docstring); runs
        not captured by ``t_final`` get sense 0.
    settle_tol : float
        Capture angle between H and the major axis, rad.
    client, scheduler, store, progress, chunk_size, threads
        As :func:`polhode.batch.simulate` (the zoom uses ``store/zoom``).

    Returns
    -------
    MapResult
        ``data["sense"]`` (ny, nx) int8: +1 / -1 final sense of ``H . e_major``, 0 not captured;
        ``data["capture_time"]`` s; coordinates ``omega_major_rad_s`` (x) and
        ``omega_intermediate_rad_s`` (y); with a zoom also ``zoom_sense``, ``zoom_capture_time``
        on ``zoom_omega_major_rad_s``, ``zoom_omega_intermediate_rad_s``.

    Examples
    --------
    >>> m = basin_map(resolution=4, zoom=None, t_final=400.0)
    >>> m["sense"].shape, sorted(set(m["sense"].ravel().tolist()))
    ((4, 4), [-1, 1])
    """
    moments = V.finite_array(inertia, "inertia", (3,))
    sc = Spacecraft(moments, damper=FuelBall(damper_inertia, damper_viscosity),
                    name="fuel-ball basin")
    spin_rate = V.scalar(spin_rate, "spin_rate")
    if spin_rate == 0.0:
        raise ValueError("spin_rate: must be nonzero (the initial spin about the minor axis)")
    if len(set(moments.tolist())) < 3:
        raise ValueError(f"inertia: the basin map needs three distinct moments, got "
                         f"{moments.tolist()}")
    order = np.argsort(moments)
    minor, inter, major = (int(i) for i in order)
    nx, ny = resolution_pair(resolution)
    windows = {"": _window(extent, "extent")}
    if zoom is not None:
        windows["zoom_"] = _window(zoom, "zoom")
    e_major = np.zeros(3)
    e_major[major] = 1.0
    axis_names = ("1", "2", "3")
    info: dict[str, Any]
    coords, data, dims, info = {}, {}, {}, {}
    t0 = time.perf_counter()
    from ..batch import simulate

    for prefix, (x0, x1, y0, y1) in windows.items():
        xs = grid_axis(x0, x1, nx, "extent" if not prefix else "zoom")
        ys = grid_axis(y0, y1, ny, "extent" if not prefix else "zoom")
        X, Y = np.meshgrid(xs, ys)
        w0 = np.zeros((nx * ny, 3))
        w0[:, minor] = spin_rate
        w0[:, major] = X.ravel()
        w0[:, inter] = Y.ravel()
        sub = None if store is None else (store if not prefix else f"{store}/zoom")
        res = simulate(sc, w0, t_final, dt=dt, axis=e_major, settle_tol=settle_tol,
                       reduce=("spin_sense", "settle_time"), until_settled=True, client=client,
                       scheduler=scheduler, store=sub, progress=progress, chunk_size=chunk_size,
                       threads=threads)
        captured = np.isfinite(res.settle_time)
        sense = np.where(captured, res.spin_sense, 0).astype(np.int8).reshape(ny, nx)
        xname, yname = f"{prefix}omega_major_rad_s", f"{prefix}omega_intermediate_rad_s"
        coords[xname], coords[yname] = xs, ys
        data[f"{prefix}sense"] = sense
        data[f"{prefix}capture_time"] = res.settle_time.reshape(ny, nx)
        dims[f"{prefix}sense"] = dims[f"{prefix}capture_time"] = (yname, xname)
        info[f"{prefix}batch"] = {k: res.info[k] for k in ("dt", "steps", "chunks",
                                                           "chunks_loaded", "wall_time_s")}
    info["wall_time_s"] = time.perf_counter() - t0
    params = {"inertia": moments.tolist(), "damper_inertia": sc.damper.inertia,  # type: ignore[union-attr]
              "damper_viscosity": sc.damper.viscosity, "spin_rate": spin_rate,  # type: ignore[union-attr]
              "minor_axis": axis_names[minor], "major_axis": axis_names[major],
              "intermediate_axis": axis_names[inter], "extent": list(windows[""]),
              "zoom": None if zoom is None else list(windows["zoom_"]),
              "resolution": [nx, ny], "t_final": float(t_final), "dt": float(dt),
              "settle_tol": float(settle_tol), "method": "rk4"}
    return MapResult("basin", coords, data, dims, params, info)
