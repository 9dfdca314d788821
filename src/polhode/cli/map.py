"""``polhode map basin | gravity-gradient | dual-spin``: stability and basin maps from the shell.

Each command writes ``<name>.npz`` (coordinates and arrays, :class:`polhode.maps.MapResult`),
optionally ``<name>.nc`` (NetCDF-3), and ``<name>.png`` into the output directory, and prints a
one-line summary. ``--scheduler ADDRESS`` runs the simulations on a Dask cluster, ``--store DIR``
makes them resumable (rerun the same command after an interruption). A progress bar is shown on
an interactive terminal unless ``--quiet``.

Use :func:`register` to add the ``map`` command to an ``argparse`` sub-parser set.
"""
from __future__ import annotations

import math
import os
import sys

from ..units import parse_rate
from .stability import orbit_length_arg


def _floats(text, name, count=None):
    try:
        vals = [float(x) for x in str(text).replace(",", " ").split()]
    except ValueError:
        raise ValueError(f"{name}: expected numbers separated by commas, got {text!r}") from None
    if count is not None and len(vals) != count:
        raise ValueError(f"{name}: expected {count} numbers, got {text!r}")
    return vals


def _resolution(text):
    vals = _floats(text, "--resolution")
    if len(vals) not in (1, 2) or any(v != int(v) for v in vals):
        raise ValueError(f"--resolution: expected N or NX,NY (integers), got {text!r}")
    return int(vals[0]) if len(vals) == 1 else (int(vals[0]), int(vals[1]))


def _window(text, name):
    vals = _floats(text, name)
    if len(vals) == 1:
        return vals[0]
    if len(vals) == 4:
        return vals
    raise ValueError(f"{name}: expected a half-width or x0,x1,y0,y1 in rad/s, got {text!r}")


