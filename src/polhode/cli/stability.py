"""``polhode stability``: quick answers from the analytic criteria of :mod:`polhode.stability`.

Sub-commands (each prints a short verdict with numbers and units, or ``--json``)::

    polhode stability spin --inertia 10,30,20 --axis 3 --rate 60rpm
    polhode stability dual-spin --inertia 10,30,20 --axis 3 --rate 60rpm --rotor-inertia 2
    polhode stability gravity-gradient --inertia 300,400,200 --altitude 700km
    polhode stability constant-torque --inertia 10,10,15 --rate 5 --torque 1e-3

Rates take units (``60rpm``, ``30deg/s``; a bare number is rad/s); write a negative one as
``--rate=-60rpm``. The JSON layout is documented in ``docs/report.md``: an envelope
``{"schema", "command", "input", ...}`` around the results' ``to_dict()``. Malformed options
(axis not 1-3, an unreadable inertia list, an unknown unit) are argparse errors naming the
option (exit status 2); physically impossible values raise ``ValueError`` naming the option
(exit status 2 through ``polhode.cli.main``).
"""
from __future__ import annotations

import argparse
import json
import re

from .. import units

SCHEMA = "polhode-stability/1"

#: Parameter names of polhode.stability -> the CLI options they come from.
_OPTIONS = {"inertia": "--inertia", "axis": "--axis", "rate": "--rate",
            "rotor_inertia": "--rotor-inertia", "rotor_rate": "--rotor-speed",
            "orbit_radius": "--radius/--altitude", "mean_motion": "--mean-motion", "mu": "--mu",
            "torque": "--torque"}


# ------------------------------------------------------------------------------ option types
def _numbers(text, what):
    parts = [p for p in re.split(r"[,\s]+", text.strip()) if p]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    return values


def inertia_arg(text):
    """``"10,30,20"`` (principal moments) or nine values (a 3x3 tensor, row by row), kg m^2."""
    what = ("3 comma-separated principal moments in kg m^2 (e.g. 10,30,20) or 9 values of a "
            "3x3 tensor")
    values = _numbers(text, what)
    if len(values) == 3:
        return values
    if len(values) == 9:
        return [values[0:3], values[3:6], values[6:9]]
    raise argparse.ArgumentTypeError(f"expected {what}, got {len(values)} values ({text!r})")


def axis_arg(text):
    """A principal-axis number 1, 2 or 3."""
    if text.strip() not in ("1", "2", "3"):
        raise argparse.ArgumentTypeError(f"expected a principal-axis number 1, 2 or 3, got "
                                         f"{text!r}")
    return int(text)


def _reason(exc):
    """A ValueError message without its leading ``name:`` (argparse names the option)."""
    return str(exc).split(": ", 1)[-1]


def rate_arg(text):
    """An angular rate with an optional unit (``60rpm``, ``2 rad/s``, ``30deg/s``) -> rad/s."""
    try:
        return units.parse_rate(text, "rate")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(_reason(exc)) from None


def length_arg(text):
    """A length: a number in m or ``700km`` -> m."""
    from ..toml_fields import parse_length
    try:
        return parse_length(text, "length")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(_reason(exc)) from None


