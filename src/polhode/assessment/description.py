"""Spacecraft description files (TOML) for ``polhode report``.

A description says what the vehicle *is* (mass properties, spin, rotor, damper, orbit, thruster);
the report derives every verdict from it. Files are parsed as data, never executed. Every key is
checked with the readers that scenario files use too (:mod:`polhode.spacecraft_tables` for the
mass, damper and orbit tables, :mod:`polhode.toml_fields` for single values): an unknown key (a
typo), a value of the wrong type or a physically impossible value raises
:class:`SpacecraftFileError` (a ``ValueError``) with the key path, e.g. ``mass.parts[1].radius:
must be >= 0``. A *missing* table is not an error: the report says which sections it skipped and
why. The schema is documented in ``docs/report.md``.

Units: SI. Rates accept units (``"60rpm"``, ``"30deg/s"``; a bare number is rad/s), lengths of
the orbit accept ``"700km"`` or a number in m.

>>> d = loads('[mass]\\ninertia = [10, 30, 20]\\n[spin]\\naxis = "major"\\nrate = "60rpm"')
>>> d.moments.tolist(), d.spin_axis, round(d.spin_rate, 6)
([10.0, 30.0, 20.0], 2, 6.283185)
"""
from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import mass as M
from .. import spacecraft_tables as T
from .. import toml_fields as F
from ..scenario import ScenarioError
from ..spacecraft import Spacecraft


class SpacecraftFileError(ScenarioError):
    """A spacecraft description that cannot be used; the message names the key path."""


#: Two off-diagonal products of inertia below this fraction of the largest moment are round-off:
#: the body axes are then taken as principal axes, numbered as in the file.
PRINCIPAL_RTOL = 1e-9
#: Relative tolerance for calling two principal moments equal (axisymmetric body).
EQUAL_MOMENTS_RTOL = M.DEFAULT_RTOL

ROLES = ("major", "intermediate", "minor")
#: The rotor's axis without ``[spin]`` or ``[rotor].axis``: principal axis 2, along the orbit
#: normal when the body's axes are along the orbit frame (a momentum-bias wheel, Hughes ch. 9).
PITCH_AXIS = 2


@dataclass(frozen=True)
class SpacecraftDescription:
    """A parsed spacecraft description (see :func:`loads`); every quantity in SI units.

    Attributes
    ----------
    name, notes : str
        Free text from the file (HTML-escaped when rendered).
    source : str or None
        Where it was read from.
    inertia_B : ndarray (3, 3) or None
        Whole-vehicle inertia about the centre of mass in body axes B, kg m^2 (None: no
        ``[mass]`` given).
    moments : ndarray (3,) or None
        Principal moments ``(I1, I2, I3)``, kg m^2, in the report's axis numbering: the body
        axes when ``inertia_B`` is diagonal (to :data:`PRINCIPAL_RTOL`); otherwise principal
        axis k is the principal direction nearest body axis k (``polhode.mass.principal``, the
        numbering of docs/conventions.md).
    C_BP : ndarray (3, 3) or None
        Columns are principal axes 1, 2, 3 in body components (identity in the diagonal case).
    parts : tuple of polhode.mass.Part
        When the mass was given as parts; ``mass_kg`` and ``center_of_mass`` then set.
    spin_axis : int or None
        Principal axis 1, 2 or 3 of the nominal spin.
    spin_rate : float or None
        Nominal spin rate ``n``, rad/s.
    rotor_inertia, rotor_speed : float or None
        A rotor on the spin axis: ``I_R`` (kg m^2) and its speed relative to the body (rad/s).
    rotor_axis : int or None
        The principal axis of the rotor: ``[rotor].axis``, else the spin axis, else
        :data:`PITCH_AXIS` (a momentum wheel on the orbit normal, without a ``[spin]``).
    damper : dict or None
        Fuel ball ``{"inertia": J kg m^2, "viscosity": Delta N m s}`` (slide 30).
    devices : tuple of polhode.models.interface.Model
        The spacecraft's own dampers and flexible parts, body axes B (``[[ring_dampers]]``,
        ``[[pendulum_dampers]]``, ``[[slosh_pendulums]]``, ``[[spring_mass_dampers]]``,
        ``[[hinged_panels]]``, ``[[fuel_balls]]``: the tables and keys of scenario files), at
        rest at the nominal spin. ``[mass]`` is then the vehicle without their moving masses,
        as in a scenario file.
    orbit : dict or None
        ``{"radius": m, "mu": m^3/s^2, "planet_radius": m}`` of a circular orbit.
    thruster_torque_B : ndarray (3,) or None
        Constant body torque of a misaligned thruster, N m, body axes.
    thruster_duration : float or None
        Burn length to simulate, s.
    options : dict
        ``simulations`` (bool), ``rotor_inertia`` (hypothetical rotor, kg m^2 or None),
        ``perturbation`` (relative transverse rate of the simulated perturbations).
    """

    name: str = "spacecraft"
    notes: str = ""
    source: str | None = None
    inertia_B: np.ndarray | None = None
    moments: np.ndarray | None = None
    C_BP: np.ndarray | None = None
    parts: tuple = ()
    mass_kg: float | None = None
    center_of_mass: np.ndarray | None = None
    spin_axis: int | None = None
    spin_rate: float | None = None
    rotor_inertia: float | None = None
    rotor_speed: float | None = None
    rotor_axis: int | None = None
    damper: dict | None = None
    devices: tuple = ()
    orbit: dict | None = None
    thruster_torque_B: np.ndarray | None = None
    thruster_duration: float | None = None
    options: dict = field(default_factory=dict)

    @property
    def principal_is_body(self):
        """True when the body axes are principal (diagonal ``inertia_B``)."""
        return self.C_BP is not None and bool(np.array_equal(self.C_BP, np.eye(3)))

    @property
    def thruster_torque_P(self):
        """The thruster torque in principal axes ``C_BP^T M_B``, N m (None without one)."""
        if self.thruster_torque_B is None or self.C_BP is None:
            return None
        return self.C_BP.T @ self.thruster_torque_B


