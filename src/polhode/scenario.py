"""Scenario files (TOML): a spacecraft, its initial state and how to simulate it.

Files are parsed as data, never executed. Every key is checked: an unknown key (a typo), a value
of the wrong type or a missing required value raises :class:`ScenarioError` with the key path
(``spacecraft.wheels[0].speed``) and, for TOML syntax errors, the line. The schema is documented in
``docs/scenarios.md``; rates accept units (``"60rpm"``, ``"30deg/s"``, bare numbers are rad/s),
angles too (``"10deg"``).
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field

import numpy as np

from . import units
from .spacecraft import (CMG, BodyTorque, CircularOrbit, FuelBall, GravityGradient,
                         InertialTorque, Spacecraft, Wheel)


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the key path (and line)."""


@dataclass
class Scenario:
    """A parsed scenario: ``spacecraft``, ``omega0`` (rad/s), ``q0`` and simulation options."""

    name: str
    spacecraft: Spacecraft
    omega0: np.ndarray
    q0: np.ndarray
    t_final: float
    options: dict = field(default_factory=dict)
    source: str | None = None
    text: str | None = None

    def fingerprint(self):
        """SHA-256 of the scenario text and of the options in force (overrides included): two
        runs with the same fingerprint compute the same thing."""
        import hashlib
        import json
        h = hashlib.sha256((self.text or "").encode("utf-8"))
        h.update(json.dumps({"t_final": self.t_final, "options": self.options},
                            sort_keys=True, default=str).encode("utf-8"))
        return h.hexdigest()

    def run(self):
        """Simulate the scenario; returns a :class:`polhode.Trajectory`."""
        from .simulate import simulate
        return simulate(self.spacecraft, self.omega0, self.t_final, q0=self.q0, **self.options)


# ------------------------------------------------------------------------------------------------
def _type_name(v):
    return {bool: "a boolean", int: "a number", float: "a number", str: "a string",
            list: "a list", dict: "a table"}.get(type(v), type(v).__name__)


def _number(v, path):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(f"{path}: expected a number, got {_type_name(v)} ({v!r})")
    return float(v)


def _string(v, path):
    if not isinstance(v, str):
        raise ScenarioError(f"{path}: expected a string, got {_type_name(v)} ({v!r})")
    return v


def _rate(v, path):
    try:
        return units.parse_rate(v, path)
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None


def _angle(v, path):
    try:
        return units.parse_angle(v, path)
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None


def _list(v, path, item, n=None):
    if not isinstance(v, list):
        raise ScenarioError(f"{path}: expected a list, got {_type_name(v)} ({v!r})")
    if n is not None and len(v) != n:
        raise ScenarioError(f"{path}: expected {n} values, got {len(v)}")
    return [item(x, f"{path}[{i}]") for i, x in enumerate(v)]


def _vec3(v, path):
    return _list(v, path, _number, 3)


def _rates3(v, path):
    return _list(v, path, _rate, 3)


def _inertia(v, path):
    if isinstance(v, list) and v and isinstance(v[0], list):
        return _list(v, path, _vec3, 3)
    return _vec3(v, path)


def _table(v, path):
    return _list(v, path, lambda row, p: _list(row, p, _number, 2))


def _rate_or_table(v, path):
    return _table(v, path) if isinstance(v, list) else _rate(v, path)


def _section(d, path, schema, required=()):
    """Check the keys of table ``d`` against ``schema`` (key -> parser); returns parsed dict."""
    if not isinstance(d, dict):
        raise ScenarioError(f"{path}: expected a table, got {_type_name(d)} ({d!r})")
    out = {}
    for k, v in d.items():
        p = f"{path}.{k}" if path else k
        if k not in schema:
            raise ScenarioError(f"{p}: unknown key; expected one of {sorted(schema)}")
        out[k] = schema[k](v, p)
    for k in required:
        if k not in d:
            p = f"{path}.{k}" if path else k
            raise ScenarioError(f"{p}: missing required value")
    return out


