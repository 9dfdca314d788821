"""The spacecraft: a rigid hub composed with momentum exchange devices, a damper and torques.

Each device and torque is a model of :mod:`polhode.models` (its class, checks, parameter slots
and compiled contributions in one module); the spacecraft composes them, checks what involves
several at once (a device against the vehicle's inertia, the effective mass matrix) and knows
nothing of kernels. :mod:`polhode.planning` packs it into the arrays that the one compiled
right-hand side (:func:`polhode.models.equations.rhs`) reads, so composing models costs no
Python call per integration step.

The body inertia is that of the *hub*: everything that moves with the body axes B (the structure,
wheels and CMGs, the fuel ball's tank and fuel, a ring damper's fluid), about the hub's own centre
of mass, in body axes (lecture slide 33: "la inercia del conjunto no cambia"). Without translating
devices the hub is the whole vehicle. With them (spring-mass dampers, pendulums, slosh masses,
hinged panels: parts whose centre of mass moves relative to B) their moving masses are not part
of it: their positions are given from the hub's centre of mass and their ``spacecraft_mass`` is
the hub's mass, the same number on each of them (:mod:`polhode.models.coupling`, where the
motion about the whole vehicle's moving centre of mass is derived).
"""
from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from . import _validate as V
from .constants import MU_EARTH, R_EARTH  # noqa: F401  (part of this module's API)
from .core import layout as L
from .mass.principal_axes import eigenframe
from .models import coupling
from .models.cmg import CMG
from .models.fuel_ball import FuelBall
from .models.gravity_gradient import CircularOrbit, GravityGradient, circular_mean_motion
from .models.interface import Model
from .models.kepler import KeplerOrbit
from .models.torques import BodyTorque, InertialTorque
from .models.wheel import Wheel, compile_torque

__all__ = ["Spacecraft", "Wheel", "CMG", "FuelBall", "BodyTorque", "InertialTorque",
           "CircularOrbit", "KeplerOrbit", "GravityGradient", "circular_mean_motion",
           "compile_torque"]

_TORQUES = (BodyTorque, InertialTorque, GravityGradient)


