"""Stability and basin maps computed with batch simulations (``polhode map`` on the CLI).

* :func:`basin_map`: final spin sense of the fuel-ball satellite (slides 30-32, Rahn & Barba),
  a fractal over the initial transverse rates, with a zoom;
* :func:`gravity_gradient_map`: the k1-k3 plane (slides 47-59): analytic regions, numerical
  linearisation and short nonlinear simulations;
* :func:`dual_spin_map`: spin rate against rotor speed (slides 31-38): rigid and energy-sink
  criteria and simulations with a fuel-ball damper.

Each returns a :class:`MapResult` (``to_npz``, ``to_netcdf``); its figure is drawn by
:mod:`polhode.plotting.maps` (``plot_basin``, ``plot_gravity_gradient``, ``plot_dual_spin``).
"""
from __future__ import annotations

from ._common import MapResult
from .basin import basin_map
from .dual_spin import dual_spin_map
from .gravity_gradient import gravity_gradient_map

__all__ = ["MapResult", "basin_map", "gravity_gradient_map", "dual_spin_map"]
