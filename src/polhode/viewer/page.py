"""Assemble the self-contained viewer page: template, CSS, JavaScript and the data block.

Everything comes from this package's ``static/`` files and is inlined: the page makes no request
(its Content-Security-Policy forbids any, ``default-src 'none'``) and runs only its own script
(``script-src`` holds the SHA-256 of that script, so even an injected ``<script>`` would not run).
Text from files (the spacecraft name, notes) is HTML-escaped in the markup, ``\\u``-escaped in the
JSON block, and set with ``textContent`` by the script, never parsed as HTML.
"""
from __future__ import annotations

import base64
import hashlib
import html as _html
import re
from importlib import resources

from .._version import __version__
from ..trajectory import atomic_write
from .resampling import resample
from .scene import MAX_BYTES, MAX_SAMPLES, scene_data

_MARK = re.compile(r"@@([A-Z_]+)@@")


def _static(name):
    return resources.files(__package__).joinpath("static", name).read_text(encoding="utf-8")


def _sha256(text):
    return "sha256-" + base64.b64encode(hashlib.sha256(text.encode("utf-8")).digest()).decode()


def html(trajectory, *, title=None, spin_axis=None, sample_dt=None, notes=(),
         max_samples=MAX_SAMPLES, max_bytes=MAX_BYTES):
    """The viewer page of ``trajectory`` as one self-contained HTML document.

    Parameters
    ----------
    trajectory : polhode.Trajectory
        States ``t`` (n,) s, ``q`` (n, 4) q_NB, ``omega`` (n, 3) rad/s and its spacecraft (for
        the inertia and the devices' momentum).
    title : str, optional
        Page heading; default the spacecraft's name. Shown as text, never as markup.
    spin_axis : {1, 2, 3}, optional
        Principal axis whose inertial trace is drawn (default: largest ``|H|`` component at
        the first sample); the page lets the user change it.
    sample_dt : float, optional
        Resample every ``sample_dt`` s first (:func:`polhode.viewer.resample`).
    notes : sequence of str
        Caveats printed under the heading.
    max_samples, max_bytes : int
        Embedding limits (default 20000 samples, 5 MB); beyond them
        :class:`polhode.viewer.TrajectoryTooLong` (a ``ValueError``) suggests a ``sample_dt``.

    Returns
    -------
    str
        The page, UTF-8 text.
    """
    traj = trajectory if sample_dt is None else resample(trajectory, sample_dt)
    if title is None:
        title = traj.spacecraft.name or "polhode trajectory"
    data, _ = scene_data(traj, title=title, spin_axis=spin_axis, notes=notes,
                         max_samples=max_samples, max_bytes=max_bytes)
    js, css = _static("viewer.js"), _static("viewer.css")
    for name, text in (("viewer.js", js), ("viewer.css", css)):
        if re.search(r"</(script|style)|<!--", text, re.IGNORECASE):
            raise RuntimeError(f"polhode.viewer: static/{name} must not contain '</script', "
                               "'</style' or '<!--' (it is inlined)")
    fields = {"TITLE": _html.escape(str(title), quote=True), "VERSION": __version__,
              "SCRIPT_HASH": _sha256(js), "STYLE_HASH": _sha256(css), "CSS": css, "JS": js,
              "DATA": data}
    return _MARK.sub(lambda m: fields[m.group(1)], _static("page.html"))


def write_html(trajectory, path, **options):
    """Write :func:`html` of ``trajectory`` to ``path`` (atomically) and return ``path``.

    ``options`` are those of :func:`html` (``title``, ``spin_axis``, ``sample_dt``, ``notes``,
    ``max_samples``, ``max_bytes``).
    """
    text = html(trajectory, **options)

    def write(tmp):
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    atomic_write(path, write)
    return path