def _common(p, default_resolution):
    p.add_argument("-o", "--output", default="polhode-map", help="output directory")
    p.add_argument("--resolution", default=str(default_resolution),
                   help=f"grid points N or NX,NY (default {default_resolution})")
    p.add_argument("--netcdf", action="store_true", help="also write a NetCDF-3 file")
    p.add_argument("--no-plot", action="store_true", help="skip the PNG figure")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address (tcp://host:port); default: run here")
    p.add_argument("--store", metavar="DIR", help="directory that makes the campaign resumable")
    p.add_argument("--chunk-size", type=int, help="runs per compiled call / task / stored chunk")
    p.add_argument("--threads", type=int, help="numba threads (default: all cores)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")


def register(subparsers):
    """Add ``map`` (with ``basin``, ``gravity-gradient``, ``dual-spin``) to ``subparsers``."""
    m = subparsers.add_parser("map", help="stability and basin maps (batch simulations)",
                              description="Compute a map on a grid of batch simulations and "
                                          "write npz (+ NetCDF) and a PNG figure.")
    sub = m.add_subparsers(dest="map_kind", metavar="MAP")
    m.set_defaults(func=lambda args: _no_kind(m))

    b = sub.add_parser("basin", help="final spin sense of the fuel-ball satellite (slides 30-32)")
    _common(b, 128)
    b.add_argument("--inertia", default="10,30,20", help="principal moments, kg m^2")
    b.add_argument("--damper-inertia", type=float, default=2.0, help="fuel inertia J, kg m^2")
    b.add_argument("--damper-viscosity", type=float, default=0.5,
                   help="fuel viscosity Delta, N m s")
    b.add_argument("--spin-rate", default="1", help="spin about the minor axis (e.g. 1, 10rpm)")
    b.add_argument("--extent", default="0.5", help="half-width or x0,x1,y0,y1, rad/s")
    b.add_argument("--zoom", default="0.1", help="zoom window (half-width or x0,x1,y0,y1)")
    b.add_argument("--no-zoom", action="store_true", help="skip the zoom window")
    b.add_argument("--t-final", type=float, default=1200.0, help="longest run, s")
    b.add_argument("--dt", type=float, default=0.05, help="RK4 step, s")
    b.set_defaults(func=cmd_basin)

    g = sub.add_parser("gravity-gradient", help="k1-k3 plane: analytic, linearised, simulated")
    _common(g, 40)
    g.add_argument("--orbit-radius", type=orbit_length_arg, default=None,
                   help="circular orbit radius, m or e.g. 7078km (default Earth + 700 km)")
    g.add_argument("--orbits", type=float, default=10.0, help="simulated orbits")
    g.add_argument("--steps-per-orbit", type=int, default=400, help="RK4 steps per orbit")
    g.add_argument("--amplitude", type=float, default=2.0, help="initial attitude error, deg")
    g.add_argument("--departure", type=float, default=30.0, help="departed beyond this, deg")
    g.add_argument("--no-linear", action="store_true", help="skip the linearisation verdict")
    g.set_defaults(func=cmd_gravity_gradient)

    d = sub.add_parser("dual-spin", help="spin rate vs rotor speed: rigid, energy sink, damper")
    _common(d, 41)
    d.add_argument("--inertia", default="10,30,20", help="principal moments, kg m^2")
    d.add_argument("--axis", type=int, default=3, help="spin and rotor axis (1, 2, 3)")
    d.add_argument("--rotor-inertia", type=float, default=2.0, help="I_R, kg m^2")
    d.add_argument("--spin-rpm", default="5,120", help="spin-rate range LO,HI, rpm")
    d.add_argument("--rotor-rpm", default="-1200,1200", help="rotor-speed range LO,HI, rpm")
    d.add_argument("--damper-inertia", type=float, default=1.0, help="fuel inertia J, kg m^2")
    d.add_argument("--damper-viscosity", type=float, default=2.0, help="Delta, N m s")
    d.add_argument("--t-final", type=float, default=120.0, help="simulated time, s")
    d.add_argument("--dt", type=float, default=0.004, help="RK4 step, s")
    d.add_argument("--no-simulate", action="store_true", help="only the analytic criteria")
    d.set_defaults(func=cmd_dual_spin)
    return m


def _no_kind(parser):
    parser.print_help(sys.stderr)
    return 2


def _batch_kw(args):
    return dict(scheduler=args.scheduler, store=args.store, chunk_size=args.chunk_size,
                threads=args.threads, progress=False if args.quiet else None)


def _write(result, args, name, plot):
    os.makedirs(args.output, exist_ok=True)
    paths = [os.path.join(args.output, f"{name}.npz")]
    result.to_npz(paths[0])
    if args.netcdf:
        paths.append(os.path.join(args.output, f"{name}.nc"))
        result.to_netcdf(paths[-1])
    if not args.no_plot:
        paths.append(os.path.join(args.output, f"{name}.png"))
        plot(result).savefig(paths[-1], dpi=150)
    return paths


def cmd_basin(args):
    from ..maps import basin_map
    from ..plotting.maps import plot_basin

    zoom = None if args.no_zoom else _window(args.zoom, "--zoom")
    res = basin_map(_floats(args.inertia, "--inertia", 3), damper_inertia=args.damper_inertia,
                    damper_viscosity=args.damper_viscosity,
                    spin_rate=parse_rate(args.spin_rate, "--spin-rate"),
                    extent=_window(args.extent, "--extent"), zoom=zoom,
                    resolution=_resolution(args.resolution), t_final=args.t_final, dt=args.dt,
                    **_batch_kw(args))
    paths = _write(res, args, "basin", plot_basin)
    if not args.quiet:
        s = res["sense"]
        print(f"basin map {s.shape[1]}x{s.shape[0]}: {100 * (s > 0).mean():.1f}% +, "
              f"{100 * (s < 0).mean():.1f}% -, {100 * (s == 0).mean():.1f}% not captured, "
              f"{res.info['wall_time_s']:.1f} s; wrote {', '.join(paths)}")
    return 0


def cmd_gravity_gradient(args):
    from ..maps import gravity_gradient_map
    from ..maps.gravity_gradient import DEFAULTS
    from ..plotting.maps import plot_gravity_gradient

    res = gravity_gradient_map(
        resolution=_resolution(args.resolution),
        orbit_radius=DEFAULTS["orbit_radius"] if args.orbit_radius is None else args.orbit_radius,
        orbits=args.orbits, steps_per_orbit=args.steps_per_orbit,
        amplitude=math.radians(args.amplitude), departure=math.radians(args.departure),
        linear=not args.no_linear, **_batch_kw(args))
    paths = _write(res, args, "gravity_gradient", plot_gravity_gradient)
    if not args.quiet:
        d = res.data
        stable = d["region"] > 0
        agree = (d["bounded"] == 1) == stable
        line = (f"gravity-gradient map {stable.shape[1]}x{stable.shape[0]}: "
                f"{100 * stable.mean():.1f}% analytically stable; simulation agrees at "
                f"{100 * agree.mean():.1f}%")
        if "linear_stable" in d:
            line += f", linearisation at {100 * ((d['linear_stable'] == 1) == stable).mean():.1f}%"
        print(f"{line}; {res.info['wall_time_s']:.1f} s; wrote {', '.join(paths)}")
    return 0


def cmd_dual_spin(args):
    from ..maps import dual_spin_map
    from ..plotting.maps import plot_dual_spin

    res = dual_spin_map(_floats(args.inertia, "--inertia", 3), axis=args.axis,
                        rotor_inertia=args.rotor_inertia,
                        spin_rpm=_floats(args.spin_rpm, "--spin-rpm", 2),
                        rotor_rpm=_floats(args.rotor_rpm, "--rotor-rpm", 2),
                        resolution=_resolution(args.resolution),
                        damper_inertia=args.damper_inertia,
                        damper_viscosity=args.damper_viscosity, t_final=args.t_final,
                        dt=args.dt, simulate=not args.no_simulate, **_batch_kw(args))
    paths = _write(res, args, "dual_spin", plot_dual_spin)
    if not args.quiet:
        d = res.data
        line = (f"dual-spin map {d['rigid_stable'].shape[1]}x{d['rigid_stable'].shape[0]}: "
                f"rigid stable {100 * d['rigid_stable'].mean():.1f}%, energy sink "
                f"{100 * d['energy_sink_stable'].mean():.1f}%")
        if "simulated_stable" in d:
            agree = (d["simulated_stable"] == d["energy_sink_stable"]).mean()
            line += f", fuel-ball simulation agrees with the energy sink at {100 * agree:.1f}%"
        print(f"{line}; {res.info['wall_time_s']:.1f} s; wrote {', '.join(paths)}")
    return 0
