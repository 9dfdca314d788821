"""``polhode stability``: quick answers from the analytic criteria of :mod:`polhode.stability`.

Sub-commands (each prints a short verdict with numbers and units, or ``--json``)::

    polhode stability spin --inertia 10,30,20 --axis 3 --rate 60rpm
    polhode stability dual-spin --inertia 10,30,20 --axis 3 --rate 60rpm --rotor-inertia 2
    polhode stability gravity-gradient --inertia 300,400,200 --altitude 700km
    polhode stability constant-torque --inertia 10,10,15 --rate 5 --torque 1e-3
    polhode stability spin --spacecraft cubesat.toml --rate 5rpm     # inertia from a file

Rates take units (``60rpm``, ``30deg/s``; a bare number is rad/s); a negative one is typed as
it reads (``--rate -60rpm``). The JSON layout is documented in ``docs/report.md``: an envelope
``{"schema", "command", "input", ...}`` around the results' ``to_dict()``. Malformed options
(axis not 1-3, an unreadable inertia list, an unknown unit) are argparse errors naming the
option (exit status 2); physically impossible values raise ``ValueError`` naming the option
(exit status 2 through ``polhode.cli.main``).
"""
from __future__ import annotations

import argparse
import json
import re
from typing import Any

import numpy as np

from .. import units

SCHEMA = "polhode-stability/1"

#: Parameter names of polhode.stability -> the CLI options they come from.
_OPTIONS = {"inertia": "--inertia", "axis": "--axis", "rate": "--rate",
            "rotor_inertia": "--rotor-inertia", "rotor_rate": "--rotor-speed",
            "orbit_radius": "--radius/--semi-major-axis", "mean_motion": "--mean-motion",
            "mu": "--mu",
            "planet_radius": "--planet-radius",
            "torque": "--torque", "wheel_momentum": "--wheel-momentum", "e": "--eccentricity"}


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


def orbit_length_arg(text):
    """An orbit radius or altitude: as :func:`length_arg`, a bare number under 100 km refused
    (the rule of files, :func:`polhode.toml_fields.orbit_length`)."""
    from ..toml_fields import orbit_length
    try:
        return orbit_length(text, "length")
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


