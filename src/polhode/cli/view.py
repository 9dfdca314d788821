"""The ``polhode view RUN_DIR`` sub-command (registered by :func:`polhode.cli.build_parser`)."""
from __future__ import annotations

import os
import sys


def register(subparsers):
    """Add the ``view`` sub-command to an ``argparse`` sub-parsers object; returns the parser."""
    v = subparsers.add_parser(
        "view", help="write an interactive 3-D viewer page (HTML) of a simulated run",
        description="Write a self-contained HTML page (offline, no network) showing the run's "
                    "attitude in 3-D and its polhode on the momentum ellipsoid, with a time "
                    "slider and playback. RUN_DIR is a directory written by "
                    "'polhode simulate SCENARIO -o RUN_DIR'.")
    v.add_argument("run_dir", metavar="RUN_DIR", help="run directory holding trajectory.npz")
    v.add_argument("--html", metavar="OUT.html", help="output file (default RUN_DIR/view.html)")
    v.add_argument("--open", action="store_true", help="open the page in a web browser")
    v.add_argument("--sample-dt", type=float, metavar="S",
                   help="resample every S seconds (the attitude rebuilt from the body rates), "
                        "for long runs")
    v.add_argument("--spin-axis", type=int, choices=(1, 2, 3),
                   help="principal axis whose inertial trace is drawn (default: the one with "
                        "the largest H component at t = 0)")
    v.add_argument("-q", "--quiet", action="store_true")
    v.set_defaults(func=cmd_view)
    return v


def cmd_view(args):
    """Run ``polhode view``; returns the exit status (0 written, 2 invalid input)."""
    from ..viewer import TrajectoryTooLong, load_run, write_html

    try:
        run = load_run(args.run_dir)
        out = args.html or os.path.join(args.run_dir, "view.html")
        write_html(run.trajectory, out, spin_axis=args.spin_axis, sample_dt=args.sample_dt,
                   notes=run.notes)
    except TrajectoryTooLong as exc:
        if getattr(args, "debug", False):
            raise
        print(f"polhode: error: {exc}\n  try: polhode view {args.run_dir} --sample-dt "
              f"{exc.suggested_sample_dt:g}", file=sys.stderr)
        return 2
    except ValueError as exc:
        if getattr(args, "debug", False):
            raise
        print(f"polhode: error: {exc}", file=sys.stderr)
        return 2
    if not args.quiet:
        print(f"wrote {out} ({os.path.getsize(out) / 1e6:.2f} MB)")
        for note in run.notes:
            print(f"  note: {note}")
    if args.open:
        import pathlib
        import webbrowser

        webbrowser.open(pathlib.Path(out).resolve().as_uri())
    return 0
