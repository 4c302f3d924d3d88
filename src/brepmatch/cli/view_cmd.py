"""``brepmatch view OLD NEW [--matches M.json] [--port P] [--no-browser] [--review OUT.json]``."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from brepmatch.cli.pair_args import add_pair_arguments, paired

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "view",
        help="show the matches of two parts in the browser",
        description="Serve a page on 127.0.0.1 that shows OLD and NEW side by side (or overlaid) "
        "with matched entities in the same colour; --review records a person's judgements.",
    )
    add_pair_arguments(p)
    p.add_argument("--port", type=int, default=8765, help="port on 127.0.0.1 (default 8765; 0 picks a free one)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser, just print the address")
    p.add_argument(
        "--review",
        metavar="OUT.json",
        help="review mode: judgements are saved here as they are made (an existing file for these parts is continued)",
    )
    return p


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.errors import BadInputError
    from brepmatch.viewing import review as rv
    from brepmatch.viewing.scene import scene
    from brepmatch.viewing.server import make_server

    if not 0 <= args.port <= 65535:
        raise BadInputError(f"--port must be in 0–65535, got {args.port}")
    t0 = time.perf_counter()
    got = paired(args)
    old, new, matches = got.original, got.updated, got.matches
    review = None
    if args.review:
        review = (
            rv.load_review(args.review, old, new)
            if Path(args.review).exists()
            else rv.new_review(old, new, args.matches, matches.method)
        )
        rv.save_review(review, args.review)
    sc = scene(old, new, matches)
    server = make_server(sc, args.host, args.port, review, args.review)
    if not args.quiet:
        print(f"brepmatch viewer: {server.url}  (ready in {time.perf_counter() - t0:.1f} s; Ctrl-C stops)", flush=True)
    if not args.no_browser:
        # only when a browser is to be opened
        import webbrowser

        webbrowser.open(server.url)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
    if review is not None and not args.quiet:
        sys.stderr.write(f"brepmatch: review saved to {args.review}\n")
    return 0
