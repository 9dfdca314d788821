"""Readers of the values in polhode's TOML files (scenario files and spacecraft descriptions).

Each reader takes the parsed value and its key path (``spacecraft.wheels[0].speed``) and returns
the value in SI, or raises :class:`FieldError` naming the path and the rule it broke. Files are
parsed as data, never executed. Rates and angles accept units (:mod:`polhode.units`), lengths
``m`` or ``km``.
"""
from __future__ import annotations

import math
import re
import warnings

from . import units


class FieldError(ValueError):
    """A value in a TOML file that cannot be used; the message names the key path (and line)."""


def type_name(v):
    return {bool: "a boolean", int: "a number", float: "a number", str: "a string",
            list: "a list", dict: "a table"}.get(type(v), type(v).__name__)


def number(v, path):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise FieldError(f"{path}: expected a number, got {type_name(v)} ({v!r})")
    return float(v)


def string(v, path):
    if not isinstance(v, str):
        raise FieldError(f"{path}: expected a string, got {type_name(v)} ({v!r})")
    return v


def rate(v, path):
    try:
        return units.parse_rate(v, path)
    except ValueError as exc:
        raise FieldError(str(exc)) from None


def angle(v, path):
    """An angle in rad from a number (rad) or text with a unit (``"30deg"``). A bare number
    beyond 2 pi in size is read as radians but warned about: it looks like degrees."""
    try:
        x = units.parse_angle(v, path)
    except ValueError as exc:
        raise FieldError(str(exc)) from None
    if not isinstance(v, str) and abs(x) > 2.0 * math.pi:
        warnings.warn(f"{path}: {v!r} has no unit and is read as {x:g} rad ({math.degrees(x):.4g} "
                      f"deg), more than a full turn; if it is in degrees write '{v!r}deg'",
                      UserWarning, stacklevel=2)
    return x


def list_of(v, path, item, n=None):
    if not isinstance(v, list):
        raise FieldError(f"{path}: expected a list, got {type_name(v)} ({v!r})")
    if n is not None and len(v) != n:
        raise FieldError(f"{path}: expected {n} values, got {len(v)}")
    return [item(x, f"{path}[{i}]") for i, x in enumerate(v)]


def vec3(v, path):
    return list_of(v, path, number, 3)


def rates3(v, path):
    return list_of(v, path, rate, 3)


def inertia(v, path):
    if isinstance(v, list) and v and isinstance(v[0], list):
        return list_of(v, path, vec3, 3)
    return vec3(v, path)


def table(v, path):
    return list_of(v, path, lambda row, p: list_of(row, p, number, 2))


def rate_or_table(v, path):
    return table(v, path) if isinstance(v, list) else rate(v, path)


def section(d, path, schema, required=()):
    """Check the keys of table ``d`` against ``schema`` (key -> parser); returns parsed dict."""
    if not isinstance(d, dict):
        raise FieldError(f"{path}: expected a table, got {type_name(d)} ({d!r})")
    out = {}
    for k, v in d.items():
        p = f"{path}.{k}" if path else k
        if k not in schema:
            raise FieldError(f"{p}: unknown key; expected one of {sorted(schema)}")
        out[k] = schema[k](v, p)
    for k in required:
        if k not in d:
            p = f"{path}.{k}" if path else k
            raise FieldError(f"{p}: missing required value")
    return out


_KEY_PATH = re.compile(r"^([A-Za-z_]\w*(?:\[\d+\])?(?:\.[A-Za-z_]\w*(?:\[\d+\])?)*): (.*)$",
                       re.DOTALL)
