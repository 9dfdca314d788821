"""``polhode report``: the stability report of a spacecraft description (see docs/report.md).

:func:`register` adds the sub-command to the ``polhode`` parser; its function returns the exit
code. A malformed file raises :class:`~polhode.report.SpacecraftFileError` (a ``ValueError``,
exit status 2 through ``polhode.cli.main``) naming the key path.
"""
from __future__ import annotations

HELP = "stability report of a spacecraft (default: the lecture's example satellite)"


def cmd_report(args):
    """Build and write the report; print where it went and what was skipped."""
    import os

    from ..report import build, default, load, views_dir_for, write

    desc = load(args.spacecraft) if args.spacecraft else default()
    rep = build(desc, simulations=False if args.no_simulations else None,
                progress=False if args.quiet else None)
    html_path, json_path = write(rep, args.output)
    if not args.quiet:
        sec = rep.data["sections"]
        ok = [k for k, v in sec.items() if v["status"] == "ok"]
        print(f"{rep.data['spacecraft']['name']}: report written in "
              f"{rep.data['timing_s']['total']:.1f} s")
        print(f"  {html_path}  (the page: figures embedded, no script)")
        print(f"  {json_path}  (every number)")
        if rep.views:
            vdir = views_dir_for(html_path)
            print(f"  {vdir}{os.sep}  ({len(rep.views)} interactive 3-D pages linked from the "
                  "page; keep the folder beside it)")
        print(f"  sections: {', '.join(ok) or 'none'}")
        for s in rep.data["skipped"]:
            what = s["section"] + (f" ({s['part']})" if s["part"] else "")
            print(f"  skipped {what}: {s['reason']}")
    return 0


def register(subparsers):
    """Add ``report`` to an ``argparse`` sub-parser collection; returns the new parser."""
    p = subparsers.add_parser(
        "report", help=HELP,
        description="Write the report as an HTML page (figures embedded, no network, no "
                    "script), a JSON file with every number beside it (same name, .json) and, "
                    "when the report has confirming simulations, a folder <name>_views/ beside "
                    "it with one interactive 3-D page (JavaScript, nothing fetched) per "
                    "simulation, linked from the page: move the three together. Without a "
                    "file: the lecture's example satellite (Examples I and II).")
    p.add_argument("spacecraft", nargs="?", help="spacecraft description TOML (docs/report.md)")
    p.add_argument("-o", "--output", default="report.html",
                   help="HTML file to write (default report.html; the JSON goes beside it)")
    p.add_argument("--no-simulations", action="store_true",
                   help="skip the confirming simulations (analysis and linearisation only)")
    p.add_argument("-q", "--quiet", action="store_true")
    p.set_defaults(func=cmd_report)
    return p

