"""Dual-spin stability map: body spin rate against rotor speed (slides 31-38).

A vehicle of principal moments ``I1, I2, I3`` (rotor included) spins at ``n`` about axis ``a``
with a rotor of axial inertia ``I_R`` along that axis held by its motor at the speed ``w_R``
relative to the body. Over a grid of ``(w_R, n)``:

* **rigid** (slide 32): marginally stable iff
  ``(n (I_a - I_b) + I_R w_R)(n (I_a - I_c) + I_R w_R) > 0``;
* **energy sink** (slides 33-36): stable iff ``((I_a - I_k) n + I_R w_R) / (I_a n + I_R w_R) > 0``
  for both transverse axes ``k`` (a minimum of the platform's kinetic energy at fixed momentum);
  both from :func:`polhode.stability.dual_spin`;
* **simulation**: the full nonlinear model (:mod:`polhode.models.equations`) with a viscous
  fuel-ball damper on the platform (slide 30; J, Delta), started with a small transverse rate;
  the spin is *stable* when the angle between H and the end of the spin axis it started near
  has decayed by the end (final angle below the initial one), *unstable* when it has grown
  (including a spin that turned over: an unstable dual spin often ends in the flipped spin
  about the same axis, H along the other end).

The energy-sink set lies inside the rigid one; between them (e.g. rotor speeds between -600 and
-300 rpm in the lecture's Example II) the rigid body is stable but dissipation on the platform
destabilises it: the simulation shows it.
"""
from __future__ import annotations

import math
import os
import time
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _validate as V
from ..spacecraft import FuelBall, Spacecraft, Wheel
from ..stability import dual_spin
from ..units import rpm
from ._common import MapResult, grid_axis, resolution_pair

DEFAULTS: dict[str, Any] = dict(inertia=(10.0, 30.0, 20.0), axis=3, rotor_inertia=2.0,
                                spin_rpm=(5.0, 120.0), rotor_rpm=(-1200.0, 1200.0),
                                damper_inertia=1.0, damper_viscosity=2.0, perturbation=0.02,
                                t_final=120.0, dt=0.004)


