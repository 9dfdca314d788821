"""Viscous ring nutation damper: a ring full of viscous fluid about a body-fixed axis (Alfriend,
"Partially filled viscous ring nutation damper", J. Spacecraft Rockets 11(7), 1974, in its full
ring limit; Hughes, *Spacecraft Attitude Dynamics*, 2nd ed., 2004, ch. 7).

The fluid slug turns in the ring, about the ring's axis ``n`` (unit, B components), at the rate
``sigma`` (rad/s) relative to the body; the ring's wall drags it with the viscous torque ``-c
sigma`` (``c`` in N m s). With ``J`` the fluid's moment about the ring axis (kg m^2; ``m R^2``
for a thin ring of fluid of mass m and radius R), and the fluid's inertia, held still, part of
the hub's (as a wheel's axial moment is), the fluid's axial equation is::

    J (n . w' + sigma') = -c sigma

so the device's momentum is ``h = J sigma n`` (N m s), its energy ``E = J sigma (n . w) + J
sigma^2 / 2`` (J; the rest of the fluid's kinetic energy is the hub's), ``(dh/dt)_B = -J n n^T
w' - c sigma n``: the interface's ``A_d = J n n^T``, ``b_d = -(w x h) + c sigma n``; dissipated
power ``c sigma^2`` (W). This is the physics of a free wheel with viscous friction (slides 33-34),
against which ``tests/test_ring_damper.py`` checks it, with any number of rings per spacecraft.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as V
from .interface import Model, block, check_scalars

AXIS, INERTIA, DAMPING, SIZE = block(axis=3, inertia=1, damping=1)


@dataclass(frozen=True)
class RingDamper(Model):
    """A viscous ring nutation damper (module docstring for the equations).

    States: ``sigma`` (rad/s), the fluid's rate about the ring axis relative to the body.

    Parameters
    ----------
    axis : (3,) array_like
        The ring's axis ``n``, B components (normalised).
    inertia : float
        The fluid's moment about the ring axis ``J``, kg m^2, > 0 (included in the hub's
        inertia, as a wheel's axial moment is).
    damping : float
        Viscous coefficient ``c`` between the fluid and the ring, N m s, > 0.
    rate0 : float
        Initial fluid rate relative to the body, rad/s.
    """

    axis: tuple
    inertia: float
    damping: float
    rate0: float = 0.0

    states = ("sigma",)
    parameter_size = SIZE
    file_table = "ring_dampers"
    file_fields = {"axis": "vector", "inertia": "number", "damping": "number", "rate0": "rate"}

    def __post_init__(self):
        object.__setattr__(self, "axis", tuple(
            float(v) for v in V.axis(self.axis, "ring_damper.axis")))
        check_scalars(self, "ring_damper", inertia="positive", damping="positive",
                      rate0="finite")

    def check_on(self, inertia):
        """Raise unless ``J`` is below the hub's moment about the ring axis (``inertia``, 3x3
        kg m^2), of which the fluid is part."""
        n = np.asarray(self.axis)
        i_n = float(n @ np.asarray(inertia, dtype=float) @ n)
        if not self.inertia < i_n:
            raise ValueError(f"ring_damper.inertia: J = {self.inertia:g} kg m^2 must be smaller "
                             f"than the vehicle's moment about the ring axis, {i_n:g} kg m^2")

    def parameter_values(self) -> np.ndarray:
        return np.concatenate([self.axis, [self.inertia, self.damping]])

    def initial_state(self) -> np.ndarray:
        return np.array([self.rate0])

    def rotated(self, R) -> RingDamper:
        return RingDamper(tuple(np.asarray(R, dtype=float) @ np.asarray(self.axis)),
                          self.inertia, self.damping, self.rate0)

    @staticmethod
    def forces(t, x, p, w, out):
        n1, n2, n3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        J, c, s = p[INERTIA], p[DAMPING], x[0]
        h1, h2, h3 = J * s * n1, J * s * n2, J * s * n3
        out[0], out[1], out[2] = h1, h2, h3
        out[3] = J * s * (n1 * w[0] + n2 * w[1] + n3 * w[2]) + 0.5 * J * s * s
        out[4], out[5], out[6] = J * n1 * n1, J * n2 * n2, J * n3 * n3
        out[7], out[8], out[9] = J * n1 * n2, J * n1 * n3, J * n2 * n3
        out[10] = -(w[1] * h3 - w[2] * h2) + c * s * n1
        out[11] = -(w[2] * h1 - w[0] * h3) + c * s * n2
        out[12] = -(w[0] * h2 - w[1] * h1) + c * s * n3

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        n1, n2, n3 = p[AXIS], p[AXIS + 1], p[AXIS + 2]
        J, c, s = p[INERTIA], p[DAMPING], x[0]
        dx[0] = -c * s / J - (n1 * wd[0] + n2 * wd[1] + n3 * wd[2])
        power[0] = 0.0
        power[1] = 0.0
        power[2] = c * s * s
