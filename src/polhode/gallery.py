"""The registry of polhode's figures: name -> function returning a matplotlib Figure, each from a
real computation with the lecture's parameters by default.

``polhode figure NAME -o FILE`` draws one; ``polhode figure --list`` lists them. Each entry says
which slides it illustrates.
"""
from __future__ import annotations

import os

from .units import rpm

I_LECTURE = (10.0, 30.0, 20.0)        # slide 37: kg m^2
N_LECTURE = rpm(60)                   # rad/s


def _polhodes():
    from .plotting.free import polhodes_figure
    return polhodes_figure(I_LECTURE, H=1.0)


def _ellipsoids():
    from .plotting.free import ellipsoids_figure
    return ellipsoids_figure(I_LECTURE, [0.3 * N_LECTURE, 0.2 * N_LECTURE, N_LECTURE])


def _cones():
    from .plotting.free import cones_figure
    return cones_figure()


def _free_rates():
    from .plotting.free import rates_figure
    return rates_figure(I_LECTURE, [0.01 * N_LECTURE, 0.01 * N_LECTURE, N_LECTURE], 60.0)


def _dissipation_spiral():
    """Slides 27-31: under the fuel ball the momentum direction in body axes spirals from the minor
    axis to the major axis (the closed polhodes become one spiral)."""
    import numpy as np

    from .plotting.style import AXIS_COLORS, PALETTE, figure, stamp
    from .simulation import simulate
    from .spacecraft import FuelBall, Spacecraft

    J, D = 2.0, 2.0
    sc = Spacecraft(I_LECTURE, damper=FuelBall(J, D))
    w0 = [N_LECTURE, 0.02 * N_LECTURE, 0.02 * N_LECTURE]
    tr = simulate(sc, w0, 1500.0, rtol=1e-10, sample_dt=0.02)
    h = tr.angular_momentum("body")
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    fig, ax = figure(projection="3d", size=(6.0, 5.4))
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, np.pi, 20))
    ax.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v), color="#bbbbbb",
                      lw=0.3)
    ax.plot(h[:, 0], h[:, 1], h[:, 2], color=PALETTE[7], lw=0.6, label="H direction (body axes)")
    for i, role in enumerate(("minor", "major", "intermediate")):
        e = np.eye(3)[i]
        ax.plot(*np.stack([-1.2 * e, 1.2 * e]).T, color=AXIS_COLORS[i], lw=1.5,
                label=f"axis {i + 1} ({role})")
    ax.set_xlabel(r"$H_1/|H|$")
    ax.set_ylabel(r"$H_2/|H|$")
    ax.set_zlabel(r"$H_3/|H|$")
    ax.set_title("Energy dissipation: the polhode spirals to the major axis")
    ax.legend(loc="upper left", fontsize=8)
    return stamp(fig, {"I": "diag(10, 30, 20) kg m²", "fuel ball": f"J = {J:g} kg m², "
                       f"Δ = {D:g} N m s", "ω0": "60 rpm about axis 1"})


def _dual_spin_bands():
    from .report.figures import rotor_bands
    from .stability import dual_spin
    res = dual_spin(I_LECTURE, 3, N_LECTURE, 2.0)
    return rotor_bands(res, [("+400 rpm", rpm(400)), ("-450 rpm", rpm(-450)),
                             ("-700 rpm", rpm(-700))])


def _gravity_gradient_chart():
    from .report.figures import k_plane
    from .stability import gravity_gradient_orientations
    ors = gravity_gradient_orientations([300.0, 400.0, 200.0], orbit_radius=7.0e6)
    pts = [(o.label, o.result.k1, o.result.k3) for o in ors.entries]
    best = ors.best
    return k_plane(pts, best=(best.label, best.result.k1, best.result.k3))


def _libration():
    import numpy as np

    from .assessment.simulations import gravity_gradient_run
    from .constants import MU_EARTH, R_EARTH
    from .report.figures import libration
    from .spacecraft import CircularOrbit
    orbit = {"radius": 7.0e6, "mu": MU_EARTH, "planet_radius": R_EARTH}
    period = CircularOrbit(7.0e6).period
    runs = [("I = diag(300, 400, 200): Lagrange region, librates",
             gravity_gradient_run((300.0, 400.0, 200.0), orbit, np.eye(3), 10 * period)),
            ("I = diag(400, 300, 200): unstable, departs",
             gravity_gradient_run((400.0, 300.0, 200.0), orbit, np.eye(3), 10 * period))]
    return libration(runs, period, {"orbit": "R = 7000 km", "start": "2° off in each angle"})


def _epicycloid():
    from .assessment.simulations import constant_torque_run
    from .report.figures import epicycloid
    from .stability import constant_torque
    res = constant_torque([10.0, 10.0, 15.0], 5.0, 1e-2)
    return epicycloid(constant_torque_run(res, 6.0), res)


def _basin():
    """Slides 31-32: the fractal basin of the final spin sense under the fuel ball, with a zoom
    (a 96 x 96 grid here; ``polhode map basin --resolution 512`` for the full picture)."""
    from .maps import basin_map
    from .plotting.maps import plot_basin
    return plot_basin(basin_map(resolution=96, progress=False))


