"""``polhode assess [SPACECRAFT.toml] [--json]``: the design's verdict in a few lines.

The same assessment as the report's first section and Summary
(:func:`polhode.assessment.assess`): the operating mode, the verdict with its margin and time
constant, the motion and the model it is about, whether a simulation confirms it, and where
analyses disagree. ``--json`` prints the whole assessment for scripts. Exit status 0 whatever the
verdict (a verdict is a result, not a failure); 2 for a malformed file (the message names the
key path).
"""
from __future__ import annotations

HELP = "the design's stability verdict in a few lines (--json for scripts)"


def cmd_assess(args):
    import json

    from ..assessment import assess
    from ..assessment.description import default, load

    desc = load(args.spacecraft) if args.spacecraft else default()
    a = assess(desc, simulations=not args.no_simulations)
    if args.json:
        print(json.dumps(a.to_dict(), indent=2))
    else:
        print(a.text())
    return 0


def register(subparsers):
    """Add ``assess`` to an ``argparse`` sub-parser collection; returns the new parser."""
    p = subparsers.add_parser(
        "assess", help=HELP,
        description="Judge the design as specified: recognise its operating mode, run the "
                    "analyses that apply, rank them by fidelity and confirm the verdict by "
                    "simulation (docs/report.md, 'How the verdict is chosen'). Without a file: "
                    "the lecture's example satellite.")
    p.add_argument("spacecraft", nargs="?", help="spacecraft description TOML (docs/report.md)")
    p.add_argument("--json", action="store_true", help="print the assessment as JSON")
    p.add_argument("--no-simulations", action="store_true",
                   help="skip the confirming simulations")
    p.set_defaults(func=cmd_assess)
    return p
