"""Constant transverse torque on an axisymmetric spinner: gyroscopic stiffness (slides 40-46).

An axisymmetric body (``I1 = I2 = I``, axial moment ``I3``) spins at ``n`` about its symmetry
axis 3 and feels a constant torque ``M1`` along body axis 1 (a misaligned thruster during a
spin-stabilised burn). With ``lam = (I - I3) n / I`` and ``mu = M1 / I`` Euler's equations
become ``w1' - lam w2 = mu``, ``w2' + lam w1 = 0``, ``w3 = n``; from rest in the transverse
rates

``w1 = (mu/lam) sin(lam t)``,  ``w2 = (mu/lam) (cos(lam t) - 1)``.

With the "123" Euler angles of body B relative to inertial N (``C_BN = R3(th3) R2(th2) R1(th1)``,
all zero at ``t = 0``), small ``th1, th2`` and ``th3 = n t``, the kinematics integrate to an
epicycloid (slide 46, re-derived; the slide's final form holds with these signs)::

    th1 = -A_p (1 - cos(w_p t)) + A_n (1 - cos(w_n t))
    th2 =  A_p sin(w_p t)       - A_n sin(w_n t)

    A_p = mu / (lam (n - lam)) = M1 I / ((I - I3) n^2 I3),   w_p = n - lam = I3 n / I,
    A_n = mu / (lam n)         = M1 / ((I - I3) n^2),         w_n = n.

The spin axis ``b3`` then points along ``(th2, -th1, 1)`` in N: it stays within
``2 (|A_p| + |A_n|)`` of its initial direction, the smaller the faster the spin
("gyroscopic stiffness"). The names "precession" (``A_p, w_p``) and "nutation" (``A_n, w_n``)
are the lecture's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _validate
from ..units import to_rpm
from . import _common as C


def gyroscopic_amplitudes(transverse_inertia: float, axial_inertia: float, rate: float,
                          torque: float) -> tuple[float, float]:
    """Epicycloid amplitudes in the closed form of slide 46, rad.

    ``A_p = M1 I / ((I - I3) n^2 I3)`` and ``A_n = M1 / ((I - I3) n^2)`` (``I`` transverse and
    ``I3`` axial moment in kg m^2, ``n`` rad/s, ``M1`` N m). Equal to ``mu / (lam (n - lam))`` and
    ``mu / (lam n)`` of :func:`constant_torque` (``n - lam = I3 n / I``).

    >>> gyroscopic_amplitudes(10.0, 20.0, 2.0, 0.4)
    (-0.005, -0.01)
    """
    i = _validate.scalar(transverse_inertia, "transverse_inertia", positive=True)
    i3 = _validate.scalar(axial_inertia, "axial_inertia", positive=True)
    n = _validate.scalar(rate, "rate")
    m1 = _validate.scalar(torque, "torque")
    if i == i3 or n == 0.0:
        raise ValueError("transverse_inertia, axial_inertia, rate: the amplitudes need "
                         "I != I3 and n != 0 (otherwise there is no gyroscopic stiffness)")
    a_n = m1 / ((i - i3) * n * n)
    return a_n * i / i3, a_n


@dataclass(frozen=True, repr=False)
class ConstantTorqueResult(C.Report):
    """Closed-form response of an axisymmetric spinner to a constant transverse torque.

    All quantities in SI units.

    Attributes
    ----------
    transverse_inertia, axial_inertia : float
        ``I = I1 = I2`` and ``I3``, kg m^2.
    rate : float
        Spin ``n`` about axis 3, rad/s.
    torque : float
        ``M1``: the transverse torque magnitude along the rotated axis 1' (N m), signed for a
        scalar input.
    torque_phase : float
        ``phi``, rad: the torque points along ``cos(phi) b1 + sin(phi) b2``; the lecture's
        solution (torque on axis 1) is turned by ``+phi`` about axis 3 in both ``(w1, w2)``
        and ``(th1, th2)``.
    lam, mu : float
        ``(I - I3) n / I`` (rad/s) and ``M1 / I`` (rad/s^2).
    precession_amplitude, precession_frequency : float
        ``A_p = mu / (lam (n - lam))`` rad, ``w_p = n - lam`` rad/s.
    nutation_amplitude, nutation_frequency : float
        ``A_n = mu / (lam n)`` rad, ``w_n = n`` rad/s.
    tilt_bound : float
        ``2 (|A_p| + |A_n|)``, rad: bound on the spin axis' angle from its initial direction.
        The small-angle solution needs it well below 1.
    mean_tilt : tuple of 2 float
        Centre of the epicycloid in ``(th1, th2)``: ``(A_n - A_p, 0) = (-M1 / (I3 n^2), 0)``
        turned by ``phi``, rad.

    ``to_dict()`` keys: ``transverse_inertia``, ``axial_inertia``, ``rate``, ``rate_rpm``,
    ``torque``, ``torque_phase``, ``lam``, ``mu``, ``precession_amplitude``,
    ``precession_frequency``, ``nutation_amplitude``, ``nutation_frequency``, ``tilt_bound``,
    ``mean_tilt``.
    """

    transverse_inertia: float
    axial_inertia: float
    rate: float
    torque: float
    torque_phase: float
    lam: float
    mu: float
    precession_amplitude: float
    precession_frequency: float
    nutation_amplitude: float
    nutation_frequency: float

    @property
    def tilt_bound(self) -> float:
        """``2 (|A_p| + |A_n|)``, rad."""
        return 2.0 * (abs(self.precession_amplitude) + abs(self.nutation_amplitude))

    @property
    def mean_tilt(self) -> tuple[float, float]:
        """Centre of the epicycloid ``(th1, th2)``, rad."""
        r = self.nutation_amplitude - self.precession_amplitude
        return (r * math.cos(self.torque_phase), r * math.sin(self.torque_phase))

    def _rotate(self, x, y):
        c, s = math.cos(self.torque_phase), math.sin(self.torque_phase)
        return c * x - s * y, s * x + c * y

    def omega(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Body rates ``w_BN_B`` (rad/s), shape ``t.shape + (3,)``, at times ``t`` (s).

        ``(mu/lam) [sin(lam t), cos(lam t) - 1]`` turned by ``phi``, and ``w3 = n`` (slide 44).
        Exact for the linear Euler equations of an axisymmetric body with ``w3 = n``.
        """
        t = _validate.finite_array(t, "t")
        a = self.mu / self.lam
        w1, w2 = self._rotate(a * np.sin(self.lam * t), a * (np.cos(self.lam * t) - 1.0))  # type: ignore[operator]
        return np.stack([w1, w2, np.full(t.shape, self.rate)], axis=-1)  # type: ignore[union-attr]

    def angles(self, t: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """"123" Euler angles ``(th1, th2, th3)`` (rad), shape ``t.shape + (3,)``, at ``t`` (s).

        The epicycloid of slide 46 (small ``th1, th2``; ``th3 = n t``), turned by ``phi``.
        """
        t = _validate.finite_array(t, "t")
        ap, wp = self.precession_amplitude, self.precession_frequency
        an, wn = self.nutation_amplitude, self.nutation_frequency
        th1 = -ap * (1.0 - np.cos(wp * t)) + an * (1.0 - np.cos(wn * t))  # type: ignore[operator]
        th2 = ap * np.sin(wp * t) - an * np.sin(wn * t)  # type: ignore[operator]
        th1, th2 = self._rotate(th1, th2)
        return np.stack([th1, th2, self.rate * t], axis=-1)  # type: ignore[operator, list-item]

    def _title(self):
        return (f"ConstantTorque: I = {self.transverse_inertia:g}, I3 = {self.axial_inertia:g} "
                f"kg m^2, n = {self.rate:g} rad/s ({to_rpm(self.rate):g} rpm), "
                f"M = {self.torque:g} N m at phase {self.torque_phase:g} rad")

    def _rows(self):
        return [
            ("lambda, mu", f"{self.lam:.6g} rad/s, {self.mu:.6g} rad/s^2"),
            ("precession A_p, w_p",
             f"{self.precession_amplitude:.6g} rad, {self.precession_frequency:.6g} rad/s"),
            ("nutation A_n, w_n",
             f"{self.nutation_amplitude:.6g} rad, {self.nutation_frequency:.6g} rad/s"),
            ("tilt bound", f"{self.tilt_bound:.6g} rad"),
        ]

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (keys listed in the class docstring)."""
        return {
            "transverse_inertia": self.transverse_inertia,
            "axial_inertia": self.axial_inertia,
            "rate": self.rate,
            "rate_rpm": float(to_rpm(self.rate)),
            "torque": self.torque,
            "torque_phase": self.torque_phase,
            "lam": self.lam,
            "mu": self.mu,
            "precession_amplitude": self.precession_amplitude,
            "precession_frequency": self.precession_frequency,
            "nutation_amplitude": self.nutation_amplitude,
            "nutation_frequency": self.nutation_frequency,
            "tilt_bound": self.tilt_bound,
            "mean_tilt": [float(x) for x in self.mean_tilt],
        }


def _torque(value):
    """(magnitude or signed scalar M1, phase phi) from a scalar or a transverse 3-vector."""
    a = _validate.finite_array(value, "torque")
    if a.shape == ():
        return float(a), 0.0
    if a.shape != (3,):
        raise ValueError(f"torque: expected a scalar M1 or a 3-vector (N m), got shape {a.shape}")
    transverse = math.hypot(a[0], a[1])
    if abs(a[2]) > 1e-12 * max(transverse, 1e-300):
        raise ValueError(
            f"torque: the closed form needs a transverse torque (M3 = 0), got M3 = {a[2]:g} N m; "
            "an axial torque changes the spin rate; integrate numerically (polhode.simulate)")
    return transverse, math.atan2(a[1], a[0]) if transverse > 0 else 0.0


def constant_torque(inertia: npt.ArrayLike, rate: float,
                    torque: npt.ArrayLike) -> ConstantTorqueResult:
    """Response of an axisymmetric spinner to a constant transverse body torque (slides 40-46).

    Parameters
    ----------
    inertia : array_like, shape (3,) or (3, 3)
        Principal moments ``(I, I, I3)`` (or a diagonal tensor), kg m^2: the body must be
        axisymmetric about axis 3 (``I1 = I2`` to ``polhode._validate.INERTIA_RTOL``).
    rate : float
        Spin rate ``n`` about axis 3, rad/s, nonzero.
    torque : float or array_like, shape (3,)
        ``M1`` along body axis 1 (N m), or a body-frame vector ``(M1, M2, 0)``: a transverse
        torque of magnitude ``|M|`` at phase ``phi = atan2(M2, M1)`` from axis 1, handled by
        turning the lecture's solution by ``phi`` about axis 3 (exact for the rates, first order
        for the angles). A nonzero ``M3`` is refused.

    Returns
    -------
    ConstantTorqueResult
        Amplitudes and frequencies; ``omega(t)`` and ``angles(t)`` evaluate the solution
        (transverse rates and angles zero at ``t = 0``).

    Examples
    --------
    >>> r = constant_torque([10, 10, 20], rate=2.0, torque=0.4)
    >>> r.lam, r.precession_frequency, r.nutation_frequency
    (-2.0, 4.0, 2.0)
    >>> r.precession_amplitude, r.nutation_amplitude
    (-0.005, -0.01)
    """
    moments = C.principal_moments(inertia)
    i1, i2, i3 = (float(x) for x in moments)
    if abs(i1 - i2) > _validate.INERTIA_RTOL * max(i1, i2, i3):
        raise ValueError(
            f"inertia: the constant-torque closed form needs an axisymmetric body with I1 = I2 "
            f"(spin about the symmetry axis 3), got {moments.tolist()} kg m^2; relabel the axes "
            "if the symmetry axis is another one, or integrate Euler's equations numerically "
            "(polhode.simulate) for a non-axisymmetric body")
    i = 0.5 * (i1 + i2)
    n = _validate.scalar(rate, "rate")
    if n == 0.0:
        raise ValueError("rate: must be nonzero; a body that does not spin has no gyroscopic "
                         "stiffness and a constant torque simply spins it up (w1 = M1 t / I)")
    if C.snapped_difference(i, i3, max(i, i3)) == 0.0:
        raise ValueError(
            f"inertia: I = I3 = {i:g} kg m^2 (spherical): lam = 0, no gyroscopic coupling; the "
            "torque accelerates w1 = M1 t / I without bound and the epicycloid does not exist")
    m1, phi = _torque(torque)
    lam = (i - i3) * n / i
    mu = m1 / i
    return ConstantTorqueResult(
        transverse_inertia=i, axial_inertia=i3, rate=n, torque=m1, torque_phase=phi,
        lam=lam, mu=mu, precession_amplitude=mu / (lam * (n - lam)),
        precession_frequency=n - lam, nutation_amplitude=mu / (lam * n), nutation_frequency=n)
