"""Figures of torque-free motion (slides 14-25, :mod:`polhode.free`), each a function returning
a matplotlib Figure.

All figures use :func:`polhode.plotting.style.figure` (object-oriented, any backend) and the
Okabe-Ito palette; axis labels carry symbols and units.
"""
from __future__ import annotations

import math

import numpy as np

from ..core import free as K
from ..free.axisymmetric_body import AxisymmetricMotion, axisymmetric
from ..free.elliptic import exact
from ..free.polhodes import polhode, polhode_family
from .style import AXIS_COLORS, PALETTE, figure, stamp

__all__ = ["polhodes_figure", "ellipsoids_figure", "cones_figure", "rates_figure"]


def _ellipsoid_mesh(semi_axes, C_BP, n=40):
    """``(x, y, z)`` meshes (n, n) of the ellipsoid with principal semi-axes in B."""
    u = np.linspace(0.0, 2.0 * math.pi, n)
    v = np.linspace(0.0, math.pi, n)
    P = np.stack([semi_axes[0] * np.outer(np.cos(u), np.sin(v)),
                  semi_axes[1] * np.outer(np.sin(u), np.sin(v)),
                  semi_axes[2] * np.outer(np.ones_like(u), np.cos(v))], axis=-1)
    B = P @ C_BP.T
    return B[..., 0], B[..., 1], B[..., 2]


def _label_rate_axes(ax, radius):
    for setter in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        setter(-radius, radius)
    ax.set_xlabel(r"$\omega_1$ [rad/s]")
    ax.set_ylabel(r"$\omega_2$ [rad/s]")
    ax.set_zlabel(r"$\omega_3$ [rad/s]")
    try:
        ax.set_box_aspect((1, 1, 1))
    except (AttributeError, TypeError):  # pragma: no cover - old matplotlib
        pass


def polhodes_figure(inertia, H=1.0, *, n_curves=4, n_points=200):
    """Polhodes on the momentum ellipsoid for fixed ``H`` with the separatrices (slide 25).

    Polhodes about the major axis in blue, about the minor axis in orange, separatrices in
    vermillion, permanent rotations as dots. Rates in rad/s, body axes.

    >>> fig = polhodes_figure([1.0, 2.0, 3.0], n_curves=2, n_points=60)
    >>> len(fig.axes[0].lines)    # 8 polhodes + 2 separatrices + the points
    11
    """
    fam = polhode_family(inertia, H, n_curves=n_curves, n_points=n_points)
    fig, ax = figure(projection="3d", size=(6.4, 5.6))
    ax.plot_surface(*_ellipsoid_mesh(fam.momentum_semi_axes, fam.C_BP), color=PALETTE[2],
                    alpha=0.12, linewidth=0, shade=False)
    colors = {"major": PALETTE[5], "minor": PALETTE[1]}
    seen = set()
    for cv, axis in zip(fam.curves, fam.axes, strict=True):
        label = f"circulates about the {axis} axis" if axis not in seen else None
        seen.add(axis)
        ax.plot(cv[:, 0], cv[:, 1], cv[:, 2], color=colors[axis], lw=1.2, label=label)
    for k, sep in enumerate(fam.separatrices):
        ax.plot(sep[:, 0], sep[:, 1], sep[:, 2], color=PALETTE[6], lw=2.0,
                label="separatrices ($I^* = I_{mid}$)" if k == 0 else None)
    ax.plot(fam.points[:, 0], fam.points[:, 1], fam.points[:, 2], "o", color=PALETTE[0],
            ms=4, label="permanent rotations")
    _label_rate_axes(ax, 1.05 * float(np.max(fam.momentum_semi_axes)))
    ax.set_title(f"Polhodes on the momentum ellipsoid, H = {fam.H:g} N m s")
    ax.legend(loc="upper left", fontsize=8)
    stamp(fig, {"I": ", ".join(f"{x:g}" for x in fam.moments) + " kg m^2"})
    return fig


