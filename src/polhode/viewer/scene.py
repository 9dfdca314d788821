"""What the viewer draws, computed once in Python and embedded in the page as JSON.

Frames and units follow docs/conventions.md: ``q`` is q_NB (scalar first, body to inertial),
``omega`` is omega_BN_B (rad/s), momenta are N m s. The page never re-derives physics: it
interpolates these samples (the attitude rebuilt from the body rates,
:func:`polhode.viewer.resampling.interpolate_attitude`; linear for the rest) and rotates vectors
with the quaternion. A trajectory whose samples do not determine the attitude in between is
refused (:func:`check_sampling`), never drawn wrong.

Embedded quantities
-------------------
* The **principal frame** ``C_BP`` (columns = principal axes in B), numbered like the body axes
  they are closest to, so a diagonal inertia keeps the lecture's numbering (``diag(10, 30, 20)``:
  axis 2 is major, axis 3 intermediate).
* The **equivalent box**: the uniform box with the same principal moments (:func:`equivalent_box`).
* The **device momentum** ``h_B = H_B - I omega`` (wheels, CMG rotors, fuel), so that the page
  shows the total ``H_B = I omega + h_B`` (slides 33-36) and the momentum ellipsoid in rate space
  ``|I omega + h_B| = |H|`` (slides 19-20 for ``h_B = 0``; centred at ``-I^-1 h_B`` otherwise).
"""
from __future__ import annotations

import json
import math

import numpy as np

from .. import _validate
from ..mass.principal_axes import principal
from ..plotting.style import AXIS_COLORS, PALETTE
from .resampling import MAX_MISMATCH, reconstruction_mismatch, resample

#: Most samples one page embeds (larger trajectories: resample with ``sample_dt``).
MAX_SAMPLES = 20000
#: Most bytes of embedded JSON (about 120 bytes per sample).
MAX_BYTES = 5_000_000
#: Smallest drawn box edge, as a fraction of the largest (a flat plate stays visible).
MIN_EDGE_FRACTION = 0.03
#: Colours of the page: principal axes 1, 2, 3 as in every polhode figure
#: (:data:`polhode.plotting.style.AXIS_COLORS`), H black and omega purple from the Okabe-Ito
#: :data:`~polhode.plotting.style.PALETTE`; the box a sand colour found nowhere else on the page.
COLORS = {"axes": list(AXIS_COLORS), "H": PALETTE[0], "omega": PALETTE[7], "box": "#d9c38f",
          "inertial": "#8c8c8c", "ellipsoid": "#8c8c8c", "background": "#fbfbfb"}
#: Format identifier and version of the embedded data block (checked by the page).
FORMAT, VERSION = "polhode-viewer", 1


class TrajectoryTooLong(ValueError):
    """A trajectory with more samples (or JSON bytes) than a page embeds.

    ``suggested_sample_dt`` (s) is a resampling interval that fits.
    """

    def __init__(self, message, suggested_sample_dt):
        super().__init__(message)
        self.suggested_sample_dt = suggested_sample_dt


class TrajectoryUndersampled(ValueError):
    """A trajectory whose samples do not determine the attitude between them: its body rates
    change too much from one sample to the next for the page's reconstruction
    (:func:`polhode.viewer.resampling.interpolate_attitude`). ``needed_sample_dt`` (s) is a
    sample step that would, or None when no page could hold the run at that step."""

    def __init__(self, message, needed_sample_dt):
        super().__init__(message)
        self.needed_sample_dt = needed_sample_dt


def _nice_floor(x):
    """The largest of 1, 2, 2.5, 5 times a power of ten that is <= ``x`` (> 0)."""
    e = math.floor(math.log10(x))
    for m in (5.0, 2.5, 2.0, 1.0):
        v = float(f"{m * 10.0 ** e:.12g}")
        if v <= x * (1 + 1e-12):
            return v
    return 10.0 ** (e - 1)


def check_sampling(t, q, omega, max_samples=MAX_SAMPLES):
    """Refuse (:class:`TrajectoryUndersampled`) a trajectory whose attitude between samples the
    page cannot reconstruct: the forward and backward propagations of
    :func:`~polhode.viewer.resampling.interpolate_attitude` disagree by more than
    :data:`~polhode.viewer.resampling.MAX_MISMATCH` in some interval. The needed step assumes
    the disagreement falls as the square of the step (it is second order in the change of the
    body rate); it is suggested only when the run at that step still fits ``max_samples``."""
    mismatch = reconstruction_mismatch(t, q, omega)
    if not mismatch.size or float(mismatch.max()) <= MAX_MISMATCH:
        return
    k = int(np.argmax(mismatch))
    step = float(t[k + 1] - t[k])
    need = _nice_floor(0.7 * step * math.sqrt(MAX_MISMATCH / float(mismatch[k])))
    samples = (float(t[-1] - t[0])) / need
    head = (f"trajectory: between the samples at t = {t[k]:g} and {t[k + 1]:g} s the body rates "
            f"change too much to tell the attitude there (the two reconstructions from the "
            f"rates differ by {math.degrees(float(mismatch[k])):.3g} deg; a fast spinner would "
            "seem to turn backwards or jump)")
    if samples <= max_samples:
        raise TrajectoryUndersampled(
            f"{head}; simulate it again with a sample step of at most {need:g} s "
            "([simulation] sample_dt, or sample_dt= of polhode.simulate); resampling cannot "
            "add what the samples lack", need)
    raise TrajectoryUndersampled(
        f"{head}; showing it faithfully needs a sample step of about {need:g} s, {samples:.3g} "
        f"samples, more than the {max_samples} a page embeds: view a shorter stretch of the run",
        None)


