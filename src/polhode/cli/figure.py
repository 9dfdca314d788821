"""``polhode figure NAME`` and ``polhode gallery``: the lecture's figures, each drawn from a real
computation (:mod:`polhode.gallery`)."""
from __future__ import annotations


def cmd_figure(args):
    from .. import gallery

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
    from .. import gallery

    names = args.only.split(",") if args.only else None
    for n in names or ():
        if n not in gallery.FIGURES:
            raise ValueError(f"--only: unknown figure {n!r}; expected among "
                             f"{sorted(gallery.FIGURES)}")
    written = gallery.write_all(args.output, formats=tuple(args.formats.split(",")), names=names)
    if not args.quiet:
        print(f"wrote {len(written)} files to {args.output}/")
    return 0


def register(subparsers):
    """Add ``figure`` and ``gallery`` to an ``argparse`` sub-parser collection."""
    f = subparsers.add_parser("figure",
                              help="draw one of the lecture's figures from a real computation")
    f.add_argument("name", nargs="?", help="figure name (see --list)")
    f.add_argument("-o", "--output", help="output file (.png, .svg, .pdf); default NAME.png")
    f.add_argument("--list", action="store_true", help="list the figures")
    f.add_argument("-q", "--quiet", action="store_true")
    f.set_defaults(func=cmd_figure)

    g = subparsers.add_parser("gallery", help="write every figure of the lecture (PNG and SVG)")
    g.add_argument("-o", "--output", default="polhode-gallery", help="output directory")
    g.add_argument("--only", help="comma-separated figure names (see 'polhode figure --list')")
    g.add_argument("--formats", default="png,svg", help="comma-separated formats (png,svg,pdf)")
    g.add_argument("-q", "--quiet", action="store_true")
    g.set_defaults(func=cmd_gallery)
