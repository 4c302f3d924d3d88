"""``brepmatch render OLD NEW [--matches M.json] -o OUT.png [--view NAME]``."""

from __future__ import annotations

from typing import TYPE_CHECKING

from brepmatch.cli.pair_args import add_pair_arguments, paired

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.viewing.views import VIEWS

    p = sub.add_parser(
        "render",
        help="write a picture of two parts coloured by what changed",
        description=(
            "Headless PNG of OLD (left) and NEW (right), NEW drawn in OLD's frame where a motion was found: "
            "unchanged faces light grey, modified purple, moved blue, added red, removed amber; numbered "
            "insets for changes too small to see whole. Exit codes: 0 written, 2 bad input, 1 internal error."
        ),
    )
    add_pair_arguments(p)
    p.add_argument("-o", "--output", required=True, help="PNG file to write")
    p.add_argument(
        "--view",
        default="auto",
        choices=["auto", *sorted(VIEWS)],
        help="camera direction (default auto: the one that shows most of what changed)",
    )
    p.add_argument(
        "--size", default="1400x700", help="main picture size in pixels, WxH (default 1400x700; insets add rows)"
    )
    p.add_argument("--title", help="title above both panels (default: 'original: OLD | updated: NEW')")
    p.add_argument(
        "--colour",
        default="changes",
        choices=["changes", "pairs"],
        help="colour faces by change (default) or each matched pair in its own colour",
    )
    return p


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.errors import BadInputError
    from brepmatch.viewing.render import render

    try:
        w, h = (int(x) for x in args.size.lower().split("x"))
        if not (100 <= w <= 8000 and 100 <= h <= 8000):
            raise ValueError
    except ValueError:
        raise BadInputError(f"bad --size {args.size!r} (WxH, 100–8000 pixels each)") from None
    if not args.output.lower().endswith(".png"):
        raise BadInputError(f"-o must name a .png file, got {args.output!r}")
    got = paired(args)
    old, new, matches = got.original, got.updated, got.matches
    out = render(old, new, matches, args.output, args.view, (w, h), title=args.title, scheme=args.colour)
    if not args.quiet:
        print(f"wrote {out}")
    return 0