# ------------------------------------------------------------------------------ value parsers
def _err(exc):
    return SpacecraftFileError(str(exc))


def _axis(v, path):
    if isinstance(v, str):
        if v not in ROLES:
            raise SpacecraftFileError(f"{path}: expected 1, 2, 3 or one of {list(ROLES)}, "
                                      f"got {v!r}")
        return v
    if isinstance(v, bool) or not isinstance(v, int) or v not in (1, 2, 3):
        raise SpacecraftFileError(f"{path}: expected a principal-axis number 1, 2 or 3 (or "
                                  f"'major', 'intermediate', 'minor'), got {v!r}")
    return v


def _torque(v, path):
    if isinstance(v, list):
        return F.vec3(v, path)
    return F.number(v, path)


# ------------------------------------------------------------------------------ schema
#: the file's own tables; any other top-level key must be a device's array of tables, looked up
#: when the file is read (a device defined or installed after polhode was imported is known)
_TOP = ("name", "notes", "mass", "spin", "rotor", "damper", "orbit", "thruster", "report")
_SPIN = {"axis": _axis, "rate": F.rate}
_ROTOR = {"inertia": F.positive, "speed": F.rate, "axis": _axis}
_THRUSTER = {"torque": _torque, "duration": F.positive}
_REPORT = {"simulations": F.boolean, "rotor_inertia": F.positive, "perturbation": F.positive}


def _principal(inertia_B, path):
    """``(moments, C_BP)`` (:func:`polhode.mass.principal`; a tensor diagonal to
    ``PRINCIPAL_RTOL`` is taken as diagonal, so its moments are exactly the diagonal)."""
    scale = float(np.max(np.abs(inertia_B)))
    off = inertia_B - np.diag(inertia_B.diagonal())
    if float(np.max(np.abs(off))) <= PRINCIPAL_RTOL * scale:
        return inertia_B.diagonal().copy(), np.eye(3)
    p = M.principal(inertia_B)
    return p.moments, p.C_BP


def _spin_axis(value, moments, path):
    if isinstance(value, int):
        return value
    order = np.argsort(moments)
    scale = float(np.max(moments))
    pick = {"minor": order[0], "intermediate": order[1], "major": order[2]}[value]
    lo, mid, hi = moments[order]
    ties = {"minor": mid - lo, "major": hi - mid, "intermediate": min(mid - lo, hi - mid)}
    if ties[value] <= EQUAL_MOMENTS_RTOL * scale:
        raise SpacecraftFileError(
            f"{path}: {value!r} is ambiguous for the principal moments {moments.tolist()} kg m^2 "
            "(two are equal); give the axis number 1, 2 or 3")
    return int(pick) + 1


def from_dict(doc, source=None):
    """Build a :class:`SpacecraftDescription` from a parsed TOML document (a dict)."""
    try:
        return _from_dict(doc, source)
    except SpacecraftFileError:
        raise
    except ScenarioError as exc:
        raise _err(exc) from None


