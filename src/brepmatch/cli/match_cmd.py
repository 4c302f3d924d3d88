"""``brepmatch match OLD NEW [-o OUT.json] [--method M] [--threshold T] [--seeds S.json]``."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, TextIO

from brepmatch.cli.pair_args import add_scale_argument, scale_option
from brepmatch.errors import BadInputError
from brepmatch.inference.defaults import DEFAULT_CLR_THRESHOLD, DEFAULT_THRESHOLD
from brepmatch.vocabulary import DEFAULT_METHOD, METHOD_NAMES

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers
    from brepmatch.matching.alignment import Alignment
    from brepmatch.pipeline import MatchOptions, PairResult


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "match",
        help="match the entities of an updated part to the original's",
        description="Match the faces, edges and vertices of NEW (the updated part) to "
        "those of OLD (the original) and print a summary; -o writes the matches file (JSON, docs/formats.md). "
        "Exit codes: 0 done, 2 bad input or usage (one line on stderr), 1 internal error.",
    )
    p.add_argument("old", nargs="?", help="original part (STEP, IGES, BREP or Parasolid .x_t / .x_b)")
    p.add_argument("new", nargs="?", help="updated part")
    p.add_argument(
        "--pairs",
        metavar="PAIRS.csv",
        help="match every pair of this CSV (columns original,updated[,name]) into the folder -o names",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="processes: with --pairs, pairs matched at once (a local Dask cluster; default 1); for one pair, "
        "processes reading a file of several solids and matching its body pairs (default: every CPU allowed)",
    )
    p.add_argument("--cluster", metavar="tcp://HOST:8786", help="with --pairs: run on this Dask scheduler's workers")
    p.add_argument("-o", "--output", help="write the matches file here (JSON; '-': to stdout, the summary to stderr)")
    p.add_argument(
        "--method",
        default=DEFAULT_METHOD,
        help=f"matching method: {', '.join(METHOD_NAMES)} (default {DEFAULT_METHOD}; the learned matcher's "
        "ablations are for 'evaluate')",
    )
    p.add_argument(
        "--threshold",
        type=float,
        default=None,
        help="the score a learned match needs, in [0, 1] "
        f"(default {DEFAULT_THRESHOLD:g} for model, {DEFAULT_CLR_THRESHOLD:g} for clr)",
    )
    p.add_argument("--seeds", help="matches file of pairs you assert; kept as given")
    p.add_argument(
        "--delta",
        type=float,
        default=None,
        help="exact-match distance δ in mm (default: 1e-5 of the pair's bounding-box diagonal)",
    )
    _add_frame_arguments(p)
    p.add_argument("-v", "--verbose", action="store_true", help="also count the matches by the method that found them")
    return p


def _add_frame_arguments(p: argparse.ArgumentParser) -> None:
    """Where OLD is put before matching: found, as read, a given motion; scaled or not."""
    p.add_argument(
        "--no-align",
        action="store_true",
        help="match the parts as the files place them "
        "(default: first find the rigid motion that puts OLD where NEW lies)",
    )
    p.add_argument(
        "--transform",
        metavar="T.json",
        help="move OLD by this rigid motion before matching "
        'instead of finding one: {"matrix": 4x4 row-major, mm}, or a matches file\'s transform',
    )
    add_scale_argument(p)


def _align(args: argparse.Namespace) -> bool | Alignment:
    """What ``match`` is told about alignment: a given motion, off, or find one."""
    if args.transform and args.no_align:
        raise BadInputError("--transform and --no-align exclude each other")
    if args.transform:
        # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
        from brepmatch.matching.alignment import read_transform

        return read_transform(args.transform)
    return not args.no_align


def options(args: argparse.Namespace) -> MatchOptions:
    """The pipeline's options from the parsed arguments (refused in one line when out of range)."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.pipeline import MatchOptions

    return MatchOptions(
        method=args.method,
        threshold=args.threshold,
        delta=args.delta,
        align=_align(args),
        limits=args.limits,
        check_schema=args.env.check_schema,
        workers=args.workers,
        scale=scale_option(args.scale),
    )


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.pipeline import match_pair

    if args.pairs:
        return _batch(args)
    if not args.old or not args.new:
        raise BadInputError("give OLD and NEW, or --pairs PAIRS.csv -o DIR")
    to_stdout = args.output == "-"
    got = match_pair(args.old, args.new, options(args), output=None if to_stdout else args.output, seeds=args.seeds)
    if to_stdout:
        sys.stdout.write(got.text)
    report(args, got, sys.stderr if to_stdout else sys.stdout)
    return 0


def _batch(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.batch import match_pairs

    if args.old or args.new or args.seeds or args.transform:
        raise BadInputError("--pairs takes no OLD NEW, --seeds or --transform")
    if not args.output or args.output == "-":
        raise BadInputError("--pairs needs -o DIR, the folder for the matches files")
    failed = match_pairs(
        args.pairs,
        args.output,
        options(args),
        args.workers or 1,
        args.cluster,
        progress=not args.quiet,
        weights=(args.env.model, args.env.clr_model),
    )
    for name, why in failed.items():
        sys.stderr.write(f"brepmatch: error: pair {name}: {why}\n")
    return 2 if failed else 0


def body_lines(got: PairResult) -> list[str]:
    """One line per body pair: its change, the bodies' labels and its matched faces."""
    out = [f"bodies   {len(got.matches.bodies)} rows"]
    for row in got.document["bodies"]:
        a, b = row["original"], row["updated"]
        name = lambda side: "/".join(side["instance"]) or side["name"] if side else "-"  # noqa: E731
        faces = row["summary"]["faces"]
        what = f"{row['change']:<10} {name(a)} -> {name(b)}"
        if a and b:
            what += f"  faces {faces['matched']}/{faces['updated']} matched"
        elif row["change"] == "ambiguous":
            what += f"  (candidates {', '.join(str(c) for c in row['candidates'])})"
        out.append("  " + what)
    return out


def report(args: argparse.Namespace, got: PairResult, out: TextIO) -> None:
    """The warnings (stderr) and the summary (``out``) of one match."""
    if args.quiet:
        return
    old, new, result = got.original, got.updated, got.matches
    for part in (old, new):
        for w in part.warnings:
            sys.stderr.write(f"brepmatch: warning: {part.path}: {w}\n")
    for w in got.warnings:
        sys.stderr.write(f"brepmatch: warning: {w}\n")
    warn = result.alignment is not None and result.alignment.how in ("ambiguous", "scaled")
    if warn and result.alignment is not None:
        sys.stderr.write(f"brepmatch: warning: {result.alignment.describe()}\n")
    lines = [f"{args.method} matching of {new.path} against {old.path}"]
    if result.alignment is not None and not warn:
        lines.append("  " + result.alignment.describe())
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.reporting.changes import difference
    from brepmatch.reporting.text import feature_lines

    lines += ["  " + line for line in difference(old, new, result, got.document.get("features")).summary()]
    lines += ["  " + line for line in feature_lines(got.document.get("features", []))]
    if getattr(args, "verbose", False):
        lines += ["  " + line for line in result.summary(old.counts(), new.counts())]
    if len(result.bodies) > 1:
        lines += ["  " + line for line in body_lines(got)]
    wrote = f"; wrote {got.written}" if got.written is not None else ""
    lines.append(f"  read {got.read_s:.2f} s, match {got.match_s:.2f} s{wrote}")
    out.write("\n".join(lines) + "\n")
