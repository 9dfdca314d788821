"""One visual style for every polhode figure.

* Okabe-Ito colour-blind-safe palette (Okabe & Ito, "Color Universal Design", 2008).
* Labels carry the symbol and the unit, e.g. ``r"$\\omega_1$ [rad/s]"``.
* Sizes legible at slide size (11 pt text at 6.4 x 4.0 in).
* :func:`stamp` prints the parameters of the computation on the figure.

Figures are created with :func:`figure` (object-oriented matplotlib, no pyplot state), so they work
under any backend, including Agg in CI.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

from matplotlib.figure import Figure

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

#: Okabe-Ito palette: black, orange, sky blue, bluish green, yellow, blue, vermillion, purple.
PALETTE = ("#000000", "#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7")
#: Colours for the three principal axes 1, 2, 3.
AXIS_COLORS = ("#0072B2", "#D55E00", "#009E73")

RC: dict[RcKeyType, Any] = {
    "font.size": 11,
    "axes.titlesize": 12,
    "axes.labelsize": 11,
    "legend.fontsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.6,
    "axes.prop_cycle": None,  # set below
}


def figure(nrows=1, ncols=1, *, size=(6.4, 4.0), projection=None, **subplot_kw):
    """A new Figure with polhode's style and its axes: ``fig, ax = figure()``."""
    import matplotlib as mpl
    from cycler import cycler

    cycle = cycler(color=list(PALETTE[1:]) + [PALETTE[0]])
    rc: dict[RcKeyType, Any] = {**RC, "axes.prop_cycle": cycle}
    with mpl.rc_context(rc):
        fig = Figure(figsize=size, layout="constrained")
        kw = dict(subplot_kw)
        if projection is not None:
            kw["projection"] = projection
        axes = fig.subplots(nrows, ncols, subplot_kw=kw, squeeze=True)
        for ax in (axes.flat if hasattr(axes, "flat") else [axes]):
            ax.grid(True, alpha=0.3)
    return fig, axes


def stamp(fig, params, *, loc="lower right"):
    """Print the parameters of the computation (a dict name -> value text) on ``fig``."""
    text = ",  ".join(f"{k} = {v}" for k, v in params.items())
    x, ha = (0.995, "right") if "right" in loc else (0.005, "left")
    fig.text(x, 0.005, text, ha=ha, va="bottom", fontsize=8, color="#444444")
    return fig
