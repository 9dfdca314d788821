"""The stability report: ``polhode report [SPACECRAFT.toml] [-o report.html]``.

* :mod:`polhode.assessment.description`: the spacecraft description TOML (mass properties or
  parts, spin, rotor, damper, orbit, thruster), checked key by key.
* :mod:`polhode.assessment`: the one assessment of the design (its verdict, ranked analyses
  and confirming simulations), the report's first section and its Summary.
* :mod:`.build`: that assessment and every analysis of :mod:`polhode.stability` for the
  vehicle, its numerical linearisation and short confirming simulations; one JSON-able dict
  plus figures.
* :mod:`.html`: one self-contained HTML page (inline style, base64 PNG figures, no script).

See ``docs/report.md``.

>>> import tempfile, os, json, pathlib
>>> rep = build(simulations=False)
>>> with tempfile.TemporaryDirectory() as d:
...     html_path, json_path = write(rep, os.path.join(d, "report.html"))
...     data = json.loads(pathlib.Path(json_path).read_text())
>>> data["sections"]["dual_spin"]["result"]["rigid_ranges_rpm"]
[[None, -300.0], [300.0, None]]
"""
from __future__ import annotations

import json
import os

from ..assessment.description import (
    DEFAULT,
    SpacecraftDescription,
    SpacecraftFileError,
    default,
    load,
    loads,
)
from ..trajectory import atomic_write
from .assemble import SCHEMA, Report, build
from .html import render

__all__ = ["DEFAULT", "SCHEMA", "Report", "SpacecraftDescription", "SpacecraftFileError", "build",
           "default", "load", "loads", "render", "write", "write_views", "json_path_for",
           "views_dir_for"]


def json_path_for(html_path):
    """The JSON file written next to ``html_path``: same name, extension ``.json``."""
    root, _ = os.path.splitext(os.fspath(html_path))
    return root + ".json"


def views_dir_for(html_path):
    """The directory of the interactive 3-D pages beside ``html_path``: ``<name>_views``."""
    root, _ = os.path.splitext(os.fspath(html_path))
    return root + "_views"


def write_views(report, path):
    """Write one :mod:`polhode.viewer` page per confirming simulation of ``report`` into
    :func:`views_dir_for` ``(path)``; returns id -> link relative to the report page."""
    from .. import viewer

    if not report.views:
        return {}
    vdir = views_dir_for(path)
    os.makedirs(vdir, exist_ok=True)
    links = {}
    for key, (title, traj) in report.views.items():
        target = os.path.join(vdir, f"{key}.html")
        try:
            try:
                viewer.write_html(traj, target, title=title)
            except viewer.TrajectoryTooLong as exc:
                viewer.write_html(traj, target, title=title, sample_dt=exc.suggested_sample_dt)
        except viewer.TrajectoryUndersampled:
            continue            # no page rather than a wrong one (the run's samples are too few)
        links[key] = (title, os.path.relpath(target, os.path.dirname(os.path.abspath(path))))
    return links


def _with_view_links(data, links):
    """``data`` with each run's ``"view"`` (the id of its trajectory) replaced by the page
    written for it (its path relative to the report), or dropped, with ``"view_skipped"``
    saying why, where no page was written."""
    if isinstance(data, dict):
        out = {k: _with_view_links(v, links) for k, v in data.items()}
        if isinstance(out.get("view"), str):
            key = out.pop("view")
            if key in links:
                out["view"] = links[key][1]
            else:
                out["view_skipped"] = ("the run's samples are too far apart for its rates to "
                                       "rebuild the attitude between them (polhode.viewer)")
        return out
    if isinstance(data, list):
        return [_with_view_links(v, links) for v in data]
    return data


def write(report, path):
    """Write ``report`` as the HTML page ``path`` and its numbers as ``json_path_for(path)``,
    with an interactive 3-D page per confirming simulation in ``views_dir_for(path)`` linked
    from the report.

    Files are written atomically (:func:`polhode.trajectory.atomic_write`): a reader never
    sees a partial page. Returns ``(html_path, json_path)``.
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        raise ValueError(f"output: {path!r} is a directory; give the HTML file name, e.g. "
                         f"{os.path.join(path, 'report.html')!r}")
    jpath = json_path_for(path)
    if os.path.abspath(jpath) == os.path.abspath(path):
        raise ValueError(f"output: {path!r} would be overwritten by the JSON file; use an .html "
                         "name")
    links = write_views(report, path)
    page = render(report, links)

    def write_json(p):
        with open(p, "w", encoding="utf-8") as f:
            json.dump(_with_view_links(report.data, links), f, indent=1, allow_nan=False,
                      ensure_ascii=False)
            f.write("\n")

    def write_html(p):
        with open(p, "w", encoding="utf-8") as f:
            f.write(page)

    atomic_write(jpath, write_json)
    atomic_write(path, write_html)
    return path, jpath