def equivalent_box(moments, mass=1.0):
    """Edges (m) of the uniform solid box with principal moments ``moments`` about its centre.

    A uniform box of mass ``M`` and edges ``a_1, a_2, a_3`` has ``I_1 = M (a_2^2 + a_3^2) / 12``
    and cyclic (Beer & Johnston, table of mass moments of inertia: rectangular prism), hence::

        a_i = sqrt(6 (I_j + I_k - I_i) / M)

    real because the moments satisfy the triangle inequality (a zero edge is a planar body).

    Parameters
    ----------
    moments : (3,) array_like
        Principal moments ``I_1, I_2, I_3`` (kg m^2), positive, triangle inequality.
    mass : float
        Box mass ``M`` (kg), > 0. The viewer only uses the proportions.

    Returns
    -------
    (3,) ndarray
        Edge ``a_i`` along principal axis ``i`` (m).

    >>> equivalent_box([13.0, 10.0, 5.0], mass=12.0).round(12).tolist()
    [1.0, 2.0, 3.0]
    """
    m = _validate.finite_array(moments, "moments", (3,))
    if not np.all(m > 0):
        raise ValueError(f"moments: principal moments must be > 0 kg m^2, got {m.tolist()}")
    mass = _validate.scalar(mass, "mass", positive=True)
    excess = m.sum() - 2.0 * m                      # I_j + I_k - I_i
    if np.any(excess < -_validate.INERTIA_RTOL * m.max()):
        raise ValueError(f"moments: violate the triangle inequality I_j + I_k >= I_i: "
                         f"{m.tolist()}")
    return np.sqrt(6.0 * np.maximum(excess, 0.0) / mass)


def principal_frame(inertia):
    """Principal moments and axes of ``inertia`` in polhode's numbering (principal axis ``k``
    nearest body axis ``k``, :func:`polhode.mass.principal`), so that a diagonal inertia gives
    ``C_BP = Id`` and the lecture's numbering.

    Parameters
    ----------
    inertia : (3,) or (3, 3) array_like
        Inertia tensor in B (kg m^2).

    Returns
    -------
    moments : (3,) ndarray
        kg m^2, ``C_BP.T @ I @ C_BP = diag(moments)``.
    C_BP : (3, 3) ndarray
        Columns are the principal axes in B components (``v_B = C_BP v_P``).
    roles : tuple of str
        ``"minor"``, ``"intermediate"``, ``"major"`` (or ``"spherical"``) per axis.

    >>> moments, C_BP, roles = principal_frame([10.0, 30.0, 20.0])
    >>> moments.tolist(), C_BP.tolist() == np.eye(3).tolist(), roles
    ([10.0, 30.0, 20.0], True, ('minor', 'major', 'intermediate'))
    """
    p = principal(inertia)
    return p.moments, p.C_BP, p.roles


def _numbers(a, digits):
    """A JSON array text of the flattened ``a`` with ``digits`` significant digits."""
    fmt = f"{{:.{digits}g}}".format
    return "[" + ",".join(map(fmt, np.ravel(a).tolist())) + "]"


