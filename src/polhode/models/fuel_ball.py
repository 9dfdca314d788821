"""Viscous fuel-ball damper: a full spherical tank of viscous fuel (Rahn & Barba 1991; slide 30).

The fuel is a sphere of inertia ``J`` (kg m^2) about the tank centre, coupled to the body by a
viscous torque ``-Delta sigma`` (``Delta`` in N m s), ``sigma`` its rate relative to the body
(rad/s, B components, three states)::

    J (w' + sigma') + J w x sigma = -Delta sigma                  (Rahn & Barba 1991, eq. 2)

Its contributions: momentum ``J sigma``; kinetic energy ``J w . sigma + J |sigma|^2 / 2``; the
reaction ``+Delta sigma`` on the body's side of ``A w' = b`` and ``J Id`` taken out of the
effective mass matrix (eliminating ``sigma'``); dissipated power ``Delta |sigma|^2`` (W).
Parameters (one block): ``INERTIA`` J, ``VISCOSITY`` Delta.

The same class is also a device of the model interface (:mod:`polhode.models.interface`): given
as ``Spacecraft(damper=...)`` it is the built-in damper (one per spacecraft, its parameters
variable across a batch), given in ``Spacecraft(devices=[...])`` its :meth:`FuelBall.forces` and
:meth:`FuelBall.rates` state the same equations through the interface (any number of tanks):
``h = J sigma``, ``E`` as above, ``A_d = J Id``, ``b_d = -(w x J sigma) - g`` with ``(dh/dt)_B
= J sigma' = -J w' + g``, ``g = -Delta sigma - J w x sigma``, so ``b_d = Delta sigma``.
``tests/test_ring_damper.py`` checks the two paths against each other.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate as V
from .._jit import kernel
from ..core.layout import block
from .interface import Model
from .time_scales import TimeScales

INERTIA, VISCOSITY, SIZE = block(inertia=1, viscosity=1)


@dataclass(frozen=True)
class FuelBall(Model):
    """Viscous fuel-ball damper: a full spherical tank of viscous fuel (Rahn & Barba 1991;
    slide 30).

    Parameters
    ----------
    inertia : float
        Fuel inertia ``J`` (kg m^2), > 0 and smaller than the smallest principal moment.
    viscosity : float
        Viscous coupling coefficient ``Delta`` (N m s), > 0.
    rate : (3,) array_like
        Initial fuel rate relative to the body ``sigma`` (rad/s, B components).
    """

    inertia: float
    viscosity: float
    rate: ArrayLike = (0.0, 0.0, 0.0)

    states = ("sigma_1", "sigma_2", "sigma_3")
    parameter_size = SIZE
    file_table = "fuel_balls"
    file_fields = {"inertia": "number", "viscosity": "number", "rate": "vector"}

    def __post_init__(self):
        object.__setattr__(self, "inertia",
                           V.scalar(self.inertia, "fuel_ball.inertia", positive=True))
        object.__setattr__(self, "viscosity",
                           V.scalar(self.viscosity, "fuel_ball.viscosity", positive=True))
        object.__setattr__(self, "rate", V.vector3(self.rate, "fuel_ball.rate"))

    def check_on(self, inertia):
        """Raise unless ``J`` is below the vehicle's smallest principal moment (``inertia``,
        3x3 kg m^2)."""
        imin = float(np.linalg.eigvalsh(inertia)[0])
        if not self.inertia < imin:
            raise ValueError(f"fuel_ball.inertia: J = {self.inertia:g} kg m^2 must be "
                             f"smaller than the smallest principal moment {imin:g} kg m^2")

    def mass_matrix_term(self, inertia=None):
        """``J Id`` (kg m^2), what the fuel takes out of the effective mass matrix; ``inertia``
        (N,) gives it for N runs with those values of J, (N, 3, 3)."""
        J = self.inertia if inertia is None else np.asarray(inertia, dtype=float)[:, None, None]
        return J * np.eye(3)

    def time_scales(self, omega, hub_inertia, rate=None, inertia=None,
                    viscosity=None) -> TimeScales:
        """Its time scales (:mod:`polhode.models.time_scales`): the rate ``|sigma| + Delta / J``
        (rad/s and 1/s) and the decay of the fuel's relative rate, ``-Delta / J (1 + J / I_min)``
        (1/s: the relative rate decays at ``Delta / J``, faster by ``1 + J / I_min`` with the hub
        turning back; Rahn & Barba 1991). ``rate`` (N, 3), ``inertia`` and ``viscosity`` (N,)
        give them for N runs; ``hub_inertia`` is the vehicle's (3x3 kg m^2), ``omega`` unused
        (the fuel ball's time scales do not depend on the body rate)."""
        J = self.inertia if inertia is None else np.asarray(inertia, dtype=float)
        D = self.viscosity if viscosity is None else np.asarray(viscosity, dtype=float)
        sigma = self.rate if rate is None else np.asarray(rate, dtype=float)
        imin = float(np.linalg.eigvalsh(hub_inertia)[0])
        decay = np.atleast_1d(D / J * (1.0 + J / imin))
        return TimeScales(np.linalg.norm(sigma, axis=-1) + D / J, tuple(-decay))

    def rotated(self, R):
        """The same damper in other body axes, ``v' = R v``."""
        return replace(self, rate=R @ self.rate)

    def parameter_values(self) -> np.ndarray:
        return np.array([self.inertia, self.viscosity])

    def initial_state(self) -> np.ndarray:
        return np.array(self.rate, dtype=float)

    @staticmethod
    def forces(t, x, p, w, out):
        J = p[INERTIA]
        h1, h2, h3 = J * x[0], J * x[1], J * x[2]
        out[0], out[1], out[2] = h1, h2, h3
        out[3] = (J * (w[0] * x[0] + w[1] * x[1] + w[2] * x[2])
                  + 0.5 * J * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]))
        out[4], out[5], out[6] = J, J, J
        out[7], out[8], out[9] = 0.0, 0.0, 0.0
        D = p[VISCOSITY]
        out[10], out[11], out[12] = D * x[0], D * x[1], D * x[2]

    @staticmethod
    def rates(t, x, p, w, wd, dx, power):
        J, D = p[INERTIA], p[VISCOSITY]
        dx[0] = -D * x[0] / J - wd[0] - (w[1] * x[2] - w[2] * x[1])
        dx[1] = -D * x[1] / J - wd[1] - (w[2] * x[0] - w[0] * x[2])
        dx[2] = -D * x[2] / J - wd[2] - (w[0] * x[1] - w[1] * x[0])
        power[0] = 0.0
        power[1] = 0.0
        power[2] = D * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2])

    def momentum_energy(self, omega, rate):
        """Its share of ``H_B`` (n, 3; N m s) and of ``T`` (n,; J) at sampled body rates
        ``omega`` (n, 3) and fuel rates ``rate`` (n, 3): ``J sigma`` and ``J w . sigma +
        J |sigma|^2 / 2``, what :func:`add_momentum_energy` adds in the kernels."""
        J = self.inertia
        return (J * rate, J * np.einsum("ni,ni->n", omega, rate)
                + 0.5 * J * np.einsum("ni,ni->n", rate, rate))