def ellipsoids_figure(inertia, omega0, *, n_points=300):
    """The energy and momentum ellipsoids of one motion and their intersection (slides 20-21).

    >>> fig = ellipsoids_figure([1.0, 2.0, 3.0], [0.2, 0.1, 1.0])
    >>> [ln.get_label() for ln in fig.axes[0].lines]
    ['polhode', '$\\\\omega_0$']
    """
    p = polhode(inertia, omega0)
    fig, ax = figure(projection="3d", size=(6.4, 5.6))
    ax.plot_surface(*_ellipsoid_mesh(p.energy_semi_axes, p.C_BP), color=PALETTE[1],
                    alpha=0.15, linewidth=0, shade=False)
    ax.plot_surface(*_ellipsoid_mesh(p.momentum_semi_axes, p.C_BP), color=PALETTE[2],
                    alpha=0.15, linewidth=0, shade=False)
    pts = p.points(n_points)
    if pts.shape[0] > 1:
        pts = np.vstack([pts, pts[:1]])
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=PALETTE[6], lw=2.2, label="polhode")
    w0 = p.omega0
    ax.plot([w0[0]], [w0[1]], [w0[2]], "o", color=PALETTE[0], ms=5, label=r"$\omega_0$")
    _label_rate_axes(ax, 1.05 * float(np.max(np.maximum(p.energy_semi_axes,
                                                         p.momentum_semi_axes))))
    ax.set_title("Energy (orange) and momentum (blue) ellipsoids")
    ax.legend(loc="upper left", fontsize=8)
    stamp(fig, {"I*": f"{p.I_star:.4g} kg m^2", "motion": f"{p.kind} ({p.axis})"})
    return fig


def _cone(ax, axis, half_angle, length, color, label):
    """Draw a cone with apex at the origin, unit ``axis``, ``half_angle`` (rad)."""
    axis = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    s = np.linspace(0.0, length, 2)
    a = np.linspace(0.0, 2.0 * math.pi, 48)
    S, A = np.meshgrid(s, a)
    r = S * math.tan(half_angle) if half_angle < 0.5 * math.pi - 1e-9 else S
    pts = (S[..., None] * axis + r[..., None] * (np.cos(A)[..., None] * e1
                                                  + np.sin(A)[..., None] * e2))
    ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], color=color, alpha=0.3,
                    linewidth=0, shade=False, label=label)


def _cones_panel(ax, motion, title):
    ang = motion.angles(0.0)
    q_LP = K.quat_313(ang[0], ang[1], ang[2])
    w_P = motion.C_BP.T @ motion.omega(0.0)
    C_LP = _dcm(q_LP)
    w_L = C_LP @ w_P
    e3_L = C_LP[:, 2]
    length = 1.0
    _cone(ax, e3_L, motion.body_cone_half_angle, length, PALETTE[1], "body cone")
    _cone(ax, np.array([0.0, 0.0, 1.0]), motion.space_cone_half_angle, length, PALETTE[2],
          "space cone")
    for vec, color, label in ((np.array([0.0, 0.0, 1.0]), PALETTE[0], "H"),
                              (e3_L, PALETTE[1], "symmetry axis"),
                              (w_L / np.linalg.norm(w_L), PALETTE[6], r"$\omega$")):
        # omega runs along the line of contact of the cones: draw it to their rim
        v = (length * vec / max(math.cos(motion.space_cone_half_angle), 0.2)
             if label == r"$\omega$" else 1.25 * length * vec)
        ax.plot([0.0, v[0]], [0.0, v[1]], [0.0, v[2]], color=color, lw=2.0, label=label)
    ax.set_title(title)
    ax.set_xlabel("$L_1$")
    ax.set_ylabel("$L_2$")
    ax.set_zlabel("$L_3$ (along H)")
    try:
        ax.set_box_aspect((1, 1, 1))
    except (AttributeError, TypeError):  # pragma: no cover
        pass
    lim = 1.1 * length
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_zlim(0.0, 1.3 * length)


def _dcm(q):
    q0, q1, q2, q3 = q
    return np.array([
        [1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
        [2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)]])


