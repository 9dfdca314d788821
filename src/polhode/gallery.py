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
    from .free.plots import polhodes_figure
    return polhodes_figure(I_LECTURE, H=1.0)


def _ellipsoids():
    from .free.plots import ellipsoids_figure
    return ellipsoids_figure(I_LECTURE, [0.3 * N_LECTURE, 0.2 * N_LECTURE, N_LECTURE])


def _cones():
    from .free.plots import cones_figure
    return cones_figure()


def _free_rates():
    from .free.plots import rates_figure
    return rates_figure(I_LECTURE, [0.01 * N_LECTURE, 0.01 * N_LECTURE, N_LECTURE], 60.0)


#: name -> (slides, description, builder)
FIGURES = {
    "polhodes": ("19-24", "polhode curves on the momentum ellipsoid for fixed |H|, separatrices",
                 _polhodes),
    "ellipsoids": ("18-20", "energy and momentum ellipsoids and their intersection", _ellipsoids),
    "cones": ("14-17", "body and space cones: prolate (prograde) and oblate (retrograde)", _cones),
    "free-rates": ("18-26", "body rates, exact solution against numerical integration "
                   "(intermediate-axis flip)", _free_rates),
}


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