def at(path, message):
    """``message`` (an error of a polhode object built from the table at ``path``) with its key
    path joined to ``path`` once: ``at("spacecraft.wheels[0]", "wheel.axis: ...")`` is
    ``"spacecraft.wheels[0].axis: ..."``, ``at("spacecraft", "wheels[0].inertia: ...")`` is
    ``"spacecraft.wheels[0].inertia: ..."``, never ``spacecraft.wheels[0]: wheel.axis: ...``.
    polhode's classes name themselves in their messages after their table or its singular
    (``wheel`` for ``wheels``, ``fuel_ball``, ``pendulum_damper`` for ``pendulum_dampers``): such
    a name is replaced by the key path; any other (a part of the object) is kept.

    >>> at("spacecraft.wheels[0]", "wheel.axis: a direction must have nonzero length")
    'spacecraft.wheels[0].axis: a direction must have nonzero length'
    """
    m = _KEY_PATH.match(str(message))
    if m is None:
        return f"{path}: {message}"
    key, rest = m.groups()
    head, _, tail = key.partition(".")
    table = re.sub(r"\[\d+\]$", "", path.rsplit(".", 1)[-1])     # "wheels" of "...wheels[0]"
    if table in (head, head + "s"):          # the object is the table itself
        key = tail
    return f"{path}.{key}: {rest}" if key else f"{path}: {rest}"


def array_of_tables(v, path, schema, required, build):
    if isinstance(v, dict):
        v = [v]
    if not isinstance(v, list):
        raise FieldError(f"{path}: expected a list of tables, got {type_name(v)}")
    items = []
    for i, d in enumerate(v):
        p = f"{path}[{i}]"
        args = section(d, p, schema, required)
        try:
            items.append(build(**args))
        except FieldError:
            raise
        except (ValueError, TypeError) as exc:
            raise FieldError(at(p, exc)) from None
    return items


def positive(v, path):
    x = number(v, path)
    if not x > 0:
        raise FieldError(f"{path}: must be > 0, got {v!r}")
    return x


def nonnegative(v, path):
    x = number(v, path)
    if not x >= 0:
        raise FieldError(f"{path}: must be >= 0, got {v!r}")
    return x


def boolean(v, path):
    if not isinstance(v, bool):
        raise FieldError(f"{path}: expected true or false, got {type_name(v)} ({v!r})")
    return v


_LENGTH = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(m|km)?\s*$")


def parse_length(v, path):
    """A length in m from a number (m) or text such as ``"700km"`` / ``"7.1e6 m"``.

    >>> parse_length("700km", "orbit.altitude"), parse_length(42, "x")
    (700000.0, 42.0)
    """
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise FieldError(f"{path}: expected a length (a number in m or text like "
                                  f"'700km'), got {type_name(v)} ({v!r})")
    if isinstance(v, str):
        m = _LENGTH.match(v)
        if m is None:
            raise FieldError(f"{path}: cannot read {v!r} as a length; write a number "
                                      "with an optional unit 'm' or 'km' (e.g. '700km')")
        x = float(m.group(1)) * (1000.0 if m.group(2) == "km" else 1.0)
    else:
        x = float(v)
    if not math.isfinite(x):
        raise FieldError(f"{path}: {v!r} is not finite")
    return x


#: an orbit length without a unit below this (m) is refused by :func:`orbit_length`
PLAUSIBLE_ORBIT_LENGTH = 100e3


def orbit_length(v, path):
    """An orbit radius or altitude, as :func:`parse_length`, except that a bare number (no unit)
    under 100 km is refused: it is far more likely kilometres typed without the unit
    (``altitude = 500``) than an orbit 500 m up. With a unit (``"500 m"``) any length passes.

    >>> orbit_length("700km", "orbit.altitude"), orbit_length(7.078e6, "orbit.radius")
    (700000.0, 7078000.0)
    """
    x = parse_length(v, path)
    m = _LENGTH.match(v) if isinstance(v, str) else None    # a match: parse_length has read v
    bare = m is None or m.group(2) is None
    if bare and abs(x) < PLAUSIBLE_ORBIT_LENGTH:
        raise FieldError(f"{path}: {v!r} has no unit and would be {x:g} m, implausible for an "
                         f"orbit; write '{x:g}km' for kilometres (or '{x:g} m' if metres are "
                         "meant)")
    return x


def read_text(path, what="scenario file", error=FieldError):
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