def _array_of_tables(v, path, schema, required, build):
    if isinstance(v, dict):
        v = [v]
    if not isinstance(v, list):
        raise ScenarioError(f"{path}: expected a list of tables, got {_type_name(v)}")
    items = []
    for i, d in enumerate(v):
        p = f"{path}[{i}]"
        args = _section(d, p, schema, required)
        try:
            items.append(build(**args))
        except ScenarioError:
            raise
        except (ValueError, TypeError) as exc:
            raise ScenarioError(f"{p}: {exc}") from None
    return items


_WHEEL = {"axis": _vec3, "inertia": _number, "speed": _rate, "law": _string,
          "friction": _number, "torque": _table}
_CMG = {"gimbal_axis": _vec3, "spin_axis": _vec3, "momentum": _number, "angle": _angle,
        "rate": _rate_or_table}
_FUEL = {"inertia": _number, "viscosity": _number, "rate": _rates3}
_TORQUE = {"type": _string, "torque": _vec3}
_ORBIT = {"radius": _number, "altitude": _number, "mu": _number, "planet_radius": _number}
_EULER = {"seq": _string, "angles": lambda v, p: _list(v, p, _angle, 3)}
_INITIAL = {"omega": _rates3, "q": lambda v, p: _list(v, p, _number, 4), "euler": None}
_SIM = {"t_final": _number, "method": _string, "dt": _number, "rtol": _number, "atol": _number,
        "sample_dt": _number, "max_steps": lambda v, p: int(_number(v, p))}
_TOP = {"name": _string, "description": _string, "spacecraft": None, "initial": None,
        "simulation": None, "orbit": None, "torques": None}
_SC = {"name": _string, "inertia": _inertia, "wheels": None, "cmgs": None, "fuel_ball": None}


def _wheel(**kw):
    if "torque" in kw and kw.get("law", "torque") == "torque":
        kw["law"] = "torque"
    return Wheel(**kw)


def _torque(type, torque):
    kinds = {"body": BodyTorque, "inertial": InertialTorque}
    if type not in kinds:
        raise ScenarioError(f"type: unknown torque type {type!r}; expected 'body' or 'inertial' "
                            "(gravity gradient comes from the [orbit] table)")
    return kinds[type](torque)


def _wrap(path, fn, *a, **kw):
    try:
        return fn(*a, **kw)
    except ScenarioError:
        raise
    except ValueError as exc:
        raise ScenarioError(f"{path}: {exc}") from None


def from_dict(doc, source=None):
    """Build a :class:`Scenario` from a parsed TOML document (a dict)."""
    top = {k: doc[k] for k in doc}
    _section({k: None for k in top}, "", {k: (lambda v, p: v) for k in _TOP})
    if "spacecraft" not in top:
        raise ScenarioError("spacecraft: missing required table [spacecraft]")
    scd = top["spacecraft"]
    if not isinstance(scd, dict):
        raise ScenarioError(f"spacecraft: expected a table, got {_type_name(scd)}")
    plain = _section({k: v for k, v in scd.items() if _SC.get(k, 0) is not None}, "spacecraft",
                     {k: f for k, f in _SC.items() if f is not None}, required=("inertia",))
    wheels = _array_of_tables(scd.get("wheels", []), "spacecraft.wheels", _WHEEL,
                              ("axis", "inertia"), _wheel)
    cmgs = _array_of_tables(scd.get("cmgs", []), "spacecraft.cmgs", _CMG,
                            ("gimbal_axis", "spin_axis", "momentum"), CMG)
    damper = None
    if "fuel_ball" in scd:
        args = _section(scd["fuel_ball"], "spacecraft.fuel_ball", _FUEL, ("inertia", "viscosity"))
        damper = _wrap("spacecraft.fuel_ball", FuelBall, **args)
    torques = _array_of_tables(top.get("torques", []), "torques", _TORQUE, ("type", "torque"),
                               _torque)
    if "orbit" in top:
        o = _section(top["orbit"], "orbit", _ORBIT)
        if ("radius" in o) == ("altitude" in o):
            raise ScenarioError("orbit: give exactly one of 'radius' or 'altitude' (m)")
        pr = o.get("planet_radius", CircularOrbit.__dataclass_fields__["planet_radius"].default)
        radius = o["radius"] if "radius" in o else pr + o["altitude"]
        orbit = _wrap("orbit", CircularOrbit, radius, o.get("mu", CircularOrbit.mu), pr)
        torques.append(GravityGradient(orbit))
    name = top.get("name", scd.get("name", "scenario"))
    sc = _wrap("spacecraft", Spacecraft, plain["inertia"], wheels=wheels, cmgs=cmgs,
               damper=damper, torques=torques, name=_string(name, "name"))

    init = top.get("initial", {})
    init_plain = _section({k: v for k, v in init.items() if k != "euler"} if isinstance(init, dict)
                          else init, "initial", {k: f for k, f in _INITIAL.items() if f},
                          required=("omega",))
    omega0 = np.array(init_plain["omega"])
    if "euler" in init:
        if "q" in init:
            raise ScenarioError("initial: give 'q' or 'euler', not both")
        e = _section(init["euler"], "initial.euler", _EULER, ("seq", "angles"))
        from .attitude import euler_to_quat
        q0 = _wrap("initial.euler", euler_to_quat, e["angles"], e["seq"])
    else:
        q0 = np.array(init_plain.get("q", [1.0, 0.0, 0.0, 0.0]))
    sim = _section(top.get("simulation", {}), "simulation", _SIM, ("t_final",))
    t_final = sim.pop("t_final")
    scen = Scenario(sc.name, sc, omega0, q0, t_final, sim, source)
    # check the simulation options now, so a bad value is reported with its key path
    _check_options(scen)
    return scen