def _from_dict(doc, source):
    bad = T.unknown_key(doc, _TOP)
    if bad is not None:
        raise SpacecraftFileError(f"{bad}: unknown key; expected one of "
                                  f"{sorted(_TOP + T.device_tables())}")
    kw = {"source": source}
    for k in ("name", "notes"):
        if k in doc:
            kw[k] = F.string(doc[k], k)

    # ---- mass properties
    if "mass" in doc:
        inertia, body = T.mass_properties(F.section(doc["mass"], "mass", T.MASS_KEYS), "mass")
        if body is not None:
            kw.update(parts=body.parts, mass_kg=body.mass, center_of_mass=body.center_of_mass)
        if inertia is not None:
            moments, C_BP = _principal(inertia, "mass")
            kw.update(inertia_B=inertia, moments=moments, C_BP=C_BP)
    moments = kw.get("moments")

    # ---- spin
    if "spin" in doc:
        s = F.section(doc["spin"], "spin", _SPIN, required=("axis", "rate"))
        if moments is None:
            axis = s["axis"] if isinstance(s["axis"], int) else None
        else:
            axis = _spin_axis(s["axis"], moments, "spin.axis")
        kw.update(spin_axis=axis, spin_rate=s["rate"])

    # ---- rotor on the spin axis
    if "rotor" in doc:
        r = F.section(doc["rotor"], "rotor", _ROTOR, required=("inertia",))
        kw.update(rotor_inertia=r["inertia"], rotor_speed=r.get("speed"))
        if "axis" in r:
            r_axis = (r["axis"] if moments is None or isinstance(r["axis"], int)
                      else _spin_axis(r["axis"], moments, "rotor.axis"))
            if kw.get("spin_axis") is not None and r_axis != kw["spin_axis"]:
                raise SpacecraftFileError(
                    f"rotor.axis: the rotor turns about the spin axis ({kw['spin_axis']}), got "
                    f"{r_axis} (a rotor across the spin is not a dual spinner)")
            kw["rotor_axis"] = r_axis
        else:
            kw["rotor_axis"] = kw.get("spin_axis") or PITCH_AXIS
        if moments is not None and kw.get("spin_axis") is not None:
            i_a = float(moments[kw["spin_axis"] - 1])
            if not r["inertia"] < i_a:
                raise SpacecraftFileError(
                    f"rotor.inertia: the rotor's axial moment ({r['inertia']:g} kg m^2) is part of "
                    f"the vehicle's moment about the spin axis {kw['spin_axis']} ({i_a:g} kg m^2) "
                    "and must be smaller than it")

    # ---- damper
    if "damper" in doc:
        d = T.fuel_ball(doc["damper"], "damper", rate=False)
        if moments is not None and not d["inertia"] < float(np.min(moments)):
            raise SpacecraftFileError(
                f"damper.inertia: J = {d['inertia']:g} kg m^2 must be smaller than the smallest "
                f"principal moment {float(np.min(moments)):g} kg m^2")
        kw["damper"] = d

    # ---- the spacecraft's own devices
    devices, paths = T.devices(doc, "", plain=_TOP)
    if devices:
        if kw.get("inertia_B") is None:
            raise SpacecraftFileError(f"{paths[0]}: devices need the mass properties ([mass])")
        try:
            Spacecraft(kw["inertia_B"], devices=devices)
        except ValueError as exc:
            msg = str(exc)
            m = re.match(r"devices\[(\d+)\]: (.*)$", msg, re.DOTALL)
            if m:                                    # the key path of the device's table
                msg = F.at(paths[int(m.group(1))], m.group(2))
            raise SpacecraftFileError(msg) from None
        kw["devices"] = tuple(devices)

    # ---- orbit
    if "orbit" in doc:
        kw["orbit"] = T.orbit(doc["orbit"], "orbit")

    # ---- thruster
    if "thruster" in doc:
        t = F.section(doc["thruster"], "thruster", _THRUSTER, required=("torque",))
        tq = t["torque"]
        vec = np.array(tq, dtype=float) if isinstance(tq, list) else np.array([tq, 0.0, 0.0])
        kw.update(thruster_torque_B=vec, thruster_duration=t.get("duration"))

    # ---- report options
    opts: dict[str, Any] = {"simulations": True, "rotor_inertia": None, "perturbation": 1e-3}
    if "report" in doc:
        opts.update(F.section(doc["report"], "report", _REPORT))
        if opts["perturbation"] >= 0.1:
            raise SpacecraftFileError(f"report.perturbation: a small perturbation is < 0.1 "
                                      f"(relative transverse rate), got {opts['perturbation']:g}")
        if (opts["rotor_inertia"] is not None and moments is not None
                and kw.get("spin_axis") is not None
                and not opts["rotor_inertia"] < float(moments[kw["spin_axis"] - 1])):
            raise SpacecraftFileError(
                f"report.rotor_inertia: the hypothetical rotor ({opts['rotor_inertia']:g} kg m^2) "
                "must be smaller than the vehicle's moment about the spin axis "
                f"({float(moments[kw['spin_axis'] - 1]):g} kg m^2)")
    kw["options"] = opts
    return SpacecraftDescription(**kw)


def loads(text, source=None):
    """Parse spacecraft-description TOML text."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        where = f"{source}: " if source else ""
        raise SpacecraftFileError(f"{where}TOML syntax error: {exc}") from None
    return from_dict(doc, source)


def load(path):
    """Read a spacecraft description file."""
    return loads(F.read_text(path, "spacecraft file", SpacecraftFileError), str(path))


#: The lecture's example satellite (Examples I and II, slides 37-38): I = diag(10, 30, 20) kg m^2
#: spinning at n = 60 rpm about axis 3 (the intermediate axis) with a rotor I_R = 2 kg m^2 on
#: axis 3. The same text is ``examples/spacecraft/lecture_example.toml``.
DEFAULT = """\
name = "Lecture example satellite (Examples I and II)"
notes = "Tema 6, Ejemplos I-II: n = 60 rpm about axis 3 (intermediate), rotor on axis 3."

[mass]
inertia = [10.0, 30.0, 20.0]

[spin]
axis = 3
rate = "60rpm"

[rotor]
inertia = 2.0
"""


def default():
    """The built-in description (:data:`DEFAULT`)."""
    return loads(DEFAULT, "<built-in: lecture example satellite>")
