"""Single-gimbal control moment gyros with the rotor at constant speed.

CMG c: gimbal axis ``g_c`` and spin axis at zero gimbal angle ``s0_c`` (unit, perpendicular, B
components), rotor momentum ``h_c`` (N m s), gimbal angle ``delta_c`` (rad, one state) turning
at the commanded rate (a constant or a table, rad/s)::

    s_c(delta) = s0_c cos delta + (g_c x s0_c) sin delta,     delta_c' = rate_c(t)

Its momentum adds ``h_c s_c`` to ``H_B``; its reaction on the body's side of ``A w' = b`` is
``-h_c delta_c' (g_c x s_c)``; the gimbal motor's power ``h_c s_c . w'`` (W). Gimbal inertia
and the rotor's transverse inertia are neglected (the standard simplified model; Wie, *Space
Vehicle Dynamics and Control*, 2nd ed., 7.3). Parameters, per CMG (``C_SIZE`` floats): gimbal
axis, spin axis, momentum, constant rate; codes (``CI_SIZE`` integers): rate mode (0 constant,
1 table), table offset, table length.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate as V
from .._jit import kernel
from ..core.layout import block, structure_cmgs
from ..core.tables import interp
from .time_scales import TimeScales

C_GIMBAL, C_SPIN, C_MOMENTUM, C_RATE, C_SIZE = block(gimbal=3, spin=3, momentum=1, rate=1)
CI_MODE, CI_TABLE, CI_LENGTH, CI_SIZE = block(mode=1, table=1, length=1)


@dataclass(frozen=True)
class CMG:
    """A single-gimbal control moment gyro with its rotor at constant speed.

    The rotor momentum ``h = I_R Omega`` (N m s) lies along ``s(delta) = s0 cos delta +
    (g x s0) sin delta``; the gimbal turns at the commanded rate. Gimbal inertia and the rotor's
    transverse inertia are neglected (standard simplified CMG model; Wie, *Space Vehicle Dynamics
    and Control*, 2nd ed., 7.3).

    Parameters
    ----------
    gimbal_axis, spin_axis : (3,) array_like
        ``g`` and ``s0`` in body axes; they must be perpendicular.
    momentum : float
        Rotor angular momentum ``h`` (N m s), > 0.
    angle : float
        Initial gimbal angle ``delta`` (rad).
    rate : float or (n, 2) array_like
        Gimbal rate (rad/s): a constant, or a table of rows ``(t [s], rate [rad/s])``.
    """

    gimbal_axis: ArrayLike              # stored as unit (3,) ndarrays
    spin_axis: ArrayLike
    momentum: float
    angle: float = 0.0
    rate: ArrayLike = 0.0               # a constant or an (n, 2) table

    def __post_init__(self):
        g = V.axis(self.gimbal_axis, "cmg.gimbal_axis")
        s = V.axis(self.spin_axis, "cmg.spin_axis")
        if abs(float(g @ s)) > 1e-9:
            raise ValueError("cmg.spin_axis: must be perpendicular to cmg.gimbal_axis "
                             f"(their dot product is {float(g @ s):g})")
        object.__setattr__(self, "gimbal_axis", g)
        object.__setattr__(self, "spin_axis", s)
        object.__setattr__(self, "momentum", V.scalar(self.momentum, "cmg.momentum", positive=True))
        object.__setattr__(self, "angle", V.scalar(self.angle, "cmg.angle"))
        if np.ndim(self.rate) == 0:
            object.__setattr__(self, "rate", V.scalar(self.rate, "cmg.rate"))
        else:
            object.__setattr__(self, "rate",
                               V.time_table(self.rate, "cmg.rate", what="rate [rad/s]"))

    def time_scales(self, imin) -> TimeScales:
        """Its time scale (:mod:`polhode.models.time_scales`): the rate ``h / I_min`` (rad/s)
        that its rotor's momentum ``h`` (N m s) adds to the body's (``I_min`` the smallest
        principal moment, kg m^2; the gyroscopic rate of a rotor, slide 34)."""
        return TimeScales(self.momentum / imin)

    def rotated(self, R):
        """The same CMG in other body axes, ``v' = R v``."""
        return replace(self, gimbal_axis=R @ self.gimbal_axis, spin_axis=R @ self.spin_axis)

    def momentum_energy(self, omega, angle):
        """Its share of ``H_B`` (n, 3; N m s) and of ``T`` (n,; J) at sampled body rates
        ``omega`` (n, 3) and gimbal angles ``angle`` (n, 1): ``h s(delta)`` and ``h s . w``,
        what :func:`add_momentum_energy` adds in the kernels."""
        s0, g = np.asarray(self.spin_axis), np.asarray(self.gimbal_axis)
        s = s0 * np.cos(angle) + np.cross(g, s0) * np.sin(angle)
        return self.momentum * s, self.momentum * np.einsum("ni,ni->n", s, omega)


