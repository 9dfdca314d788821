"""Gravity-gradient stability map of the ``(k1, k3)`` plane (slides 47-59, lecture Fig. 6.9).

Three verdicts on the same grid of inertia ratios ``k1 = (I2 - I3)/I1``, ``k3 = (I2 - I1)/I3``
(principal axes 1, 2, 3 along the orbit frame's a1 velocity, a2 minus orbit normal, a3 nadir):

* **analytic**: the regions of :func:`polhode.stability.k_plane_region` (Lagrange, DeBra-Delp,
  unstable) from the pitch condition and the roll-yaw characteristic polynomial;
* **linearisation**: the eigenvalues of the numerically linearised full model
  (:func:`polhode.stability.linearize`, complex-step Jacobian of the right-hand side the
  integrators use) at the orbit-frame equilibrium ``w = [0, -n, 0]``: stable when no eigenvalue
  has a positive real part (where ``linearize`` is not available, the eigenvalues of the
  roll-yaw matrix of slide 57 and the pitch condition);
* **simulation**: a short batch of nonlinear runs (RK4) from the equilibrium turned by
  ``amplitude`` about (1, 1, 1)/sqrt(3): *departed* if the attitude relative to the orbit frame
  ever turns by more than ``departure``, else *bounded*.

The simulation can only see instabilities that grow fast enough: near the region boundaries the
growth rate tends to zero, so an unstable point may still look bounded after ``orbits`` orbits.
"""
from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import _validate as V
from ..spacecraft import R_EARTH, CircularOrbit, GravityGradient, Spacecraft
from ..stability import REGION_NAMES, k_plane_region, moments_from_k
from ._common import MapResult, resolution_pair

DEFAULTS: dict[str, Any] = dict(orbit_radius=R_EARTH + 700e3, orbits=10.0, steps_per_orbit=400,
                                amplitude=math.radians(2.0), departure=math.radians(30.0))


def growth_rate(k1, k3, mean_motion):
    """Largest linear growth rate (1/s) at ``(k1, k3)``: pitch ``n sqrt(3 (I3 - I1) / I2)``
    when ``I3 > I1`` and the largest real part of the roll-yaw roots (slides 55-57)."""
    from ..stability import roll_yaw_roots

    i1, i2, i3 = moments_from_k(k1, k3)
    pitch = mean_motion * math.sqrt(max(0.0, 3.0 * (i3 - i1) / i2))
    ry = max(z.real for z in roll_yaw_roots(k1, k3, mean_motion))
    return max(pitch, ry)


def _linear_verdicts(K1, K3, orbit):
    """1 where no eigenvalue of the linearised model has a positive real part, else 0."""
    n = orbit.mean_motion
    linearize: Callable[..., Any] | None            # None: the fallback below
    try:
        from ..stability import linearize
    except ImportError:           # pragma: no cover - fallback while linearize is absent
        linearize = None
    out = np.zeros(K1.shape, dtype=np.int8)
    for idx in np.ndindex(K1.shape):
        k1, k3 = float(K1[idx]), float(K3[idx])
        if linearize is not None:
            sc = Spacecraft(moments_from_k(k1, k3), torques=[GravityGradient(orbit)])
            lin = linearize(sc, [0.0, -n, 0.0])
            stable = lin.verdict != "unstable"
        else:                     # pragma: no cover
            from ..stability import roll_yaw_matrix
            ev = np.linalg.eigvals(roll_yaw_matrix(k1, k3, n))
            stable = k1 > k3 and float(np.max(ev.real)) <= 1e-9 * n
        out[idx] = int(stable)
    return out, ("linearize" if linearize is not None else "roll_yaw_matrix")


