"""``brepmatch report OLD NEW -o report.html``: what changed, for a reviewer."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from brepmatch.cli.pair_args import add_scale_argument

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


#: the formats a report is written in, by -o's suffix unless --format says
FORMATS = ("html", "md", "json", "csv")


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.viewing.views import VIEWS

    p = sub.add_parser(
        "report",
        help="write a change report (HTML page with pictures, or Markdown, JSON, CSV)",
        description=(
            "Match NEW to OLD and write what changed: both files, the alignment, a summary by change class, "
            "pictures (HTML) and the change list. The HTML page is one self-contained file. Exit codes: "
            "0 written, 2 bad input, 1 internal error."
        ),
    )
    p.add_argument("old", nargs="?", help="original part")
    p.add_argument("new", nargs="?", help="updated part")
    p.add_argument(
        "-o", "--output", required=True, help="file to write (.html, .md, .json or .csv); with --pairs, a folder"
    )
    p.add_argument(
        "--pairs",
        metavar="PAIRS.csv",
        help="report every pair of this CSV (columns original,updated[,name]) into the folder -o names: "
        "NAME.html, NAME.json and index.html",
    )
    p.add_argument("--workers", type=int, default=1, help="with --pairs: pairs reported at once (default 1)")
    p.add_argument(
        "--viewer-port",
        type=int,
        default=8765,
        help="the port the change list's 3-D links open 'brepmatch view' on (default 8765, view's own)",
    )
    p.add_argument(
        "--pdf", action="store_true", help="also print the HTML report to a PDF beside it (needs Chromium installed)"
    )
    p.add_argument("--format", choices=FORMATS, help="report format (default: by -o's suffix)")
    p.add_argument("--matches", help="matches file for the pair (default: match first)")
    p.add_argument("--method", default=None, help="matching method when no --matches is given (default: model)")
    add_scale_argument(p)
    p.add_argument("--title", help="the report's title (default: 'original: OLD | updated: NEW')")
    p.add_argument(
        "--view",
        default="auto",
        choices=["auto", *sorted(VIEWS)],
        help="camera direction of the picture (default auto)",
    )
    return p


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from pathlib import Path

    from brepmatch.cli.pair_args import matched
    from brepmatch.errors import BadInputError
    from brepmatch.matching.result import check_writable, write_bytes_atomic
    from brepmatch.reporting import document
    from brepmatch.reporting.changes import difference

    if args.pairs:
        return _batch(args)
    if not (args.old and args.new):
        raise BadInputError("give OLD and NEW, or --pairs PAIRS.csv -o DIR")
    fmt = args.format or Path(args.output).suffix.lower().lstrip(".")
    fmt = "md" if fmt == "markdown" else "html" if fmt == "htm" else fmt
    if fmt not in FORMATS:
        raise BadInputError(f"cannot tell the report format from {args.output!r}: give --format ({', '.join(FORMATS)})")
    if args.pdf and fmt != "html":
        raise BadInputError("--pdf prints the HTML report: name an .html file or give --format html")
    check_writable(args.output)
    got = matched(args, args.old, args.new)
    diff = difference(got.original, got.updated, got.matches, got.document.get("features"))
    title = args.title or f"original: {Path(args.old).name} | updated: {Path(args.new).name}"
    if fmt == "html":
        # the HTML report draws pictures (the mesher, the rasteriser, Pillow): loaded only for it
        from brepmatch.reporting.html import report_html

        text, _ = report_html(
            got.original, got.updated, got.matches, diff, title, args.view, args.matches, args.viewer_port
        )
    elif fmt == "md":
        text = document.to_markdown(diff, title)
    elif fmt == "json":
        text = document.to_text_json(diff)
    else:
        text = document.to_csv(diff)
    write_bytes_atomic(text.encode(), args.output)
    if args.pdf:
        # Chromium prints the page: loaded only when asked
        from brepmatch.reporting.pdf import html_to_pdf

        pdf = html_to_pdf(args.output, Path(args.output).with_suffix(".pdf"))
        if not args.quiet:
            print(f"wrote {pdf}")
    if not args.quiet:
        print("\n".join(diff.summary()))
        print(f"wrote {args.output}")
    return 0


def _batch(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.batch import match_pairs
    from brepmatch.cli.pair_args import pair_options
    from brepmatch.errors import BadInputError

    if args.old or args.new or args.matches or (args.format not in (None, "html")):
        raise BadInputError("--pairs takes no OLD NEW or --matches, and writes HTML")
    options = pair_options(args)
    failed = match_pairs(
        args.pairs,
        args.output,
        options,
        max(1, args.workers),
        progress=not args.quiet,
        report=True,
        weights=(args.env.model, args.env.clr_model),
    )
    for name, why in failed.items():
        sys.stderr.write(f"brepmatch: error: pair {name}: {why}\n")
    return 2 if failed else 0