def _script_safe(text):
    """JSON text safe inside ``<script type="application/json">``: every ``<``, ``>`` and ``&``
    becomes a ``\\u`` escape (valid JSON, identical after ``JSON.parse``), so no ``</script>``,
    ``<!--`` or ``<script`` can appear in the block."""
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def scene_data(trajectory, *, title=None, spin_axis=None, notes=(), max_samples=MAX_SAMPLES,
               max_bytes=MAX_BYTES):
    """The data block of the page: a JSON text (already safe to embed) and its parsed summary.

    Parameters
    ----------
    trajectory : polhode.Trajectory
        ``t`` (n,) s strictly increasing, ``q`` (n, 4) q_NB, ``omega`` (n, 3) rad/s.
    title : str, optional
        Page heading (plain text); default the spacecraft's name.
    spin_axis : {1, 2, 3}, optional
        Principal axis whose inertial trace is drawn. Default: the axis with the largest
        ``|H_P|`` component at the first sample.
    notes : sequence of str
        Caveats shown on the page (plain text).
    max_samples, max_bytes : int
        Limits; a longer trajectory raises :class:`TrajectoryTooLong` with a ``sample_dt`` that
        fits.

    Returns
    -------
    text : str
        The JSON text, with ``<``, ``>``, ``&`` escaped as ``\\u`` sequences.
    meta : dict
        ``samples``, ``spin_axis`` (1-based), ``moments``, ``C_BP``, ``box``, ``bytes``.
    """
    traj = trajectory
    t = _validate.finite_array(traj.t, "trajectory.t")
    n = t.shape[0]
    if t.ndim != 1 or n < 1:
        raise ValueError(f"trajectory.t: expected shape (n,) with n >= 1, got {t.shape}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("trajectory.t: sample times must be strictly increasing")
    q = _validate.finite_array(traj.q, "trajectory.q", (n, 4))
    omega = _validate.finite_array(traj.omega, "trajectory.omega", (n, 3))
    if isinstance(notes, str) or not all(isinstance(x, str) for x in notes):
        raise ValueError(f"notes: expected a sequence of strings, got {notes!r}")
    max_samples = int(_validate.scalar(max_samples, "max_samples", positive=True))
    max_bytes = int(_validate.scalar(max_bytes, "max_bytes", positive=True))
    duration = float(t[-1] - t[0])
    if n > max_samples:
        dt = _nice_ceil(duration / max(max_samples - 2, 1))
        coarse = resample(traj, dt)
        try:
            check_sampling(coarse.t, coarse.q, coarse.omega, max_samples)
        except TrajectoryUndersampled:
            raise TrajectoryUndersampled(
                f"trajectory: {n} samples are more than the {max_samples} a page embeds, and "
                f"at the step that would fit ({dt:g} s) the body rates change too much between "
                "samples to tell the attitude: view a shorter stretch of the run", None) from None
        raise TrajectoryTooLong(
            f"trajectory: {n} samples are more than the {max_samples} a page embeds; resample "
            f"it with sample_dt (polhode view --sample-dt S), e.g. sample_dt = {dt:g} s "
            f"({duration:g} s of motion; the attitude between samples is rebuilt from the body "
            "rates)", dt)
    check_sampling(t, q, omega, max_samples)
    inertia = np.asarray(traj.spacecraft.inertia, dtype=float)
    moments, C_BP, roles = principal_frame(inertia)
    H_B = _validate.finite_array(traj.angular_momentum("body"), "trajectory angular momentum")
    h_B = H_B - omega @ inertia.T
    scale = max(float(np.max(np.abs(H_B))), 1e-300)
    rigid = bool(np.max(np.abs(h_B)) <= 1e-12 * scale)
    if spin_axis is None:
        H_P0 = C_BP.T @ H_B[0]
        k = int(np.argmax(np.abs(H_P0)))
    else:
        if isinstance(spin_axis, bool) or spin_axis not in (1, 2, 3):
            raise ValueError(f"spin_axis: expected principal axis 1, 2 or 3, got {spin_axis!r}")
        k = int(spin_axis) - 1
    edges = equivalent_box(moments)
    edges = np.maximum(edges / edges.max(), MIN_EDGE_FRACTION)
    info = {key: traj.info[key] for key in ("method", "steps", "rtol", "dt", "wall_time_s")
            if key in traj.info and isinstance(traj.info[key], (int, float, str))}
    name = str(traj.spacecraft.name or "")
    meta = {"format": FORMAT, "version": VERSION, "name": name,
            "title": str(title) if title is not None else (name or "polhode trajectory"),
            "info": info, "notes": list(notes), "samples": n, "spin_axis": k,
            "inertia": inertia.tolist(), "moments": moments.tolist(), "C_BP": C_BP.tolist(),
            "roles": list(roles), "box": edges.tolist(), "colors": COLORS}
    parts = [json.dumps(key) + ":" + json.dumps(value, allow_nan=False)
             for key, value in meta.items()]
    parts += ['"t":' + _numbers(t, 15), '"q":' + _numbers(q, 10),
              '"omega":' + _numbers(omega, 10),
              '"h":' + ("null" if rigid else _numbers(h_B, 10))]
    text = _script_safe("{" + ",".join(parts) + "}")
    size = len(text.encode("utf-8"))
    if size > max_bytes:
        fits = max(0.95 * max_bytes / (size / n) - 2.0, 1.0)    # samples that fit
        dt = _nice_ceil(duration / fits)
        raise TrajectoryTooLong(
            f"trajectory: {size / 1e6:.1f} MB of data are more than the {max_bytes / 1e6:g} MB "
            f"a page embeds; resample it with sample_dt (polhode view --sample-dt S), e.g. "
            f"sample_dt = {dt:g} s", dt)
    summary = {"samples": n, "spin_axis": k + 1, "moments": moments, "C_BP": C_BP,
               "box": edges, "bytes": size, "rigid": rigid}
    return text, summary


def _nice_ceil(x):
    """The smallest of 1, 2, 2.5, 5 times a power of ten that is >= ``x`` (> 0).

    >>> _nice_ceil(0.0061), _nice_ceil(0.02), _nice_ceil(3.0)
    (0.01, 0.02, 5.0)
    """
    if not x > 0:
        return 1.0
    e = math.floor(math.log10(x))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        v = float(f"{m * 10.0 ** e:.12g}")
        if v >= x * (1 - 1e-12):
            return v
    return 10.0 ** (e + 1)