def dual_spin_map(inertia: npt.ArrayLike = DEFAULTS["inertia"], *, axis: int = DEFAULTS["axis"],
                  rotor_inertia: float = DEFAULTS["rotor_inertia"],
                  spin_rpm: npt.ArrayLike = DEFAULTS["spin_rpm"],
                  rotor_rpm: npt.ArrayLike = DEFAULTS["rotor_rpm"],
                  resolution: int | tuple[int, int] = 41,
                  damper_inertia: float = DEFAULTS["damper_inertia"],
                  damper_viscosity: float = DEFAULTS["damper_viscosity"],
                  perturbation: float = DEFAULTS["perturbation"],
                  t_final: float = DEFAULTS["t_final"], dt: float = DEFAULTS["dt"],
                  simulate: bool = True, client: Any = None, scheduler: str | None = None,
                  store: str | os.PathLike[str] | None = None, progress: bool | None = None,
                  chunk_size: int | None = None, threads: int | None = None) -> MapResult:
    """Rigid, energy-sink and simulated stability of a dual spinner over (rotor speed, spin).

    Parameters
    ----------
    inertia : (3,) array_like
        Principal moments of the whole vehicle (rotor and fuel included), kg m^2.
    axis : {1, 2, 3}
        Spin and rotor axis.
    rotor_inertia : float
        Rotor axial inertia ``I_R``, kg m^2.
    spin_rpm, rotor_rpm : (float, float)
        Ranges of the body spin rate ``n`` (y) and of the rotor speed relative to the body
        ``w_R`` (x), rpm.
    resolution : int or (int, int)
        Grid points along (x, y).
    damper_inertia, damper_viscosity : float
        Fuel-ball ``J`` (kg m^2) and ``Delta`` (N m s) of the simulation.
    perturbation : float
        Initial transverse rate, rad/s, split equally between the two transverse axes.
    t_final, dt : float
        Length and RK4 step of each simulation, s.
    simulate : bool
        Run the simulations (else only the two criteria).
    client, scheduler, store, progress, chunk_size, threads
        As :func:`polhode.batch.simulate`.

    Returns
    -------
    MapResult
        On ``rotor_speed_rpm`` (x) and ``spin_rate_rpm`` (y): ``rigid_stable``,
        ``energy_sink_stable`` (1/0); with ``simulate``: ``simulated_stable`` (1/0),
        ``initial_nutation``, ``final_nutation`` (rad, angle between H and the end of the axis
        H starts near) and ``max_nutation`` (rad, largest angle between H and ``+e``).

    Examples
    --------
    The lecture's Example II (slide 38): at 60 rpm the energy sink needs w_R > 300 rpm or
    w_R < -600 rpm, the rigid body only |w_R| > 300 rpm.

    >>> m = dual_spin_map(spin_rpm=(60, 61), rotor_rpm=(-450, 450), resolution=(3, 2),
    ...                   simulate=False)
    >>> m["rigid_stable"][0].tolist(), m["energy_sink_stable"][0].tolist()
    ([1, 0, 1], [0, 0, 1])
    """
    moments = V.finite_array(inertia, "inertia", (3,))
    if isinstance(axis, bool) or axis not in (1, 2, 3):
        raise ValueError(f"axis: expected 1, 2 or 3, got {axis!r}")
    nx, ny = resolution_pair(resolution)
    w_rpm = grid_axis(*_pair(rotor_rpm, "rotor_rpm"), nx, "rotor_rpm")
    n_rpm = grid_axis(*_pair(spin_rpm, "spin_rpm"), ny, "spin_rpm")
    t0 = time.perf_counter()
    rigid = np.zeros((ny, nx), dtype=np.int8)
    sink = np.zeros((ny, nx), dtype=np.int8)
    for j, n in enumerate(n_rpm):
        r = dual_spin(moments, axis, rpm(n), rotor_inertia)
        for i, w in enumerate(w_rpm):
            rigid[j, i] = r.is_stable(rpm(w), "rigid")
            sink[j, i] = r.is_stable(rpm(w), "energy_sink")
    data = {"rigid_stable": rigid, "energy_sink_stable": sink}
    params = {"inertia": moments.tolist(), "axis": int(axis),
              "rotor_inertia": float(rotor_inertia), "resolution": [nx, ny]}
    info: dict[str, Any] = {}
    if simulate:
        perturbation = V.scalar(perturbation, "perturbation", positive=True)
        e = np.zeros(3)
        e[axis - 1] = 1.0
        sc = Spacecraft(moments, wheels=[Wheel(e, rotor_inertia, 0.0)],
                        damper=FuelBall(damper_inertia, damper_viscosity), name="dual spin map")
        W, N = np.meshgrid(rpm(w_rpm), rpm(n_rpm))
        w0 = np.zeros((nx * ny, 3))
        w0[:, axis - 1] = N.ravel()
        others = [k for k in range(3) if k != axis - 1]
        w0[:, others] = perturbation / math.sqrt(2.0)
        from ..batch import simulate as batch_simulate
        res = batch_simulate(sc, w0, t_final, dt=dt, axis=e, vary={"wheel_speed": W.ravel()},
                             reduce=("max_nutation", "nutation"), client=client,
                             scheduler=scheduler, store=store, progress=progress,
                             chunk_size=chunk_size, threads=threads)
        H0 = w0 * moments + rotor_inertia * W.ravel()[:, None] * e
        # angles between H and the end of the spin axis it starts near (+e, or -e when a
        # counter-rotating rotor carries more momentum than the body): an unstable spin may
        # settle into the *flipped* spin about the same axis, which this counts as departed
        hz = H0 @ e
        side = np.where(hz >= 0.0, 1.0, -1.0)
        theta0 = np.arccos(np.clip(np.abs(hz) / np.linalg.norm(H0, axis=1), 0.0, 1.0))
        final = np.where(side > 0, res.final_nutation, np.pi - res.final_nutation)
        data.update(simulated_stable=(final < theta0).reshape(ny, nx).astype(np.int8),
                    initial_nutation=theta0.reshape(ny, nx),
                    final_nutation=final.reshape(ny, nx),
                    max_nutation=res.max_nutation.reshape(ny, nx))
        params.update(damper_inertia=float(damper_inertia),
                      damper_viscosity=float(damper_viscosity), perturbation=perturbation,
                      t_final=float(t_final), dt=float(dt), method="rk4")
        info["batch"] = {k: res.info[k] for k in ("dt", "steps", "chunks", "chunks_loaded",
                                                  "wall_time_s")}
    info["wall_time_s"] = time.perf_counter() - t0
    dims = {k: ("spin_rate_rpm", "rotor_speed_rpm") for k in data}
    return MapResult("dual_spin", {"rotor_speed_rpm": w_rpm, "spin_rate_rpm": n_rpm}, data,
                     dims, params, info)


def _pair(value: npt.ArrayLike, name: str) -> tuple[float, float]:
    a = V.finite_array(value, name, (2,))
    return float(a[0]), float(a[1])
