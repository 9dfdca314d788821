"""polhode: spacecraft attitude dynamics and stability.

Conventions (SI units, scalar-first Hamilton quaternions q_NB, intrinsic Euler sequences by name)
are in docs/conventions.md.
"""
from __future__ import annotations

__version__ = "0.1.0"

from . import attitude, free, mass, stability, units  # noqa: E402,F401
from .spacecraft import (CMG, BodyTorque, CircularOrbit, FuelBall, GravityGradient,  # noqa: E402
                         InertialTorque, Spacecraft, Wheel)
from .simulate import IntegrationError, simulate  # noqa: E402
from .trajectory import Trajectory  # noqa: E402

__all__ = ["units", "attitude", "free", "mass", "stability", "Spacecraft", "Wheel", "CMG", "FuelBall", "BodyTorque", "InertialTorque",
           "GravityGradient", "CircularOrbit", "simulate", "Trajectory", "IntegrationError"]
