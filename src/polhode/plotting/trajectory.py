"""Time histories of a :class:`polhode.Trajectory`: rates, Euler angles, invariants."""
from __future__ import annotations

import numpy as np

from .style import AXIS_COLORS, figure, stamp


def _params(traj):
    I = traj.spacecraft.inertia
    diag = np.allclose(I, np.diag(np.diag(I)))
    inertia = ("diag(" + ", ".join(f"{x:g}" for x in np.diag(I)) + ")") if diag else "full tensor"
    return {"I": inertia + " kg m²", "method": traj.info.get("method", "?")}


def rates(traj):
    """Body rates omega_1, omega_2, omega_3 (rad/s) against time."""
    fig, ax = figure()
    for i in range(3):
        ax.plot(traj.t, traj.omega[:, i], color=AXIS_COLORS[i], label=rf"$\omega_{i + 1}$")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\omega_{BN}$ in body axes [rad/s]")
    ax.set_title("Body angular rates")
    ax.legend(loc="upper right")
    return stamp(fig, _params(traj))


def euler_angles(traj, seq="321", relative_to="inertial"):
    """Euler angles of sequence ``seq`` (deg) against time, unwrapped."""
    ang = np.degrees(np.unwrap(traj.euler(seq, relative_to), axis=0))
    fig, ax = figure()
    for i in range(3):
        ax.plot(traj.t, ang[:, i], color=AXIS_COLORS[i], label=f"angle {i + 1} (axis {seq[i]})")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("angle [deg]")
    frame = "orbit frame" if relative_to == "orbit" else "inertial frame"
    ax.set_title(f"Euler angles, sequence {seq}, relative to the {frame}")
    ax.legend(loc="best")
    return stamp(fig, _params(traj))


def invariants(traj):
    """Relative change of |H| and of the energy balance against time (log scale)."""
    T = traj.energy()
    bal = T - T[0] - traj.motor_work() - traj.external_work() + traj.dissipated()
    H = np.linalg.norm(traj.angular_momentum("inertial"), axis=1)
    fig, ax = figure()
    tiny = np.finfo(float).eps
    ax.semilogy(traj.t, np.abs(H / H[0] - 1) + tiny if H[0] else np.abs(H) + tiny,
                label=r"$|\,|H|/|H_0| - 1\,|$")
    ax.semilogy(traj.t, np.abs(bal) / (abs(T[0]) or 1.0) + tiny,
                label=r"$|T - T_0 - W_{motor} - W_{ext} + E_{diss}| / T_0$")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("relative error [-]")
    ax.set_title("Invariants (angular momentum, energy balance)")
    ax.legend(loc="best")
    return stamp(fig, _params(traj))