def pack(cmg, fpar, o, ipar, oi, add_table):
    """Write the CMG's block at ``fpar[o:]`` and its codes at ``ipar[oi:]``; a rate table goes
    through ``add_table(rows) -> (offset, length)``."""
    fpar[o + C_GIMBAL:o + C_GIMBAL + 3] = cmg.gimbal_axis
    fpar[o + C_SPIN:o + C_SPIN + 3] = cmg.spin_axis
    fpar[o + C_MOMENTUM] = cmg.momentum
    if np.ndim(cmg.rate) == 0:
        fpar[o + C_RATE] = cmg.rate
    else:
        ipar[oi + CI_MODE] = 1
        ipar[oi + CI_TABLE], ipar[oi + CI_LENGTH] = add_table(cmg.rate)


@kernel(inline="always")
def spin_axis(fpar, o, delta):
    """``s(delta) = s0 cos delta + (g x s0) sin delta`` of the CMG block at ``o``."""
    cd = np.cos(delta)
    sd = np.sin(delta)
    g1, g2, g3 = fpar[o + C_GIMBAL], fpar[o + C_GIMBAL + 1], fpar[o + C_GIMBAL + 2]
    s1, s2, s3 = fpar[o + C_SPIN], fpar[o + C_SPIN + 1], fpar[o + C_SPIN + 2]
    return (s1 * cd + (g2 * s3 - g3 * s2) * sd,
            s2 * cd + (g3 * s1 - g1 * s3) * sd,
            s3 * cd + (g1 * s2 - g2 * s1) * sd)


@kernel(inline="always")
def add_momentum_energy(y, fpar, structure, o, s, w1, w2, w3, h1, h2, h3, T):
    """``H += sum_c h_c s_c(delta_c)`` (N m s) and ``T += sum_c h_c s_c . w`` (J), blocks from
    ``fpar[o]``, angles from ``y[s]`` (the right-hand side drops T, which the compiler then
    removes)."""
    for c in range(structure_cmgs(structure)):
        oc = o + C_SIZE * c
        sc1, sc2, sc3 = spin_axis(fpar, oc, y[s + c])
        hc = fpar[oc + C_MOMENTUM]
        h1 += hc * sc1
        h2 += hc * sc2
        h3 += hc * sc3
        T += hc * (sc1 * w1 + sc2 * w2 + sc3 * w3)
    return h1, h2, h3, T


@kernel(inline="always")
def add_reaction(t, y, fpar, ipar, tab, structure, o, oi, s, dy, b1, b2, b3):
    """``dy[s+c] = delta_c'`` (rad/s) and the body's side of ``A w' = b``:
    ``b -= h_c delta_c' (g_c x s_c)`` (N m)."""
    for c in range(structure_cmgs(structure)):
        oc = o + C_SIZE * c
        rate = fpar[oc + C_RATE]
        if ipar[oi + CI_SIZE * c + CI_MODE] == 1:
            rate = interp(tab, ipar[oi + CI_SIZE * c + CI_TABLE],
                          ipar[oi + CI_SIZE * c + CI_LENGTH], t)
        dy[s + c] = rate
        cd = np.cos(y[s + c])
        sd = np.sin(y[s + c])
        g1, g2, g3 = fpar[oc + C_GIMBAL], fpar[oc + C_GIMBAL + 1], fpar[oc + C_GIMBAL + 2]
        s1, s2, s3 = fpar[oc + C_SPIN], fpar[oc + C_SPIN + 1], fpar[oc + C_SPIN + 2]
        # g x s = g x s0 cos - s0_perp sin  (g unit, g . s0 = 0)
        x1 = g2 * s3 - g3 * s2
        x2 = g3 * s1 - g1 * s3
        x3 = g1 * s2 - g2 * s1
        k = fpar[oc + C_MOMENTUM] * rate
        b1 -= k * (x1 * cd - s1 * sd)
        b2 -= k * (x2 * cd - s2 * sd)
        b3 -= k * (x3 * cd - s3 * sd)
    return b1, b2, b3


@kernel(inline="always")
def add_power(y, fpar, structure, o, s, wd1, wd2, wd3, p_motor):
    """``p_motor + sum_c h_c s_c . w'`` (W), the gimbal motors' power given the body's ``w'``."""
    for c in range(structure_cmgs(structure)):
        oc = o + C_SIZE * c
        sc1, sc2, sc3 = spin_axis(fpar, oc, y[s + c])
        p_motor += fpar[oc + C_MOMENTUM] * (sc1 * wd1 + sc2 * wd2 + sc3 * wd3)
    return p_motor
