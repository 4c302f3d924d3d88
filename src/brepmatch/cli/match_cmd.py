"""``brepmatch match OLD NEW [-o OUT.json] [--method M] [--threshold T] [--seeds S.json]``."""

from __future__ import annotations

import sys
import time

from brepmatch.errors import BadInputError
from brepmatch.loading.part import load
from brepmatch.matching.methods import DEFAULT_METHOD, METHODS, match
from brepmatch.matching.result import read_for_parts, to_json, write_json_atomic


def add_parser(sub):
    p = sub.add_parser(
        "match",
        help="match the entities of an updated part to the original's",
        description="Match the faces, edges and vertices of NEW (the updated part) to "
        "those of OLD (the original) and print a summary; -o writes the SPEC matches file.",
    )
    p.add_argument("old", help="original part (STEP, IGES, BREP or Parasolid .x_t)")
    p.add_argument("new", help="updated part")
    p.add_argument("-o", "--output", help="write the matches file here (JSON)")
    p.add_argument(
        "--method",
        default=DEFAULT_METHOD,
        help=f"matching method: {', '.join(sorted(METHODS))} (default {DEFAULT_METHOD})",
    )
    p.add_argument("--threshold", type=float, default=None, help="score threshold for scoring methods, in [0, 1]")
    p.add_argument("--seeds", help="matches file of pairs you assert; kept as given")
    p.add_argument(
        "--delta",
        type=float,
        default=None,
        help="exact-match distance δ in mm (default: 1e-5 of the pair's bounding-box diagonal)",
    )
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
    return p


def _align(args):
    """What ``match`` is told about alignment: a given motion, off, or find one."""
    if args.transform and args.no_align:
        raise BadInputError("--transform and --no-align exclude each other")
    if args.transform:
        from brepmatch.matching.alignment import read_transform

        return read_transform(args.transform)
    return not args.no_align


def run(args) -> int:
    if args.threshold is not None and not 0.0 <= args.threshold <= 1.0:
        raise BadInputError(f"--threshold must be in [0, 1], got {args.threshold}")
    if args.delta is not None and not args.delta > 0:
        raise BadInputError(f"--delta must be positive, got {args.delta}")
    if args.method not in METHODS:
        raise BadInputError(f"unknown method {args.method!r} (available: {', '.join(sorted(METHODS))})")
    align = _align(args)
    t0 = time.perf_counter()
    old, new = load(args.old), load(args.new)
    seeds = None
    if args.seeds:
        seeds, _, notes = read_for_parts(args.seeds, old, new)
        if not args.quiet:
            for note in notes:
                sys.stderr.write(f"brepmatch: warning: {args.seeds}: {note}\n")
    t1 = time.perf_counter()
    result = match(old, new, args.method, seeds=seeds, threshold=args.threshold, delta=args.delta, align=align)
    t2 = time.perf_counter()
    if args.output:
        write_json_atomic(to_json(result, old, new), args.output)
    if not args.quiet:
        for part in (old, new):
            for w in part.warnings:
                sys.stderr.write(f"brepmatch: warning: {part.path}: {w}\n")
        warn = result.alignment is not None and result.alignment.how in ("ambiguous", "scaled")
        if warn:
            sys.stderr.write(f"brepmatch: warning: {result.alignment.describe()}\n")
        print(f"{args.method} matching of {new.path} against {old.path}")
        if result.alignment is not None and not warn:
            print("  " + result.alignment.describe())
        for line in result.summary(old.counts(), new.counts()):
            print("  " + line)
        print(f"  read {t1 - t0:.2f} s, match {t2 - t1:.2f} s" + (f"; wrote {args.output}" if args.output else ""))
    return 0
