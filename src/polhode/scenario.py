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

from . import spacecraft_tables as T
from . import toml_fields as F
from .spacecraft import (
    CMG,
    BodyTorque,
    FuelBall,
    GravityGradient,
    InertialTorque,
    Spacecraft,
    Wheel,
)

#: A scenario file that cannot be used (:class:`polhode.toml_fields.FieldError`); the message
#: names the key path (and line).
ScenarioError = F.FieldError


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
        from .simulation import simulate
        return simulate(self.spacecraft, self.omega0, self.t_final, q0=self.q0, **self.options)


# ------------------------------------------------------------------------------------------------
_WHEEL = {"axis": F.vec3, "inertia": F.number, "speed": F.rate, "law": F.string,
          "friction": F.number, "torque": F.table}
_CMG = {"gimbal_axis": F.vec3, "spin_axis": F.vec3, "momentum": F.number, "angle": F.angle,
        "rate": F.rate_or_table}
_TORQUE = {"type": F.string, "torque": F.vec3}
_EULER = {"seq": F.string, "angles": lambda v, p: F.list_of(v, p, F.angle, 3)}
_INITIAL = {"omega": F.rates3, "q": lambda v, p: F.list_of(v, p, F.number, 4), "euler": None}
_SIM = {"t_final": F.number, "method": F.string, "dt": F.number, "rtol": F.number, "atol": F.number,
        "sample_dt": F.number, "max_steps": lambda v, p: int(F.number(v, p))}
_TOP = {"name": F.string, "description": F.string, "spacecraft": None, "initial": None,
        "simulation": None, "orbit": None, "torques": None}
#: the keys of [spacecraft] besides its devices' arrays of tables (None: read apart)
_SC = {"name": F.string, **T.MASS_KEYS, "wheels": None, "cmgs": None, "fuel_ball": None}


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
        raise ScenarioError(F.at(path, exc)) from None


def from_dict(doc, source=None):
    """Build a :class:`Scenario` from a parsed TOML document (a dict)."""
    top = {k: doc[k] for k in doc}
    F.section({k: None for k in top}, "", {k: (lambda v, p: v) for k in _TOP})
    if "spacecraft" not in top:
        raise ScenarioError("spacecraft: missing required table [spacecraft]")
    scd = top["spacecraft"]
    if not isinstance(scd, dict):
        raise ScenarioError(f"spacecraft: expected a table, got {F.type_name(scd)}")
    # a key that is not [spacecraft]'s own must be a device's array of tables, found now
    bad = T.unknown_key(scd, _SC, "spacecraft")
    if bad is not None:
        raise ScenarioError(f"spacecraft.{bad}: unknown key; expected one of "
                            f"{sorted({*_SC, *T.device_tables()})}")
    plain = F.section({k: v for k, v in scd.items() if _SC.get(k) is not None}, "spacecraft",
                      {k: f for k, f in _SC.items() if f is not None})
    inertia, _ = T.mass_properties(plain, "spacecraft")
    if inertia is None:
        raise ScenarioError("spacecraft.inertia: missing required value (or give the "
                            "[[spacecraft.parts]] of the vehicle)")
    wheels = F.array_of_tables(scd.get("wheels", []), "spacecraft.wheels", _WHEEL,
                              ("axis", "inertia"), _wheel)
    cmgs = F.array_of_tables(scd.get("cmgs", []), "spacecraft.cmgs", _CMG,
                            ("gimbal_axis", "spin_axis", "momentum"), CMG)
    damper = None
    if "fuel_ball" in scd:
        args = T.fuel_ball(scd["fuel_ball"], "spacecraft.fuel_ball")
        damper = _wrap("spacecraft.fuel_ball", FuelBall, **args)
    devices, _ = T.devices(scd, "spacecraft", plain=_SC)
    torques = F.array_of_tables(top.get("torques", []), "torques", _TORQUE, ("type", "torque"),
                               _torque)
    if "orbit" in top:
        o = T.orbit(top["orbit"], "orbit")
        orbit = _wrap("orbit", T.make_orbit, o)
        torques.append(GravityGradient(orbit))
    name = top.get("name", scd.get("name", "scenario"))
    sc = _wrap("spacecraft", Spacecraft, inertia, wheels=wheels, cmgs=cmgs,
               damper=damper, torques=torques, devices=devices,
               name=F.string(name, "name"))

    init = top.get("initial", {})
    init_plain = F.section({k: v for k, v in init.items() if k != "euler"} if isinstance(init, dict)
                          else init, "initial", {k: f for k, f in _INITIAL.items() if f},
                          required=("omega",))
    omega0 = np.array(init_plain["omega"])
    if "euler" in init:
        if "q" in init:
            raise ScenarioError("initial: give 'q' or 'euler', not both")
        e = F.section(init["euler"], "initial.euler", _EULER, ("seq", "angles"))
        from .attitude import euler_to_quat
        q0 = _wrap("initial.euler", euler_to_quat, e["angles"], e["seq"])
    else:
        q0 = np.array(init_plain.get("q", [1.0, 0.0, 0.0, 0.0]))
    sim = F.section(top.get("simulation", {}), "simulation", _SIM, ("t_final",))
    t_final = sim.pop("t_final")
    scen = Scenario(sc.name, sc, omega0, q0, t_final, sim, source)
    # check the simulation options now, so a bad value is reported with its key path
    _check_options(scen)
    return scen


def _check_options(scen):
    from . import _validate as V
    from .simulation import METHODS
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


def load(path):
    """Read a scenario file."""
    return loads(F.read_text(path), str(path))


#: The built-in default: the lecture's example satellite (slides 37-38, Examples I and II):
#: I = diag(10, 30, 20) kg m^2 spinning at n = 60 rpm about axis 3 (the intermediate axis) with a
#: 2 kg m^2 rotor on axis 3 held at +400 rpm (stable by both criteria), slightly perturbed.
DEFAULT = """
name = "lecture example satellite (dual spin, w_R = +400 rpm)"
description = "Tema 6, Ejemplos I-II: I = diag(10, 30, 20) kg m^2, n = 60 rpm, I_R = 2 kg m^2"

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
