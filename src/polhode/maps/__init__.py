"""Stability and basin maps computed with batch simulations (``polhode map`` on the CLI).

* :func:`basin_map`: final spin sense of the fuel-ball satellite (slides 30-32, Rahn & Barba),
  a fractal over the initial transverse rates, with a zoom;
* :func:`gravity_gradient_map`: the k1-k3 plane (slides 47-59): analytic regions, numerical
  linearisation and short nonlinear simulations;
* :func:`dual_spin_map`: spin rate against rotor speed (slides 31-38): rigid and energy-sink
  criteria and simulations with a fuel-ball damper.

Each returns a :class:`MapResult` (``to_npz``, ``to_netcdf``) and has a ``plot_*`` function.
"""
from __future__ import annotations

from ._common import MapResult
from .basin import basin_map, plot_basin
from .dual_spin import dual_spin_map, plot_dual_spin
from .gravity_gradient import gravity_gradient_map, plot_gravity_gradient

__all__ = ["MapResult", "basin_map", "plot_basin", "gravity_gradient_map",
           "plot_gravity_gradient", "dual_spin_map", "plot_dual_spin"]