def gravity_gradient_map(*, resolution: int | tuple[int, int] = 40,
                         orbit_radius: float = DEFAULTS["orbit_radius"],
                         orbits: float = DEFAULTS["orbits"],
                         steps_per_orbit: int = DEFAULTS["steps_per_orbit"],
                         amplitude: float = DEFAULTS["amplitude"],
                         departure: float = DEFAULTS["departure"], linear: bool = True,
                         client: Any = None, scheduler: str | None = None,
                         store: str | os.PathLike[str] | None = None,
                         progress: bool | None = None, chunk_size: int | None = None,
                         threads: int | None = None) -> MapResult:
    """Analytic, linearised and simulated gravity-gradient stability over the k1-k3 square.

    Parameters
    ----------
    resolution : int or (int, int)
        Grid cells along k1 and k3 over ``[-1, 1]^2`` (the square of rigid bodies, edges
        excluded): k1 at the cell centres, k3 a quarter cell lower, so that no point lies on the
        pitch boundary ``k1 = k3`` (``I1 = I3``), and with an even count none on ``k1 = 0`` or
        ``k3 = 0`` either (boundary points are neither stable nor unstable).
    orbit_radius : float
        Circular-orbit radius, m (Earth; default 700 km altitude).
    orbits, steps_per_orbit : float, int
        Length of each simulation in orbital periods and RK4 steps per period.
    amplitude, departure : float
        Initial attitude error and the attitude error that counts as departed, rad.
    linear : bool
        Also compute the linearisation verdict (one Jacobian per grid point).
    client, scheduler, store, progress, chunk_size, threads
        As :func:`polhode.batch.simulate`.

    Returns
    -------
    MapResult
        On coordinates ``k1`` (x) and ``k3`` (y): ``region`` (0 unstable, 1 Lagrange,
        2 DeBra-Delp), ``linear_stable`` (1/0), ``bounded`` (1/0 by simulation),
        ``max_angle`` (rad), ``growth_rate`` (1/s, analytic).

    Examples
    --------
    On a 4 x 4 grid only the three points with ``k1 > k3 > 0`` are stable (Lagrange region),
    and the simulations agree:

    >>> m = gravity_gradient_map(resolution=4, orbits=4.0, linear=False)
    >>> m["region"].tolist()
    [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 1], [0, 0, 0, 1]]
    >>> bool((m["bounded"] == (m["region"] > 0)).all())
    True
    """
    nx, ny = resolution_pair(resolution)
    orbit = CircularOrbit(V.scalar(orbit_radius, "orbit_radius", positive=True))
    orbits = V.scalar(orbits, "orbits", positive=True)
    if isinstance(steps_per_orbit, bool) or not isinstance(steps_per_orbit, (int, np.integer)) \
            or steps_per_orbit < 8:
        raise ValueError(f"steps_per_orbit: expected an integer >= 8, got {steps_per_orbit!r}")
    amplitude = V.scalar(amplitude, "amplitude", positive=True)
    departure = V.scalar(departure, "departure", positive=True)
    if not departure > amplitude:
        raise ValueError(f"departure: must exceed the initial amplitude {amplitude:g} rad, got "
                         f"{departure:g}")
    t0 = time.perf_counter()
    k1 = -1.0 + (np.arange(nx) + 0.5) * (2.0 / nx)
    k3 = -1.0 + (np.arange(ny) + 0.25) * (2.0 / ny)     # off the diagonal k1 = k3
    K1, K3 = np.meshgrid(k1, k3)
    region = k_plane_region(K1, K3).astype(np.int8)
    moments = moments_from_k(K1.ravel(), K3.ravel())
    n = orbit.mean_motion
    rates = np.array([[growth_rate(a, b, n) for a in k1] for b in k3])

    from ..batch import simulate
    sc = Spacecraft(moments_from_k(0.5, 0.2), torques=[GravityGradient(orbit)],
                    name="gravity-gradient map")
    half = 0.5 * amplitude
    axis = np.ones(3) / math.sqrt(3.0)
    q0 = np.concatenate([[math.cos(half)], math.sin(half) * axis])
    period = orbit.period
    res = simulate(sc, [0.0, -n, 0.0], orbits * period, q0=q0, dt=period / steps_per_orbit,
                   vary={"inertia": moments}, reduce=("orbit_angle",), client=client,
                   scheduler=scheduler, store=store, progress=progress, chunk_size=chunk_size,
                   threads=threads)
    max_angle = res.max_orbit_angle.reshape(ny, nx)
    data = {"region": region, "bounded": (max_angle <= departure).astype(np.int8),
            "max_angle": max_angle, "growth_rate": rates}
    method = None
    if linear:
        data["linear_stable"], method = _linear_verdicts(K1, K3, orbit)
    dims = {k: ("k3", "k1") for k in data}
    params = {"orbit_radius": orbit.radius, "mean_motion": n, "orbit_period": period,
              "orbits": orbits, "steps_per_orbit": int(steps_per_orbit), "amplitude": amplitude,
              "departure": departure, "resolution": [nx, ny], "region_names": list(REGION_NAMES),
              "linearisation": method, "method": "rk4", "i1": 1.0}
    info = {"batch": {k: res.info[k] for k in ("dt", "steps", "chunks", "chunks_loaded",
                                               "wall_time_s")},
            "wall_time_s": time.perf_counter() - t0}
    return MapResult("gravity_gradient", {"k1": k1, "k3": k3}, data, dims, params, info)