def positive_arg(text):
    """A number > 0."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not x > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return x


def torque_arg(text):
    """``M1`` (N m, along body axis 1) or a transverse vector ``M1,M2,0``."""
    values = _numbers(text, "a torque M1 in N m or three components M1,M2,M3")
    if len(values) == 1:
        return values[0]
    if len(values) == 3:
        return values
    raise argparse.ArgumentTypeError(f"expected 1 or 3 values (N m), got {len(values)} "
                                     f"({text!r})")


# ------------------------------------------------------------------------------ commands
def _call(fn, *args, **kwargs):
    """Call a stability function; a ValueError is re-raised naming the CLI option."""
    try:
        return fn(*args, **kwargs)
    except ValueError as exc:
        msg = str(exc)
        head, sep, rest = msg.partition(": ")
        names = [h.strip() for h in head.split(",")]
        if sep and all(n in _OPTIONS for n in names):
            msg = ", ".join(_OPTIONS[n] for n in names) + ": " + rest
        raise ValueError(msg) from None


def _emit(args, payload, text):
    if args.json:
        print(json.dumps(payload, indent=2, allow_nan=False))
    else:
        print(text)
    return 0


def cmd_spin(args):
    from ..stability import principal_spin
    axes = [args.axis] if args.axis else [1, 2, 3]
    results = [_call(principal_spin, args.inertia, a, args.rate) for a in axes]
    payload = {"schema": SCHEMA, "command": "spin",
               "input": {"inertia": args.inertia, "axes": axes, "rate": args.rate},
               "results": [r.to_dict() for r in results]}
    return _emit(args, payload, "\n".join(repr(r) for r in results))


def cmd_dual_spin(args):
    from ..stability import dual_spin
    r = _call(dual_spin, args.inertia, args.axis, args.rate, args.rotor_inertia)
    point = None if args.rotor_speed is None else _call(r.at, args.rotor_speed)
    payload = {"schema": SCHEMA, "command": "dual-spin",
               "input": {"inertia": args.inertia, "axis": args.axis, "rate": args.rate,
                         "rotor_inertia": args.rotor_inertia, "rotor_speed": args.rotor_speed},
               "result": r.to_dict(), "at": None if point is None else point.to_dict()}
    text = repr(r) + ("" if point is None else "\n" + repr(point))
    return _emit(args, payload, text)


def _orbit_radius(args):
    if args.altitude is not None:
        from ..constants import R_EARTH
        planet = R_EARTH if args.planet_radius is None else args.planet_radius
        return {"orbit_radius": planet + args.altitude}
    if args.radius is not None:
        return {"orbit_radius": args.radius}
    return {"mean_motion": args.mean_motion}


def cmd_gravity_gradient(args):
    from ..constants import MU_EARTH
    from ..stability import gravity_gradient, gravity_gradient_orientations
    mu = MU_EARTH if args.mu is None else args.mu
    orbit = _orbit_radius(args)
    r = _call(gravity_gradient, args.inertia, mu=mu, **orbit)
    ranked = _call(gravity_gradient_orientations, args.inertia, mu=mu, **orbit)
    best = ranked.best
    payload = {"schema": SCHEMA, "command": "gravity-gradient",
               "input": {"inertia": args.inertia, "mu": mu, **orbit},
               "result": r.to_dict(), "best_orientation": best.to_dict()}
    if args.orientations:
        payload["orientations"] = ranked.to_dict()["entries"]
    text = repr(r) + (f"\n  best orientation (slide 59): {best.label}: {best.result.region}, "
                      f"{best.result.verdict}")
    if args.orientations:
        text += "\n" + repr(ranked)
    return _emit(args, payload, text)


def cmd_constant_torque(args):
    from ..stability import constant_torque
    r = _call(constant_torque, args.inertia, args.rate, args.torque)
    payload = {"schema": SCHEMA, "command": "constant-torque",
               "input": {"inertia": args.inertia, "rate": args.rate, "torque": args.torque},
               "result": r.to_dict()}
    return _emit(args, payload, repr(r))


# ------------------------------------------------------------------------------ parser
def _common(p, *, axis, axis_required=True):
    p.add_argument("--inertia", type=inertia_arg, required=True,
                   help="principal moments I1,I2,I3 in kg m^2 (e.g. 10,30,20)")
    if axis:
        p.add_argument("--axis", type=axis_arg, required=axis_required,
                       help="principal axis 1, 2 or 3" + ("" if axis_required else
                                                          " (default: all three)"))
    p.add_argument("--json", action="store_true", help="print JSON (see docs/report.md)")


def register(subparsers):
    """Add ``stability`` and its sub-commands to an ``argparse`` sub-parser collection."""
    st = subparsers.add_parser(
        "stability", help="quick analytic stability answers (spin, dual spin, gravity "
                          "gradient, constant torque)",
        description="Analytic stability criteria of the lecture (slides 25-59). Rates take "
                    "units (60rpm, 30deg/s, bare numbers are rad/s); write negative values as "
                    "--rate=-60rpm.")
    sub = st.add_subparsers(dest="stability_command", metavar="PROBLEM", required=True)

    p = sub.add_parser("spin", help="torque-free spin about a principal axis (slides 25-29)")
    _common(p, axis=True, axis_required=False)
    p.add_argument("--rate", type=rate_arg, required=True, help="spin rate n, e.g. 60rpm")
    p.set_defaults(func=cmd_spin)

    p = sub.add_parser("dual-spin", help="stable rotor-speed ranges of a dual spinner "
                                         "(slides 31-38)")
    _common(p, axis=True)
    p.add_argument("--rate", type=rate_arg, required=True, help="body spin rate n, e.g. 60rpm")
    p.add_argument("--rotor-inertia", type=positive_arg, required=True,
                   help="rotor axial moment I_R, kg m^2 (part of I_axis)")
    p.add_argument("--rotor-speed", type=rate_arg,
                   help="also evaluate both verdicts at this rotor speed (relative to the body)")
    p.set_defaults(func=cmd_dual_spin)

    p = sub.add_parser("gravity-gradient", help="gravity-gradient stability on a circular "
                                                "orbit, principal axes along the orbit frame "
                                                "(slides 47-59)")
    _common(p, axis=False)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--altitude", type=length_arg, help="orbit altitude, e.g. 700km (Earth)")
    g.add_argument("--radius", type=length_arg, help="orbit radius, e.g. 7078km")
    g.add_argument("--mean-motion", type=rate_arg, help="orbit rate n, e.g. 0.001 (rad/s)")
    p.add_argument("--mu", type=positive_arg, help="gravitational parameter, m^3/s^2 "
                                                   "(default Earth's)")
    p.add_argument("--planet-radius", type=length_arg,
                   help="planet radius for --altitude (default Earth's equatorial radius)")
    p.add_argument("--orientations", action="store_true",
                   help="also list all 24 alignments with the orbit frame, best first")
    p.set_defaults(func=cmd_gravity_gradient)

    p = sub.add_parser("constant-torque", help="axisymmetric spinner under a constant "
                                               "transverse torque (slides 40-46)")
    _common(p, axis=False)
    p.add_argument("--rate", type=rate_arg, required=True, help="spin rate n about axis 3")
    p.add_argument("--torque", type=torque_arg, required=True,
                   help="M1 in N m along body axis 1, or M1,M2,0")
    p.set_defaults(func=cmd_constant_torque)
    return st
