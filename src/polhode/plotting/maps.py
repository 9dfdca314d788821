"""Figures of the stability and basin maps of :mod:`polhode.maps`, each drawn from a
:class:`~polhode.maps.MapResult` (``polhode map`` writes them beside the data)."""
from __future__ import annotations

import math

import numpy as np

from .style import AXIS_COLORS, PALETTE, figure, stamp

__all__ = ["plot_basin", "plot_gravity_gradient", "plot_dual_spin", "plot_pitch_chart",
           "plot_momentum_bias_chart", "plot_spinning_satellite_chart", "plot_roll_yaw_chart"]


def plot_basin(result):
    """Figure of a basin map: the two senses in two colours, the zoom beside the full window
    (its frame drawn on the full one). Returns the matplotlib Figure."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch, Rectangle
    from matplotlib.ticker import MaxNLocator

    p = result.params
    panels = [""] + (["zoom_"] if "zoom_sense" in result.data else [])
    fig, axes = figure(1, len(panels), size=(5.2 * len(panels) + 0.6, 5.6))
    fig.get_layout_engine().set(rect=(0, 0.1, 1, 0.88))
    axes = np.atleast_1d(axes)
    cmap = ListedColormap([AXIS_COLORS[0], "#DDDDDD", PALETTE[6]])
    for ax, prefix in zip(axes, panels, strict=True):
        xs = result.coords[f"{prefix}omega_major_rad_s"]
        ys = result.coords[f"{prefix}omega_intermediate_rad_s"]
        ax.pcolormesh(xs, ys, result.data[f"{prefix}sense"], cmap=cmap, vmin=-1.5, vmax=1.5,
                      shading="nearest", rasterized=True)
        ax.set_aspect("equal")
        ax.grid(False)
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.set_xlabel(rf"$\omega_{p['major_axis']}(0)$ [rad/s] (major axis)")
        ax.set_ylabel(rf"$\omega_{p['intermediate_axis']}(0)$ [rad/s] (intermediate)")
        ax.set_title("zoom" if prefix else
                     rf"final spin sense about axis {p['major_axis']}, "
                     rf"$\omega_{p['minor_axis']}(0)$ = {p['spin_rate']:g} rad/s")
    if len(panels) == 2:
        x0, x1, y0, y1 = p["zoom"]
        axes[0].add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.2,
                                    ec=PALETTE[0]))
    fig.legend(handles=[Patch(color=PALETTE[6], label="+ (H along +axis)"),
                        Patch(color=AXIS_COLORS[0], label="- (H along -axis)"),
                        Patch(color="#DDDDDD", label="not captured")],
               loc="lower center", bbox_to_anchor=(0.5, 0.035), ncol=3, fontsize=8,
               frameon=False)
    stamp(fig, {"I": "diag(" + ", ".join(f"{m:g}" for m in p["inertia"]) + ") kg m^2",
                "J": f"{p['damper_inertia']:g} kg m^2", "Delta": f"{p['damper_viscosity']:g} N m s",
                "grid": f"{p['resolution'][0]}x{p['resolution'][1]}", "dt": f"{p['dt']:g} s"})
    return fig


def plot_gravity_gradient(result):
    """Figure: analytic regions shaded, their boundary curves, simulated departures marked,
    and grid points where the linearisation disagrees with the analytic verdict circled."""
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from ..stability import k_plane_boundaries

    k1, k3 = result.coords["k1"], result.coords["k3"]
    d = result.data
    fig, ax = figure(size=(6.4, 5.6))
    fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
    colours = ("#F2F2F2", "#BFE6D9", "#C7E3F5")   # unstable, Lagrange, DeBra-Delp (light)
    ax.pcolormesh(k1, k3, d["region"], cmap=ListedColormap(colours), vmin=-0.5, vmax=2.5,
                  shading="nearest", rasterized=True)
    for x, y in k_plane_boundaries().values():
        ax.plot(x, y, color=PALETTE[0], lw=0.9, alpha=0.7)
    K1, K3 = np.meshgrid(k1, k3)
    dep = d["bounded"] == 0
    ax.plot(K1[dep], K3[dep], ".", color=PALETTE[6], ms=3.5)
    handles = [Patch(color=colours[1], label="Lagrange (analytic)"),
               Patch(color=colours[2], label="DeBra-Delp (analytic)"),
               Patch(color=colours[0], label="unstable (analytic)"),
               Line2D([], [], ls="", marker=".", color=PALETTE[6], label="simulation departed")]
    if "linear_stable" in d:
        disagree = (d["linear_stable"] == 1) != (d["region"] > 0)
        ax.plot(K1[disagree], K3[disagree], "o", mfc="none", mec=PALETTE[5], ms=6)
        handles.append(Line2D([], [], ls="", marker="o", mfc="none", mec=PALETTE[5],
                              label=f"linearisation disagrees ({int(disagree.sum())})"))
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$k_1 = (I_2 - I_3)/I_1$")
    ax.set_ylabel(r"$k_3 = (I_2 - I_1)/I_3$")
    ax.set_title("gravity-gradient stability (slides 55-59)")
    ax.legend(handles=handles, loc="lower right", fontsize=8, framealpha=0.9)
    p = result.params
    stamp(fig, {"orbit": f"{p['orbit_radius'] / 1e3:.0f} km", "sim": f"{p['orbits']:g} orbits",
                "amplitude": f"{math.degrees(p['amplitude']):g} deg",
                "departed": f"> {math.degrees(p['departure']):g} deg",
                "grid": f"{p['resolution'][0]}x{p['resolution'][1]}"})
    return fig


def plot_dual_spin(result):
    """Figure: rigid-stable and energy-sink-stable regions shaded, simulated verdicts as
    markers (filled: decayed, i.e. stable; open: grown)."""
    from matplotlib.artist import Artist
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    w, n = result.coords["rotor_speed_rpm"], result.coords["spin_rate_rpm"]
    d = result.data
    fig, ax = figure(size=(6.8, 4.6))
    fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
    level = d["rigid_stable"].astype(int) + d["energy_sink_stable"].astype(int)
    colours = ("#F2F2F2", "#FBE3B3", "#BFE6D9")   # unstable, rigid only, both
    ax.pcolormesh(w, n, level, cmap=ListedColormap(colours), vmin=-0.5, vmax=2.5,
                  shading="nearest", rasterized=True)
    handles: list[Artist] = [Patch(color=colours[2], label="stable: rigid and energy sink"),
                             Patch(color=colours[1], label="stable: rigid only"),
                             Patch(color=colours[0], label="unstable: both")]
    if "simulated_stable" in d:
        W, N = np.meshgrid(w, n)
        ok = d["simulated_stable"] == 1
        ax.plot(W[ok], N[ok], ".", color=PALETTE[3], ms=3)
        ax.plot(W[~ok], N[~ok], "x", color=PALETTE[6], ms=3, mew=0.8)
        handles += [Line2D([], [], ls="", marker=".", color=PALETTE[3],
                           label="fuel-ball simulation: nutation decays"),
                    Line2D([], [], ls="", marker="x", color=PALETTE[6],
                           label="fuel-ball simulation: nutation grows")]
    p = result.params
    ax.set_xlabel(r"rotor speed $\omega_R$ [rpm] (relative to the body)")
    ax.set_ylabel(rf"spin rate $n$ about axis {p['axis']} [rpm]")
    ax.set_title("dual-spin stability (slides 31-38)")
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2,
              fontsize=8, framealpha=0.9)
    params = {"I": "diag(" + ", ".join(f"{m:g}" for m in p["inertia"]) + ") kg m^2",
              "I_R": f"{p['rotor_inertia']:g} kg m^2"}
    if "damper_inertia" in p:
        params.update(J=f"{p['damper_inertia']:g} kg m^2",
                      Delta=f"{p['damper_viscosity']:g} N m s", t=f"{p['t_final']:g} s")
    stamp(fig, params)
    return fig


def plot_pitch_chart(chart):
    """Figure: the (e, K) stability chart of the pitch libration on an elliptic orbit
    (:func:`polhode.stability.elliptic_pitch.pitch_chart`), with the resonances of the circular
    orbit, ``sqrt(3 K) = j / 2``, marked on the K axis."""
    fig, ax = figure(size=(6.4, 5.2))
    fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
    ax.pcolormesh(chart.K, chart.e, _chart_index(chart.verdict), cmap=_chart_colormap(),
                  vmin=-0.5, vmax=len(CHART_COLOURS) - 0.5, shading="nearest", rasterized=True)
    for j in (1, 2, 3):
        K = j * j / 12.0
        ax.axvline(K, color=PALETTE[0], lw=0.6, ls=":", alpha=0.8)
        ax.text(K, chart.e[-1], f" {j}/2", fontsize=7, va="top", color=PALETTE[0])
    ax.set_xlim(chart.K[0], chart.K[-1])
    ax.set_ylim(chart.e[0], chart.e[-1])
    ax.set_xlabel(r"$K = (I_1 - I_3)/I_2$")
    ax.set_ylabel("eccentricity e")
    ax.set_title("pitch libration on an elliptic orbit: the family from theta = 0")
    ax.legend(handles=_chart_legend(chart.verdict, {
        1: "stable (|tr M| < 2, or M = ±I)", -1: "unstable (|tr M| > 2)",
        0: "parabolic (|tr M| = 2, M ≠ ±I): unstable, linear growth",
        -2: "family not continued (fold)"}), loc="upper left", fontsize=8, framealpha=0.9)
    stamp(fig, {"grid": f"{len(chart.e)} e x {len(chart.K)} K",
                "resonances": "sqrt(3K) = j/2 at e = 0"})
    return fig


def plot_momentum_bias_chart(bias, num=301):
    """Figure: the (k1, k3) stability region with a pitch wheel of bias ``h / (n I2) = bias``
    (:func:`polhode.stability.momentum_bias_stable`), over the lecture's Fig. 6.9 boundaries
    (bias 0) for comparison."""
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from ..stability import momentum_bias_stable

    k = np.linspace(-0.999, 0.999, num)
    k1, k3 = np.meshgrid(k, k)
    region = momentum_bias_stable(k1, k3, bias).astype(float)
    fig, ax = figure(size=(6.4, 5.6))
    fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
    colours = ("#F2F2F2", "#BFE6D9")
    ax.pcolormesh(k, k, region, cmap=ListedColormap(colours), vmin=-0.5, vmax=1.5,
                  shading="nearest", rasterized=True)
    _k_plane_axes(ax)
    ax.set_title(f"gravity gradient with a pitch wheel, h / (n I2) = {bias:g}")
    ax.legend(handles=[Patch(color=colours[1], label="stable with the wheel"),
                       Patch(color=colours[0], label="unstable"),
                       Line2D([], [], color=PALETTE[0], lw=0.8,
                              label="Fig. 6.9 boundaries (no wheel)")],
              loc="lower right", fontsize=8, framealpha=0.9)
    stamp(fig, {"bias": f"h / (n I2) = {bias:g} (negative: along the orbit normal)",
                "grid": f"{num}x{num}"})
    return fig


def plot_spinning_satellite_chart(num=301):
    """Figure: Thomson's chart, the stability of an axisymmetric satellite spinning about the
    orbit normal in the (J/I, s/n) plane (:func:`polhode.stability.spinning_satellite_stable`)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    from ..stability import spinning_satellite_stable

    ratio = np.linspace(0.005, 2.0, num)
    sigma = np.linspace(-4.0, 6.0, num)
    R, S = np.meshgrid(ratio, sigma)
    region = spinning_satellite_stable(S, R).astype(float)
    fig, ax = figure(size=(6.4, 5.2))
    fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
    colours = ("#F2F2F2", "#BFE6D9")
    ax.pcolormesh(ratio, sigma, region, cmap=ListedColormap(colours), vmin=-0.5, vmax=1.5,
                  shading="nearest", rasterized=True)
    ax.axhline(1.0, color=PALETTE[0], lw=0.7, ls=":")
    ax.text(0.02, 1.05, "s = n: at rest in the orbit frame", fontsize=7, color=PALETTE[0])
    ax.axvline(1.0, color=PALETTE[0], lw=0.7, ls=":")
    ax.set_xlabel("J / I (axial / transverse moment)")
    ax.set_ylabel("s / n (spin about the orbit normal / orbit rate)")
    ax.set_title("spinning satellite, axis on the orbit normal (Thomson 1962)")
    ax.legend(handles=[Patch(color=colours[1], label="stable (linear)"),
                       Patch(color=colours[0], label="unstable")],
              loc="lower right", fontsize=8, framealpha=0.9)
    stamp(fig, {"grid": f"{num}x{num}"})
    return fig