def pack(fuel_ball, fpar, o):
    """Write the block at ``o`` (zeros without a fuel ball)."""
    if fuel_ball is not None:
        fpar[o + INERTIA] = fuel_ball.inertia
        fpar[o + VISCOSITY] = fuel_ball.viscosity


@kernel(inline="always")
def add_momentum_energy(y, s, fpar, o, w1, w2, w3, h1, h2, h3, T):
    """``H += J sigma`` and ``T += J w . sigma + J |sigma|^2 / 2`` for ``sigma = y[s:s+3]``."""
    J = fpar[o + INERTIA]
    sg1, sg2, sg3 = y[s], y[s + 1], y[s + 2]
    h1 += J * sg1
    h2 += J * sg2
    h3 += J * sg3
    T += J * (w1 * sg1 + w2 * sg2 + w3 * sg3) + 0.5 * J * (sg1 * sg1 + sg2 * sg2 + sg3 * sg3)
    return h1, h2, h3, T


@kernel(inline="always")
def add_reaction(y, s, fpar, o, b1, b2, b3):
    """The body's side of ``A w' = b``: ``b += Delta sigma`` (N m)."""
    D = fpar[o + VISCOSITY]
    return b1 + D * y[s], b2 + D * y[s + 1], b3 + D * y[s + 2]


@kernel(inline="always")
def rates(y, s, fpar, o, w1, w2, w3, wd1, wd2, wd3, dy, p_diss):
    """``dy[s:s+3] = sigma' = -Delta sigma / J - w' - w x sigma`` (rad/s^2) given the body's
    ``w'``; returns ``p_diss + Delta |sigma|^2`` (W)."""
    J = fpar[o + INERTIA]
    D = fpar[o + VISCOSITY]
    sg1, sg2, sg3 = y[s], y[s + 1], y[s + 2]
    dy[s] = -D * sg1 / J - wd1 - (w2 * sg3 - w3 * sg2)
    dy[s + 1] = -D * sg2 / J - wd2 - (w3 * sg1 - w1 * sg3)
    dy[s + 2] = -D * sg3 / J - wd3 - (w1 * sg2 - w2 * sg1)
    return p_diss + D * (sg1 * sg1 + sg2 * sg2 + sg3 * sg3)