def cones_figure(prolate=None, oblate=None):
    """Body and space cones of a prolate and an oblate body (slides 16-17), in the frame L.

    ``prolate`` / ``oblate``: :class:`~polhode.free.AxisymmetricMotion` objects (defaults:
    ``I = (2, 2, 1)`` and ``(1, 1, 2)`` kg m^2 with ``w0 = (0.4, 0, 1)`` rad/s). The body cone
    (half-angle gamma, about the symmetry axis) rolls on the space cone (half-angle
    ``|theta - gamma|``, about H) along the instantaneous axis ``omega``: outside it for a
    prolate body (prograde), around it for an oblate body (retrograde).

    >>> fig = cones_figure()
    >>> print(" / ".join(ax.get_title() for ax in fig.axes))
    Prolate: prograde precession / Oblate: retrograde precession
    """
    prolate = prolate if prolate is not None else axisymmetric([2.0, 2.0, 1.0], [0.4, 0.0, 1.0])
    oblate = oblate if oblate is not None else axisymmetric([1.0, 1.0, 2.0], [0.4, 0.0, 1.0])
    for name, m in (("prolate", prolate), ("oblate", oblate)):
        if not isinstance(m, AxisymmetricMotion):
            raise ValueError(f"{name}: expected an AxisymmetricMotion "
                             f"(polhode.free.axisymmetric(...)), got {type(m).__name__}")
    fig, axes = figure(1, 2, projection="3d", size=(10.0, 5.0))
    _cones_panel(axes[0], prolate, f"{prolate.body.capitalize()}: {prolate.kind} precession")
    _cones_panel(axes[1], oblate, f"{oblate.body.capitalize()}: {oblate.kind} precession")
    axes[0].legend(loc="upper left", fontsize=8)
    deg = 180.0 / math.pi
    stamp(fig, {"prolate (gamma, theta)": f"({prolate.gamma * deg:.1f}, "
                                          f"{prolate.theta * deg:.1f}) deg",
                "oblate (gamma, theta)":
                    f"({oblate.gamma * deg:.1f}, {oblate.theta * deg:.1f}) deg"})
    return fig


def _integrate(I_B, omega0, t):
    """Euler's equations ``I w' = -w x I w`` by DOP853 (rtol 1e-12), rates at ``t``."""
    from scipy.integrate import solve_ivp

    I_inv = np.linalg.inv(I_B)

    def rhs(_, w):
        return I_inv @ (-np.cross(w, I_B @ w))

    scale = max(float(np.linalg.norm(omega0)), 1e-300)
    sol = solve_ivp(rhs, (t[0], t[-1]), omega0, method="DOP853", t_eval=t, rtol=1e-12,
                    atol=1e-14 * scale)
    return sol.y.T


def rates_figure(inertia, omega0, t_final, *, n=400, trajectory=None):
    """Body rates ``w(t)``: the closed form against a numerical integration (slides 19, 23).

    Top: the three rates of :func:`polhode.free.exact` (lines) and of the integration (dots);
    bottom: ``|w_exact - w_numerical|`` (rad/s, log scale). The integration is
    ``trajectory`` (anything with ``.t`` and ``.omega``, e.g. from :func:`polhode.simulate`) or,
    by default, scipy's DOP853 at rtol 1e-12 on Euler's equations.

    >>> fig = rates_figure([1.0, 2.0, 3.0], [0.2, 0.1, 1.0], 20.0, n=50)
    >>> len(fig.axes[0].lines), fig.axes[1].get_yscale()
    (6, 'log')
    """
    sol = exact(inertia, omega0)
    if trajectory is None:
        t_final = float(t_final)
        if not (math.isfinite(t_final) and t_final > 0):
            raise ValueError(f"t_final: must be a finite time > 0 s, got {t_final!r}")
        t = np.linspace(0.0, t_final, n)
        w_num = _integrate(sol.inertia, sol.omega0, t)
    else:
        t = np.asarray(trajectory.t, dtype=float)
        w_num = np.asarray(trajectory.omega, dtype=float)
    w = sol.omega(t)
    fig, (ax, ax_err) = figure(2, 1, size=(6.4, 5.6))
    stride = max(1, len(t) // 60)
    for i in range(3):
        ax.plot(t, w[:, i], color=AXIS_COLORS[i], label=rf"$\omega_{i + 1}$ exact")
        ax.plot(t[::stride], w_num[::stride, i], "o", ms=3, color=AXIS_COLORS[i],
                mfc="none", label="numerical" if i == 0 else None)
    ax.set_ylabel(r"$\omega$ [rad/s]")
    ax.legend(loc="upper right", fontsize=8, ncol=2)
    ax.set_title("Body rates: closed form (lines) vs integration (dots)")
    err = np.linalg.norm(w - w_num, axis=1)
    ax_err.semilogy(t, np.maximum(err, 1e-300), color=PALETTE[0])
    ax_err.set_xlabel("t [s]")
    ax_err.set_ylabel(r"$|\omega_{exact} - \omega_{num}|$ [rad/s]")
    ax_err.set_yscale("log")
    stamp(fig, {"motion": f"{sol.kind} ({sol.axis} axis)" if sol.axis else sol.kind,
                "period": f"{sol.period:.4g} s", "m": f"{sol.m:.4g}"})
    return fig
