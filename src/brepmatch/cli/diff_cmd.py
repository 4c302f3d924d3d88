"""``brepmatch diff OLD NEW``: the change list as text, and an exit code a CI job can gate on."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, TypeVar

from brepmatch.cli.pair_args import add_scale_argument

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers
    from brepmatch.vocabulary import Kind

T = TypeVar("T", bound=str)


#: what ``--fail-on`` may name: the classes of a change
FAIL_CLASSES = ("added", "removed", "modified", "moved")
KIND_WORDS: tuple[Kind, ...] = ("faces", "edges", "vertices")


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "diff",
        help="print what changed between two parts, one line per change; exit 1 when something did",
        description=(
            "Match NEW to OLD and print the change list: both files, the alignment, one summary line per "
            "entity type, then one line per added, removed, modified or moved entity (stable order, no "
            "timings). Exit codes, like diff: 0 no change of the --fail-on classes, 1 some, 2 bad input "
            "or any other trouble. As a git diff driver: git config diff.brepmatch.command "
            "'brepmatch diff --git-driver' (see docs/how-to/git-and-ci.md)."
        ),
    )
    p.add_argument("old", nargs="?", help="original part")
    p.add_argument("new", nargs="?", help="updated part")
    p.add_argument("--matches", help="matches file for the pair (default: match first)")
    p.add_argument("--method", default=None, help="matching method when no --matches is given (default: model)")
    add_scale_argument(p)
    p.add_argument(
        "--kinds",
        default="faces",
        help="entity types listed one per line and counted by --fail-on, comma separated (default: faces)",
    )
    p.add_argument(
        "--fail-on",
        default=",".join(FAIL_CLASSES),
        help="the change classes that make the exit code 1, comma separated (default: all four; 'none': always 0)",
    )
    p.add_argument(
        "--only-named",
        metavar="GLOB",
        help="list and count only entities whose name matches (shell pattern, case-sensitive: 'datum A', 'datum*')",
    )
    p.add_argument(
        "--git-driver",
        nargs=7,
        metavar="ARG",
        help="run as git's external diff driver (git passes path, old file, hex, mode, new file, hex, mode)",
    )
    p.add_argument(
        "--textconv",
        metavar="FILE",
        help="print one file as text for git's textconv (git log -p without --ext-diff): one line per face",
    )
    p.set_defaults(internal_error_code=2)
    return p


def _listed(text: str, allowed: tuple[T, ...], what: str, empty_ok: bool = False) -> tuple[T, ...]:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.errors import BadInputError

    words = tuple(w.strip() for w in text.split(",") if w.strip())
    if empty_ok and words == ("none",):
        return ()
    bad = [w for w in words if w not in allowed]
    if bad or not words:
        raise BadInputError(f"bad {what} {text!r} (comma separated, from: {', '.join(allowed)})")
    return tuple(a for w in words for a in allowed if a == w)


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from fnmatch import fnmatchcase

    from brepmatch.cli.pair_args import matched
    from brepmatch.errors import BadInputError
    from brepmatch.reporting.changes import difference
    from brepmatch.reporting.text import lines

    if args.textconv:
        return _textconv(args)
    kinds = _listed(args.kinds, KIND_WORDS, "--kinds")
    fail_on = _listed(args.fail_on, FAIL_CLASSES, "--fail-on", empty_ok=True)
    labels: tuple[str | None, str | None] = (None, None)
    old, new = args.old, args.new
    if args.git_driver:
        if old or new:
            raise BadInputError("--git-driver takes git's seven arguments and no OLD NEW")
        path, old, _, _, new, _, _ = args.git_driver
        labels = (f"a/{path}", f"b/{path}")
        if "/dev/null" in (old, new):
            sys.stdout.write(f"{'new' if old == '/dev/null' else 'deleted'} file {path}\n")
            return 0
    elif not (old and new):
        raise BadInputError("diff needs OLD and NEW (or --git-driver)")
    got = matched(args, old, new)
    diff = difference(got.original, got.updated, got.matches, got.document.get("features"))
    if args.only_named:
        diff.entities = [e for e in diff.entities if e.name is not None and fnmatchcase(e.name, args.only_named)]
    if not args.quiet:
        text = lines(diff, kinds, labels)
        if args.only_named:
            text.insert(3 + len(diff.bodies), f"only the entities named {args.only_named!r}:")
        sys.stdout.write("\n".join(text) + "\n")
    if args.git_driver:
        return 0  # git stops at a driver that exits non-zero
    failing = [e for kind in kinds for e in diff.of(kind) if e.change in fail_on]
    return 1 if failing else 0


def _textconv(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.errors import BadInputError
    from brepmatch.loading.part import load
    from brepmatch.reporting.text import listing

    if args.old or args.new or args.git_driver:
        raise BadInputError("--textconv takes one FILE and no OLD NEW")
    sys.stdout.write("\n".join(listing(load(args.textconv, limits=args.limits))) + "\n")
    return 0