def _check_options(scen):
    from . import _validate as V
    from .simulate import METHODS
    o = scen.options
    if "method" in o and o["method"] not in METHODS:
        raise ScenarioError(f"simulation.method: unknown value {o['method']!r}; expected one of "
                            f"{sorted(METHODS)}")
    for key in ("dt", "sample_dt", "atol"):
        if key in o and not o[key] > 0:
            raise ScenarioError(f"simulation.{key}: must be > 0, got {o[key]!r}")
    if not scen.t_final > 0:
        raise ScenarioError(f"simulation.t_final: must be > 0, got {scen.t_final!r}")
    if "rtol" in o and not 1e-15 <= o["rtol"] < 1:
        raise ScenarioError(f"simulation.rtol: must be in [1e-15, 1), got {o['rtol']!r}")
    try:
        V.quaternion(scen.q0, "initial.q")
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None


def loads(text, source=None):
    """Parse scenario TOML text."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        where = f"{source}: " if source else ""
        raise ScenarioError(f"{where}TOML syntax error: {exc}") from None
    scen = from_dict(doc, source)
    scen.text = text
    return scen


def read_text(path, what="scenario file", error=ScenarioError):
    """The UTF-8 text of ``path``, or ``error`` naming the file and what went wrong."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{path}: not a UTF-8 text file") from None


def load(path):
    """Read a scenario file."""
    return loads(read_text(path), str(path))


#: The built-in default: the lecture's example satellite (slides 37-38, Examples I and II):
#: I = diag(10, 30, 20) kg m^2 spinning at n = 60 rpm about axis 3 (the intermediate axis) with a
#: 2 kg m^2 rotor on axis 3 held at +400 rpm (stable by both criteria), slightly perturbed.
DEFAULT = """
name = "lecture example satellite (dual spin, w_R = +400 rpm)"
description = "Vazquez, Tema 6, Ejemplos I-II: I = diag(10, 30, 20) kg m^2, n = 60 rpm, I_R = 2 kg m^2"

[spacecraft]
inertia = [10.0, 30.0, 20.0]

[[spacecraft.wheels]]
axis = [0.0, 0.0, 1.0]
inertia = 2.0
speed = "400rpm"
law = "constant_speed"

[initial]
omega = ["1rpm", "1rpm", "60rpm"]

[simulation]
t_final = 60.0
method = "dop853"
sample_dt = 0.05
"""


def default():
    """The built-in default scenario (:data:`DEFAULT`)."""
    return loads(DEFAULT, "<built-in default>")