def plot_roll_yaw_chart(chart):
    """Figure: the (k1, k3) stability chart on an elliptic orbit
    (:func:`polhode.stability.roll_yaw_chart`), Fig. 6.9 deformed by the eccentricity, with the
    circular orbit's boundaries for comparison."""
    from matplotlib.lines import Line2D

    fig, ax = figure(size=(6.4, 5.6))
    fig.get_layout_engine().set(rect=(0, 0.04, 1, 0.96))
    ax.pcolormesh(chart.k1, chart.k3, _chart_index(chart.verdict), cmap=_chart_colormap(),
                  vmin=-0.5, vmax=len(CHART_COLOURS) - 0.5, shading="nearest", rasterized=True)
    _k_plane_axes(ax)
    ax.set_title(f"gravity-gradient stability on an elliptic orbit, e = {chart.e:g}")
    handles = _chart_legend(chart.verdict, {
        1: "stable (pitch and roll-yaw, Floquet)", -1: "unstable",
        0: "parabolic pitch (|tr M| = 2, M ≠ ±I): unstable, linear growth",
        -2: "no periodic pitch libration"})
    ax.legend(handles=handles + [Line2D([], [], color=PALETTE[0], lw=0.8,
                                        label="Fig. 6.9 (e = 0)")],
              loc="lower right", fontsize=8, framealpha=0.9)
    stamp(fig, {"e": f"{chart.e:g}", "grid": f"{len(chart.k1)}x{len(chart.k3)}"})
    return fig


