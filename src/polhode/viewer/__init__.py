"""Interactive 3-D viewer of a trajectory: one self-contained, offline HTML page.

The page shows the body as its equivalent uniform box with its principal axes, the rate
``omega`` and the angular momentum ``H`` in the inertial frame, the trace of a spin axis, and the
polhode (``omega(t)`` on the momentum ellipsoid, lecture slides 19-20) in the principal frame,
with a time slider, play / pause and speed control. See docs/viewer.md.

>>> import polhode, polhode.viewer
>>> traj = polhode.simulate([10.0, 30.0, 20.0], [0.01, 0.01, 6.0], 2.0, method="exact",
...                         sample_dt=0.1)
>>> page = polhode.viewer.html(traj)
>>> page.startswith("<!DOCTYPE html>"), "polhode-data" in page
(True, True)

From the command line: ``polhode view RUN_DIR`` writes ``RUN_DIR/view.html``.
"""
from __future__ import annotations

from .page import html, write_html
from .resampling import interpolate_attitude, resample
from .run import Run, load_run
from .scene import (
    MAX_BYTES,
    MAX_SAMPLES,
    TrajectoryTooLong,
    TrajectoryUndersampled,
    equivalent_box,
    principal_frame,
    scene_data,
)

__all__ = ["html", "write_html", "resample", "interpolate_attitude", "load_run", "Run",
           "scene_data", "equivalent_box", "principal_frame", "TrajectoryTooLong",
           "TrajectoryUndersampled", "MAX_SAMPLES", "MAX_BYTES"]
