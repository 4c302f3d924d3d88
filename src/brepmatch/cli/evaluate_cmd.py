"""``brepmatch evaluate DATASET``: score matching methods against ground truth."""

from __future__ import annotations

import os
from pathlib import Path

from brepmatch.errors import BadInputError
from brepmatch.evaluation import report
from brepmatch.evaluation.harness import evaluate, pooled

DEFAULT_THRESHOLDS = "0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9"


def add_parser(sub):
    p = sub.add_parser("evaluate", help="score matching methods on a dataset's pairs",
                       description="Run each method on each pair of a dataset split and print the "
                       "paper-style table (all updated entities, then those exact matching leaves unsettled).")
    p.add_argument("dataset")
    p.add_argument("--split", default="test", help="train, val, test or all (default test)")
    p.add_argument("--methods", default="exact,overlap,adjacency", help="comma-separated method names")
    p.add_argument("--thresholds", default=DEFAULT_THRESHOLDS, help="swept for methods that take a threshold")
    p.add_argument("--out", default=None, help="write metrics.csv, metrics_unsettled.csv, pairs.csv and plots here")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--limit", type=int, default=None, help="evaluate only the first N pairs of the split")
    return p


def run(args) -> int:
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    try:
        thresholds = [float(t) for t in args.thresholds.split(",") if t.strip()]
    except ValueError:
        raise BadInputError(f"bad --thresholds {args.thresholds!r}") from None
    if any(not 0 <= t <= 1 for t in thresholds):
        raise BadInputError("thresholds must be in [0, 1]")
    records, failed = evaluate(args.dataset, args.split, methods, thresholds, workers=args.workers,
                               progress=not args.quiet, limit=args.limit)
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
        if not args.quiet:
            print("wrote " + ", ".join(str(p) for p in [out / "metrics.csv", out / "pairs.csv", *written]))
    return 0