def _k_plane_axes(ax):
    """The (k1, k3) square of Fig. 6.9: its boundaries (the circular orbit, no wheel), limits,
    equal aspect and axis labels."""
    from ..stability import k_plane_boundaries
    for x, y in k_plane_boundaries().values():
        ax.plot(x, y, color=PALETTE[0], lw=0.8, alpha=0.6)
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$k_1 = (I_2 - I_3)/I_1$")
    ax.set_ylabel(r"$k_3 = (I_2 - I_1)/I_3$")


#: The Floquet charts' codes (:func:`polhode.stability.elliptic_pitch.trace_verdicts`,
#: :func:`polhode.stability.roll_yaw_chart`) and their colours, in the order of the colour map:
#: -2 no solution (white, outlined in the legend), -1 unstable (|tr M| > 2), 0 parabolic
#: (|tr M| = 2 with a Jordan block: unstable, the libration grows linearly; darker than the
#: unstable shade, as the boundary it is) and 1 stable.
CHART_CODES = (-2, -1, 0, 1)
CHART_COLOURS = ("#FFFFFF", "#F2F2F2", "#C9C9C9", "#BFE6D9")


def _chart_index(verdict):
    """The colour index of each chart code (:data:`CHART_CODES`); raises on a code it does not
    know (a new code must get its colour and legend entry, not another code's)."""
    verdict = np.asarray(verdict)
    unknown = np.setdiff1d(np.unique(verdict), CHART_CODES)
    if unknown.size:
        raise ValueError(f"chart.verdict: codes {unknown.tolist()} have no colour (known: "
                         f"{list(CHART_CODES)})")
    return np.searchsorted(np.array(CHART_CODES), verdict)


def _chart_colormap():
    from matplotlib.colors import ListedColormap
    return ListedColormap(CHART_COLOURS)


def _chart_legend(verdict, labels):
    """Legend patches, stable first, for the codes ``labels`` (code -> text) of which the chart
    has points, and always stable and unstable."""
    from matplotlib.patches import Patch
    present = set(np.unique(np.asarray(verdict)).tolist()) | {1, -1}
    out = []
    for code in (1, -1, 0, -2):
        if code in present:
            colour = CHART_COLOURS[CHART_CODES.index(code)]
            out.append(Patch(facecolor=colour, edgecolor="#999999" if code == -2 else colour,
                             label=labels[code]))
    return out
