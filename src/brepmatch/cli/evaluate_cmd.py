"""``brepmatch evaluate DATASET``: score matching methods against ground truth."""

from __future__ import annotations

import os
import sys
from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING

from brepmatch.errors import BadInputError

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


DEFAULT_THRESHOLDS = "0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9"


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "evaluate",
        help="score matching methods on a dataset's pairs",
        description="Run each method on each pair of a dataset split and print the "
        "paper-style table (all updated entities, then those exact matching leaves unsettled).",
    )
    p.add_argument(
        "dataset", nargs="?", help="dataset folder (pairs/, splits.json: docs/datasets.md); optional with --review"
    )
    p.add_argument("--split", default="test", help="train, val, test or all (default test)")
    p.add_argument("--methods", default="exact,overlap,adjacency,model", help="comma-separated method names")
    p.add_argument("--thresholds", default=DEFAULT_THRESHOLDS, help="swept for methods that take a threshold")
    p.add_argument("--out", default=None, help="write metrics.csv, metrics_unsettled.csv, pairs.csv and plots here")
    p.add_argument(
        "--workers", type=int, default=os.cpu_count() or 1, help="worker processes (a local Dask cluster when > 1)"
    )
    p.add_argument("--cluster", metavar="tcp://HOST:8786", help="run the pairs on this Dask scheduler's workers")
    p.add_argument("--limit", type=int, default=None, help="evaluate only the first N pairs of the split")
    p.add_argument(
        "--renders",
        type=int,
        default=3,
        help="with --out: render this many worst pairs of the last "
        "method (at 0.7 if it takes a threshold) into OUT/worst (default 3; 0 for none)",
    )
    p.add_argument(
        "--review",
        action="append",
        default=[],
        metavar="REVIEW.json",
        help="count the judgements of review files (from 'view --review') per entity type; repeatable",
    )
    return p


def review_table(paths: list[str]) -> str:
    """Judged counts per entity type, summed over review files (partial truth for real pairs)."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.viewing.review import VERDICTS, load_review, summary

    tot = {k: {"judged": 0, **{v: 0 for v in VERDICTS}} for k in ("faces", "edges", "vertices")}
    for p in paths:
        for k, row in summary(load_review(p)).items():
            for c, n in row.items():
                tot[k][c] += n
    lines = [
        f"== review judgements ({len(paths)} file{'s' if len(paths) != 1 else ''}) ==",
        f"{'':<12}" + "".join(f"{k:>10}" for k in tot),
    ]
    for c in ("judged", *VERDICTS):
        lines.append(f"{c:<12}" + "".join(f"{tot[k][c]:>10}" for k in tot))
    lines.append(
        f"{'wrong %':<12}"
        + "".join(f"{100 * (tot[k]['wrong'] + tot[k]['extraneous']) / max(tot[k]['judged'], 1):>9.1f}%" for k in tot)
    )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.review:
        print(review_table(args.review))
        if not args.dataset:
            return 0
    if not args.dataset:
        raise BadInputError("give a DATASET folder, or --review files")
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    try:
        thresholds = [float(t) for t in args.thresholds.split(",") if t.strip()]
    except ValueError:
        raise BadInputError(f"bad --thresholds {args.thresholds!r}") from None
    if any(not 0 <= t <= 1 for t in thresholds):
        raise BadInputError("thresholds must be in [0, 1]")

    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.locking import output_lock

    with output_lock(args.out, "evaluate") if args.out else nullcontext():
        return _evaluate_and_report(args, methods, thresholds)


def _evaluate_and_report(args: argparse.Namespace, methods: list[str], thresholds: list[float]) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.evaluation import report
    from brepmatch.evaluation.harness import evaluate, pooled

    records, failed = evaluate(
        args.dataset,
        args.split,
        methods,
        thresholds,
        workers=args.workers,
        progress=not args.quiet,
        limit=args.limit,
        cluster=args.cluster,
        weights=(args.env.model, args.env.clr_model),
        limits=args.limits,
    )
    if not records:  # nothing to score: say why instead of printing empty tables
        for f in failed:
            sys.stderr.write(f"brepmatch: skipped {f}\n")
        raise BadInputError(f"no pair could be evaluated ({len(failed)} skipped)", args.dataset)
    pool = pooled(records)
    print(report.table(pool, "all", methods))
    print(report.table(pool, "unsettled", methods))
    for f in failed:
        print(f"skipped {f}")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        report.write_metrics_csv(pool, out / "metrics.csv", "all")
        report.write_metrics_csv(pool, out / "metrics_unsettled.csv", "unsettled")
        report.write_pairs_csv(records, out / "pairs.csv")
        written = report.plots(pool, out, "all") + report.plots(pool, out, "unsettled")
        if args.renders > 0 and methods:
            # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
            from brepmatch.evaluation.ablations import EVALUATED_THRESHOLDED
            from brepmatch.evaluation.gallery import render_worst

            last = methods[-1]
            t = (0.7 if 0.7 in thresholds else thresholds[-1]) if last in EVALUATED_THRESHOLDED else None
            written += render_worst(args.dataset, records, last, t, out, args.renders)
        if not args.quiet:
            print("wrote " + ", ".join(str(p) for p in [out / "metrics.csv", out / "pairs.csv", *written]))
    return 0
