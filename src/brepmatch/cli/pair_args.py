"""The inputs ``view``, ``render`` and ``transfer`` share: two parts and their matches (a file,
or a method to run), through the one pipeline (:func:`~brepmatch.pipeline.match_pair`)."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    import argparse

    from brepmatch.loading.part import Part
    from brepmatch.pipeline import MatchOptions, PairResult


def add_pair_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("old", help="original part")
    p.add_argument("new", help="updated part")
    p.add_argument("--matches", help="matches file (default: run 'match' first)")
    p.add_argument("--method", default=None, help="method to run when no --matches is given (default: model)")
    add_scale_argument(p)


def add_scale_argument(p: argparse.ArgumentParser) -> None:
    """``--scale auto|FACTOR``: the unit mix-up put right before matching."""
    p.add_argument(
        "--scale",
        metavar="auto|FACTOR",
        help="scale OLD by FACTOR before matching, or 'auto': by the unit factor (25.4, 1/25.4, 10, ...) "
        "the parts' sizes differ by (a file read in the wrong unit); default: as read",
    )


def scale_option(text: str | None) -> float | Literal["auto"] | None:
    """``--scale``'s value: None, 'auto' or a positive factor (refused in one line otherwise)."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.errors import BadInputError

    if text is None:
        return None
    if text == "auto":
        return "auto"
    try:
        return float(text)
    except ValueError:
        raise BadInputError(f"--scale takes 'auto' or a factor (25.4, 0.03937, ...), got {text!r}") from None


def pair_options(args: argparse.Namespace) -> MatchOptions:
    """The pipeline's options from ``--method`` (default: model), ``--scale`` and the read limits."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.pipeline import MatchOptions
    from brepmatch.vocabulary import DEFAULT_METHOD

    scale = scale_option(getattr(args, "scale", None))
    return MatchOptions(method=args.method or DEFAULT_METHOD, limits=args.limits, scale=scale)


def matched(args: argparse.Namespace, old: str, new: str) -> PairResult:
    """``old`` and ``new`` matched with :func:`pair_options` (or read from ``--matches``); every
    warning, the parts' own and the pair's, on stderr unless ``--quiet``."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.pipeline import match_pair

    got = match_pair(old, new, pair_options(args), matches_file=args.matches)
    if not args.quiet:
        for w in [*got.original.warnings, *got.updated.warnings, *got.warnings]:
            sys.stderr.write(f"brepmatch: warning: {w}\n")
    return got


def paired(args: argparse.Namespace, old: str | Part | None = None, new: str | Part | None = None) -> PairResult:
    """The two parts (``old``/``new``: already loaded, else read from ``args``) and their matches:
    ``--matches`` when given (checked to be made for these parts), else the result of
    ``--method``, announced on stderr. Warnings go to stderr unless ``--quiet``."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.pipeline import match_pair

    options = pair_options(args)
    if not args.matches and not args.quiet:
        sys.stderr.write(f"brepmatch: no --matches given; matching with '{options.method}'…\n")
    got = match_pair(old or args.old, new or args.new, options, matches_file=args.matches)
    if not args.quiet:
        for w in got.warnings:
            sys.stderr.write(f"brepmatch: warning: {w}\n")
    return got
