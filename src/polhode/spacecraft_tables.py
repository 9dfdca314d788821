"""The TOML tables that describe a spacecraft, one reader each, shared by both kinds of file.

A scenario file (:mod:`polhode.scenario`, ``polhode simulate``) and a spacecraft description
(:mod:`polhode.report.spacecraft_file`, ``polhode report``) describe the same things with the
same tables, read by the same functions here: the mass properties (an inertia tensor or a list of
parts), the fuel-ball damper, the circular orbit and the devices of the model interface (each
device class declares its own array of tables, :func:`devices`). Each reader checks every key
with the field readers of :mod:`polhode.toml_fields` and raises
:class:`~polhode.toml_fields.FieldError` naming the key path (``orbit.altitude: ...``).
"""
from __future__ import annotations

import numpy as np

from . import _validate
from . import mass as M
from . import toml_fields as F
from .constants import MU_EARTH, R_EARTH
from .models.gravity_gradient import check_clear_of_planet
from .models.interface import file_devices

#: How the values of a device's table are read (:attr:`polhode.models.interface.Model.file_fields`).
DEVICE_KINDS = {"number": F.number, "vector": F.vec3, "angle": F.angle, "rate": F.rate,
                "inertia": F.inertia}


def device_tables():
    """The names of the devices' arrays of tables (``pendulum_dampers``, ...)."""
    return tuple(file_devices())


def devices(table, prefix):
    """The devices of the model interface in ``table`` (a parsed TOML table), in the file's
    order: each ``[[<prefix>.<file_table>]]`` array builds its class. Returns ``(devices,
    paths)``, the key path of each (``spacecraft.pendulum_dampers[0]``)."""
    known = file_devices()
    out, paths = [], []
    for name in (t for t in table if t in known):
        cls = known[name]
        schema = {k: DEVICE_KINDS[kind] for k, kind in cls.file_fields.items()}
        path = f"{prefix}.{name}" if prefix else name
        built = F.array_of_tables(table[name], path, schema, cls.required_fields(), cls)
        out += built
        paths += [f"{path}[{i}]" for i in range(len(built))]
    return out, paths


def _orientation(v, path):
    if isinstance(v, list) and v and isinstance(v[0], list):
        return F.list_of(v, path, F.vec3, 3)
    return F.list_of(v, path, F.number, 4)


_PART_COMMON = {"type": F.string, "name": F.string, "mass": F.number, "center": F.vec3,
                "orientation": _orientation}
_PART_TYPES = {
    "point_mass": ({}, M.point_mass),
    "box": ({"a": F.number, "b": F.number, "c": F.number}, M.box),
    "cylinder": ({"radius": F.number, "length": F.number}, M.cylinder),
    "hollow_cylinder": ({"inner_radius": F.number, "outer_radius": F.number, "length": F.number},
                        M.hollow_cylinder),
    "sphere": ({"radius": F.number}, M.sphere),
    "spherical_shell": ({"radius": F.number}, M.spherical_shell),
    "rod": ({"length": F.number}, M.rod),
    "part": ({"inertia": F.inertia}, M.Part),
}
#: keys of a table that gives the mass properties (``[mass]``, or ``[spacecraft]`` beside its
#: devices)
MASS_KEYS = {"inertia": F.inertia, "parts": lambda v, p: v}
FUEL_BALL = {"inertia": F.positive, "viscosity": F.positive, "rate": F.rates3}
ORBIT = {"altitude": F.orbit_length, "radius": F.orbit_length, "mean_motion": F.rate,
         "mu": F.positive, "planet_radius": F.parse_length}


def part(d, path):
    """One ``[[mass.parts]]`` table: a :class:`polhode.mass.Part` of the given ``type``."""
    if not isinstance(d, dict):
        raise F.FieldError(f"{path}: expected a table, got {F.type_name(d)}")
    kind = d.get("type")
    if kind is None:
        raise F.FieldError(f"{path}.type: missing required value; expected one of "
                           f"{sorted(_PART_TYPES)}")
    kind = F.string(kind, f"{path}.type")
    if kind not in _PART_TYPES:
        raise F.FieldError(f"{path}.type: unknown part type {kind!r}; expected one of "
                           f"{sorted(_PART_TYPES)}")
    dims, build = _PART_TYPES[kind]
    schema = dict(_PART_COMMON, **dims)
    args = F.section(d, path, schema, required=("mass", *dims))
    args.pop("type")
    mass = args.pop("mass")
    kw = {k: args[k] for k in ("center", "orientation", "name") if k in args}
    pos = [args[k] for k in dims]
    try:
        if kind == "part":
            return build(mass, kw.pop("center", (0.0, 0.0, 0.0)), *pos, **kw)
        return build(mass, *pos, **kw)
    except ValueError as exc:
        head = str(exc).split(":", 1)[0]
        raise F.FieldError(f"{path}.{exc}" if head in schema else f"{path}: {exc}") from None


