"""``polhode simulate [SCENARIO]``: run a scenario file (default: the lecture's example) and write
the trajectory (CSV, NPZ, optionally NetCDF and a CCSDS AEM), ``summary.json`` and plots."""
from __future__ import annotations

import json
import os

from ._files import out_dir, write_json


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
            "damper_rate_rad_s": (None if traj.damper_rate is None
                                  else traj.damper_rate[-1].tolist()),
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
    from .. import scenario as S
    from ..plotting import trajectory as P

    scen = S.load(args.scenario) if args.scenario else S.default()
    if args.t_final is not None:
        scen.t_final = args.t_final
    if args.method is not None:
        scen.options["method"] = args.method
    fingerprint = scen.fingerprint()
    _guard_output(args.output, fingerprint, args.force)
    aem = _aem_options(args, scen)
    traj = scen.run()
    out = out_dir(args.output)
    traj.to_csv(os.path.join(out, "trajectory.csv"))
    traj.to_npz(os.path.join(out, "trajectory.npz"))
    if args.netcdf:
        traj.to_netcdf(os.path.join(out, "trajectory.nc"))
    if aem is not None:
        traj.to_aem(args.aem, **aem)
    summ = summary(traj, scen)
    summ["scenario_sha256"] = fingerprint
    write_json(os.path.join(out, "summary.json"), summ)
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
        if aem is not None:
            system = aem["time_system"] or ("UTC" if aem["epoch"] else "TT")
            epoch = (f"{aem['epoch']} {system}" if aem["epoch"]
                     else f"2000-01-01T12:00:00 {system} (no --epoch given)")
            print(f"  wrote {args.aem} (CCSDS AEM 2.0, {aem['ref_frame']} -> SC_BODY_1, "
                  f"t = 0 at {epoch})")
    return 0


def _aem_options(args, scen):
    """The options of ``Trajectory.to_aem`` from ``--aem``, ``--epoch``, ``--time-system`` and
    ``--ref-frame``, checked before the run (a bad epoch fails in a second, not after it); None
    without ``--aem``."""
    from types import SimpleNamespace

    from ..aem import format_aem

    if args.aem is None:
        extra = [f for f, v in (("--epoch", args.epoch), ("--time-system", args.time_system),
                                ("--ref-frame", args.ref_frame)) if v is not None]
        if extra:
            raise ValueError(f"{extra[0]}: applies to the AEM file; add --aem PATH")
        return None
    options = {"epoch": args.epoch, "time_system": args.time_system,
               "ref_frame": args.ref_frame or "EME2000",
               "object_name": scen.spacecraft.name or scen.name or "UNKNOWN"}
    format_aem(SimpleNamespace(t=[0.0], q=[[1.0, 0.0, 0.0, 0.0]], omega=None), **options)
    return options


def register(subparsers):
    """Add ``simulate`` to an ``argparse`` sub-parser collection; returns the new parser."""
    s = subparsers.add_parser("simulate",
                              help="simulate a scenario file (default: the lecture's example)",
                       description="Simulate a scenario TOML file (see docs/scenarios.md); without "
                                   "one, the lecture's example satellite.")
    s.add_argument("scenario", nargs="?", help="scenario TOML file")
    s.add_argument("-o", "--output", default="polhode-simulate", help="output directory")
    s.add_argument("--t-final", type=float, help="override simulation.t_final (s)")
    s.add_argument("--method", help="override simulation.method")
    s.add_argument("--netcdf", action="store_true", help="also write trajectory.nc")
    s.add_argument("--aem", metavar="PATH",
                   help="also write the attitude as a CCSDS AEM 2.0 (KVN) file for GMAT, STK, "
                        "Orekit (see docs/aem.md)")
    s.add_argument("--epoch", help="the AEM's epoch of t = 0, YYYY-MM-DDThh:mm:ss[.fff] "
                                   "(default 2000-01-01T12:00:00 TT, J2000.0)")
    s.add_argument("--time-system", help="the AEM's TIME_SYSTEM: UTC (default with --epoch), "
                                         "TAI, TT (default without), GPS, TDB, TCB, TCG")
    s.add_argument("--ref-frame", help="the AEM's inertial frame REF_FRAME_A (default EME2000)")
    s.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    s.add_argument("--force", action="store_true",
                   help="overwrite an output directory that holds a different scenario's results")
    s.add_argument("-q", "--quiet", action="store_true")
    s.set_defaults(func=cmd_simulate)
    return s
