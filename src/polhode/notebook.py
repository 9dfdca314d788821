"""Inline rendering in Jupyter: a trajectory as its interactive 3-D view, a report as its
verdicts and Summary table.

``import polhode`` in a running IPython registers :func:`trajectory_html` as the HTML form of
:class:`polhode.Trajectory` (the trajectory module itself knows nothing of the viewer, a face
above it); :class:`polhode.report.Report` has its own ``_repr_html_``. Elsewhere call
:func:`register` with the shell.
"""
from __future__ import annotations

import html

import numpy as np

#: height of the viewer in a notebook cell, px
VIEW_HEIGHT = 560


def _table(traj):
    d = traj.drift()
    rows = [("spacecraft", traj.spacecraft.name), ("method", traj.info.get("method")),
            ("samples", len(traj)), ("t", f"0 .. {traj.t[-1]:g} s"),
            ("final omega [rad/s]", np.array2string(traj.omega[-1], precision=6)),
            ("relative drift of |H|", f"{d['angular_momentum_norm']:.2e}"),
            ("relative energy-balance error", f"{d['energy_balance']:.2e}")]
    body = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>"
                   for k, v in rows)
    return f"<table>{body}</table>"


def trajectory_html(traj, *, height=VIEW_HEIGHT):
    """The HTML of ``traj`` in a notebook: its summary table and the viewer page
    (:func:`polhode.viewer.html`) in a sandboxed ``<iframe srcdoc>`` (scripts only, no network,
    no access to the notebook); when the run cannot be shown faithfully (too long, or sampled
    too coarsely for its spin), the table and the viewer's reason instead."""
    from .viewer import TrajectoryTooLong, TrajectoryUndersampled
    from .viewer import html as viewer_page

    table = _table(traj)
    try:
        page = viewer_page(traj)
    except (TrajectoryTooLong, TrajectoryUndersampled) as exc:
        return f'{table}<p class="polhode-no-view">No 3-D view: {html.escape(str(exc))}</p>'
    title = html.escape(f"polhode 3-D view of {traj.spacecraft.name}", quote=True)
    return (f'{table}<iframe title="{title}" sandbox="allow-scripts" '
            f'style="width:100%;height:{int(height)}px;border:0" '
            f'srcdoc="{html.escape(page, quote=True)}"></iframe>')


def register(shell=None):
    """Make ``shell`` (default: the running IPython, if any) show trajectories with
    :func:`trajectory_html`; returns whether there was a shell."""
    if shell is None:
        try:
            from IPython import get_ipython
        except ImportError:
            return False
        shell = get_ipython()
    if shell is None:
        return False
    formatter = shell.display_formatter.formatters["text/html"]
    formatter.for_type_by_name("polhode.trajectory", "Trajectory", trajectory_html)
    return True
