"""The ``polhode`` command line.

Exit status: 0 success, 2 usage error or invalid input (the message names the field and rule),
1 a failure while computing. Tracebacks only with ``--debug``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

from . import __version__


def _out_dir(path):
    os.makedirs(path, exist_ok=True)
    return path


def _write_json(path, obj):
    from .trajectory import atomic_write

    def write(p):
        with open(p, "w") as f:
            json.dump(obj, f, indent=2, sort_keys=False)
            f.write("\n")
    atomic_write(path, write)


def summary(traj, scen=None):
    """The ``summary.json`` content of a run: final state, invariant drift, steps, wall time."""
    T = traj.energy()
    H = traj.angular_momentum("inertial")
    out = {
        "name": traj.spacecraft.name,
        "inertia_kg_m2": traj.spacecraft.inertia.tolist(),
        "method": traj.info.get("method"),
        "t_final_s": float(traj.t[-1]),
        "samples": len(traj),
        "steps": traj.info.get("steps"),
        "rhs_evaluations": traj.info.get("rhs_evaluations"),
        "wall_time_s": traj.info.get("wall_time_s"),
        "final": {
            "q": traj.q[-1].tolist(),
            "omega_rad_s": traj.omega[-1].tolist(),
            "wheel_speed_rad_s": traj.wheel_speed[-1].tolist(),
            "gimbal_angle_rad": traj.gimbal_angle[-1].tolist(),
            "damper_rate_rad_s": None if traj.damper_rate is None else traj.damper_rate[-1].tolist(),
        },
        "energy_J": {"initial": float(T[0]), "final": float(T[-1])},
        "angular_momentum_N_Nms": {"initial": H[0].tolist(), "final": H[-1].tolist()},
        "motor_work_J": float(traj.motor_work()[-1]),
        "external_work_J": float(traj.external_work()[-1]),
        "dissipated_J": float(traj.dissipated()[-1]),
        "relative_drift": traj.drift(),
    }
    if scen is not None and scen.source:
        out["scenario"] = scen.source
    return out


def _guard_output(directory, fingerprint, force):
    """Refuse to mix results: ``directory`` may hold only the output of the same scenario."""
    path = os.path.join(directory, "summary.json")
    if force or not os.path.exists(path):
        return
    try:
        with open(path) as f:
            old = json.load(f).get("scenario_sha256")
    except (OSError, ValueError, AttributeError):
        old = None
    if old != fingerprint:
        raise ValueError(f"output: {directory!r} holds the results of a different scenario "
                         "(summary.json does not match this one); choose another -o or pass "
                         "--force to overwrite")


def cmd_simulate(args):
    from . import scenario as S
    from .plotting import trajectory as P

    scen = S.load(args.scenario) if args.scenario else S.default()
    if args.t_final is not None:
        scen.t_final = args.t_final
    if args.method is not None:
        scen.options["method"] = args.method
    fingerprint = scen.fingerprint()
    _guard_output(args.output, fingerprint, args.force)
    traj = scen.run()
    out = _out_dir(args.output)
    traj.to_csv(os.path.join(out, "trajectory.csv"))
    traj.to_npz(os.path.join(out, "trajectory.npz"))
    if args.netcdf:
        traj.to_netcdf(os.path.join(out, "trajectory.nc"))
    summ = summary(traj, scen)
    summ["scenario_sha256"] = fingerprint
    _write_json(os.path.join(out, "summary.json"), summ)
    if not args.no_plots:
        seq_rel = ("321", "orbit") if traj.spacecraft.orbit is not None else ("313", "inertial")
        for name, fig in (("rates", P.rates(traj)), ("euler", P.euler_angles(traj, *seq_rel)),
                          ("invariants", P.invariants(traj))):
            fig.savefig(os.path.join(out, f"{name}.png"), dpi=120)
    if not args.quiet:
        d = summ["relative_drift"]
        print(f"{summ['name']}: {summ['method']}, t = 0..{summ['t_final_s']:g} s, "
              f"{summ['steps']} steps in {summ['wall_time_s']:.3f} s")
        print(f"  final omega = {summ['final']['omega_rad_s']} rad/s")
        print(f"  relative drift: |H| {d['angular_momentum_norm']:.2e}, "
              f"energy balance {d['energy_balance']:.2e}")
        print(f"  wrote {out}/ (trajectory.csv, trajectory.npz, summary.json"
              f"{', plots' if not args.no_plots else ''})")
    return 0


def cmd_figure(args):
    from . import gallery

    if args.list or not args.name:
        for name, (slides, text, _) in gallery.FIGURES.items():
            print(f"{name:14s} slides {slides:7s} {text}")
        return 0 if args.list else 2
    out = args.output or f"{args.name}.png"
    gallery.write(args.name, out)
    if not args.quiet:
        print(f"wrote {out}")
    return 0


def cmd_gallery(args):
    from . import gallery

    names = args.only.split(",") if args.only else None
    for n in names or ():
        if n not in gallery.FIGURES:
            raise ValueError(f"--only: unknown figure {n!r}; expected among {sorted(gallery.FIGURES)}")
    written = gallery.write_all(args.output, formats=tuple(args.formats.split(",")), names=names)
    if not args.quiet:
        print(f"wrote {len(written)} files to {args.output}/")
    return 0


def cmd_info(args):
    import platform

    import numba
    import numpy
    import scipy

    from numba.core import config

    from . import _kernel_cache

    cpu, features = _kernel_cache.compile_target()
    simd = [f for f in features if f.startswith(("avx", "fma", "sse4"))]
    lines = [f"polhode {__version__}", f"python {platform.python_version()}",
             f"numpy {numpy.__version__}", f"scipy {scipy.__version__}",
             f"numba {numba.__version__}",
             f"JIT: {'disabled (NUMBA_DISABLE_JIT=1)' if config.DISABLE_JIT else 'enabled'}",
             f"compiles for: {cpu} ({', '.join(simd) or 'no SIMD extensions'}; "
             f"{len(features)} CPU features in all)",
             f"kernel cache: {_kernel_cache.cache_dir()} "
             f"({_kernel_cache.size_in_bytes() / 2**20:.1f} MiB; key = version + hash of "
             f"{len(_kernel_cache.kernel_sources())} kernel sources)",
             f"threads: {numba.config.NUMBA_NUM_THREADS}"]
    print("\n".join(lines))
    return 0


def build_parser():
    p = argparse.ArgumentParser(
        prog="polhode", description="Spacecraft attitude dynamics and stability.")
    p.add_argument("--version", action="version", version=f"polhode {__version__}")
    p.add_argument("--debug", action="store_true", help="show full tracebacks on errors")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    s = sub.add_parser("simulate", help="simulate a scenario file (default: the lecture's example)",
                       description="Simulate a scenario TOML file (see docs/scenarios.md); without "
                                   "one, the lecture's example satellite.")
    s.add_argument("scenario", nargs="?", help="scenario TOML file")
    s.add_argument("-o", "--output", default="polhode-simulate", help="output directory")
    s.add_argument("--t-final", type=float, help="override simulation.t_final (s)")
    s.add_argument("--method", help="override simulation.method")
    s.add_argument("--netcdf", action="store_true", help="also write trajectory.nc")
    s.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    s.add_argument("--force", action="store_true",
                   help="overwrite an output directory that holds a different scenario's results")
    s.add_argument("-q", "--quiet", action="store_true")
    s.set_defaults(func=cmd_simulate)

    f = sub.add_parser("figure", help="draw one of the lecture's figures from a real computation")
    f.add_argument("name", nargs="?", help="figure name (see --list)")
    f.add_argument("-o", "--output", help="output file (.png, .svg, .pdf); default NAME.png")
    f.add_argument("--list", action="store_true", help="list the figures")
    f.add_argument("-q", "--quiet", action="store_true")
    f.set_defaults(func=cmd_figure)

    g = sub.add_parser("gallery", help="write every figure of the lecture (PNG and SVG)")
    g.add_argument("-o", "--output", default="polhode-gallery", help="output directory")
    g.add_argument("--only", help="comma-separated figure names (see 'polhode figure --list')")
    g.add_argument("--formats", default="png,svg", help="comma-separated formats (png,svg,pdf)")
    g.add_argument("-q", "--quiet", action="store_true")
    g.set_defaults(func=cmd_gallery)

    from . import stability_cli
    from .report import cli as report_cli
    from .batch_cli import register as register_map
    from .viewer.cli import register as register_view
    report_cli.register(sub)
    register_map(sub)
    stability_cli.register(sub)
    register_view(sub)

    i = sub.add_parser("info", help="versions, JIT status and cache")
    i.set_defaults(func=cmd_info)
    return p


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except ValueError as exc:          # invalid input, named by field and rule
        if args.debug:
            raise
        print(f"polhode: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:           # noqa: BLE001  (a failure while computing)
        if args.debug:
            raise
        print(f"polhode: failed: {type(exc).__name__}: {exc}\n(rerun with --debug for the "
              "traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
