"""Numerical linearisation of any model polhode simulates, by complex-step differentiation.

The full nonlinear right-hand side (:func:`polhode.models.equations.rhs`, the one the integrators
use) is differentiated about an equilibrium or a *relative* equilibrium: a motion in which the body
rates and the device states are constant and the attitude follows the reference rotation
``q_ref(t) = q ⊗ exp(omega t / 2)`` (a steady spin; the body at rest in the orbit frame of the
gravity gradient, omega = [0, -n, 0]). The linearised state is

    x = [phi (3), omega_BN_B (3), wheel speeds, gimbal angles, sigma (3)]

with ``phi`` the small rotation of B away from the reference attitude in body axes
(``q = q_ref ⊗ [1, phi / 2]`` to first order) and ``phi' = 2 vec(q_ref* ⊗ q' - ½ omega_ref ⊗ dq)``.
Work accumulators do not feed back and are left out.

Complex step (Squire & Trapp 1998, SIAM Review 40; Martins, Sturdza & Alonso 2003, ACM TOMS 29):
``df/dx_k = Im f(x + i h e_k) / h`` with ``h = 1e-30`` has no subtractive cancellation, so the
Jacobian is exact to machine precision (no step-size trade-off as with finite differences).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate as V
from .. import planning
from ..models.equations import rhs
from ..spacecraft import Spacecraft
from ._common import Report, fmt, json_complex, json_matrix, linear_verdict, rate_state_names

#: complex step
H_STEP = 1e-30


def _qmul(p, q):
    """Hamilton product, scalar first, for complex arrays."""
    p0, pv = p[0], p[1:]
    q0, qv = q[0], q[1:]
    return np.concatenate([[p0 * q0 - pv @ qv], p0 * qv + q0 * pv + np.cross(pv, qv)])


@dataclass(frozen=True, repr=False)
class Linearization(Report):
    """Jacobian of the full model at a (relative) equilibrium, and its eigenvalues.

    ``jacobian`` (m, m) in the state order of ``state_names``; ``eigenvalues`` (m,) complex (1/s);
    ``residual``: the largest |x'| at the point (0 at an exact equilibrium, 1/s or rad/s^2);
    ``max_real``: the largest real part of the eigenvalues (1/s); ``verdict``: "unstable" if some
    eigenvalue has a positive real part beyond ``tol``, "asymptotically stable" if all have a
    negative one, else "marginally stable" (the linear test is then inconclusive for the nonlinear
    system: conserved quantities give zero eigenvalues).
    """

    jacobian: np.ndarray
    eigenvalues: np.ndarray
    state_names: tuple
    residual: float
    max_real: float
    tol: float
    verdict: str
    notes: tuple = field(default=())

    def _title(self):
        return f"Linearisation ({len(self.state_names)} states): {self.verdict}"

    def _rows(self):
        ev = ", ".join(f"{z.real:+.4g}{z.imag:+.4g}j" for z in self.eigenvalues)
        return [("eigenvalues [1/s]", ev), ("max real part", fmt(self.max_real, "1/s")),
                ("equilibrium residual", fmt(self.residual))]

    def oscillation_frequencies(self):
        """Distinct positive imaginary parts of the eigenvalues (rad/s), ascending."""
        im = np.sort(np.abs(self.eigenvalues.imag))
        im = im[im > self.tol]
        out: list[float] = []
        for w in im:
            if not out or abs(w - out[-1]) > 1e-9 * max(w, 1.0):
                out.append(float(w))
        return out

    def to_dict(self):
        return {"state_names": list(self.state_names),
                "eigenvalues": [json_complex(z) for z in self.eigenvalues],
                "jacobian": json_matrix(self.jacobian), "residual": float(self.residual),
                "max_real": float(self.max_real), "verdict": self.verdict,
                "notes": list(self.notes)}


def linearize(spacecraft: Spacecraft | ArrayLike, omega: ArrayLike,
              q: ArrayLike = (1.0, 0.0, 0.0, 0.0), t: float = 0.0, *,
              wheel_speed: ArrayLike | None = None, gimbal_angle: ArrayLike | None = None,
              damper_rate: ArrayLike | None = None, tol: float | None = None,
              check_equilibrium: bool = True) -> Linearization:
    """Linearise ``spacecraft``'s full nonlinear dynamics about a (relative) equilibrium.

    Parameters
    ----------
    spacecraft : Spacecraft or array_like
        Any model polhode simulates (wheels, CMGs, fuel ball, torques, gravity gradient).
    omega : (3,) array_like
        Body rate omega_BN_B at the equilibrium (rad/s).
    q : (4,) array_like
        Attitude q_NB at time ``t`` (for the gravity gradient: relative to N = A(0)).
    t : float
        Time of the equilibrium point (s); matters only for time-dependent torques.
    wheel_speed, gimbal_angle, damper_rate : array_like, optional
        Device states at the point (default: the spacecraft's initial values).
    tol : float, optional
        Threshold on real parts for the verdict (1/s); default ``1e-9 * max(1, |eigenvalues|)``.
    check_equilibrium : bool
        Raise ``ValueError`` if the point is not an equilibrium (residual above ``1e-9`` of the
        state derivative scale).

    Returns
    -------
    Linearization

    Examples
    --------
    Spin about the intermediate axis of diag(10, 30, 20) at 1 rad/s (slide 26): growth rate
    n sqrt((I3-I1)(I2-I3)/(I1 I2)) = 0.5774 1/s.

    >>> lin = linearize([10.0, 30.0, 20.0], [0.0, 0.0, 1.0])
    >>> lin.verdict, round(lin.max_real, 4)
    ('unstable', 0.5774)
    """
    sc = spacecraft if isinstance(spacecraft, Spacecraft) else Spacecraft(spacecraft)
    for i, dev in enumerate(sc.devices):
        if getattr(dev, "periodic", False):
            raise ValueError(f"spacecraft.devices[{i}]: {type(dev).__name__} goes round with its "
                             "rotor: the equations are periodic in time and have no equilibrium "
                             "to linearise about; simulate, or use energy_sink_time_constant")
    if sc.orbit is not None and sc.orbit.eccentricity > 0.0:
        raise ValueError("spacecraft.torques: the gravity gradient on an elliptic orbit makes the "
                         "equations periodic in time, with no equilibrium to linearise about; "
                         "use polhode.stability.elliptic_pitch or simulate")
    omega = V.vector3(omega, "omega")
    q = V.quaternion(q, "q")
    t = V.scalar(t, "t")
    y0 = sc.initial_state(q, omega)
    lay = sc.layout
    for name, value, block in (("wheel_speed", wheel_speed, lay.wheel_speed),
                               ("gimbal_angle", gimbal_angle, lay.gimbal_angle),
                               ("damper_rate", damper_rate, lay.fuel_rate)):
        if value is not None:
            n = block.stop - block.start
            if n == 0:
                raise ValueError(f"{name}: this spacecraft has no such device")
            y0[block] = V.finite_array(value, name, (n,))
    n_core = lay.work.start          # states up to the accumulators
    model = planning.pack(sc)
    names = ["phi1", "phi2", "phi3"] + rate_state_names(sc)
    m = len(names)
    # complex step (exact to round-off) through the compiled right-hand side; the devices of the
    # model interface are compiled for real arguments only, so a model with devices is
    # differentiated by 4th-order central differences instead (relative error ~1e-10)
    dtype = float if sc.devices else complex
    q_ref = y0[lay.q].astype(dtype)
    q_ref_conj = q_ref * np.array([1, -1, -1, -1])
    w_ref = np.concatenate([[0.0], omega]).astype(dtype)

    def f(x):
        y = np.zeros(y0.shape[0], dtype=dtype)
        dq = np.concatenate([[1.0], 0.5 * x[0:3]]).astype(dtype)
        y[lay.q] = _qmul(q_ref, dq)
        y[lay.omega.start:n_core] = x[3:]
        dy = np.empty_like(y)
        rhs(t, y, *model, dy)
        dq_dot = _qmul(q_ref_conj, dy[lay.q]) - 0.5 * _qmul(w_ref, dq)
        return np.concatenate([2.0 * dq_dot[1:], dy[lay.omega.start:n_core]])

    x0 = np.concatenate([np.zeros(3), y0[lay.omega.start:n_core]]).astype(dtype)
    f0 = f(x0).real
    J = np.empty((m, m))
    for k in range(m):
        if sc.devices:
            h = 1e-3 * max(abs(float(x0[k])), 1e-3)
            d = [f(x0 + c * h * np.eye(m)[k]) for c in (2.0, 1.0, -1.0, -2.0)]
            J[:, k] = (8.0 * (d[1] - d[2]) - (d[0] - d[3])) / (12.0 * h)
        else:
            xk = x0.copy()
            xk[k] += 1j * H_STEP
            J[:, k] = f(xk).imag / H_STEP
    scale = max(float(np.max(np.abs(J))) * max(1.0, float(np.max(np.abs(x0.real)))), 1e-300)
    residual = float(np.max(np.abs(f0)))
    if check_equilibrium and residual > 1e-9 * scale:
        raise ValueError(f"omega: the point is not an equilibrium of this model (largest state "
                         f"derivative {residual:.3g}, entry {names[int(np.argmax(np.abs(f0)))]}); "
                         "give a steady spin about a principal axis or an orbit-frame equilibrium")
    ev = np.linalg.eigvals(J)
    if tol is None:
        tol = 1e-9 * max(1.0, float(np.max(np.abs(ev))))
    max_real = float(np.max(ev.real))
    verdict = linear_verdict(ev.real, tol)
    notes = []
    if verdict == "marginally stable":
        notes.append("eigenvalues on the imaginary axis: the linear test is inconclusive; "
                     "conserved quantities (|H|, rotation about H) give zero eigenvalues")
    return Linearization(J, ev, tuple(names), residual, max_real, float(tol), verdict, tuple(notes))