def mass_properties(m, path):
    """The mass properties of a table with ``inertia`` (kg m^2: three moments or a 3x3 tensor)
    or ``parts`` (a list of part tables, summed with the parallel-axis theorem): ``(inertia,
    body)`` with the whole vehicle's (3, 3) inertia about its centre of mass in body axes, and
    the :class:`polhode.mass.Body` of the parts (None for ``inertia``); ``(None, None)`` when
    neither is given."""
    if "inertia" in m and "parts" in m:
        raise F.FieldError(f"{path}: give 'inertia' or 'parts', not both")
    if "inertia" in m:
        try:
            return _validate.inertia_tensor(m["inertia"], f"{path}.inertia"), None
        except ValueError as exc:
            raise F.FieldError(str(exc)) from None
    if "parts" not in m:
        return None, None
    raw = m["parts"]
    if isinstance(raw, dict):
        raw = [raw]
    if not isinstance(raw, list) or not raw:
        raise F.FieldError(f"{path}.parts: expected a non-empty list of tables "
                           f"([[{path}.parts]])")
    body = M.Body(tuple(part(d, f"{path}.parts[{i}]") for i, d in enumerate(raw)))
    try:
        _validate.inertia_tensor(body.inertia, f"{path}.parts")
    except ValueError as exc:
        raise F.FieldError(f"{exc} (all the mass lies on a line?)") from None
    return body.inertia, body


def fuel_ball(d, path, *, rate=True):
    """A fuel-ball table: ``inertia`` J (kg m^2), ``viscosity`` Delta (N m s), both required
    and > 0, and (where ``rate``) the initial fuel rate relative to the body (rad/s); a dict of
    those keys."""
    schema = FUEL_BALL if rate else {k: v for k, v in FUEL_BALL.items() if k != "rate"}
    return F.section(d, path, schema, required=("inertia", "viscosity"))


def orbit(d, path):
    """A circular-orbit table: exactly one of ``altitude``, ``radius`` (m or ``"700km"``) or
    ``mean_motion`` (rad/s), and ``mu`` (m^3/s^2, Earth's by default) and ``planet_radius``
    (m, Earth's equatorial radius by default); ``{"radius", "mu", "planet_radius"}``, the
    orbit clear of the planet."""
    o = F.section(d, path, ORBIT)
    given = [k for k in ("altitude", "radius", "mean_motion") if k in o]
    if len(given) != 1:
        raise F.FieldError(f"{path}: give exactly one of 'altitude', 'radius' (m or '700km') or "
                           f"'mean_motion' (rad/s), got {given or 'none'}")
    mu = o.get("mu", MU_EARTH)
    pr = o.get("planet_radius", R_EARTH)
    if pr < 0:
        raise F.FieldError(f"{path}.planet_radius: must be >= 0, got {pr:g}")
    if "altitude" in o:
        radius, key = pr + o["altitude"], f"{path}.altitude"
    elif "radius" in o:
        radius, key = o["radius"], f"{path}.radius"
    else:
        if not o["mean_motion"] > 0:
            raise F.FieldError(f"{path}.mean_motion: must be > 0, got {o['mean_motion']:g} rad/s")
        radius, key = (mu / o["mean_motion"] ** 2) ** (1.0 / 3.0), f"{path}.mean_motion"
    if not np.isfinite(radius):
        raise F.FieldError(f"{key}: the orbit radius {radius:g} m is not finite")
    try:
        check_clear_of_planet(radius, pr, key)
    except ValueError as exc:
        raise F.FieldError(str(exc)) from None
    return {"radius": radius, "mu": mu, "planet_radius": pr}
