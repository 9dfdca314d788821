"""polhode: spacecraft attitude dynamics and stability.

Conventions (SI units, scalar-first Hamilton quaternions q_NB, intrinsic Euler sequences by name)
are in docs/conventions.md.
"""
from __future__ import annotations

import sys as _sys

from . import attitude, free, mass, stability, units  # noqa: F401
from ._version import __version__  # noqa: F401
from .aem import read_aem
from .assessment import assess
from .models.hinged_panel import HingedPanel
from .models.pendulum_damper import PendulumDamper
from .models.ring_damper import RingDamper
from .models.slosh import SloshPendulum
from .models.spring_mass_damper import SpringMassDamper
from .simulation import IntegrationError, simulate
from .spacecraft import (
    CMG,
    BodyTorque,
    CircularOrbit,
    FuelBall,
    GravityGradient,
    InertialTorque,
    KeplerOrbit,
    Spacecraft,
    Wheel,
)
from .trajectory import Trajectory

if "IPython" in _sys.modules:        # in a notebook: trajectories render as their 3-D view
    from . import notebook as _notebook

    _notebook.register()

__all__ = ["units", "attitude", "free", "mass", "stability", "Spacecraft", "Wheel", "CMG",
           "FuelBall", "PendulumDamper", "SpringMassDamper", "HingedPanel", "SloshPendulum",
           "RingDamper", "BodyTorque", "InertialTorque", "GravityGradient", "CircularOrbit",
           "KeplerOrbit", "simulate", "Trajectory", "IntegrationError", "read_aem", "assess"]
