"""The TOML tables that describe a spacecraft, one reader each, shared by both kinds of file.

A scenario file (:mod:`polhode.scenario`, ``polhode simulate``) and a spacecraft description
(:mod:`polhode.assessment.description`, ``polhode report``) describe the same things with the
same tables, read by the same functions here: the mass properties (an inertia tensor or a list of
parts), the fuel-ball damper, the circular orbit and the devices of the model interface (each
device class declares its own array of tables, :func:`devices`). Each reader checks every key
with the field readers of :mod:`polhode.toml_fields` and raises
:class:`~polhode.toml_fields.FieldError` naming the key path (``orbit.altitude: ...``).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import fields
from typing import Any

import numpy as np

from . import _validate
from . import mass as M
from . import toml_fields as F
from .constants import J2_EARTH, MU_EARTH, R_EARTH
from .models.gravity_gradient import CircularOrbit
from .models.interface import advertised_devices, file_device, file_devices
from .models.kepler import ORBIT_KEYS, KeplerOrbit, orbit_size_and_shape

#: How the values of a device's table are read (:attr:`polhode.models.interface.Model.file_fields`).
DEVICE_KINDS = {"number": F.number, "vector": F.vec3, "angle": F.angle, "rate": F.rate,
                "inertia": F.inertia}


def device_tables():
    """The names of the devices' arrays of tables (``pendulum_dampers``, ...): those of the
    classes defined so far and those that installed packages offer through the entry points
    of :data:`polhode.models.interface.ENTRY_POINT_GROUP` (not imported). Computed when asked,
    so that a device defined or installed after polhode was imported is in it."""
    return tuple(dict.fromkeys([*file_devices(), *advertised_devices()]))


def device_class(name, path):
    """The device class of the array of tables ``name`` (at key path ``path``), or None when
    no device has it. A table that no class defined so far declares is looked up among the
    installed packages' devices, which are imported then
    (:func:`polhode.models.interface.file_device`); a package that fails to give it raises
    :class:`~polhode.toml_fields.FieldError` naming ``path``."""
    try:
        return file_device(name)
    except ValueError as exc:
        raise F.FieldError(f"{path}: {str(exc).removeprefix(f'{name}: ')}") from None


def unknown_key(table, own, prefix=""):
    """The first key of ``table`` (a parsed TOML table at key path ``prefix``) that is neither
    one of ``own`` (the table's own keys) nor a device's array of tables, looked up when the
    file is read (:func:`device_class`: a device defined after polhode was imported, or
    offered by an installed package, is one); None when every key is known."""
    for k in table:
        if k not in own and device_class(k, f"{prefix}.{k}" if prefix else k) is None:
            return k
    return None


def _schema(cls):
    """The readers of the fields of device class ``cls``, from its ``file_fields``."""
    names = {f.name for f in fields(cls)}
    schema = {}
    for k, kind in cls.file_fields.items():
        if k not in names:
            raise ValueError(f"{cls.__name__}.file_fields: {k!r} is not a field of "
                             f"{cls.__name__} (its fields: {sorted(names)})")
        if kind not in DEVICE_KINDS:
            raise ValueError(f"{cls.__name__}.file_fields[{k!r}]: unknown kind {kind!r}; "
                             f"expected one of {list(DEVICE_KINDS)}")
        schema[k] = DEVICE_KINDS[kind]
    return schema


def devices(table, prefix, plain=()):
    """The devices of the model interface in ``table`` (a parsed TOML table), in the file's
    order: each ``[[<prefix>.<file_table>]]`` array builds its class (:func:`device_class`:
    defined, or offered by an installed package). Keys in ``plain`` (the table's own keys) are
    never devices. Returns ``(devices, paths)``, the key path of each
    (``spacecraft.pendulum_dampers[0]``)."""
    out, paths = [], []
    known = file_devices()
    # the installed packages' tables are read (one scan of their metadata) only for a key that
    # no class defined so far declares
    offered = advertised_devices() if any(k not in known and k not in plain
                                          for k in table) else {}
    for name in (k for k in table if k not in plain):
        path = f"{prefix}.{name}" if prefix else name
        cls = known.get(name) or (device_class(name, path) if name in offered else None)
        if cls is None:
            continue
        built = F.array_of_tables(table[name], path, _schema(cls), cls.required_fields(), cls)
        out += built
        paths += [f"{path}[{i}]" for i in range(len(built))]
    return out, paths


def _orientation(v, path):
    if isinstance(v, list) and v and isinstance(v[0], list):
        return F.list_of(v, path, F.vec3, 3)
    return F.list_of(v, path, F.number, 4)


_PART_COMMON = {"type": F.string, "name": F.string, "mass": F.number, "center": F.vec3,
                "orientation": _orientation}
_PART_TYPES: dict[str, tuple[dict[str, Any], Callable[..., Any]]] = {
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
         "semi_major_axis": F.orbit_length, "perigee_altitude": F.orbit_length,
         "apogee_altitude": F.orbit_length, "eccentricity": F.number,
         "true_anomaly": F.angle, "inclination": F.angle, "raan": F.angle,
         "argument_of_perigee": F.angle, "j2": lambda v, path: _j2(v, path),
         "mu": F.positive, "planet_radius": F.parse_length}


def _j2(v, path):
    """``j2 = true`` (the Earth's J2), ``false`` (none) or a non-negative number."""
    if isinstance(v, bool):
        return J2_EARTH if v else 0.0
    return F.nonnegative(v, path)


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
    """An orbit table. Its size and shape (:func:`polhode.models.kepler.orbit_size_and_shape`,
    the rule the command line follows too): a circular orbit by exactly one of ``altitude``,
    ``radius``, ``semi_major_axis`` (m or ``"700km"``) or ``mean_motion`` (rad/s); an elliptic
    one by ``perigee_altitude`` with ``eccentricity``, ``perigee_altitude`` with
    ``apogee_altitude``, or ``semi_major_axis`` (or ``mean_motion``) with ``eccentricity``
    (0 <= e <= 0.999), the perigee above the planet's surface. ``altitude`` and ``radius`` are a
    circular orbit's: refused with a nonzero eccentricity. Optionally ``true_anomaly`` at
    t = 0 (an angle, default 0: perigee). ``j2`` (true: the Earth's; or a number) adds the
    secular drift of the orbit plane, with ``inclination``, ``raan`` and ``argument_of_perigee``
    (angles) placing the orbit in the planet's equatorial frame. ``mu`` (m^3/s^2, Earth's by
    default) and ``planet_radius`` (m, Earth's equatorial radius by default). Returns
    ``{"radius" (the semi-major axis), "mu", "planet_radius", "eccentricity", "true_anomaly",
    "inclination", "raan", "argument_of_perigee", "j2"}``."""
    o = F.section(d, path, ORBIT)
    mu = o.get("mu", MU_EARTH)
    pr = o.get("planet_radius", R_EARTH)
    if pr < 0:
        raise F.FieldError(f"{path}.planet_radius: must be >= 0, got {pr:g}")
    nu0 = o.get("true_anomaly", 0.0)
    given = {k: o[k] for k in ORBIT_KEYS if k in o}
    try:
        radius, e = orbit_size_and_shape(given, pr, mu, {"table": path,
                                                          **{k: f"{path}.{k}" for k in ORBIT_KEYS}})
    except ValueError as exc:
        raise F.FieldError(str(exc)) from None
    inc = o.get("inclination", 0.0)
    if not 0.0 <= inc <= np.pi:
        raise F.FieldError(f"{path}.inclination: in [0, 180] deg, got {np.degrees(inc):g} deg")
    return {"radius": radius, "mu": mu, "planet_radius": pr, "eccentricity": e,
            "true_anomaly": nu0, "inclination": inc, "raan": o.get("raan", 0.0),
            "argument_of_perigee": o.get("argument_of_perigee", 0.0), "j2": o.get("j2", 0.0)}


def make_orbit(o):
    """The :class:`~polhode.CircularOrbit` (e = 0) or :class:`~polhode.KeplerOrbit` of a parsed
    orbit table (:func:`orbit`)."""
    if o.get("eccentricity", 0.0) > 0.0 or o.get("j2", 0.0) > 0.0:
        return KeplerOrbit(o["radius"], o.get("eccentricity", 0.0), o.get("true_anomaly", 0.0),
                           o["mu"], o["planet_radius"], o.get("inclination", 0.0),
                           o.get("raan", 0.0), o.get("argument_of_perigee", 0.0),
                           o.get("j2", 0.0))
    return CircularOrbit(o["radius"], o["mu"], o["planet_radius"])
