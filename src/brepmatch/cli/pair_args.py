"""The inputs ``view`` and ``render`` share: two parts and their matches (a file, or a method to run)."""

from __future__ import annotations


def add_pair_arguments(p) -> None:
    p.add_argument("old", help="original part")
    p.add_argument("new", help="updated part")
    p.add_argument("--matches", help="matches file (default: run 'match' first)")
    p.add_argument("--method", default=None, help="method to run when no --matches is given")


def load_pair_and_matches(args):
    """(original, updated, matches) from the parsed arguments."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.loading.part import load
    from brepmatch.viewing.inputs import matches_for

    old, new = load(args.old), load(args.new)
    return old, new, matches_for(old, new, args.matches, args.method, args.quiet)