def number_arg(text):
    """Any finite number."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not np.isfinite(x):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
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


# ------------------------------------------------------------------------------ --spacecraft
def _file_values(path):
    """What a spacecraft file (``polhode report``'s) or a scenario file (``polhode
    simulate``'s, recognised by its ``[spacecraft]`` table) says about the options: a dict of
    ``inertia`` (principal moments, polhode's numbering), ``axis``, ``rate``,
    ``rotor_inertia``, ``rotor_speed`` and ``orbit`` where the file gives them."""
    import tomllib

    from ..mass import principal
    from ..toml_fields import read_text
    text = read_text(path, "spacecraft or scenario file", ValueError)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: TOML syntax error: {exc}") from None
    if "spacecraft" not in doc:
        from ..report import loads
        d = loads(text, str(path))
        if d.moments is None:
            raise ValueError(f"--spacecraft: {path} has no [mass] table")
        orbit = None if d.orbit is None else {"orbit_radius": d.orbit["radius"],
                                               "planet_radius": d.orbit["planet_radius"],
                                               "mu": d.orbit["mu"],
                                               "eccentricity": d.orbit.get("eccentricity",
                                                                           0.0)}
        return {"inertia": [float(x) for x in d.moments], "axis": d.spin_axis,
                "rate": d.spin_rate, "rotor_inertia": d.rotor_inertia,
                "rotor_speed": d.rotor_speed, "orbit": orbit}
    from ..models.kepler import KeplerOrbit
    from ..scenario import loads as scenario_loads
    from ..spacecraft import GravityGradient
    sc = scenario_loads(text, str(path))
    craft = sc.spacecraft
    p = principal(craft.inertia)
    w = np.asarray(sc.omega0, dtype=float)
    out: dict[str, Any] = {"inertia": [float(x) for x in p.moments], "axis": None,
                           "rate": None, "rotor_inertia": None, "rotor_speed": None,
                           "orbit": None}
    if np.linalg.norm(w) > 0.0:
        k = p.nearest(w)
        out["axis"], out["rate"] = k + 1, float(p.C_BP[:, k] @ w)
    if len(craft.wheels) == 1:
        wheel = craft.wheels[0]
        out["rotor_inertia"], out["rotor_speed"] = wheel.inertia, wheel.speed
        if out["axis"] is None:
            out["axis"] = p.nearest(wheel.axis) + 1
    for tq in craft.torques:
        if isinstance(tq, GravityGradient):
            o = tq.orbit
            a = o.semi_major_axis if isinstance(o, KeplerOrbit) else o.radius
            out["orbit"] = {"orbit_radius": a, "planet_radius": o.planet_radius, "mu": o.mu,
                            "eccentricity": float(getattr(o, "eccentricity", 0.0))}
    return out


_FILLED = {"inertia": "--inertia", "axis": "--axis", "rate": "--rate",
           "rotor_inertia": "--rotor-inertia", "rotor_speed": "--rotor-speed"}


def _resolve(args, required=()):
    """Fill the options not typed from ``--spacecraft FILE`` (typed options win), then check
    that each of ``required`` has a value. Returns the file's orbit (or None)."""
    found = _file_values(args.spacecraft) if getattr(args, "spacecraft", None) else {}
    for key in _FILLED:
        if hasattr(args, key) and getattr(args, key) is None and found.get(key) is not None:
            setattr(args, key, found[key])
    for key in required:
        if getattr(args, key) is None:
            where = "" if not found else f" (the file {args.spacecraft} does not give one)"
            raise ValueError(f"{_FILLED[key]}: required{where}")
    return found.get("orbit")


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
    _resolve(args, ("inertia", "rate"))
    axes = [args.axis] if args.axis else [1, 2, 3]
    results = [_call(principal_spin, args.inertia, a, args.rate) for a in axes]
    payload = {"schema": SCHEMA, "command": "spin",
               "input": {"inertia": args.inertia, "axes": axes, "rate": args.rate},
               "results": [r.to_dict() for r in results]}
    return _emit(args, payload, "\n".join(repr(r) for r in results))


def cmd_dual_spin(args):
    from ..stability import dual_spin
    _resolve(args, ("inertia", "axis", "rate", "rotor_inertia"))
    r = _call(dual_spin, args.inertia, args.axis, args.rate, args.rotor_inertia)
    point = None if args.rotor_speed is None else _call(r.at, args.rotor_speed)
    payload = {"schema": SCHEMA, "command": "dual-spin",
               "input": {"inertia": args.inertia, "axis": args.axis, "rate": args.rate,
                         "rotor_inertia": args.rotor_inertia, "rotor_speed": args.rotor_speed},
               "result": r.to_dict(), "at": None if point is None else point.to_dict()}
    text = repr(r) + ("" if point is None else "\n" + repr(point))
    return _emit(args, payload, text)


#: The orbit options and the keys of :func:`polhode.models.kepler.orbit_size_and_shape`.
_ORBIT_OPTIONS = {"altitude": "--altitude", "radius": "--radius",
                  "semi_major_axis": "--semi-major-axis", "mean_motion": "--mean-motion",
                  "perigee_altitude": "--perigee-altitude", "apogee_altitude": "--apogee-altitude",
                  "eccentricity": "--eccentricity"}


def _orbit(args, from_file=None):
    """The orbit of the options (the rule of files, :func:`polhode.models.kepler.
    orbit_size_and_shape`), or of the ``--spacecraft`` file where none is typed: ``(orbit,
    a, e)``, ``orbit`` the keyword arguments of the circular analysis (``orbit_radius`` the
    semi-major axis, or ``mean_motion``; and ``planet_radius``), ``a`` the semi-major axis (m),
    ``e`` the eccentricity (0: circular)."""
    from ..constants import MU_EARTH, R_EARTH
    from ..models.kepler import orbit_size_and_shape
    typed = {k: getattr(args, k, None) for k in _ORBIT_OPTIONS}
    sizes = [k for k, v in typed.items() if v is not None and k != "eccentricity"]
    if not sizes:
        if from_file is None:
            raise ValueError("--altitude/--radius/--mean-motion/--perigee-altitude/"
                             "--semi-major-axis: give the orbit (or an [orbit] in the "
                             "--spacecraft file)")
        if args.mu is None:
            args.mu = from_file["mu"]
        e = from_file.get("eccentricity", 0.0) if args.eccentricity is None \
            else args.eccentricity
        planet = from_file["planet_radius"]
        a, e = orbit_size_and_shape({"semi_major_axis": from_file["orbit_radius"],
                                     "eccentricity": e}, planet, args.mu,
                                    {"semi_major_axis": f"the orbit of {args.spacecraft}",
                                     "eccentricity": "--eccentricity"
                                     if args.eccentricity is not None
                                     else f"{args.spacecraft}: orbit.eccentricity"})
        return {"orbit_radius": a, "planet_radius": planet}, a, e
    planet = R_EARTH if args.planet_radius is None else args.planet_radius
    mu = MU_EARTH if args.mu is None else args.mu
    a, e = orbit_size_and_shape(typed, planet, mu, _ORBIT_OPTIONS)
    if args.mean_motion is not None:
        return {"mean_motion": args.mean_motion}, a, e
    return {"orbit_radius": a, "planet_radius": planet}, a, e


def cmd_gravity_gradient(args):
    from ..constants import MU_EARTH
    from ..stability import gravity_gradient, gravity_gradient_orientations
    orbit, a, e = _orbit(args, _resolve(args, ("inertia",)))
    mu = MU_EARTH if args.mu is None else args.mu
    r = _call(gravity_gradient, args.inertia, mu=mu, **orbit)
    ranked = _call(gravity_gradient_orientations, args.inertia, mu=mu, **orbit)
    best = ranked.best
    given = {k: getattr(args, k) for k in _ORBIT_OPTIONS if getattr(args, k, None) is not None}
    payload = {"schema": SCHEMA, "command": "gravity-gradient",
               "input": {"inertia": args.inertia, "mu": mu, **orbit,
                         "semi_major_axis": a, "eccentricity": e, "given": given},
               "result": r.to_dict(), "best_orientation": best.to_dict()}
    if args.orientations:
        payload["orientations"] = ranked.to_dict()["entries"]
    text = repr(r) + (f"\n  best orientation (slide 59): {best.label}: {best.result.region}, "
                      f"{best.result.verdict}")
    if e > 0.0:
        text += (f"\n  (above: the circular orbit of the same semi-major axis, {a / 1e3:.6g} km; "
                 f"below: the orbit of eccentricity {e:g})")
    if args.orientations:
        text += "\n" + repr(ranked)
    if args.wheel_momentum is not None:
        from ..stability import minimum_bias, momentum_bias
        mb = _call(momentum_bias, args.inertia, args.wheel_momentum, mu=mu, **orbit)
        mn = _call(minimum_bias, args.inertia, mu=mu, **orbit)
        payload["momentum_bias"] = mb.to_dict()
        payload["minimum_bias"] = mn.to_dict()
        text += "\n" + repr(mb) + "\n" + repr(mn)
    if e > 0.0:
        from ..stability import roll_yaw_elliptic
        ry = _call(roll_yaw_elliptic, e, inertia=r.moments)
        payload["elliptic"] = {
            "e": ry.e, "k1": ry.k1, "k3": ry.k3, "K": ry.K, "verdict": ry.verdict,
            "roll_yaw_verdict": ry.roll_yaw_verdict, "motion": ry.motion,
            "pitch": ry.pitch.to_dict(),
            "roll_yaw_multipliers": None if ry.multipliers is None
            else [[float(z.real), float(z.imag)] for z in ry.multipliers],
            "notes": list(ry.notes)}
        text += "\n" + repr(ry)
        if not ry.pitch.found:
            text += "\n" + repr(ry.pitch)
    return _emit(args, payload, text)


def cmd_constant_torque(args):
    from ..stability import constant_torque
    _resolve(args, ("inertia", "rate"))
    r = _call(constant_torque, args.inertia, args.rate, args.torque)
    payload = {"schema": SCHEMA, "command": "constant-torque",
               "input": {"inertia": args.inertia, "rate": args.rate, "torque": args.torque},
               "result": r.to_dict()}
    return _emit(args, payload, repr(r))


# ------------------------------------------------------------------------------ parser
def _common(p, *, axis, axis_required=True):
    p.add_argument("--inertia", type=inertia_arg,
                   help="principal moments I1,I2,I3 in kg m^2 (e.g. 10,30,20), or nine values "
                        "of a tensor in body axes")
    p.add_argument("--spacecraft", metavar="FILE",
                   help="read the inertia (and, where not typed, the spin axis and rate, the "
                        "rotor and the orbit) from a spacecraft file (polhode report) or a "
                        "scenario file (polhode simulate)")
    if axis:
        p.add_argument("--axis", type=axis_arg,
                       help="principal axis 1, 2 or 3, axis k the one nearest body axis k" +
                            ("" if axis_required else " (default: all three)"))
    p.add_argument("--json", action="store_true", help="print JSON (see docs/report.md)")


def register(subparsers):
    """Add ``stability`` and its sub-commands to an ``argparse`` sub-parser collection."""
    st = subparsers.add_parser(
        "stability", help="quick analytic stability answers (spin, dual spin, gravity "
                          "gradient, constant torque)",
        description="Analytic stability criteria of the lecture (slides 25-59). Rates take "
                    "units (60rpm, 30deg/s, bare numbers are rad/s); negative values are typed "
                    "as they read (--rate -60rpm).")
    sub = st.add_subparsers(dest="stability_command", metavar="PROBLEM", required=True)

    p = sub.add_parser("spin", help="torque-free spin about a principal axis (slides 25-29)")
    _common(p, axis=True, axis_required=False)
    p.add_argument("--rate", type=rate_arg, help="spin rate n, e.g. 60rpm")
    p.set_defaults(func=cmd_spin)

    p = sub.add_parser("dual-spin", help="stable rotor-speed ranges of a dual spinner "
                                         "(slides 31-38)")
    _common(p, axis=True)
    p.add_argument("--rate", type=rate_arg, help="body spin rate n, e.g. 60rpm")
    p.add_argument("--rotor-inertia", type=positive_arg,
                   help="rotor axial moment I_R, kg m^2 (part of I_axis)")
    p.add_argument("--rotor-speed", type=rate_arg,
                   help="also evaluate both verdicts at this rotor speed (relative to the body)")
    p.set_defaults(func=cmd_dual_spin)

    p = sub.add_parser("gravity-gradient", help="gravity-gradient stability on a circular "
                                                "or elliptic orbit, principal axes along the "
                                                "orbit frame (slides 47-59)",
                       description="The orbit: one of --altitude, --radius, --semi-major-axis "
                                   "or --mean-motion (circular); --perigee-altitude with "
                                   "--eccentricity, --perigee-altitude with --apogee-altitude, "
                                   "or --semi-major-axis with --eccentricity (elliptic; the "
                                   "rule of the [orbit] table of files). --altitude and "
                                   "--radius are a circular orbit's.")
    _common(p, axis=False)
    p.add_argument("--altitude", type=orbit_length_arg,
                   help="circular orbit altitude, e.g. 700km (Earth; a bare number is m); for "
                        "an elliptic orbit give --perigee-altitude or --semi-major-axis with "
                        "--eccentricity")
    p.add_argument("--radius", type=orbit_length_arg,
                   help="circular orbit radius, e.g. 7078km (a bare number is m)")
    p.add_argument("--mean-motion", type=rate_arg,
                   help="orbit rate n, e.g. 0.001 (rad/s); with --eccentricity the mean motion")
    p.add_argument("--perigee-altitude", type=orbit_length_arg,
                   help="elliptic orbit: the perigee altitude, with --eccentricity or "
                        "--apogee-altitude")
    p.add_argument("--apogee-altitude", type=orbit_length_arg,
                   help="elliptic orbit: the apogee altitude, with --perigee-altitude")
    p.add_argument("--semi-major-axis", type=orbit_length_arg,
                   help="elliptic orbit: the semi-major axis a, with --eccentricity (alone: a "
                        "circular orbit of radius a)")
    p.add_argument("--mu", type=positive_arg, help="gravitational parameter, m^3/s^2 "
                                                   "(default Earth's)")
    p.add_argument("--planet-radius", type=length_arg,
                   help="planet radius for the altitudes, and that the orbit (its perigee) "
                        "must clear (default Earth's equatorial radius)")
    p.add_argument("--orientations", action="store_true",
                   help="also list all 24 alignments with the orbit frame, best first")
    p.add_argument("--wheel-momentum", type=number_arg, metavar="H",
                   help="also judge a constant-speed pitch wheel of momentum H (N m s) along "
                        "axis 2 (negative: along the orbit normal), and the minimum bias")
    p.add_argument("--eccentricity", type=number_arg, metavar="E",
                   help="the orbit's eccentricity, 0 <= E <= 0.999, with --perigee-altitude, "
                        "--semi-major-axis or --mean-motion (or a --spacecraft file's orbit); "
                        "E > 0 adds the pitch and roll-yaw Floquet verdicts about the periodic "
                        "pitch libration on that orbit (the circular analysis is then the "
                        "circular orbit's of the same semi-major axis)")
    p.set_defaults(func=cmd_gravity_gradient)

    p = sub.add_parser("constant-torque", help="axisymmetric spinner under a constant "
                                               "transverse torque (slides 40-46)")
    _common(p, axis=False)
    p.add_argument("--rate", type=rate_arg, help="spin rate n about axis 3")
    p.add_argument("--torque", type=torque_arg, required=True,
                   help="M1 in N m along body axis 1, or M1,M2,0")
    p.set_defaults(func=cmd_constant_torque)
    return st