def _pitch_chart():
    """Beyond slide 56: the pitch libration's stability on an elliptic orbit, the (e, K) chart
    (polhode.stability.elliptic_pitch; a 120 x 120 grid)."""
    import numpy as np

    from .plotting.maps import plot_pitch_chart
    from .stability.elliptic_pitch import pitch_chart
    return plot_pitch_chart(pitch_chart(np.linspace(0.0, 0.9, 120), np.linspace(-1.0, 1.0, 120)))


def _momentum_bias_chart():
    """Beyond slide 57: the k1-k3 stability region with a pitch wheel of bias h / (n I2) = -0.5
    (along the orbit normal; polhode.stability.momentum_bias)."""
    from .plotting.maps import plot_momentum_bias_chart
    return plot_momentum_bias_chart(-0.5)


def _thomson_chart():
    """Beyond slide 57: a spinning axisymmetric satellite with its axis on the orbit normal, the
    (J/I, s/n) chart (polhode.stability.spinning_satellite)."""
    from .plotting.maps import plot_spinning_satellite_chart
    return plot_spinning_satellite_chart()


def _elliptic_k_plane():
    """Beyond slide 58: Fig. 6.9 on an orbit of eccentricity 0.1, the Floquet verdicts about the
    periodic pitch libration (polhode.stability.roll_yaw_chart; an 81 x 81 grid)."""
    import numpy as np

    from .plotting.maps import plot_roll_yaw_chart
    from .stability import roll_yaw_chart
    k = np.linspace(-0.99, 0.99, 81)
    return plot_roll_yaw_chart(roll_yaw_chart(0.1, k, k))


#: name -> (slides, description, builder)
FIGURES = {
    "polhodes": ("19-24", "polhode curves on the momentum ellipsoid for fixed |H|, separatrices",
                 _polhodes),
    "ellipsoids": ("18-20", "energy and momentum ellipsoids and their intersection", _ellipsoids),
    "cones": ("14-17", "body and space cones: prolate (prograde) and oblate (retrograde)", _cones),
    "free-rates": ("18-26", "body rates, exact solution against numerical integration "
                   "(intermediate-axis flip)", _free_rates),
    "dissipation-spiral": ("27-31", "the polhode spiralling to the major axis under the fuel ball",
                           _dissipation_spiral),
    "basin": ("31-32", "fractal basin of the final spin sense about the major axis, with a zoom",
              _basin),
    "dual-spin-bands": ("31-38", "stable rotor speeds of Examples I and II, rigid and energy sink",
                        _dual_spin_bands),
    "epicycloid": ("40-46", "spin-axis epicycloid under a constant torque, closed form over "
                   "simulation", _epicycloid),
    "gravity-gradient-chart": ("57-59", "Fig. 6.9: the k1-k3 plane, Lagrange and DeBra-Delp "
                               "regions, a spacecraft's 24 orientations", _gravity_gradient_chart),
    "pitch-chart": ("56", "pitch libration on an elliptic orbit: the (e, K) stability chart of "
                    "the periodic solution (beyond the lecture)", _pitch_chart),
    "momentum-bias-chart": ("57", "the k1-k3 stability region with a pitch momentum wheel "
                            "(beyond the lecture)", _momentum_bias_chart),
    "thomson-chart": ("57", "a spinning axisymmetric satellite in gravity gradient: the "
                      "(J/I, s/n) stability chart (beyond the lecture)", _thomson_chart),
    "elliptic-k-plane": ("57-58", "Fig. 6.9 on an elliptic orbit (e = 0.1): pitch and roll-yaw "
                         "Floquet verdicts (beyond the lecture)", _elliptic_k_plane),
    "libration": ("55-59", "gravity-gradient libration time histories, stable and unstable",
                  _libration),
}


def write_all(directory, formats=("png", "svg"), names=None):
    """Write every registered figure (or ``names``) to ``directory`` in each of ``formats``."""
    os.makedirs(directory, exist_ok=True)
    written = []
    for name in names or FIGURES:
        fig = draw(name)
        for ext in formats:
            path = os.path.join(directory, f"{name}.{ext}")
            from .trajectory import atomic_write
            atomic_write(path, lambda p, e=ext, f=fig: f.savefig(p, dpi=120, format=e))
            written.append(path)
    return written


def draw(name):
    """The Figure registered as ``name``."""
    if name not in FIGURES:
        raise ValueError(f"figure: unknown name {name!r}; expected one of {sorted(FIGURES)}")
    return FIGURES[name][2]()


def write(name, path, dpi=120):
    """Draw ``name`` and save it to ``path`` (format from the extension: png, svg, pdf)."""
    from .trajectory import atomic_write

    fig = draw(name)
    ext = os.path.splitext(path)[1].lstrip(".") or "png"
    atomic_write(path, lambda p: fig.savefig(p, dpi=dpi, format=ext))
    return path
