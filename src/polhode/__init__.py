"""polhode: spacecraft attitude dynamics and stability.

Conventions (SI units, scalar-first Hamilton quaternions q_NB, intrinsic Euler sequences by name)
are in docs/conventions.md.
"""
from __future__ import annotations

from . import attitude, free, mass, stability, units  # noqa: F401
from ._version import __version__  # noqa: F401
from .simulation import IntegrationError, simulate
from .spacecraft import (
    CMG,
    BodyTorque,
    CircularOrbit,
    FuelBall,
    GravityGradient,
    InertialTorque,
    Spacecraft,
    Wheel,
)
from .trajectory import Trajectory

__all__ = ["units", "attitude", "free", "mass", "stability", "Spacecraft", "Wheel", "CMG",
           "FuelBall", "BodyTorque", "InertialTorque",
           "GravityGradient", "CircularOrbit", "simulate", "Trajectory", "IntegrationError"]