@dataclass(frozen=True)
class Spacecraft:
    """A spacecraft: rigid hub inertia plus wheels, CMGs, a fuel-ball damper and torques.

    Parameters
    ----------
    inertia : (3,) or (3, 3) array_like
        The hub's inertia about the hub's own centre of mass in body axes, kg m^2: three
        principal moments (body axes are then principal) or a full symmetric tensor (Euler's
        equations are then solved in full tensor form, ``I w' + w x (I w) = M``, slide 9). The
        hub is the whole vehicle but the moving parts of its translating devices (module
        docstring): wheels, CMGs, the fuel ball and ring dampers are part of it; a spring-mass
        damper's mass, a pendulum's bob, a slosh mass and a hinged panel are not (their
        positions are from the hub's centre of mass, their ``spacecraft_mass`` is the hub's
        mass, one number for all of them; :mod:`polhode.models.coupling`).
    wheels, cmgs : sequence of :class:`Wheel`, :class:`CMG`
    damper : :class:`FuelBall` or None
    torques : sequence of :class:`BodyTorque`, :class:`InertialTorque`, :class:`GravityGradient`
    name : str
        A label for reports.
    devices : sequence of :class:`polhode.models.interface.Model`
        Further devices defined with the model interface (each with its own states, after the
        fuel ball's in the state vector; :mod:`polhode.models.interface`). Two or more
        translating devices on a hub of finite mass are coupled exactly through the vehicle's
        moving centre of mass (:mod:`polhode.models.coupling`); their ``spacecraft_mass`` must
        agree (or be None on all: a hub much heavier than the devices).
    energy_budget : bool
        For a model that is not a bare rigid body, integrate the motor work, the external work
        and the dissipated energy alongside the state (three more states, :attr:`Trajectory.work
        <polhode.trajectory.Trajectory.work>`), so that ``T(t) - T(0) = W_motor + W_ext -
        E_diss`` can be checked. ``False`` leaves them out: the other states are the same (bit
        for bit with RK4), and RK4 is 10-45 % faster with a wheel or gravity gradient.

    Examples
    --------
    >>> sc = Spacecraft([10, 30, 20])
    >>> sc.inertia.diagonal().tolist()
    [10.0, 30.0, 20.0]
    """

    inertia: ArrayLike                  # stored as the validated (3, 3) ndarray
    wheels: Sequence[Wheel] = ()        # stored as a tuple
    cmgs: Sequence[CMG] = ()
    damper: FuelBall | None = None
    torques: Sequence[BodyTorque | InertialTorque | GravityGradient] = ()
    name: str = "spacecraft"
    energy_budget: bool = True
    devices: Sequence[Model] = ()       # stored as a tuple

    def __post_init__(self):
        object.__setattr__(self, "inertia", V.inertia_tensor(self.inertia, "inertia"))
        for attr, cls in (("wheels", Wheel), ("cmgs", CMG)):
            items = tuple(getattr(self, attr))
            for i, it in enumerate(items):
                if not isinstance(it, cls):
                    raise ValueError(f"{attr}[{i}]: expected a polhode.{cls.__name__}, got {it!r}")
            object.__setattr__(self, attr, items)
        torques = tuple(self.torques)
        for i, tq in enumerate(torques):
            if not isinstance(tq, _TORQUES):
                raise ValueError(f"torques[{i}]: expected BodyTorque, InertialTorque or "
                                 f"GravityGradient, got {tq!r}")
        devices = tuple(self.devices)
        for i, d in enumerate(devices):
            if not isinstance(d, Model):
                raise ValueError(f"devices[{i}]: expected a polhode.models.interface.Model, "
                                 f"got {d!r}")
            type(d).compiled()          # compiles once per class; a clear error if it cannot
            p = np.asarray(d.parameter_values(), dtype=float)
            if p.shape != (type(d).parameter_size,) or not np.all(np.isfinite(p)):
                raise ValueError(f"devices[{i}]: parameter_values() must give "
                                 f"{type(d).parameter_size} finite numbers, got {p!r}")
            x = np.asarray(d.initial_state(), dtype=float)
            if x.shape != (len(type(d).states),) or not np.all(np.isfinite(x)):
                raise ValueError(f"devices[{i}]: initial_state() must give "
                                 f"{len(type(d).states)} finite numbers, got {x!r}")
        object.__setattr__(self, "devices", devices)
        coupling.hub_mass(devices)      # one hub mass for every translating device
        for i, d in enumerate(devices):
            try:
                if hasattr(d, "check_on"):      # a device that is part of the hub's inertia
                    d.check_on(self.inertia)
                if hasattr(d, "check_wheels"):  # a device carried by a rotor
                    d.check_wheels(self.wheels)
            except ValueError as exc:
                raise ValueError(f"devices[{i}]: {exc}") from None
        if sum(isinstance(tq, GravityGradient) for tq in torques) > 1:
            raise ValueError("torques: at most one GravityGradient")
        object.__setattr__(self, "torques", torques)
        if self.damper is not None:
            if not isinstance(self.damper, FuelBall):
                raise ValueError(f"damper: expected a polhode.FuelBall, got {self.damper!r}")
            self.damper.check_on(self.inertia)
        for i, w in enumerate(self.wheels):
            w.check_on(self.inertia, i)
        A = self.effective_inertia()
        if not np.linalg.eigvalsh(A)[0] > 0:
            raise ValueError("wheels: the free wheels and fuel leave the hub with a non-positive "
                             "inertia (I - J Id - sum I_R e e^T is not positive definite)")
        for d in devices:
            m = d.evaluate(d.initial_state(), np.zeros(3))[4:10]      # A_d: xx yy zz xy xz yz
            A = A - np.array([[m[0], m[3], m[4]], [m[3], m[1], m[5]], [m[4], m[5], m[2]]])
        if devices and not np.linalg.eigvalsh(A)[0] > 0:
            raise ValueError("devices: at their initial states the devices leave the body's "
                             "effective inertia (A - sum A_d) not positive definite, so their "
                             "accelerations cannot be eliminated (a fluid or rotor moment larger "
                             "than the hub's)")
        if not isinstance(self.energy_budget, (bool, np.bool_)):
            raise ValueError(f"energy_budget: expected True or False, got {self.energy_budget!r}")
        if self.name is not None and not isinstance(self.name, str):
            raise ValueError(f"name: expected a string, got {self.name!r}")

    def __repr__(self):
        # (casts: the fields typed ArrayLike, as given, are stored as validated ndarrays)
        parts = [f"inertia={np.round(cast(np.ndarray, self.inertia), 6).tolist()}"]
        for attr in ("wheels", "cmgs", "torques"):
            if getattr(self, attr):
                parts.append(f"{len(getattr(self, attr))} {attr}")
        if self.damper is not None:
            parts.append(f"fuel ball J={self.damper.inertia:g}, Delta={self.damper.viscosity:g}")
        if self.devices:
            parts.append(", ".join(type(d).__name__ for d in self.devices))
        return f"Spacecraft({self.name!r}, " + ", ".join(parts) + ")"

    def _repr_markdown_(self):
        # (casts: the fields typed ArrayLike, as given, are stored as validated ndarrays)
        rows = [("name", html.escape(str(self.name))),
                ("inertia [kg m²]", np.round(cast(np.ndarray, self.inertia), 6).tolist())]
        rows += [(f"wheel {i + 1}", f"axis {np.round(cast(np.ndarray, w.axis), 4).tolist()}, "
                  f"I_R = {w.inertia:g} kg m², {w.law}, speed {w.speed:g} rad/s")
                 for i, w in enumerate(self.wheels)]
        rows += [(f"CMG {i + 1}", f"h = {c.momentum:g} N m s, "
                  f"gimbal {np.round(cast(np.ndarray, c.gimbal_axis), 4)}")
                 for i, c in enumerate(self.cmgs)]
        if self.damper is not None:
            rows.append(("fuel ball", f"J = {self.damper.inertia:g} kg m², "
                                      f"Δ = {self.damper.viscosity:g} N m s"))
        rows += [("torque", type(t).__name__) for t in self.torques]
        rows += [("device", html.escape(repr(d))) for d in self.devices]
        return ("**Spacecraft**\n\n| | |\n|---|---|\n"
                + "\n".join(f"| {k} | {v} |" for k, v in rows) + "\n")

    # ----- derived -------------------------------------------------------------------------
    @property
    def is_rigid(self) -> bool:
        """True for a torque-free rigid body (no wheels, CMGs, damper, devices or torques)."""
        return not (self.wheels or self.cmgs or self.damper or self.torques or self.devices)

    @property
    def orbit(self) -> CircularOrbit | KeplerOrbit | None:
        """The orbit of the gravity-gradient torque, or None."""
        for tq in self.torques:
            if isinstance(tq, GravityGradient):
                return tq.orbit
        return None

    @property
    def locked_inertia(self) -> np.ndarray:
        """The whole vehicle's inertia (kg m^2, B components) with every device of the model
        interface held at its initial state, as if welded to the body: ``inertia`` plus each
        device's ``d h_d / d w`` (its momentum is linear in the body rate; its
        :meth:`~polhode.models.interface.Model.locked_inertia`), e.g. a hinged panel's ``J_p +
        J``; a device on a rotor averaged over a turn of it; with several translating devices,
        the coupling's share ``sum_ij dM_ij [rho_i x] [rho_j x]^T`` (the inertia about the
        vehicle's centre of mass; :func:`polhode.models.coupling.locked_inertia`). What the spin
        criteria analyse for a spacecraft with devices (the wheels, CMGs and fuel ball are part
        of ``inertia`` already). Without devices, a copy of ``inertia``."""
        J = np.array(self.inertia, dtype=float)
        for dev in self.devices:
            J += dev.locked_inertia()
        J += coupling.locked_inertia(self.devices)
        return 0.5 * (J + J.T)

    def effective_inertia(self, inertia: ArrayLike | None = None,
                          damper_inertia: ArrayLike | None = None) -> np.ndarray:
        """``A = I - J Id - sum_{torque-law wheels} I_R e e^T`` (kg m^2), the matrix that
        multiplies ``w'`` once wheel and fuel accelerations are eliminated (slides 30, 34).

        ``inertia`` (N, 3, 3) and ``damper_inertia`` (N,) give ``A`` for N runs of the same
        devices with those values instead of this spacecraft's (:mod:`polhode.batch`)."""
        if inertia is None and damper_inertia is None:
            return self._mass_matrix(self.inertia, ())
        runs = (np.asarray(self.inertia) if inertia is None
                else V.finite_array(inertia, "inertia", (None, 3, 3)))
        J = None
        if damper_inertia is not None:
            if self.damper is None:
                raise ValueError("damper_inertia: this spacecraft has no fuel ball")
            J = V.finite_array(damper_inertia, "damper_inertia", (None,))
            if inertia is not None and len(J) != len(runs):
                raise ValueError(f"damper_inertia: {len(J)} runs, but inertia has {len(runs)}")
        return self._mass_matrix(runs, (), J)

    def _mass_matrix(self, inertia, absolute, damper_inertia=None):
        """:meth:`effective_inertia` from ``inertia`` (kg m^2), leaving out the wheels whose
        indices are in ``absolute`` (carried by their absolute rate, their axial inertia
        already taken out of ``inertia``)."""
        A = np.array(inertia, dtype=float)
        if self.damper is not None:
            A -= self.damper.mass_matrix_term(damper_inertia)
        for i, w in enumerate(self.wheels):
            if i not in absolute:
                A -= w.mass_matrix_term()
        return A

    def with_torques(self, torques: Sequence) -> Spacecraft:
        """A copy with ``torques`` appended."""
        from dataclasses import replace
        return replace(self, torques=tuple(self.torques) + tuple(torques))

    @property
    def accumulates(self) -> bool:
        """True when the state carries the work and dissipation accumulators (``energy_budget``
        and not a bare rigid body)."""
        return bool(self.energy_budget) and not self.is_rigid

    @property
    def layout(self) -> L.StateLayout:
        """Where each block of the state vector lies (:class:`polhode.core.layout.StateLayout`)."""
        return L.StateLayout(len(self.wheels), len(self.cmgs), self.damper is not None,
                             self.accumulates, sum(len(type(d).states) for d in self.devices))

    def state_size(self) -> int:
        return self.layout.size

    def in_principal_axes(self) -> tuple[Spacecraft, np.ndarray | None]:
        """The same spacecraft described in its principal axes P: ``(spacecraft_P, C_BP)``.

        ``C_BP`` (3x3, right-handed, columns the principal axes in B components, moments
        ascending) maps P components to B components, ``v_B = C_BP v_P``. In P the inertia is
        exactly ``diag(I1, I2, I3)``; wheel and CMG axes, body-fixed torques and the fuel rate are
        rotated (``v_P = C_BP^T v_B``); inertially fixed torques and the orbit are unchanged. The
        equations of motion are covariant under the constant rotation, so both descriptions
        have the same motion (Hughes, *Spacecraft Attitude Dynamics*, 2.3). Returns
        ``(self, None)`` when the inertia is already diagonal.
        """
        inertia = np.asarray(self.inertia)
        off = inertia - np.diag(inertia.diagonal())
        if not np.any(off):
            return self, None
        moments, C = eigenframe(self.inertia)
        return self._rotated(C, np.diag(moments)), C

    def _rotated(self, C, inertia):
        """This spacecraft in the body axes P with ``v_B = C v_P``, given its inertia there (the
        caller's exact form of ``C^T I C``)."""
        from dataclasses import replace

        R = C.T
        return replace(self, inertia=inertia, wheels=tuple(w.rotated(R) for w in self.wheels),
                       cmgs=tuple(c.rotated(R) for c in self.cmgs),
                       damper=None if self.damper is None else self.damper.rotated(R),
                       torques=tuple(tq.rotated(R) for tq in self.torques),
                       devices=tuple(d.rotated(R) for d in self.devices))

    def free_wheels(self) -> list[int]:
        """Indices of the free wheels (no motor torque, no friction): their axial momentum
        ``I_R (e . w + Omega)`` is constant (slide 34 with u = 0)."""
        return [i for i, w in enumerate(self.wheels) if w.is_free]

    def initial_state(self, q0: ArrayLike, omega0: ArrayLike) -> np.ndarray:
        """The state vector at t = 0 (see :mod:`polhode.core.layout`)."""
        lay = self.layout
        y = np.zeros(lay.size)
        y[lay.q] = q0
        y[lay.omega] = omega0
        y[lay.wheel_speed] = [w.speed for w in self.wheels]
        y[lay.gimbal_angle] = [c.angle for c in self.cmgs]
        if self.damper is not None:
            y[lay.fuel_rate] = self.damper.rate
        if self.devices:
            y[lay.device_states] = np.concatenate([d.initial_state() for d in self.devices])
        return y
